"""The gravity-turn equations of motion (1) as a heyoka expression system, and the heyoka runs
the benchmarks time against gravturn (benchmarks only: heyoka is no dependency of gravturn)."""

from __future__ import annotations

import numpy as np

#: The vehicle and environment keys that :func:`system` can take as runtime parameters
#: (``hy.par[i]`` in the order given), for Monte Carlo runs over them.
PAR_KEYS = ("vehicle.thrust", "vehicle.cd", "environment.scale_height")
#: Every constant of eq (1) that :func:`system` can take as a runtime parameter (``keys=``).
EQ_KEYS = ("vehicle.m0", "vehicle.thrust", "vehicle.mass_flow", "vehicle.area", "vehicle.cd",
           "vehicle.cl", "vehicle.alpha_deg", "vehicle.eps_deg", "environment.rho0",
           "environment.g", "environment.scale_height")
#: The launch keys :func:`runner` differentiates by seeding the variational state (they move
#: the launch state ``u0 = speed cos(gamma)``, ``w0 = speed sin(gamma)``, not eq (1)).
LAUNCH_KEYS = ("launch.gamma_deg", "launch.speed")
#: Keys that move only the burn-out time ``t1 = t0 + propellant_mass / mass_flow``: their
#: derivatives are ``f(t1) dt1/dkey`` (:func:`total_derivatives`), no integration.
END_KEYS = ("vehicle.propellant_mass",)


def available() -> bool:
    try:
        import heyoka  # noqa: F401
    except ImportError:
        return False
    return True


def key_value(case, key):
    """The value of the case key ``key`` (``section.name``) of a one-stage ``case``."""
    section, name = key.split(".")
    return float(getattr(getattr(case, section), name))


def system(case, pars=False, keys=None):
    """heyoka ODE system ``[(x, u), (z, w), (u, du/dt), (w, dw/dt)]`` of the case's vehicle, or
    None when heyoka is not installed.  ``keys`` (any of :data:`EQ_KEYS`): the runtime
    parameters ``hy.par[0..]`` in that order instead of the case's constants; ``pars=True``
    is ``keys=PAR_KEYS`` (the thrust, the drag coefficient and the scale height); everything
    else is the case's."""
    if not available():
        return None
    import heyoka as hy
    from gravturn.model import cos_sin_deg
    keys = PAR_KEYS if pars else tuple(keys or ())
    bad = [k for k in keys if k not in EQ_KEYS]
    if bad:
        raise ValueError(f"not a constant of eq (1): {bad}; allowed: {EQ_KEYS}")
    p = {k: hy.par[i] for i, k in enumerate(keys)}

    def c(key):
        return p.get(key, key_value(case, key))

    v, e, la = case.vehicle, case.environment, case.launch
    x, z, u, w = hy.make_vars("x", "z", "u", "w")
    cd, cl = c("vehicle.cd"), c("vehicle.cl")
    if "vehicle.alpha_deg" in p:
        rad = p["vehicle.alpha_deg"] * (np.pi / 180)
        A, B = cd * hy.cos(rad) + cl * hy.sin(rad), cl * hy.cos(rad) - cd * hy.sin(rad)
    elif "vehicle.cd" in p or "vehicle.cl" in p:
        ca_, sa_ = cos_sin_deg(v.alpha_deg)
        A, B = cd * ca_ + cl * sa_, cl * ca_ - cd * sa_  # Vehicle.aero_AB
    else:
        A, B = v.aero_AB
    if "vehicle.alpha_deg" in p or "vehicle.eps_deg" in p:
        rad = (c("vehicle.alpha_deg") + c("vehicle.eps_deg")) * (np.pi / 180)
        ca, sa = hy.cos(rad), hy.sin(rad)
    else:
        ca, sa = v.thrust_cos_sin
    thrust, hs = c("vehicle.thrust"), c("environment.scale_height")
    sp = hy.sqrt(u * u + w * w)
    m = c("vehicle.m0") - c("vehicle.mass_flow") * (hy.time - la.t0)
    k = 0.5 * c("environment.rho0") * c("vehicle.area") * hy.exp(-(z - la.z0) / hs) * sp
    return [(x, u), (z, w),
            (u, (thrust * (ca * u - sa * w) / sp - k * (A * u + B * w)) / m),
            (w, (thrust * (sa * u + ca * w) / sp - k * (A * w - B * u)) / m - c("environment.g"))]


def ground_event():
    """heyoka's terminal event of a ground impact, ``z = 0`` falling: the stop gravturn's
    flights always look for (with the heyoka system's variable ``z``)."""
    import heyoka as hy
    return hy.t_event(hy.make_vars("z"), direction=hy.event_direction.negative)


def runner(case, tol, keys=(), compact_mode=False, **options):
    """A function that integrates ``case`` from its launch state at ``case.launch.t0`` to
    burn-out ``case.t1`` with one ``taylor_adaptive`` at ``tol`` (time and state re-set at
    each call) and returns its final state.  ``keys`` (any of :data:`EQ_KEYS` and
    :data:`LAUNCH_KEYS`): the first-order variational equations too (``var_ode_sys``), one
    column of four rows (x, z, u, w) per key: the keys of eq (1) as runtime parameters, the
    launch keys as parameters eq (1) does not contain whose columns start at the launch
    state's derivatives (``state[4:].reshape(4, n)`` at the end: the fixed-time derivatives,
    columns in the order of ``run.keys``, eq (1)'s first).  ``run.order``: heyoka's order;
    ``run.steps()``: the number of steps of a run.  ``options``: more keywords of
    ``taylor_adaptive``."""
    import heyoka as hy
    from gravturn.model import cos_sin_deg
    eq = [k for k in keys if k in EQ_KEYS]
    launch = [k for k in keys if k in LAUNCH_KEYS]
    if len(eq) + len(launch) != len(keys):
        raise ValueError(f"keys outside {EQ_KEYS + LAUNCH_KEYS}: {keys}")
    la = case.launch
    y0 = np.array([la.x0, la.z0, la.u0, la.w0])
    sys_ = system(case, keys=eq)
    pars = [key_value(case, k) for k in eq]
    if keys:
        n = len(keys)
        seeds = np.zeros((4, n))
        cg, sg = cos_sin_deg(la.gamma_deg)
        for j, k in enumerate(launch, start=len(eq)):
            seeds[2:, j] = ((-sg * la.speed * np.pi / 180, cg * la.speed * np.pi / 180)
                            if k == "launch.gamma_deg" else (cg, sg))
        y0 = np.concatenate((y0, seeds.ravel()))
        sys_ = hy.var_ode_sys(sys_, [hy.par[i] for i in range(n)], order=1)
    ta = hy.taylor_adaptive(sys_, y0, time=la.t0, tol=tol, pars=pars, compact_mode=compact_mode,
                            **options)
    # the end time taken once: Case.t1 is a property that costs about 5 us (the stage's burn
    # time), which the timed run would otherwise charge to heyoka
    t0, t1 = la.t0, case.t1

    def run():
        ta.time = t0
        ta.state[:] = y0
        ta.propagate_until(t1)
        return ta.state

    def steps():
        ta.time = t0
        ta.state[:] = y0
        return ta.propagate_until(t1)[3]

    run.order, run.keys, run.pars, run.steps = ta.order, tuple(eq + launch), np.array(pars), steps
    return run


def total_derivatives(case, run, keys):
    """``(4, len(keys))`` derivatives of the burn-out state ``(x, z, u, w)`` of ``case`` with
    respect to ``keys`` from the final state of ``run`` (:func:`runner` with the keys other
    than :data:`END_KEYS`): its fixed-time columns plus the end's motion ``f(t1) dt1/dkey``
    (``t1 = t0 + propellant_mass / mass_flow``) for the mass flow and the propellant mass."""
    import heyoka as hy
    state = run()
    fixed = dict(zip(run.keys, state[4:].reshape(4, -1).T))
    x, z, u, w = hy.make_vars("x", "z", "u", "w")
    f = hy.cfunc([rhs for _, rhs in system(case, keys=run.keys[:len(run.pars)])], [x, z, u, w])
    v = case.vehicle
    f1 = f(state[:4], pars=run.pars, time=case.t1)
    dt1 = {"vehicle.mass_flow": -v.propellant_mass / v.mass_flow ** 2,
           "vehicle.propellant_mass": 1 / v.mass_flow}
    return np.stack([fixed.get(k, 0.0) + f1 * dt1.get(k, 0.0) for k in keys], axis=1)


def initial_states(case, angles_deg):
    """``(4, n)`` launch states of ``case`` at the launch angles ``angles_deg`` (deg), computed
    as gravturn computes them (``Launch.from_speed``: speed times ``cos_sin_deg``)."""
    from gravturn.model import cos_sin_deg
    la = case.launch
    cs = np.array([cos_sin_deg(float(a)) for a in angles_deg]).reshape(-1, 2)
    n = cs.shape[0]
    return np.stack([np.full(n, la.x0), np.full(n, la.z0), la.speed * cs[:, 0],
                     la.speed * cs[:, 1]])


def batch_runner(case, Y0, tol, width, P=None, ground=False):
    """A function that integrates the states ``Y0`` (4, n) from ``case.launch.t0`` to
    ``case.t1`` with one ``taylor_adaptive_batch`` of SIMD width ``width`` (batches of
    ``width`` columns, the last one padded) and returns the ``(4, n)`` final states.  ``P``
    (3, n): the runtime parameters of each column (:func:`system` with ``pars=True``).
    ``ground`` False: heyoka stops at no event, a ground impact flies on to ``t1``; True:
    the ground (``z = 0`` falling, :func:`ground_event`'s function) as a non-terminal batch
    event whose callback takes the column's state there from the dense output: the impact
    state, as gravturn's flight ends there (the column flies on underground to ``t1``, its
    end discarded).  heyoka's fastest way to that result: a terminal event is slower here
    (4.1 against 3.1 us a trajectory at width 16), because the batch's ``propagate_until``
    returns at the first column's terminal event and must be called again for the others
    (measured 2026-12-17, 10,000 angles of paper-regular)."""
    import heyoka as hy
    n = Y0.shape[1]
    n_pad = -(-n // width) * width

    def pad(A):
        return np.concatenate([A, np.repeat(A[:, -1:], n_pad - n, axis=1)], axis=1)

    Y0 = pad(np.asarray(Y0, dtype=float))
    P = None if P is None else pad(np.asarray(P, dtype=float))
    t0, t1 = np.full(width, case.launch.t0), np.full(width, case.t1)
    kw = {} if P is None else {"pars": P[:, :width].copy()}
    hits = {}
    if ground:
        def impact(ta, t, d_sgn, idx):  # (the first crossing of each column: its impact)
            if idx not in hits:
                times = np.array(ta.time, dtype=float)
                times[idx] = t
                ta.update_d_output(times)
                hits[idx] = ta.d_output[:, idx].copy()
        kw["nt_events"] = [hy.nt_event_batch(hy.make_vars("z"), impact,
                                             direction=hy.event_direction.negative)]
    ta = hy.taylor_adaptive_batch(system(case, pars=P is not None), Y0[:, :width].copy(),
                                  time=t0, tol=tol, **kw)

    def run():
        out = np.empty((4, n_pad))
        for j in range(0, n_pad, width):
            ta.set_time(t0)
            ta.state[:] = Y0[:, j:j + width]
            if P is not None:
                ta.pars[:] = P[:, j:j + width]
            hits.clear()
            ta.propagate_until(t1)
            out[:, j:j + width] = ta.state
            for i, y in hits.items():
                out[:, j + i] = y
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
