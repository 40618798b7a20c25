"""Two-parameter envelopes (issue 16): ``gt.envelope(case, [free_a, free_b], q)`` on a grid, its
extremes refined, the CLI's ``--free A --free B`` and its saved document re-run.

The truth is an independent path through the public API: ``gt.simulate`` of the case with the
free parameters applied by ``tpbvp.problem.apply_free``.
"""

import json
import math

import numpy as np
import pytest

import gravturn as gt
from gravturn import tpbvp
from gravturn.cli import main
from gravturn.tpbvp.problem import apply_free

PAPER = gt.preset("paper-regular")
FREE = ["launch_angle=78:86", "alpha_deg=-2:4"]
TOL = 1e-9


@pytest.fixture(scope="module")
def env_z1():
    return gt.envelope(PAPER, FREE, "z1", points=7, tol=TOL)


def _truth(a, b, name="z1"):
    """The quantity at burn-out by gt.simulate of the case with both parameters applied; NaN
    when the flight does not reach the end of the powered flight."""
    case = apply_free(apply_free(PAPER, "launch_angle", a), "alpha_deg", b)
    try:
        traj = gt.simulate(case, "III", tol=TOL)
    except gt.GravturnError:
        return math.nan
    if not traj.status.reached_end:
        return math.nan
    e = traj.end
    return {"z1": e.z, "x1": e.x, "u1": e.u, "w1": e.w}[name]


def test_grid_axes_shape_and_type(env_z1):
    e = env_z1
    assert isinstance(e, tpbvp.Envelope2) and e.points == (7, 7) and e.q.shape == (7, 7)
    assert np.allclose(e.a, np.linspace(78, 86, 7)) and np.allclose(e.b, np.linspace(-2, 4, 7))
    assert [f.name for f in e.free] == ["launch_angle", "alpha_deg"]
    assert 0 < e.admissible < 49  # the low corner (steep alpha < 0, shallow launch) crashes
    with pytest.raises(Exception):
        e.min = 0.0  # frozen


@pytest.mark.parametrize("i,j", [(0, 6), (3, 3), (6, 0), (5, 4), (0, 0), (1, 0)])
def test_grid_values_are_gt_simulate(env_z1, i, j):
    e = env_z1
    want = _truth(float(e.a[i]), float(e.b[j]))
    got = e.q[i, j]
    if math.isnan(want):
        assert math.isnan(got)
    else:
        assert got == pytest.approx(want, rel=1e-12)


def test_every_inadmissible_cell_is_a_flight_that_does_not_reach_the_end(env_z1):
    e = env_z1
    for i, j in zip(*np.nonzero(~np.isfinite(e.q))):
        assert math.isnan(_truth(float(e.a[i]), float(e.b[j])))


def test_extremes_refined_inside_the_bounds(env_z1):
    e = env_z1
    grid = e.q[np.isfinite(e.q)]
    assert np.nanmin(e.q) >= e.min and np.nanmax(e.q) <= e.max
    assert e.min == grid.min() and not e.refined["min"]  # next to a crashed cell: grid value
    # the max is interior: the optimiser's, at least every grid value, inside the ranges
    assert e.refined["max"] and e.max >= grid.max() and e.max > grid.max()
    a, b = e.argmax
    assert 78 < a < 86 and -2 < b < 4
    assert e.max == pytest.approx(_truth(a, b), rel=1e-12)
    assert e.min == pytest.approx(_truth(*e.argmin), rel=1e-12)
    assert any("min" in n and "not refined" in n for n in e.notes)


def test_edge_extremes_are_grid_points():
    e = gt.envelope(PAPER, FREE, "u1", points=7, tol=TOL)
    grid = e.q[np.isfinite(e.q)]
    assert (e.min, e.max) == (grid.min(), grid.max())
    assert e.refined == {"min": False, "max": False}
    for ab, v in ((e.argmin, e.min), (e.argmax, e.max)):
        assert ab[0] in (78.0, 86.0) or ab[1] in (-2.0, 4.0)
        assert v == pytest.approx(_truth(*ab, name="u1"), rel=1e-12)


def test_one_free_parameter_is_unchanged():
    env = gt.envelope(PAPER, "launch_angle=78:86", "z1", points=9, tol=TOL)
    assert type(env) is tpbvp.Envelope and env.p.size == 9
    one = gt.envelope(PAPER, ["launch_angle=78:86"], "z1", points=9, tol=TOL)
    assert type(one) is tpbvp.Envelope and one.max == env.max


@pytest.mark.parametrize("kw,field", [
    (dict(free=FREE + ["eps_deg=0:1"]), "free"),
    (dict(free=["alpha_deg=-2:0", "alpha_deg=0:4"]), "free"),
    (dict(free=[]), "free"),
    (dict(points=102), "points"),
    (dict(points=2), "points"),
    (dict(points=7.0), "points"),
    (dict(points=True), "points"),
])
def test_bad_arguments_are_one_line_input_errors(kw, field):
    args = dict(free=FREE, points=7) | kw
    with pytest.raises(gt.InputError) as ei:
        gt.envelope(PAPER, args["free"], "z1", points=args["points"], tol=TOL)
    assert str(ei.value).startswith(f"{field} = ") and "\n" not in str(ei.value)


def test_launch_angle_from_rest_is_refused_for_a_grid():
    with pytest.raises(gt.InputError, match="from rest"):
        gt.envelope(gt.preset("paper"), ["launch_angle=78:86", "alpha_deg=-2:4"], "z1", points=3)


def test_to_dict_repr_and_html(env_z1):
    e = env_z1
    d = json.loads(json.dumps(e.to_dict(samples=True)))
    assert d["free"] == ["launch_angle", "alpha_deg"] and d["points"] == [7, 7]
    assert d["argmax"] == list(e.argmax) and d["max"] == e.max
    q = np.array([[np.nan if v is None else v for v in row] for row in d["samples"]["q"]])
    assert np.array_equal(q, e.q, equal_nan=True) and d["admissible_points"] == e.admissible
    lines = repr(e).splitlines()
    assert len(lines) <= 6 and all(len(l) <= 100 for l in lines)
    assert lines[0].startswith("<Envelope2 of z1 [m]")
    h = e._repr_html_()
    assert h.startswith("<div>") and h.count("<table") == h.count("</table>") == 1
    assert "max" in h and "launch_angle" in h and "<script" not in h


def test_max_steps_empty_grid_is_unfinished():
    e = gt.envelope(PAPER, FREE, "z1", points=3, tol=TOL, max_steps=1)
    assert e.min is None and e.admissible == 0 and e.unfinished.get("max_steps") == 9
    assert "max_steps" in e.notes[0] and "nothing is proven" in e.notes[0]


# ---- the CLI -----------------------------------------------------------------------------------

_ARGV = ["envelope", "--preset", "paper-regular", "--free", FREE[0], "--free", FREE[1],
         "--quantity", "z1", "--points", "7", "--tol", "1e-9"]


def test_cli_text_report(env_z1, capsys):
    assert main(_ARGV) == 0
    out = capsys.readouterr().out
    assert "grid: 7 x 7 = 49 points, " f"{env_z1.admissible} admissible" in out
    assert f"max: {env_z1.max:.10g} m at launch_angle = {env_z1.argmax[0]:.8g} deg" in out
    assert f"min: {env_z1.min:.10g} m" in out


def test_cli_json_reruns(env_z1, capsys, tmp_path):
    assert main(_ARGV + ["--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["kind"] == "gravturn.envelope" and d["status"] == "ok"
    assert d["settings"]["free"] == ["launch_angle=78.0:86.0", "alpha_deg=-2.0:4.0"]
    assert d["max"] == env_z1.max and d["envelope"]["argmax"] == list(env_z1.argmax)
    path = tmp_path / "e2.json"
    path.write_text(json.dumps(d))
    r = gt.rerun(path)
    assert isinstance(r, tpbvp.Envelope2)
    # the re-run's own document is the saved one: its head (kind, case, settings) included
    assert r.to_dict(samples=True) == {k: v for k, v in d.items()
                                       if k not in ("status",
                                                    "envelope", "gravturn_version", "version")}


def test_old_one_parameter_document_still_reruns(capsys):
    assert main(["envelope", "--preset", "paper-regular", "--free", "launch_angle=78:86",
                 "--quantity", "z1", "--points", "5", "--tol", "1e-9", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["settings"]["free"] == "launch_angle=78.0:86.0" and d["points"] == 5
    r = gt.rerun(d)
    assert type(r) is tpbvp.Envelope and r.max == d["max"]
    d["settings"]["free"] = ["launch_angle=78:86", "alpha_deg=-2:4", "eps_deg=0:1"]
    with pytest.raises(gt.InputError, match="settings.free"):
        gt.rerun(d)


def test_cli_refuses_a_third_free_parameter(capsys):
    assert main(_ARGV + ["--free", "eps_deg=0:1"]) == 2
    err = capsys.readouterr().err
    assert "--free" in err and "once or twice" in err and len(err.strip().splitlines()) == 1


def test_cli_max_steps_exits_early_end(capsys):
    from gravturn.cli import EXIT_EARLY_END
    assert main(_ARGV[:-4] + ["--points", "3", "--max-steps", "1"]) == EXIT_EARLY_END
    assert "max_steps" in capsys.readouterr().err
