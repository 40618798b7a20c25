"""Independent truth for the tests (never gravturn's own output).

* ``CASE_A`` / ``CASE_B``: burn-out states to 30 digits from ``shared/reference/vectors.json``
  (heyoka in quad precision, tol 1e-33, cross-checked with mpmath odefun at 30 digits).
* :func:`integrate`: eq (1) of the paper written out here again in its matrix form (thrust matrix
  T_ij of (3a), aerodynamic matrix F_ij of (3b), density (4b)) and integrated by scipy's DOP853 at
  tight tolerance; it shares no code with gravturn.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.integrate import solve_ivp

# --- shared/reference/vectors.json, "table1" vehicle ------------------------------------------
TABLE1 = dict(g=9.81, rho0=1.225, scale_height=26000.0, thrust=15550000.0, mass_flow=2029.0,
              propellant_mass=284100.0, m0=777000.0, area=37.6, cd=0.15, cl=0.1)

# case_A: alpha 2 deg, eps 0, start (0, 0) at 50 m/s, 80 deg; burn-out at t1.
CASE_A = dict(alpha_deg=2.0, eps_deg=0.0, speed=50.0, gamma_deg=80.0,
              burnout=np.array([130546.852481893017725965195965, 71753.6983086151548534795844297,
                                2328.92531230849741625536371932, 777.415310518491126942893028537]))
# case_B: cl = 0, alpha 0, eps 0, start (0, 0) at 50 m/s, 85 deg.
CASE_B = dict(alpha_deg=0.0, eps_deg=0.0, cl=0.0, speed=50.0, gamma_deg=85.0,
              burnout=np.array([129263.119968158198448297376139, 66763.2084812530135411105496853,
                                2399.27493809847283364882855073, 548.758187707823946231496016396]))
RADIUS_CASE_A = 4.931707693670351  # s, series about t0 (vectors.json)


def case_dict(**over):
    """A raw case dict (TOML layout) for the Table 1 vehicle with overrides by key name."""
    env = {k: TABLE1[k] for k in ("g", "rho0", "scale_height")}
    veh = {k: TABLE1[k] for k in ("m0", "thrust", "mass_flow", "propellant_mass", "area", "cd", "cl")}
    veh.update(alpha_deg=0.0, eps_deg=0.0)
    launch = {"t0": 0.0, "x0": 0.0, "z0": 0.0, "speed": 50.0, "gamma_deg": 80.0}
    for k, v in over.items():
        for table in (env, veh, launch):
            if k in table or (table is launch and k in ("u0", "w0")):
                table[k] = v
                break
        else:
            raise KeyError(k)
    if "u0" in launch or "w0" in launch:
        launch.pop("speed", None)
        launch.pop("gamma_deg", None)
    return {"environment": env, "vehicle": veh, "launch": launch}


def rhs_matrix_form(d):
    """Eq (1) divided by m v: [x''; z'' + g] = T_ij v^ / m - (rho S v / 2m) F_ij v_vec."""
    e, v = d["environment"], d["vehicle"]
    al = math.radians(v["alpha_deg"])
    ae = math.radians(v["alpha_deg"] + v["eps_deg"])
    Tij = v["thrust"] * np.array([[math.cos(ae), -math.sin(ae)], [math.sin(ae), math.cos(ae)]])
    Fij = np.array([[math.cos(al), math.sin(al)], [math.sin(al), -math.cos(al)]]) @ \
        np.array([[v["cd"], v["cl"]], [v["cl"], -v["cd"]]])
    m0, c, S = v["m0"], v["mass_flow"], v["area"]
    g, rho0, ell = e["g"], e["rho0"], e["scale_height"]
    t0 = d["launch"]["t0"]
    z0 = d["launch"]["z0"]

    def f(t, y):
        vel = y[2:]
        sp = math.hypot(vel[0], vel[1])
        m = m0 - c * (t - t0)
        rho = rho0 * math.exp(-(y[1] - z0) / ell)
        acc = (Tij @ vel / sp - 0.5 * rho * S * sp * (Fij @ vel)) / m
        return np.array([vel[0], vel[1], acc[0], acc[1] - g])
    return f


def initial_state(d):
    la = d["launch"]
    if "u0" in la:
        u0, w0 = la["u0"], la["w0"]
    else:
        gm = math.radians(la["gamma_deg"])
        u0, w0 = la["speed"] * math.cos(gm), la["speed"] * math.sin(gm)
    return la["t0"], np.array([la["x0"], la["z0"], u0, w0])


def burn_time(d):
    v = d["vehicle"]
    return v["propellant_mass"] / v["mass_flow"]


def integrate(d, t_end=None, rtol=2.5e-14, ground=True, atol=1e-12):
    """(t_end, y_end, impacted) by DOP853 at tight tolerance, with a ground-impact event."""
    t0, y0 = initial_state(d)
    if t_end is None:
        t_end = t0 + burn_time(d)
    f = rhs_matrix_form(d)

    def hit(t, y):
        return y[1]
    hit.terminal = True
    hit.direction = -1
    sol = solve_ivp(f, (t0, t_end), y0, method="DOP853", rtol=rtol, atol=atol,
                    events=[hit] if ground else None, dense_output=True)
    assert sol.status >= 0, sol.message
    if ground and sol.status == 1:
        return float(sol.t_events[0][0]), sol.y_events[0][0], True, sol.sol
    return float(sol.t[-1]), sol.y[:, -1], False, sol.sol


def rel_err(a, b, floor=1.0):
    """Largest component error relative to |b| with an absolute floor (1 m, 1 m/s)."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    return float(np.max(np.abs(a - b) / np.maximum(np.abs(b), floor)))


# --- independent pieces for the lift-off / staging tests --------------------------------------

def arc_rhs(env, veh, t0, m_at_t0, z_ref, rail_gamma_deg=None, thrust=None, flow=None,
            alpha_deg=None, eps_deg=None):
    """RHS of eq (1) for one arc (optionally constrained to a rail at rail_gamma_deg)."""
    T = veh["thrust"] if thrust is None else thrust
    c = veh["mass_flow"] if flow is None else flow
    al = math.radians(veh["alpha_deg"] if alpha_deg is None else alpha_deg)
    ep = math.radians(veh["eps_deg"] if eps_deg is None else eps_deg)
    ae = al + ep
    Tij = T * np.array([[math.cos(ae), -math.sin(ae)], [math.sin(ae), math.cos(ae)]])
    Fij = np.array([[math.cos(al), math.sin(al)], [math.sin(al), -math.cos(al)]]) @ \
        np.array([[veh["cd"], veh["cl"]], [veh["cl"], -veh["cd"]]])
    S, g, rho0, ell = veh["area"], env["g"], env["rho0"], env["scale_height"]
    if rail_gamma_deg is not None:
        e = np.array([math.cos(math.radians(rail_gamma_deg)), math.sin(math.radians(rail_gamma_deg))])

    def f(t, y):
        m = m_at_t0 - c * (t - t0)
        rho = rho0 * math.exp(-(y[1] - z_ref) / ell)
        if rail_gamma_deg is not None:
            v = y[2] * e[0] + y[3] * e[1]
            force = Tij @ e - 0.5 * rho * S * v * v * (Fij @ e)
            a = force @ e / m - g * e[1]
            return np.array([v * e[0], v * e[1], a * e[0], a * e[1]])
        vel = y[2:]
        sp = math.hypot(vel[0], vel[1])
        acc = (Tij @ vel / sp - 0.5 * rho * S * sp * (Fij @ vel)) / m
        return np.array([vel[0], vel[1], acc[0], acc[1] - g])
    return f


def solve(f, t0, y0, t1, events=None, rtol=2.5e-14, atol=1e-12):
    sol = solve_ivp(f, (t0, t1), np.asarray(y0, float), method="DOP853", rtol=rtol, atol=atol,
                    events=events, dense_output=True)
    assert sol.status >= 0, sol.message
    return sol
