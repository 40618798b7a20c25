"""Expressions over state variables, the independent variable and runtime parameters.

An :class:`Expr` is an immutable node; equal nodes are one object (hash-consing), so a
subexpression written twice is computed once by every back end.  Build them with Python's
operators and :func:`exp`, :func:`log`, :func:`sqrt`, :func:`sin`, :func:`cos`::

    x, z, u, w = state("x z u w")
    t = time()
    T, c, m0 = params("T c m0")
    m = m0 - c * t
    du = T * u / sqrt(u * u + w * w) / m

Constants are folded where both operands are numbers; ``x * 1``, ``x + 0`` and ``x ** 1`` are
``x``.
"""

from __future__ import annotations

import math
import operator
from typing import Iterable

__all__ = ["Expr", "state", "time", "params", "const", "exp", "log", "sqrt", "sin", "cos",
           "evaluate", "evaluator"]

_TABLE: dict[tuple, "Expr"] = {}


class Expr:
    """A node: ``op`` and ``args`` (child nodes, or a name / value for leaves).

    Leaves: ``("var", name)`` a state variable, ``("time",)`` the independent variable,
    ``("param", name)`` a runtime parameter, ``("const", value)`` a number.  Operations:
    ``add``, ``sub``, ``mul``, ``div``, ``neg``, ``pow`` (``args[1]`` a constant exponent),
    ``exp``, ``log``, ``sqrt``, ``sin``, ``cos``.
    """

    __slots__ = ("op", "args", "_key", "__weakref__")

    def __new__(cls, op: str, *args):
        key = (op,) + tuple(a._key if isinstance(a, Expr) else ("#", a) for a in args)
        node = _TABLE.get(key)
        if node is None:
            node = object.__new__(cls)
            node.op, node.args, node._key = op, args, key
            _TABLE[key] = node
        return node

    def __hash__(self) -> int:
        return id(self)

    def __eq__(self, other: object) -> bool:  # structural equality is identity (hash-consed)
        return self is other

    def __repr__(self) -> str:
        if self.op in ("var", "param"):
            return self.args[0]
        if self.op == "time":
            return "t"
        if self.op == "const":
            return repr(self.args[0])
        sym = {"add": "+", "sub": "-", "mul": "*", "div": "/"}
        if self.op in sym:
            return f"({self.args[0]!r} {sym[self.op]} {self.args[1]!r})"
        if self.op == "neg":
            return f"(-{self.args[0]!r})"
        if self.op == "pow":
            return f"({self.args[0]!r} ** {self.args[1]!r})"
        return f"{self.op}({self.args[0]!r})"

    @property
    def is_const(self) -> bool:
        return self.op == "const"

    def __add__(self, o):
        return _binary("add", self, o)

    def __radd__(self, o):
        return _binary("add", o, self)

    def __sub__(self, o):
        return _binary("sub", self, o)

    def __rsub__(self, o):
        return _binary("sub", o, self)

    def __mul__(self, o):
        return _binary("mul", self, o)

    def __rmul__(self, o):
        return _binary("mul", o, self)

    def __truediv__(self, o):
        return _binary("div", self, o)

    def __rtruediv__(self, o):
        return _binary("div", o, self)

    def __neg__(self):
        if self.is_const:
            return const(-self.args[0])
        if self.op == "neg":
            return self.args[0]
        return Expr("neg", self)

    def __pos__(self):
        return self

    def __pow__(self, k):
        if isinstance(k, Expr):
            if not k.is_const:
                raise TypeError("only constant exponents are supported")
            k = k.args[0]
        k = float(k)
        if self.is_const:
            return const(self.args[0] ** k)
        if k == 1.0:
            return self
        if k == 0.0:
            return const(1.0)
        if k == 0.5:
            return sqrt(self)
        return Expr("pow", self, k)


def _as_expr(v) -> Expr:
    if isinstance(v, Expr):
        return v
    if isinstance(v, (int, float)) and not isinstance(v, bool):
        return const(v)
    raise TypeError(f"not an expression or a number: {v!r}")


_FOLD = {"add": operator.add, "sub": operator.sub, "mul": operator.mul,
         "div": operator.truediv}


def _binary(op: str, a, b) -> Expr:
    a, b = _as_expr(a), _as_expr(b)
    if a.is_const and b.is_const and not (op == "div" and b.args[0] == 0.0):
        # the one operation asked for (a division by a zero constant is left to the kernel:
        # IEEE inf or nan there, not Python's ZeroDivisionError here)
        return const(_FOLD[op](a.args[0], b.args[0]))
    if op == "add":
        if a.is_const and a.args[0] == 0.0:
            return b
        if b.is_const and b.args[0] == 0.0:
            return a
    elif op == "sub":
        if b.is_const and b.args[0] == 0.0:
            return a
        if a.is_const and a.args[0] == 0.0:
            return -b
    elif op == "mul":
        for p, q in ((a, b), (b, a)):
            if p.is_const and p.args[0] == 1.0:
                return q
            if p.is_const and p.args[0] == 0.0:
                return const(0.0)
    elif op == "div":
        if b.is_const and b.args[0] == 1.0:
            return a
    return Expr(op, a, b)


def state(names: str) -> tuple[Expr, ...]:
    """State variables, e.g. ``state("x z u w")``."""
    return tuple(Expr("var", n) for n in names.split())


def time() -> Expr:
    """The independent variable (time for method III, tau or mu for methods I and II)."""
    return Expr("time")


def params(names: str) -> tuple[Expr, ...]:
    """Runtime parameters, e.g. ``params("T c m0")``: inputs of the compiled kernels."""
    return tuple(Expr("param", n) for n in names.split())


def const(value: float) -> Expr:
    """A number."""
    return Expr("const", float(value))


def _unary(op: str, a) -> Expr:
    a = _as_expr(a)
    return const(getattr(math, op)(a.args[0])) if a.is_const else Expr(op, a)


def exp(a) -> Expr:
    """``exp(a)``."""
    return _unary("exp", a)


def log(a) -> Expr:
    """``log(a)``, the natural logarithm (of a positive ``a``)."""
    return _unary("log", a)


def sqrt(a) -> Expr:
    """``sqrt(a)``."""
    return _unary("sqrt", a)


def sin(a) -> Expr:
    """``sin(a)``."""
    return _unary("sin", a)


def cos(a) -> Expr:
    """``cos(a)``."""
    return _unary("cos", a)


def walk(roots: Iterable[Expr]) -> list[Expr]:
    """The nodes under ``roots``, each once, children before parents."""
    seen: set[int] = set()
    out: list[Expr] = []
    stack = [(r, False) for r in reversed(list(roots))]
    while stack:
        node, done = stack.pop()
        if id(node) in seen:
            continue
        if done:
            seen.add(id(node))
            out.append(node)
            continue
        stack.append((node, True))
        for a in reversed(node.args):
            if isinstance(a, Expr) and id(a) not in seen:
                stack.append((a, False))
    return out


def evaluate(e: Expr, values: dict[str, float], t: float = 0.0) -> float:
    """``e`` at the given state and parameter values (plain floats; a reference evaluator)."""
    memo: dict[int, float] = {}
    for n in walk([e]):
        a = [memo[id(x)] if isinstance(x, Expr) else x for x in n.args]
        op = n.op
        if op in ("var", "param"):
            r = values[a[0]]
        elif op == "time":
            r = t
        elif op == "const":
            r = a[0]
        elif op == "add":
            r = a[0] + a[1]
        elif op == "sub":
            r = a[0] - a[1]
        elif op == "mul":
            r = a[0] * a[1]
        elif op == "div":
            r = a[0] / a[1]
        elif op == "neg":
            r = -a[0]
        elif op == "pow":
            r = a[0] ** a[1]
        elif op in ("exp", "log", "sqrt", "sin", "cos"):
            r = getattr(math, op)(a[0])
        else:  # pragma: no cover
            raise ValueError(op)
        memo[id(n)] = r
    return memo[id(e)]


_PY_OPS = {"add": "{} + {}", "sub": "{} - {}", "mul": "{} * {}", "div": "{} / {}", "neg": "-{}",
           "pow": "{} ** {}", "exp": "_m.exp({})", "log": "_m.log({})", "sqrt": "_m.sqrt({})",
           "sin": "_m.sin({})", "cos": "_m.cos({})"}


def evaluator(roots: Iterable[Expr], leaves: Iterable[str], form: tuple | None = None):
    """A Python function ``f(*values)`` of the leaves named ``leaves`` (state variables and
    parameters, in that order) returning every root's value, a tuple: :func:`evaluate`'s
    operations on plain floats in its order, each shared node once, as straight-line code
    generated once (for an expression evaluated many times: 20-40 times faster than
    :func:`evaluate`).  It raises where :func:`evaluate` of some root would (a division by
    zero, the root of a negative number): the caller then asks :func:`evaluate` root by
    root.

    ``form = (parameters, sources, single)``: another signature instead -- the function's
    parameters as Python source (e.g. ``"y, level, rcos=0.0"``), each leaf's value as an
    expression in them (e.g. ``"y[1]"``, read where the leaf is used), and whether it returns
    the one root's value rather than a tuple (the event functions' form)."""
    roots = list(roots)
    names = list(leaves)
    params, sources, single = form or (
        "".join(f"a{i}, " for i in range(len(names))) + "t=0.0",
        [f"a{i}" for i in range(len(names))], False)
    slot: dict[int, str] = {}
    consts: list[float] = []  # (inf and nan by reference: they have no literal)

    def number(v) -> str:
        if math.isfinite(v):  # (a negative one in parentheses: -2.0 ** 2 is -(2.0 ** 2))
            return repr(float(v)) if v >= 0.0 else f"({float(v)!r})"
        consts.append(float(v))
        return f"_c[{len(consts) - 1}]"

    lines = [f"def f({params}):"]
    for k, n in enumerate(walk(roots)):
        if n.op in ("var", "param"):  # (the leaves by position: any name is no identifier)
            slot[id(n)] = sources[names.index(n.args[0])]
            continue
        if n.op == "time":
            slot[id(n)] = "t"
            continue
        if n.op == "const":
            slot[id(n)] = number(n.args[0])
            continue
        args = [slot[id(a)] if isinstance(a, Expr) else number(a) for a in n.args]
        lines.append(f"    v{k} = " + _PY_OPS[n.op].format(*args))
        slot[id(n)] = f"v{k}"
    lines.append("    return " + (slot[id(roots[0])] if single else
                                   "(" + "".join(slot[id(r)] + ", " for r in roots) + ")"))
    space: dict = {"_m": math, "_c": tuple(consts)}
    exec("\n".join(lines), space)  # noqa: S102 (our own expressions' code)
    return space["f"]
