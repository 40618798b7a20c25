"""Second-order jet transport through a hand-written series recurrence: the kernel source of
:mod:`.jet` run in Python with a scalar that carries its value, gradient and Hessian.

A :class:`Jet2` is the truncated multivariate Taylor expansion to order 2 of a number in ``n``
directions: its value ``v``, its first derivatives ``d`` (shape ``(n,)``) and its second
derivatives ``h`` (shape ``(n, n)``, symmetric).  :func:`.jet.generic` with :data:`JET2_MATH`
rebuilds a kernel -- the start from rest of :mod:`.liftoff` -- for these numbers, so that the
one written recurrence gives the second derivatives of its coefficients too (the second
derivatives of a flight from rest, :mod:`gravturn.sensitivities.second_rest`).
"""

from __future__ import annotations

import math as _m
import types
from typing import Any, Callable

import numpy as np

from .jet import ByValue

__all__ = ["Jet2", "JET2_MATH", "jet2_array", "jet2_parts"]


def _sym(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    o = np.multiply.outer(a, b)
    return o + o.T


class Jet2(ByValue):
    """A number with its first and second derivatives (a second-order jet).

    Arithmetic with floats and jets, ``abs`` and a float power carry the derivatives by the
    chain rule to second order (``(ab)_ij = a_ij b + a b_ij + a_i b_j + a_j b_i``, ``f(a)_ij =
    f'(a) a_ij + f''(a) a_i a_j``).  Comparisons are by value alone, as in :class:`.jet.Jet`
    (the recurrence takes the compiled kernel's branches); jets are unhashable.

    Parameters
    ----------
    v : float
        The value.
    d : ndarray, shape (n,)
        Its first derivatives (not copied).
    h : ndarray, shape (n, n)
        Its second derivatives (symmetric; not copied).
    """

    __slots__ = ("v", "d", "h")
    __array_priority__ = 1000.0

    def __init__(self, v: float, d: np.ndarray, h: np.ndarray):
        self.v, self.d, self.h = float(v), d, h

    def __add__(self, o: Any) -> "Jet2":
        if isinstance(o, Jet2):
            return Jet2(self.v + o.v, self.d + o.d, self.h + o.h)
        return Jet2(self.v + o, self.d, self.h)

    __radd__ = __add__

    def __sub__(self, o: Any) -> "Jet2":
        if isinstance(o, Jet2):
            return Jet2(self.v - o.v, self.d - o.d, self.h - o.h)
        return Jet2(self.v - o, self.d, self.h)

    def __rsub__(self, o: Any) -> "Jet2":
        return Jet2(o - self.v, -self.d, -self.h)

    def __neg__(self) -> "Jet2":
        return Jet2(-self.v, -self.d, -self.h)

    def __mul__(self, o: Any) -> "Jet2":
        if isinstance(o, Jet2):
            return Jet2(self.v * o.v, self.d * o.v + o.d * self.v,
                        self.h * o.v + o.h * self.v + _sym(self.d, o.d))
        return Jet2(self.v * o, self.d * o, self.h * o)

    __rmul__ = __mul__

    def __truediv__(self, o: Any) -> "Jet2":
        if isinstance(o, Jet2):
            return self * _recip(o)
        return Jet2(self.v / o, self.d / o, self.h / o)

    def __rtruediv__(self, o: Any) -> "Jet2":
        return _recip(self) * o

    def __pow__(self, p: Any) -> "Jet2":
        if isinstance(p, Jet2):
            raise TypeError("a jet to a jet power")
        x = self.v
        return self._of(x ** p, p * x ** (p - 1), p * (p - 1) * x ** (p - 2))

    def __abs__(self) -> "Jet2":
        return self if self.v >= 0.0 else -self

    def __repr__(self) -> str:
        return f"Jet2({self.v!r}, {self.d!r}, {self.h!r})"

    def _of(self, f: float, df: float, d2f: float) -> "Jet2":
        """``F(self)`` for a function ``F`` of value ``f``, derivatives ``df``, ``d2f`` at
        ``self.v``."""
        return Jet2(f, self.d * df, self.h * df + np.multiply.outer(self.d, self.d) * d2f)


def _value(x: Any) -> float:
    return x.v if isinstance(x, ByValue) else x


def _recip(x: Jet2) -> Jet2:
    r = 1.0 / x.v
    return x._of(r, -r * r, 2.0 * r * r * r)


def _lift(f: Callable, df: Callable, d2f: Callable) -> Callable:
    """``f`` of a float, and of a jet by the chain rule to second order."""
    def g(x):
        if isinstance(x, Jet2):
            return x._of(f(x.v), df(x.v), d2f(x.v))
        return f(x)
    return g


#: The ``math`` of the kernels for second-order jets (and floats): a module object, hashable
#: (:func:`.jet.generic` remembers its rebuilt kernels per namespace).
JET2_MATH = types.ModuleType("gravturn_jet2_math")
JET2_MATH.__dict__.update(
    exp=_lift(_m.exp, _m.exp, _m.exp),
    sqrt=_lift(_m.sqrt, lambda x: 0.5 / _m.sqrt(x), lambda x: -0.25 / (x * _m.sqrt(x))),
    cos=_lift(_m.cos, lambda x: -_m.sin(x), lambda x: -_m.cos(x)),
    sin=_lift(_m.sin, _m.cos, lambda x: -_m.sin(x)),
    acos=_lift(_m.acos, lambda x: -1.0 / _m.sqrt(1.0 - x * x),
               lambda x: -x / (1.0 - x * x) ** 1.5),
    log=_lift(_m.log, lambda x: 1.0 / x, lambda x: -1.0 / (x * x)), nan=_m.nan, inf=_m.inf,
    pi=_m.pi, isfinite=lambda x: _m.isfinite(_value(x)),
    copysign=lambda x, y: _m.copysign(x, _value(y)))


def jet2_array(values: np.ndarray, first: dict[int, np.ndarray] | None = None,
               second: dict[int, np.ndarray] | None = None) -> np.ndarray:
    """The object array of second-order jets and floats a kernel is run over.

    Parameters
    ----------
    values : ndarray, shape (m,)
        The values.
    first, second : dict of int to array_like, optional
        ``{i: d values[i]}`` (shape (n,)) and ``{i: d^2 values[i]}`` (shape (n, n)) of the
        entries that move (an entry in ``second`` needs its ``first``).

    Returns
    -------
    ndarray of object, shape (m,)
        A :class:`Jet2` where ``first`` has the entry (its Hessian ``second``'s, else 0), else
        the float.
    """
    out = np.array([float(x) for x in np.ravel(values)], dtype=object)
    second = second or {}
    for i, d in (first or {}).items():
        d = np.asarray(d, dtype=float)
        h = np.asarray(second[i], dtype=float) if i in second else np.zeros((d.size, d.size))
        out[i] = Jet2(float(out[i]), d, h)
    return out.reshape(np.shape(values))


def jet2_parts(a: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(values, first, second)`` of an object array of jets and floats: shapes ``a.shape``,
    ``a.shape + (n,)`` and ``a.shape + (n, n)`` (zero derivatives for a float entry)."""
    flat = a.ravel()
    v = np.array([_value(x) for x in flat], dtype=float)
    d, h = np.zeros((flat.size, n)), np.zeros((flat.size, n, n))
    for i, x in enumerate(flat):
        if isinstance(x, Jet2):
            d[i], h[i] = x.d, x.h
    return v.reshape(a.shape), d.reshape(a.shape + (n,)), h.reshape(a.shape + (n, n))
