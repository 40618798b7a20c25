"""Every --json document re-runs from itself alone (kind, case, settings) to the same numbers."""

import json

import numpy as np
import pytest

import gravturn as gt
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
