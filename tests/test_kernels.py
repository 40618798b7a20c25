"""The compiled coefficient kernels and the step loops that call them by address
(gravturn.series.kernels): the lanes against one-at-a-time runs bit for bit, the kernel cache
under threads, the machine-code cache on disk."""

import numpy as np
import pytest

import gravturn as gt
from gravturn import _jit
from gravturn.series import continuation as cont

pytestmark = pytest.mark.skipif(not _jit.JIT_ENABLED, reason="kernels by address need numba")


def _batch_inputs(method, n_rows):
    """Inputs of propagate_batch for ``n_rows`` launch angles over three vehicle groups, with
    the always-on events and nine recorded altitude crossings (a lane keeps 8 recorded
    events: a trajectory that climbs past all nine is run alone, the REDO path)."""
    from gravturn import events as ev
    from gravturn.prepared import prepare
    import gravturn.sweeps as sw
    user = [gt.Event(kind="altitude", value=1000.0 * (q + 1), direction="rising")
            for q in range(9)]
    PRM, JOB, EVT = [], [], []
    for alpha in (2.0, -1.0, 4.0):
        case = sw.point_case(gt.preset("paper-regular"), ["vehicle.alpha_deg"], [alpha])
        run = prepare(case, method, 1e-12, 100000)
        code, prm, job = run.code, run.prm, run.job
        _, _, table = ev.build(tuple(user), series=True)
        PRM.append(prm)
        JOB.append(job)
        EVT.append(cont.linearize_events(table, code, prm))
    rng = np.random.default_rng(7)
    # the three vehicles mixed within lane groups (the lanes take any consecutive rows)
    runs = [(0, 11), (1, 1), (2, 3), (0, 8), (1, 2), (2, 1), (0, n_rows)]
    GROUP = np.concatenate([np.full(k, g) for g, k in runs])[:n_rows].astype(np.int64)
    X0 = np.column_stack([np.zeros(n_rows), np.zeros(n_rows), np.full(n_rows, 50.0),
                          rng.uniform(55.0, 89.0, n_rows)])
    return code, X0, np.asarray(PRM), GROUP, np.asarray(JOB), np.asarray(EVT)


@pytest.mark.parametrize("lane_form", [True, False])
@pytest.mark.parametrize("method", ["III", "I", "II"])
def test_lane_batch_equals_one_at_a_time(method, lane_form):
    """propagate_batch runs consecutive rows LANES at a time in lock step (their coefficients
    by the 8-lane kernel, or lane by lane by the scalar one), whatever vehicle each flies:
    every output bit equals the row run alone (one row: the scalar propagate), the padded last
    group (43 rows: 3 in the last), the whole batch at lane width 1, several vehicles within a
    group and the REDO path (more recorded events than a lane keeps) included."""
    from gravturn.series.variables import to_series
    code, X0, PRM, GROUP, JOB, EVT = _batch_inputs(method, 43)
    order = int(JOB[0, cont.J_ORDER])
    kernel = cont.kernel_address(code, order)
    lane = cont.lane_kernel_address(code, order) if lane_form else 0
    OUT = np.empty((X0.shape[0], cont.B_COLUMNS))
    spec = cont.batch_spec(kernel, lane, code, True)
    cont.propagate_batch(spec, X0, PRM, GROUP, JOB, EVT, OUT)
    st = OUT[:, cont.B_STATUS]
    assert (st == cont.DONE).any() and (st == cont.EVENT).any()  # burn-outs and impacts
    # the lanes themselves: some climb past all nine altitudes and are handed back (REDO)
    YS = np.empty((cont.LANES, 4))
    phys = np.empty(4)
    for j in range(cont.LANES):
        g = np.radians(X0[j, 3])
        phys[:] = X0[j, 0], X0[j, 1], X0[j, 2] * np.cos(g), X0[j, 2] * np.sin(g)
        to_series(code, phys, PRM[0], YS[j])
    R = np.empty((cont.LANES, 9))
    L = cont.LANES
    cont.propagate_lanes(spec, YS, L, np.tile(PRM[0], (L, 1)), np.tile(JOB[0], (L, 1)),
                         np.tile(EVT[0], (L, 1, 1)), R)
    assert (R[:, cont.R_STATUS] == cont.REDO).any() and (R[:, cont.R_STATUS] != cont.REDO).any()
    one = np.empty((1, cont.B_COLUMNS))
    for i in range(X0.shape[0]):
        cont.propagate_batch(spec, X0[i:i + 1], PRM, GROUP[i:i + 1], JOB, EVT, one)
        assert np.array_equal(OUT[i], one[0], equal_nan=True), (i, OUT[i] - one[0])
    alone = np.empty_like(OUT)  # lane width 1: every row through the scalar loop
    cont.propagate_batch(cont.batch_spec(kernel, lane, code, True, 1), X0, PRM, GROUP, JOB,
                         EVT, alone)
    assert np.array_equal(OUT, alone, equal_nan=True)


@pytest.mark.parametrize("method", ["III", "I", "II"])
def test_lanes_of_different_vehicles_equal_one_at_a_time(method):
    """Every row a vehicle of its own (thrust, flow, propellant, drag, scale height: different burn
    times, so that each lane has its own end and parameters): the lanes give every output bit
    of the row run alone, burn-outs and ground impacts among them."""
    from gravturn.prepared import prepare
    rng = np.random.default_rng(11)
    base = gt.preset("paper-regular")
    keys = ["vehicle.thrust", "vehicle.mass_flow", "vehicle.propellant_mass", "vehicle.cd",
            "environment.scale_height", "launch.gamma_deg"]
    PRM, JOB, EVT, X0 = [], [], [], []
    n = 21
    for k in range(n):
        row = [rng.uniform(1.2e7, 1.7e7), rng.uniform(1800.0, 2300.0),
               rng.uniform(2.5e5, 3.0e5), rng.uniform(0.1, 0.3),
               rng.uniform(2.0e4, 3.0e4), rng.uniform(20.0, 89.0) if k % 4 else 3.0]
        import gravturn.sweeps as sw
        case = sw.point_case(base, keys, row)
        run = prepare(case, method, 1e-10, 100000)
        PRM.append(run.prm)
        JOB.append(run.job)
        EVT.append(run.events)
        X0.append([0.0, 0.0, case.launch.speed, row[-1]])
    code, order = run.code, run.order
    PRM, JOB, EVT, X0 = map(np.asarray, (PRM, JOB, EVT, X0))
    assert len(set(JOB[:, cont.J_S1])) == n  # every lane its own end
    spec = cont.batch_spec(cont.kernel_address(code, order), cont.lane_kernel_address(code, order),
                           code, True)
    OUT = np.empty((n, cont.B_COLUMNS))
    cont.propagate_batch(spec, X0, PRM, np.arange(n), JOB, EVT, OUT)
    st = OUT[:, cont.B_STATUS]
    assert (st == cont.DONE).any() and (st == cont.EVENT).any()
    one = np.empty((1, cont.B_COLUMNS))
    for i in range(n):
        cont.propagate_batch(spec, X0[i:i + 1], PRM[i:i + 1], np.zeros(1, np.int64),
                             JOB[i:i + 1], EVT[i:i + 1], one)
        assert np.array_equal(OUT[i], one[0], equal_nan=True), (i, OUT[i] - one[0])


@pytest.mark.parametrize("method", ["III", "I"])
def test_lanes_equal_propagate_with_sampled_events_and_backwards(method):
    """propagate_lanes against propagate lane by lane, every output bit: forward with a
    path-angle event (sampled, not a polynomial, in method I: no step of the lanes is quiet)
    and a terminal apogee, then backward (s_end < s0) from the states reached."""
    from gravturn import events as ev
    from gravturn.prepared import prepare
    from gravturn.series.variables import to_series
    case = gt.preset("paper-regular")
    run = prepare(case, method, 1e-12, 100000)
    code, prm, job, order = run.code, run.prm, run.job, run.order
    kernel, lane = cont.kernel_address(code, order), cont.lane_kernel_address(code, order)
    user = (gt.Event(kind="path_angle", value=60.0), gt.Event(kind="apogee", terminal=True))
    _, _, table = ev.build(user, series=True)
    evt = cont.linearize_events(table, code, prm)
    assert (evt[:, cont.E_POLY] == 0.0).any() == (method == "I")
    YS = np.empty((cont.LANES, 4))
    for j, gamma in enumerate(np.linspace(20.0, 89.0, cont.LANES)):
        g = np.radians(gamma)
        to_series(code, np.array([0.0, 0.0, 50.0 * np.cos(g), 50.0 * np.sin(g)]), prm, YS[j])
    back = job.copy()
    back[cont.J_S0], back[cont.J_S1] = job[cont.J_S1], job[cont.J_S0]
    for jb, first in ((job, True), (back, False)):
        R = np.empty((cont.LANES, 9))
        L = cont.LANES
        cont.propagate_lanes(cont.batch_spec(kernel, lane, code, False), YS, L,
                             np.tile(prm, (L, 1)), np.tile(jb, (L, 1)), np.tile(evt, (L, 1, 1)),
                             R)
        statuses = set()
        for j in range(cont.LANES):
            st, n, BLOCK, s_end, q0, q1, q2, q3, EVR = cont.propagate(kernel, code, YS[j], prm,
                                                                      jb, evt)
            statuses.add(st)
            want = [st, n, s_end, q0, q1, q2, q3, cont.summed_error(BLOCK, n),
                    EVR[-1, 0] if EVR.shape[0] else -1.0]
            assert np.array_equal(R[j], np.array(want, float)), (j, R[j], want)
        assert R[:, cont.R_STEPS].min() > 0
        if first:
            assert cont.EVENT in statuses  # apogee or ground impact ended some lanes
            # the backward run starts from the states where the forward one stopped
            YS = R[:, cont.R_Q0:cont.R_Q0 + 4].copy()
            back[cont.J_S0] = float(np.min(R[:, cont.R_S]))


def test_threads_asking_for_a_new_kernel_get_one_kernel(monkeypatch):
    """The sweep's threads ask for a kernel at the same time on its first use: one compiles
    it, the others wait and get the same address."""
    import time
    from concurrent.futures import ThreadPoolExecutor
    from gravturn.series import kernels
    for store in ("_KERNELS", "_ADDRESS", "compile_seconds"):
        monkeypatch.setattr(kernels, store, {})
    made = []
    engine = kernels._engine

    def counted(*args):
        made.append(args)
        time.sleep(0.05)  # long enough for the other threads to ask meanwhile
        return engine(*args)
    monkeypatch.setattr(kernels, "_engine", counted)
    with ThreadPoolExecutor(4) as pool:
        got = list(pool.map(lambda _: cont.kernel_address(cont.METHOD_III, 7), range(4)))
    assert got[0] and all(a == got[0] for a in got)
    assert len(made) == 1 and made[0][:3] == (cont.METHOD_III, 7, 1)  # compiled once


def test_a_stored_kernel_loads_without_emitting_its_ir(tmp_path, monkeypatch):
    """A stored kernel is found by what its IR is made from (the program, order, name, lanes,
    optimisation, the emitter's source and the machine) and loaded without emitting the IR
    (seconds for the large second-order systems); another order, name or program is another
    file, compiled (the same numbers as without a cache)."""
    from gravturn.engine import llvm
    from gravturn.engine.taylor import decompose
    from gravturn.series.formulations import method_iii, method_iii_round
    prm = __import__("gravturn.dynamics", fromlist=["pack"]).pack(gt.preset("paper-regular"))
    y = [10.0, 20.0, 50.0, 60.0]
    prog = decompose(method_iii())
    want = llvm.compile_program(prog, 9, "k").coefficients(1.0, y, prm)  # (no cache)
    assert not llvm.compile_program(prog, 9, "k", cache_dir=str(tmp_path)).cached

    def no_emit(*a, **k):
        raise AssertionError("the IR was emitted for a stored kernel")
    monkeypatch.setattr(llvm, "emit", no_emit)
    again = llvm.compile_program(prog, 9, "k", cache_dir=str(tmp_path))
    assert again.cached and np.array_equal(again.coefficients(1.0, y, prm), want)
    monkeypatch.undo()
    for other in ((prog, 8, "k"), (prog, 9, "k2"), (decompose(method_iii_round()), 9, "k")):
        assert not llvm.compile_program(*other, cache_dir=str(tmp_path)).cached, other
    assert len(list(tmp_path.iterdir())) == 4


def test_another_emitters_stored_kernel_loads_without_emitting(tmp_path):
    """IR of another emitter given as a callable (the column kernel's, the compact form's) is
    emitted only when its machine code is not stored: a second compilation loads it without
    calling the emitter (the column kernel's IR took 0.45 s to emit in every process)."""
    from gravturn.engine import llvm
    from gravturn.engine.taylor import decompose
    from gravturn.series.formulations import method_iii
    prm = __import__("gravturn.dynamics", fromlist=["pack"]).pack(gt.preset("paper-regular"))
    y = [10.0, 20.0, 50.0, 60.0]
    prog = decompose(method_iii())
    calls = []

    def emitter():
        calls.append(1)
        return llvm.emit(prog, 9, "other")
    first = llvm.compile_program(prog, 9, "other", cache_dir=str(tmp_path), text=emitter)
    want = first.coefficients(1.0, y, prm)
    again = llvm.compile_program(prog, 9, "other", cache_dir=str(tmp_path), text=emitter)
    assert not first.cached and again.cached and calls == [1]
    assert np.array_equal(again.coefficients(1.0, y, prm), want)


def test_machine_code_cache_is_verified(tmp_path):
    """The kernel's machine code is kept on disk behind its sha256: a second compilation loads
    it (same numbers); a damaged or truncated file is not loaded but compiled again and
    rewritten."""
    from gravturn.engine.llvm import compile_program
    from gravturn.engine.taylor import decompose
    from gravturn.series.formulations import method_iii
    prm = __import__("gravturn.dynamics", fromlist=["pack"]).pack(gt.preset("paper-regular"))
    y = [10.0, 20.0, 50.0, 60.0]
    prog = decompose(method_iii())
    first = compile_program(prog, 9, "cached", cache_dir=str(tmp_path))
    assert not first.cached
    [obj] = list(tmp_path.iterdir())
    want = first.coefficients(1.0, y, prm)
    again = compile_program(prog, 9, "cached", cache_dir=str(tmp_path))
    assert again.cached and np.array_equal(again.coefficients(1.0, y, prm), want)
    good = obj.read_bytes()
    for damaged in (good[:len(good) // 2], good[:40] + bytes([good[40] ^ 1]) + good[41:], b""):
        obj.write_bytes(damaged)
        k = compile_program(prog, 9, "cached", cache_dir=str(tmp_path))
        assert not k.cached and np.array_equal(k.coefficients(1.0, y, prm), want)
        assert obj.read_bytes() == good  # rewritten whole


@pytest.mark.parametrize("method", ["III", "I", "II"])
def test_a_full_event_table_mid_step_grows_and_the_step_is_taken_again(method):
    """The step of the step loop records into a table it does not grow (it allocates nothing:
    no reference counting, gravturn._jit.counted_free_kernel); a table full in the middle of a
    step (8 rows, then 16, 32, ...) makes the loop grow it and take the same step again.  40
    altitude crossings 500 m apart, several to a step: every one recorded once, in order, at
    its level, at the times the numeric reference (DOP853, tol 1e-13) finds."""
    case = gt.preset("paper-regular")
    levels = [500.0 * (q + 1) for q in range(40)]
    events = [gt.Event(kind="altitude", value=z, direction="rising") for z in levels]
    tr = gt.simulate(case, events=events, method=method)
    ref = gt.simulate(case, events=events, method="numeric", tol=1e-13)
    assert [e.name for e in tr.events] == [e.name for e in ref.events] == \
        [f"altitude={z:g}" for z in levels]
    per_step = [sum(s.t_start < e.t <= s.t_end for e in tr.events) for s in tr.segments]
    # one of the 9th, 17th and 33rd records (the table full: 8, 16, 32 rows) arrives in a step
    # that already recorded another: the table was full in the middle of that step
    first = np.cumsum(per_step) - np.array(per_step)
    assert any(f < k < f + n for k in (8, 16, 32) for f, n in zip(first, per_step)), per_step
    for e, r, z in zip(tr.events, ref.events, levels):
        assert abs(e.t - r.t) <= 1e-9 * r.t
        assert abs(e.state.z - z) <= 1e-9 * z


@pytest.mark.parametrize("method", ["III", "I", "II"])
def test_a_terminal_event_that_finds_the_table_full(method):
    """A terminal event after exactly 8 recorded ones (the table full when the step that ends
    the flight appends it, stepping.keep_to_stop): the table grows, the step is taken again;
    the records and the stop at their levels, at the numeric reference's times."""
    case = gt.preset("paper-regular")
    levels = [1000.0 * (q + 1) for q in range(8)]
    events = [gt.Event(kind="altitude", value=z, direction="rising") for z in levels]
    events.append(gt.Event(kind="altitude", value=8600.0, terminal=True, name="stop"))
    tr = gt.simulate(case, events=events, method=method)
    ref = gt.simulate(case, events=events, method="numeric", tol=1e-13)
    assert tr.status is gt.Status.EVENT and ref.status is gt.Status.EVENT
    assert [e.name for e in tr.events] == [e.name for e in ref.events] == \
        [f"altitude={z:g}" for z in levels] + ["stop"]
    for e, r, z in zip(tr.events, ref.events, levels + [8600.0]):
        assert abs(e.t - r.t) <= 1e-9 * r.t and abs(e.state.z - z) <= 1e-9 * z
