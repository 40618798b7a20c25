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
