"""The generated, order-specialised kernels agree with the loop kernels."""

import numpy as np
import pytest

import gravturn as gt
from gravturn import _jit
from gravturn.series import codegen

import truth
from vehicles import REGULAR

pytestmark = pytest.mark.skipif(not _jit.JIT_ENABLED, reason="code generation needs numba")


@pytest.fixture
def generated(monkeypatch):
    monkeypatch.setattr(codegen, "ENABLED", True)
    yield
    codegen._CACHE.clear()


def _run(case, method, tol):
    return gt.simulate(case, method, tol=tol)


def _generated_batch_cases(methods):
    """(method, use_generated) of the lane and batch tests: the loop kernels of every method;
    the generated batch and lane loops of method III in the default set, of the others in the
    slow set.  Each generated module costs some 13 s of compilation on a fresh machine; its
    batch and lane loops are copies of the loop kernels' source for every method, the
    method's own part (its unrolled recurrence and the SIMD form of it) is checked for every
    method by test_generated_equals_loop_kernels and
    test_simd_parser_reads_the_statements_as_python_does."""
    return [pytest.param(m, g, id=f"{m}-{g}",
                         marks=[pytest.mark.slow] if g and m != "III" else [])
            for m in methods for g in (False, True)]


# Compiled, each generated module costs some 10 s on a fresh machine; its step loop is a copy of
# the loop kernel's source for every method: the default set compiles method III's, and checks
# the recurrence of every method, uncompiled, in test_generated_recurrence_equals_the_loop_one.
@pytest.mark.parametrize("method", ["III", pytest.param("I", marks=pytest.mark.slow),
                                    pytest.param("II", marks=pytest.mark.slow)])
def test_generated_equals_loop_kernels(method, monkeypatch):
    case_loop = gt.case_from_dict(REGULAR["lift_negative_alpha"])
    loop = _run(case_loop, method, 1e-12)
    monkeypatch.setattr(codegen, "ENABLED", True)
    case_gen = gt.case_from_dict(REGULAR["lift_negative_alpha"])
    gen = _run(case_gen, method, 1e-12)
    assert codegen._CACHE, "the generated kernel was not used"
    assert gen.n_steps == loop.n_steps
    assert truth.rel_err(gen.burnout.as_array(), loop.burnout.as_array()) <= 1e-12
    # the coefficients agree to rounding where they matter: each term c_n h^n of each step
    # (an accidentally small coefficient is judged against the size of the state)
    p1, p2 = loop.pieces[0], gen.pieces[0]
    assert _terms_agree(p1.COEF, p2.COEF, np.abs(p1.SEG[:, 1]))
    ts = np.linspace(0.0, loop.t_end, 17)
    assert np.allclose(gen(ts).as_array(), loop(ts).as_array(), rtol=1e-12, atol=1e-9)
    codegen._CACHE.clear()


def _terms_agree(B1, B2, h):
    """Each term c_n h^n of each step of the coefficient blocks ``B1`` and ``B2`` agrees to
    rounding (an accidentally small coefficient is judged against the size of the state)."""
    n = np.arange(B1.shape[2])
    terms1 = B1 * h[:, None, None] ** n
    terms2 = B2 * h[:, None, None] ** n
    size = np.maximum(np.abs(B1[:, :, :1]), 1e-3)
    return np.all(np.abs(terms1 - terms2) <= 1e-11 * size)  # rounding, accumulated over steps


def _uncompiled_module(method, order, tmp_path):
    """The generated module of ``method`` and ``order`` imported from ``tmp_path`` and never
    compiled: its kernels run as Python (numba's ``py_func``), to the bit what they compute
    compiled (strict IEEE arithmetic, no fast math)."""
    import importlib.util
    path = tmp_path / f"uncompiled_m{method}_p{order}.py"
    path.write_text(codegen.source(method, order))
    spec = importlib.util.spec_from_file_location(path.stem, path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.mark.parametrize("method", ["III", "I", "II"])
def test_generated_recurrence_equals_the_loop_one(method, tmp_path):
    """The generated, unrolled recurrence, run uncompiled from the state at the start of every
    step of a flight of the loop kernels, gives that step's coefficients (the terms to the
    rounding test_generated_equals_loop_kernels allows)."""
    from gravturn.series.recurrence import NWORK
    loop = _run(gt.case_from_dict(REGULAR["lift_negative_alpha"]), method, 1e-12)
    p = loop.pieces[0]
    coefficients = _uncompiled_module(p.code, p.order, tmp_path).coefficients.py_func
    B1, B2 = p.COEF, np.zeros_like(p.COEF)
    W = np.zeros((NWORK, p.order + 1))
    for k in range(B1.shape[0]):
        coefficients(p.SEG[k, 0], B1[k, :, 0].copy(), p.prm, B2[k], W)
    assert B1.shape[0] > 10 and np.array_equal(B2[:, :, 0], B1[:, :, 0])
    assert _terms_agree(B1, B2, np.abs(p.SEG[:, 1]))


def test_generated_source_is_plain_python():
    src = codegen.source(3, 6)
    compile(src, "<generated>", "exec")
    assert "def coefficients(s_k, y, prm, C, W):" in src and "def propagate(" in src


@pytest.mark.parametrize("method", ["III", pytest.param("I", marks=pytest.mark.slow)])
def test_sweep_equals_simulate_with_generated_kernels(method, monkeypatch):
    """The sweep's batch loop (the generated propagate inlined into a loop) reproduces simulate
    (the generated propagate called alone) bit for bit, ground impacts included."""
    import gravturn.sweeps as sw
    monkeypatch.setattr(codegen, "ENABLED", True)
    case = gt.preset("paper-regular")
    res = gt.sweep(case, {"launch.gamma_deg": np.linspace(66, 89, 9)}, method=method, tol=1e-12,
                   progress=False, workers=2, chunk_size=4)
    assert codegen._BATCH, "the generated batch loop was not used"
    assert "ground_impact" in res.counts() and "burnout" in res.counts()
    for i in range(len(res)):
        tr = gt.simulate(sw.point_case(case, res.names, res.inputs[i]), method, tol=1e-12)
        e = tr.end
        assert (res.t[i], res.x[i], res.z[i], res.u[i], res.w[i], res.mass[i]) == \
            (e.t, e.x, e.z, e.u, e.w, e.mass)
        assert res.n_steps[i] == tr.n_steps and res.error_estimate[i] == tr.error_estimate
    codegen._CACHE.clear()
    codegen._BATCH.clear()


def _batch_inputs(method, n_rows):
    """Inputs of propagate_batch for ``n_rows`` launch angles over three vehicle groups, with
    the always-on events and nine recorded altitude crossings (a lane keeps 8 recorded
    events: a trajectory that climbs past all nine is run alone, the REDO path)."""
    from gravturn import events as ev
    from gravturn.series import continuation as cont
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
    # runs of one group: 11 rows (a full lane group and a padded one), 1 row (run alone), ...
    runs = [(0, 11), (1, 1), (2, 3), (0, 8), (1, 2), (2, 1), (0, n_rows)]
    GROUP = np.concatenate([np.full(k, g) for g, k in runs])[:n_rows].astype(np.int64)
    X0 = np.column_stack([np.zeros(n_rows), np.zeros(n_rows), np.full(n_rows, 50.0),
                          rng.uniform(55.0, 89.0, n_rows)])
    return code, X0, np.asarray(PRM), GROUP, np.asarray(JOB), np.asarray(EVT)


@pytest.mark.parametrize("method,use_generated", _generated_batch_cases(["III", "I", "II"]))
def test_lane_batch_equals_one_at_a_time(method, use_generated, monkeypatch):
    """propagate_batch runs a group's consecutive rows LANES at a time in lock step (the
    generated kernels compute their coefficients as SIMD vectors): every output bit equals
    the row run alone (one row: the scalar propagate), padding, single rows, several groups
    and the REDO path (more recorded events than a lane keeps) included."""
    from gravturn.series import continuation as cont
    from gravturn.series.variables import to_series
    monkeypatch.setattr(codegen, "ENABLED", use_generated)
    code, X0, PRM, GROUP, JOB, EVT = _batch_inputs(method, 40)
    order = int(JOB[0, cont.J_ORDER])
    run = codegen.generated_batch(code, order) if use_generated else cont.propagate_batch
    assert run is not None
    OUT = np.empty((X0.shape[0], cont.B_COLUMNS))
    run(code, X0, True, PRM, GROUP, JOB, EVT, OUT)
    st = OUT[:, cont.B_STATUS]
    assert (st == cont.DONE).any() and (st == cont.EVENT).any()  # burn-outs and impacts
    # the lanes themselves: some climb past all nine altitudes and are handed back (REDO)
    lanes = codegen._LANES[(code, order)] if use_generated else cont.propagate_lanes
    YS = np.empty((cont.LANES, 4))
    phys = np.empty(4)
    for j in range(cont.LANES):
        g = np.radians(X0[j, 3])
        phys[:] = X0[j, 0], X0[j, 1], X0[j, 2] * np.cos(g), X0[j, 2] * np.sin(g)
        to_series(code, phys, PRM[0], YS[j])
    R = np.empty((cont.LANES, 9))
    lanes(code, YS, cont.LANES, PRM[0], JOB[0], EVT[0], R)
    assert (R[:, cont.R_STATUS] == cont.REDO).any() and (R[:, cont.R_STATUS] != cont.REDO).any()
    one = np.empty((1, cont.B_COLUMNS))
    for i in range(X0.shape[0]):
        run(code, X0[i:i + 1], True, PRM, GROUP[i:i + 1], JOB, EVT, one)
        assert np.array_equal(OUT[i], one[0], equal_nan=True), (i, OUT[i] - one[0])
    codegen._CACHE.clear()
    codegen._BATCH.clear()


def _eval_tree(node, env):
    import math
    from gravturn import dynamics
    kind = node[0]
    if kind == "bin":
        a, b = _eval_tree(node[2], env), _eval_tree(node[3], env)
        return {"+": a + b, "-": a - b, "*": a * b, "/": a / b}[node[1]]
    if kind == "neg":
        return -_eval_tree(node[1], env)
    if kind == "num":
        return node[1]
    if kind == "name":
        return env[node[1]]
    if kind == "sub":
        i = getattr(dynamics, node[2][0]) if node[1] == "prm" else int(node[2][0])
        return env[node[1]][i]
    assert kind == "call"
    return getattr(math, node[1].split(".")[1])(_eval_tree(node[2], env))


@pytest.mark.parametrize("method", [1, 2, 3])
def test_simd_parser_reads_the_statements_as_python_does(method):
    """The SIMD kernel's expression trees (series/simd.py has its own parser) give, operation
    by operation, the value Python's own evaluation of each generated statement gives."""
    import math
    from gravturn import dynamics
    from gravturn.series import simd
    rng = np.random.default_rng(method)
    body = codegen.body(method, 12)
    consts = {k: getattr(dynamics, k) for k in dir(dynamics) if k.startswith("I_")}
    env = {"prm": rng.uniform(0.5, 2.0, dynamics.N_PARAMS), "y": rng.uniform(0.5, 2.0, 4),
           "s_k": 0.3}
    py_env = dict(env)
    n_let = n_finite = 0
    for (kind, target, tree), line in zip(simd._parse(body), body):
        if kind != "let":
            continue
        name, expr = line.strip().split(" = ", 1)
        assert name == target
        with np.errstate(all="ignore"):
            mine = _eval_tree(tree, env)
            theirs = eval(expr, {"math": math, **consts}, py_env)
        env[name], py_env[name] = mine, theirs
        assert mine == theirs or (math.isnan(mine) and math.isnan(theirs)), line
        n_let += 1
        n_finite += math.isfinite(mine)
    assert n_let > 100 and n_finite == n_let


def test_threads_asking_for_a_new_kernel_get_one_whole_kernel(monkeypatch, tmp_path):
    """The sweep's threads ask for a kernel at the same time on its first use: one of them
    writes, imports and compiles it, the others wait and get the same one.  (Before the lock,
    two threads wrote the module file through the same temporary name and one imported a
    truncated copy: "module has no attribute 'propagate'".)  Here the kernel is not compiled
    (10 s on every run: its cache is new): the race was in writing and importing the module;
    the slow twin below compiles it too."""
    monkeypatch.setattr(codegen, "_warm_up", lambda fn, method, order: None)
    _threads_ask_for_a_new_kernel(monkeypatch, tmp_path)


@pytest.mark.slow  # test_threads_asking_for_a_new_kernel_get_one_whole_kernel without compiling
def test_threads_asking_for_a_new_kernel_get_one_whole_compiled_kernel(monkeypatch, tmp_path):
    _threads_ask_for_a_new_kernel(monkeypatch, tmp_path)


def _threads_ask_for_a_new_kernel(monkeypatch, tmp_path):
    from concurrent.futures import ThreadPoolExecutor
    monkeypatch.setattr(codegen, "ENABLED", True)
    import numba.core.config
    # a new kernel file, compiled into a cache that goes away with the test
    monkeypatch.setattr(_jit, "CACHE_DIR", str(tmp_path))
    monkeypatch.setattr(numba.core.config, "CACHE_DIR", str(tmp_path / "numba"))
    for store in ("_CACHE", "_BATCH", "_LANES"):
        monkeypatch.setattr(codegen, store, {})
    with ThreadPoolExecutor(4) as pool:
        got = list(pool.map(lambda _: codegen.generated_propagate(3, 5), range(4)))
    assert got[0] is not None and all(fn is got[0] for fn in got)
    assert [p.name for p in tmp_path.iterdir() if p.suffix == ".py"] == \
        ["gravturn_generated_m3_p5.py"]
    assert not [p for p in tmp_path.iterdir() if p.name.endswith(".tmp")]


@pytest.mark.parametrize("method,use_generated", _generated_batch_cases(["III", "I"]))
def test_lanes_equal_propagate_with_sampled_events_and_backwards(method, use_generated,
                                                                 monkeypatch):
    """propagate_lanes against propagate lane by lane, every output bit: forward with a
    path-angle event (sampled, not a polynomial, in method I: no step of the lanes is quiet)
    and a terminal apogee, then backward (s_end < s0) from the states reached."""
    from gravturn import events as ev
    from gravturn.series import continuation as cont
    from gravturn.series.variables import to_series
    monkeypatch.setattr(codegen, "ENABLED", use_generated)
    from gravturn.prepared import prepare
    case = gt.preset("paper-regular")
    run = prepare(case, method, 1e-12, 100000)
    code, prm, job, order = run.code, run.prm, run.job, run.order
    if use_generated:
        assert codegen.generated_batch(code, order) is not None
        lanes = codegen._LANES[(code, order)]
        prop = codegen.generated_propagate(code, order)
    else:
        lanes, prop = cont.propagate_lanes, cont.propagate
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
        lanes(code, YS, cont.LANES, prm, jb, evt, R)
        statuses = set()
        for j in range(cont.LANES):
            st, n, BLOCK, s_end, q0, q1, q2, q3, EVR = prop(code, YS[j], prm, jb, evt)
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
    codegen._CACHE.clear()
    codegen._BATCH.clear()
