"""Every --json document re-runs from itself alone (kind, case, settings) to the same numbers."""

import json

import numpy as np
import pytest

import gravturn as gt
from gravturn import results
from gravturn.cli import main
from gravturn.errors import InputError


def _json(argv, capsys):
    code = main(argv + ["--json"])
    out = capsys.readouterr().out
    return code, json.loads(out)


def test_simulate_json_reruns(capsys, tmp_path):
    code, d = _json(["simulate", "--preset", "paper-regular", "--set", "vehicle.cd=0.2",
                     "--tol", "1e-10", "--method", "II"], capsys)
    assert code == 0 and d["kind"] == "gravturn.simulate"
    p = tmp_path / "s.json"
    p.write_text(json.dumps(d))
    tr = gt.rerun(p)
    assert tr.method == "II" and tr.case.vehicle.cd == 0.2
    assert [tr.burnout.x, tr.burnout.z, tr.burnout.u, tr.burnout.w] == \
        [d["burnout"][k] for k in ("x", "z", "u", "w")]


def test_solve_envelope_compare_json_rerun(capsys):
    code, d = _json(["solve", "--preset", "paper-regular", "--target", "u1=2000", "--free",
                     "launch_angle=78:86", "--points", "15"], capsys)
    assert code == 0
    r = gt.rerun(d)
    assert r.verdict == d["verdict"]
    got = sorted(s.free["launch_angle"] for s in r.solutions)
    want = sorted(s["free"]["launch_angle"] for s in d["solutions"])
    assert np.allclose(got, want, rtol=0, atol=1e-12)
    code, d = _json(["envelope", "--preset", "paper-regular", "--free", "launch_angle=78:86",
                     "--quantity", "z1", "--points", "15"], capsys)
    e = gt.rerun(json.dumps(d))
    assert (e.min, e.max) == (d["envelope"]["min"], d["envelope"]["max"])
    code, d = _json(["compare", "--preset", "paper-regular", "--orders", "4,8", "--times", "4",
                     "--tol", "1e-9"], capsys)
    c = gt.rerun(d)
    assert c.tol == 1e-9 and list(c.global_series[0].orders) == [4, 8]


def test_sweep_json_reruns(tmp_path, capsys):
    out = tmp_path / "s.json"
    assert main(["sweep", "--preset", "paper-regular", "--param", "launch.gamma_deg=80:86:4",
                 "--out", str(out), "--no-progress"]) == 0
    capsys.readouterr()
    again = gt.rerun(out)
    saved = gt.SweepResult.from_json(out)
    assert np.array_equal(again.x, saved.x) and again.names == saved.names


@pytest.mark.parametrize("bad,field", [({"kind": "gravturn.nope"}, "kind"),
                                       ({"kind": "gravturn.solve"}, "saved result"),
                                       ("{not json", "saved result"),
                                       ("/nonexistent/r.json", "saved result")])
def test_rerun_refuses_what_it_cannot_read(bad, field):
    with pytest.raises(InputError, match=field):
        gt.rerun(bad)


def test_a_trajectory_document_carries_its_own_recipe():
    """Trajectory.to_dict writes the head of the saved-result schema itself (kind, case with
    the events given beside the case's, settings): gt.rerun reads it with no CLI involved."""
    case = gt.preset("paper-regular")
    lean = gt.simulate(case, "II", tol=1e-9)
    apogee = gt.Event(kind="apogee", terminal=False)
    cut = gt.simulate(case, "III", tol=1e-10, t_end=100.0, events=[apogee])
    prop = gt.propagate(case, 60.0, (16290.999, 18487.167, 662.789, 513.362), 140.0, "I",
                        tol=1e-10)
    for traj, kind in ((lean, "gravturn.simulate"), (cut, "gravturn.simulate"),
                       (prop, "gravturn.propagate")):
        d = json.loads(json.dumps(traj.to_dict()))
        assert list(d)[:3] == ["kind", "case", "settings"] and d["kind"] == kind
        again = gt.rerun(d)
        assert again.method == traj.method and again.tol == traj.tol
        assert again.end == traj.end and again.status is traj.status
    kind, saved_case, settings = results.read(cut.to_dict())
    assert settings == {"method": "III", "tol": 1e-10, "max_steps": 100_000, "t_end": 100.0}
    assert saved_case.events == (apogee,)  # the event given beside the case, saved with it


# ---- every result's own document re-runs (issue 15): write it, re-run it, the same numbers --

def _round_trip(res, **kw):
    """``res.to_dict()`` through JSON text and a re-run of it; the head checked first."""
    d = json.loads(json.dumps(res.to_dict(**kw), allow_nan=False))
    assert list(d)[:3] == ["kind", "case", "settings"]
    return d, gt.rerun(d)


def _close(a, b):
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    np.testing.assert_allclose(a, b, rtol=1e-14, atol=0)


def test_a_solve_document_reruns_to_the_same_solutions():
    case = gt.preset("paper-regular")
    res = gt.solve(case, "u1=2000", "launch_angle=78:86", points=15, tol=1e-9)
    d, again = _round_trip(res)
    assert d["kind"] == "gravturn.solve" and gt.case_from_dict(d["case"]) == case
    assert d["settings"]["target"] == ["u1=2000.0"] and "check" not in d["settings"]
    assert again.status is res.status and len(again.solutions) == len(res.solutions) == 1
    for s, t in zip(again.solutions, res.solutions):
        _close(list(s.free.values()), list(t.free.values()))
        _close(s.burnout.to_dict()["x"], t.burnout.to_dict()["x"])
        _close([s.burnout.z, s.burnout.u, s.burnout.w], [t.burnout.z, t.burnout.u, t.burnout.w])
    _close([again.envelope.min, again.envelope.max], [res.envelope.min, res.envelope.max])
    unchecked = gt.solve(case, "u1=2000", "launch_angle=78:86", points=7, tol=1e-8,
                         check=False)
    kind, _, s = results.read(json.dumps(unchecked.to_dict()))
    assert s["check"] is False  # written only when off: a re-run does not cross-check either


def test_envelope_documents_rerun_to_the_same_ranges():
    case = gt.preset("paper-regular")
    one = gt.envelope(case, "launch_angle=78:86", "z1", points=9, tol=1e-9)
    d, again = _round_trip(one, samples=True)
    assert d["kind"] == "gravturn.envelope" and d["settings"]["free"] == "launch_angle=78.0:86.0"
    assert gt.case_from_dict(d["case"]) == case
    _close([again.min, again.max, again.argmin, again.argmax],
           [one.min, one.max, one.argmin, one.argmax])
    _close(again.q, one.q)
    two = gt.envelope(case, ["launch_angle=78:86", "alpha_deg=-1:1"], "z1", points=3, tol=1e-9)
    d, again = _round_trip(two)
    assert d["kind"] == "gravturn.envelope" and d["settings"]["points"] == 3
    assert d["settings"]["free"] == ["launch_angle=78.0:86.0", "alpha_deg=-1.0:1.0"]
    _close([again.min, again.max], [two.min, two.max])
    _close(again.q, two.q)


def test_a_comparison_document_reruns_to_the_same_errors():
    case = gt.preset("paper-regular")
    res = gt.compare(case, tol=1e-9, orders=(4, 8), n_times=3, repeat=1)
    d, again = _round_trip(res)
    assert d["kind"] == "gravturn.compare" and gt.case_from_dict(d["case"]) == case
    assert d["settings"] == {"tol": 1e-9, "orders": [4, 8], "n_times": 3, "max_steps": 100_000}
    assert [m.method for m in again.methods] == [m.method for m in res.methods]
    for m, n in zip(again.methods, res.methods):  # everything but the wall time
        assert (m.status, m.steps, m.order) == (n.status, n.steps, n.order)
        _close([m.end_error, m.max_error_over_flight], [n.end_error, n.max_error_over_flight])
    for g, h in zip(again.global_series, res.global_series):
        _close(g.errors, h.errors)
        _close([g.radius_s] + g.times, [h.radius_s] + h.times)


@pytest.mark.parametrize("how", ["grid", "zip", "monte_carlo"])
def test_a_sweep_document_reruns_from_its_head(how, tmp_path):
    case = gt.preset("paper-regular")
    kw = dict(tol=1e-8, progress=False)
    if how == "monte_carlo":
        res = gt.monte_carlo(case, {"vehicle.cd": ("normal", 0.05)}, samples=5, seed=3, **kw)
    else:
        res = gt.sweep(case, {"launch.gamma_deg": [80.0, 81.3, 86.0], "vehicle.cd": [0.1, 0.2]
                              if how == "grid" else [0.1, 0.2, 0.15]}, grid=how == "grid", **kw)
    p = tmp_path / "sweep.json"
    res.to_json(p)
    d = json.loads(p.read_text())
    assert list(d)[:3] == ["kind", "case", "settings"] and d["kind"] == "gravturn.sweep"
    assert gt.case_from_dict(d["case"]) == case
    assert (d["settings"]["disperse"] is None) == (how != "monte_carlo")
    again = gt.rerun(p)
    assert again.names == res.names and again.shape == res.shape
    assert again.status.tolist() == res.status.tolist()
    for col in ("t", "x", "z", "u", "w", "mass"):
        _close(getattr(again, col), getattr(res, col))
    _close(again.inputs, res.inputs)
    assert again.dispersions == res.dispersions and again.seed == res.seed
