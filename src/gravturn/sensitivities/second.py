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
(docs/theory.md, "Second derivatives").
"""

from __future__ import annotations

import functools
import math
from typing import Sequence

import numpy as np

from ..model import Case, cos_sin_deg
from ..prepared import PreparedRun
from ..series import continuation as cont
from ..series import warmup
from ..series.kernels import (coefficients_by, second_variational_kernel_address,
                              variational_kernel_address)
from ..layout import I_C, I_MU, I_OM, I_RAD
from ..series.formulations import ROUND
from .endpoint import end_rows, key_matrix, on_ground, variational_of
from .keys import KeyChain
from .orbit_rows import EARTH_PARAMS, orbit_block2, speed_angle_second, with_orbit

__all__ = ["second_internal", "end_hessian"]

_DEG = math.pi / 180.0


@functools.lru_cache(maxsize=32)
def _second_system(wrt: tuple[str, ...]):
    """The first-order variational system of method III and its own variational system."""
    from ..engine.variational import variational
    v1 = variational_of(wrt)
    return v1, variational(v1.system, wrt)


def second_internal(case: Case, names: Sequence[str]) -> tuple[dict, dict]:
    """The second derivatives of the kernel's quantities with respect to pairs of the case
    keys ``names`` (canonical names, :func:`gravturn.sensitivities.keys.check_wrt`):
    ``{(a, b): ((quantity, value), ...)}`` for the key indices ``a <= b`` (the packing's
    products: the launch velocity's polar form, ``kA = rho0 S/2``, ``A, B`` of eq (3b) at
    ``alpha``, ``cos``, ``sin`` of ``alpha + eps``), and the burn time's
    ``{(a, b): d^2 tau/dk_a dk_b}``."""
    v, la = case.vehicle, case.launch
    ca, sa = cos_sin_deg(v.alpha_deg)
    cae, sae = cos_sin_deg(v.alpha_deg + v.eps_deg)
    A, B = v.cd * ca + v.cl * sa, v.cl * ca - v.cd * sa
    V, c, mp = la.speed, v.mass_flow, v.propellant_mass
    attitude2 = (("cae", -cae * _DEG ** 2), ("sae", -sae * _DEG ** 2))
    pairs = {
        ("launch.speed", "launch.gamma_deg"): (("u", -la.w0 / V * _DEG), ("w", la.u0 / V * _DEG)),
        ("launch.gamma_deg", "launch.gamma_deg"): (("u", -la.u0 * _DEG ** 2),
                                                   ("w", -la.w0 * _DEG ** 2)),
        ("vehicle.area", "environment.rho0"): (("kA", 0.5),),
        ("vehicle.cd", "vehicle.alpha_deg"): (("A", -sa * _DEG), ("B", -ca * _DEG)),
        ("vehicle.cl", "vehicle.alpha_deg"): (("A", ca * _DEG), ("B", -sa * _DEG)),
        ("vehicle.alpha_deg", "vehicle.alpha_deg"): (("A", -A * _DEG ** 2),
                                                     ("B", -B * _DEG ** 2)) + attitude2,
        ("vehicle.alpha_deg", "vehicle.eps_deg"): attitude2,
        ("vehicle.eps_deg", "vehicle.eps_deg"): attitude2,
    }
    burn = {("vehicle.mass_flow", "vehicle.mass_flow"): 2.0 * mp / c ** 3,
            ("vehicle.mass_flow", "vehicle.propellant_mass"): -1.0 / c ** 2}
    internal, tau = {}, {}
    for a in range(len(names)):
        for b in range(a, len(names)):
            pair = (names[a], names[b])
            for table, out in ((pairs, internal), (burn, tau)):
                got = table.get(pair, table.get(pair[::-1]))
                if got is not None:
                    out[(a, b)] = got
    return internal, tau


def _fly(run: PreparedRun, wrt: tuple[str, ...]):
    """The flight of ``run`` with its first and second sensitivities to ``wrt``: ``(ground,
    tau, Y1, S, H)``: whether the ground ended it, the time since launch at its end, the
    first-order augmented state there (``y`` and the ``S_i``), ``S[:, i]`` and ``H[:, i,
    j]``."""
    v1, v2 = _second_system(wrt)
    n = len(wrt)
    kernel = second_variational_kernel_address(_code(run), run.order, wrt)
    warmup.state_loop(run.order)
    y0 = v2.initial_state(v1.initial_state(run.y_a))
    st, steps, _, tau, y, EVR = cont.propagate_state(kernel, run.code, y0, run.prm, run.job,
                                                     run.events)
    ground = on_ground(st, steps, EVR)
    n1 = len(v1.system.state)
    S = np.column_stack([y[list(v1.rows(i))] for i in range(n)])
    H = np.empty((4, n, n))
    for j in range(n):
        block = y[list(v2.rows(j))]  # d(first-order state)/d(wrt[j])
        for i in range(n):
            H[:, i, j] = block[list(v1.rows(i))]
    # d(S_i)/dq_j and d(S_j)/dq_i are the same second derivative by two recurrences, equal
    # to rounding: their mean, symmetric to the bit
    return ground, float(tau), np.array(y[:n1]), S, 0.5 * (H + H.transpose(0, 2, 1))


def _rates(run: PreparedRun, wrt: tuple[str, ...], tau: float, Y1: np.ndarray):
    """``(f, f', S')`` at the end: the state's first and second time derivatives and the
    sensitivities' first, from the first-order kernel's coefficients there (order 1: the
    derivative; order 2: half the second)."""
    kernel = variational_kernel_address(_code(run), max(run.order, 2), wrt)
    C = coefficients_by(kernel, tau, Y1, max(run.order, 2), run.prm, len(Y1))
    n = len(wrt)
    St = np.column_stack([C[4 * (1 + i):4 * (2 + i), 1] for i in range(n)])
    return C[:4, 1].copy(), 2.0 * C[:4, 2], St


def _code(run: PreparedRun) -> int:
    """Method III's formulation on the earth of ``run`` (the same state rows either way)."""
    return ROUND if run.prm[I_MU] else cont.METHOD_III


def _tensor(pairs: dict, index: dict, shape: tuple) -> np.ndarray:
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
                names: Sequence[str], wrt: tuple[str, ...]) -> tuple[bool, np.ndarray, np.ndarray]:
    """The end of the flight of ``run`` (method III, one stage, a regular start) and the
    total first and second derivatives of :data:`~.endpoint.QUANTITIES` with respect to the
    keys of ``chains`` (module docstring).

    Returns
    -------
    ground : bool
        The flight ended on the ground (else at burn-out).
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
    ground, tau, Y1, S, H = _fly(run, wrt)
    y = Y1[:4]
    f, f2, St = _rates(run, wrt, tau, Y1)
    Q = key_matrix(chains, wrt)
    R = _tensor(internal, {q: i for i, q in enumerate(wrt)}, (len(wrt), nk, nk))
    Yk = S @ Q
    Ykk = np.einsum("rij,ia,jb->rab", H, Q, Q) + np.einsum("ri,iab->rab", S, R)
    Ytk = St @ Q
    if ground:
        ta = -Yk[1] / f[1]
        tab = -(Ykk[1] + np.outer(Ytk[1], ta) + np.outer(ta, Ytk[1])
                + f2[1] * np.outer(ta, ta)) / f[1]
    else:
        ta = np.array([ch.burn for ch in chains])
        tab = _tensor({k: (("tau", v),) for k, v in tau2.items()}, {"tau": 0}, (1, nk, nk))[0]
    dy = Yk + np.outer(f, ta)
    d2y = (Ykk + np.einsum("ra,b->rab", Ytk, ta) + np.einsum("rb,a->rab", Ytk, ta)
           + np.einsum("r,a,b->rab", f2, ta, ta) + np.einsum("r,ab->rab", f, tab))
    row = {q: i for i, q in enumerate(wrt)}
    zero = np.zeros(nk)
    d_m0 = Q[row["m0"]] if "m0" in row else zero
    d_c = Q[row["c"]] if "c" in row else zero
    c = float(run.prm[I_C])
    start = np.array([ch.start for ch in chains])
    jac = end_rows(start + ta, y, dy, d_m0 - tau * d_c - c * ta)
    hess = _second_rows(tab, y, dy, d2y, -(np.outer(d_c, ta) + np.outer(ta, d_c)) - c * tab)
    if run.prm[I_MU]:  # a round earth: the orbit quantities' rows below (.orbit_rows)
        d_earth = np.array([Q[row[p]] if p in row else zero for p in EARTH_PARAMS])
        jac = with_orbit(jac, y, dy, run.prm, d_earth)
        earth = (float(run.prm[I_MU]), float(run.prm[I_RAD]), float(run.prm[I_OM]))
        hess = np.concatenate([hess, orbit_block2(y, dy, d2y, earth, d_earth)])
    hess = 0.5 * (hess + hess.transpose(0, 2, 1))  # (sums in two orders)
    if ground:  # (on the ground the altitude stays 0: to rounding, exactly)
        hess[2] = 0.0
    return ground, jac, hess


def _second_rows(d2t, y, dy, d2y, d2mass) -> np.ndarray:
    """The second derivatives of :data:`~.endpoint.QUANTITIES`: the end time's, the state's,
    the speed's and the path angle's (:func:`~.orbit_rows.speed_angle_second`), the mass's."""
    speed, gamma = speed_angle_second((y[2], y[3]), (dy[2], dy[3]), (d2y[2], d2y[3]))
    return np.stack([d2t, d2y[0], d2y[1], d2y[2], d2y[3], speed, gamma, d2mass])
