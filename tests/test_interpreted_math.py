"""The interpreted kernels' math functions (gravturn._jit.kmath with GRAVTURN_NO_JIT) against
numba's compiled ones under the numpy error model: the same value, to the bit, for ordinary
arguments and for those where Python's math module raises (a logarithm of 0 or of a negative
number, an overflowing exponential, a cosine of inf...), so that an interpreted flight reaches
the same non-finite values and statuses as a compiled one."""

import math

import numpy as np
import pytest

from gravturn import _jit

ARGS = [0.0, -0.0, 1e-300, 0.5, 1.0, -1.0, -1.5, 2.0, 700.0, 710.0, 1e308, -1e308,
        math.inf, -math.inf, math.nan, 3.7, -0.25]
NAMES = ("log", "log1p", "sqrt", "exp", "acos", "cos", "sin")


@pytest.mark.skipif(not _jit.JIT_ENABLED, reason="the reference is numba's compiled math")
@pytest.mark.parametrize("name", NAMES)
def test_interpreted_math_equals_numbas(name):
    import numba
    src = f"def f(x):\n    return math.{name}(x)\n"
    ns = {"math": math}
    exec(src, ns)
    compiled = numba.njit(error_model="numpy")(ns["f"])
    ieee = getattr(_jit._ieee_math(), name)
    for x in ARGS:
        want, got = compiled(x), ieee(x)
        assert (math.isnan(want) and math.isnan(got)) or want == got, (name, x, want, got)
        assert math.copysign(1.0, want) == math.copysign(1.0, got) or math.isnan(want)


def test_interpreted_math_keeps_the_rest_of_math():
    ieee = _jit._ieee_math()
    assert ieee.pi == math.pi and ieee.isfinite is math.isfinite and ieee.inf == math.inf
    assert all(getattr(ieee, n) is not getattr(math, n) for n in NAMES)
    assert np.isnan(ieee.log(-1.0)) and ieee.log(0.0) == -math.inf and ieee.exp(1e4) == math.inf
