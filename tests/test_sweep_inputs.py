"""Sweep inputs answered (issue 13): seeds, launch keys that override the case's launch form,
sweep values that are not real numbers, repeated dispersion keys, crafted result documents.

Every expected number comes from an independent run: ``gt.simulate`` of a case built from
its own dict, or numpy's generator drawn here."""

import copy
import importlib
import json
import math

import numpy as np
import pytest

import gravturn as gt
from gravturn.cli import main
from gravturn.errors import InputError

sw = importlib.import_module("gravturn.sweep")
PAPER = gt.preset("paper-regular")


def _case(**launch):
    d = gt.case_to_dict(PAPER)
    d["launch"] = dict(launch)
    return gt.case_from_dict(d)


def _same(res, i, traj):
    e = traj.end
    assert res.status[i] == traj.status.code
    assert (res.t[i], res.x[i], res.z[i], res.u[i], res.w[i], res.mass[i]) == \
        (e.t, e.x, e.z, e.u, e.w, e.mass)
    assert res.n_steps[i] == traj.n_steps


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
        _same(res, i, gt.simulate(_case(speed=40.0, gamma_deg=g), tol=1e-9))
    res = gt.sweep(case, {"launch.speed": [30.0, 50.0], "vehicle.cd": [0.1, 0.2]}, tol=1e-9,
                   progress=False)
    for i, (s, cd) in enumerate([(30.0, 0.1), (30.0, 0.2), (50.0, 0.1), (50.0, 0.2)]):
        d = gt.case_to_dict(_case(speed=s, gamma_deg=86.5))
        d["vehicle"]["cd"] = cd
        _same(res, i, gt.simulate(gt.case_from_dict(d), tol=1e-9))
    mc = gt.monte_carlo(case, {"launch.gamma_deg": ("uniform", 84.0, 86.0)}, samples=20,
                        seed=3, tol=1e-8, progress=False)
    assert mc.counts() == {"burnout": 20} and not mc.all_invalid
    g = np.random.default_rng(3).uniform(84.0, 86.0, 20)
    for i in (0, 19):
        _same(mc, i, gt.simulate(_case(speed=40.0, gamma_deg=g[i]), tol=1e-8))


def test_sweeping_a_velocity_component_of_a_polar_case():
    w0 = PAPER.launch.w0
    res = gt.sweep(PAPER, {"launch.u0": [5.0, 9.0]}, tol=1e-9, progress=False)
    for i, u in enumerate([5.0, 9.0]):
        _same(res, i, gt.simulate(_case(u0=u, w0=w0), tol=1e-9))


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
    monkeypatch.setattr(sw, "_physical_memory", lambda: 1_000_000)  # a 1 MB machine
    with pytest.raises(InputError, match=r"params = '10000 points'.*estimated 0.00112 GB"):
        gt.sweep(PAPER, {"launch.gamma_deg": np.linspace(80.0, 89.0, 10_000)})
    with pytest.raises(InputError, match=r"params = '10000 points'"):
        gt.sweep(PAPER, {"launch.gamma_deg": np.linspace(80, 89, 100),
                         "vehicle.cd": np.linspace(0, 0.2, 100)})
    with pytest.raises(InputError, match=r"samples = '10000 points'.*GB"):
        gt.monte_carlo(PAPER, DISP, samples=10_000, seed=1)
    with pytest.raises(InputError, match=r"--param launch.gamma_deg = '10000 points'"):
        sw.parse_values("80:89:10000", "--param launch.gamma_deg")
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
