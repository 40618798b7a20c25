"""gt.sensitivity of flights that start from rest along gamma* (method III and the numeric
reference), against truth that shares none of gravturn's derivation: Richardson-extrapolated
central differences of a flight computed here from the physics --

- from rest the motion is analytic in s = t - t0 only along gamma*; written as ``u = s P(s)``,
  ``w = s Q(s)``, eq (1) -- ``m (u, w)' = T R(alpha + eps) e + air - m g z^``, ``e = (P, Q)/|(P,
  Q)|``, the air ``-(rho S/2) |v| (A u + B w, A w - B u)`` with the axial and normal
  coefficients rotated by alpha, ``rho = rho0 exp(-(z - z0)/ell)`` -- is a system of equations
  for the coefficients of P and Q, solved here all at once by scipy's root finder (with
  power-series arithmetic written in this file), and the series evaluated at a small
  ``s_a`` where its truncation is far below rounding;
- then DOP853 at rtol 1e-13 of eq (1) in (x, z, u, w) from ``s_a``, stage after stage (burn,
  jettison, coast), to the last arc's end or the ground;
- an altitude event before ``s_a`` is located on the series (brentq), a later one by DOP853 --

none of the package's recurrence, kernels, jets, variational equations or event formulas.
The keys that move the exponent lambda = g sin(gamma*)/a0 (thrust, mass, gravity) take steps
of 1e-4 of their value: the flight from rest depends on them through 1/(n - lambda), lambda
near 1 for the paper's vehicle, and a step of 1e-3 leaves a truncation of 1e-6.
"""

from __future__ import annotations

import dataclasses
import json
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq, root

import gravturn as gt
from gravturn.cli import main
from gravturn.sensitivities.stage_keys import point_of
from gravturn.trajectory import Status
from refusals import assert_refused

QUANTITIES = ("t", "x", "z", "u", "w", "speed", "gamma_deg", "mass")
_RTOL, _ATOL = 1e-13, 1e-12
_N = 30  # the truth's series order from rest

PAPER_KEYS = {"vehicle.thrust": 1.555e7, "vehicle.mass_flow": 2.029e3,
              "vehicle.propellant_mass": 2.841e5, "vehicle.m0": 7.77e5, "vehicle.cd": 0.15,
              "vehicle.cl": 0.10, "vehicle.alpha_deg": 2.0, "vehicle.eps_deg": 0.0,
              "vehicle.area": 37.6, "environment.g": 9.81, "environment.rho0": 1.225,
              "environment.scale_height": 2.6e4, "launch.t0": 0.0, "launch.x0": 0.0,
              "launch.z0": 0.0}
#: The keys of lambda (module docstring): their relative steps.
_FINE = {"vehicle.thrust", "vehicle.m0", "environment.g", "stage.1.thrust", "stage.1.m0"}
#: The air's keys: their effects are small and smooth, so steps of 1e-2 hold the truth's
#: rounding under the allowance where they are smallest (at 200 m, on the rest segment).
_AIR = {"cd", "cl", "area", "rho0", "scale_height"}
#: The keys whose range starts at 0 (the launch altitude: the ground).
_AT_BOUND = {"launch.z0", "launch.t0"}


# ---- power series (this file's own) -----------------------------------------------------------

def _mul(a, b):
    return np.convolve(a, b)[:len(a)]


def _sqrt(a):
    f = np.zeros_like(a)
    f[0] = math.sqrt(a[0])
    for n in range(1, len(a)):
        f[n] = (a[n] - np.dot(f[1:n], f[n - 1:0:-1])) / (2.0 * f[0])
    return f


def _recip(a):
    r = np.zeros_like(a)
    r[0] = 1.0 / a[0]
    for n in range(1, len(a)):
        r[n] = -np.dot(a[1:n + 1], r[n - 1::-1]) / a[0]
    return r


def _exp(a):
    e = np.zeros_like(a)
    e[0] = math.exp(a[0])
    k = np.arange(len(a), dtype=float)
    for n in range(1, len(a)):
        e[n] = np.dot(k[1:n + 1] * a[1:n + 1], e[n - 1::-1]) / n
    return e


# ---- the independent truth --------------------------------------------------------------------

def _stages(case: gt.Case) -> list[tuple]:
    """``(T, c, m at the start, start, end, body)`` of each burn and coast, the times since
    launch (the body: area, cd, cl, alpha, eps in rad)."""
    t, m, out = 0.0, case.stages[0].vehicle.m0, []
    for st in case.stages:
        v = st.vehicle
        body = (v.area, v.cd, v.cl, math.radians(v.alpha_deg), math.radians(v.eps_deg))
        tb = v.propellant_mass / v.mass_flow
        out.append((v.thrust, v.mass_flow, m, t, t + tb, body))
        t, m = t + tb, m - v.propellant_mass - st.jettison_mass
        if st.coast_time > 0.0:
            out.append((0.0, 0.0, m, t, t + st.coast_time, body))
            t += st.coast_time
    return out


def _coefficients(body):
    area, cd, cl, al, eps = body
    return cd * math.cos(al) + cl * math.sin(al), cl * math.cos(al) - cd * math.sin(al)


def _rest_series(case: gt.Case, scale: float) -> np.ndarray:
    """The coefficients ``(P_n, Q_n)``, n = 0.._N, of ``u = s P``, ``w = s Q`` from rest
    (module docstring), as the root of the equations of orders 0.._N in the unknowns ``P_n
    scale^n``, ``Q_n scale^n``."""
    env = case.environment
    T, c, m0, _, _, body = _stages(case)[0]
    A, B = _coefficients(body)
    kA = 0.5 * env.rho0 * body[0]
    ce, se = math.cos(body[3] + body[4]), math.sin(body[3] + body[4])
    cg = T * se / (m0 * env.g)
    sg = math.sqrt(1.0 - cg * cg)
    a0 = T / m0 * ce - env.g * sg
    powers = scale ** np.arange(_N + 1)
    n1 = np.arange(1, _N + 2, dtype=float)
    m = np.zeros(_N + 1)
    m[:2] = m0, -c

    def residual(X):
        P, Q = X[:_N + 1] / powers, X[_N + 1:] / powers
        inv = _recip(_sqrt(_mul(P, P) + _mul(Q, Q)))
        eu, ew = _mul(P, inv), _mul(Q, inv)
        dz = np.zeros(_N + 1)  # (z - z0) = sum Q_n s^(n+2)/(n+2)
        dz[2:] = Q[:_N - 1] / np.arange(2, _N + 1)
        D = kA * _exp(-dz / env.scale_height)
        D = np.concatenate(([0.0, 0.0], _mul(D, _sqrt(_mul(P, P) + _mul(Q, Q)))[:_N - 1]))
        ru = _mul(m, n1 * P) - T * (ce * eu - se * ew) + _mul(D, A * P + B * Q)
        rw = _mul(m, n1 * Q) - T * (se * eu + ce * ew) + _mul(D, A * Q - B * P)
        rw += env.g * m
        return np.concatenate((ru * powers, rw * powers)) / (m0 * a0)
    x0 = np.zeros(2 * (_N + 1))
    x0[0], x0[_N + 1] = a0 * cg, a0 * sg
    sol = root(residual, x0, method="hybr", options=dict(xtol=1e-15))
    assert np.max(np.abs(residual(sol.x))) < 1e-13, (sol.message, residual(sol.x))
    return sol.x[:_N + 1] / powers, sol.x[_N + 1:] / powers


def _on_series(P, Q, s: float) -> np.ndarray:
    """``(x - x0, z - z0, u, w)`` at ``s`` on the series from rest."""
    n = np.arange(_N + 1)
    return np.array([np.sum(P * s ** (n + 2) / (n + 2)), np.sum(Q * s ** (n + 2) / (n + 2)),
                     s * np.sum(P * s ** n), s * np.sum(Q * s ** n)])


def _truth(case: gt.Case, s_a: float, levels: tuple = (), m_ref: float = 0.0) -> dict:
    """The flight of ``case`` by the module docstring's physics: ``{"end": row, level: row
    of its first crossing}`` (rows: t, x, z, u, w, speed, gamma_deg, mass - ``m_ref``),
    integrated in the time since launch and the position from the launch point (so that the
    launch keys translate it to the bit)."""
    env, la = case.environment, case.launch
    arcs = _stages(case)
    P, Q = _rest_series(case, s_a)
    out = {}

    def row(tau, Y, arc):
        T, c, m_a, t_a, _, _ = arc
        return np.array([la.t0 + tau, la.x0 + Y[0], la.z0 + Y[1], Y[2], Y[3],
                         math.hypot(Y[2], Y[3]), math.degrees(math.atan2(Y[3], Y[2])),
                         (m_a - m_ref) - c * (tau - t_a)])
    for lv in levels:
        if _on_series(P, Q, s_a)[1] > lv - la.z0:
            s = brentq(lambda s: _on_series(P, Q, s)[1] - (lv - la.z0), 1e-9, s_a,
                       xtol=1e-15, rtol=1e-15)
            out[lv] = row(s, _on_series(P, Q, s), arcs[0])
    tau, Y = s_a, _on_series(P, Q, s_a)
    for arc in arcs:
        T, c, m_a, t_a, t_b, body = arc
        A, B = _coefficients(body)
        ce, se = math.cos(body[3] + body[4]), math.sin(body[3] + body[4])

        def f(t, Y):
            v = math.hypot(Y[2], Y[3])
            m = m_a - c * (t - t_a)
            q = 0.5 * env.rho0 * math.exp(-Y[1] / env.scale_height) * body[0] * v
            eu, ew = Y[2] / v, Y[3] / v
            return [Y[2], Y[3], (T * (ce * eu - se * ew) - q * (A * Y[2] + B * Y[3])) / m,
                    (T * (se * eu + ce * ew) - q * (A * Y[3] - B * Y[2])) / m - env.g]
        todo = [lv for lv in levels if lv not in out]
        evs = [lambda t, Y: Y[1] + la.z0] + [lambda t, Y, lv=lv: Y[1] - (lv - la.z0)
                                              for lv in todo]
        evs[0].terminal, evs[0].direction = True, -1.0
        sol = solve_ivp(f, (tau, t_b), Y, method="DOP853", rtol=_RTOL, atol=_ATOL,
                        events=evs)
        for lv, ts, ys in zip(todo, sol.t_events[1:], sol.y_events[1:]):
            if ts.size:
                out[lv] = row(ts[0], ys[0], arc)
        if sol.t_events[0].size:
            out["end"] = row(sol.t_events[0][0], sol.y_events[0][0], arc)
            return out
        tau, Y = t_b, sol.y[:, -1]
    out["end"] = row(tau, Y, arcs[-1])
    return out


def _truth_jacobians(case: gt.Case, keys, values, s_a: float, levels=()) -> dict:
    """``{name: (8, len(keys))}``: Richardson-extrapolated central differences of
    :func:`_truth` along each key: steps of 1e-4 of its value for the keys of lambda, 1e-2
    for the air's, 1e-3 for the others (at 0: of 1e-3), of 1 (m, s) for the launch's (which
    translate the flight); one-sided ones, of second order, for a key at the bound 0 of its
    range."""
    out: dict = {}
    m_ref = case.stages[0].vehicle.m0  # (the differences of the mass without its rounding)
    for j, (k, v) in enumerate(zip(keys, values)):
        r = 1e-4 if k in _FINE else 1e-2 if k.rsplit(".", 1)[1] in _AIR else 1e-3
        h = 1.0 if k.startswith("launch.") else r * abs(v) if v else r

        def D(step):
            up = _truth(point_of(case, [k], [v + step]), s_a, levels, m_ref)
            if k in _AT_BOUND and v == 0.0:  # (one-sided: -3 F(0) + 4 F(h) - F(2 h))
                at, far = _truth(case, s_a, levels, m_ref), \
                    _truth(point_of(case, [k], [v + 2.0 * step]), s_a, levels, m_ref)
                return {n: (4.0 * up[n] - 3.0 * at[n] - far[n]) / (2.0 * step) for n in up}
            dn = _truth(point_of(case, [k], [v - step]), s_a, levels, m_ref)
            return {n: (up[n] - dn[n]) / (2.0 * step) for n in up}
        d1, d2 = D(h), D(0.5 * h)
        for n in d1:
            out.setdefault(n, np.zeros((len(QUANTITIES), len(keys))))[:, j] = \
                (4.0 * d2[n] - d1[n]) / 3.0
    return out


def _assert_close(got: np.ndarray, want: np.ndarray, what: str) -> float:
    """``got`` within 1e-7 relative of ``want``, or 1e-9 of the derivative's scale for each
    key (its largest over the quantities); the worst error in units of that allowance."""
    scale = np.abs(want).max(axis=0, keepdims=True)
    units = np.abs(got - want) / (1e-7 * np.abs(want) + 1e-9 * scale + 1e-300)
    bad = np.argwhere(units > 1.0)
    assert not bad.size, (what, [(QUANTITIES[i], j, got[i, j], want[i, j]) for i, j in bad])
    return float(units.max())


def _check(case: gt.Case, keys: dict, s_a: float, levels=()) -> tuple:
    """gt.sensitivity of ``case`` along ``keys`` (their values) by method III and by the
    numeric reference against the truth at the end and at each altitude level's first
    crossing; ``(method III's result, the numeric reference's, worst error in
    allowances)``."""
    events = [gt.Event(kind="altitude", value=lv) for lv in levels]
    truth = _truth(case, s_a, levels)
    want = _truth_jacobians(case, tuple(keys), tuple(keys.values()), s_a, levels)
    worst, results = 0.0, []
    for method in ("III", "numeric"):
        res = gt.sensitivity(case, list(keys), method=method, tol=1e-12, events=events)
        assert res.trajectory.method == method
        values = np.array([res.value(q) for q in QUANTITIES])
        assert np.allclose(values, truth["end"], rtol=1e-9, atol=1e-6), (values, truth["end"])
        rows = [res.quantities.index(q) for q in QUANTITIES]
        worst = max(worst, _assert_close(res.jacobian[rows], want["end"], f"{method}: end"))
        for lv in levels:
            got = np.array([[res.event_d(f"altitude={lv:g}", q, k) for k in keys]
                            for q in QUANTITIES])
            worst = max(worst, _assert_close(got, want[lv], f"{method}: altitude {lv:g}"))
        results.append(res)
    return results[0], results[1], worst


# ---- the paper's vehicle, several stages, the ground --------------------------------------------

def test_the_paper_case_from_rest_at_burnout_and_at_events_on_and_after_the_rest_segment():
    # (200 m is crossed at t = 6.2 s, on the rest segment (to 8.7 s); 20 km in free flight)
    case = gt.load_case("examples/paper.toml")
    res, num, worst = _check(case, PAPER_KEYS, 5.0, levels=(200.0, 2.0e4))
    for r in (res, num):  # (the numeric flight's rest segment is the series', as simulate's)
        assert r.trajectory.phases[0].kind == "rest" and r.trajectory.phases[0].end.t > 6.3
    assert worst <= 1.0


#: examples/two_stage.toml from rest along gamma* (no kick), the first stage at 1.5 deg of
#: attack with some lift, the second at 0.5 deg.
TWO_STAGE = dict(
    name="two-stage from rest", environment=dict(g=9.81, rho0=1.225, scale_height=8.4e3),
    launch=dict(speed=0.0, t0=1.0, x0=-20.0, z0=30.0),
    stage=[dict(m0=1.2e5, thrust=1.8e6, mass_flow=600.0, propellant_mass=9.0e4, area=4.9,
                cd=0.3, cl=0.05, alpha_deg=1.5, eps_deg=0.3, jettison_mass=8.0e3,
                coast_time=5.0),
           dict(thrust=2.5e5, mass_flow=80.0, propellant_mass=1.6e4, area=4.9, cd=0.3,
                alpha_deg=0.5)])
TWO_STAGE_KEYS = {"stage.1.thrust": 1.8e6, "stage.1.m0": 1.2e5, "stage.1.alpha_deg": 1.5,
                  "stage.1.eps_deg": 0.3, "stage.1.cl": 0.05, "stage.1.mass_flow": 600.0,
                  "stage.1.jettison_mass": 8.0e3, "stage.1.coast_time": 5.0,
                  "stage.2.thrust": 2.5e5, "stage.2.alpha_deg": 0.5, "environment.g": 9.81,
                  "environment.scale_height": 8.4e3, "launch.z0": 30.0, "launch.x0": -20.0,
                  "launch.t0": 1.0}


def test_two_stages_with_a_coast_from_rest():
    *_, worst = _check(gt.case_from_dict(TWO_STAGE), TWO_STAGE_KEYS, 2.0)
    assert worst <= 1.0


#: A hop: a small rocket from rest on a hill at gamma* = 46 deg (a large attack angle), a
#: 10 s burn, then a coast to the ground.
HOP = dict(name="hop", environment=dict(g=9.81, rho0=1.225, scale_height=8400.0),
           launch=dict(speed=0.0, x0=10.0, z0=50.0, t0=2.0),
           stage=[dict(m0=1000.0, thrust=19620.0, mass_flow=20.0, propellant_mass=200.0,
                       area=0.2, cd=0.3, cl=0.2, alpha_deg=15.0, eps_deg=5.0,
                       coast_time=200.0)])


def test_a_flight_from_rest_that_ends_on_the_ground():
    keys = {"stage.1.thrust": 19620.0, "stage.1.m0": 1000.0, "stage.1.alpha_deg": 15.0,
            "stage.1.eps_deg": 5.0, "stage.1.cd": 0.3, "stage.1.area": 0.2,
            "environment.rho0": 1.225, "stage.1.propellant_mass": 200.0,
            "launch.z0": 50.0, "launch.t0": 2.0}
    res, num, worst = _check(gt.case_from_dict(HOP), keys, 1.0, levels=(100.0,))
    assert res.trajectory.status is num.trajectory.status is Status.GROUND_IMPACT
    assert worst <= 1.0


# ---- the command, the covariance, the refusals --------------------------------------------------

def test_the_command_on_the_paper_case(capsys):
    assert main(["sensitivity", "examples/paper.toml", "--wrt", "vehicle.thrust",
                 "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    case = gt.load_case("examples/paper.toml")
    want = _truth_jacobians(case, ("vehicle.thrust",), (1.555e7,), 5.0)["end"][:, 0]
    got = np.array([d["jacobian"][q]["vehicle.thrust"] for q in QUANTITIES])
    _assert_close(got[:, None], want[:, None], "command")


def test_the_covariance_of_a_flight_from_rest_is_the_linear_propagation_of_the_truth():
    case = gt.load_case("examples/paper.toml")
    sigma = {"vehicle.thrust": 1.555e4, "vehicle.cd": 0.01, "vehicle.alpha_deg": 0.05}
    cov = gt.covariance(case, {k: ("normal", s) for k, s in sigma.items()})
    J = _truth_jacobians(case, tuple(sigma), (1.555e7, 0.15, 2.0), 5.0)["end"]
    want = J @ np.diag(np.array(list(sigma.values())) ** 2) @ J.T
    rows = [cov.quantities.index(q) for q in QUANTITIES]
    got = np.asarray(cov.cov)[np.ix_(rows, rows)]
    scale = np.sqrt(np.outer(np.diag(want), np.diag(want)))
    assert np.all(np.abs(got - want) <= 2e-7 * np.abs(want) + 1e-9 * scale + 1e-300)


@pytest.mark.parametrize("key, phrase", [
    ("launch.gamma_deg", "gamma*"), ("launch.speed", "one-sided"), ("launch.u0", "zero"),
    ("launch.w0", "zero")])
def test_the_launch_velocity_of_a_start_from_rest_is_no_key(key, phrase):
    assert_refused(lambda: gt.sensitivity(gt.preset("paper"), key), "wrt", phrase)


def test_the_numeric_reference_from_rest_is_the_command_s_too(capsys):
    """``--method numeric`` from rest: the plain numeric flight's rest segment (the series
    from rest, as simulate flies it) then DOP853 with the variational equations; its
    derivative equals the truth's like method III's (the tests above check both methods)."""
    assert main(["sensitivity", "examples/paper.toml", "--wrt", "vehicle.cd", "--method",
                 "numeric", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    case = gt.load_case("examples/paper.toml")
    want = _truth_jacobians(case, ("vehicle.cd",), (0.15,), 5.0)["end"][:, 0]
    got = np.array([d["jacobian"][q]["vehicle.cd"] for q in QUANTITIES])
    _assert_close(got[:, None], want[:, None], "command, numeric")


@pytest.mark.parametrize("environment, exit_area", [
    (dict(earth="round"), 0.0), (dict(atmosphere="us76"), 0.0),
    (dict(g=9.81, rho0=1.225, scale_height=2.6e4), 1.0)], ids=["round", "us76", "exit-area"])
def test_a_start_from_rest_beyond_the_papers_model_is_refused(environment, exit_area):
    """The jets run the paper's recurrence from rest: a start from rest on a round earth, in
    the standard atmosphere or with an exit area (flown by its own recurrence,
    series/rest_round.py) is refused, not differentiated by the wrong one (before the refusal,
    the round earth's d z / d thrust came out 0.0520 m/N against 0.0485 by differences of the
    flight)."""
    paper = gt.preset("paper")
    case = paper.replace(environment=gt.Environment(**environment),
                         vehicle=dataclasses.replace(paper.vehicle, exit_area=exit_area))
    assert_refused(lambda: gt.sensitivity(case, "vehicle.thrust"), "launch", "start from rest",
                   "flat earth")
