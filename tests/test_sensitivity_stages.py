"""gt.sensitivity of flights of several stages with coasts between them (method III), against
truth that shares none of its derivation:

- an independent variational integration in absolute time: eq (1) written here again in sympy
  for every arc (each stage's burn, each coast) as a function of the case keys themselves --
  the mass of a burn ``m0_K - c_K (t - t_ign_K)`` with the ignition time ``t_ign_K`` and the
  later stages' ``m0_K`` written in the keys, so that sympy's derivatives hold the motion of
  the arcs' time origins -- state and sensitivities integrated by scipy's DOP853 at rtol 1e-13
  arc by arc, the sensitivities jumping at every switching time ``t_s`` by the saltation
  ``S+ = S- + (f- - f+) dt_s/dp``, the end's motion added by the total-derivative formula
  (burn-out of the last stage, or the ground located by DOP853's event);
- central differences of gt.simulate with Richardson extrapolation for a few keys (a looser
  sanity check);
- the refusals, the command on a case file of several stages and gt.covariance over stage
  keys.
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
from gravturn.sensitivities.stage_keys import point_of

ENV = dict(g=9.80665, rho0=1.2, scale_height=8000.0)

#: Three stages, a coast after each of the first two (the second with aerodynamics of its
#: own): burn-out of stage 3 near 345 km.
THREE = dict(name="three", environment=ENV,
             launch=dict(t0=3.0, x0=100.0, z0=200.0, speed=90.0, gamma_deg=80.0),
             stage=[dict(m0=52000.0, thrust=1.0e6, mass_flow=300.0, propellant_mass=33000.0,
                         area=3.2, cd=0.3, cl=0.05, alpha_deg=1.0, eps_deg=0.5,
                         jettison_mass=4000.0, coast_time=4.0),
                    dict(thrust=2.2e5, mass_flow=70.0, propellant_mass=10500.0, area=2.2,
                         cd=0.27, cl=0.03, alpha_deg=-0.5, eps_deg=0.3, jettison_mass=1200.0,
                         coast_time=6.5, coast_cd=0.5, coast_area=2.5),
                    dict(thrust=3.0e4, mass_flow=10.0, propellant_mass=2000.0, area=1.5,
                         cd=0.25, cl=0.02, alpha_deg=0.4, eps_deg=-0.2)])
#: Two stages, too steep a climb for the weak second stage: back on the ground during its
#: burn, after a coast (velocity components form).
FALL = dict(name="fall", environment=dict(g=9.7, rho0=1.3, scale_height=7000.0),
            launch=dict(x0=0.0, z0=20.0, u0=40.0, w0=95.0),
            stage=[dict(m0=30000.0, thrust=6.0e5, mass_flow=200.0, propellant_mass=8000.0,
                        area=3.1, cd=0.4, cl=0.12, alpha_deg=-2.0, eps_deg=1.0,
                        jettison_mass=2500.0, coast_time=8.0),
                   dict(thrust=1.6e5, mass_flow=60.0, propellant_mass=12000.0, area=3.1,
                        cd=0.35, cl=0.1, alpha_deg=-1.0, eps_deg=0.5)])

#: One stage and a coast after it: the flight ends at the coast's end, the stage jettisoned.
COASTER = dict(name="coaster", environment=ENV,
               launch=dict(t0=0.0, x0=0.0, z0=0.0, speed=60.0, gamma_deg=75.0),
               stage=[dict(m0=21000.0, thrust=420000.0, mass_flow=140.0,
                           propellant_mass=15400.0, area=2.3, cd=0.32, cl=0.06, alpha_deg=1.5,
                           eps_deg=0.7, jettison_mass=3000.0, coast_time=30.0,
                           coast_alpha_deg=4.0)])

COASTER_KEYS = ("launch.gamma_deg", "launch.z0", "stage.1.m0", "stage.1.thrust",
                "stage.1.mass_flow", "stage.1.propellant_mass", "stage.1.jettison_mass",
                "stage.1.coast_time", "stage.1.coast_alpha_deg", "stage.1.area", "stage.1.cd",
                "stage.1.eps_deg", "environment.g", "environment.scale_height")
THREE_KEYS = ("launch.gamma_deg", "launch.speed", "launch.z0", "launch.x0", "launch.t0",
              "stage.1.m0", "stage.1.thrust", "stage.1.mass_flow", "stage.1.propellant_mass",
              "stage.1.jettison_mass", "stage.1.coast_time", "stage.1.cd", "stage.1.area",
              "stage.2.thrust", "stage.2.mass_flow", "stage.2.propellant_mass",
              "stage.2.alpha_deg", "stage.2.eps_deg", "stage.2.cl", "stage.2.jettison_mass",
              "stage.2.coast_time", "stage.2.coast_cd", "stage.2.coast_area", "stage.3.thrust",
              "stage.3.mass_flow", "stage.3.propellant_mass", "stage.3.cd",
              "environment.g", "environment.rho0", "environment.scale_height")
FALL_KEYS = ("launch.u0", "launch.w0", "launch.z0", "stage.1.m0", "stage.1.thrust",
             "stage.1.mass_flow", "stage.1.propellant_mass", "stage.1.jettison_mass",
             "stage.1.coast_time", "stage.1.cd", "stage.1.alpha_deg", "stage.1.eps_deg",
             "stage.2.thrust", "stage.2.mass_flow", "stage.2.propellant_mass", "stage.2.area",
             "stage.2.cl", "environment.g", "environment.rho0", "environment.scale_height")

QUANTITIES = ("t", "x", "z", "u", "w", "speed", "gamma_deg", "mass")
_STAGE = ("m0", "thrust", "mass_flow", "propellant_mass", "area", "cd", "cl", "alpha_deg",
          "eps_deg", "jettison_mass", "coast_time", "coast_area", "coast_cd", "coast_cl",
          "coast_alpha_deg")


# ---- the independent truth --------------------------------------------------------------------

def _flat(d: dict) -> dict[str, float]:
    """Every key of case dict ``d`` the truth is written in, with its value (``stage.K.x``)."""
    out = {f"environment.{k}": float(v) for k, v in d["environment"].items()}
    la = {"t0": 0.0, "x0": 0.0, "z0": 0.0, **d["launch"]}
    out.update({f"launch.{k}": float(v) for k, v in la.items()})
    for k, st in enumerate(d["stage"], 1):
        for name in _STAGE:
            if name in st:
                out[f"stage.{k}.{name}"] = float(st[name])
    return out


def _eq1(t, Y, s, thrust, m, area, cd, cl, alpha_deg, eps_deg):
    """Eq (1) in sympy: the right-hand side of the state ``Y`` for these engine and body
    quantities (expressions in the key symbols ``s``)."""
    x, z, u, w = Y
    d2r = sp.pi / 180
    a, ae = alpha_deg * d2r, (alpha_deg + eps_deg) * d2r
    A = cd * sp.cos(a) + cl * sp.sin(a)      # eq (3b)
    B = cl * sp.cos(a) - cd * sp.sin(a)
    v = sp.sqrt(u ** 2 + w ** 2)
    rho = s["environment.rho0"] * sp.exp(-(z - s["launch.z0"]) / s["environment.scale_height"])
    q = rho * area / 2 * v
    du = (thrust * (sp.cos(ae) * u - sp.sin(ae) * w) / v - q * (A * u + B * w)) / m
    dw = (thrust * (sp.sin(ae) * u + sp.cos(ae) * w) / v - q * (A * w - B * u)) / m \
        - s["environment.g"]
    return sp.Matrix([u, w, du, dw])


def _arcs(d: dict, s: dict):
    """The arcs of case dict ``d`` in the key symbols ``s``: ``(rhs, mass, t_end)`` of each,
    the right-hand side in the absolute time ``t``, the mass, the arc's end time -- every
    ignition time and later stage's m0 written in the keys."""
    t = sp.Symbol("t")
    Y = sp.Matrix(sp.symbols("x z u w"))
    out = []
    t_ign, m0 = s["launch.t0"], s["stage.1.m0"]
    for k, st in enumerate(d["stage"], 1):
        p = {n: s[f"stage.{k}.{n}"] for n in _STAGE if f"stage.{k}.{n}" in s}
        m = m0 - p["mass_flow"] * (t - t_ign)
        t_b = t_ign + p["propellant_mass"] / p["mass_flow"]
        out.append((_eq1(t, Y, s, p["thrust"], m, p["area"], p["cd"], p["cl"], p["alpha_deg"],
                         p["eps_deg"]), m, t_b))
        m0 = m0 - p["propellant_mass"] - p.get("jettison_mass", 0)
        t_ign = t_b
        if "coast_time" in p and st["coast_time"] > 0:
            t_ign = t_b + p["coast_time"]
            aero = [p.get("coast_" + n, p[n]) for n in ("area", "cd", "cl", "alpha_deg")]
            out.append((_eq1(t, Y, s, 0, m0, *aero, p["eps_deg"]), m0 + 0 * t, t_ign))
    return t, Y, out


@functools.lru_cache(maxsize=None)
def reference_system(text: str, keys: tuple[str, ...]):
    """The arcs of the case dict (its JSON ``text``) lambdified: for each, the right-hand
    side, its Jacobian in the state and in the keys, the mass and its key and time
    derivatives, the end time and its key derivatives; the launch state and its derivatives."""
    d = json.loads(text)
    names = tuple(_flat(d))
    s = {n: sp.Symbol(n.replace(".", "_")) for n in names}
    t, Y, arcs = _arcs(d, s)
    P = sp.Matrix([s[k] for k in keys])
    args = (t, list(Y), [s[n] for n in names])
    la = d["launch"]
    if "speed" in la:
        g0 = s["launch.gamma_deg"] * sp.pi / 180
        y0 = sp.Matrix([s["launch.x0"], s["launch.z0"], s["launch.speed"] * sp.cos(g0),
                        s["launch.speed"] * sp.sin(g0)])
    else:
        y0 = sp.Matrix([s["launch.x0"], s["launch.z0"], s["launch.u0"], s["launch.w0"]])
    pv = [s[n] for n in names]
    out = []
    for F, m, t_end in arcs:
        te = sp.Matrix([t_end])
        out.append(dict(F=sp.lambdify(args, F, "numpy"),
                        J=sp.lambdify(args, F.jacobian(Y), "numpy"),
                        Fp=sp.lambdify(args, F.jacobian(P), "numpy"),
                        m=sp.lambdify([t, pv], m, "numpy"),
                        mp=sp.lambdify([t, pv], sp.Matrix([m]).jacobian(P), "numpy"),
                        mt=sp.lambdify([t, pv], sp.diff(m, t), "numpy"),
                        te=sp.lambdify([pv], t_end, "numpy"),
                        tep=sp.lambdify([pv], te.jacobian(P), "numpy")))
    return dict(names=names, arcs=out, y0=sp.lambdify([pv], y0, "numpy"),
                y0p=sp.lambdify([pv], y0.jacobian(P), "numpy"))


def _vec(x, shape=None) -> np.ndarray:
    a = np.array(x, dtype=float)
    return a.reshape(shape) if shape else a.ravel()


def reference(d: dict, keys: tuple[str, ...]):
    """The end quantities of case dict ``d`` and their total derivatives with respect to
    ``keys`` by the sympy arcs integrated with DOP853 (rtol 1e-13) in absolute time, the
    saltation at every switching time: ``(values, jacobian, ground)``."""
    ref = reference_system(json.dumps(d), keys)
    flat = _flat(d)
    p = [flat[n] for n in ref["names"]]
    n = len(keys)
    y, S = _vec(ref["y0"](p)), _vec(ref["y0p"](p), (4, n))
    t = flat["launch.t0"]
    # at a fixed time, the launch at t0 moves the state by -f dt0/dp (the first switching time)
    S = S - np.outer(_vec(ref["arcs"][0]["F"](t, y, p)),
                     [1.0 if k == "launch.t0" else 0.0 for k in keys])
    for i, a in enumerate(ref["arcs"]):
        def f(tt, Z, a=a):
            yy, SS = Z[:4], Z[4:].reshape(4, n)
            J = _vec(a["J"](tt, yy, p), (4, 4))
            return np.concatenate([_vec(a["F"](tt, yy, p)),
                                   (J @ SS + _vec(a["Fp"](tt, yy, p), (4, n))).ravel()])

        def ground(tt, Z):
            return Z[1]
        ground.terminal, ground.direction = True, -1
        te = float(a["te"](p))
        sol = solve_ivp(f, (t, te), np.concatenate([y, S.ravel()]), method="DOP853",
                        rtol=1e-13, atol=1e-16, events=ground)
        assert sol.status in (0, 1)
        hit = sol.status == 1
        t = float(sol.t_events[0][0]) if hit else te
        Z = sol.y_events[0][0] if hit else sol.y[:, -1]
        y, S = Z[:4], Z[4:].reshape(4, n)
        fm = _vec(a["F"](t, y, p))
        dte = -S[1] / fm[1] if hit else _vec(a["tep"](p))
        if hit or i == len(ref["arcs"]) - 1:
            break
        fp = _vec(ref["arcs"][i + 1]["F"](t, y, p))
        S = S + np.outer(fm - fp, dte)  # the saltation at the switching time t_s = te
    dy = S + np.outer(fm, dte)
    u, w = y[2], y[3]
    v2 = u * u + w * w
    d_m = _vec(a["mp"](t, p)) + float(a["mt"](t, p)) * dte
    jac = np.vstack([dte, dy, (u * dy[2] + w * dy[3]) / math.sqrt(v2),
                     (u * dy[3] - w * dy[2]) / v2 * 180.0 / math.pi, d_m])
    values = np.array([t, *y, math.sqrt(v2), math.degrees(math.atan2(w, u)),
                       float(a["m"](t, p))])
    return values, jac, hit


def _scale(values: np.ndarray, d: dict, keys) -> np.ndarray:
    """The natural size of each derivative: the quantity's size over the key's (each at least
    one unit)."""
    flat = _flat(d)
    q = np.maximum(np.abs(values), 1.0)
    kv = np.array([max(abs(flat[k]), 1.0) for k in keys])
    return q[:, None] / kv[None, :]


def _misses(got: np.ndarray, want: np.ndarray, floor: np.ndarray, keys) -> list:
    """The entries of ``got`` off ``want`` by more than 1e-7 relative plus ``floor``."""
    off = np.abs(got - want) > 1e-7 * np.abs(want) + floor
    return [(QUANTITIES[i], keys[j], got[i, j], want[i, j]) for i, j in np.argwhere(off)]


#: The flat-earth flights of several arcs against the independent truth (shared with the
#: numeric reference's tests).
STAGE_CASES = [pytest.param(THREE, THREE_KEYS, "burnout", id="three-stages-coasts"),
               pytest.param(FALL, FALL_KEYS, "ground", id="ground-in-stage-2"),
               pytest.param(COASTER, COASTER_KEYS, "coast", id="final-coast")]


@pytest.mark.parametrize("d, keys, ends", STAGE_CASES)
def test_first_derivatives_equal_an_independent_variational_integration(d, keys, ends):
    case = gt.case_from_dict(d)
    values, jac, hit = reference(d, keys)
    res = gt.sensitivity(case, list(keys), tol=1e-12)
    expected = gt.Status.GROUND_IMPACT if ends == "ground" else gt.Status.BURNOUT
    assert res.status is expected and hit == (ends == "ground")
    assert np.allclose(res.values, values, rtol=1e-10, atol=1e-7)
    floor = 1e-9 * _scale(values, d, keys)
    assert _misses(res.jacobian, jac, floor, keys) == []
    if hit:  # the ground holds at the moved end
        assert np.all(np.abs(res.jacobian[2]) <= floor[2])
    elif ends == "burnout":  # the last stage burns out at m1: only the stages' masses move it
        assert res.d("mass", "stage.3.propellant_mass") == pytest.approx(-1.0, abs=1e-12)
    else:  # the end of the coast: its length moves the end time one for one
        assert res.d("t", "stage.1.coast_time") == pytest.approx(1.0, abs=1e-12)
        assert res.d("mass", "stage.1.jettison_mass") == pytest.approx(-1.0, abs=1e-12)


def _richardson(d: dict, key: str, h: float) -> np.ndarray:
    """``d(t, x, z, u, w, mass)/d(key)`` by central differences of gt.simulate (tol 1e-13) at
    steps h and 2h, Richardson-extrapolated; later stages' m0 follow the stage before."""
    case = gt.case_from_dict(d)
    v0 = _flat(d)[key]
    ends = {}
    for sgn in (1, -1, 2, -2):
        e = gt.simulate(point_of(case, [key], [v0 + sgn * h]), tol=1e-13).end
        ends[sgn] = np.array([e.t, e.x, e.z, e.u, e.w, e.mass])
    d1 = (ends[1] - ends[-1]) / (2 * h)
    d2 = (ends[2] - ends[-2]) / (4 * h)
    return (4 * d1 - d2) / 3


@pytest.mark.parametrize("d, key, h", [(THREE, "stage.1.jettison_mass", 0.5),
                                       (THREE, "stage.2.coast_time", 0.01),
                                       (THREE, "stage.1.propellant_mass", 0.5),
                                       (FALL, "stage.1.coast_time", 0.01),
                                       (FALL, "stage.1.m0", 0.5)])
def test_central_differences_of_simulate_agree(d, key, h):
    res = gt.sensitivity(gt.case_from_dict(d), key)
    fd = _richardson(d, key, h)
    for i, q in enumerate(("t", "x", "z", "u", "w", "mass")):
        assert res.d(q, key) == pytest.approx(fd[i], rel=1e-6, abs=1e-9 * max(
            abs(res.value(q)), 1.0) / h), q


# ---- keys, refusals, the command, covariance --------------------------------------------------

#: Keys a flight of stages refuses, and a phrase of each refusal.
REFUSED = {"stage.2.m0": "m1 - jettison_mass of the stage before",
           "vehicle.thrust": "stage.K.thrust with K = 1..3", "stage.3.coast_time": "no coast arc",
           "stage.4.cd": "a numeric key", "stage.1.exit_area": "stage 1 has exit_area = 0",
           "stage.1.schedule": "a numeric key"}


@pytest.mark.parametrize("key", sorted(REFUSED))
def test_keys_a_flight_of_stages_cannot_take_are_refused(key):
    with pytest.raises(InputError) as e:
        gt.sensitivity(gt.case_from_dict(THREE), key)
    text = str(e.value)
    assert (e.value.field, REFUSED[key] in text, text.count("\n")) == ("wrt", True, 0)


def _later_linear() -> gt.Case:
    d = json.loads(json.dumps(THREE))
    d["stage"][1]["schedule"] = [dict(t=10.0, thrust=2.0e5)]
    d["stage"][1]["interpolate"] = "linear"
    return gt.case_from_dict(d)


LATER_KEYS = ["stage.1.cd", "stage.2.schedule.1.thrust", "stage.2.schedule.1.t"]


def test_a_linear_schedule_in_a_later_stage_by_the_numeric_reference():
    # (schedules are covered by method III since: tests/test_sensitivity_schedules.py; the
    # numeric reference refused a linear one, naming stage.2.interpolate, and takes it since:
    # tests/test_sensitivity_numeric_schedules.py -- here as method III's, and its second
    # derivatives since, as method III's too: below and tests/test_sensitivity_numeric_second.py)
    case, keys = _later_linear(), LATER_KEYS
    res = gt.sensitivity(case, keys, method="numeric")
    iii = gt.sensitivity(case, keys)
    scale = np.maximum(np.abs(iii.values), 1.0)[:, None]
    assert np.all(np.abs(res.jacobian - iii.jacobian) <= 1e-9 * np.abs(iii.jacobian)
                  + 1e-11 * scale)


@pytest.mark.slow
def test_the_second_derivatives_of_a_later_linear_schedule_by_the_numeric_reference():
    # (the default set checks the numeric reference's second derivatives of a linear schedule
    # against independent truth: test_sensitivity_numeric_second.py; here three stages, as
    # method III's)
    case, keys = _later_linear(), LATER_KEYS
    two = gt.sensitivity(case, keys[1:], method="numeric", order=2)
    iii2 = gt.sensitivity(case, keys[1:], order=2)
    size = np.abs(iii2.hessian).reshape(len(iii2.hessian), -1).max(axis=1)[:, None, None]
    assert np.all(np.abs(two.hessian - iii2.hessian) <= 1e-8 * np.abs(iii2.hessian)
                  + 1e-9 * size)


def test_the_result_of_a_flight_of_stages():
    res = gt.sensitivity(gt.case_from_dict(THREE), ("stage.2.thrust", "stage.1.coast_time"))
    assert res.unit("z", "stage.2.thrust") == "m/N" and res.unit("z", "stage.1.coast_time") \
        == "m/s"
    assert res.value("t") == res.trajectory.end.t and res.status is gt.Status.BURNOUT
    again = gt.rerun(json.dumps(res.to_dict()))
    assert np.array_equal(again.jacobian, res.jacobian)


def test_the_command_on_a_case_file_of_stages(tmp_path, capsys):
    path = tmp_path / "three.toml"
    path.write_text(gt.dumps_toml(gt.case_from_dict(THREE)))
    assert main(["sensitivity", str(path), "--wrt", "stage.2.thrust", "--wrt",
                 "stage.1.jettison_mass", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    res = gt.sensitivity(gt.case_from_dict(THREE), ["stage.2.thrust", "stage.1.jettison_mass"])
    assert d["jacobian"]["z"]["stage.2.thrust"] == res.d("z", "stage.2.thrust")
    assert main(["sensitivity", str(path), "--wrt", "stage.2.m0"]) == 2
    assert "stage.2.m0" in capsys.readouterr().err


def test_covariance_over_stage_keys():
    disp = {"stage.1.propellant_mass": ("normal", 30.0), "stage.2.thrust": ("normal", 500.0),
            "stage.1.coast_time": ("uniform", 3.9, 4.1)}
    cov = gt.covariance(gt.case_from_dict(THREE), disp)
    # the independent derivatives at the means (the nominal keys; the coast's uniform
    # dispersion is centred on its 4 s)
    _, J, _ = reference(THREE, tuple(disp))
    var = np.array([30.0 ** 2, 500.0 ** 2, 0.2 ** 2 / 12])
    want = (J * var) @ J.T
    scale = np.sqrt(np.outer(np.diag(want), np.diag(want)))
    assert np.all(np.abs(cov.cov - want) <= 1e-6 * scale + 1e-12), cov.cov - want
    assert cov.warnings == ()
