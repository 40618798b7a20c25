"""Second derivatives of the end of a flight (``gt.sensitivity(..., order=2)``): the
second-order variational equations in method III's series kernel, and the total second
derivatives of the end quantities, with the second-order motion of the end time.

The kernel is the variational system of method III's first-order variational system
(:func:`gravturn.series.kernels.second_variational_kernel_address`), which carries, at fixed
time, ``Y = y``, ``S_i = dy/dq_i`` and ``H_ij = d^2y/dq_i dq_j`` for the kernel's quantities
``q`` (parameters and initial values).  With ``Q = dq/dk`` and ``R = d^2q/dk dk`` the chain
rule from the case keys ``k`` (:func:`second_internal`), at the end ``tau(k)`` of the flight::

    Y_a  = S Q_a,                 Y_ab = H[Q_a, Q_b] + S R_ab,          Y_ta = S' Q_a
    dy/dk_a      = Y_a + f tau_a
    d2y/dk_a dk_b = Y_ab + Y_ta tau_b + Y_tb tau_a + f' tau_a tau_b + f tau_ab

(``f = y'``, ``f' = y''`` along the flight, ``S'`` the sensitivities' time derivative, all read
off the first-order kernel's coefficients at the end); the burn time ``tau = m_p/c`` has
``tau_cc = 2 m_p/c^3``, ``tau_{c m_p} = -1/c^2``; at the ground, ``z(tau) = 0`` differentiated
twice gives ``tau_ab = -(Y_ab + Y_ta tau_b + Y_tb tau_a + f' tau_a tau_b)_z / f_z``.  The
speed, the path angle and the mass follow by the chain rule of their formulas
(docs/theory.md, "Second derivatives").  The functions below serve one arc of a flight of
several too (:mod:`.second_arcs`).
"""

from __future__ import annotations

import functools
import math
from typing import Sequence

import numpy as np

from ..model import Case, Event, cos_sin_deg
from ..prepared import PreparedRun
from ..series import continuation as cont
from ..series import warmup
from ..series.kernels import (coefficients_by, second_variational_kernel_address,
                              variational_kernel_address)
from ..layout import I_C, I_MU, I_OM, I_RAD
from ..series.formulations import FORMULATIONS, ROUND
from .endpoint import end_row, end_rows, key_matrix, on_ground, variational_of
from ..series import event_functions
from .event_sensitivity import GROUND_ROW, event_table, row_function, row_gradient
from .keys import KeyChain
from .orbit_rows import EARTH_PARAMS, orbit_block2, speed_angle_second, with_orbit

__all__ = ["RATES_ORDER", "second_internal", "end_hessian", "end_rates", "fly_second", "ground_motion",
           "moved_end", "pair_tensor", "second_rows", "launch_pairs", "body_pairs", "burn_pairs",
           "indexed", "second_system", "second_blocks"]

_DEG = math.pi / 180.0
#: The order of the first-order variational kernel that gives the rates at an end or a layer
#: boundary (:func:`end_rates`, :func:`.second_layers.saltation2`): 2, whatever the flight's.
RATES_ORDER = 2


@functools.lru_cache(maxsize=32)
def second_system(code: int, wrt: tuple[str, ...]):
    """The first-order variational system of method III's formulation ``code`` and its own
    variational system (the paper's air on either earth: :func:`~.endpoint.variational_of`)."""
    from ..engine.variational import variational
    v1 = variational_of(wrt) if code in (cont.METHOD_III, ROUND) else \
        variational(FORMULATIONS[code](), wrt)
    return v1, variational(v1.system, wrt)


def second_internal(case: Case, names: Sequence[str]) -> tuple[dict, dict]:
    """The second derivatives of the kernel's quantities with respect to pairs of the case
    keys ``names`` (canonical names, :func:`gravturn.sensitivities.keys.check_wrt`):
    ``{(a, b): ((quantity, value), ...)}`` for the key indices ``a <= b`` (the packing's
    products: the launch velocity's polar form, :func:`launch_pairs`, and the body's,
    :func:`body_pairs`), and the burn time's ``{(a, b): d^2 tau/dk_a dk_b}``."""
    v = case.vehicle
    pairs = launch_pairs(case.launch)
    pairs.update(body_pairs(_VEHICLE_KEYS, (v.cd, v.cl), (v.alpha_deg, v.eps_deg)))
    return indexed(pairs, names), indexed(burn_pairs("vehicle.", v), names)


#: The keys of the one stage's body quantities (:func:`body_pairs`).
_VEHICLE_KEYS = {"area": ("vehicle.area",), "cd": ("vehicle.cd",), "cl": ("vehicle.cl",),
                 "alpha": ("vehicle.alpha_deg",), "eps": ("vehicle.eps_deg",)}


def launch_pairs(la) -> dict:
    """``{(key, key): ((state, value), ...)}``: the second derivatives of the launch velocity
    ``u0 = V cos gamma``, ``w0 = V sin gamma`` of the launch ``la`` in its polar keys."""
    V = la.speed
    return {("launch.speed", "launch.gamma_deg"): (("u", -la.w0 / V * _DEG),
                                                   ("w", la.u0 / V * _DEG)),
            ("launch.gamma_deg", "launch.gamma_deg"): (("u", -la.u0 * _DEG ** 2),
                                                       ("w", -la.w0 * _DEG ** 2))}


def body_pairs(keys: dict, coefficients: tuple, attitude: tuple) -> dict:
    """``{(key, key): ((quantity, value), ...)}``: the second derivatives of an arc's packed
    ``kA = rho0 S/2``, ``A, B`` of eq (3b) at ``alpha`` and ``cos``, ``sin`` of ``alpha +
    eps`` for the body's ``coefficients = (cd, cl)`` and ``attitude = (alpha_deg,
    eps_deg)``; ``keys``: the key names that move each of ``area``, ``cd``, ``cl``,
    ``alpha``, ``eps`` (one per unit; a coast's value may be its own or the stage's)."""
    (cd, cl), (alpha, eps) = coefficients, attitude
    ca, sa = cos_sin_deg(alpha)
    cae, sae = cos_sin_deg(alpha + eps)
    A, B = cd * ca + cl * sa, cl * ca - cd * sa
    attitude2 = (("cae", -cae * _DEG ** 2), ("sae", -sae * _DEG ** 2))
    table = (("area", "rho0", (("kA", 0.5),)),
             ("cd", "alpha", (("A", -sa * _DEG), ("B", -ca * _DEG))),
             ("cl", "alpha", (("A", ca * _DEG), ("B", -sa * _DEG))),
             ("alpha", "alpha", (("A", -A * _DEG ** 2), ("B", -B * _DEG ** 2)) + attitude2),
             ("alpha", "eps", attitude2), ("eps", "eps", attitude2))
    keys = dict(keys, rho0=("environment.rho0",))
    return {(k1, k2): entries for q1, q2, entries in table
            for k1 in keys[q1] for k2 in keys[q2]}


def burn_pairs(prefix: str, vehicle) -> dict:
    """``{(key, key): d^2 tau/dk dk}`` of the burn time ``tau = m_p/c`` of ``vehicle``, its
    keys named ``prefix + "mass_flow"``, ``prefix + "propellant_mass"``."""
    c, mp = vehicle.mass_flow, vehicle.propellant_mass
    return {(prefix + "mass_flow", prefix + "mass_flow"): 2.0 * mp / c ** 3,
            (prefix + "mass_flow", prefix + "propellant_mass"): -1.0 / c ** 2}


def indexed(table: dict, names: Sequence[str]) -> dict:
    """``table`` (keyed by pairs of key names, either order) keyed by the index pairs ``(a,
    b)``, ``a <= b``, of ``names``."""
    out = {}
    for a in range(len(names)):
        for b in range(a, len(names)):
            pair = (names[a], names[b])
            got = table.get(pair, table.get(pair[::-1]))
            if got is not None:
                out[(a, b)] = got
    return out


def _fly(run: PreparedRun, wrt: tuple[str, ...], events: Sequence[Event]):
    """The flight of ``run`` with its first and second sensitivities to ``wrt`` and the
    ``events`` (the case's and the caller's; none: the run's own table): ``(row, tau, Y1, S,
    H)`` of :func:`fly_second`, ``row`` the terminal event's (-1: burn-out)."""
    evt = event_table(events, run.prm) if events else run.events
    flown = fly_second(_code(run), run.order, (run.y_a, run.prm, run.job, evt), wrt)
    return (flown[6],) + flown[1:5]


def fly_second(code: int, order: int, start: tuple, wrt: tuple[str, ...]) -> tuple:
    """A flight (an arc) by the second-order variational kernel of formulation ``code``
    (method III on either earth) at ``order``, from ``start = (y0, prm, job, events)``: the
    state, the packed parameters, the step loop's job and event table.  Returns ``(ground,
    tau, Y1, S, H, steps)``: whether the ground ended it, the (local) time at its end, the
    first-order augmented state there (``y`` and the ``S_i``), ``S[:, i] = dy/dq_i`` and
    ``H[:, i, j] = d^2y/dq_i dq_j`` for the quantities ``q = wrt``, the steps taken and the
    event-table row of the terminal event that ended it (-1: the arc's end,
    :func:`~.endpoint.end_row`)."""
    y_a, prm, job, events = start
    v1, v2 = second_system(code, wrt)
    n = len(wrt)
    kernel = second_variational_kernel_address(code, order, wrt)
    warmup.state_loop(order)
    y0 = v2.initial_state(v1.initial_state(y_a))
    st, steps, _, tau, y, EVR = cont.propagate_state(kernel, cont.METHOD_III, y0, prm, job,
                                                     events)
    ground = on_ground(st, steps, EVR)
    return (ground, float(tau)) + second_blocks((v1, v2), y, n) + (
        int(steps), end_row(st, steps, EVR))


def second_blocks(systems: tuple, y: np.ndarray, n: int) -> tuple:
    """``(Y1, S, H)`` of the second-order augmented state ``y`` of ``systems = (v1, v2)``
    (:func:`second_system`) for ``n`` quantities: the first-order augmented state, ``S[:, i]
    = dy/dq_i``, ``H[:, i, j] = d^2y/dq_i dq_j``."""
    v1, v2 = systems
    n1 = len(v1.system.state)
    S = np.column_stack([y[list(v1.rows(i))] for i in range(n)])
    H = np.empty((4, n, n))
    for j in range(n):
        block = y[list(v2.rows(j))]  # d(first-order state)/d(wrt[j])
        for i in range(n):
            H[:, i, j] = block[list(v1.rows(i))]
    # d(S_i)/dq_j and d(S_j)/dq_i are the same second derivative by two recurrences, equal
    # to rounding: their mean, symmetric to the bit
    return np.array(y[:n1]), S, 0.5 * (H + H.transpose(0, 2, 1))


def _rates(run: PreparedRun, wrt: tuple[str, ...], tau: float, Y1: np.ndarray):
    """:func:`end_rates` of the flight of ``run``."""
    return end_rates((_code(run), run.order, run.prm), wrt, tau, Y1)


def end_rates(how: tuple, wrt: tuple[str, ...], tau: float, Y1: np.ndarray) -> tuple:
    """``(f, f', S')`` at the (local) time ``tau`` of the first-order augmented state ``Y1``
    of a flight by ``how = (code, order, prm)``: the state's first and second time
    derivatives and the sensitivities' first, from the first-order kernel's coefficients
    there (order 1: the derivative; order 2: half the second).  The kernel is the one of
    order 2 whatever the flight's: a coefficient of order n is the same operations on the
    same lower ones at any order the kernel is generated for (order 15 of the first-order
    system of 12 quantities: 7 s to compile, order 2 a fraction of a second)."""
    code, _order, prm = how
    kernel = variational_kernel_address(code, RATES_ORDER, wrt)
    C = coefficients_by(kernel, tau, Y1, RATES_ORDER, prm, len(Y1))
    n = len(wrt)
    St = np.column_stack([C[4 * (1 + i):4 * (2 + i), 1] for i in range(n)])
    return C[:4, 1].copy(), 2.0 * C[:4, 2], St


def _code(run: PreparedRun) -> int:
    """Method III's formulation on the earth of ``run`` (the same state rows either way)."""
    return ROUND if run.prm[I_MU] else cont.METHOD_III


def pair_tensor(pairs: dict, index: dict, shape: tuple) -> np.ndarray:
    """The symmetric array of the second derivatives ``pairs`` (``{(a, b): ((name, value),
    ...)}``, ``index``: name -> row), shape ``(rows, nk, nk)``."""
    R = np.zeros(shape)
    for (a, b), entries in pairs.items():
        for name, value in entries:
            R[index[name], a, b] += value
            if a != b:
                R[index[name], b, a] += value
    return R


def end_hessian(run: PreparedRun, case: Case, chains: Sequence[KeyChain],
                names: Sequence[str], wrt: tuple[str, ...], events: Sequence[Event] = ()
                ) -> tuple[int, np.ndarray, np.ndarray]:
    """The end of the flight of ``run`` (method III, one stage, a regular start) with
    ``events`` (the case's and the caller's) and the total first and second derivatives of
    :data:`~.endpoint.QUANTITIES` with respect to the keys of ``chains`` (module docstring).

    Returns
    -------
    row : int
        The event-table row of the terminal event that ended the flight (the ground's,
        :data:`~.event_sensitivity.GROUND_ROW`, or an event's; -1: burn-out).
    jacobian : ndarray, shape (nq, nk)
        ``nq`` the quantities: :data:`~.endpoint.QUANTITIES`, on a round earth and the
        orbit's (:data:`~.orbit_rows.ORBIT_ROWS`).
    hessian : ndarray, shape (nq, nk, nk)
        ``hessian[q, a, b] = d^2 quantity / dk_a dk_b`` (symmetric in ``a, b``).
    """
    nk = len(chains)
    internal, tau2 = second_internal(case, names)
    if not wrt:  # no kernel quantity moves: only the end time and the launch time may
        wrt = ("T",)
    row_end, tau, Y1, S, H = _fly(run, wrt, events)
    ground = row_end == GROUND_ROW
    y = Y1[:4]
    f, f2, St = _rates(run, wrt, tau, Y1)
    Q = key_matrix(chains, wrt)
    R = pair_tensor(internal, {q: i for i, q in enumerate(wrt)}, (len(wrt), nk, nk))
    Yk = S @ Q
    Ykk = np.einsum("rij,ia,jb->rab", H, Q, Q) + np.einsum("ri,iab->rab", S, R)
    Ytk = St @ Q
    fixed = (Yk, Ykk, Ytk)
    if ground:
        ta, tab = ground_motion(fixed, f, f2)
    elif row_end >= 0:  # a terminal event of the case or the caller's
        ta, tab = event_motion(event_function(events, row_end, y), fixed, (f, f2))
    else:
        ta = np.array([ch.burn for ch in chains])
        tab = pair_tensor({k: (("tau", v),) for k, v in tau2.items()}, {"tau": 0},
                          (1, nk, nk))[0]
    dy, d2y = moved_end(fixed, (f, f2), ta, tab)
    row = {q: i for i, q in enumerate(wrt)}
    zero = np.zeros(nk)
    d_m0 = Q[row["m0"]] if "m0" in row else zero
    d_c = Q[row["c"]] if "c" in row else zero
    c = float(run.prm[I_C])
    start = np.array([ch.start for ch in chains])
    jac = end_rows(start + ta, y, dy, d_m0 - tau * d_c - c * ta)
    hess = second_rows(tab, y, dy, d2y, -(np.outer(d_c, ta) + np.outer(ta, d_c)) - c * tab)
    if run.prm[I_MU]:  # a round earth: the orbit quantities' rows below (.orbit_rows)
        d_earth = np.array([Q[row[p]] if p in row else zero for p in EARTH_PARAMS])
        jac = with_orbit(jac, y, dy, run.prm, d_earth)
        earth = (float(run.prm[I_MU]), float(run.prm[I_RAD]), float(run.prm[I_OM]))
        hess = np.concatenate([hess, orbit_block2(y, dy, d2y, earth, d_earth)])
    hess = 0.5 * (hess + hess.transpose(0, 2, 1))  # (sums in two orders)
    return row_end, jac, held(events, row_end, y, hess)


def ground_motion(fixed: tuple, f: np.ndarray, f2: np.ndarray) -> tuple:
    """``(tau_a, tau_ab)``: the first and second derivatives of the time where the ground
    ``z = 0`` ends a flight whose state at a fixed time has the derivatives ``fixed = (Y_a,
    Y_ab, Y_ta)`` (module docstring), ``f``, ``f'`` the state's time derivatives there."""
    Yk, Ykk, Ytk = fixed
    ta = -Yk[1] / f[1]
    tab = -(Ykk[1] + np.outer(Ytk[1], ta) + np.outer(ta, Ytk[1])
            + f2[1] * np.outer(ta, ta)) / f[1]
    return ta, tab


def event_function(events: Sequence[Event], row: int, y: np.ndarray) -> tuple:
    """``(g_y, g_yy)``: the gradient and the Hessian in ``(x, z, u, w)`` of the function of
    the event of table row ``row`` (:func:`~.event_sensitivity.row_function`) at ``y``, by
    the engine's differentiation of the one definition
    (:data:`gravturn.series.event_functions.FUNCTIONS`): the altitude's, the vertical speed's
    and the path angle's (``w cos(level) - u sin(level)``) are linear (``g_yy = 0``).  (Any
    function with the same zeros gives the same event-time derivatives.)"""
    etype, level = row_function(events, row)
    return event_functions.gradient(etype, y, level), event_functions.hessian(etype, y, level)


def event_motion(function: tuple, fixed: tuple, rates: tuple) -> tuple:
    """``(t_a, t_ab)``: the first and second derivatives of the time where an event of
    ``function = (g_y, g_yy)`` (:func:`event_function`) ends a flight whose state at a fixed
    time has the derivatives ``fixed = (Y_a, Y_ab, Y_ta)``, ``rates = (f, f')`` there:
    ``g(y(t_e)) = 0`` differentiated twice, ``t_ab = -(g_y . (Y_ab + Y_ta t_b + Y_tb t_a +
    f' t_a t_b) + g_yy[dy_a, dy_b]) / (g_y . f)``, ``dy_a = Y_a + f t_a`` (docs/theory.md,
    "Second derivatives")."""
    (grad, curv), (Yk, Ykk, Ytk), (f, f2) = function, fixed, rates
    gf = float(grad @ f)
    ta = -(grad @ Yk) / gf
    dy = Yk + np.outer(f, ta)
    inner = (Ykk + np.einsum("ra,b->rab", Ytk, ta) + np.einsum("rb,a->rab", Ytk, ta)
             + np.einsum("r,a,b->rab", f2, ta, ta))
    tab = -(np.einsum("r,rab->ab", grad, inner)
            + np.einsum("rs,ra,sb->ab", curv, dy, dy)) / gf
    return ta, 0.5 * (tab + tab.T)


def held(events: Sequence[Event], row: int, y: np.ndarray, hess: np.ndarray) -> np.ndarray:
    """``hess`` (the second derivatives of the end quantities) with the row of the state
    variable a terminal event of one variable holds fixed -- the altitude on the ground or at
    an altitude event, the vertical speed at an apogee -- exactly 0 (to rounding, it is;
    ``row``: the event table's, -1 none)."""
    if row < 0:
        return hess
    grad = row_gradient(events, row, y)
    if np.count_nonzero(grad) == 1:
        hess[1 + int(np.flatnonzero(grad)[0])] = 0.0
    return hess


def moved_end(fixed: tuple, rates: tuple, ta: np.ndarray, tab: np.ndarray) -> tuple:
    """``(dy/dk_a, d^2y/dk_a dk_b)``: the total derivatives of the state at an end that
    moves by ``ta``, ``tab`` (first, second derivatives) from its derivatives at a fixed time
    ``fixed = (Y_a, Y_ab, Y_ta)`` and the state's time derivatives ``rates = (f, f')``
    (module docstring)."""
    (Yk, Ykk, Ytk), (f, f2) = fixed, rates
    dy = Yk + np.outer(f, ta)
    d2y = (Ykk + np.einsum("ra,b->rab", Ytk, ta) + np.einsum("rb,a->rab", Ytk, ta)
           + np.einsum("r,a,b->rab", f2, ta, ta) + np.einsum("r,ab->rab", f, tab))
    return dy, d2y


def second_rows(d2t, y, dy, d2y, d2mass) -> np.ndarray:
    """The second derivatives of :data:`~.endpoint.QUANTITIES`: the end time's, the state's,
    the speed's and the path angle's (:func:`~.orbit_rows.speed_angle_second`), the mass's."""
    speed, gamma = speed_angle_second((y[2], y[3]), (dy[2], dy[3]), (d2y[2], d2y[3]))
    return np.stack([d2t, d2y[0], d2y[1], d2y[2], d2y[3], speed, gamma, d2mass])
