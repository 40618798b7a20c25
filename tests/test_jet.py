"""The first-order jets of series/jet.py: comparisons by value, and the recurrence from rest
run over jets gives the compiled kernel's coefficients and their derivatives."""

import math

import numpy as np
import pytest

import gravturn as gt
from gravturn.dynamics import I_C, I_KA, pack, with_gamma_star
from gravturn.series import liftoff
from gravturn.series.jet import Jet, generic

GAMMA_STAR_DEG = 85.91727854491666  # the paper's vehicle (tests/test_liftoff.py)


def test_comparisons_are_by_value_as_the_kernel_compares_floats():
    a = Jet(2.0, np.array([1.0, -3.0]))
    assert a == 2.0 and 2.0 == a and a == Jet(2.0, np.zeros(2))
    assert not (a != 2.0) and a != 3.0 and 3.0 != a and a != Jet(2.5, np.zeros(2))
    assert a < 3.0 and not a < 2.0 and a <= 2.0 and not a <= 1.0
    assert a > 1.0 and a >= 2.0 and 1.0 < a and 2.0 <= a
    assert Jet(math.nan, np.zeros(1)) != math.nan and not Jet(math.nan, np.zeros(1)) == 0.0
    with pytest.raises(TypeError):
        hash(a)


def test_a_branch_on_equality_is_the_kernels_branch():
    def f(x):  # a kernel-like branch: the first x == 0.0 of a recurrence
        return 1.0 if x == 0.0 else 2.0 * x
    assert f(Jet(0.0, np.ones(1))) == 1.0
    y = f(Jet(3.0, np.ones(1)))
    assert y.v == 6.0 and y.d[0] == 2.0


def _prm():
    return with_gamma_star(pack(gt.preset("paper")), math.radians(GAMMA_STAR_DEG))


def test_the_recurrence_from_rest_over_jets_gives_the_compiled_kernels_numbers():
    prm, order = _prm(), 12
    dprm = {I_C: np.array([1.0, 0.0]), I_KA: np.array([0.0, 1.0])}
    C, dC = liftoff.rest_jet(prm, dprm, np.zeros(4), np.zeros((4, 2)), order)
    compiled = liftoff.rest_series(prm, 0.0, 0.0, order)
    np.testing.assert_allclose(C, compiled, rtol=1e-13, atol=1e-300)
    for j, slot in enumerate((I_C, I_KA)):
        h = 1e-6 * abs(prm[slot])
        up, dn = prm.copy(), prm.copy()
        up[slot] += h
        dn[slot] -= h
        fd = (liftoff.rest_series(up, 0.0, 0.0, order)
              - liftoff.rest_series(dn, 0.0, 0.0, order)) / (2 * h)
        np.testing.assert_allclose(dC[:, :, j], fd, rtol=1e-6, atol=1e-9 * np.abs(fd).max())


def test_generic_rebuilds_a_kernel_once():
    assert generic(liftoff.rest_coefficients) is generic(liftoff.rest_coefficients)
