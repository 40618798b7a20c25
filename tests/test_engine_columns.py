"""The column kernel (gravturn.engine.columns): the state's Taylor coefficients and, for any
number of tangent columns, each column's coefficients along its own initial tangent and
parameter seeds.

Truth, independent of the derivative rules: a column's coefficients are the derivative along
``eps`` of the base system's coefficients at ``(y0 + eps dy0, p + eps dp)``, taken here by a
central difference of the base recurrences evaluated in mpmath at 60 digits with ``eps =
1e-25`` (truncation ~1e-50, far below double rounding).
"""

from __future__ import annotations

import ctypes

import mpmath
import numpy as np
import pytest

import gravturn as gt
from gravturn.engine.columns import Columns, emit_columns, tangent_system, tangent_table
from gravturn.engine.llvm import compile_program
from gravturn.engine.taylor import coefficients, decompose
from gravturn.layout import I_TANGENTS
from gravturn.prepared import prepare
from gravturn.series.formulations import FORMULATIONS
from gravturn.series.job import METHOD_III
from gravturn.series.kernels import arc_code

ORDER = 9


def _case(which):
    """The formulation code, packed parameters (in the standard atmosphere with its layers'
    table) and a state for ``which``."""
    d = gt.case_to_dict(gt.preset("paper-regular"))
    if which != "flat":
        d["environment"] = {"earth": "round", "rotation_rate": 7.2921159e-5}
    if which == "us76":
        d["environment"]["atmosphere"] = "us76"
        d["vehicle"]["exit_area"] = 0.5
    case = gt.case_from_dict(d)
    prm = prepare(case, "III", 1e-9, 1000).prm
    return arc_code(METHOD_III, prm), prm, np.array([1200.0, 3500.0, 150.0, 420.0])


def _column_kernel(code, name, width=4):
    """``(base system, Columns, decomposed tangent system, compiled column kernel)`` of
    formulation ``code`` at :data:`ORDER` (``width`` columns a group)."""
    base = FORMULATIONS[code]()
    cols = Columns(base)
    prog = decompose(tangent_system(base))
    return base, cols, prog, compile_program(
        prog, ORDER, name, text=emit_columns(prog, cols, ORDER, name, width=width))


def _mp_coefficients(prog, y, p_slots, order):
    with mpmath.workdps(60):
        return coefficients(prog, mpmath.mpf(0.7), [mpmath.mpf(v) for v in y],
                            [mpmath.mpf(v) for v in p_slots], order, mp=mpmath)


@pytest.mark.parametrize("which, ncol", [("flat", 5), ("round", 6), ("us76", 3)])
def test_columns_are_the_directional_derivatives_of_the_base_coefficients(which, ncol):
    # (5: a group of four lanes and one column alone; 6: two groups, the second padded; 3: a
    # padded group)
    code, prm, y = _case(which)
    base, cols, prog, k = _column_kernel(code, f"cols_{which}")
    rng = np.random.default_rng(7)
    slots = base.slots or tuple(range(len(base.params)))
    pvals = np.array([prm[s] for s in slots])
    seeds = rng.normal(size=(ncol, cols.nparams)) * np.where(pvals != 0.0, np.abs(pvals), 1.0)
    dy0 = rng.normal(size=(ncol, 4)) * np.array([10.0, 10.0, 1.0, 1.0])
    table = tangent_table(seeds)
    P = np.concatenate((prm, table))
    P[I_TANGENTS] = prm.shape[0]
    Y = np.concatenate((y, dy0.ravel()))
    C = np.zeros((4 * (1 + ncol), ORDER + 1))
    _call(k, Y, P, C)
    plain = decompose(base)
    exact0 = _mp_coefficients(plain, y, pvals, ORDER)[:4]
    exact0 = np.array(exact0, dtype=float)
    # (each row to rounding of its largest coefficient: the higher ones are sums that cancel)
    assert np.all(np.abs(C[:4] - exact0) <= 1e-13 * np.max(np.abs(exact0), axis=1,
                                                           keepdims=True)), which
    eps = mpmath.mpf("1e-25")
    for j in range(ncol):
        with mpmath.workdps(60):
            up = _mp_coefficients(plain, [mpmath.mpf(a) + eps * mpmath.mpf(b)
                                          for a, b in zip(y, dy0[j])],
                                  [mpmath.mpf(a) + eps * mpmath.mpf(b)
                                   for a, b in zip(pvals, seeds[j])], ORDER)[:4]
            dn = _mp_coefficients(plain, [mpmath.mpf(a) - eps * mpmath.mpf(b)
                                          for a, b in zip(y, dy0[j])],
                                  [mpmath.mpf(a) - eps * mpmath.mpf(b)
                                   for a, b in zip(pvals, seeds[j])], ORDER)[:4]
            truth = np.array((up - dn) / (2 * eps), dtype=float)
        got = C[4 * (1 + j):4 * (2 + j)]
        scale = np.max(np.abs(truth), axis=1, keepdims=True)
        assert np.all(np.abs(got - truth) <= 1e-11 * scale), (which, j)


def test_no_column_is_the_plain_kernel():
    code, prm, y = _case("flat")
    base = FORMULATIONS[code]()
    prog = decompose(tangent_system(base))
    k = compile_program(prog, ORDER, "cols0", text=emit_columns(prog, Columns(base), ORDER,
                                                                 "cols0"))
    plain = compile_program(decompose(base), ORDER, "plain0")
    P = np.concatenate((prm, [0.0]))
    P[I_TANGENTS] = prm.shape[0]
    a = k.coefficients(0.7, np.concatenate((y, np.zeros(4))), P)[:4]
    b = plain.coefficients(0.7, y, prm)
    np.testing.assert_array_equal(a, b)  # the same recurrences, operation by operation


def test_parameters_without_a_tangent_table_give_no_column():
    # (the packed parameters' I_TANGENTS slot is 0: prm[0], the thrust, is no column count)
    code, prm, y = _case("flat")
    assert prm[I_TANGENTS] == 0.0
    base = FORMULATIONS[code]()
    prog = decompose(tangent_system(base))
    k = compile_program(prog, ORDER, "cols_none", text=emit_columns(prog, Columns(base), ORDER,
                                                                     "cols_none"))
    C = np.full((8, ORDER + 1), 7.0)  # room for one column: it must stay untouched
    W = np.zeros((8, ORDER + 1))
    ptr = ctypes.POINTER(ctypes.c_double)
    Y = np.concatenate((y, np.zeros(4)))
    k.cfunc(0.7, Y.ctypes.data_as(ptr), ORDER, prm.ctypes.data_as(ptr), C.ctypes.data_as(ptr),
            ORDER + 1, W.ctypes.data_as(ptr), ORDER + 1)
    assert np.all(C[4:] == 7.0)
    np.testing.assert_array_equal(C[:4], compile_program(decompose(base), ORDER, "plain_n")
                                  .coefficients(0.7, y, prm))


def _call(k, Y, P, C):
    """The column kernel ``k`` at ``t = 0.7`` from the state ``Y`` with parameters ``P``
    into ``C`` (through ctypes)."""
    W = np.zeros((8, ORDER + 1))
    ptr = ctypes.POINTER(ctypes.c_double)
    k.cfunc(0.7, Y.ctypes.data_as(ptr), ORDER, P.ctypes.data_as(ptr), C.ctypes.data_as(ptr),
            ORDER + 1, W.ctypes.data_as(ptr), ORDER + 1)


@pytest.mark.parametrize("which", ["flat", "round"])
def test_a_column_in_a_group_of_lanes_is_the_column_alone(which):
    """The columns computed four at a time (a vector's lanes, the last group padded) and
    one at a time: the same operations in the same order, so the same bits, whatever the
    count; the rows past the last column are not written."""
    code, prm, y = _case(which)
    _, cols, _, grouped = _column_kernel(code, f"grp_{which}")
    alone = _column_kernel(code, f"one_{which}", width=1)[3]
    rng = np.random.default_rng(11)
    for ncol in range(11):
        seeds = rng.normal(size=(ncol, cols.nparams))
        P = np.concatenate((prm, tangent_table(seeds)))
        P[I_TANGENTS] = prm.shape[0]
        Y = np.concatenate((y, rng.normal(size=4 * ncol)))
        out = []
        for k in (grouped, alone):
            C = np.full((4 * (1 + ncol) + 3, ORDER + 1), 7.0)
            _call(k, Y, P, C)
            assert np.all(C[4 * (1 + ncol):] == 7.0), (which, ncol)
            assert np.all(np.isfinite(C)), (which, ncol)
            out.append(C)
        np.testing.assert_array_equal(out[0], out[1], err_msg=f"{which}, {ncol} columns")
