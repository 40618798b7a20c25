"""The packing of a case into kernel parameters, and the model's pointwise quantities (mass,
engine, air) as the kernels read them.

The equations of motion (1) are written once, as the formulations of
:mod:`gravturn.series.formulations`; every kernel and the numeric reference's right-hand side
(:func:`gravturn.series.kernels.rate`) are generated from them.  In first-order form, for the
state ``y = (x, z, u, w)``::

    m(t) = m0 - c (t - t0)                                             (2b)
    m du/dt = T [cos(ae) u - sin(ae) w]/v - k rho/rho0 v (A u + B w)
    m dw/dt = T [sin(ae) u + cos(ae) w]/v - k rho/rho0 v (-B u + A w) - m g      (1)

with ``ae = alpha + eps``, ``k = rho0 S / 2``, ``rho/rho0 = exp(-(z - z0)/ell)`` (4b), and
``A``, ``B`` the effective drag and lift coefficients of eq (3b) (see :mod:`gravturn.model`).
On a round earth (``prm[I_MU]`` not 0) gravity and the terms of the rotating local frame
replace ``- g``; with the layered atmosphere or an exit area
(``prm[I_ATM]`` not 0) the layer's density replaces eq (4b) and the thrust loses ``p Ae``
(:func:`air_ratios`, :mod:`gravturn.model.atmosphere`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping

import numpy as np

from ._jit import kernel
from ._jit import kmath as math
from .memo import memo_of
from .model import Case, cos_sin_deg
from .model.atmosphere import US76_LAYERS, layer_index, layer_indices
from .series.layer_switch import set_layer

__all__ = ["pack", "pack_arc", "ArcEngine", "Aerodynamics", "with_gamma_star",
           "layered_prm", "thrust_loss", "thrust_losses", "US76_TABLE",
           "needs_air", "mass_of", "engine_at", "air_ratios", "cos_sin_deg_each"]

# The slots of the packed parameter vector (gravturn.layout; re-exported here, where they are
# filled)
from .layout import *  # noqa: E402,F401,F403
from .layout import N_PARAMS  # noqa: E402


def pack(case: Case) -> np.ndarray:
    """The physical and dimensionless parameters of ``case`` as a float64 vector (do not modify).

    The layout is given by :class:`P`; kernels index it with those constants.  Computed once per
    case object (:mod:`gravturn.memo`).
    """
    memo = memo_of(case)
    p = memo.get("packed")
    if p is None:
        p = memo["packed"] = _pack(case)
    return p


def _pack(case: Case) -> np.ndarray:
    # the first arc of the flight plan: the vehicle's values, and on a linear schedule the
    # rates of its first interval (the global series about launch follow that arc)
    st, la = case.stages[0], case.launch
    v = st.vehicle
    _, _, p = st.intervals()[0]
    return pack_arc(case.environment, ArcEngine.of(p, v.exit_area),
                    Aerodynamics(v.area, v.cd, v.cl), m_start=v.m0, t_start=la.t0, x_ref=la.x0,
                    z_ref=la.z0)


@dataclass(frozen=True)
class ArcEngine:
    """The engine and attitude of an arc at its start, and their rates over it.

    Attributes
    ----------
    thrust : float
        Thrust, N.
    mass_flow : float
        Propellant mass flow, kg/s.
    alpha_deg, eps_deg : float
        Angle of attack and thrust misalignment, deg.
    thrust_rate, mass_flow_rate, alpha_deg_rate, eps_deg_rate : float
        Their rates of change over the arc (N/s, kg/s^2, deg/s): nonzero on an interval of a
        linear schedule, zero for a constant engine (a step schedule, a coast).
    exit_area : float
        The nozzle exit area, m^2 (``thrust`` is then the vacuum thrust; 0 on a coast).
    """

    thrust: float
    mass_flow: float
    alpha_deg: float
    eps_deg: float
    thrust_rate: float = 0.0
    mass_flow_rate: float = 0.0
    alpha_deg_rate: float = 0.0
    eps_deg_rate: float = 0.0
    exit_area: float = 0.0

    @classmethod
    def of(cls, params: Mapping[str, float], exit_area: float = 0.0) -> "ArcEngine":
        """The engine of one interval of a stage's schedule (the ``params`` of
        :meth:`gravturn.Stage.intervals`) with the stage's nozzle ``exit_area``."""
        return cls(params["thrust"], params["mass_flow"], params["alpha_deg"],
                   params["eps_deg"], params["thrust_rate"], params["mass_flow_rate"],
                   params["alpha_deg_rate"], params["eps_deg_rate"], exit_area)

    @property
    def varies(self) -> bool:
        """A rate is not zero: the engine or the attitude changes over the arc."""
        return bool(self.thrust_rate or self.mass_flow_rate or self.alpha_deg_rate
                    or self.eps_deg_rate)


@dataclass(frozen=True)
class Aerodynamics:
    """The body's aerodynamics on an arc: the reference area ``area`` (m^2) and the drag and
    lift coefficients ``cd``, ``cl`` of eq (3)."""

    area: float
    cd: float
    cl: float


def pack_arc(env, engine: ArcEngine, aero: Aerodynamics, *, m_start: float, t_start: float,
             x_ref: float, z_ref: float) -> np.ndarray:
    """Parameters of one arc, starting at ``t_start`` with mass ``m_start``, with the
    ``engine`` and attitude there (constant, or varying linearly at their rates: a linear
    schedule) and the body's ``aero`` dynamics.

    The dimensionless parameters of methods I and II (a, b_ij, f_ij, v*; eqs 12a, 13, 14, 18a)
    are formed with ``m_start`` in place of m0, so that ``tau = c (t - t_start)/m_start`` is the
    burned fraction of the arc.  ``z_ref`` is the altitude where the density is ``env.rho0``.

    Any number of ``env``, ``engine`` (but its rates; its exit area nonzero at every point or
    at none), ``aero``, ``m_start`` and ``t_start`` may be a numpy array (one value per point
    of a sweep): the result is then one row per point, each row the very bits the scalar call
    gives (the same operations; trigonometry by :func:`gravturn.model.cos_sin_deg` on each
    distinct angle).
    """
    thrust, mass_flow = engine.thrust, engine.mass_flow
    alpha_deg, eps_deg = engine.alpha_deg, engine.eps_deg
    area, cd, cl = aero.area, aero.cd, aero.cl
    ca, sa = cos_sin_deg_each(alpha_deg)
    A, B = cd * ca + cl * sa, cl * ca - cd * sa
    cae, sae = cos_sin_deg_each(alpha_deg + eps_deg)
    ell, g, rho0 = env.scale_height, env.g, env.rho0
    shape = np.broadcast(thrust, mass_flow, m_start, A, B, cae, ell, g, rho0, area,
                         t_start, engine.exit_area).shape
    p = np.zeros(shape + (N_PARAMS,))
    p[..., I_T] = thrust
    p[..., I_C] = mass_flow
    p[..., I_M0] = m_start
    p[..., I_T0] = t_start
    p[..., I_KA] = 0.5 * rho0 * area
    p[..., I_A] = A
    p[..., I_B] = B
    p[..., I_CAE] = cae
    p[..., I_SAE] = sae
    p[..., I_G] = g
    p[..., I_ELL] = ell
    p[..., I_Z0] = z_ref
    p[..., I_X0] = x_ref
    p[..., I_AL] = alpha_deg * _RADIANS  # math.radians' operation
    p[..., I_AE] = (alpha_deg + eps_deg) * _RADIANS
    p[..., I_CD] = cd
    p[..., I_CL] = cl
    if getattr(env, "round", False):
        p[..., I_MU], p[..., I_RAD], p[..., I_OM] = env.mu, env.radius, env.rotation_rate
    if needs_air(env, engine):
        p[..., I_ATM] = 2.0 if env.us76 else 1.0
        p[..., I_XA] = np.where(np.asarray(thrust) > 0.0, engine.exit_area, 0.0)
        if env.us76:  # the layers' table, which the step loop switches from
            p[..., I_KA] = 0.5 * area  # the layer's density factor is its density
            table = US76_TABLE.ravel()
            p = np.concatenate([p, np.broadcast_to(table, shape + table.shape)], axis=-1)
            for row in p.reshape(-1, p.shape[-1]):  # (views: each point's row in place)
                set_layer(row, _NO_EVENTS, layer_index(z_ref))
        else:  # eq (4b)'s density; the pressure p0 at z0 falls with it
            p[..., I_RB], p[..., I_PA] = 1.0, p[..., I_XA] * env.p0
    if engine.varies:
        p[..., I_VARY] = 1.0
        p[..., I_DT] = engine.thrust_rate
        p[..., I_DC] = engine.mass_flow_rate
        p[..., I_DAL] = math.radians(engine.alpha_deg_rate)
        p[..., I_DAE] = math.radians(engine.alpha_deg_rate + engine.eps_deg_rate)
    flowing = np.asarray(mass_flow > 0.0)
    if flowing.all():
        # (squares as products: a Python float's x ** 2 is the C library's pow, which can be an
        # ulp off numpy's x * x -- products keep a scalar packing and an array's the same bits)
        b = m_start * thrust / (mass_flow * mass_flow * ell)
        f = rho0 * area * ell / (2.0 * m_start)
        p[..., I_VSTAR] = mass_flow * ell / m_start
        p[..., I_AW] = m_start * m_start * g / (mass_flow * mass_flow * ell)
        p[..., I_B11], p[..., I_B12], p[..., I_B21], p[..., I_B22] = \
            b * cae, -b * sae, b * sae, b * cae
        p[..., I_F11], p[..., I_F12], p[..., I_F21], p[..., I_F22] = f * A, f * B, -f * B, f * A
    elif flowing.any():
        raise ValueError("pack_arc: points with and without a mass flow in one call")
    return p


#: ``math.radians(x)`` is ``x * (pi / 180)``, this very double.
_RADIANS = math.pi / 180.0


def cos_sin_deg_each(angle_deg):
    """:func:`gravturn.model.cos_sin_deg` of an angle, or of each element of an array (each
    distinct value once)."""
    if np.ndim(angle_deg) == 0:
        return cos_sin_deg(angle_deg)
    values, where = np.unique(angle_deg, return_inverse=True)
    cs = np.array([cos_sin_deg(float(a)) for a in values])
    shape = np.shape(angle_deg)
    return cs[where, 0].reshape(shape), cs[where, 1].reshape(shape)


def needs_air(env, engine: ArcEngine) -> bool:
    """The arc needs the kernels of the layered atmosphere: the standard atmosphere, or thrust
    against ambient pressure (an exit area, while the engine burns)."""
    burning = np.asarray(engine.thrust) > 0.0
    nozzle = np.asarray(engine.exit_area) != 0.0  # (one value, or one a point of a sweep)
    if nozzle.any() and (not nozzle.all() or burning.any() and not burning.all()):
        # (one kernel for all the points)
        raise ValueError("needs_air: points with and without thrust against an exit area")
    return bool(getattr(env, "us76", False) or (nozzle.all() and burning.all()))


def _layer_table() -> np.ndarray:
    """The standard atmosphere's layers as the rows of :data:`gravturn.layout.L_COLUMNS`
    numbers an arc's parameters carry (a missing boundary at ``NO_BOUNDARY``)."""
    rows = []
    for lay in US76_LAYERS:
        row = np.zeros(L_COLUMNS)
        row[L_ZLO] = max(lay.z_lo, -NO_BOUNDARY)
        row[L_ZHI] = min(lay.z_hi, NO_BOUNDARY)
        row[L_RB], row[L_HB], row[L_ZB] = lay.rho_base, lay.h_base, lay.z_base
        row[L_K1], row[L_K2], row[L_LA] = lay.k1, lay.k2, lay.a
        row[L_ER], row[L_PB] = lay.e_rho, lay.p_base
        rows.append(row)
    return np.array(rows)


#: The table of the standard atmosphere's layers (:func:`_layer_table`).
US76_TABLE = _layer_table()
#: An empty event table (the layer's slots set without switching events to move).
_NO_EVENTS = np.zeros((0, EV_COLUMNS))


def thrust_loss(prm: np.ndarray, z: float) -> float:
    """The thrust an arc loses to the ambient pressure at altitude ``z`` (``exit_area p(z)``,
    as the kernels expand it: :func:`air_ratios`, in the layer of ``z``); 0 without an exit
    area."""
    if prm[I_XA] == 0.0:
        return 0.0
    return float(air_ratios(z, layered_prm(prm, z))[1])


def thrust_losses(P: np.ndarray, z: np.ndarray) -> np.ndarray:
    """:func:`thrust_loss` of every row of packed parameters ``P`` at its altitude ``z``: the
    same numbers, the layers found at once."""
    out = np.zeros(P.shape[0])
    rows = np.flatnonzero(P[:, I_XA] != 0.0)
    if rows.size == 0:
        return out
    zs = np.broadcast_to(np.asarray(z, dtype=float), out.shape)[rows]
    Q = P[rows].copy()  # (each in the layer of its z, as layered_prm)
    layered = np.flatnonzero(Q[:, I_ATM] == 2.0)
    for j, i in zip(layered.tolist(), layer_indices(zs[layered], True).tolist()):
        set_layer(Q[j], _NO_EVENTS, i)
    out[rows] = [float(air_ratios(zj, q)[1]) for zj, q in zip(zs.tolist(), Q)]
    return out


def layered_prm(prm: np.ndarray, z: float) -> np.ndarray:
    """The packed ``prm`` of an arc at the altitude ``z``: in the standard atmosphere a copy in
    the layer of ``z`` (what the step loop switches to there), else ``prm`` itself -- what a
    right-hand side or air evaluated at one point takes."""
    if prm[I_ATM] != 2.0:
        return prm
    p = np.array(prm, dtype=float)
    set_layer(p, _NO_EVENTS, layer_index(z))
    return p


def mass_of(prm, t):
    """Mass ``m0 - c (t - t0)`` of an arc, eq (2b), at time(s) ``t`` (less ``c' (t - t0)^2/2``
    on an arc of a linear flow schedule); ``prm`` is one packed vector or a stack of them (one
    row per ``t``)."""
    if prm.ndim == 1:  # (plain indexing: ~15x faster than a 0-d view's arithmetic)
        s = t - prm[I_T0]
        return prm[I_M0] - (prm[I_C] + 0.5 * prm[I_DC] * s) * s
    s = t - prm[..., I_T0]
    return prm[..., I_M0] - (prm[..., I_C] + 0.5 * prm[..., I_DC] * s) * s


@kernel
def engine_at(prm, t):
    """``(T, A, B, cos(ae), sin(ae))`` of an arc at time ``t``: the packed constants, or on an
    arc of a linear schedule their values at ``t`` (eq 3b with alpha(t), ae = alpha + eps)."""
    if prm[I_VARY] == 0.0:
        return prm[I_T], prm[I_A], prm[I_B], prm[I_CAE], prm[I_SAE]
    s = t - prm[I_T0]
    al = prm[I_AL] + prm[I_DAL] * s
    ae = prm[I_AE] + prm[I_DAE] * s
    ca, sa = math.cos(al), math.sin(al)
    return (prm[I_T] + prm[I_DT] * s, prm[I_CD] * ca + prm[I_CL] * sa,
            prm[I_CL] * ca - prm[I_CD] * sa, math.cos(ae), math.sin(ae))


def with_gamma_star(prm: np.ndarray, gamma_star: float) -> np.ndarray:
    """A copy of ``prm`` with the direction of the start from rest (rad); exact at 90 deg."""
    p = prm.copy()
    c, s = math.cos(gamma_star), math.sin(gamma_star)
    if abs(c) < 1e-15:  # vertical: keep u identically zero
        c, s = 0.0, math.copysign(1.0, s)
    p[I_GSTAR], p[I_GCOS], p[I_GSIN] = gamma_star, c, s
    return p


@kernel
def air_ratios(z, prm):
    """The density ratio ``rho/rho_ref`` (``kA = rho_ref S/2``) and the thrust lost to the
    ambient pressure at altitude ``z``, as the kernels expand them
    (:mod:`gravturn.series.formulations`): eq (4b) and none for the paper's air
    (``prm[I_ATM]`` 0), eq (4b) and ``pa rho/rho0`` for the exponential atmosphere with an
    exit area (1), the layer's ``rb e`` and ``pa e T/T_b`` in the standard atmosphere (2)."""
    if prm[I_ATM] != 2.0:
        ratio = math.exp(-(z - prm[I_Z0]) / prm[I_ELL])
        return ratio, (prm[I_PA] * ratio if prm[I_ATM] == 1.0 else 0.0)
    dh = US76_R0 * z / (US76_R0 + z) - prm[I_HB]
    lin = 1.0 + prm[I_LA] * dh
    e = math.exp(-(prm[I_K1] * dh) - prm[I_K2] * (z - prm[I_ZB]) + prm[I_ER] * math.log(lin))
    return prm[I_RB] * e, prm[I_PA] * (e * lin)
