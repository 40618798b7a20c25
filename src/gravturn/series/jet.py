"""First-order jet transport through a hand-written series recurrence: the same kernel source
run in Python with a dual scalar.

A :class:`Jet` is a value and its first derivatives along ``n`` directions (``d``, an array of
``n``).  :func:`generic` rebuilds a kernel (a numba dispatcher's ``py_func``, or the plain
function when the kernels are interpreted) and every kernel it calls as Python functions whose
``math`` is :data:`JET_MATH`, so that a recurrence written once for floats -- the start from
rest of :mod:`.liftoff` -- runs unchanged over object arrays of jets and gives the derivatives
of each coefficient together with its value: forward-mode differentiation of the recurrence
itself, with no second copy of it to drift.
"""

from __future__ import annotations

import functools
import math as _m
import types
from typing import Any, Callable

import numpy as np

__all__ = ["ByValue", "Jet", "JET_MATH", "generic", "jet_array", "values_and_tangents"]


class ByValue:
    """The comparisons of a number carrying derivatives (:class:`Jet`, :class:`.jet2.Jet2`):
    by its value ``v`` alone, with a float or another such number, as the compiled kernel
    compares its floats, so that a recurrence run over them takes the kernel's branches; such
    numbers are unhashable (equal by value, they may differ in their derivatives)."""

    __slots__ = ()
    __hash__ = None  # type: ignore[assignment]
    v: float

    def __eq__(self, o: Any) -> bool:
        return self.v == _value(o)

    def __ne__(self, o: Any) -> bool:
        return self.v != _value(o)

    def __lt__(self, o: Any) -> bool:
        return self.v < _value(o)

    def __le__(self, o: Any) -> bool:
        return self.v <= _value(o)

    def __gt__(self, o: Any) -> bool:
        return self.v > _value(o)

    def __ge__(self, o: Any) -> bool:
        return self.v >= _value(o)


class Jet(ByValue):
    """A number with its first derivatives (a first-order dual number).

    Arithmetic with floats and jets, ``abs`` and a float power carry the derivatives by the
    chain rule.  Every comparison (``==``, ``!=``, ``<``, ``<=``, ``>``, ``>=``, with a float
    or a jet) is by value alone, as the compiled kernel compares its floats, so that a
    recurrence run over jets takes the branches the kernel takes.  Jets are unhashable
    (equal by value, they may differ in their derivatives).

    Parameters
    ----------
    v : float
        The value.
    d : ndarray, shape (n,)
        Its derivatives, one per direction (not copied).
    """

    __slots__ = ("v", "d")
    __array_priority__ = 1000.0

    def __init__(self, v: float, d: np.ndarray):
        self.v, self.d = float(v), d

    def __add__(self, o: Any) -> "Jet":
        return Jet(self.v + o.v, self.d + o.d) if isinstance(o, Jet) else Jet(self.v + o, self.d)

    __radd__ = __add__

    def __sub__(self, o: Any) -> "Jet":
        return Jet(self.v - o.v, self.d - o.d) if isinstance(o, Jet) else Jet(self.v - o, self.d)

    def __rsub__(self, o: Any) -> "Jet":
        return Jet(o - self.v, -self.d)

    def __neg__(self) -> "Jet":
        return Jet(-self.v, -self.d)

    def __mul__(self, o: Any) -> "Jet":
        if isinstance(o, Jet):
            return Jet(self.v * o.v, self.d * o.v + o.d * self.v)
        return Jet(self.v * o, self.d * o)

    __rmul__ = __mul__

    def __truediv__(self, o: Any) -> "Jet":
        if isinstance(o, Jet):
            q = self.v / o.v
            return Jet(q, (self.d - o.d * q) / o.v)
        return Jet(self.v / o, self.d / o)

    def __rtruediv__(self, o: Any) -> "Jet":
        q = o / self.v
        return Jet(q, -self.d * (q / self.v))

    def __pow__(self, p: Any) -> "Jet":
        if isinstance(p, Jet):
            raise TypeError("a jet to a jet power")
        return Jet(self.v ** p, self.d * (p * self.v ** (p - 1)))

    def __abs__(self) -> "Jet":
        return self if self.v >= 0.0 else -self

    def __repr__(self) -> str:
        return f"Jet({self.v!r}, {self.d!r})"


def _value(x: Any) -> float:
    return x.v if isinstance(x, ByValue) else x


def _lift(f: Callable, df: Callable) -> Callable:
    """``f`` of a float, and of a jet by the chain rule (``df`` its derivative)."""
    def g(x):
        if isinstance(x, Jet):
            return Jet(f(x.v), x.d * df(x.v))
        return f(x)
    return g


#: The ``math`` of the kernels for jets (and floats): the functions a recurrence calls, each
#: with its derivative, and the constants.
JET_MATH = types.SimpleNamespace(
    exp=_lift(_m.exp, _m.exp), sqrt=_lift(_m.sqrt, lambda x: 0.5 / _m.sqrt(x)),
    cos=_lift(_m.cos, lambda x: -_m.sin(x)), sin=_lift(_m.sin, _m.cos),
    acos=_lift(_m.acos, lambda x: -1.0 / _m.sqrt(1.0 - x * x)),
    log=_lift(_m.log, lambda x: 1.0 / x), nan=_m.nan, inf=_m.inf, pi=_m.pi,
    isfinite=lambda x: _m.isfinite(_value(x)), copysign=lambda x, y: _m.copysign(x, _value(y)))


@functools.lru_cache(maxsize=None)
def generic(fn: Callable, math_ns: Any = JET_MATH) -> Callable:
    """The kernel ``fn`` as a Python function of any scalar type (made once per kernel and
    namespace).

    Parameters
    ----------
    fn : callable
        A gravturn kernel: a numba dispatcher (its ``py_func`` is used) or, with the kernels
        interpreted, the plain function.
    math_ns : namespace
        What ``math`` means inside it (default :data:`JET_MATH`).

    Returns
    -------
    callable
        ``fn``'s code with the same arguments, ``math`` bound to ``math_ns`` and every
        gravturn kernel it calls by a global name rebuilt the same way.
    """
    return _rebuilt(fn, math_ns, {})


def _rebuilt(fn: Callable, math_ns: Any, made: dict) -> Callable:
    py = getattr(fn, "py_func", fn)
    if id(py) in made:
        return made[id(py)]
    glb = dict(py.__globals__)
    out = types.FunctionType(py.__code__, glb, py.__name__, py.__defaults__, py.__closure__)
    made[id(py)] = out
    glb["math"] = math_ns
    for name in py.__code__.co_names:
        obj = glb.get(name)
        if _is_kernel(obj):
            glb[name] = _rebuilt(obj, math_ns, made)
    return out


def _is_kernel(obj: Any) -> bool:
    """A gravturn kernel: a compiled one (a dispatcher with its Python function) or, with the
    kernels interpreted, a plain function of the package."""
    py = getattr(obj, "py_func", obj)
    return isinstance(py, types.FunctionType) and (py.__module__ or "").startswith("gravturn.")


def jet_array(values: np.ndarray, tangents: dict[int, np.ndarray] | None = None
              ) -> np.ndarray:
    """The object array of jets and floats a kernel is run over by :func:`generic`.

    Parameters
    ----------
    values : ndarray, shape (m,)
        The values (floats).
    tangents : dict of int to array_like, optional
        ``{i: d values[i] / d direction}``, each of shape (n,); default none.

    Returns
    -------
    ndarray of object, shape (m,)
        Entry ``i`` a :class:`Jet` of ``values[i]`` and ``tangents[i]`` where ``tangents``
        has it, else the float ``values[i]``.
    """
    out = np.array([float(x) for x in np.ravel(values)], dtype=object).reshape(np.shape(values))
    for i, d in (tangents or {}).items():
        out[i] = Jet(float(values[i]), np.asarray(d, dtype=float))
    return out


def values_and_tangents(a: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray]:
    """The values and derivatives of an object array of jets and floats (a kernel's output
    run over jets).

    Parameters
    ----------
    a : ndarray of object
        Jets and floats, any shape.
    n : int
        The number of directions of its jets.

    Returns
    -------
    values : ndarray, shape a.shape
        The values.
    derivatives : ndarray, shape a.shape + (n,)
        The derivatives, zero for a float entry.
    """
    flat = a.ravel()
    v = np.array([x.v if isinstance(x, Jet) else float(x) for x in flat])
    d = np.zeros((flat.size, n))
    for i, x in enumerate(flat):
        if isinstance(x, Jet):
            d[i] = x.d
    return v.reshape(a.shape), d.reshape(a.shape + (n,))
