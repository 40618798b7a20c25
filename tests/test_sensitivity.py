"""gt.sensitivity against truth that shares none of its derivation:

- an independent variational integration: eq (1) written here again in sympy as a function of
  the case keys themselves (not of the packed parameters), its Jacobian and its derivatives with
  respect to each key taken by sympy, state and sensitivities integrated by scipy's DOP853 at
  rtol 1e-13 to the same end condition (burn-out at t0 + propellant_mass / mass_flow, or the
  ground z = 0 located by DOP853's event), the motion of the end added by the total-derivative
  formula -- for launch, vehicle and environment keys on cases made here, one ending on the
  ground;
- central differences of gt.simulate at a few keys (a looser sanity check);
- the refusals (one-line InputError, exit code 2), the result's API, its saved document and
  gt.rerun, the CLI.
"""

from __future__ import annotations

import functools
import json
import math

import numpy as np
import pytest
import sympy as sp
from scipy.integrate import solve_ivp

import gravturn as gt
from gravturn.cli import main
from gravturn.errors import InputError
from gravturn.sweeps.points import point_case
from refusals import assert_refused

#: A case that climbs to burn-out, launched from a hill at t0 = 12.5 s (speed and angle form).
CLIMBER = dict(name="climber", environment=dict(g=9.80665, rho0=1.1, scale_height=8500.0),
               launch=dict(t0=12.5, x0=300.0, z0=450.0, speed=80.0, gamma_deg=84.0),
               vehicle=dict(m0=21000.0, thrust=420000.0, mass_flow=140.0,
                            propellant_mass=15400.0, area=2.3, cd=0.32, cl=0.06,
                            alpha_deg=1.5, eps_deg=0.7))
#: A case too heavy to climb for long: it falls back to the ground at t ~ 15.9 s, long before
#: burn-out (velocity components form).
LOB = dict(name="lob", environment=dict(g=9.7, rho0=1.3, scale_height=7000.0),
           launch=dict(x0=0.0, z0=20.0, u0=95.0, w0=60.0),
           vehicle=dict(m0=30000.0, thrust=300000.0, mass_flow=100.0, propellant_mass=20000.0,
                        area=3.1, cd=0.4, cl=0.12, alpha_deg=-2.0, eps_deg=1.0))

CLIMBER_KEYS = ("launch.gamma_deg", "launch.speed", "launch.z0", "launch.x0", "launch.t0",
                "vehicle.thrust", "vehicle.mass_flow", "vehicle.propellant_mass", "vehicle.m0",
                "vehicle.cd", "vehicle.cl", "vehicle.area", "vehicle.alpha_deg",
                "vehicle.eps_deg", "environment.g", "environment.rho0",
                "environment.scale_height")
LOB_KEYS = ("launch.u0", "launch.w0", "launch.z0", "vehicle.thrust", "vehicle.mass_flow",
            "vehicle.m0", "vehicle.cd", "vehicle.alpha_deg", "environment.g",
            "environment.scale_height", "vehicle.propellant_mass")

QUANTITIES = ("t", "x", "z", "u", "w", "speed", "gamma_deg", "mass")


# ---- the independent truth --------------------------------------------------------------------

def _symbols():
    names = ("t0 x0 z0 speed gamma_deg u0 w0 m0 thrust mass_flow propellant_mass area cd cl "
             "alpha_deg eps_deg g rho0 scale_height")
    return dict(zip(names.split(), sp.symbols(names)))


def _key_symbol(key: str) -> str:
    return key.rsplit(".", 1)[1]


@functools.lru_cache(maxsize=None)
def reference_system(velocity_form: str, keys: tuple[str, ...]):
    """Eq (1) of the paper in sympy, as a function of the case keys (``velocity_form``
    "polar": speed and gamma_deg, else u0 and w0), in the time tau since launch: the state's
    right-hand side, its Jacobian, its derivative with respect to each key, the initial state
    and its derivatives, the burn time and its derivatives -- lambdified."""
    k = _symbols()
    tau = sp.Symbol("tau")
    Y = sp.Matrix(sp.symbols("x z u w"))
    x, z, u, w = Y
    d2r = sp.pi / 180
    a, ae = k["alpha_deg"] * d2r, (k["alpha_deg"] + k["eps_deg"]) * d2r
    A = k["cd"] * sp.cos(a) + k["cl"] * sp.sin(a)      # eq (3b)
    B = k["cl"] * sp.cos(a) - k["cd"] * sp.sin(a)
    m = k["m0"] - k["mass_flow"] * tau                   # (2b)
    v = sp.sqrt(u ** 2 + w ** 2)
    rho = k["rho0"] * sp.exp(-(z - k["z0"]) / k["scale_height"])  # (4b), rho0 at the launch
    q = rho * k["area"] / 2 * v
    T = k["thrust"]
    du = (T * (sp.cos(ae) * u - sp.sin(ae) * w) / v - q * (A * u + B * w)) / m
    dw = (T * (sp.sin(ae) * u + sp.cos(ae) * w) / v - q * (A * w - B * u)) / m - k["g"]
    F = sp.Matrix([u, w, du, dw])
    if velocity_form == "polar":
        g0 = k["gamma_deg"] * d2r
        y0 = sp.Matrix([k["x0"], k["z0"], k["speed"] * sp.cos(g0), k["speed"] * sp.sin(g0)])
    else:
        y0 = sp.Matrix([k["x0"], k["z0"], k["u0"], k["w0"]])
    tb = k["propellant_mass"] / k["mass_flow"]
    P = [k[_key_symbol(key)] for key in keys]
    args = (tau, list(Y), list(k.values()))
    return dict(
        F=sp.lambdify(args, F, "numpy"),
        J=sp.lambdify(args, F.jacobian(Y), "numpy"),
        Fp=sp.lambdify(args, F.jacobian(sp.Matrix(P)), "numpy"),
        y0=sp.lambdify([list(k.values())], y0, "numpy"),
        y0p=sp.lambdify([list(k.values())], y0.jacobian(sp.Matrix(P)), "numpy"),
        tb=sp.lambdify([list(k.values())], tb, "numpy"),
        tbp=sp.lambdify([list(k.values())], sp.Matrix([tb]).jacobian(sp.Matrix(P)), "numpy"),
        mp=sp.lambdify([tau, list(k.values())], sp.Matrix([m]).jacobian(sp.Matrix(P)),
                       "numpy"),
        m=sp.lambdify([tau, list(k.values())], m, "numpy"),
        names=tuple(k))


def _values(d: dict, names) -> list[float]:
    flat = {}
    for section in ("environment", "launch", "vehicle"):
        flat.update(d[section])
    defaults = dict(t0=0.0, x0=0.0, z0=0.0, speed=0.0, gamma_deg=0.0, u0=0.0, w0=0.0)
    return [float(flat.get(n, defaults.get(n, 0.0))) for n in names]


def reference(d: dict, keys: tuple[str, ...]):
    """The end quantities of case dict ``d`` and their total derivatives with respect to
    ``keys`` by the sympy system integrated with DOP853 (rtol 1e-13): ``(values, jacobian,
    ground)``."""
    polar = "speed" in d["launch"]
    ref = reference_system("polar" if polar else "cartesian", keys)
    p = _values(d, ref["names"])
    n = len(keys)

    def f(tau, Z):
        y = Z[:4]
        S = Z[4:].reshape(4, n)
        J = np.array(ref["J"](tau, y, p), dtype=float)
        Fp = np.array(ref["Fp"](tau, y, p), dtype=float).reshape(4, n)
        return np.concatenate([np.array(ref["F"](tau, y, p), dtype=float).ravel(),
                               (J @ S + Fp).ravel()])

    def ground(tau, Z):
        return Z[1]
    ground.terminal, ground.direction = True, -1

    Z0 = np.concatenate([np.array(ref["y0"](p), dtype=float).ravel(),
                         np.array(ref["y0p"](p), dtype=float).reshape(4, n).ravel()])
    tb = float(ref["tb"](p))
    sol = solve_ivp(f, (0.0, tb), Z0, method="DOP853", rtol=1e-13, atol=1e-16, events=ground)
    assert sol.status in (0, 1)
    hit = sol.status == 1
    tau = float(sol.t_events[0][0]) if hit else tb
    Z = sol.y_events[0][0] if hit else sol.y[:, -1]
    y, S = Z[:4], Z[4:].reshape(4, n)
    fy = np.array(ref["F"](tau, y, p), dtype=float).ravel()
    dtau = -S[1] / fy[1] if hit else np.array(ref["tbp"](p), dtype=float).ravel()
    dy = S + np.outer(fy, dtau)
    dt0 = np.array([1.0 if k == "launch.t0" else 0.0 for k in keys])
    u, w = y[2], y[3]
    v2 = u * u + w * w
    mass_p = np.array(ref["mp"](tau, p), dtype=float).ravel()
    d_m = mass_p + (-p[ref["names"].index("mass_flow")]) * dtau
    jac = np.vstack([dt0 + dtau, dy, (u * dy[2] + w * dy[3]) / math.sqrt(v2),
                     (u * dy[3] - w * dy[2]) / v2 * 180.0 / math.pi, d_m])
    t0 = p[ref["names"].index("t0")]
    values = np.array([t0 + tau, *y, math.sqrt(v2), math.degrees(math.atan2(w, u)),
                       float(ref["m"](tau, p))])
    return values, jac, hit


def _scale(values: np.ndarray, d: dict, keys) -> np.ndarray:
    """The natural size of each derivative: the quantity's size over the key's (each at least
    one unit)."""
    ref = reference_system("polar" if "speed" in d["launch"] else "cartesian", tuple(keys))
    p = dict(zip(ref["names"], _values(d, ref["names"])))
    q = np.maximum(np.abs(values), 1.0)
    kv = np.array([max(abs(p[_key_symbol(k)]), 1.0) for k in keys])
    return q[:, None] / kv[None, :]


@pytest.mark.parametrize("d, keys, ends", [(CLIMBER, CLIMBER_KEYS, "burnout"),
                                           (LOB, LOB_KEYS, "ground")], ids=["burnout", "ground"])
def test_first_derivatives_equal_an_independent_variational_integration(d, keys, ends):
    res = gt.sensitivity(gt.case_from_dict(d), list(keys), tol=1e-12)
    values, jac, hit = reference(d, keys)
    assert hit == (ends == "ground")
    assert res.status is (gt.Status.GROUND_IMPACT if hit else gt.Status.BURNOUT)
    assert np.allclose(res.values, values, rtol=1e-10, atol=1e-7)
    floor = 1e-9 * _scale(values, d, keys)
    err = np.abs(res.jacobian - jac)
    bad = err > 1e-7 * np.abs(jac) + floor
    assert not bad.any(), [(QUANTITIES[i], keys[j], res.jacobian[i, j], jac[i, j])
                           for i, j in zip(*np.nonzero(bad))]
    if hit:  # the ground holds at the moved end
        assert np.all(np.abs(res.jacobian[2]) <= floor[2])


@pytest.mark.parametrize("d, key, h", [(CLIMBER, "vehicle.thrust", 20.0),
                                       (CLIMBER, "launch.gamma_deg", 1e-4),
                                       (CLIMBER, "vehicle.propellant_mass", 0.05),
                                       (LOB, "vehicle.mass_flow", 1e-3),
                                       (LOB, "environment.scale_height", 0.05)])
def test_central_differences_of_simulate_agree(d, key, h):
    case = gt.case_from_dict(d)
    res = gt.sensitivity(case, key)
    section, name = key.rsplit(".", 1)
    v0 = d[section][name]
    ends = [gt.simulate(point_case(case, [key], [v0 + s * h]), tol=1e-13).end for s in (1, -1)]
    # (the differences' noise: the rounding of the ends' positions over the step, in the
    # flight's distance -- what is left of an altitude of 0 at a ground impact)
    noise = 1e-15 * max(abs(res.value("x")), abs(res.value("z"))) / h
    for q in ("t", "x", "z", "u", "w", "mass"):
        fd = (getattr(ends[0], q) - getattr(ends[1], q)) / (2 * h)
        assert res.d(q, key) == pytest.approx(fd, rel=1e-5, abs=1e-9 * abs(res.value(q)) / h
                                              + noise), q


# ---- the result -------------------------------------------------------------------------------

def test_the_result_and_its_saved_document():
    case = gt.case_from_dict(CLIMBER)
    res = gt.sensitivity(case, ("vehicle.cd", "launch.gamma_deg"))
    traj = gt.simulate(case, tol=1e-12)
    assert res.quantities == QUANTITIES and res.wrt == ("vehicle.cd", "launch.gamma_deg")
    assert res.jacobian.shape == (8, 2) and not res.jacobian.flags.writeable
    assert res.value("z") == traj.end.z and res.value("mass") == traj.end.mass
    assert res.trajectory.end == traj.end and res.status is gt.Status.BURNOUT
    assert res.d("x", "launch.gamma_deg") == res.jacobian[1, 1]
    assert res.unit("z", "vehicle.cd") == "m" and res.unit("u", "launch.gamma_deg") == \
        "m/s per deg"
    d = res.to_dict()
    assert d["kind"] == "gravturn.sensitivity"
    assert d["settings"] == {"wrt": ["vehicle.cd", "launch.gamma_deg"], "method": "III",
                             "tol": 1e-12}
    again = gt.rerun(json.dumps(d))
    assert np.array_equal(again.jacobian, res.jacobian) and again.wrt == res.wrt
    with pytest.raises(InputError):
        res.d("z", "vehicle.thrust")
    with pytest.raises(InputError):
        res.value("altitude")


@pytest.mark.parametrize("make", [
    lambda: gt.case_from_dict(CLIMBER), lambda: gt.preset("paper-regular"),
    lambda: gt.case_from_dict(dict(CLIMBER, launch=dict(CLIMBER["launch"], gamma_deg=30.0))),
    lambda: _round(CLIMBER)], ids=["climber", "paper", "ground", "round"])
def test_the_end_values_are_the_end_states_own(make):
    """``.values`` (made at once on the flat earth, by the State's formulas) are the end
    state's attributes to the bit, at burn-out and at ground impact, flat or round, and
    ``.value(q)`` reads them."""
    res = gt.sensitivity(make(), ("vehicle.cd",))
    end = res.trajectory.end
    assert list(res.values) == [float(getattr(end, q)) for q in res.quantities]
    assert res.value("gamma_deg") == end.gamma_deg and res.value("speed") == end.speed
    assert not res.values.flags.writeable


def test_the_augmented_loop_of_a_plain_state_is_the_plain_loop():
    from gravturn.prepared import prepare
    from gravturn.series import continuation as cont
    for d in (CLIMBER, LOB):
        run = prepare(gt.case_from_dict(d), "III", 1e-12, 100_000)
        a = cont.propagate(run.kernel, run.code, run.ys, run.prm, run.job, run.events)
        b = cont.propagate_state(run.kernel, run.code, run.ys, run.prm, run.job, run.events)
        assert a[:2] == b[:2] and a[3] == b[3] and list(a[4:8]) == list(b[4])
        assert np.array_equal(a[2][:, :4], b[2][:, :4])
        assert np.array_equal(a[2][:, 4, :3], b[2][:, 4, :3])
        assert np.array_equal(a[8], b[5])


# ---- the refusals -----------------------------------------------------------------------------

def _with(d: dict, section: str, **kw) -> gt.Case:
    d = json.loads(json.dumps(d))
    d[section] = {**d.get(section, {}), **kw}
    return gt.case_from_dict(d)


def _round(d: dict) -> gt.Case:
    d = json.loads(json.dumps(d))
    env = {k: v for k, v in d.get("environment", {}).items() if k != "g"}
    d["environment"] = {**env, "earth": "round", "rotation_rate": 7.2921159e-5}
    return gt.case_from_dict(d)


@pytest.mark.parametrize("call, field", [
    (lambda: gt.sensitivity(gt.case_from_dict(CLIMBER), "vehicle.cd", method="I"), "method"),
    (lambda: gt.sensitivity(gt.case_from_dict(CLIMBER), "vehicle.cd", method="II"),
     "method"),  # (numeric differentiates: tests/test_sensitivity_numeric.py)
    # (a start from rest is covered since, by method III: tests/test_sensitivity_rest.py,
    # its second derivatives too, tests/test_sensitivity_rest_second.py; and by the numeric
    # reference since, to either order, in the same files)
    # (a rail and a kick are covered since, by method III: tests/test_sensitivity_liftoff.py,
    # and by the numeric reference, refused naming the method:
    # tests/test_sensitivity_numeric_liftoff.py; to second order by both since,
    # tests/test_sensitivity_second_liftoff.py)
    (lambda: gt.sensitivity(gt.case_from_dict(CLIMBER), "vehicle.name"), "wrt"),
    (lambda: gt.sensitivity(gt.case_from_dict(CLIMBER), "launch.rail_length"), "wrt"),
    (lambda: gt.sensitivity(gt.case_from_dict(CLIMBER), "stage.1.jettison_mass"), "wrt"),
    (lambda: gt.sensitivity(gt.case_from_dict(CLIMBER), "stage.2.cd"), "wrt"),
    (lambda: gt.sensitivity(gt.case_from_dict(CLIMBER), ["vehicle.cd", "vehicle.cd"]), "wrt"),
    (lambda: gt.sensitivity(gt.case_from_dict(CLIMBER), ["launch.speed", "launch.u0"]), "wrt"),
    (lambda: gt.sensitivity(gt.case_from_dict(CLIMBER), []), "wrt"),
    (lambda: gt.sensitivity(gt.case_from_dict(CLIMBER), "vehicle.cd", tol=1.0), "tol"),
    (lambda: gt.sensitivity("climber.toml", "vehicle.cd"), "case"),
    # a round earth by the numeric reference is covered since (its own variational system:
    # test_sensitivity_numeric_multi.py), and its events since (test_sensitivity_numeric_events.py:
    # the refusal of a non-event stays); its second derivatives there too since, with events
    # too (test_sensitivity_numeric_second.py)
    (lambda: gt.sensitivity(_round(CLIMBER), "vehicle.cd", method="numeric",
                            events="apogee"), "events"),
])
def test_what_this_slice_does_not_cover_is_refused(call, field):
    assert_refused(call, field)


def test_schedules_and_events_are_refused():
    # (stages and coasts are covered since: tests/test_sensitivity_stages.py)
    d = json.loads(json.dumps(CLIMBER))
    v = d.pop("vehicle")
    # (schedules are covered since: tests/test_sensitivity_schedules.py; the numeric
    # reference refused a linear one, naming stage.1.interpolate: it takes it since,
    # test_sensitivity_numeric_schedules.py, and its second derivatives since,
    # test_sensitivity_numeric_second.py; from rest they stay refused)
    sched = dict(d, stage=[dict(v, schedule=[dict(t=20.0, thrust=400000.0)],
                                interpolate="linear")])
    with pytest.raises(InputError, match="order"):
        gt.sensitivity(gt.case_from_dict(dict(sched, launch=dict(speed=0.0))), "stage.1.cd",
                       order=2)
    one = gt.case_from_dict(dict(d, stage=[v]))  # stage.1.X: the key of its one stage
    assert gt.sensitivity(one, "stage.1.cd").d("z", "stage.1.cd") == pytest.approx(
        gt.sensitivity(gt.case_from_dict(CLIMBER), "vehicle.cd").d("z", "vehicle.cd"),
        rel=1e-12)
    # (method III locates the case's events since: tests/test_sensitivity_events.py, the
    # numeric reference too: tests/test_sensitivity_numeric_events.py, to second order too:
    # tests/test_sensitivity_numeric_second.py)


# ---- the command ------------------------------------------------------------------------------

def test_the_command(tmp_path, capsys):
    path = tmp_path / "climber.toml"
    path.write_text(gt.dumps_toml(gt.case_from_dict(CLIMBER)))
    assert main(["sensitivity", str(path), "--wrt", "vehicle.thrust", "--wrt",
                 "launch.gamma_deg"]) == 0
    out = capsys.readouterr().out
    assert "d/d vehicle.thrust [per N]" in out and "d/d launch.gamma_deg [per deg]" in out
    assert main(["sensitivity", str(path), "--wrt", "vehicle.cd", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    res = gt.sensitivity(gt.case_from_dict(CLIMBER), "vehicle.cd")
    assert d["jacobian"]["z"]["vehicle.cd"] == res.d("z", "vehicle.cd")
    assert gt.rerun(d).d("z", "vehicle.cd") == res.d("z", "vehicle.cd")
    # (the paper's start from rest is differentiated since: its launch angle is no key)
    assert main(["sensitivity", "--preset", "paper", "--wrt", "launch.gamma_deg"]) == 2
    assert main(["sensitivity", str(path), "--wrt", "vehicle.interpolate"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 2 and "wrt" in err
