"""Batch sweeps and Monte Carlo: equal to one-at-a-time runs, exports that round-trip, resumable
chunks, a Dask cluster giving the same numbers, and the independent reference for the physics."""

import copy
import json
import math

import numpy as np
import pytest

import gravturn as gt
from gravturn.errors import InputError
from gravturn.sweeps.settings import chunk_hook

import truth
from sweep_truth import same_point

import gravturn.sweeps as sw
PAPER = gt.preset("paper-regular")
TWO_STAGE = {
    "name": "two-stage",
    "environment": dict(g=9.81, rho0=1.225, scale_height=8000.0),
    "launch": {"speed": 40.0, "gamma_deg": 88.0},
    "stage": [dict(m0=3.0e5, thrust=4.5e6, mass_flow=1500.0, propellant_mass=2.1e5, area=10.0,
                   cd=0.3, cl=0.05, alpha_deg=1.0, jettison_mass=2.0e4, coast_time=6.0),
              dict(thrust=8.0e5, mass_flow=250.0, propellant_mass=4.5e4, area=6.0, cd=0.25)],
}


@pytest.mark.parametrize("method", ["III", "I", "II"])
def test_sweep_equals_one_at_a_time_exactly(method):
    # 60..89 deg includes ground impacts (the general path) beside burn-outs (the batch kernel)
    res = gt.sweep(PAPER, {"launch.gamma_deg": np.linspace(60, 89, 13),
                           "vehicle.alpha_deg": [0.0, 1.5], "launch.speed": [30.0, 50.0]},
                   method=method, tol=1e-10, workers=2, chunk_size=7, progress=False)
    assert len(res) == 13 * 2 * 2 and res.shape == (13, 2, 2)
    assert set(res.counts()) == {"burnout", "ground_impact"}
    for i in range(len(res)):
        traj = gt.simulate(sw.point_case(PAPER, res.names, res.inputs[i]), method, tol=1e-10)
        same_point(res, i, traj)
        if traj.status is not gt.Status.BURNOUT:
            assert res.messages[i] == traj.message


def test_sweep_general_path_stages_rest_and_numeric():
    case = gt.case_from_dict(copy.deepcopy(TWO_STAGE))
    res = gt.sweep(case, {"stage.2.thrust": [7e5, 9e5], "launch.speed": [0.0, 40.0]},
                   tol=1e-9, workers=1, progress=False, invalid="mark")
    for i in range(len(res)):
        c = sw.point_case(case, res.names, res.inputs[i])
        if res.inputs[i, 1] == 0.0:  # from rest at 88 deg, off gamma*: refused by simulate
            with pytest.raises(gt.LaunchError) as e:
                gt.simulate(c, tol=1e-9)
            assert res.status[i] == "invalid_input" and str(e.value) in res.messages[i]
        else:
            same_point(res, i, gt.simulate(c, tol=1e-9))
    with pytest.raises(InputError, match=r"sweep point 0 \(launch.speed=0\): launch.gamma_deg"):
        gt.sweep(case, {"launch.speed": [0.0]}, progress=False)  # raised, not marked, by default
    res = gt.sweep(PAPER, {"launch.gamma_deg": [80.0, 85.0]}, method="numeric", tol=1e-9,
                   progress=False)
    for i in range(len(res)):
        same_point(res, i, gt.simulate(sw.point_case(PAPER, res.names, res.inputs[i]), "numeric",
                                  tol=1e-9))


def test_sweep_against_independent_reference():
    # the physics, not only self-consistency: tests/truth.py's own RHS, DOP853 at rtol 2.5e-14
    angles = [75.0, 82.5, 88.0]
    res = gt.sweep(gt.case_from_dict(truth.case_dict(alpha_deg=2.0)),
                   {"launch.gamma_deg": angles}, tol=1e-12, progress=False)
    for i, g in enumerate(angles):
        t1, y, impacted, _ = truth.integrate(truth.case_dict(alpha_deg=2.0, gamma_deg=g))
        assert not impacted and res.status[i] == "burnout" and res.t[i] == pytest.approx(t1)
        got = np.array([res.x[i], res.z[i], res.u[i], res.w[i]])
        assert truth.rel_err(got, y) < 1e-10


def test_zip_grid_and_bad_input():
    z = gt.sweep(PAPER, {"launch.gamma_deg": [80, 85], "vehicle.cd": [0.1, 0.2]}, grid=False,
                 progress=False)
    assert len(z) == 2 and z.shape is None
    g = gt.sweep(PAPER, {"launch.gamma_deg": [80, 85], "vehicle.cd": [0.1, 0.2]}, progress=False)
    assert len(g) == 4 and g.inputs[1].tolist() == [80.0, 0.2]
    assert z.x[0] == g.x[0] and z.x[1] == g.x[3]
    with pytest.raises(InputError, match="arrays of one length"):
        gt.sweep(PAPER, {"launch.gamma_deg": [80, 85], "vehicle.cd": [0.1]}, grid=False)
    with pytest.raises(InputError, match="sweep key vehicle.mass"):
        gt.sweep(PAPER, {"vehicle.mass": [1.0]})
    with pytest.raises(InputError, match=r"vehicle\.thrust \(this case has no \[\[stage\]\]"):
        gt.sweep(PAPER, {"stage.1.thrust": [1.0]})
    with pytest.raises(InputError, match="finite numbers"):
        gt.sweep(PAPER, {"vehicle.cd": [0.1, math.nan]})
    with pytest.raises(InputError, match="real numbers"):
        gt.sweep(PAPER, {"vehicle.cd": ["a"]})
    with pytest.raises(InputError, match="non-empty mapping"):
        gt.sweep(PAPER, {})
    with pytest.raises(InputError, match=r"sweep point 1 \(vehicle.cd=-0.1\): vehicle.cd"):
        gt.sweep(PAPER, {"vehicle.cd": [0.1, -0.1]}, progress=False)
    for kw, name in ((dict(tol=0.1), "tol"), (dict(method="IV"), "method"),
                     (dict(workers=0), "workers"), (dict(chunk_size=0), "chunk_size"),
                     (dict(invalid="skip"), "invalid"), (dict(max_steps=0), "max_steps")):
        with pytest.raises(InputError, match=name):
            gt.sweep(PAPER, {"vehicle.cd": [0.1]}, **kw)
    m = gt.sweep(PAPER, {"vehicle.cd": [0.1, -0.1]}, invalid="mark", progress=False)
    assert m.status.tolist() == ["burnout", "invalid_input"]
    assert math.isnan(m.x[1]) and "vehicle.cd" in m.messages[1]
    assert "burnout" in m.summary()["counts"] and m.summary()["stats"]["x"]["min"] == m.x[0]


def test_monte_carlo_reproducible_and_statistics():
    disp = {"vehicle.thrust": ("normal", 2.0e5), "launch.gamma_deg": ("uniform", 84.0, 86.0)}
    a = gt.monte_carlo(PAPER, disp, samples=400, seed=7, tol=1e-9, progress=False)
    b = gt.monte_carlo(PAPER, disp, samples=400, seed=7, tol=1e-9, workers=1, progress=False)
    assert np.array_equal(a.inputs, b.inputs) and np.array_equal(a.x, b.x)
    rng = np.random.default_rng(7)  # the documented sampling, reproduced independently
    thrust = rng.normal(PAPER.vehicle.thrust, 2.0e5, 400)
    gam = rng.uniform(84.0, 86.0, 400)
    assert np.array_equal(a.inputs[:, 0], thrust) and np.array_equal(a.inputs[:, 1], gam)
    st = a.summary()["stats"]["z"]
    z = a.z[a.ok]
    assert st["mean"] == pytest.approx(z.mean(), rel=1e-14)
    assert st["std"] == pytest.approx(z.std(ddof=1), rel=1e-12)
    assert st["p50"] == pytest.approx(np.median(z), rel=1e-14)
    c = gt.monte_carlo(PAPER, disp, samples=400, seed=8, tol=1e-9, progress=False)
    assert not np.array_equal(a.inputs, c.inputs)
    # a wide dispersion that produces rejected samples: marked, left out of the statistics
    w = gt.monte_carlo(PAPER, {"vehicle.cd": ("normal", 0.0, 0.3)}, samples=50, seed=1,
                       tol=1e-6, progress=False)
    n_bad = int((w.inputs[:, 0] < 0).sum())
    assert n_bad > 0 and w.counts()["invalid_input"] == n_bad
    assert w.summary()["points"] == 50
    for spec, msg in ((("normal",), "normal"), (("gauss", 1.0), "dist"),
                      (("normal", -1.0), "sigma >= 0"), (("uniform", 2.0, 1.0), "low <= high"),
                      ({"dist": "normal", "sigma": 1.0, "mu": 2}, "mu")):
        with pytest.raises(InputError, match=msg):
            gt.monte_carlo(PAPER, {"vehicle.cd": spec}, samples=3, seed=1)
    with pytest.raises(InputError, match="samples"):
        gt.monte_carlo(PAPER, disp, samples=0, seed=1)
    with pytest.raises(InputError, match="seed"):
        gt.monte_carlo(PAPER, disp, samples=3, seed=-1)


def test_exports_round_trip(tmp_path):
    res = gt.sweep(PAPER, {"launch.gamma_deg": [60.0, 80.0, 85.0], "vehicle.cd": [0.0, 0.1]},
                   tol=1e-9, progress=False)
    back = gt.SweepResult.from_json(res.to_json(tmp_path / "s.json"))
    back2 = gt.SweepResult.from_json(str(tmp_path / "s.json"))
    for r in (back, back2):
        assert r.names == res.names and r.shape == res.shape
        for k in ("inputs", "x", "z", "u", "w", "t", "mass", "n_steps"):
            assert np.array_equal(getattr(r, k), getattr(res, k))
        assert r.status.tolist() == res.status.tolist() and r.messages == res.messages
    again = back.rerun(progress=False)
    assert np.array_equal(again.x, res.x) and again.status.tolist() == res.status.tolist()
    text = res.to_csv(tmp_path / "s.csv")
    lines = text.splitlines()
    assert lines[0].startswith("launch.gamma_deg,vehicle.cd,status,n_steps,t [s],x [m],z [m]")
    row = lines[3].split(",")  # gamma 80, cd 0.1... (grid order: first key slowest)
    assert float(row[0]) == res.inputs[2, 0] and float(row[5]) == res.x[2]
    assert lines[1].split(",")[2] == "ground_impact" and "ground impact" in lines[1]
    xr = pytest.importorskip("xarray")
    res.to_netcdf(tmp_path / "s.nc")
    with xr.open_dataset(tmp_path / "s.nc") as ds:
        assert ds["x"].shape == (3, 2)
        assert np.array_equal(ds["x"].values.ravel(), res.x)
        assert ds["x"].attrs["units"] == "m"
        flags = ds["status"].attrs["flag_meanings"].split()
        assert [flags[v] for v in ds["status"].values.ravel()] == res.status.tolist()
        assert gt.loads_case(ds.attrs["case_toml"]) == PAPER


def test_resume_after_a_killed_sweep(tmp_path):
    params = {"launch.gamma_deg": np.linspace(80, 89, 40)}
    full = gt.sweep(PAPER, params, tol=1e-8, chunk_size=5, workers=1, progress=False)
    ran = []

    def die_at_5(k):
        ran.append(k)
        if k == 5:
            raise KeyboardInterrupt  # the sweep is killed while running chunk 5

    with pytest.raises(KeyboardInterrupt), chunk_hook(die_at_5):
        gt.sweep(PAPER, params, tol=1e-8, chunk_size=5, workers=1, progress=False,
                 resume_dir=tmp_path)
    assert sorted(p.name for p in tmp_path.glob("chunk-*.npz")) == \
        [f"chunk-{k:07d}.npz" for k in range(5)]
    ran.clear()
    with chunk_hook(ran.append):
        res = gt.sweep(PAPER, params, tol=1e-8, chunk_size=5, workers=2, progress=False,
                       resume_dir=tmp_path)
    assert sorted(ran) == [5, 6, 7] and res.timing["chunks_loaded"] == 5
    assert np.array_equal(res.x, full.x) and np.array_equal(res.inputs, full.inputs)
    assert res.status.tolist() == full.status.tolist()
    # a damaged chunk file is run again; a different sweep in the same directory is refused
    (tmp_path / "chunk-0000002.npz").write_bytes(b"garbage")
    ran.clear()
    with pytest.warns(RuntimeWarning, match="chunk-0000002.npz is not an .npz archive"), \
            chunk_hook(ran.append):
        res = gt.sweep(PAPER, params, tol=1e-8, chunk_size=5, progress=False,
                       resume_dir=tmp_path)
    assert ran == [2] and np.array_equal(res.x, full.x)
    with pytest.raises(InputError, match="resume_dir"), chunk_hook(ran.append):
        gt.sweep(PAPER, params, tol=1e-9, chunk_size=5, progress=False, resume_dir=tmp_path)


# the chunks whose first attempt failed: module level, because the hook travels to the Dask
# workers pickled, and a module-level function is pickled by reference (the in-process workers
# then call this very function, which changes this very list)
_FAILED: list[int] = []


def _flaky(k):  # the first attempt of chunk 3 fails, as a lost worker's chunk would
    if k == 3 and not _FAILED:
        _FAILED.append(k)
        raise ConnectionResetError("worker lost")


def test_dask_local_cluster_equals_local_run():
    distributed = pytest.importorskip("distributed")
    params = {"launch.gamma_deg": np.linspace(60, 89, 30), "vehicle.alpha_deg": [0.0, 1.0]}
    local = gt.sweep(PAPER, params, tol=1e-9, chunk_size=8, progress=False)
    failed = _FAILED
    failed.clear()
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client, chunk_hook(_flaky):
        res = gt.sweep(PAPER, params, tol=1e-9, chunk_size=8, progress=False, client=client)
    assert failed == [3]
    assert res.timing["workers"] == "dask"
    for k in ("x", "z", "u", "w", "t", "mass", "n_steps", "error_estimate"):
        assert np.array_equal(getattr(res, k), getattr(local, k), equal_nan=True)
    assert res.status.tolist() == local.status.tolist() and res.messages == local.messages


def test_cli_sweep(tmp_path, capsys):
    from gravturn.cli import main
    out = tmp_path / "s.csv"
    assert main(["sweep", "--preset", "paper-regular", "--param", "launch.gamma_deg=80:89:4",
                 "--tol", "1e-8", "--out", str(out), "--no-progress"]) == 0
    text = capsys.readouterr().out
    assert "sweep of 4 points" in text and "burnout 4" in text
    assert len(out.read_text().splitlines()) == 5
    assert main(["sweep", "--preset", "paper-regular", "--disperse",
                 "vehicle.thrust=normal:1e5", "--samples", "20", "--seed", "2", "--tol", "1e-8",
                 "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["points"] == 20 and d["seed"] == 2 and d["dispersions"]["vehicle.thrust"] == {
        "dist": "normal", "mean": PAPER.vehicle.thrust, "sigma": 1e5}
    for argv, field in ((["--param", "launch.gamma_deg=1:2"], "--param launch.gamma_deg"),
                        (["--param", "launch.gamma_deg=80", "--out", "x.xlsx"], "--out"),
                        (["--samples", "3"], "--disperse"),
                        (["--disperse", "vehicle.cd=normal:0.1"], "--samples"),
                        (["--param", "vehicle.cd=0.1", "--disperse", "vehicle.cd=normal:0.1",
                          "--samples", "2"], "--param/--disperse"),
                        ([], "--param"),
                        (["--param", "vehicle.alpha_deg=0,95"], "sweep point 1"),
                        (["--disperse", "vehicle.cd=poisson:1", "--samples", "2"], "dist")):
        assert main(["sweep", "--preset", "paper-regular", "--no-progress"] + argv) == 2
        err = capsys.readouterr().err
        assert field in err and "Traceback" not in err


@pytest.mark.parametrize("method", ["III", "I", "II"])
def test_lean_ground_impact_agrees_with_the_general_path(method):
    """simulate's lean path for a ground impact (one kernel call) and the general flight path
    (forced by a user event that never fires) report the same end."""
    case = gt.case_from_dict(truth.case_dict(alpha_deg=2.0, gamma_deg=65.0))
    lean = gt.simulate(case, method, tol=1e-10)
    full = gt.simulate(case, method, tol=1e-10, events=[gt.Event(kind="altitude", value=1e7)])
    assert lean.status is full.status is gt.Status.GROUND_IMPACT
    assert lean.n_steps == full.n_steps
    a, b = np.array(lean.end), np.array(full.end)
    assert np.all(np.abs(a - b) <= 1e-13 * np.maximum(np.abs(b), 1.0))
    assert [e.name for e in lean.events] == [e.name for e in full.events] == ["ground_impact"]
    assert lean.error_estimate == pytest.approx(full.error_estimate, rel=1e-12)
    assert lean.phases[0].end == lean.end
    # and the independent reference: the impact time and state
    t_imp, y, impacted, _ = truth.integrate(truth.case_dict(alpha_deg=2.0, gamma_deg=65.0))
    assert impacted and lean.end.t == pytest.approx(t_imp, rel=1e-9)
    assert truth.rel_err(np.array([lean.end.x, lean.end.z, lean.end.u, lean.end.w]), y) < 1e-8


def test_sweep_carries_the_warnings_of_simulate():
    res = gt.sweep(PAPER, {"launch.speed": [0.5, 50.0]}, tol=1e-9, progress=False)
    tr = gt.simulate(sw.point_case(PAPER, res.names, res.inputs[0]), tol=1e-9)
    assert tr.warnings and all(w in res.messages[0] for w in tr.warnings)
    assert 1 not in res.messages
    same_point(res, 0, tr)


def test_sweep_with_svml_runs_one_trajectory_per_group_and_still_equals_simulate(monkeypatch):
    """Where numba uses Intel's SVML (exp and log not the C library's to the bit), the sweep
    runs every row alone (lane width 1 in the batch loop, or the one-row loop where the batch
    loop is not in the cache), so that none runs in the lane loop: the results stay equal to
    simulate (and, here without SVML, to the lane loop's)."""
    from gravturn import _jit
    from gravturn.series import continuation as cont
    values = {"launch.gamma_deg": np.linspace(60, 89, 11), "vehicle.alpha_deg": [0.0, 1.5]}
    lanes = gt.sweep(PAPER, values, tol=1e-10, workers=1, progress=False)
    seen = []
    real, real_rows = cont.propagate_batch, cont.propagate_rows

    def spy(spec, X0, PRM, GROUP, JOB, EV, OUT):
        seen.append(int(spec[cont.K_WIDTH]))
        return real(spec, X0, PRM, GROUP, JOB, EV, OUT)

    def spy_rows(*args):
        seen.append("rows")
        return real_rows(*args)

    monkeypatch.setattr(_jit, "SVML", True)
    monkeypatch.setattr(cont, "propagate_batch", spy)
    monkeypatch.setattr(cont, "propagate_rows", spy_rows)
    one = gt.sweep(PAPER, values, tol=1e-10, workers=1, progress=False)
    assert seen and all(w in (1, "rows") for w in seen)
    for name in ("status", "t", "x", "z", "u", "w", "mass", "n_steps", "error_estimate"):
        np.testing.assert_array_equal(getattr(one, name), getattr(lanes, name), err_msg=name)
    for i in range(len(one)):
        same_point(one, i, gt.simulate(sw.point_case(PAPER, one.names, one.inputs[i]), "III",
                                  tol=1e-10))
