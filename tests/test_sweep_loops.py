"""Which loop a sweep flies (gravturn.series.warmup.sweep_lanes): the 8-lane batch loop once it
is in the machine's cache; before, every row alone (gravturn.series.batch.propagate_rows)
while a background process compiles the batch loop.  The two loops give the same numbers to
the bit (against each other, and against simulate), and the background entry point does
nothing where there is nothing to do."""

import os
import subprocess
import sys

import numpy as np
import pytest

import gravturn as gt
from gravturn import _jit
from gravturn import sweeps as sw
from gravturn.series import continuation as cont
from gravturn.series import warmup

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
    batch path (an exit area, a layered air, a round earth or stages are flown point by
    point, by simulate)."""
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


def test_a_first_sweep_flies_rows_and_compiles_the_batch_loop_in_the_background(
        monkeypatch, capsys):
    """With the batch loop not in the cache, the sweep flies one row at a time and starts one
    background process (``python -m gravturn.series.warmup batch ORDER``), once a process,
    and says so on stderr; its numbers are simulate's."""
    started = []

    class Fake:
        def __init__(self, cmd, **kw):
            started.append((cmd, kw))

        def poll(self):
            return 0

    monkeypatch.setenv("GRAVTURN_BACKGROUND_COMPILE", "1")
    monkeypatch.setattr(warmup, "_batch_cached", lambda: False)
    monkeypatch.setattr(warmup.subprocess, "Popen", Fake)
    monkeypatch.setattr(warmup, "_SPAWNED", [])
    if not warmup.background_allowed():
        pytest.skip("no lasting kernel cache here")
    flown = []
    real = cont.propagate_rows
    monkeypatch.setattr(cont, "propagate_rows", lambda *a: flown.append(1) or real(*a))
    angles = {"launch.gamma_deg": [60.0, 75.0, 88.0]}
    res = gt.sweep(PAPER, angles, tol=1e-9, workers=1, progress=False)
    again = gt.sweep(PAPER, angles, tol=1e-9, workers=1, progress=False)
    assert flown and len(started) == 1
    cmd, kw = started[0]
    order = cont.order_for_tol(1e-9)
    assert cmd == [sys.executable, "-m", "gravturn.series.warmup", "batch", str(order)]
    assert kw["start_new_session"] and kw["env"]["GRAVTURN_QUIET"] == "1"
    assert "compiling the batch loop of sweeps in the background" in capsys.readouterr().err
    for i, g in enumerate(angles["launch.gamma_deg"]):
        tr = gt.simulate(sw.point_case(PAPER, res.names, [g]), "III", tol=1e-9)
        assert res.x[i] == tr.end.x == again.x[i] and res.u[i] == tr.end.u


def test_background_compilation_can_be_turned_off(monkeypatch):
    monkeypatch.setenv("GRAVTURN_BACKGROUND_COMPILE", "0")
    assert not warmup.background_allowed()
    monkeypatch.setattr(warmup, "_batch_cached", lambda: False)
    assert warmup.sweep_lanes(cont.order_for_tol(1e-9)) is True  # compiled here, as before


def _entry(cache_base, *args):
    env = dict(os.environ, GRAVTURN_CACHE_DIR=str(cache_base))
    env.pop("NUMBA_CACHE_DIR", None)
    return subprocess.run([sys.executable, "-m", "gravturn.series.warmup", *args], env=env,
                          capture_output=True, text=True, timeout=600)


def test_the_background_entry_point_leaves_a_held_lock_and_bad_arguments_alone(tmp_path):
    import fcntl
    from gravturn._cachepath import kernel_cache_path, loop_marker
    cache = kernel_cache_path(str(tmp_path))
    os.makedirs(cache)
    with open(os.path.join(cache, "batch-loop.lock"), "a") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)  # another compiler holds it
        p = _entry(tmp_path, "batch", "12")
    assert p.returncode == 0 and not os.path.exists(loop_marker(cache, "batch"))
    assert not any(n.endswith(".nbi") for _, _, fs in os.walk(cache) for n in fs)
    bad = _entry(tmp_path, "batch", "twelve")
    assert bad.returncode == 2 and bad.stderr.strip() == \
        "usage: python -m gravturn.series.warmup batch ORDER"


@pytest.mark.slow
def test_the_background_entry_point_compiles_the_batch_loop_into_the_cache(tmp_path):
    from gravturn._cachepath import kernel_cache_path, loop_marker
    p = _entry(tmp_path, "batch", "15")
    assert p.returncode == 0, p.stderr
    assert os.path.exists(loop_marker(kernel_cache_path(str(tmp_path)), "batch"))
    assert _entry(tmp_path, "batch", "15").returncode == 0  # there: nothing to do
