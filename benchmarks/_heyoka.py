"""The gravity-turn equations of motion (1) as a heyoka expression system, and the heyoka runs
the benchmarks time against gravturn (benchmarks only: heyoka is no dependency of gravturn)."""

from __future__ import annotations

import numpy as np

#: The vehicle and environment keys that :func:`system` can take as runtime parameters
#: (``hy.par[i]`` in the order given), for Monte Carlo runs over them.
PAR_KEYS = ("vehicle.thrust", "vehicle.cd", "environment.scale_height")


def available() -> bool:
    try:
        import heyoka  # noqa: F401
    except ImportError:
        return False
    return True


def system(case, pars=False):
    """heyoka ODE system ``[(x, u), (z, w), (u, du/dt), (w, dw/dt)]`` of the case's vehicle, or
    None when heyoka is not installed.  ``pars=True``: the thrust, the drag coefficient and the
    scale height are the runtime parameters ``hy.par[0..2]`` (:data:`PAR_KEYS`) instead of the
    case's constants; everything else is the case's."""
    if not available():
        return None
    import heyoka as hy
    from gravturn.model import cos_sin_deg
    v, e, la = case.vehicle, case.environment, case.launch
    x, z, u, w = hy.make_vars("x", "z", "u", "w")
    if pars:
        thrust, cd, hs = hy.par[0], hy.par[1], hy.par[2]
        ca_, sa_ = cos_sin_deg(v.alpha_deg)
        A, B = cd * ca_ + v.cl * sa_, v.cl * ca_ - cd * sa_  # Vehicle.aero_AB
    else:
        thrust, hs = v.thrust, e.scale_height
        A, B = v.aero_AB
    ca, sa = v.thrust_cos_sin
    sp = hy.sqrt(u * u + w * w)
    m = v.m0 - v.mass_flow * (hy.time - la.t0)
    k = 0.5 * e.rho0 * v.area * hy.exp(-(z - la.z0) / hs) * sp
    return [(x, u), (z, w),
            (u, (thrust * (ca * u - sa * w) / sp - k * (A * u + B * w)) / m),
            (w, (thrust * (sa * u + ca * w) / sp - k * (A * w - B * u)) / m - e.g)]


def initial_states(case, angles_deg):
    """``(4, n)`` launch states of ``case`` at the launch angles ``angles_deg`` (deg), computed
    as gravturn computes them (``Launch.from_speed``: speed times ``cos_sin_deg``)."""
    from gravturn.model import cos_sin_deg
    la = case.launch
    cs = np.array([cos_sin_deg(float(a)) for a in angles_deg]).reshape(-1, 2)
    n = cs.shape[0]
    return np.stack([np.full(n, la.x0), np.full(n, la.z0), la.speed * cs[:, 0],
                     la.speed * cs[:, 1]])


def batch_runner(case, Y0, tol, width, P=None):
    """A function that integrates the states ``Y0`` (4, n) from ``case.launch.t0`` to
    ``case.t1`` with one ``taylor_adaptive_batch`` of SIMD width ``width`` (batches of
    ``width`` columns, the last one padded) and returns the ``(4, n)`` final states.  ``P``
    (3, n): the runtime parameters of each column (:func:`system` with ``pars=True``).
    heyoka stops at no event: a ground impact flies on to ``t1``."""
    import heyoka as hy
    n = Y0.shape[1]
    n_pad = -(-n // width) * width

    def pad(A):
        return np.concatenate([A, np.repeat(A[:, -1:], n_pad - n, axis=1)], axis=1)

    Y0 = pad(np.asarray(Y0, dtype=float))
    P = None if P is None else pad(np.asarray(P, dtype=float))
    t0, t1 = np.full(width, case.launch.t0), np.full(width, case.t1)
    kw = {} if P is None else {"pars": P[:, :width].copy()}
    ta = hy.taylor_adaptive_batch(system(case, pars=P is not None), Y0[:, :width].copy(),
                                  time=t0, tol=tol, **kw)

    def run():
        out = np.empty((4, n_pad))
        for j in range(0, n_pad, width):
            ta.set_time(t0)
            ta.state[:] = Y0[:, j:j + width]
            if P is not None:
                ta.pars[:] = P[:, j:j + width]
            ta.propagate_until(t1)
            out[:, j:j + width] = ta.state
        return out[:, :n]

    run.order = ta.order
    return run


def reference(case, Y0, P=None, tol=1e-19):
    """The final states at ``case.t1`` of the columns of ``Y0`` (and parameters ``P``) by
    heyoka in extended precision (``np.longdouble``, 64-bit mantissa on x86) at ``tol``: a
    reference for errors down to about 1e-17 of the same equations with the same (double)
    constants as gravturn's."""
    import heyoka as hy
    ld = np.longdouble
    la = case.launch
    kw = {} if P is None else {"pars": np.asarray(P[:, 0], dtype=ld)}
    ta = hy.taylor_adaptive(system(case, pars=P is not None), np.asarray(Y0[:, 0], dtype=ld),
                            time=ld(la.t0), tol=ld(tol), fp_type=ld, **kw)
    out = np.empty(Y0.shape)
    for j in range(Y0.shape[1]):
        ta.time = ld(la.t0)
        ta.state[:] = np.asarray(Y0[:, j], dtype=ld)
        if P is not None:
            ta.pars[:] = np.asarray(P[:, j], dtype=ld)
        ta.propagate_until(ld(case.t1))
        out[:, j] = ta.state.astype(float)
    return out


def burnout_error(Y, R):
    """Per column of ``Y`` against the reference ``R`` (4, n): the largest of the position
    errors over the distance flown and the velocity errors over the speed (x passes through
    zero near 85.5 deg, where a plain relative difference means nothing)."""
    r = np.hypot(R[0], R[1])
    v = np.hypot(R[2], R[3])
    return np.max(np.abs(Y - R) / np.stack([r, r, v, v]), axis=0)


def matching_tol(err_of_tol, target, tols):
    """The loosest of ``tols`` (loosest first) whose errors ``err_of_tol(tol)`` (an array over
    the sample) have a median and a maximum at most those of ``target``; with the errors of
    each tol tried, as ``(tol, errs, tried)``.  The tightest of ``tols`` when none does."""
    tried = []
    for tol in tols:
        e = err_of_tol(tol)
        tried.append((tol, float(np.median(e)), float(e.max())))
        if np.median(e) <= np.median(target) and e.max() <= target.max():
            return tol, e, tried
    return tol, e, tried
