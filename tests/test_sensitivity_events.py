"""gt.sensitivity at the flight's events (``events=``, the case's ``[[event]]`` tables,
``SensitivityResult.event_d``), against truth that shares none of its derivation:

- the independent variational integration of tests/test_sensitivity_stages.py (eq (1) in
  sympy for every arc in absolute time, written in the case keys, DOP853 at rtol 1e-13, the
  saltation at every switching time), with the events located by DOP853's own event finder
  on that integration: each event function written here in sympy (altitude ``z - level``,
  vertical speed ``w - level``, path angle ``atan2(w, u) - level``), its gradient taken by
  sympy, and the derivative of the event time by the implicit-function formula
  ``dt_e/dp = -(g_y S)/(g_y f)`` at the located time, ``dy/dp = S + f dt_e/dp``;
- for recorded events on one stage and on stages with coasts (an apogee in a coast, an
  altitude crossed twice, a path angle), and terminal events that end the flight (one stage,
  and within stage 2 of three);
- the result's API for events, its saved document and gt.rerun, the command.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
import sympy as sp
from scipy.integrate import solve_ivp

import gravturn as gt
from gravturn.cli import main
from gravturn.errors import InputError
from test_sensitivity_stages import FALL, THREE, reference_system
from refusals import assert_refused

QUANTITIES = ("t", "x", "z", "u", "w", "speed", "gamma_deg", "mass")

#: One stage written with a stage table (a steep climb from a hill to burn-out at t = 122.5 s,
#: the path angle from 84 deg down to 81.8 deg).
ONE = dict(name="one", environment=dict(g=9.80665, rho0=1.1, scale_height=8500.0),
           launch=dict(t0=12.5, x0=300.0, z0=450.0, speed=80.0, gamma_deg=84.0),
           stage=[dict(m0=21000.0, thrust=420000.0, mass_flow=140.0, propellant_mass=15400.0,
                       area=2.3, cd=0.32, cl=0.06, alpha_deg=1.5, eps_deg=0.7)])
#: Two stages with a long coast between them: the apogee in the coast, back on the ground in
#: stage 2 (3000 m crossed on the way up and on the way down).
ARCH = json.loads(json.dumps(FALL))
ARCH["stage"][0]["coast_time"] = 40.0

ONE_KEYS = ("launch.gamma_deg", "launch.speed", "launch.z0", "launch.t0", "stage.1.thrust",
            "stage.1.mass_flow", "stage.1.propellant_mass", "stage.1.m0", "stage.1.cd",
            "stage.1.alpha_deg", "environment.g", "environment.scale_height")
ARCH_KEYS = ("launch.u0", "launch.w0", "launch.z0", "stage.1.m0", "stage.1.thrust",
             "stage.1.mass_flow", "stage.1.propellant_mass", "stage.1.jettison_mass",
             "stage.1.coast_time", "stage.1.cd", "stage.2.thrust", "stage.2.mass_flow",
             "stage.2.cl", "environment.g", "environment.rho0")
THREE_KEYS = ("launch.gamma_deg", "launch.t0", "stage.1.thrust", "stage.1.propellant_mass",
              "stage.1.jettison_mass", "stage.1.coast_time", "stage.2.thrust",
              "stage.2.mass_flow", "stage.2.alpha_deg", "stage.3.thrust",
              "environment.scale_height")

E = gt.Event
#: (case dict, keys, the caller's events, the case's own [[event]] tables, how it ends)
CASES = {
    "one-stage-recorded": (ONE, ONE_KEYS, (E(kind="altitude", value=3000.0, direction="rising"),
                                           E(kind="path_angle", value=83.0)),
                           [dict(kind="vertical_speed", value=600.0)], "burnout"),
    "one-stage-terminal": (ONE, ONE_KEYS, (E(kind="path_angle", value=82.2, terminal=True),),
                           [dict(kind="altitude", value=2000.0)], "event"),
    "apogee-in-a-coast": (ARCH, ARCH_KEYS, (E(kind="apogee"), E(kind="altitude", value=3000.0),
                                            E(kind="path_angle", value=30.0)), [], "ground"),
    # two crossings in one step (22.6-28.1 s), the later listed first: the step loop records
    # them by their order in the table, the result lists them in time (a review found the
    # sensitivities refusing this flight, "located other events than the plain flight")
    "two-in-one-step": (ONE, ONE_KEYS[:6], (E(kind="altitude", value=2600.0),
                                            E(kind="vertical_speed", value=205.0)), [],
                        "burnout"),
    "terminal-in-stage-2": (THREE, THREE_KEYS, (E(kind="path_angle", value=30.0),),
                            [dict(kind="altitude", value=150000.0, terminal=True,
                                  name="150 km")], "event"),
}


# ---- the independent truth --------------------------------------------------------------------

def _value_of(d: dict, name: str) -> float:
    """The value in case dict ``d`` of the truth's key ``name`` (``stage.K.x``, ``launch.x``,
    ``environment.x``)."""
    parts = name.split(".")
    if parts[0] == "stage":
        return float(d["stage"][int(parts[1]) - 1][parts[2]])
    return float(d[parts[0]].get(parts[1], 0.0))


def _function(e: gt.Event):
    """The event function of ``e`` in sympy, of the state symbols: ``(g, Y)``."""
    Y = sp.Matrix(sp.symbols("x z u w"))
    x, z, u, w = Y
    if e.kind == "altitude":
        g = z - e.value
    elif e.kind in ("apogee", "vertical_speed"):
        g = w - e.value
    else:
        g = sp.atan2(w, u) - e.value * sp.pi / 180
    return g, Y


def _scipy_events(events):
    """The DOP853 event functions (the ground first) and each one's gradient ``g_y``."""
    def ground(t, Z):
        return Z[1]
    ground.terminal, ground.direction = True, -1
    fns, grads = [ground], [lambda y: np.array([0.0, 1.0, 0.0, 0.0])]
    for e in events:
        g, Y = _function(e)
        gl = sp.lambdify([list(Y)], g, "numpy")
        gy = sp.lambdify([list(Y)], sp.Matrix([g]).jacobian(Y), "numpy")

        def f(t, Z, gl=gl):
            return float(gl(Z[:4]))
        f.terminal = e.terminal
        f.direction = {"rising": 1.0, "falling": -1.0}.get(e.direction, 0.0)
        if e.kind == "apogee":
            f.direction = -1.0
        fns.append(f)
        grads.append(lambda y, gy=gy: np.array(gy(y), dtype=float).ravel())
    return fns, grads


def _point(a, p, t, Z, n, dte):
    """The quantities and their total derivatives at time ``t`` on arc ``a`` (its lambdified
    truth) where the time moves by ``dte``."""
    y, S = Z[:4], Z[4:].reshape(4, n)
    fy = np.array(a["F"](t, y, p), dtype=float).ravel()
    dy = S + np.outer(fy, dte)
    u, w = y[2], y[3]
    v2 = u * u + w * w
    d_m = np.array(a["mp"](t, p), dtype=float).ravel() + float(a["mt"](t, p)) * dte
    jac = np.vstack([dte, dy, (u * dy[2] + w * dy[3]) / math.sqrt(v2),
                     (u * dy[3] - w * dy[2]) / v2 * 180.0 / math.pi, d_m])
    values = np.array([t, *y, math.sqrt(v2), math.degrees(math.atan2(w, u)),
                       float(a["m"](t, p))])
    return values, jac


def reference(d: dict, keys: tuple[str, ...], events: tuple):
    """The end of the flight of case dict ``d`` with ``events`` (all of them, the case's
    included) and every located event: ``(end, points)``, ``end = (values, jacobian, how)``,
    ``points`` a list of ``(name, values, jacobian)`` in time order -- by the sympy arcs in
    absolute time with DOP853 (rtol 1e-13), its event finder locating the events."""
    ref = reference_system(json.dumps(d), keys)
    p = [_value_of(d, n) for n in ref["names"]]
    n = len(keys)
    y, S = np.array(ref["y0"](p), dtype=float).ravel(), np.array(ref["y0p"](p),
                                                                dtype=float).reshape(4, n)
    t = _value_of(d, "launch.t0")
    dt0 = np.array([1.0 if k == "launch.t0" else 0.0 for k in keys])
    S = S - np.outer(np.array(ref["arcs"][0]["F"](t, y, p), dtype=float).ravel(), dt0)
    fns, grads = _scipy_events(events)
    names = ["ground_impact"] + [e.name for e in events]
    points = []
    for i, a in enumerate(ref["arcs"]):
        def f(tt, Z, a=a):
            yy, SS = Z[:4], Z[4:].reshape(4, n)
            J = np.array(a["J"](tt, yy, p), dtype=float).reshape(4, 4)
            return np.concatenate([np.array(a["F"](tt, yy, p), dtype=float).ravel(),
                                   (J @ SS + np.array(a["Fp"](tt, yy, p), dtype=float)
                                    .reshape(4, n)).ravel()])
        te = float(a["te"](p))
        sol = solve_ivp(f, (t, te), np.concatenate([y, S.ravel()]), method="DOP853",
                        rtol=1e-13, atol=1e-16, events=fns)
        assert sol.status in (0, 1)
        found = sorted((float(tt), j, ZZ) for j in range(len(fns))
                       for tt, ZZ in zip(sol.t_events[j], sol.y_events[j]))
        for tt, j, ZZ in found:
            g = grads[j](ZZ[:4])
            fy = np.array(a["F"](tt, ZZ[:4], p), dtype=float).ravel()
            dte = -(g @ ZZ[4:].reshape(4, n)) / (g @ fy)  # the implicit function g(y(t_e)) = 0
            points.append((names[j],) + _point(a, p, tt, ZZ, n, dte))
        if sol.status == 1:  # a terminal event (the ground or the caller's): the end
            return points[-1][1:] + ("ground" if found[-1][1] == 0 else "event",), points
        t, Z = te, sol.y[:, -1]
        y, S = Z[:4], Z[4:].reshape(4, n)
        dte = np.array(a["tep"](p), dtype=float).ravel()
        if i == len(ref["arcs"]) - 1:
            return _point(a, p, t, Z, n, dte) + ("burnout",), points
        fm = np.array(a["F"](t, y, p), dtype=float).ravel()
        fp = np.array(ref["arcs"][i + 1]["F"](t, y, p), dtype=float).ravel()
        S = S + np.outer(fm - fp, dte)  # the saltation at the switching time
    raise AssertionError("no arcs")


def _floor(values: np.ndarray, d: dict, keys) -> np.ndarray:
    """1e-9 times the natural size of each derivative: the quantity's size over the key's."""
    kv = np.array([max(abs(_value_of(d, k)), 1.0) for k in keys])
    return 1e-9 * np.maximum(np.abs(values), 1.0)[:, None] / kv[None, :]


def _misses(got: np.ndarray, want: np.ndarray, floor: np.ndarray, keys, where: str) -> list:
    off = np.abs(got - want) > 1e-7 * np.abs(want) + floor
    return [(where, QUANTITIES[i], keys[j], got[i, j], want[i, j]) for i, j in np.argwhere(off)]


def _case(d: dict, own: list) -> tuple[gt.Case, dict]:
    """The case of ``d`` with its own ``[[event]]`` tables ``own``, and that case dict."""
    full = dict(json.loads(json.dumps(d)), event=own) if own else d
    return gt.case_from_dict(full), full


# ---- against the truth ------------------------------------------------------------------------

@pytest.mark.parametrize("name", sorted(CASES))
def test_event_derivatives_equal_an_independent_variational_integration(name):
    d, keys, extra, own, ends = CASES[name]
    case, _ = _case(d, own)
    res = gt.sensitivity(case, list(keys), events=extra)
    (values, jac, how), points = reference(d, keys, tuple(case.events) + extra)
    status = {"burnout": gt.Status.BURNOUT, "ground": gt.Status.GROUND_IMPACT,
              "event": gt.Status.EVENT}
    assert how == ends and res.status is status[ends]
    assert np.allclose(res.values, values, rtol=1e-10, atol=1e-7)
    bad = _misses(res.jacobian, jac, _floor(values, d, keys), keys, "end")
    assert [n for n, _ in res.events] == [p[0] for p in points]
    for e, (ev_name, ev_values, ev_jac) in enumerate(points):
        assert np.allclose(res.event_values[e], ev_values, rtol=1e-10, atol=1e-7), ev_name
        assert res.events[e][1] == pytest.approx(ev_values[0], rel=1e-12)
        bad += _misses(res.event_jacobians[e], ev_jac, _floor(ev_values, d, keys), keys,
                       f"{ev_name} #{e}")
    assert bad == []
    if ends == "event":  # the end is the terminal event: the derivatives are its own (the
        # same point by two paths, to rounding of each key's column)
        floor = 1e-15 * np.max(np.abs(res.jacobian), axis=0)
        assert np.all(np.abs(res.event_jacobians[-1] - res.jacobian)
                      <= 1e-13 * np.abs(res.jacobian) + floor)


def test_the_event_function_holds_at_the_moved_event():
    """At every crossing the derivative of the event function vanishes: the altitude's z, the
    apogee's w and the path angle's gamma do not move with any key."""
    d, keys, extra, own, _ = CASES["apogee-in-a-coast"]
    res = gt.sensitivity(gt.case_from_dict(d), list(keys), events=extra)
    q_of = {"apogee": "w", "altitude=3000": "z", "path_angle=30": "gamma_deg",
            "ground_impact": "z"}
    for e, (n, _) in enumerate(res.events):
        i = QUANTITIES.index(q_of[n])
        floor = _floor(res.event_values[e], d, keys)[i]
        assert np.all(np.abs(res.event_jacobians[e, i]) <= 10 * floor), n


# ---- the result, its document, the command ----------------------------------------------------

def test_the_result_of_a_flight_with_events():
    d, keys, extra, own, _ = CASES["apogee-in-a-coast"]
    res = gt.sensitivity(gt.case_from_dict(d), ["stage.1.coast_time", "stage.2.thrust"],
                         events=extra)
    names = [n for n, _ in res.events]
    assert names.count("altitude=3000") == 2 and names[-1] == "ground_impact"
    up, down = res.event_time("altitude=3000"), res.event_time("altitude=3000", k=1)
    assert up < res.event_time("apogee") < down and res.event_time("altitude=3000", -1) == down
    crossings = [i for i, n in enumerate(names) if n == "altitude=3000"]
    assert res.event_d("altitude=3000", "t", "stage.1.coast_time", k=1) == \
        res.event_jacobians[crossings[1], 0, 0]
    # (the same point by two paths: the event's crossing and the end, to rounding)
    assert res.event_d("ground_impact", "x", "stage.2.thrust") == pytest.approx(
        res.d("x", "stage.2.thrust"), rel=1e-13)
    assert res.event_value("apogee", "w") == pytest.approx(0.0, abs=1e-6)
    assert res.event_jacobians.shape == (len(names), 8, 2)
    assert not res.event_jacobians.flags.writeable
    for bad, field in ((lambda: res.event_d("max_q", "z", "stage.2.thrust"), "event"),
                       (lambda: res.event_d("apogee", "z", "stage.2.thrust", k=1), "k"),
                       (lambda: res.event_d("apogee", "z", "vehicle.cd"), "key"),
                       (lambda: res.event_d("apogee", "height", "stage.2.thrust"),
                        "quantity")):
        assert_refused(bad, field)
    with pytest.raises(InputError, match="max_q"):
        res.event_d("max_q", "z", "stage.2.thrust")
    doc = res.to_dict()
    assert [e["name"] for e in doc["events"]] == names
    assert doc["events"][0]["jacobian"]["z"]["stage.2.thrust"] == \
        res.event_d(names[0], "z", "stage.2.thrust")
    assert [e["name"] for e in doc["case"]["event"]] == [e.name for e in extra]
    again = gt.rerun(json.dumps(doc))
    assert again.events == res.events
    assert np.array_equal(again.event_jacobians, res.event_jacobians)
    plain = gt.sensitivity(gt.case_from_dict(d), "stage.2.thrust")
    assert [n for n, _ in plain.events] == ["ground_impact"] and plain.event_d(
        "ground_impact", "z", "stage.2.thrust") == pytest.approx(0.0, abs=1e-9)


def test_events_are_refused_where_not_covered():
    case = gt.case_from_dict(ONE)
    for bad, field in ((lambda: gt.sensitivity(case, "stage.1.cd", events="apogee"), "events"),
                       (lambda: gt.sensitivity(case, "stage.1.cd", events=[1.0]), "events")):
        # (the numeric reference locates events since: test_sensitivity_numeric_events.py;
        # with second derivatives too since: test_sensitivity_numeric_second.py)
        assert_refused(bad, field)
    res = gt.sensitivity(case, "stage.1.cd")
    assert res.events == () and res.event_jacobians.shape == (0, 8, 1)
    assert "events" not in res.to_dict()
    with pytest.raises(InputError, match="none was located"):
        res.event_d("apogee", "z", "stage.1.cd")


def test_the_command_with_events(tmp_path, capsys):
    path = tmp_path / "one.toml"
    path.write_text(gt.dumps_toml(gt.case_from_dict(ONE)))
    assert main(["sensitivity", str(path), "--wrt", "stage.1.thrust", "--event",
                 "altitude=3000:rising", "--event", "path_angle=83"]) == 0
    out = capsys.readouterr().out
    assert "at burn-out" in out and "at event altitude=3000, t = " in out and \
        "at event path_angle=83, t = " in out
    assert main(["sensitivity", str(path), "--wrt", "stage.1.thrust", "--event",
                 "path_angle=82.2:terminal", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    res = gt.sensitivity(gt.case_from_dict(ONE), "stage.1.thrust",
                         events=E(kind="path_angle", value=82.2, terminal=True))
    assert doc["status"] == gt.Status.EVENT.value and res.status is gt.Status.EVENT
    assert doc["jacobian"]["z"]["stage.1.thrust"] == res.d("z", "stage.1.thrust")
    assert gt.rerun(doc).d("z", "stage.1.thrust") == res.d("z", "stage.1.thrust")
    assert "at event path_angle=82.2" in res.table().splitlines()[0]
    assert main(["sensitivity", str(path), "--wrt", "stage.1.thrust", "--event",
                 "altitude=3000", "--method", "numeric", "--order", "2"]) == 0
    assert "at event altitude=3000" in capsys.readouterr().out


def test_the_command_says_when_an_event_is_never_located(capsys):
    # (paper-regular climbs to burn-out: no apogee; an altitude it passes is located)
    assert main(["sensitivity", "--preset", "paper-regular", "--wrt", "vehicle.thrust",
                 "--event", "apogee", "--event", "altitude=20000"]) == 0
    err = capsys.readouterr().err
    assert "the event 'apogee' was not located" in err
    assert "altitude=20000" not in err
