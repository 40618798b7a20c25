"""Arithmetic of truncated power series, one coefficient at a time.

These are the building blocks of automatic differentiation of power series (the recurrences the
paper does by hand in eqs (7)-(10), (19)-(22) and (35)-(37)).  A series is a float array ``a`` of
normalised coefficients, ``a(s) = sum_n a[n] s^n``.  Each function returns coefficient ``n`` of the
result from the coefficients ``0..n`` of its arguments and ``0..n-1`` of the result itself, so a
method's kernel can advance all its series together, order by order (the usual Taylor-AD scheme).

All functions are compiled kernels (see :mod:`gravturn._jit`); they take and return plain floats.
"""

from __future__ import annotations


from .._jit import inline_kernel as kernel
from .._jit import kmath as math

__all__ = ["mul", "square", "div", "recip", "sqrt", "power", "exp", "horner", "horner_d"]


@kernel
def mul(a, b, n):
    """Coefficient ``n`` of the Cauchy product ``a * b``."""
    acc = 0.0
    for j in range(n + 1):
        acc += a[j] * b[n - j]
    return acc


@kernel
def square(a, n):
    """Coefficient ``n`` of ``a * a`` (symmetric Cauchy product, half the work)."""
    acc = 0.0
    half = (n + 1) // 2
    for j in range(half):
        acc += a[j] * a[n - j]
    acc *= 2.0
    if n % 2 == 0:
        acc += a[n // 2] * a[n // 2]
    return acc


@kernel
def div(num, den, q, n):
    """Coefficient ``n`` of ``q = num / den`` given ``q[0..n-1]``."""
    acc = num[n]
    for j in range(1, n + 1):
        acc -= den[j] * q[n - j]
    return acc / den[0]


@kernel
def recip(a, r, n):
    """Coefficient ``n`` of ``r = 1 / a`` given ``r[0..n-1]``."""
    if n == 0:
        return 1.0 / a[0]
    acc = 0.0
    for j in range(1, n + 1):
        acc += a[j] * r[n - j]
    return -acc * r[0]


@kernel
def sqrt(a, s, n):
    """Coefficient ``n`` of ``s = sqrt(a)`` given ``s[0..n-1]`` (requires a[0] > 0)."""
    if n == 0:
        return math.sqrt(a[0])
    acc = a[n]
    for j in range(1, n):
        acc -= s[j] * s[n - j]
    return acc / (2.0 * s[0])


@kernel
def power(a, y, n, alpha):
    """Coefficient ``n`` of ``y = a**alpha`` given ``y[0..n-1]`` (requires a[0] > 0).

    From ``a y' = alpha a' y``: ``n a0 y_n = sum_{k=1}^{n} ((alpha + 1) k - n) a_k y_{n-k}``.
    """
    if n == 0:
        return a[0] ** alpha
    acc = 0.0
    for k in range(1, n + 1):
        acc += ((alpha + 1.0) * k - n) * a[k] * y[n - k]
    return acc / (n * a[0])


@kernel
def exp(a, e, n):
    """Coefficient ``n`` of ``e = exp(a)`` given ``e[0..n-1]``.

    From ``e' = a' e``: ``n e_n = sum_{k=1}^{n} k a_k e_{n-k}``.
    """
    if n == 0:
        return math.exp(a[0])
    acc = 0.0
    for k in range(1, n + 1):
        acc += k * a[k] * e[n - k]
    return acc / n


@kernel
def horner(c, order, h):
    """Value at ``h`` of the polynomial ``sum_{n=0}^{order} c[n] h^n``."""
    acc = c[order]
    for n in range(order - 1, -1, -1):
        acc = acc * h + c[n]
    return acc


@kernel
def horner_d(c, order, h):
    """Derivative at ``h`` of ``sum_{n=0}^{order} c[n] h^n``."""
    if order == 0:
        return 0.0
    acc = order * c[order]
    for n in range(order - 1, 0, -1):
        acc = acc * h + n * c[n]
    return acc
