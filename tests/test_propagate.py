"""gt.propagate: any start state, forward or backward, with the case's stages; and the
``gravturn propagate`` command.  The truth is an independent DOP853 integration (rtol 1e-13)
of eq1_truth.rhs (eq (1) by hand) over the flight plan's arcs, built here from the case's
own numbers."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import gravturn as gt
from gravturn.cli import main
from gravturn.dynamics import Aerodynamics, ArcEngine, pack_arc
from eq1_truth import rhs

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
PAPER = gt.preset("paper-regular")
# the two-stage example with a regular start (its vertical rise is no gravity turn)
TWO = gt.load_case(EXAMPLES / "two_stage.toml", ["launch.kick_speed=", "launch.kick_deg=",
                                                 "launch.speed=60.0", "launch.gamma_deg=88.0"])


def _arcs(case: gt.Case) -> list[tuple[float, float, np.ndarray]]:
    """(t_a, t_b, packed parameters) of each burn and coast, from the stages' numbers (no
    schedules in these cases)."""
    out, t, env, la = [], case.launch.t0, case.environment, case.launch
    for st in case.stages:
        v = st.vehicle
        tb = v.propellant_mass / v.mass_flow
        aero = Aerodynamics(v.area, v.cd, v.cl)
        out.append((t, t + tb, pack_arc(env, ArcEngine(v.thrust, v.mass_flow, v.alpha_deg,
                                                       v.eps_deg), aero, m_start=v.m0,
                                        t_start=t, x_ref=la.x0, z_ref=la.z0)))
        t += tb
        if st.coast_time:
            m = v.m0 - v.propellant_mass - st.jettison_mass
            out.append((t, t + st.coast_time, pack_arc(
                env, ArcEngine(0.0, 0.0, v.alpha_deg, v.eps_deg), aero, m_start=m, t_start=t,
                x_ref=la.x0, z_ref=la.z0)))
            t += st.coast_time
    return out


def truth(case: gt.Case, t0: float, y0, t1: float) -> np.ndarray:
    """The state at t1 from (t0, y0) by DOP853, arc by arc, either direction."""
    y = np.array(y0, float)
    arcs = _arcs(case) if t1 > t0 else _arcs(case)[::-1]
    t = t0
    for a, b, prm in arcs:
        lo, hi = (max(a, t), min(b, t1)) if t1 > t0 else (min(b, t), max(a, t1))
        if (hi - lo) * (t1 - t0) <= 0.0:
            continue

        def f(tt, yy, prm=prm):
            out = np.empty(4)
            rhs(tt, yy, prm, out)
            return out
        sol = solve_ivp(f, (lo, hi), y, method="DOP853", rtol=1e-13, atol=1e-10)
        assert sol.status == 0
        y, t = sol.y[:, -1], hi
    return y


def _rel(a, b, floor=1.0) -> float:
    """Largest relative difference, with ``floor`` (a number or one per component) where
    ``b`` is near zero."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    return float(np.max(np.abs(a - b) / np.maximum(np.abs(b), floor)))


def _scale(tr) -> np.ndarray:
    """Per-component scale of a flight (x, z: the largest position; u, w: the largest speed):
    the launch state's x = z = 0, where a relative error means one of this scale."""
    s = tr.sample(201)
    X, V = max(np.abs(s.x).max(), np.abs(s.z).max()), s.speed.max()
    return np.array([X, X, V, V])


def _launch(case):
    la = case.launch
    return (la.x0, la.z0, la.u0, la.w0)


@pytest.mark.parametrize("case", [PAPER, TWO], ids=["one stage", "two stages"])
def test_truth_is_the_simulate_flight(case):
    # the independent integration flies what simulate flies (a check of the check)
    tr = gt.simulate(case)
    assert _rel(truth(case, case.launch.t0, _launch(case), case.t_final), tr.end[1:5]) < 1e-9


@pytest.mark.parametrize("method", ["III", "I", "II", "numeric"])
@pytest.mark.parametrize("case, t_mid", [(PAPER, 60.0), (TWO, 100.0), (TWO, 152.0)],
                         ids=["one stage", "two stages, burn", "two stages, coast"])
def test_forward_from_a_mid_flight_state(case, t_mid, method):
    tr = gt.simulate(case)
    s = tr(t_mid)
    p = gt.propagate(case, t_mid, (s.x, s.z, s.u, s.w), case.t_final, method)
    assert p.status is gt.Status.BURNOUT and p.burnout is not None
    assert p.t_start == t_mid and p.end.t == case.t_final
    assert p.end.mass == pytest.approx(case.stages[-1].vehicle.m1, rel=1e-12)
    ref = truth(case, t_mid, (s.x, s.z, s.u, s.w), case.t_final)
    assert _rel(p.end[1:5], ref) < (1e-9 if method != "numeric" else 1e-8)
    if method == "III":
        assert _rel(p.end[1:5], tr.end[1:5]) < 1e-9


@pytest.mark.parametrize("method", ["III", "I", "II", "numeric"])
@pytest.mark.parametrize("case", [PAPER, TWO], ids=["one stage", "two stages"])
def test_backward_from_burnout_returns_to_the_launch(case, method):
    tr = gt.simulate(case)
    b = gt.propagate(case, tr.end.t, tr.end[1:5], case.launch.t0, method)
    assert b.status is gt.Status.CUTOFF and b.burnout is None
    assert b.end.t == case.launch.t0 and b.t_end < b.t_start
    assert b.end.mass == pytest.approx(case.vehicle.m0, rel=1e-14)
    ref = truth(case, tr.end.t, tr.end[1:5], case.launch.t0)
    sc = _scale(tr)
    assert _rel(ref, _launch(case), sc) < 1e-8  # (the truth itself)
    assert _rel(b.end[1:5], _launch(case), sc) < 1e-8
    assert _rel(b.end[1:5], ref, sc) < 1e-8
    assert _rel(b.end[3:5], _launch(case)[2:]) < 1e-8  # the velocity, relative to itself
    # the dense output of the backward flight is the forward one
    ts = np.linspace(case.launch.t0, case.t_final, 9)
    assert _rel(np.array(b(ts)[1:5]).T, np.array(tr(ts)[1:5]).T, sc) < 1e-9
    assert [p.name for p in b.phases] == [p.name for p in tr.phases][::-1]


def test_backward_events_keep_their_direction_in_time():
    tr = gt.simulate(PAPER, events=[gt.Event(kind="altitude", value=5000.0, direction="rising")])
    b = gt.propagate(PAPER, PAPER.t1, tr.end[1:5], 0.0,
                     events=[gt.Event(kind="altitude", value=5000.0, direction="rising",
                                      terminal=True)])
    assert b.status is gt.Status.EVENT
    assert b.end.t == pytest.approx(tr.events[0].t, rel=1e-10)
    none = gt.propagate(PAPER, PAPER.t1, tr.end[1:5], 0.0,
                        events=[gt.Event(kind="altitude", value=5000.0, direction="falling")])
    assert none.events == () and none.status is gt.Status.CUTOFF


def test_case_events_apply_and_a_ground_impact_forward():
    case = PAPER.replace(events=(gt.Event(kind="apogee"),))
    p = gt.propagate(case, 10.0, (0.0, 100.0, 40.0, -60.0), 100.0)
    assert p.status is gt.Status.GROUND_IMPACT and p.end.z == pytest.approx(0.0, abs=1e-6)


S = (0.0, 1000.0, 100.0, 200.0)


@pytest.mark.parametrize("kw, field", [
    (dict(state=(1.0, 2.0, 3.0)), "state"),
    (dict(state=(0.0, 1.0, float("nan"), 1.0)), "state.u"),
    (dict(state=(0.0, -1.0, 1.0, 1.0)), "state.z"),
    (dict(state=(0.0, 1.0, 0.0, 0.0)), "state.u/w"),
    (dict(state="0,0,1,1"), "state"),
    (dict(state=None), "state"),
    (dict(state=(0.0, 1.0, 1e300, 1.0)), "state.u"),
    (dict(t0=-1.0), "t0"),
    (dict(t0=PAPER.t1 + 1.0), "t0"),
    (dict(t0=float("inf")), "t0"),
    (dict(t_end=500.0), "t_end"),
    (dict(t_end=10.0), "t_end"),
    (dict(t_end=True), "t_end"),
    (dict(method="IV"), "method"),
    (dict(tol=0.5), "tol"),
    (dict(max_steps=0), "max_steps"),
    (dict(events=None), "events"),
    (dict(events=["apogee"]), "events"),
    (dict(case="paper"), "case"),
])
def test_bad_arguments_are_one_line_input_errors(kw, field):
    args = dict(case=PAPER, t0=10.0, state=S, t_end=50.0)
    args.update(kw)
    with pytest.raises(gt.InputError) as ei:
        gt.propagate(args.pop("case"), args.pop("t0"), args.pop("state"), args.pop("t_end"),
                     **args)
    assert ei.value.field == field
    assert "\n" not in str(ei.value)


def _run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_cli_propagate_backward_json_and_csv(capsys, tmp_path):
    tr = gt.simulate(PAPER)
    e = tr.end
    csv = tmp_path / "back.csv"
    code, out, err = _run(capsys, "propagate", "--preset", "paper-regular", "--t0", repr(e.t),
                          "--state", ",".join(repr(v) for v in e[1:5]), "--t-end", "0",
                          "--json", "--csv", str(csv), "--event", "altitude=5000")
    assert code == 0, err
    d = json.loads(out)
    assert d["kind"] == "gravturn.propagate" and d["status"] == "cutoff"
    assert _rel([d["final"][k] for k in "xzuw"], _launch(PAPER)) < 1e-8
    assert [ev["name"] for ev in d["events"]] == ["altitude=5000"]
    assert d["case"]["event"][0]["kind"] == "altitude"
    again = gt.rerun(d)  # a saved propagate re-runs (it was refused: an unknown kind)
    assert again.status.code == "cutoff" and again.end.t == d["final"]["t"]
    assert [again.end.x, again.end.z, again.end.u, again.end.w] == \
        [d["final"][k] for k in "xzuw"]
    rows = csv.read_text().splitlines()
    assert rows[0].startswith("t [s],") and len(rows) > 100
    assert err == f"gravturn: wrote {csv}\n"
    code, out, err = _run(capsys, "propagate", "--preset", "paper-regular", "--t0", "60",
                          "--state", ",".join(repr(v) for v in tr(60.0)[1:5]),
                          "--t-end", repr(PAPER.t1))
    assert code == 0, err
    assert "forward" in out and "Start" in out and "End" in out


@pytest.mark.parametrize("argv, option", [
    (["--t0", "10", "--state", "0,0,1", "--t-end", "0"], "--state"),
    (["--t0", "10", "--state", "0,0,a,1", "--t-end", "0"], "--state"),
    (["--t0", "10", "--state", "0,0,nan,1", "--t-end", "0"], "--state.u"),
    (["--t0", "10", "--state", "0,0,0,0", "--t-end", "0"], "--state.u/w"),
    (["--t0", "1e4", "--state", "0,0,1,1", "--t-end", "0"], "--t0"),
    (["--t0", "nan", "--state", "0,0,1,1", "--t-end", "0"], "--t0"),
    (["--t0", "10", "--state", "0,0,1,1", "--t-end", "10"], "--t-end"),
    (["--t0", "10", "--state", "0,0,1,1", "--t-end", "0", "--tol", "1"], "--tol"),
    (["--t0", "10", "--state", "0,0,1,1", "--t-end", "0", "--event", "x=1"], "--event"),
    (["--t0", "10", "--state", "0,0,1,1", "--t-end", "0", "--csv", "out.txt"], "--csv"),
])
def test_cli_propagate_bad_input_exit_2(capsys, argv, option):
    code, out, err = _run(capsys, "propagate", "--preset", "paper-regular", *argv)
    assert code == 2
    assert out == ""
    assert err.count("\n") == 1 and err.startswith(f"gravturn: error: {option} ")


def test_cli_propagate_early_end_exit_3(capsys):
    code, out, err = _run(capsys, "propagate", "--preset", "paper-regular", "--t0", "10",
                          "--state=0,100,40,-60", "--t-end", "100")
    assert code == 3
    assert "ground impact" in out


def test_api_exports():
    assert "annotations" not in dir(gt)
    assert callable(gt.propagate) and "propagate" in gt.__all__
    import sys

    import gravturn.comparison  # noqa: F401 - a submodule import must not replace the function
    mod = sys.modules["gravturn.comparison"]
    assert gt.compare is mod.compare and gravturn.compare is mod.compare
    from gravturn.comparison import Comparison
    assert isinstance(gt.compare(PAPER, tol=1e-8, orders=(5,), n_times=3, repeat=1), Comparison)
