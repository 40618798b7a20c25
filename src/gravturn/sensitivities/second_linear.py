"""Second derivatives of the packed parameters of a linear schedule's intervals
(``interpolate = "linear"``; ``gt.sensitivity(..., order=2)``, :mod:`.second_arcs`): each
interval is flown by the ``VARYING`` formulation, whose parameters are the scheduled
quantities' values at the interval's start edge ``a_j`` and their rates.

A quantity's knots ``(t_i, v_i)`` are linear in the keys (a value its key, a time its entry's
``t``), so of ``r = (v_{i+1} - v_i)/h``, ``h = t_{i+1} - t_i``, and ``q(a_j) = v_i + r u``,
``u = a_j - t_i`` (:mod:`.schedule_keys`), differentiating ``r h = v_{i+1} - v_i`` and ``q``
twice::

    r_ab = -(r_a h_b + r_b h_a) / h,          q_ab = r_ab u + r_a u_b + r_b u_a

(after the last knot the value is held: 0).  The mass at each interval's start falls by what
it burned, ``G = c L + r L^2/2`` (``c``, ``r`` the flow and its rate)::

    G_ab = c_ab L + c_a L_b + c_b L_a + c L_ab + r_ab L^2/2 + L (r_a L_b + r_b L_a)
           + r (L_a L_b + L L_ab)

``L_ab = 0`` between two edges (linear in the keys); the last interval ends where the
propellant left ``P`` is burned, ``G = P``, so ``L_ab = (P_ab - G_ab|_{L_ab = 0}) / (c +
r L)`` with ``P_ab`` the interval's initial mass's.  docs/theory.md, "Second derivatives".
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np

from ..model import Case
from .schedule_keys import edge_motion, knots_of

__all__ = ["linear_stage_pairs", "knot_value_second", "is_linear_burn"]

_DEG = math.pi / 180.0


def is_linear_burn(case: Case, arc) -> bool:
    """Whether the planned ``arc`` of ``case`` is a burn interval of a linear schedule or
    pitch program (flown by the ``VARYING`` formulation at second order)."""
    st = case.stages[arc.stage]
    return arc.kind == "burn" and bool(st.schedule or st.pitch) and \
        st.interpolate == "linear"


def _sym(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.outer(a, b) + np.outer(b, a)


def knot_value_second(kn: list, ta: float, d_ta: np.ndarray) -> tuple:
    """``(dq, dr, d2q, d2r)``: the first and second derivatives of a linearly interpolated
    quantity of knots ``kn`` (``(t, v, dt, dv)``, :func:`~.schedule_keys.knots_of`) at the
    edge ``ta`` (its motion ``d_ta``) and of its rate from there (module docstring)."""
    i = max(i for i, (tk, *_) in enumerate(kn) if tk <= ta)
    t0, v0, dt0, dv0 = kn[i]
    nk = len(dv0)
    if i + 1 == len(kn):
        return dv0, np.zeros(nk), np.zeros((nk, nk)), np.zeros((nk, nk))
    t1, v1, dt1, dv1 = kn[i + 1]
    h, dh = t1 - t0, dt1 - dt0
    rate = (v1 - v0) / h
    dr = (dv1 - dv0 - rate * dh) / h
    d2r = -_sym(dr, dh) / h
    u, du = ta - t0, d_ta - dt0
    return dv0 + dr * u + rate * du, dr, d2r * u + _sym(dr, du), d2r


def linear_stage_pairs(case: Case, k: int, names: Sequence[str], d_m0: np.ndarray
                       ) -> list[tuple[dict, np.ndarray]]:
    """The second derivatives, with respect to the canonical keys ``names``, of every interval
    of stage ``k``'s linear schedule (index from 0; ``d_m0`` the first derivatives of its
    mass at ignition, linear in the keys), in time order: ``({VARYING parameter: k x k},
    d2(length))`` (module docstring)."""
    st, prefix, nk = case.stages[k], f"stage.{k + 1}.", len(names)
    eye = {n: np.eye(nk)[j] for j, n in enumerate(names)}

    def d(name: str) -> np.ndarray:
        return eye.get(name, np.zeros(nk))
    knots, edges = knots_of(d, st, prefix), edge_motion(d, st, prefix)
    ivs = st.intervals()
    body = {"kA": 0.5 * _sym(d("environment.rho0"), d(prefix + "area")),
            "pa": _sym(d(prefix + "exit_area"), d("environment.p0"))}
    dm, d2m, out = d_m0, np.zeros((nk, nk)), []
    for j, (ta, tb, p) in enumerate(ivs):
        T, c, al, ep = (knot_value_second(knots[q], ta, edges[ta]) for q in
                        ("thrust", "mass_flow", "alpha_deg", "eps_deg"))
        L, c0, r = tb - ta, p["mass_flow"], p["mass_flow_rate"]
        dc, ddc, d2c, d2dc = c
        if j + 1 < len(ivs):
            dL, d2L = edges[tb] - edges[ta], np.zeros((nk, nk))
        else:  # the propellant left burned: c L + r L^2/2 = m_j - (m0 - m_p)
            dP = dm - d_m0 + d(prefix + "propellant_mass")
            dL = (dP - L * dc - 0.5 * L * L * ddc) / (c0 + r * L)
            d2L = (d2m - _burned(c, (L, dL, np.zeros((nk, nk))), r)) / (c0 + r * L)
        mats = dict(body, T=T[2], dT=T[3], c=d2c, dc=d2dc, m0=d2m, al=_DEG * al[2],
                    dal=_DEG * al[3], ae=_DEG * (al[2] + ep[2]), dae=_DEG * (al[3] + ep[3]))
        out.append((mats, d2L))
        dm = dm - (dc * L + 0.5 * ddc * L * L + (c0 + r * L) * dL)
        d2m = d2m - _burned(c, (L, dL, d2L), r) - c0 * d2L
    return out


def _burned(flow: tuple, length: tuple, r: float) -> np.ndarray:
    """``G_ab - c L_ab`` of the mass burned over an interval (module docstring): ``flow =
    (c_a, r_a, c_ab, r_ab)``, ``length = (L, L_a, L_ab)``, ``r`` the flow's rate (with
    ``L_ab = 0``: what the last interval's ``L_ab (c + r L)`` balances)."""
    dc, dr, d2c, d2r = flow
    L, dL, d2L = length
    return d2c * L + _sym(dc, dL) + 0.5 * L * L * d2r + L * _sym(dr, dL) \
        + r * (np.outer(dL, dL) + L * d2L)
