"""Events from case files ([[event]] tables) and from the command line (--event)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import gravturn as gt
from gravturn.cli import main
from gravturn.dynamics import pack
from eq1_truth import rhs

PAPER = gt.preset("paper-regular")
EVENTS = """
[[event]]
kind = "altitude"
value = 10000.0
terminal = true

[[event]]
kind = "vertical_speed"
value = 100.0
direction = "rising"
name = "w = 100"
"""


def _with_events(case: gt.Case, text: str = EVENTS) -> gt.Case:
    return gt.loads_case(gt.dumps_toml(case) + text)


def test_event_tables_are_read_validated_and_round_trip():
    c = _with_events(PAPER)
    assert c.events == (gt.Event(kind="altitude", value=10000.0, terminal=True),
                        gt.Event(kind="vertical_speed", value=100.0, direction="rising",
                                 name="w = 100"))
    assert gt.loads_case(gt.dumps_toml(c)) == c
    assert gt.case_from_dict(gt.case_to_dict(c)) == c
    assert "event" not in gt.case_to_dict(PAPER)  # a case without events writes no table
    assert c.replace(events=()) == PAPER


@pytest.mark.parametrize("table, field", [
    ('kind = "loop"', "event.1.kind"),
    ("value = 3.0", "event.1.kind"),                     # kind is required
    ('kind = "apogee"\nwhen = 3', "event.1.when"),        # unknown keys are errors
    ('kind = "altitude"\nvalue = nan', "event.1.altitude.value"),
    ('kind = "altitude"\nvalue = "high"', "event.1.altitude.value"),
    ('kind = "path_angle"\nvalue = 200.0', "event.1.path_angle.value"),
    ('kind = "apogee"\ndirection = "rising"', "event.1.apogee.direction"),
    ('kind = "apogee"\ndirection = "up"', "event.1.direction"),
    ('kind = "apogee"\nterminal = 1', "event.1.terminal"),
    ('kind = "apogee"\nname = 3', "event.1.name"),
    ('kind = "altitude"\nvalue = 1e3\nname = "ground_impact"', "event.1.name"),
    ('kind = "apogee"\nname = "pitch-over kick"', "event.1.name"),
])
def test_bad_event_tables_name_their_key(table, field):
    with pytest.raises(gt.InputError) as ei:
        _with_events(PAPER, "\n[[event]]\n" + table + "\n")
    assert ei.value.field == field
    assert "\n" not in str(ei.value)


def test_event_not_a_table_array():
    with pytest.raises(gt.InputError) as ei:
        gt.case_from_dict(dict(gt.case_to_dict(PAPER), event={"kind": "apogee"}))
    assert ei.value.field == "event"
    with pytest.raises(gt.InputError) as ei:
        gt.Case(vehicle=PAPER.vehicle, launch=PAPER.launch, events=("apogee",))
    assert ei.value.field == "events[1]"


def _truth_crossing(case: gt.Case, g, t_hi: float) -> float:
    """Time where g(y) crosses 0 along an independent DOP853 integration of the equations of
    motion (eq1_truth.rhs (eq (1) by hand))."""
    prm = pack(case)
    la = case.launch

    def f(t, y):
        out = np.empty(4)
        rhs(t, y, prm, out)
        return out

    ev = lambda t, y: g(y)  # noqa: E731
    ev.terminal = True
    sol = solve_ivp(f, (la.t0, t_hi), [la.x0, la.z0, la.u0, la.w0], method="DOP853",
                    rtol=1e-13, atol=1e-9, events=ev)
    return float(sol.t_events[0][0])


def test_case_events_are_used_by_simulate_with_the_argument_events():
    c = _with_events(PAPER)
    tr = gt.simulate(c, events=[gt.Event(kind="apogee")])
    t10 = _truth_crossing(PAPER, lambda y: y[1] - 10000.0, PAPER.t1)
    t100 = _truth_crossing(PAPER, lambda y: y[3] - 100.0, PAPER.t1)
    assert tr.status is gt.Status.EVENT
    assert tr.end.t == pytest.approx(t10, rel=1e-10)
    names = [e.name for e in tr.events]
    assert names == ["w = 100", "altitude=10000"]  # the apogee is later than the stop
    assert tr.events[0].t == pytest.approx(t100, rel=1e-10)
    d = tr.to_dict()
    assert [e["name"] for e in d["events"]] == names
    # the fast path of an event-free case must not swallow the case's events
    tr2 = gt.simulate(c.replace(events=c.events[1:]))
    assert [e.name for e in tr2.events] == ["w = 100"] and tr2.status is gt.Status.BURNOUT


def _run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_cli_event_option_json_and_report(capsys, tmp_path):
    code, out, err = _run(capsys, "simulate", "--preset", "paper-regular", "--json",
                          "--event", "altitude=10000:terminal", "--event",
                          "vertical_speed=100:rising", "--event", "apogee")
    assert code == 3, err  # a terminal event ends the flight early
    d = json.loads(out)
    assert [e["name"] for e in d["events"]] == ["vertical_speed=100", "altitude=10000"]
    assert d["events"][1]["terminal"] is True
    assert d["end"]["t"] == pytest.approx(_truth_crossing(PAPER, lambda y: y[1] - 1e4, 200.0),
                                          rel=1e-10)
    # the events are part of the case of the saved result: a rerun flies them again
    assert [e["kind"] for e in d["case"]["event"]] == ["altitude", "vertical_speed", "apogee"]
    saved = tmp_path / "r.json"
    saved.write_text(out)
    again = gt.rerun(str(saved))
    assert again.status is gt.Status.EVENT and again.end.t == d["end"]["t"]
    code, out, err = _run(capsys, "simulate", "--preset", "paper-regular",
                          "--event", "vertical_speed=100:rising")
    assert code == 0, err
    assert "Events" in out and "vertical_speed=100" in out


def test_cli_events_from_the_case_file(capsys, tmp_path):
    p = tmp_path / "case.toml"
    p.write_text(gt.dumps_toml(PAPER) + EVENTS)
    code, out, err = _run(capsys, "simulate", str(p), "--json")
    assert code == 3, err
    assert [e["name"] for e in json.loads(out)["events"]] == ["w = 100", "altitude=10000"]


@pytest.mark.parametrize("spec", ["altitude", "altitude=", "altitude=high", "loop=3",
                                  "altitude=1e4:sometimes", "altitude=1e4:rising:terminal:x",
                                  "apogee=0:rising", "path_angle=300", "altitude=nan"])
def test_cli_bad_event_is_one_line_exit_2(capsys, spec):
    code, out, err = _run(capsys, "simulate", "--preset", "paper-regular", "--event", spec)
    assert code == 2
    assert out == ""
    assert err.count("\n") == 1 and err.startswith("gravturn: error: --event")


def test_a_sweep_flies_the_events_of_its_case():
    # the sweep re-creates each point's case from its dict: the events come along, and its
    # batch kernel hands a point stopped by a terminal event to simulate
    c = PAPER.replace(events=(gt.Event(kind="altitude", value=1e4, terminal=True),))
    res = gt.sweep(c, {"launch.gamma_deg": [70.0, 80.0]}, progress=False, workers=1)
    one = [gt.simulate(c.replace(launch=gt.Launch.from_speed(speed=50.0, gamma_deg=g)))
           for g in (70.0, 80.0)]
    assert [t.status.code for t in one] == ["ground_impact", "event"]
    assert res.counts() == {"ground_impact": 1, "event": 1}  # (was 1 burnout: events ignored)
    d = res.to_dict()
    assert d["case"]["event"][0]["terminal"] is True


def test_event_values_are_required_or_refused_as_the_cli_does():
    """[[event]] kind = "altitude" with no value flew an altitude=0 event (--event altitude is
    refused); an apogee's value was stored and ignored; two events of one name were accepted."""
    base = (Path(__file__).resolve().parent.parent / "examples" / "paper.toml").read_text()
    with pytest.raises(gt.InputError, match=r"event\.1\.value"):
        gt.loads_case(base + '\n[[event]]\nkind = "altitude"\n')
    with pytest.raises(gt.InputError, match=r"apogee\.value"):
        gt.Event(kind="apogee", value=5.0)
    assert gt.Event(kind="apogee").value == 0.0
    with pytest.raises(gt.InputError, match="name no other event"):
        gt.loads_case(base + '\n[[event]]\nkind = "altitude"\nvalue = 1e3\nname = "a"\n'
                             '\n[[event]]\nkind = "altitude"\nvalue = 2e3\nname = "a"\n')


def test_the_reserved_event_names_are_gravturns_own_events():
    """A case's event may not take the name of an event gravturn records of its own: a
    flight it ends would read as ended by that one (simulate and the sweeps tell the ends
    apart by name: an altitude event named "ground_impact" read as a ground impact, one
    named "speed_zero" zeroed the velocity)."""
    from gravturn import events as ev
    from gravturn.flight.launch import Rail, Rise
    from gravturn.flight.layers import LAYER_EVENTS
    from gravturn.model.events import RESERVED_NAMES
    assert set(RESERVED_NAMES) == {ev.GROUND, ev.SPEED_ZERO, Rail.event, Rise.event,
                                   *LAYER_EVENTS}
    for name in RESERVED_NAMES:
        with pytest.raises(gt.InputError, match="event.name"):
            gt.Event(kind="altitude", value=1e3, terminal=True, name=name)
