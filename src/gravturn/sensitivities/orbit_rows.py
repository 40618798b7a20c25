"""The orbit rows of the sensitivities on a round earth: the total derivatives of the
:data:`~gravturn.trajectory.ORBIT_QUANTITIES` (``speed_inertial``, ``gamma_inertial_deg``,
``apoapsis_alt``, ``periapsis_alt``, ``energy``) of a state, appended below the rows of
:data:`~.endpoint.QUANTITIES` at the end and at every event.

The orbit formulas are written once, :func:`gravturn.trajectory.state.orbit_formulas`; here
they are built as :mod:`gravturn.engine` expressions in the state ``z, u, w`` and the earth's
``mu, R, om``, and differentiated by :func:`gravturn.engine.derivatives.jacobian`: the
partials ``P`` (4 x 6) of ``(u_i, E, z_p, z_a)`` with respect to ``(z, u, w, mu, R, om)``.  A
quantity ``q`` of the end state ``y(p)`` over the earth ``(mu, R, om)(p)`` has the total
derivative::

    dq/dp = P_z dz/dp + P_u du/dp + P_w dw/dp + P_mu dmu/dp + P_R dR/dp + P_om dom/dp

with ``dy/dp`` the state's total derivatives (the keys' effect through the flight and the
motion of the end) and ``dmu/dp, dR/dp, dom/dp`` the keys' direct ones (1 for the key
``environment.mu`` on ``mu``, 0 elsewhere): the earth enters the formulas directly, not only
through the state.  The inertial speed and path angle are those of the vector ``(u_i, w)``:
``dv_i = (u_i du_i + w dw)/v_i``, ``dgamma_i = (u_i dw - w du_i)/v_i^2`` (in degrees).

Where the formulas have no derivative the row is nan, by rule: the apoapsis of an escape
orbit (``E >= 0``: ``apoapsis_alt`` is inf) and both apsides of an orbit circular to rounding
(``e = 0``: the apsides swap there, ``de = dX/(2e)`` of ``X = e^2`` unbounded);
:func:`orbit_warnings` names them (``SensitivityResult.warnings``).
"""

from __future__ import annotations

import functools
import math

import numpy as np

from ..engine.derivatives import jacobian
from ..engine.expr import Expr, evaluate, evaluator, params, sqrt, state
from ..layout import I_MU, I_OM, I_RAD
from ..trajectory.state import ORBIT_QUANTITIES, orbit_formulas

__all__ = ["ORBIT_ROWS", "EARTH_PARAMS", "orbit_partials", "orbit_block", "orbit_block2",
           "speed_angle_second", "with_orbit", "orbit_warnings"]

#: The orbit quantities, in the rows below :data:`~.endpoint.QUANTITIES` on a round earth.
ORBIT_ROWS = tuple(ORBIT_QUANTITIES)
#: The earth's parameters in the kernels' names (``environment.mu``, ``radius``,
#: ``rotation_rate``), the columns of the direct derivatives ``d_earth``.
EARTH_PARAMS = ("mu", "R", "om")
_LEAVES = ("z", "u", "w") + EARTH_PARAMS
_DEG = 180.0 / math.pi


@functools.lru_cache(maxsize=1)
def _orbit_expr() -> tuple[tuple[Expr, ...], tuple[tuple[Expr, ...], ...]]:
    """The engine's expressions of ``(u_i, E, z_p, z_a)`` (:func:`orbit_formulas`) and their
    partials with respect to ``(z, u, w, mu, R, om)``, built once."""
    z, u, w = state("z u w")
    mu, R, om = params("mu R om")
    roots = orbit_formulas(mu, R, om, z, u, w, sqrt)
    return roots, jacobian(roots, (z, u, w, mu, R, om))


def _value(e: Expr, at: dict[str, float]) -> float:
    """``e`` at ``at``; nan where it has none (a division by zero or the square root of a
    negative number: the apsides of a circular orbit, the apoapsis at ``E = 0``)."""
    try:
        return evaluate(e, at)
    except (ZeroDivisionError, ValueError, OverflowError):
        return math.nan


@functools.lru_cache(maxsize=1)
def _orbit_evaluator():
    """``(the expressions, their generated function)``: ``(u_i, E)`` of :func:`_orbit_expr`
    then its partials row by row, as one function of ``(z, u, w, mu, R, om)``
    (:func:`gravturn.engine.expr.evaluator`)."""
    roots, jac = _orbit_expr()
    exprs = roots[:2] + tuple(e for row in jac for e in row)
    return exprs, evaluator(exprs, _LEAVES)


def _values(at: tuple, made: tuple) -> tuple:
    """The values of the expressions at the leaves' values ``at`` (:data:`_LEAVES`' order)
    by their generated function (``made = (exprs, function)``, one pass), or, where it raises
    (an expression without a value), each by :func:`_value` (nan there)."""
    exprs, fast = made
    try:
        return fast(*at)
    except (ZeroDivisionError, ValueError, OverflowError):
        where = dict(zip(_LEAVES, at))
        return tuple(_value(e, where) for e in exprs)


def _leaf_values(earth: tuple[float, float, float], y: np.ndarray) -> tuple:
    """The values of :data:`_LEAVES`, ``(z, u, w, mu, R, om)``, at the state ``y = (x, z, u,
    w)`` over ``earth``."""
    return (float(y[1]), float(y[2]), float(y[3])) + tuple(float(v) for v in earth)


def orbit_partials(earth: tuple[float, float, float], y: np.ndarray
                   ) -> tuple[float, np.ndarray]:
    """``(u_i, P)`` at the state ``y = (x, z, u, w)`` over ``earth = (mu, R, om)``: the
    inertial horizontal velocity and ``P[i, j]``, the partial derivative of ``(u_i, E, z_p,
    z_a)[i]`` with respect to ``(z, u, w, mu, R, om)[j]``; the row of ``z_a`` nan on an
    escape orbit (``E >= 0``)."""
    v = _values(_leaf_values(earth, y), _orbit_evaluator())
    P = np.array(v[2:]).reshape(4, len(_LEAVES))
    if not v[1] < 0.0:  # E >= 0: no apoapsis
        P[3] = math.nan
    return v[0], P


def orbit_block(y: np.ndarray, dy: np.ndarray, earth: tuple[float, float, float],
                d_earth: np.ndarray) -> np.ndarray:
    """The rows of :data:`ORBIT_ROWS` (5 x k): the total derivatives of the orbit quantities
    at the state ``y`` of total derivatives ``dy`` (4 x k) over ``earth = (mu, R, om)``,
    whose direct derivatives with respect to the keys are ``d_earth`` (3 x k; module
    docstring)."""
    ui, P = orbit_partials(earth, y)
    D = np.concatenate((dy[1:4], d_earth))  # (z, u, w, mu, R, om) by the keys
    w = float(y[3])
    v2 = ui * ui + w * w
    out = np.empty((5, D.shape[1]))
    with np.errstate(invalid="ignore"):  # (a nan row stays nan)
        dui, dE, dzp, dza = P @ D
    out[0] = (ui * dui + w * dy[3]) / math.sqrt(v2)
    out[1] = (ui * dy[3] - w * dui) / v2 * _DEG
    out[2], out[3], out[4] = dza, dzp, dE
    return out


@functools.lru_cache(maxsize=1)
def _orbit_hessians() -> tuple[tuple[tuple[Expr, ...], ...], ...]:
    """The second partials of ``(u_i, E, z_p, z_a)`` with respect to ``(z, u, w, mu, R,
    om)``: ``[i][j][k]``, built once from the first (:func:`_orbit_expr`)."""
    _, jac = _orbit_expr()
    z, u, w = state("z u w")
    mu, R, om = params("mu R om")
    leaves = (z, u, w, mu, R, om)
    return tuple(jacobian(row, leaves) for row in jac)


def orbit_block2(y: np.ndarray, dy: np.ndarray, d2y: np.ndarray,
                 earth: tuple[float, float, float], d_earth: np.ndarray) -> np.ndarray:
    """The second derivatives (5 x k x k) of the orbit quantities of :data:`ORBIT_ROWS` at the
    state ``y`` of total first and second derivatives ``dy`` (4 x k), ``d2y`` (4 x k x k)
    over ``earth``, whose direct first derivatives are ``d_earth`` (3 x k; the earth keys
    move the earth linearly: no second ones).  For each formula ``g`` of ``(u_i, E, z_p,
    z_a)``: ``d2g = D^T G D + P d2D``, ``G`` its second partials; the inertial speed and path
    angle by the chain rule of ``(u_i, w)`` (as the plain speed and path angle); nan where
    :func:`orbit_partials` has nan (an escape orbit's apoapsis, a circular orbit's apsides)."""
    ui, P = orbit_partials(earth, y)
    D = np.vstack([dy[1:4], d_earth])  # (z, u, w, mu, R, om) by the keys
    d2D = np.concatenate([d2y[1:4], np.zeros((3,) + d2y.shape[1:])])
    n = len(_LEAVES)
    H = np.array(_values(_leaf_values(earth, y), _hessian_evaluator())).reshape(4, n, n)
    H[np.isnan(P).any(axis=1)] = math.nan  # (a formula without first partials: none)
    with np.errstate(invalid="ignore"):
        g2 = [D.T @ H[i] @ D + np.einsum("l,lab->ab", P[i], d2D) for i in range(4)]
        speed, gamma = speed_angle_second((ui, float(y[3])), (P[0] @ D, dy[3]),
                                          (g2[0], d2y[3]))
    return np.stack([speed, gamma, g2[3], g2[2], g2[1]])


@functools.lru_cache(maxsize=1)
def _hessian_evaluator():
    """``(the expressions, their generated function)``: the second partials of
    :func:`_orbit_hessians`, formula by formula and row by row, as one function of ``(z, u,
    w, mu, R, om)``."""
    exprs = tuple(e for Hi in _orbit_hessians() for row in Hi for e in row)
    return exprs, evaluator(exprs, _LEAVES)


def speed_angle_second(v: tuple, dv: tuple, d2v: tuple) -> tuple[np.ndarray, np.ndarray]:
    """The second derivatives (k x k each) of the speed ``sqrt(u^2 + w^2)`` and the path angle
    ``atan2(w, u)`` (deg) of a velocity ``v = (u, w)`` from its first derivatives ``dv =
    (du, dw)`` (k each) and second ``d2v = (d2u, d2w)`` (k x k each), by the chain rule: the
    ground-relative velocity's (:mod:`.second`) and the inertial one's."""
    (u, w), (du, dw), (d2u, d2w) = v, dv, d2v
    v2 = u * u + w * w
    sp = math.sqrt(v2)
    vd = u * du + w * dw  # v dv
    speed = (np.outer(du, du) + np.outer(dw, dw) + u * d2u + w * d2w) / sp \
        - np.outer(vd, vd) / sp ** 3
    num = u * dw - w * du  # v^2 dgamma
    dnum = np.outer(du, dw) - np.outer(dw, du) + u * d2w - w * d2u  # d(num)_a/dk_b, [a, b]
    return speed, (dnum.T / v2 - 2.0 * np.outer(num, vd) / v2 ** 2) * _DEG


def with_orbit(rows: np.ndarray, y: np.ndarray, dy: np.ndarray, prm: np.ndarray,
               d_earth: np.ndarray) -> np.ndarray:
    """``rows`` (those of :data:`~.endpoint.QUANTITIES`) with the :func:`orbit_block` below
    them on the round earth of the packed parameters ``prm`` (its ``mu`` not 0); ``rows``
    unchanged on a flat one."""
    if not prm[I_MU]:
        return rows
    earth = (float(prm[I_MU]), float(prm[I_RAD]), float(prm[I_OM]))
    return np.vstack([rows, orbit_block(y, dy, earth, d_earth)])


def orbit_warnings(where: str, values: dict[str, float], rows: dict[str, np.ndarray]
                   ) -> list[str]:
    """The lines that say why an orbit row has nan derivatives at ``where`` (``"the end"``,
    an event), from the quantities' ``values`` and their derivative ``rows`` there: an
    escape orbit's apoapsis, a circular orbit's apsides (module docstring)."""
    out = []
    if values["energy"] >= 0.0:
        out.append(f"at {where} the orbit escapes (energy {values['energy']:.6g} J/kg >= 0): "
                   f"apoapsis_alt is inf and its derivatives are nan")
    elif np.isnan(rows["periapsis_alt"]).any() or np.isnan(rows["apoapsis_alt"]).any():
        out.append(f"at {where} the orbit is circular to rounding: apoapsis_alt and "
                   f"periapsis_alt are not differentiable there (they swap), their "
                   f"derivatives are nan")
    return out
