"""The equations of each series method, written once as expressions (:mod:`gravturn.engine`),
over the packed parameters of :mod:`gravturn.dynamics` (each parameter names its slot).

Every compiled coefficient kernel of the step loops is generated from these definitions
(:mod:`gravturn.series.kernels`); each writes the series of the speed (in the method's own
variables) to row :data:`SPEED_ROW` of its workspace, which the event functions read.

- Method III (paper section 2.1, eq (1)) in the time ``t`` counted from the arc start, state
  ``(x, z, u, w)``::

      m = m0 - c t,   v = sqrt(u^2 + w^2),   rho/rho0 = exp(-(z - z0)/ell)          (2b), (4b)
      du/dt = [T (cos(ae) u - sin(ae) w)/v - kA rho/rho0 v (A u + B w)] / m
      dw/dt = [T (sin(ae) u + cos(ae) w)/v - kA rho/rho0 v (A w - B u)] / m - g      (1)

  with ``kA = rho0 S / 2`` and ``A``, ``B`` the effective drag and lift coefficients (3b).
- Method I (section 2.2) in the burned-mass fraction ``tau``, state ``(chi, eta, chi',
  eta')``: the corrected eq (16) solved for the second derivatives (docs/theory.md, "Method
  I")::

      (1 - tau) eta^3 chi'' = R1,   (1 - tau) eta^2 eta'' = R2 + (1 - tau)(eta eta'^2 - a eta^3)
      [R1; R2] = th b [E1; Q] - sG f [E1; Q],  E1 = eta chi', Q = eta',
      G = Q^2 + E1^2,  sG = sqrt(G),  th = eta^3 / sG.

- Method II (section 2.3) in the residual-mass fraction ``mu``, state ``(beta, xi, beta',
  xi')``: the corrected eq (25)::

      mu xi^2 beta'' = R1,   mu xi xi'' = mu (xi'^2 + a xi^2) - R2
      [R1; R2] = th b [-E1; Q] - xs f [-E1; Q],  E1 = xi beta', Q = xi',
      H = Q^2 + E1^2,  th = xi^2 / sqrt(H),  xs = xi sqrt(H).

- Method III on an arc of a linear schedule (code :data:`VARYING`): eq (1) with the thrust
  ``T + T' t``, the mass ``m0 - (c + c' t / 2) t``, ``alpha(t) = alpha + alpha' t`` and
  ``ae(t) = ae + ae' t`` (``ae = alpha + eps``), ``A``, ``B`` formed from ``cd``, ``cl`` at
  ``alpha(t)`` (eq 3b), as :func:`gravturn.dynamics.engine_at` does.
- The rail (code ``RAIL``; ``e = (cos gamma0, sin gamma0)`` the rail direction): the speed
  along it ``v = e . (u, w)`` obeys ``m dv/dt = T cos(ae) - kA rho/rho0 A v^2 - m g sin
  gamma0`` (lift taken by the rail), and ``(u, w)' = e dv/dt``; row :data:`SPEED_ROW` holds
  ``v`` (signed).

- Method III on a round and rotating earth (codes :data:`ROUND`, :data:`ROUND_VARYING`;
  docs/theory.md, "Round and rotating earth"): with ``r = R + z``, the same thrust and air
  forces ``(fu, fw)`` per unit mass, ``x' = u R/r``, ``u' = fu - u w/r - 2 Om w``,
  ``w' = fw + u^2/r + 2 Om u + Om^2 r - mu/r^2``; the rail there (:data:`ROUND_RAIL`):
  ``dv/dt`` with ``sin gamma0 (Om^2 r - mu/r^2)`` in place of ``- g sin gamma0``.

- The layered atmosphere and the thrust against ambient pressure (the codes of
  :data:`AIR_CODES`, by :class:`Air`; :mod:`gravturn.model.atmosphere`): in the standard
  atmosphere the density ratio ``rb e``, ``e = exp(-k1 dH - k2 (z - zb) + e_rho log(1 + a
  dH))``, ``dH = R0 z/(R0 + z) - Hb``, in place of eq (4b), and with an exit area the thrust
  ``T - Ae p_b e (1 + a dH)`` (the pressure ratio is the density's times the temperature's);
  in the exponential atmosphere with an exit area, eq (4b) and the thrust ``T - Ae p0 rho/rho0``
  (``Ae p0``: the slot ``pa``, 0 on a coast; in the standard atmosphere the kernel forms
  ``Ae p_b`` itself from the slots ``xa``, the exit area, and ``pb``, the layer's base
  pressure, so that the exit area is one parameter across every layer).  The arc's layer is switched in the step loop
  (:mod:`.layer_switch`).

The start from rest is not the Taylor expansion of an ODE about a regular point (a 2x2 linear
solve per order at the singular point v = 0): it stays hand-written, in :mod:`.liftoff` (the
paper's flat earth and air) and :mod:`.rest_round` (code :data:`REST_ROUND`: a round earth, an
exit area, the standard atmosphere).
"""

from __future__ import annotations

import functools
from typing import NamedTuple

from ..layout import (I_A, I_AE, I_AL, I_AW, I_B, I_B11, I_B12, I_B21, I_B22, I_C, I_CAE,
                      I_CD, I_CL, I_DAE, I_DAL, I_DC, I_DT, I_ELL, I_ER, I_F11, I_F12,
                      I_F21, I_F22, I_G, I_HB, I_K1, I_K2, I_KA, I_LA, I_M0, I_MU, I_OM, I_PA,
                      I_PB, I_RAD, I_RB, I_RCOS, I_RSIN, I_SAE, I_T, I_XA, I_Z0, I_ZB)
from ..layout import US76_R0 as R0
from ..engine.expr import Expr, cos, exp, log, params, sin, sqrt, state, time
from ..engine.taylor import System
from .job import METHOD_I, METHOD_II, METHOD_III, RAIL, REST

__all__ = ["SPEED_ROW", "VARYING", "ROUND", "ROUND_VARYING", "ROUND_RAIL", "REST_ROUND",
           "Air", "AIRS",
           "AIR_CODES", "describe", "method_iii",
           "method_iii_linear", "method_iii_round", "method_iii_linear_round", "rail",
           "rail_round", "method_i", "method_ii", "FORMULATIONS", "kernel_code"]

#: The workspace row of the speed series (what :mod:`.event_location` reads).
SPEED_ROW = 2

#: The pseudo-method code of method III on an arc of a linear schedule.
VARYING = -3
#: The pseudo-method codes of method III on a round earth: constant parameters on the arc, and
#: on an arc of a linear schedule.
ROUND, ROUND_VARYING = -6, -7
#: The pseudo-method code of the launch rail (and vertical rise) on a round earth.
ROUND_RAIL = -8
#: The pseudo-method code of the start from rest beyond the paper's model (a round earth, an
#: exit area, the standard atmosphere): the hand-written recurrence of :mod:`.rest_round`.
REST_ROUND = -5


class Air(NamedTuple):
    """The air of a formulation beyond the paper's: the standard atmosphere's layers
    (``us76``; else the exponential atmosphere of eq 4b) and the thrust lost to the ambient
    pressure (``loss``: an engine with an exit area)."""

    us76: bool
    loss: bool


#: The kinds of air beyond the paper's (the exponential atmosphere without a loss is eq (4b)).
AIRS = (Air(False, True), Air(True, False), Air(True, True))

_B_F = (I_B11, I_B12, I_B21, I_B22, I_F11, I_F12, I_F21, I_F22)
_STATE = ("x", "z", "u", "w")


def _density_ratio() -> Expr:
    """``rho/rho0 = exp(-(z - z0)/ell)`` (4b)."""
    z, = state("z")
    ell, z0 = params("ell z0")
    return exp(-(z - z0) / ell)


#: The parameter names and slots of the standard atmosphere's layer (module docstring).
_LAYER = (("rb", I_RB), ("hb", I_HB), ("zb", I_ZB), ("k1", I_K1), ("k2", I_K2), ("la", I_LA),
          ("er", I_ER))


def _air_terms(air: Air) -> tuple[Expr, Expr | None]:
    """The density ratio and the thrust lost to ambient pressure (None without a loss) of
    ``air`` (module docstring)."""
    if not air.us76:
        ratio = _density_ratio()
        pa, = params("pa")
        return ratio, pa * ratio  # (the exponential atmosphere's pressure is its density's)
    z, = state("z")
    rb, hb, zb, k1, k2, la, er = params("rb hb zb k1 k2 la er")
    dh = R0 * z / (R0 + z) - hb
    lin = 1.0 + la * dh  # T/T_b
    e = exp(-(k1 * dh) - k2 * (z - zb) + er * log(lin))
    if not air.loss:
        return rb * e, None
    xa, pb = params("xa pb")  # (the kernel forms pa = xa pb, the very product of set_layer)
    return rb * e, (xa * pb) * (e * lin)


def _eq1(m: Expr, T: Expr, cae: Expr, sae: Expr, A: Expr, B: Expr, round_earth: bool = False,
         air: Air | None = None):
    """The right-hand sides of eq (1) in time and the speed, for the mass ``m``, the thrust
    ``T``, ``cos``, ``sin`` of ``ae`` and the coefficients ``A``, ``B`` given as expressions
    (constants of the arc, or series in t); ``round_earth``: gravity ``mu/r^2`` and the terms
    of the rotating local frame (module docstring) in place of ``- g``; ``air``: the air
    beyond the paper's (:class:`Air`)."""
    x, z, u, w = state("x z u w")
    kA, g = params("kA g")
    v = sqrt(u * u + w * w)
    ratio, loss = _density_ratio(), None
    if air is not None:
        ratio, loss = _air_terms(air)
    if loss is not None:
        T = T - loss
    drag = kA * ratio * v
    fu = (T * (cae * u - sae * w) / v - drag * (A * u + B * w)) / m
    fw = (T * (sae * u + cae * w) / v - drag * (A * w - B * u)) / m
    if not round_earth:
        return (u, w, fu, fw - g), v
    mu, R, om = params("mu R om")
    r = R + z
    return (u * (R / r), w, fu - u * w / r - 2.0 * om * w,
            fw + u * u / r + 2.0 * om * u + om * om * r - mu / (r * r)), v


def _earth_params(names: tuple, slots: tuple, round_earth: bool,
                  air: Air | None = None) -> tuple[tuple, tuple]:
    """The parameter names and slots of a formulation of eq (1): as given on a flat earth; on
    a round one without ``g`` and with the earth's ``mu``, ``R`` and ``om``; in the standard
    atmosphere the layer's in place of ``ell`` and ``z0``; with a loss, ``pa``."""
    if not round_earth and air is None:
        return names, slots
    us76 = air is not None and air.us76
    kept = [(n, k) for n, k in zip(names, slots)
            if not (round_earth and n == "g") and not (us76 and n in ("ell", "z0"))]
    if round_earth:
        kept += [("mu", I_MU), ("R", I_RAD), ("om", I_OM)]
    if us76:
        kept += list(_LAYER)
    if air is not None and air.loss:  # the standard's: the exit area and the layer's pressure
        kept += [("xa", I_XA), ("pb", I_PB)] if us76 else [("pa", I_PA)]
    return tuple(n for n, _ in kept), tuple(k for _, k in kept)


def method_iii(round_earth: bool = False, air: Air | None = None) -> System:
    """Eq (1) in time (method III), constant parameters on the arc (``round_earth``: code
    :data:`ROUND`; ``air``: the codes of :data:`AIR_CODES`)."""
    t = time()
    T, c, m0, A, B, cae, sae = params("T c m0 A B cae sae")
    rhs, v = _eq1(m0 - c * t, T, cae, sae, A, B, round_earth, air)
    names = ("T", "c", "m0", "kA", "A", "B", "cae", "sae", "g", "ell", "z0")
    slots = (I_T, I_C, I_M0, I_KA, I_A, I_B, I_CAE, I_SAE, I_G, I_ELL, I_Z0)
    return System(_STATE, rhs, *_earth_params(names, slots, round_earth, air),
                  ((SPEED_ROW, v),))


def method_iii_linear(round_earth: bool = False, air: Air | None = None) -> System:
    """Eq (1) in time on an arc of a linear schedule (method III, code :data:`VARYING`;
    ``round_earth``: :data:`ROUND_VARYING`; ``air``: :data:`AIR_CODES`): thrust, flow, alpha
    and ae linear in t (module docstring); the constant arc is the case of zero rates."""
    t = time()
    T, dT, c, dc, m0, cd, cl, al, dal, ae, dae = params("T dT c dc m0 cd cl al dal ae dae")
    alpha, ae_t = al + dal * t, ae + dae * t
    ca, sa = cos(alpha), sin(alpha)
    rhs, v = _eq1(m0 - (c + 0.5 * dc * t) * t, T + dT * t, cos(ae_t), sin(ae_t),
                  cd * ca + cl * sa, cl * ca - cd * sa, round_earth, air)
    names = ("T", "dT", "c", "dc", "m0", "kA", "cd", "cl", "al", "dal", "ae", "dae", "g", "ell",
             "z0")
    slots = (I_T, I_DT, I_C, I_DC, I_M0, I_KA, I_CD, I_CL, I_AL, I_DAL, I_AE, I_DAE, I_G,
             I_ELL, I_Z0)
    return System(_STATE, rhs, *_earth_params(names, slots, round_earth, air),
                  ((SPEED_ROW, v),))


def method_iii_round() -> System:
    """Method III on a round and rotating earth (code :data:`ROUND`, module docstring)."""
    return method_iii(round_earth=True)


def method_iii_linear_round() -> System:
    """Method III on a round earth on an arc of a linear schedule (:data:`ROUND_VARYING`)."""
    return method_iii_linear(round_earth=True)


def rail(round_earth: bool = False, air: Air | None = None) -> System:
    """Motion along a launch rail (code ``RAIL``, module docstring): ``v = e . (u, w)``,
    ``dv/dt = (T cos(ae) - kA rho/rho0 A v^2)/m - g sin gamma0``, ``(u, w)' = e dv/dt``.

    ``round_earth`` (code :data:`ROUND_RAIL`): the rail keeps the ground-relative velocity
    along ``e`` in the local frame; the rail takes the Coriolis and curvature terms (normal
    to it: their components along ``e`` cancel), gravity and the centrifugal term act along it,
    ``dv/dt = (...)/m + sin gamma0 (Om^2 r - mu/r^2)``, and ``x' = u R/r``."""
    x, z, u, w = state("x z u w")
    t = time()
    T, c, m0, kA, A, cae, g, cr, sr = params("T c m0 kA A cae g cr sr")
    v = cr * u + sr * w
    ratio, loss = _density_ratio(), None
    if air is not None:
        ratio, loss = _air_terms(air)
    if loss is not None:
        T = T - loss
    thrust_air = (T * cae - kA * A * ratio * (v * v)) / (m0 - c * t)
    names = ("T", "c", "m0", "kA", "A", "cae", "g", "cr", "sr", "ell", "z0")
    slots = (I_T, I_C, I_M0, I_KA, I_A, I_CAE, I_G, I_RCOS, I_RSIN, I_ELL, I_Z0)
    names, slots = _earth_params(names, slots, round_earth, air)
    if not round_earth:
        dv = thrust_air - g * sr
        return System(_STATE, (u, w, cr * dv, sr * dv), names, slots, ((SPEED_ROW, v),))
    mu, R, om = params("mu R om")
    r = R + z
    dv = thrust_air + sr * (om * om * r - mu / (r * r))
    return System(_STATE, (u * (R / r), w, cr * dv, sr * dv), names, slots,
                  ((SPEED_ROW, v),))


def rail_round() -> System:
    """The launch rail on a round earth (code :data:`ROUND_RAIL`)."""
    return rail(round_earth=True)


def method_i() -> System:
    """The corrected eq (16) in the burned-mass fraction (method I), divided through:
    ``chi'' = [b1.(E1, Q)/sG - f1.(E1, Q) sG/eta^3]/(1 - tau)``,
    ``eta'' = [b2.(E1, Q) eta/sG - f2.(E1, Q) sG/eta^2]/(1 - tau) + eta'^2/eta - a eta``
    (``b1``, ``f1`` the first rows of b and f; the factor eta^3 of R1 cancelled, which keeps
    the high orders' rounding 2-3 times smaller than the undivided form)."""
    chi, eta, P, Q = state("chi eta P Q")
    tau = time()
    a, b11, b12, b21, b22, f11, f12, f21, f22 = params("a b11 b12 b21 b22 f11 f12 f21 f22")
    E1 = eta * P
    sG = sqrt(Q * Q + E1 * E1)
    e2 = eta * eta
    K = 1.0 - tau
    dP = ((b11 * E1 + b12 * Q) / sG - (f11 * E1 + f12 * Q) * sG / (e2 * eta)) / K
    dQ = ((b21 * E1 + b22 * Q) * eta / sG - (f21 * E1 + f22 * Q) * sG / e2) / K \
        + Q * Q / eta - a * eta
    return System(("chi", "eta", "P", "Q"), (P, Q, dP, dQ),
                  ("a", "b11", "b12", "b21", "b22", "f11", "f12", "f21", "f22"),
                  (I_AW,) + _B_F, ((SPEED_ROW, sG),))


def method_ii() -> System:
    """The corrected eq (25) in the residual-mass fraction (method II), divided through:
    ``beta'' = [(-b11 E1 + b12 Q)/sH + (f11 E1 - f12 Q) sH/xi]/mu``,
    ``xi'' = xi'^2/xi + a xi - [(-b21 E1 + b22 Q) xi/sH + (f21 E1 - f22 Q) sH]/mu``."""
    beta, xi, P, Q = state("beta xi P Q")
    mu = time()
    a, b11, b12, b21, b22, f11, f12, f21, f22 = params("a b11 b12 b21 b22 f11 f12 f21 f22")
    E1 = xi * P
    sH = sqrt(Q * Q + E1 * E1)
    dP = ((-b11 * E1 + b12 * Q) / sH + (f11 * E1 - f12 * Q) * sH / xi) / mu
    dQ = Q * Q / xi + a * xi - ((-b21 * E1 + b22 * Q) * xi / sH + (f21 * E1 - f22 * Q) * sH) / mu
    return System(("beta", "xi", "P", "Q"), (P, Q, dP, dQ),
                  ("a", "b11", "b12", "b21", "b22", "f11", "f12", "f21", "f22"),
                  (I_AW,) + _B_F, ((SPEED_ROW, sH),))


#: The kernel codes of the air beyond the paper's: ``(base, varying, round_earth, air)`` (base
#: ``METHOD_III`` or ``RAIL``; :class:`Air`) -> code, from -9 down.
AIR_CODES: dict[tuple, int] = {}
for _key in ((b, v, r, a) for b, vs in ((METHOD_III, (False, True)), (RAIL, (False,)))
             for v in vs for r in (False, True) for a in AIRS):
    AIR_CODES[_key] = -9 - len(AIR_CODES)

_BASES = {(METHOD_III, False): method_iii, (METHOD_III, True): method_iii_linear,
          (RAIL, False): rail}

#: The formulation of each kernel code that the engine generates (all but the start from
#: rest, :data:`gravturn.layout.REST`).
FORMULATIONS = {METHOD_III: method_iii, METHOD_I: method_i, METHOD_II: method_ii, RAIL: rail,
                VARYING: method_iii_linear, ROUND: method_iii_round,
                ROUND_VARYING: method_iii_linear_round, ROUND_RAIL: rail_round,
                **{code: functools.partial(_BASES[b, v], r, a)
                   for (b, v, r, a), code in AIR_CODES.items()}}

#: The kernel code of method III's arcs and of the rail on the paper's air, by (varying, round
#: earth).
_CODES = {(METHOD_III, False, False): METHOD_III, (METHOD_III, True, False): VARYING,
          (METHOD_III, False, True): ROUND, (METHOD_III, True, True): ROUND_VARYING,
          (RAIL, False, False): RAIL, (RAIL, False, True): ROUND_RAIL}


def kernel_code(code: int, varying: bool = False, round_earth: bool = False,
                air: Air | None = None) -> int:
    """The formulation that flies an arc of method ``code`` (a code of :mod:`.job`): method
    III's and the rail's by the arc's schedule (``varying``), earth and air (:class:`Air`, or
    None for the paper's); methods I and II as they are; the start from rest as it is on the
    paper's flat earth and air (:mod:`.liftoff`), else :data:`REST_ROUND`."""
    if code == REST:
        return REST_ROUND if round_earth or air is not None else REST
    key = (code, bool(varying), bool(round_earth))
    if air is not None:
        return AIR_CODES.get(key + (air,), code)
    return _CODES.get(key, code)


def describe(code: int) -> str:
    """What the kernel of an air code flies, in words (for the compile messages)."""
    for (b, v, r, a), c in AIR_CODES.items():
        if c == code:
            what = "the rail" if b == RAIL else ("method III on linear schedules" if v else
                                                 "method III")
            where = " on a round earth" if r else ""
            air = ("in the standard atmosphere" if a.us76 else "in the exponential atmosphere") \
                + (" with thrust against ambient pressure" if a.loss else "")
            return f"{what}{where} {air}"
    return str(code)
