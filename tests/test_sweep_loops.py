"""Which loop a sweep flies (gravturn.series.warmup.sweep_lanes): the 8-lane batch loop once it
is in the machine's cache; before, every row alone (gravturn.series.batch.propagate_rows)
while a background process compiles the batch loop (gravturn.series.background).  The two
loops give the same numbers to the bit (against each other, and against simulate); the
compiler is started once, of this gravturn, into this cache, leaves nothing to reap, and does
nothing where there is nothing to do."""

import os
import subprocess
import sys
import time

import numpy as np
import pytest

import gravturn as gt
from gravturn import _jit
from gravturn import sweeps as sw
from gravturn.series import continuation as cont
from gravturn.series import background, warmup
from sweep_truth import equals_simulate

pytestmark = pytest.mark.skipif(not _jit.JIT_ENABLED, reason="the compiled loops need numba")

PAPER = gt.preset("paper-regular")
FIELDS = ("status", "t", "x", "z", "u", "w", "mass", "n_steps", "error_estimate")


def _altitudes_case():
    d = gt.case_to_dict(PAPER)
    d["event"] = [{"kind": "altitude", "value": 1500.0 * (q + 1), "direction": "rising"}
                  for q in range(9)]
    return gt.case_from_dict(d)


def _runs(monkeypatch, lanes):
    """Sweeps and a Monte Carlo flown with the batch loop (``lanes``) or one row at a time:
    launch angles down to ground impacts, 9 recorded altitude crossings (more than a lane
    keeps), a vehicle key that makes a group per point, methods I and II: every one through the
    batch path (the flat earth's exponential air here; stages are flown point by point, by
    simulate)."""
    monkeypatch.setattr(warmup, "sweep_lanes", lambda order: lanes)
    calls = {"rows": 0, "batch": 0}
    for name, real in (("rows", cont.propagate_rows), ("batch", cont.propagate_batch)):
        def spy(*a, _real=real, _name=name):
            calls[_name] += 1
            return _real(*a)
        monkeypatch.setattr(cont, f"propagate_{name}", spy)
    angles = {"launch.gamma_deg": np.linspace(55.0, 89.0, 37)}
    out = [gt.sweep(PAPER, angles, tol=1e-10, workers=1, progress=False),
           gt.sweep(_altitudes_case(), angles, tol=1e-12, workers=1, progress=False),
           gt.sweep(PAPER, {"vehicle.cd": np.linspace(0.1, 0.9, 19),
                            "launch.gamma_deg": [70.0, 85.0]}, workers=1, progress=False),
           gt.monte_carlo(PAPER, {"vehicle.thrust": ("normal", 1.5e5),
                                  "environment.scale_height": ("uniform", 6500.0, 8500.0)},
                          samples=29, seed=11, workers=1, progress=False)]
    for method in ("I", "II"):
        out.append(gt.sweep(PAPER, angles, method=method, tol=1e-11, workers=1,
                            progress=False))
    assert calls["batch" if lanes else "rows"] >= len(out) and \
        calls["rows" if lanes else "batch"] == 0
    monkeypatch.undo()
    return out


def test_rows_one_at_a_time_equal_the_batch_loop_bit_for_bit(monkeypatch):
    rows = _runs(monkeypatch, False)
    lanes = _runs(monkeypatch, True)
    for r, b in zip(rows, lanes):
        for name in FIELDS:
            np.testing.assert_array_equal(getattr(r, name), getattr(b, name), err_msg=name)
    impacts = rows[0].status == "ground_impact"
    assert impacts.any() and (~impacts).any()
    res = rows[0]
    for i in (0, 18, 36):  # against simulate too (its lean path, its conversions)
        tr = gt.simulate(sw.point_case(PAPER, res.names, res.inputs[i]), "III", tol=1e-10)
        assert res.t[i] == tr.end.t and res.z[i] == tr.end.z and res.w[i] == tr.end.w


def test_the_rows_loop_is_the_batch_kernel_with_every_row_alone():
    """propagate_rows against propagate_batch at lane width 1 (every row through the scalar
    loop) and at width 8, on the kernels' own inputs: three vehicles mixed in the rows."""
    from gravturn.prepared import prepare
    PRM, JOB = [], []
    for alpha in (2.0, -1.0, 4.0):
        run = prepare(sw.point_case(PAPER, ["vehicle.alpha_deg"], [alpha]), "III", 1e-12,
                      100000)
        PRM.append(run.prm)
        JOB.append(run.job)
        EVT = run.events
    PRM, JOB = np.asarray(PRM), np.asarray(JOB)
    EVT = np.repeat(EVT[None], 3, axis=0)
    n = 21
    rng = np.random.default_rng(3)
    X0 = np.column_stack([np.zeros(n), np.zeros(n), np.full(n, 50.0), rng.uniform(50, 89, n)])
    GROUP = rng.integers(0, 3, n).astype(np.int64)
    order = int(JOB[0, cont.J_ORDER])
    k, lane = cont.kernel_address(run.code, order), cont.lane_kernel_address(run.code, order)
    outs = []
    for width, loop in ((cont.LANES, cont.propagate_batch), (1, cont.propagate_batch),
                        (cont.LANES, cont.propagate_rows)):
        OUT = np.empty((n, cont.B_COLUMNS))
        loop(cont.batch_spec(k, lane, run.code, True, width), X0, PRM, GROUP, JOB, EVT, OUT)
        outs.append(OUT)
    assert (outs[0][:, cont.B_STATUS] == cont.EVENT).any()
    for OUT in outs[1:]:
        assert np.array_equal(OUT, outs[0], equal_nan=True)


def _fresh_start(monkeypatch):
    """The policy as on a machine without the batch loop in its cache, background allowed,
    no compiler running, nothing started yet in this process; returns the recorded calls of
    a fake ``subprocess.run``."""
    started = []
    monkeypatch.setenv("GRAVTURN_BACKGROUND_COMPILE", "1")
    monkeypatch.setattr(warmup, "_batch_cached", lambda: False)
    monkeypatch.setattr(background, "compiling", lambda: False)
    monkeypatch.setattr(background, "_STARTED", [])
    monkeypatch.setattr(background.subprocess, "run",
                        lambda cmd, **kw: started.append((cmd, kw)))
    if not background.allowed():
        pytest.skip("no lasting kernel cache here")
    return started


def _spy_loops(monkeypatch):
    calls = []
    for name in ("rows", "batch"):
        real = getattr(cont, f"propagate_{name}")
        monkeypatch.setattr(cont, f"propagate_{name}",
                            lambda *a, _r=real, _n=name: calls.append(_n) or _r(*a))
    return calls


def test_a_first_sweep_flies_rows_and_compiles_the_batch_loop_in_the_background(
        monkeypatch, capsys):
    """With the batch loop not in the cache, the sweep flies one row at a time and starts one
    background compiler (through /bin/sh, of this gravturn, into this cache), once a process,
    and says so once on stderr; its numbers are simulate's; once the batch loop is in the
    cache the next sweep takes it."""
    started = _fresh_start(monkeypatch)
    calls = _spy_loops(monkeypatch)
    angles = {"launch.gamma_deg": [60.0, 75.0, 88.0]}
    res = gt.sweep(PAPER, angles, tol=1e-9, workers=2, progress=False)
    again = gt.sweep(PAPER, angles, tol=1e-9, workers=2, progress=False)
    assert calls and set(calls) == {"rows"} and len(started) == 1
    cmd, kw = started[0]
    order = cont.order_for_tol(1e-9)
    assert cmd == ["/bin/sh", "-c", '"$@" &', "sh", sys.executable, "-c", background.STUB,
                   "batch", str(order), _jit.CACHE_DIR]
    root = os.path.dirname(os.path.dirname(os.path.abspath(gt.__file__)))
    assert kw["env"]["PYTHONPATH"].split(os.pathsep)[0] == root
    assert kw["start_new_session"] and kw["env"]["GRAVTURN_QUIET"] == "1"
    assert capsys.readouterr().err.count("compiling the batch loop of sweeps in the "
                                         "background") == 1
    for i, g in enumerate(angles["launch.gamma_deg"]):
        tr = gt.simulate(sw.point_case(PAPER, res.names, [g]), "III", tol=1e-9)
        assert res.x[i] == tr.end.x == again.x[i] and res.u[i] == tr.end.u
    warmup.batch_loop(order)  # (what the compiler leaves: the batch loop in the cache)
    monkeypatch.setattr(warmup, "_batch_cached", lambda: True)
    later = gt.sweep(PAPER, angles, tol=1e-9, workers=1, progress=False)
    assert calls[-1] == "batch" and np.array_equal(later.x, res.x)


def test_no_compiler_where_nothing_would_keep_the_batch_loop_or_one_is_running(
        monkeypatch, capsys):
    """A private temporary cache (the machine's unwritable) or SVML: the rows one at a time
    and no compiler; another process compiling: no second one, and a line saying so."""
    started = _fresh_start(monkeypatch)
    order = cont.order_for_tol(1e-9)
    monkeypatch.setattr(background, "lasting_cache", lambda: False)
    assert warmup.sweep_lanes(order) is False and not started
    monkeypatch.undo()
    started = _fresh_start(monkeypatch)
    monkeypatch.setattr(_jit, "SVML", True)
    assert warmup.sweep_lanes(order) is False and not started
    monkeypatch.setattr(_jit, "SVML", False)
    monkeypatch.setattr(background, "compiling", lambda: True)
    gt.sweep(PAPER, {"launch.gamma_deg": [70.0, 80.0]}, tol=1e-9, workers=1, progress=False)
    assert not started
    err = capsys.readouterr().err
    assert err.count("is being compiled in the background") == 1


def test_background_compilation_can_be_turned_off(monkeypatch):
    for off in ("0", "false", "No", "off"):
        monkeypatch.setenv("GRAVTURN_BACKGROUND_COMPILE", off)
        assert not background.allowed()
    monkeypatch.setattr(warmup, "_batch_cached", lambda: False)
    monkeypatch.setattr(background, "lasting_cache", lambda: True)
    assert warmup.sweep_lanes(cont.order_for_tol(1e-9)) is True  # compiled here, now


def _entry(cache_base, *args):
    env = dict(os.environ, GRAVTURN_CACHE_DIR=str(cache_base))
    env.pop("NUMBA_CACHE_DIR", None)
    return subprocess.run([sys.executable, "-c", background.STUB, *args], env=env,
                          capture_output=True, text=True, timeout=600)


def test_the_compiler_leaves_a_held_lock_another_cache_and_bad_arguments_alone(tmp_path):
    import fcntl
    from gravturn._cachepath import kernel_cache_path, loop_marker
    cache = kernel_cache_path(str(tmp_path))
    os.makedirs(cache)
    with open(os.path.join(cache, background.LOCK_NAME), "a") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)  # another compiler holds it
        p = _entry(tmp_path, "batch", "12", cache)
    assert p.returncode == 0 and "another process compiles" in p.stderr
    assert not os.path.exists(loop_marker(cache, "batch"))
    assert not any(n.endswith(".nbi") for _, _, fs in os.walk(cache) for n in fs)
    other = _entry(tmp_path, "batch", "12", str(tmp_path / "elsewhere"))
    assert other.returncode == 3 and "not compiling: this process's kernel cache is" in \
        other.stderr
    bad = _entry(tmp_path, "batch", "twelve", cache)
    assert bad.returncode == 2 and bad.stderr.strip() == \
        'usage: python -c "$STUB" batch ORDER CACHE (gravturn.series.background)'


def test_a_real_start_leaves_no_child_and_the_compiler_finds_the_loop_cached(monkeypatch):
    """The real start, in a fresh Python with ResourceWarnings as errors: the sweep flies its
    rows and starts the compiler through /bin/sh (no child of the sweep's process is left to
    reap or warn about at exit); the compiler, of the same gravturn and cache, finds the
    batch loop there (compiled here first) and logs that it has nothing to do."""
    monkeypatch.setenv("GRAVTURN_BACKGROUND_COMPILE", "1")
    if not background.allowed():
        pytest.skip("no lasting kernel cache here")
    order = cont.order_for_tol(1e-9)
    warmup.batch_loop(order)
    log = os.path.join(_jit.CACHE_DIR, background.LOG_NAME)
    before = open(log).read() if os.path.exists(log) else ""
    script = ("import gravturn as gt; from gravturn.series import warmup; "
              "warmup._batch_cached = lambda: False; "
              "r = gt.sweep(gt.preset('paper-regular'), {'launch.gamma_deg': [70.0, 80.0]}, "
              "tol=1e-9, progress=False); print(r.counts())")
    env = dict(os.environ, GRAVTURN_CACHE_DIR=os.path.dirname(_jit.CACHE_DIR),
               GRAVTURN_BACKGROUND_COMPILE="1")
    env.pop("NUMBA_CACHE_DIR", None)
    p = subprocess.run([sys.executable, "-X", "dev", "-W", "error::ResourceWarning", "-c",
                        script], env=env, capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr
    assert "burnout" in p.stdout and "ResourceWarning" not in p.stderr, p.stderr
    assert p.stderr.count("compiling the batch loop of sweeps in the background") == 1
    for _ in range(600):  # the compiler's line, within a minute
        now = open(log).read() if os.path.exists(log) else ""
        if "the batch loop is in the cache" in now[len(before):]:
            break
        time.sleep(0.1)
    else:
        pytest.fail(f"the compiler logged nothing new: {now[len(before):]!r}")


@pytest.mark.slow
def test_the_compiler_compiles_the_batch_loop_into_the_cache(tmp_path):
    from gravturn._cachepath import kernel_cache_path, loop_marker
    cache = kernel_cache_path(str(tmp_path))
    p = _entry(tmp_path, "batch", "15", cache)
    assert p.returncode == 0, p.stderr
    assert os.path.exists(loop_marker(cache, "batch")) and "compiled the batch loop" in p.stderr
    again = _entry(tmp_path, "batch", "15", cache)
    assert again.returncode == 0 and "is in the cache" in again.stderr


def _variant(environment=None, **vehicle):
    d = gt.case_to_dict(PAPER)
    if environment:
        d["environment"] = environment
    d["vehicle"].update(vehicle)
    return gt.case_from_dict(d)


@pytest.mark.parametrize("environment", [{"earth": "round"}, {"atmosphere": "us76"},
                                         {"earth": "round", "atmosphere": "us76"}])
def test_a_round_earth_or_the_standard_atmosphere_flies_its_rows_and_equals_simulate(
        monkeypatch, environment):
    """One-stage cases on a round earth fly the lanes with the round earth's 8-lane kernel;
    in the standard atmosphere (whose layers the lanes do not switch: each row's copies
    switch them) the rows loop with the case's own kernel -- not point by point through
    simulate: every number, status and message is simulate's, ground impacts and burn-outs,
    over launch angles and over a vehicle key."""
    calls = _spy_loops(monkeypatch)
    case = _variant(environment)
    res = gt.sweep(case, {"launch.gamma_deg": np.linspace(20.0, 89.5, 12),
                          "vehicle.cd": [0.15, 0.4]}, tol=1e-11, workers=2, chunk_size=9,
                   progress=False)
    assert calls and set(calls) == {"rows" if case.environment.us76 else "batch"}
    assert set(res.counts()) == {"burnout", "ground_impact"}
    for i in range(len(res)):
        tr = gt.simulate(sw.point_case(case, res.names, res.inputs[i]), "III", tol=1e-11)
        e = tr.end
        assert res.status[i] == tr.status.code and res.n_steps[i] == tr.n_steps
        assert (res.t[i], res.x[i], res.z[i], res.u[i], res.w[i], res.mass[i],
                res.error_estimate[i]) == (e.t, e.x, e.z, e.u, e.w, e.mass, tr.error_estimate)
        assert res.messages.get(i, "") == ("" if tr.status is gt.Status.BURNOUT
                                           else tr.message)
    if case.environment.round:
        assert res.orbit and np.isfinite(res.orbit["energy"]).all()


@pytest.mark.parametrize("environment", [None, {"atmosphere": "us76"}])
def test_an_exit_area_flies_its_rows_with_simulates_end_warnings(monkeypatch, environment):
    """An engine with an exit area (the thrust against ambient pressure: the layered air's
    kernels) flies the lanes in the exponential atmosphere and its rows in the standard one,
    and each point's message carries simulate's warning where the thrust acting at its end
    is negative (a launch at 5 km falling to the ground, where the pressure exceeds the
    launch's: a 150 m^2 exit area wins over the thrust there)."""
    calls = _spy_loops(monkeypatch)
    d = gt.case_to_dict(PAPER)
    if environment:
        d["environment"] = environment
    d["vehicle"]["exit_area"] = 150.0 if environment is None else 0.9
    d["launch"]["z0"] = 5000.0
    case = gt.case_from_dict(d)
    res = gt.sweep(case, {"launch.gamma_deg": np.linspace(5.0, 89.0, 10),
                          "launch.speed": [30.0, 60.0]}, tol=1e-10, workers=2, chunk_size=7,
                   progress=False)
    assert calls and set(calls) == {"rows" if environment else "batch"}
    equals_simulate(res, case, "III", 1e-10)
    warned = sum("warning: stage 1: the thrust acting" in m for m in res.messages.values())
    assert (warned > 0) == (environment is None)


def test_the_orbit_of_each_point_is_over_its_own_swept_earth():
    """A sweep over the earth's numbers: each point's orbit (apsides, energy, inertial
    velocity) is over that point's earth, as its own trajectory's end state gives it."""
    case = _variant({"earth": "round"})
    res = gt.sweep(case, {"environment.mu": [3.986004418e14, 3.9e14],
                          "environment.rotation_rate": [0.0, 7.2921159e-5],
                          "environment.radius": [6.371e6, 6.0e6],
                          "launch.gamma_deg": [80.0, 87.0]}, tol=1e-10, workers=1,
                   progress=False)
    assert len(res) == 16 and set(res.counts()) == {"burnout"}
    for i in range(len(res)):
        end = gt.simulate(sw.point_case(case, res.names, res.inputs[i]), "III",
                          tol=1e-10).end
        for q in ("speed_inertial", "gamma_inertial_deg", "apoapsis_alt", "periapsis_alt",
                  "energy"):
            assert res.orbit[q][i] == getattr(end, q), (i, q)


def test_a_group_led_by_a_start_near_rest_still_flies_its_other_points_in_the_loops(
        monkeypatch):
    """The first point of a group starts at 0.5 m/s (simulate warns of it: that point goes
    through simulate); the group's other points, at 50 m/s, still fly the compiled loops,
    and every point equals simulate."""
    calls = _spy_loops(monkeypatch)
    res = gt.sweep(PAPER, {"launch.speed": [0.5, 50.0],
                           "launch.gamma_deg": np.linspace(70.0, 89.0, 9)}, tol=1e-9,
                   workers=1, progress=False)
    assert calls
    for i in range(len(res)):
        tr = gt.simulate(sw.point_case(PAPER, res.names, res.inputs[i]), "III", tol=1e-9)
        assert (res.status[i], res.x[i], res.w[i]) == (tr.status.code, tr.end.x, tr.end.w)
        assert ("nearly rest" in res.messages.get(i, "")) == (res.inputs[i, 0] == 0.5)


def test_groups_of_two_kernels_in_one_chunk_both_fly_the_loops(monkeypatch):
    """A sweep over the exit area, 0 (the paper's kernel) and 0.5 m^2 (the layered air's), in
    one chunk: each kernel's groups fly their own batch in the compiled loops, none point by
    point through simulate, and every point equals its simulate."""
    from gravturn.sweeps import chunk
    general = []
    real = chunk._ChunkRun.general
    monkeypatch.setattr(chunk._ChunkRun, "general",
                        lambda self, i: general.append(i) or real(self, i))
    calls = _spy_loops(monkeypatch)
    res = gt.sweep(PAPER, {"vehicle.exit_area": [0.0, 0.5],
                           "launch.gamma_deg": np.linspace(75.0, 89.0, 9)}, tol=1e-10,
                   workers=1, progress=False)
    assert general == [] and calls.count("batch") == 2
    equals_simulate(res, PAPER, "III", 1e-10)
