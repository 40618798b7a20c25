"""Series arithmetic against numpy polynomial products and mpmath Taylor expansions."""

import mpmath
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from gravturn.series import arithmetic as ar

coef = st.floats(min_value=-3.0, max_value=3.0, allow_nan=False, allow_infinity=False)
series = st.lists(coef, min_size=2, max_size=12)
positive_lead = st.floats(min_value=0.2, max_value=4.0)


def _fill(fn, n, *args):
    out = np.zeros(n)
    for k in range(n):
        out[k] = fn(*args, out, k) if fn in (ar.recip, ar.sqrt, ar.exp) else fn(*args, k)
    return out


def _mp_taylor(f, n):
    mpmath.mp.dps = 40
    return np.array([float(c) for c in mpmath.taylor(f, 0, n - 1)])


@settings(max_examples=60, deadline=None, derandomize=True)
@given(series, series)
def test_mul_and_square(a, b):
    n = min(len(a), len(b))
    a, b = np.array(a[:n]), np.array(b[:n])
    want = np.convolve(a, b)[:n]
    got = np.array([ar.mul(a, b, k) for k in range(n)])
    assert np.allclose(got, want, rtol=1e-12, atol=1e-12)
    sq = np.array([ar.square(a, k) for k in range(n)])
    assert np.allclose(sq, np.convolve(a, a)[:n], rtol=1e-12, atol=1e-12)


@settings(max_examples=60, deadline=None, derandomize=True)
@given(positive_lead, series)
def test_recip_sqrt_power_exp(a0, rest):
    a = np.array([a0] + rest)
    n = len(a)

    def poly(x):
        return sum(mpmath.mpf(float(c)) * x ** k for k, c in enumerate(a))

    r = np.zeros(n)
    s = np.zeros(n)
    p = np.zeros(n)
    e = np.zeros(n)
    for k in range(n):
        r[k] = ar.recip(a, r, k)
        s[k] = ar.sqrt(a, s, k)
        p[k] = ar.power(a, p, k, -0.5)
        e[k] = ar.exp(a, e, k)
    scale = lambda v: np.maximum(1.0, np.abs(v))  # noqa: E731
    for got, f in ((r, lambda x: 1 / poly(x)), (s, lambda x: mpmath.sqrt(poly(x))),
                   (p, lambda x: poly(x) ** mpmath.mpf(-0.5)), (e, lambda x: mpmath.exp(poly(x)))):
        want = _mp_taylor(f, n)
        assert np.all(np.abs(got - want) <= 1e-9 * scale(want)), (got, want)


def test_div():
    num = np.array([1.0, 2.0, -1.0, 0.5, 3.0])
    den = np.array([2.0, -1.0, 0.25, 0.0, 1.0])
    q = np.zeros(5)
    for k in range(5):
        q[k] = ar.div(num, den, q, k)
    assert np.allclose(np.convolve(q, den)[:5], num, rtol=1e-14, atol=1e-14)


def test_horner():
    c = np.array([1.0, -2.0, 0.5, 3.0])
    for h in (-1.3, 0.0, 0.7, 2.0):
        assert ar.horner(c, 3, h) == pytest.approx(np.polynomial.polynomial.polyval(h, c), rel=1e-14)
        d = np.polynomial.polynomial.polyder(c)
        assert ar.horner_d(c, 3, h) == pytest.approx(np.polynomial.polynomial.polyval(h, d), rel=1e-14)
