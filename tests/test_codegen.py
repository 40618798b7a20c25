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


@pytest.mark.parametrize("method", ["III", "I", "II"])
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
    B1, B2 = p1.COEF, p2.COEF
    h = np.abs(p1.SEG[:, 1])
    n = np.arange(B1.shape[2])
    terms1 = B1 * h[:, None, None] ** n
    terms2 = B2 * h[:, None, None] ** n
    size = np.maximum(np.abs(B1[:, :, :1]), 1e-3)
    assert np.all(np.abs(terms1 - terms2) <= 1e-11 * size)  # rounding, accumulated over steps
    ts = np.linspace(0.0, loop.t_end, 17)
    assert np.allclose(gen(ts).as_array(), loop(ts).as_array(), rtol=1e-12, atol=1e-9)
    codegen._CACHE.clear()


def test_generated_source_is_plain_python():
    src = codegen.source(3, 6)
    compile(src, "<generated>", "exec")
    assert "def coefficients(s_k, y, prm, C, W):" in src and "def propagate(" in src


@pytest.mark.parametrize("method", ["III", "I"])
def test_sweep_equals_simulate_with_generated_kernels(method, monkeypatch):
    """The sweep's batch loop (the generated propagate inlined into a loop) reproduces simulate
    (the generated propagate called alone) bit for bit, ground impacts included."""
    import importlib
    sw = importlib.import_module("gravturn.sweep")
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
