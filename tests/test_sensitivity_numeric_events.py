"""gt.sensitivity(method="numeric") at the flight's events: the case's ``[[event]]`` tables and
the caller's ``events=``, recorded and terminal, located by DOP853's event finder on the
augmented flight (gravturn.sensitivities.reference_events) and composed arc to arc as method
III's (multiarc.compose_arcs), against truth that shares none of its derivation:

- flat earth, one stage and stages with coasts: the independent sympy variational
  integration of tests/test_sensitivity_events.py (eq (1) written again in the case keys,
  each event function and its gradient in sympy, DOP853's own event finder at rtol 1e-13,
  the implicit-function formula for the event time's motion) -- to 1e-7 relative plus 1e-9
  of each derivative's scale;
- round, rotating earth, two stages with a coast: Richardson-extrapolated central
  differences of the Cartesian inertial integration of tests/test_round_earth.py, its own
  terminal altitude event (none of the kernel's formulation or its variational equations);

and, as a second check, numeric against method III on the same flights (1e-9 relative).
The plain numeric flight (gt.simulate(case, "numeric", events=...)) locates the same events:
the result's trajectory is that flight.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

import gravturn as gt
from gravturn.cli import main
from gravturn.sensitivities.stage_keys import point_of
from refusals import assert_refused
from test_round_earth import OMEGA, ROTATING, _two_stage, truth_jacobian
from test_sensitivity_events import CASES, ONE, _case, _floor, _misses, reference

TOL = 1e-12
E = gt.Event


def _numeric(case: gt.Case, keys, extra=()) -> gt.SensitivityResult:
    return gt.sensitivity(case, list(keys), method="numeric", tol=TOL, events=extra)


def _near(got: np.ndarray, want: np.ndarray, floor: np.ndarray) -> bool:
    """numeric against method III: within 1e-9 relative plus a hundredth of the truth's
    floor (1e-11 of each derivative's scale)."""
    return bool(np.all(np.abs(got - want) <= 1e-9 * np.abs(want) + 1e-2 * floor))


# ---- the flat earth: the independent variational integration with its own event finder -----

@pytest.mark.parametrize("name", sorted(CASES))
def test_numeric_event_derivatives_equal_the_independent_truth_and_method_iii(name):
    d, keys, extra, own, ends = CASES[name]
    case, _ = _case(d, own)
    res = _numeric(case, keys, extra)
    (values, jac, how), points = reference(d, keys, tuple(case.events) + extra)
    status = {"burnout": gt.Status.BURNOUT, "ground": gt.Status.GROUND_IMPACT,
              "event": gt.Status.EVENT}
    assert how == ends and res.status is status[ends] and res.method == "numeric"
    assert np.allclose(res.values, values, rtol=1e-10, atol=1e-7)
    bad = _misses(res.jacobian, jac, _floor(values, d, keys), keys, "end")
    assert [n for n, _ in res.events] == [p[0] for p in points]
    iii = gt.sensitivity(case, list(keys), tol=TOL, events=extra)
    assert [n for n, _ in iii.events] == [n for n, _ in res.events]
    for e, (ev_name, ev_values, ev_jac) in enumerate(points):
        assert np.allclose(res.event_values[e], ev_values, rtol=1e-10, atol=1e-7), ev_name
        assert res.events[e][1] == pytest.approx(ev_values[0], rel=1e-11)  # (DOP853 at 1e-12)
        floor = _floor(ev_values, d, keys)
        bad += _misses(res.event_jacobians[e], ev_jac, floor, keys, f"{ev_name} #{e}")
        assert _near(res.event_jacobians[e], iii.event_jacobians[e], floor), ev_name
    assert bad == []
    assert _near(res.jacobian, iii.jacobian, _floor(values, d, keys))
    if ends != "burnout":  # the end is the terminal event (or the ground): its own point
        assert np.array_equal(res.event_jacobians[-1], res.jacobian)


def test_the_trajectory_is_the_plain_numeric_flight_with_the_same_events():
    d, keys, extra, own, _ = CASES["apogee-in-a-coast"]
    case, _ = _case(d, own)
    res = _numeric(case, ["stage.1.coast_time", "stage.2.thrust"], extra)
    plain = gt.simulate(case, "numeric", tol=TOL, events=extra)
    assert res.trajectory.method == "numeric" and res.trajectory.status is plain.status
    assert res.events == tuple((r.name, r.t) for r in plain.events)
    assert res.value("x") == plain.end.x
    # the event functions hold at the moved events: z at an altitude, w at the apogee
    for e, (n, _) in enumerate(res.events):
        row = {"apogee": 4, "altitude=3000": 2, "ground_impact": 2}.get(n)
        if row is not None:
            assert np.all(np.abs(res.event_jacobians[e, row]) <= 1e-6), n


def test_an_event_that_holds_at_the_start_is_no_crossing():
    # (the one stage starts at 84 deg and turns down: path_angle=84 holds at launch and is
    # never crossed, by the plain flight and by the augmented one alike)
    case = gt.case_from_dict(ONE)
    keys = ["stage.1.thrust", "launch.gamma_deg"]
    held = _numeric(case, keys, (E(kind="path_angle", value=84.0, terminal=True),))
    bare = _numeric(case, keys)
    assert held.events == () and held.status is gt.Status.BURNOUT
    assert np.array_equal(held.jacobian, bare.jacobian)


# ---- the round, rotating earth: differences of the independent inertial integration --------

#: Stage, coast, launch and earth keys of the two stages on the rotating earth, their values.
ROUND_KEYS = {"stage.2.thrust": 2.5e5, "stage.1.coast_time": 5.0, "launch.gamma_deg": 88.0,
              "environment.rotation_rate": OMEGA, "stage.1.jettison_mass": 8.0e3}
ROUND_QUANTITIES = ("t", "x", "z", "speed", "gamma_deg")
#: The altitudes crossed rising: in stage 1 (recorded), in stage 2 near the apogee (terminal;
#: the event time moves fast with the launch angle: its differences take a small step).
LOW, HIGH = 77706.2, 207217.0


def test_numeric_events_on_a_round_earth_equal_differences_of_an_independent_integration():
    case = _two_stage(**ROTATING)
    keys, values = tuple(ROUND_KEYS), tuple(ROUND_KEYS.values())
    extra = (E(kind="altitude", value=LOW, direction="rising"),
             E(kind="altitude", value=HIGH, direction="rising", terminal=True))
    res = _numeric(case, keys, extra)
    iii = gt.sensitivity(case, list(keys), tol=TOL, events=extra)
    assert res.status is gt.Status.EVENT and [n for n, _ in res.events] == \
        [e.name for e in extra]
    rows = [res.quantities.index(q) for q in ROUND_QUANTITIES]
    steps = {"launch.gamma_deg": 3e-5}
    for e, level in enumerate((LOW, HIGH)):
        J = truth_jacobian(case, keys, values, ROUND_QUANTITIES, 3e-4, steps=steps,
                           point=point_of, altitude=level)
        got = res.event_jacobians[e][rows]
        scale = np.maximum(np.abs(res.event_values[e][rows]), 1.0)[:, None] / \
            np.abs(np.array(values))[None, :]
        off = np.abs(got - J) / (1e-7 * np.abs(J) + 1e-9 * scale)
        assert off.max() <= 1.0, (level, off)
        assert _near(got, iii.event_jacobians[e][rows], 1e-9 * scale), level
    assert np.array_equal(res.jacobian, res.event_jacobians[-1])


# ---- what stays refused, the command ----------------------------------------------------------

def test_numeric_events_keep_the_refusals_that_still_hold():
    case = gt.case_from_dict(ONE)
    # (second derivatives with events since: test_sensitivity_numeric_second.py; a non-event
    # is refused)
    assert_refused(lambda: gt.sensitivity(case, "stage.1.cd", method="numeric",
                                          events="apogee"), "events")


def test_the_command_with_method_numeric_and_events(tmp_path, capsys):
    path = tmp_path / "one.toml"
    path.write_text(gt.dumps_toml(gt.case_from_dict(ONE)))
    run = ["sensitivity", str(path), "--wrt", "stage.1.thrust", "--method", "numeric",
           "--event", "altitude=2000:rising", "--event", "path_angle=82.2:terminal"]
    assert main(run) == 0
    out = capsys.readouterr().out
    assert "at event path_angle=82.2" in out and "at event altitude=2000, t = " in out
    assert main(run + ["--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    res = _numeric(gt.case_from_dict(ONE), ["stage.1.thrust"],
                   (E(kind="altitude", value=2000.0, direction="rising"),
                    E(kind="path_angle", value=82.2, terminal=True)))
    assert doc["settings"]["method"] == "numeric" and doc["status"] == gt.Status.EVENT.value
    assert doc["jacobian"]["z"]["stage.1.thrust"] == res.d("z", "stage.1.thrust")
    again = gt.rerun(doc)
    assert again.method == "numeric" and np.array_equal(again.event_jacobians,
                                                        res.event_jacobians)
