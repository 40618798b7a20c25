"""Builders of expressions that keep generated systems small: zeros, ones and constants
folded, and factors that depend on parameters only (computed once per kernel call) gathered in
front of a product, out of its series factors.

``mul(s * X, Y)`` is ``s * (X * Y)`` and ``div(s * X, Y)`` is ``s * (X / Y)`` for a
parameter-only ``s`` (a sign too: ``mul(-X, Y)`` is ``-(X * Y)``), so that a product of series
is formed of series only and two derivatives that need the same one share its node: in eq (1)
the derivative of the drag by z and by kA both need ``exp(-(z - z0)/ell) v``, one Cauchy product
for both.  The expressions the equations are written with (:mod:`.expr`'s operators) are not
rewritten: only what :mod:`.derivatives` generates.
"""

from __future__ import annotations

from typing import Iterable

from .expr import Expr, const, walk

__all__ = ["is_zero", "is_scalar", "add", "sub", "mul", "div", "total"]

_ZERO = const(0.0)
_SCALAR: dict[int, bool] = {}  # id(node) -> no state variable or time below it (nodes live on)


def is_zero(e: Expr) -> bool:
    """Whether ``e`` is the constant 0."""
    return e.is_const and e.args[0] == 0.0


def is_scalar(e: Expr) -> bool:
    """Whether ``e`` depends on parameters and constants only (a scalar slot of a kernel)."""
    known = _SCALAR.get(id(e))
    if known is None:
        for n in walk([e]):
            if id(n) not in _SCALAR:
                _SCALAR[id(n)] = n.op in ("param", "const") or (
                    n.op not in ("var", "time") and
                    all(_SCALAR[id(a)] for a in n.args if isinstance(a, Expr)))
        known = _SCALAR[id(e)]
    return known


def _factor(e: Expr) -> tuple[Expr | None, Expr]:
    """``(s, X)`` with ``e = s * X`` for a parameter-only ``s`` (``-1`` for a negation), or
    ``(None, e)``."""
    if e.op == "neg":
        return const(-1.0), e.args[0]
    if e.op == "mul" and is_scalar(e.args[0]) and not is_scalar(e.args[1]):
        return e.args[0], e.args[1]
    return None, e


def _scaled(s: Expr | None, e: Expr) -> Expr:
    return e if s is None else mul(s, e)


def _both_const(a: Expr, b: Expr) -> bool:
    return a.is_const and b.is_const


def add(a: Expr, b: Expr) -> Expr:
    """``a + b``, folding zeros and two constants."""
    return const(a.args[0] + b.args[0]) if _both_const(a, b) else a + b


def sub(a: Expr, b: Expr) -> Expr:
    """``a - b``, folding zeros and two constants."""
    return const(a.args[0] - b.args[0]) if _both_const(a, b) else a - b


def mul(a: Expr, b: Expr) -> Expr:
    """``a * b``, folding zeros, ones and constants; a parameter-only factor first, and
    pulled out of a product of series (module docstring)."""
    if is_zero(a) or is_zero(b):
        return _ZERO
    if _both_const(a, b):
        return const(a.args[0] * b.args[0])
    sa, sb = is_scalar(a), is_scalar(b)
    if sb and not sa:
        a, b, sa, sb = b, a, sb, sa
    if sa and sb:
        return a * b
    if sa:  # scalar times series: fold a constant or a negation into the scalar
        s, x = _factor(b)
        if s is not None:
            return mul(mul(a, s), x)
        if a.is_const and a.args[0] == -1.0:
            return -b
        return a * b
    s, x = _factor(a)
    if s is not None:
        return mul(s, mul(x, b))
    s, y = _factor(b)
    if s is not None:
        return mul(s, mul(a, y))
    return a * b


def div(a: Expr, b: Expr) -> Expr:
    """``a / b``, folding a zero numerator, a unit denominator and constants; a parameter-only
    factor of the numerator pulled out (module docstring)."""
    if is_zero(a):
        return _ZERO
    if _both_const(a, b):
        return const(a.args[0] / b.args[0])
    if is_scalar(b):  # a cheap operation per order (or a scalar) as it is
        return a / b
    s, x = _factor(a)
    return _scaled(s, x / b) if s is not None else a / b


def total(terms: Iterable[Expr]) -> Expr:
    """The sum of ``terms`` without its zeros (0 if none is left)."""
    out = _ZERO
    for t in terms:
        if not is_zero(t):
            out = t if is_zero(out) else add(out, t)
    return out
