"""The chain rule through a stage's schedule and pitch program: how each key moves the packed
quantities and the length of every interval of the stage (an arc of the flight plan each,
:meth:`gravturn.Stage.intervals`), for the sensitivities of :mod:`.stage_keys`.

A quantity ``q`` of ``thrust``, ``mass_flow``, ``alpha_deg``, ``eps_deg`` has the knots
``(t_i, v_i)``: ``(0, the stage's own value)``, each schedule entry that gives it and, for the
pitch program's angle, each pitch row.  An interval starts at an edge ``a_j`` (0, an entry's
or a pitch row's time).  On a step schedule ``q`` on interval ``j`` is the value of the last
knot at or before ``a_j``; on a linear one, between the knots ``i`` and ``i + 1`` that bracket
it, its value at ``a_j`` and its rate::

    r = (v_{i+1} - v_i) / (t_{i+1} - t_i),   q(a_j) = v_i + r (a_j - t_i)
    dr = (dv_{i+1} - dv_i - r (dt_{i+1} - dt_i)) / (t_{i+1} - t_i)
    dq(a_j) = dv_i + dr (a_j - t_i) + r (da_j - dt_i)

(after the last knot the last value held, rate 0).  A knot's value moves with its key
(``stage.K.<q>`` for the one at ignition, ``stage.K.schedule.N.<q>`` for an entry's; a pitch
row has none), a knot's or an edge's time with its entry's ``stage.K.schedule.N.t``.  The
mass at each interval's start is the one before less what it burned,
``m_{j+1} = m_j - (c_j L_j + r_j L_j^2 / 2)`` over its length ``L_j = a_{j+1} - a_j``, so
a flow or an entry time moves every later mass; the last interval ends where the propellant
left, ``P_left = m_last - (m0 - propellant_mass)``, is burned: ``c L + r L^2 / 2 = P_left``,
``dL = (dP_left - L dc - L^2 dr / 2) / (c + r L)``.  docs/theory.md, "Schedules and pitch
programs".
"""

from __future__ import annotations

import math
from typing import Any, Callable

import numpy as np

from ..errors import InputError
from ..model import Case, cos_sin_deg
from ..model.stage import SCHEDULE_QUANTITIES

__all__ = ["SCHEDULE_KEY_UNITS", "RATE_PARAMS", "VARYING_PARAMS", "aero_chain",
           "interval_chains", "schedule_key", "knots_of", "edge_motion"]

#: The differentiable keys of a schedule entry (``stage.K.schedule.N.<key>``) and their units.
SCHEDULE_KEY_UNITS = {"t": "s", "thrust": "N", "mass_flow": "kg/s", "alpha_deg": "deg",
                      "eps_deg": "deg"}

#: The rates of an arc of a linear schedule (parameters of the ``VARYING`` formulation,
#: :func:`gravturn.series.formulations.method_iii_linear`): a key that moves one needs that
#: formulation's tangents even where the rate itself is 0.
RATE_PARAMS = ("dT", "dc", "dal", "dae")
#: The parameters of the ``VARYING`` formulation that the constant arc's lacks.
VARYING_PARAMS = ("dT", "dc", "cd", "cl", "al", "dal", "ae", "dae")

_DEG = math.pi / 180.0

#: ``d(name) -> ndarray``: the derivatives of a canonical key's own value along every key.
Seeds = Callable[[str], np.ndarray]


def schedule_key(key: str, case: Case) -> str:
    """The canonical name of the schedule key ``key`` (``stage.K.schedule.N.<key>``, an
    entry that exists: checked by the sweeps' ``check_key`` before), or a one-line InputError:
    a value the entry does not give, or the time of an entry that a pitch row shares (the
    flight is not differentiable there on a step schedule: the two changes part)."""
    _, k, _, n, name = key.split(".")
    st = case.stages[int(k) - 1]
    entry = st.schedule[int(n) - 1]
    canonical = f"stage.{int(k)}.schedule.{int(n)}.{name}"
    if name == "t":
        if any(t == entry.t for t, _ in st.pitch):
            raise InputError("wrt", key, f"the time of an entry that no pitch row shares "
                             f"(stage {k}'s pitch program has a row at {entry.t:g} s)")
        return canonical
    if getattr(entry, name) is None:
        given = ", ".join(f"stage.{k}.schedule.{n}.{q}" for q in SCHEDULE_KEY_UNITS
                          if q == "t" or getattr(entry, q) is not None)
        raise InputError("wrt", key, f"a value the entry gives: {given}")
    return canonical


def loss_chain(d: Seeds, env: Any, exit_area: float, prefix: str) -> dict[str, np.ndarray]:
    """The derivatives of a burn arc's thrust-loss parameters (the stage ``prefix``'s
    ``exit_area``, ``environment.p0``): in the standard atmosphere the kernel's ``xa`` (its
    loss is ``xa pb``, the layer's base pressure its own slot), else ``pa = exit_area p0``."""
    if env.us76:
        return {"xa": d(prefix + "exit_area")}
    return {"pa": env.p0 * d(prefix + "exit_area") + exit_area * d("environment.p0")}


def aero_chain(d: Seeds, env: Any, aero: tuple, attitude: tuple, dq: tuple
               ) -> dict[str, np.ndarray]:
    """The derivatives of an arc's aerodynamic and attitude parameters -- the constant arc's
    ``kA, A, B, cae, sae`` and the ``VARYING`` formulation's ``cd, cl, al, ae`` -- for the
    body's ``aero = (area, cd, cl)``, the ``attitude = (alpha_deg, eps_deg)`` at the arc's
    start and ``dq``, the derivatives of ``(area, cd, cl, alpha_deg, eps_deg)``."""
    (area, cd, cl), (alpha, eps) = aero, attitude
    d_area, d_cd, d_cl, d_alpha, d_eps = dq
    ca, sa = cos_sin_deg(alpha)
    cae, sae = cos_sin_deg(alpha + eps)
    A, B = cd * ca + cl * sa, cl * ca - cd * sa
    d_ae = (d_alpha + d_eps) * _DEG
    # (in the standard atmosphere kA = area/2: gravturn.dynamics.pack_arc)
    kA = 0.5 * d_area if env.us76 else 0.5 * (env.rho0 * d_area + area * d("environment.rho0"))
    return {"kA": kA,
            "A": ca * d_cd + sa * d_cl + B * _DEG * d_alpha,
            "B": ca * d_cl - sa * d_cd - A * _DEG * d_alpha,
            "cae": -sae * d_ae, "sae": cae * d_ae,
            "cd": d_cd, "cl": d_cl, "al": d_alpha * _DEG, "ae": d_ae}


def knots_of(d: Seeds, stage: Any, prefix: str) -> dict[str, list[tuple]]:
    """Each scheduled quantity's knots ``(t, v, dt, dv)`` in time order (as
    :meth:`gravturn.Stage.intervals` takes them): the stage's own value at 0, the entries
    that give it, the pitch rows of the pitch program's angle."""
    zero = d("")
    v = stage.vehicle
    knots = {q: [(0.0, float(getattr(v, q)), zero, d(prefix + q))] for q in SCHEDULE_QUANTITIES}
    for n, e in enumerate(stage.schedule, 1):
        entry = f"{prefix}schedule.{n}."
        for q in SCHEDULE_QUANTITIES:
            if getattr(e, q) is not None:
                knots[q].append((e.t, float(getattr(e, q)), d(entry + "t"), d(entry + q)))
    knots[stage.pitch_angle].extend((t, value, zero, zero) for t, value in stage.pitch)
    return knots


def edge_motion(d: Seeds, stage: Any, prefix: str) -> dict[float, np.ndarray]:
    """``d(a)/d(key)`` of every edge ``a`` of the stage's intervals: an entry's time moves
    with its key; ignition and a pitch row's time are fixed."""
    out = {0.0: d(""), **{t: d("") for t, _ in stage.pitch}}
    for n, e in enumerate(stage.schedule, 1):
        out[e.t] = d(f"{prefix}schedule.{n}.t")
    return out


def _value_motion(kn: list[tuple], ta: float, d_ta: np.ndarray, linear: bool
                  ) -> tuple[np.ndarray, np.ndarray]:
    """``(dq, dr)``: the derivatives of a quantity of knots ``kn`` at the edge ``ta`` (its
    motion ``d_ta``) and of its rate on the interval from there (module docstring)."""
    i = max(i for i, (tk, *_) in enumerate(kn) if tk <= ta)
    t0, v0, dt0, dv0 = kn[i]
    if not linear or i + 1 == len(kn):
        return dv0, np.zeros_like(dv0)
    t1, v1, dt1, dv1 = kn[i + 1]
    rate = (v1 - v0) / (t1 - t0)
    dr = (dv1 - dv0 - rate * (dt1 - dt0)) / (t1 - t0)
    return dv0 + dr * (ta - t0) + rate * (d_ta - dt0), dr


def interval_chains(d: Seeds, case: Case, k: int, d_m0: np.ndarray
                    ) -> list[tuple[dict[str, np.ndarray], np.ndarray]]:
    """The chain of every interval of stage ``k``'s burn (index from 0; ``d_m0`` the
    derivatives of its mass at ignition), in time order: ``(d(packed quantity), d(length))``,
    the quantities by the names of :data:`~.stage_keys.PARAMS` (the constant arc's and the
    ``VARYING`` formulation's; module docstring)."""
    st, prefix = case.stages[k], f"stage.{k + 1}."
    v, linear = st.vehicle, st.interpolate == "linear"
    knots, edges = knots_of(d, st, prefix), edge_motion(d, st, prefix)
    ivs = st.intervals()
    d_aero = tuple(d(prefix + q) for q in ("area", "cd", "cl"))
    dm, out = d_m0, []
    for j, (ta, tb, p) in enumerate(ivs):
        moved = {q: _value_motion(knots[q], ta, edges[ta], linear) for q in SCHEDULE_QUANTITIES}
        (dT, ddT), (dc, ddc) = moved["thrust"], moved["mass_flow"]
        (dal, ddal), (deps, ddeps) = moved["alpha_deg"], moved["eps_deg"]
        length, c, r = tb - ta, p["mass_flow"], p["mass_flow_rate"]
        if j + 1 < len(ivs):
            d_len = edges[tb] - edges[ta]
        else:  # the propellant left burned: c L + r L^2/2 = m_start - (m0 - propellant)
            d_left = dm - d_m0 + d(prefix + "propellant_mass")
            d_len = (d_left - length * dc - 0.5 * length * length * ddc) / (c + r * length)
        q = aero_chain(d, case.environment, (v.area, v.cd, v.cl),
                       (p["alpha_deg"], p["eps_deg"]), d_aero + (dal, deps))
        q.update(T=dT, c=dc, m0=dm, dT=ddT, dc=ddc, dal=ddal * _DEG, dae=(ddal + ddeps) * _DEG,
                 **loss_chain(d, case.environment, v.exit_area, prefix))
        out.append((q, d_len))
        dm = dm - (dc * length + 0.5 * ddc * length * length + (c + r * length) * d_len)
    return out
