"""A system ``y' = f(t, y; p)`` decomposed into elementary operations, and the recurrences of
their normalised Taylor coefficients.

Every distinct subexpression of the right-hand sides becomes one *slot*: a series (it depends
on the state or on t) or a scalar (it depends on parameters and constants only, computed once
per kernel call).  For a series slot ``c = op(a, b)``, coefficient ``n`` of ``c`` (the
coefficient of ``(t - t_k)^n``) follows from the coefficients ``0..n`` of its arguments and
``0..n-1`` of itself, so one pass over the slots in order gives every slot's coefficient n;
then ``y_i[n+1] = f_i[n] / (n + 1)``.  The recurrences (normalised coefficients, sums over j):

==========  ======================================================================
``a + b``   ``c_n = a_n + b_n``; ``a * b``: ``c_n = sum_{j=0}^{n} a_j b_{n-j}``
``a / b``   ``c_n = (a_n - sum_{j=1}^{n} b_j c_{n-j}) / b_0``
``exp a``   ``c_0 = exp a_0``, ``c_n = (1/n) sum_{j=1}^{n} j a_j c_{n-j}``
``sqrt a``  ``c_0 = sqrt a_0``, ``c_n = (a_n - sum_{j=1}^{n-1} c_j c_{n-j}) / (2 c_0)``
``a ** k``  ``c_0 = a_0^k``, ``c_n = sum_{j=0}^{n-1} (k (n - j) - j) a_{n-j} c_j / (n a_0)``
``t``       ``c_0 = t_k``, ``c_1 = 1``, ``c_n = 0`` beyond
==========  ======================================================================

(a scalar operand ``p`` is a series with ``p_0 = p`` and no other term).  These are the rules
of Jorba and Zou (2005), section 3, and of heyoka's Taylor decomposition; the test suite
checks the generated coefficients against a symbolic re-derivation (sympy).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Sequence

import numpy as np

from .expr import Expr, walk

__all__ = ["System", "Op", "Program", "decompose"]


@dataclass(frozen=True)
class System:
    """``d(state[i])/dt = rhs[i]``; ``params`` fixes the order of the runtime parameter vector.

    ``slots`` (optional): the index in the packed parameter vector a kernel reads of each
    parameter (default ``0, 1, ...``); ``outputs``: pairs ``(row, expression)`` whose series a
    kernel writes too (row ``row`` of its workspace), e.g. the speed that event functions read.
    """

    state: tuple[str, ...]
    rhs: tuple[Expr, ...]
    params: tuple[str, ...]
    slots: tuple[int, ...] | None = None
    outputs: tuple[tuple[int, Expr], ...] = ()

    @property
    def output_rows(self) -> tuple[int, ...]:
        return tuple(r for r, _ in self.outputs)

    def __post_init__(self):
        if len(self.state) != len(self.rhs):
            raise ValueError("one right-hand side per state variable")
        if self.slots is not None and len(self.slots) != len(self.params):
            raise ValueError("one slot per parameter")
        names = {n.args[0] for n in walk(self.rhs + tuple(e for _, e in self.outputs))
                 if n.op == "param"}
        missing = names - set(self.params)
        if missing:
            raise ValueError(f"parameters not in the parameter list: {sorted(missing)}")
        unknown = {n.args[0] for n in walk(self.rhs) if n.op == "var"} - set(self.state)
        if unknown:
            raise ValueError(f"variables not in the state: {sorted(unknown)}")


@dataclass(frozen=True)
class Op:
    """One slot: ``out = kind(a, b)``; operands are ``("s", slot)`` for a series slot,
    ``("k", index)`` for a scalar, ``("c", value)`` for a constant, ``("p", index)`` for a
    runtime parameter (scalars only); ``k`` is the exponent of ``pow``."""

    kind: str
    out: int
    a: tuple | None = None
    b: tuple | None = None
    k: float = 0.0


@dataclass(frozen=True)
class Program:
    """The decomposition: scalar ops (once per call), series ops (once per order), and where
    each state derivative is found.

    Series slot ``i < len(state)`` is state variable i; slot ``len(state)`` is t.
    """

    system: System
    nseries: int
    nscalars: int
    scalar_ops: tuple[Op, ...]
    series_ops: tuple[Op, ...]
    derivative: tuple[tuple, ...]  # per state variable, an operand (series, scalar or constant)
    labels: tuple[str, ...] = field(default=())
    outputs: tuple[tuple, ...] = field(default=())  # the operand of each System.outputs

    @property
    def nstate(self) -> int:
        return len(self.system.state)

    @property
    def time_slot(self) -> int:
        return len(self.system.state)


def decompose(system: System) -> Program:
    """The elementary operations of ``system`` (each distinct subexpression once)."""
    nstate = len(system.state)
    slot: dict[int, tuple] = {}  # id(node) -> operand
    labels = list(system.state) + ["t"]
    scalar_ops: list[Op] = []
    series_ops: list[Op] = []
    nseries, nscalars = nstate + 1, 0
    pindex = {name: i for i, name in enumerate(system.params)}
    for node in walk(system.rhs + tuple(e for _, e in system.outputs)):
        op = node.op
        if op == "var":
            slot[id(node)] = ("s", system.state.index(node.args[0]))
            continue
        if op == "time":
            slot[id(node)] = ("s", nstate)
            continue
        if op == "const":
            slot[id(node)] = ("c", node.args[0])
            continue
        if op == "param":
            slot[id(node)] = ("p", pindex[node.args[0]])
            continue
        a = slot[id(node.args[0])]
        b = slot[id(node.args[1])] if op in ("add", "sub", "mul", "div") else None
        k = float(node.args[1]) if op == "pow" else 0.0
        if a[0] == "s" or (b is not None and b[0] == "s"):
            series_ops.append(Op(op, nseries, a, b, k))
            slot[id(node)] = ("s", nseries)
            labels.append(repr(node)[:60])
            nseries += 1
        else:
            scalar_ops.append(Op(op, nscalars, a, b, k))
            slot[id(node)] = ("k", nscalars)
            nscalars += 1
    derivative = tuple(slot[id(r)] for r in system.rhs)
    outputs = tuple(slot[id(e)] for _, e in system.outputs)
    return Program(system, nseries, nscalars, tuple(scalar_ops), tuple(series_ops), derivative,
                   tuple(labels), outputs)


def coefficients(prog: Program, t_k: float, y: Sequence[float], prm: Sequence[float],
                 order: int, *, mp=None) -> np.ndarray:
    """The normalised Taylor coefficients of every series slot, orders ``0..order``, by the
    recurrences above in plain Python (the reference back end; rows ``0..nstate-1`` are the
    state).  Returns an array of shape ``(nseries, order + 1)``.

    With ``mp=mpmath`` (and mpmath numbers as inputs) the arithmetic is mpmath's, at its
    working precision: the exact coefficients, to test the double-precision kernels against.
    """
    import math as fmath
    math = fmath if mp is None else mp  # mpmath has the same names (exp, sqrt)
    if mp is not None:
        S = np.array([[mp.mpf(0)] * (order + 1) for _ in range(prog.nseries)], dtype=object)
        K = np.array([mp.mpf(0)] * max(prog.nscalars, 1), dtype=object)
    else:
        S = np.zeros((prog.nseries, order + 1))
        K = np.zeros(prog.nscalars)

    def scalar(o):
        kind, v = o
        return v if kind == "c" else (prm[v] if kind == "p" else K[v])

    for op in prog.scalar_ops:
        a = scalar(op.a)
        b = scalar(op.b) if op.b is not None else None
        K[op.out] = {"add": lambda: a + b, "sub": lambda: a - b, "mul": lambda: a * b,
                     "div": lambda: a / b, "neg": lambda: -a, "pow": lambda: a ** op.k,
                     "exp": lambda: math.exp(a), "sqrt": lambda: math.sqrt(a)}[op.kind]()
    S[:prog.nstate, 0] = y
    ts = prog.time_slot

    def coef(o, n):
        if o[0] == "s":
            return S[o[1], n]
        return scalar(o) if n == 0 else 0.0

    for n in range(order + 1):
        S[ts, n] = t_k if n == 0 else (1.0 if n == 1 else 0.0)
        for op in prog.series_ops:
            c = S[op.out]
            kind = op.kind
            if kind == "add":
                r = coef(op.a, n) + coef(op.b, n)
            elif kind == "sub":
                r = coef(op.a, n) - coef(op.b, n)
            elif kind == "neg":
                r = -coef(op.a, n)
            elif kind == "mul":
                if op.a[0] != "s":
                    r = scalar(op.a) * S[op.b[1], n]
                elif op.b[0] != "s":
                    r = S[op.a[1], n] * scalar(op.b)
                else:
                    r = sum(S[op.a[1], j] * S[op.b[1], n - j] for j in range(n + 1))
            elif kind == "div":
                if op.b[0] != "s":
                    r = S[op.a[1], n] / scalar(op.b)
                else:
                    b = S[op.b[1]]
                    r = (coef(op.a, n) - sum(b[j] * c[n - j] for j in range(1, n + 1))) / b[0]
            elif kind == "exp":
                a = S[op.a[1]]
                r = math.exp(a[0]) if n == 0 else \
                    sum(j * a[j] * c[n - j] for j in range(1, n + 1)) / n
            elif kind == "sqrt":
                a = S[op.a[1]]
                r = math.sqrt(a[0]) if n == 0 else \
                    (a[n] - sum(c[j] * c[n - j] for j in range(1, n))) / (2.0 * c[0])
            elif kind == "pow":
                a = S[op.a[1]]
                r = a[0] ** op.k if n == 0 else sum(
                    (op.k * (n - j) - j) * a[n - j] * c[j] for j in range(n)) / (n * a[0])
            else:  # pragma: no cover
                raise ValueError(kind)
            c[n] = r
        if n < order:
            for i, d in enumerate(prog.derivative):
                S[i, n + 1] = coef(d, n) / (n + 1)
    return S
