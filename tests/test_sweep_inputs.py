"""Sweep inputs answered (issue 13): seeds, launch keys that override the case's launch form,
sweep values that are not real numbers, repeated dispersion keys, crafted result documents.

Every expected number comes from an independent run: ``gt.simulate`` of a case built from
its own dict, or numpy's generator drawn here."""

import copy
import json
import math
import time

import numpy as np
import pytest

import gravturn as gt
from gravturn.cli import main
from gravturn.errors import InputError
from gravturn.sweeps.settings import chunk_hook

from gravturn.cli_values import parse_values
from gravturn.sweeps import chunk, points
from sweep_truth import same_point
PAPER = gt.preset("paper-regular")


def _case(**launch):
    d = gt.case_to_dict(PAPER)
    d["launch"] = dict(launch)
    return gt.case_from_dict(d)


# ---- finding 4: seeds ----------------------------------------------------------------------


DISP = {"vehicle.cd": ("normal", 0.01)}


@pytest.mark.parametrize("seed", [2 ** 63, 10 ** 30, -1, np.uint64(2 ** 63), True, 1.0])
def test_a_seed_out_of_range_is_refused_at_once(seed):
    with pytest.raises(InputError, match=r"seed = .* an integer, 0 <= seed < 2\*\*63") as e:
        gt.monte_carlo(PAPER, DISP, samples=2, seed=seed, progress=False)
    assert "\n" not in str(e.value)


def test_a_large_seed_runs_and_writes_netcdf(tmp_path):
    seed = 2 ** 63 - 1
    res = gt.monte_carlo(PAPER, DISP, samples=3, seed=seed, tol=1e-7, progress=False)
    rng = np.random.default_rng(seed)  # the documented sampling, drawn here
    assert np.array_equal(res.inputs[:, 0], rng.normal(PAPER.vehicle.cd, 0.01, 3))
    xr = pytest.importorskip("xarray")
    big = gt.monte_carlo(PAPER, DISP, samples=3, seed=2 ** 31, tol=1e-7, progress=False)
    big.to_netcdf(tmp_path / "s.nc")  # was: ValueError, could not cast int64 to int32
    with xr.open_dataset(tmp_path / "s.nc") as ds:
        assert int(ds.attrs["seed"]) == 2 ** 31
        assert np.array_equal(ds["x"].values, big.x)


# ---- finding 5: a swept launch key overrides the case's launch form -----------------------


def test_sweeping_gamma_or_speed_of_a_case_stored_as_components():
    case = _case(speed=40.0, gamma_deg=86.5)
    assert "u0" in gt.case_to_dict(case)["launch"]  # hypot gives 39.99999999999999
    res = gt.sweep(case, {"launch.gamma_deg": [80.0, 85.0, 88.0]}, tol=1e-9, progress=False)
    for i, g in enumerate([80.0, 85.0, 88.0]):
        same_point(res, i, gt.simulate(_case(speed=40.0, gamma_deg=g), tol=1e-9))
    res = gt.sweep(case, {"launch.speed": [30.0, 50.0], "vehicle.cd": [0.1, 0.2]}, tol=1e-9,
                   progress=False)
    for i, (s, cd) in enumerate([(30.0, 0.1), (30.0, 0.2), (50.0, 0.1), (50.0, 0.2)]):
        d = gt.case_to_dict(_case(speed=s, gamma_deg=86.5))
        d["vehicle"]["cd"] = cd
        same_point(res, i, gt.simulate(gt.case_from_dict(d), tol=1e-9))
    mc = gt.monte_carlo(case, {"launch.gamma_deg": ("uniform", 84.0, 86.0)}, samples=20,
                        seed=3, tol=1e-8, progress=False)
    assert mc.counts() == {"burnout": 20} and not mc.all_invalid
    g = np.random.default_rng(3).uniform(84.0, 86.0, 20)
    for i in (0, 19):
        same_point(mc, i, gt.simulate(_case(speed=40.0, gamma_deg=g[i]), tol=1e-8))


def test_sweeping_a_velocity_component_of_a_polar_case():
    w0 = PAPER.launch.w0
    res = gt.sweep(PAPER, {"launch.u0": [5.0, 9.0]}, tol=1e-9, progress=False)
    for i, u in enumerate([5.0, 9.0]):
        same_point(res, i, gt.simulate(_case(u0=u, w0=w0), tol=1e-9))


def test_a_run_in_which_no_point_is_valid_says_so():
    mc = gt.monte_carlo(PAPER, {"vehicle.cd": ("normal", -1.0, 0.01)}, samples=5, seed=1,
                        tol=1e-8, progress=False)
    assert mc.counts() == {"invalid_input": 5} and mc.all_invalid
    some = gt.sweep(PAPER, {"vehicle.cd": [0.1, -0.1]}, tol=1e-8, invalid="mark",
                    progress=False)
    assert not some.all_invalid


# ---- finding 6: sweep values are real numbers; a dispersion key once ----------------------


@pytest.mark.parametrize("values", [
    [True, False], np.array([True]), [0.1, True], "0.1", ["0.1", "0.2"], np.array(["0.1"]),
    np.array([0.1 + 2j]), [0.1 + 0j], np.array(["2020-01-01"], dtype="datetime64[D]"),
    np.ma.masked_array([0.1, 0.2], mask=[False, True]), [10 ** 400], [0.1, -10 ** 400]])
def test_sweep_values_that_are_not_real_numbers_are_refused(values):
    with pytest.raises(InputError, match=r"sweep values of vehicle\.cd") as e:
        gt.sweep(PAPER, {"vehicle.cd": values}, tol=1e-8, progress=False)
    assert "\n" not in str(e.value)


def test_real_number_kinds_are_accepted():
    res = gt.sweep(PAPER, {"vehicle.cd": [np.float32(0.25), 0, np.int64(1), 0.5]}, tol=1e-8,
                   progress=False)
    assert res.inputs[:, 0].tolist() == [0.25, 0.0, 1.0, 0.5]


def test_a_repeated_dispersion_key_is_refused():
    pairs = [("vehicle.cd", "normal:0.01"), ("launch.gamma_deg", ("uniform", 84.0, 86.0))]
    a = gt.monte_carlo(PAPER, pairs, samples=4, seed=2, tol=1e-8, progress=False)
    b = gt.monte_carlo(PAPER, dict(pairs), samples=4, seed=2, tol=1e-8, progress=False)
    assert np.array_equal(a.inputs, b.inputs) and np.array_equal(a.x, b.x)
    with pytest.raises(InputError, match=r"dispersions = 'vehicle.cd'.*each key once"):
        gt.monte_carlo(PAPER, pairs + [("vehicle.cd", "normal:0.02")], samples=4, seed=2)


# ---- finding 7: crafted result documents -------------------------------------------------


@pytest.fixture(scope="module")
def doc():
    res = gt.sweep(PAPER, {"launch.gamma_deg": [60.0, 80.0, 85.0], "vehicle.cd": [0.0, 0.1]},
                   tol=1e-8, progress=False)
    return json.loads(res.to_json())


def _edited(doc, path, value):
    d = copy.deepcopy(doc)
    t = d
    for k in path[:-1]:
        t = t[k]
    if value is KeyError:
        del t[path[-1]]
    else:
        t[path[-1]] = value
    return d


@pytest.mark.parametrize("path, value, field", [
    (("results", "x"), [1.0, 2.0], "results.x"),                       # ragged
    (("inputs", "vehicle.cd"), [0.0] * 5, "inputs.vehicle.cd"),        # ragged
    (("results", "status"), ["flying"] * 6, "results.status"),         # unknown status
    (("results", "status"), [1] * 6, "results.status"),
    (("results", "x"), "abc", "results.x"),                            # wrong types
    (("results", "x"), [{"a": 1}] * 6, "results.x"),
    (("results", "x"), [True] * 6, "results.x"),
    (("results", "t"), [10 ** 400] * 6, "results.t"),
    (("results", "n_steps"), [1.5] * 6, "results.n_steps"),
    (("results", "n_steps"), [-1] * 6, "results.n_steps"),
    (("results",), [], "results"),
    (("results", "u"), KeyError, "results.u"),
    (("names",), 5, "names"),
    (("names",), ["launch.gamma_deg", "launch.gamma_deg"], "names"),
    (("inputs",), None, "inputs"),
    (("messages",), {"x": "m"}, "messages"),
    (("messages",), {"99": "m"}, "messages"),
    (("messages",), {"0": 5}, "messages"),
    (("grid", "shape"), [2, 2], "grid.shape"),
    (("grid", "shape"), [2, 3], "grid.coords.launch.gamma_deg"),
    (("grid", "shape"), "3x2", "grid.shape"),
    (("grid", "coords", "vehicle.cd"), [0.0], "grid.coords.vehicle.cd"),
    (("grid",), 7, "grid"),
    (("tol",), "small", "tol"),
    (("max_steps",), 1.5, "max_steps"),
    (("method",), "IV", "method"),
    (("seed",), -3, "seed"),
    (("seed",), 2 ** 64, "seed"),
    (("dispersions",), [1], "dispersions"),
    (("timing",), 3, "timing"),
    (("case",), "a case", "case"),
])
def test_a_crafted_result_document_is_refused_naming_the_field(doc, path, value, field):
    with pytest.raises(InputError) as e:
        gt.SweepResult.from_dict(_edited(doc, path, value))
    assert field in str(e.value) and "\n" not in str(e.value)


def test_the_document_as_written_reads_back(doc):
    back = gt.SweepResult.from_dict(doc)
    assert back.shape == (3, 2) and len(back) == 6
    with pytest.raises(InputError, match="sweep JSON"):
        gt.SweepResult.from_json("{not json")
    assert math.isnan(gt.SweepResult.from_dict(
        _edited(doc, ("results", "error_estimate"), [None] * 6)).error_estimate[0])


# ---- finding 8: memory per point, and a cap by memory -------------------------------------


def test_sweep_memory_per_point_is_the_documented_figure():
    import tracemalloc
    n = 100_000
    gammas = np.linspace(80.0, 89.0, n)
    gt.sweep(PAPER, {"launch.gamma_deg": gammas[:10]}, tol=1e-5, progress=False)  # warm
    tracemalloc.start()
    try:
        res = gt.sweep(PAPER, {"launch.gamma_deg": gammas}, tol=1e-5, workers=2,
                       progress=False)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert res.counts() == {"burnout": n}
    # documented: 88 + 24 per key bytes per point, and the chunks in flight (a few MB);
    # it was about 245 bytes per point (every chunk's results held twice)
    assert peak < n * (88 + 24) + 4e6, peak / n


def test_a_sweep_larger_than_the_memory_is_refused_with_the_estimate(monkeypatch):
    monkeypatch.setattr(points, "physical_memory", lambda: 1_000_000)  # a 1 MB machine
    with pytest.raises(InputError, match=r"params = '10000 points'.*estimated 0.00112 GB"):
        gt.sweep(PAPER, {"launch.gamma_deg": np.linspace(80.0, 89.0, 10_000)})
    with pytest.raises(InputError, match=r"params = '10000 points'"):
        gt.sweep(PAPER, {"launch.gamma_deg": np.linspace(80, 89, 100),
                         "vehicle.cd": np.linspace(0, 0.2, 100)})
    with pytest.raises(InputError, match=r"samples = '10000 points'.*GB"):
        gt.monte_carlo(PAPER, DISP, samples=10_000, seed=1)
    with pytest.raises(InputError, match=r"--param launch.gamma_deg = '10000 points'"):
        parse_values("80:89:10000", "--param launch.gamma_deg")
    res = gt.sweep(PAPER, {"launch.gamma_deg": np.linspace(80.0, 89.0, 1000)}, tol=1e-5,
                   progress=False)
    assert len(res) == 1000


def test_uniform_wider_than_a_float_is_refused_not_an_overflow():
    """--disperse vehicle.thrust=uniform:-1e308:1e308 was an OverflowError (exit 1)."""
    with pytest.raises(InputError, match="finite width"):
        gt.monte_carlo(gt.preset("paper-regular"),
                       {"vehicle.thrust": ("uniform", -1e308, 1e308)}, samples=3, seed=0)
    assert main(["sweep", "--preset", "paper-regular", "--disperse",
                 "vehicle.thrust=uniform:-1e308:1e308", "--samples", "3",
                 "--no-progress"]) == 2


def test_sweep_text_table_columns_line_up():
    """The statistics table's columns end at the same character on every line (the
    gamma_deg [deg] label pushed its row out of line)."""
    res = gt.sweep(gt.preset("paper-regular"), {"launch.gamma_deg": [80.0, 81.0, 82.0]},
                   tol=1e-9, progress=False)
    lines = res.report().splitlines()
    start = next(i for i, ln in enumerate(lines) if ln.startswith("burn-out"))
    table = lines[start:start + 1 + len(res.summary()["stats"])]
    assert len(table) >= 7
    assert len({len(ln) for ln in table}) == 1, table
    ends = [[m.end() for m in __import__("re").finditer(r"\S+", ln)][-7:] for ln in table]
    assert all(e == ends[0] for e in ends), table


def test_monte_carlo_seed_defaults_to_the_clis():
    """gt.monte_carlo required seed while `gravturn sweep --disperse` defaults it to 0."""
    case = gt.preset("paper-regular")
    a = gt.monte_carlo(case, {"vehicle.cd": ("normal", 0.01)}, samples=4, tol=1e-9,
                       progress=False)
    rng = np.random.default_rng(0)
    np.testing.assert_array_equal(a.inputs[:, 0], rng.normal(case.vehicle.cd, 0.01, 4))
    assert a.seed == 0


def test_keys_of_both_launch_forms_are_refused_before_the_run():
    """--param launch.u0 with --param launch.speed: the last applied won, so the result
    depended on the order of the keys (x1 -129271 m one way, -111250 m the other)."""
    case = gt.preset("paper-regular")
    for params in ({"launch.u0": [1.0, 3.0], "launch.speed": [30.0]},
                   {"launch.speed": [30.0], "launch.u0": [1.0, 3.0]},
                   {"launch.gamma_deg": [80.0], "launch.w0": [40.0]}):
        with pytest.raises(InputError, match="one launch form"):
            gt.sweep(case, params, progress=False)
    with pytest.raises(InputError, match="one launch form"):
        gt.monte_carlo(case, {"launch.u0": ("normal", 0.1), "launch.speed": ("normal", 1.0)},
                       samples=3)


@pytest.mark.parametrize("key, truth", [
    ("launch.gamma_deg", 86.5), ("launch.speed", 40.0),
    ("launch.u0", 40.0 * math.cos(math.radians(86.5))),
    ("launch.w0", 40.0 * math.sin(math.radians(86.5)))])
def test_a_dispersion_about_the_nominal_finds_it_in_either_launch_form(key, truth):
    """A normal spec without a mean is centred on the case's value in the form asked for
    (the case stores speed 40 / 86.5 deg as u0, w0; 'no nominal value' was the answer)."""
    d = gt.case_to_dict(gt.preset("paper-regular"))
    d["launch"] = {"speed": 40.0, "gamma_deg": 86.5}
    case = gt.case_from_dict(d)
    mc = gt.monte_carlo(case, {key: ("normal", 1e-9)}, samples=5, tol=1e-9, progress=False)
    assert mc.dispersions[key]["mean"] == pytest.approx(truth, rel=1e-14)
    assert np.all(mc.status == "burnout")


# ---- cold review: the first invalid point, whatever the timing --------------------------------

M0 = PAPER.vehicle.m0
# propellant_mass >= m0 is refused by the case validation (a cross-field check, found as the
# points are flown): points 6, 9 and 11 are invalid
PROP = np.full(12, 2.841e5)
PROP[[6, 9, 11]] = [8.0e5, 9.0e5, 7.9e5]
FIRST_BAD = int(np.argmax(PROP >= M0))


def _slow_chunk_of(i, chunk_size, ran=None, workers=2):
    """A chunk hook (:func:`gravturn.sweeps.settings.chunk_hook`) that delays the chunk holding
    point ``i``, so that later chunks finish before it (one worker runs the chunks in order,
    one after the other: no delay)."""
    import time

    def hook(k):
        if ran is not None:
            ran.append(k)
        if k == i // chunk_size and workers != 1:
            time.sleep(0.3)
    return hook


@pytest.mark.parametrize("workers", [1, 2])
@pytest.mark.parametrize("chunk_size", [1, 2, 4, 5, 12])
def test_invalid_raise_reports_the_first_invalid_point(workers, chunk_size):
    assert FIRST_BAD == 6
    hook = _slow_chunk_of(FIRST_BAD, chunk_size, workers=workers)
    with pytest.raises(InputError) as ei, chunk_hook(hook):
        gt.sweep(PAPER, {"vehicle.propellant_mass": PROP}, workers=workers,
                 chunk_size=chunk_size, progress=False)
    msg = str(ei.value)
    assert msg.startswith(f"sweep point {FIRST_BAD} (vehicle.propellant_mass=800000): "), msg
    assert "vehicle.propellant_mass" in msg and "\n" not in msg


def test_invalid_raise_stops_the_chunks_after_a_rejected_one():
    prop = np.full(40, 2.841e5)
    prop[3] = 8.0e5
    ran = []

    def hook(k):
        ran.append(k)
        time.sleep(0.02)
    with pytest.raises(InputError, match="sweep point 3 "), chunk_hook(hook):
        gt.sweep(PAPER, {"vehicle.propellant_mass": prop}, workers=2, chunk_size=1,
                 progress=False)
    assert set(range(4)) <= set(ran) and len(ran) < 15, ran


def test_invalid_raise_on_dask_reports_the_first_invalid_point():
    distributed = pytest.importorskip("distributed")
    hook = _slow_chunk_of(FIRST_BAD, 2)  # it travels to the workers pickled: it only sleeps
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        with pytest.raises(InputError) as ei, chunk_hook(hook):
            gt.sweep(PAPER, {"vehicle.propellant_mass": PROP}, chunk_size=2, progress=False,
                     client=client)
    assert str(ei.value).startswith(f"sweep point {FIRST_BAD} "), str(ei.value)


@pytest.mark.parametrize("drop", [None, 1, 2, "all but 2"])
def test_invalid_raise_on_a_resume_reports_the_first_invalid_point(tmp_path, drop):
    # a marked run writes every chunk (points 6, 9, 11 in chunks 1 and 2 of 4 points)
    kw = dict(chunk_size=4, progress=False, resume_dir=tmp_path)
    gt.sweep(PAPER, {"vehicle.propellant_mass": PROP}, workers=1, invalid="mark", **kw)
    chunks = sorted(tmp_path.glob("chunk-*.npz"))
    assert len(chunks) == 3
    if drop == "all but 2":
        chunks[0].unlink()
        chunks[1].unlink()
    elif drop is not None:
        chunks[drop].unlink()
    for workers in (1, 2):
        with pytest.raises(InputError) as ei, chunk_hook(_slow_chunk_of(FIRST_BAD, 4,
                                                                      workers=workers)):
            gt.sweep(PAPER, {"vehicle.propellant_mass": PROP}, workers=workers, **kw)
        assert str(ei.value).startswith(f"sweep point {FIRST_BAD} "), str(ei.value)


# ---- cold review: a point out of its key's range is refused before the sweep runs ------------


def _refusal(i, message):
    """The error of a run for point ``i`` whose message (as ``invalid="mark"`` keeps it) is
    ``message``: ``"values: the case's words"``."""
    where, inner = message.split(": ", 1)
    return f"sweep point {i} ({where}): {inner}"


def _no_run(monkeypatch):
    def fail(*a, **k):
        raise AssertionError("a chunk ran")
    monkeypatch.setattr(chunk, "run_chunk", fail)


def test_an_out_of_range_value_is_refused_before_any_point_runs(monkeypatch):
    vals = parse_values("0.1:1000.5:400")
    i = int(np.argmax(vals > 1000.0))  # cd is allowed in [0, 1000]
    assert i == 399
    # the words of a run of that point alone
    alone = gt.sweep(PAPER, {"vehicle.cd": [vals[i]]}, invalid="mark", workers=1,
                     progress=False).messages[0]
    _no_run(monkeypatch)
    for method in ("III", "numeric"):
        with pytest.raises(InputError) as ei:
            gt.sweep(PAPER, {"vehicle.cd": vals}, method=method, workers=2, progress=False)
        assert str(ei.value) == _refusal(i, alone)
        assert "0 <= cd <= 1000" in str(ei.value)


@pytest.mark.parametrize("key,values,first", [
    ("vehicle.alpha_deg", [0.0, 89.9, 90.0, -90.0], 2),        # open ends
    ("vehicle.cd", [0.0, 1000.0, -1e-300], 2),                 # closed ends
    ("vehicle.m0", [7.77e5, 5e-4], 1),                         # the floor of an open 0
    ("environment.scale_height", [2.6e4, 0.0], 1),
    ("launch.speed", [50.0, 1e5, 1.5e5], 2),
    ("launch.gamma_deg", [80.0, -180.0], 1),
    ("launch.z0", [0.0, -1.0], 1),
])
def test_each_key_is_checked_against_its_own_range(key, values, first, monkeypatch):
    alone = gt.sweep(PAPER, {key: [values[first]]}, invalid="mark", workers=1,
                     progress=False).messages[0]
    _no_run(monkeypatch)
    with pytest.raises(InputError) as ei:
        gt.sweep(PAPER, {key: values}, grid=True, workers=1, progress=False)
    assert str(ei.value) == _refusal(first, alone)


def test_a_grid_refuses_its_first_out_of_range_point(monkeypatch):
    params = {"vehicle.cd": [0.1, 0.2], "vehicle.cl": [0.0, 2e3, 0.5]}
    first = 1  # (cd 0.1, cl 2e3): the grid's second point
    alone = gt.sweep(PAPER, {"vehicle.cd": [0.1], "vehicle.cl": [2e3]}, invalid="mark",
                     workers=1, progress=False).messages[0]
    _no_run(monkeypatch)
    with pytest.raises(InputError) as ei:
        gt.sweep(PAPER, params, workers=1, progress=False)
    assert str(ei.value) == _refusal(first, alone)


def test_mark_and_cross_field_checks_still_run_the_points(monkeypatch):
    _no_run(monkeypatch)
    with pytest.raises(AssertionError, match="a chunk ran"):
        gt.sweep(PAPER, {"vehicle.cd": [0.1, 2e3]}, invalid="mark", workers=1, progress=False)
    with pytest.raises(AssertionError, match="a chunk ran"):  # propellant_mass > m0
        gt.sweep(PAPER, {"vehicle.propellant_mass": [2e5, 9e5]}, workers=1, progress=False)


def test_the_cli_refuses_an_out_of_range_sweep_before_it_runs(monkeypatch, capsys):
    _no_run(monkeypatch)
    assert main(["sweep", "--preset", "paper-regular", "--param", "vehicle.cd=0.1:1000.5:400",
                 "--method", "numeric", "--invalid", "raise"]) == 2
    err = capsys.readouterr().err
    assert "sweep point 399 " in err and "0 <= cd <= 1000" in err


# ---- cold review: stage keys ---------------------------------------------------------------


STAGED = gt.loads_case("""
[[stage]]
m0 = 7.77e5
thrust = 1.555e7
mass_flow = 2.029e3
propellant_mass = 2.841e5
area = 37.6
jettison_mass = 1.0e5
[[stage.schedule]]
t = 50.0
thrust = 1.4e7
[[stage]]
thrust = 3.0e6
mass_flow = 1.0e3
propellant_mass = 2.0e5
area = 10.0
[launch]
speed = 50.0
gamma_deg = 80.0
""")


def test_a_stage_sweep_key_on_a_single_vehicle_case_says_to_use_vehicle_keys():
    for key in ("stage.1.cd", "stage.cd"):
        with pytest.raises(InputError) as ei:
            gt.sweep(PAPER, {key: [0.1]}, progress=False)
        msg = str(ei.value)
        assert "vehicle.cd" in msg and "no [[stage]] tables" in msg and "<= 0" not in msg, msg


def test_a_sweep_over_a_schedule_entry_equals_the_runs_of_its_cases():
    ts = [20.0, 30.0, 120.0]
    res = gt.sweep(STAGED, {"stage.1.schedule.1.t": ts}, tol=1e-9, workers=2, chunk_size=1,
                   progress=False)
    for i, t in enumerate(ts):
        d = gt.case_to_dict(STAGED)
        d["stage"][0]["schedule"][0]["t"] = t
        same_point(res, i, gt.simulate(gt.case_from_dict(d), tol=1e-9))
    assert len(set(res.x.tolist())) == 3  # the entry's time changed each flight


@pytest.mark.parametrize("key,needle", [
    ("stage.1.schedule.2.t", "1 <= M <= 1"),
    ("stage.2.schedule.1.t", "stage 2 has none; add them in the case file"),
    ("stage.1.schedule.1.jettison_mass", "a schedule key"),
    ("stage.3.cd", "1 <= N <= 2"),
])
def test_bad_schedule_sweep_keys_are_named(key, needle):
    with pytest.raises(InputError) as ei:
        gt.sweep(STAGED, {key: [1.0]}, progress=False)
    assert needle in str(ei.value), str(ei.value)


def test_stage_and_schedule_values_are_checked_before_the_run(monkeypatch):
    for key, vals, first in (("stage.1.schedule.1.t", [20.0, 0.0], 1),
                             ("stage.1.schedule.1.mass_flow", [900.0, 1e-10], 1),
                             ("stage.1.jettison_mass", [1e5, -1.0], 1),
                             ("stage.2.cd", [0.1, 0.2, 1001.0], 2)):
        alone = gt.sweep(STAGED, {key: [vals[first]]}, invalid="mark", workers=1,
                         progress=False).messages[0]
        with monkeypatch.context() as mp:
            _no_run(mp)
            with pytest.raises(InputError) as ei:
                gt.sweep(STAGED, {key: vals}, workers=1, progress=False)
        assert str(ei.value) == _refusal(first, alone), key
        assert key in str(ei.value)


@pytest.mark.parametrize("kw", [{"workers": 100_000}, {"workers": 0}, {"retries": 10**6},
                                {"chunk_size": 10**12}])
def test_thread_counts_and_chunk_sizes_are_bounded(kw):
    """--workers 100000 was accepted and started that many threads."""
    with pytest.raises(InputError, match=next(iter(kw))):
        gt.sweep(gt.preset("paper-regular"), {"launch.gamma_deg": [80.0]}, progress=False, **kw)


#: A refused value of every RunSettings field, with the range its message names.
RUN_SETTINGS_REFUSED = {
    "method": ("IV", "one of 'III', 'I', 'II', 'numeric'"),
    "tol": (0.1, "1e-15 <= tol <= 0.001"),
    "max_steps": (0, "1 <= max_steps <= 1e9"),
    "workers": (0, "1 <= workers <= 1024"),
    "chunk_size": (0, "1 <= chunk_size <= 1000000000"),
    "invalid": ("skip", "one of 'raise', 'mark'"),
    "retries": (-1, "0 <= retries <= 100"),
    "progress": ("yes", "True or False"),
    "client": (object(), "a dask.distributed.Client"),
    "resume_dir": ("", "the path of a directory"),
    "before_chunk": (5, "a callable of the chunk index, or None"),
}


@pytest.mark.parametrize("field", sorted(RUN_SETTINGS_REFUSED))
def test_every_run_setting_is_refused_by_name_and_range(field):
    """The keyword options of gt.sweep and gt.monte_carlo are checked in one place,
    RunSettings.checked: each field's refusal names the field and its allowed range (a field
    added without an entry here fails)."""
    import dataclasses

    from gravturn.sweeps.settings import RunSettings
    assert set(RUN_SETTINGS_REFUSED) == {f.name for f in dataclasses.fields(RunSettings)}
    value, allowed = RUN_SETTINGS_REFUSED[field]
    with pytest.raises(InputError) as ei:
        RunSettings(**{field: value}).checked(PAPER)
    assert str(ei.value).startswith(f"{field} = ") and allowed in str(ei.value)
    if field != "before_chunk":  # no keyword of the public calls (the tests' seam)
        with pytest.raises(InputError, match=f"^{field} = "):
            gt.sweep(PAPER, {"vehicle.cd": [0.1]}, **{field: value})
        with pytest.raises(InputError, match=f"^{field} = "):
            gt.monte_carlo(PAPER, {"vehicle.cd": ("normal", 0.01)}, samples=2,
                           **{field: value})
