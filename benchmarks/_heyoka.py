"""The gravity-turn equations of motion (1) as a heyoka expression system (benchmarks only)."""


def system(case):
    """heyoka ODE system ``[(x, u), (z, w), (u, du/dt), (w, dw/dt)]`` of the case's vehicle, or
    None when heyoka is not installed."""
    try:
        import heyoka as hy
    except ImportError:
        return None
    v, e, la = case.vehicle, case.environment, case.launch
    x, z, u, w = hy.make_vars("x", "z", "u", "w")
    A, B = v.aero_AB
    ca, sa = v.thrust_cos_sin
    sp = hy.sqrt(u * u + w * w)
    m = v.m0 - v.mass_flow * (hy.time - la.t0)
    k = 0.5 * e.rho0 * v.area * hy.exp(-(z - la.z0) / e.scale_height) * sp
    return [(x, u), (z, w),
            (u, (v.thrust * (ca * u - sa * w) / sp - k * (A * u + B * w)) / m),
            (w, (v.thrust * (sa * u + ca * w) / sp - k * (A * w - B * u)) / m - e.g)]
