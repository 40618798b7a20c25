"""A system's coefficient kernel with first-order tangents in columns: the base series once,
then one tangent recurrence for each of a run-time number of columns, each with its own
initial tangent and its own parameter direction (jet transport at first order, one column
per case key).

For ``y' = f(t, y; p)`` a column ``j`` carries the tangent ``S_j`` (state rows) along a
constant parameter direction ``dp_j`` (its *seeds*)::

    S_j' = f_y S_j + f_p dp_j

so that with ``S_j(0) = dy0/dk`` and ``dp_j = dp/dk`` the column is ``dy/dk`` at fixed time
for one case key ``k`` (the chain rule from the key to the kernel's quantities is in the
seeds).  The tangent's right-hand side is the forward-mode derivative of the one definition
(:func:`~.derivatives.directional`, no Jacobian formed).

Layout (the ABI of :mod:`.llvm`, scalar form): the state ``y`` is the base state, then
``S_0, S_1, ...`` of ``nbase`` rows each, and ``C`` the same rows; the number of columns and
the seeds are read from the parameter vector's *tangent table*, which starts at
``off = prm[I_TANGENTS]`` (:data:`gravturn.layout.I_TANGENTS`; 0, as packed, for none: no
column): ``prm[off]`` the number of columns, then for column ``j`` the seed of parameter ``i`` of the system (in
``System.params`` order) at ``prm[off + 1 + j * nparams + i]`` (:func:`tangent_table`).  The
system's outputs (the speed series) are written for the base only.

Why columns: one compiled kernel per formulation and order whatever the keys, and code whose
size does not grow with their number (measured on method III at order 15: the unrolled
variational kernel of two quantities ran at half the speed per operation of the kernel of
one, its straight-line code past the instruction cache; a column is a loop over one body).
"""

from __future__ import annotations

import numpy as np
from llvmlite import ir

from ..layout import I_TANGENTS
from .derivatives import directional
from .expr import params, state
from .irbuild import I64, counted_loop, degrees, kernel_function
from .taylor import Program, System
from .unrolled import coefficient

__all__ = ["tangent_system", "tangent_table", "emit_columns", "Columns"]


class Columns:
    """Where the parts of a column system are: ``nbase`` state rows and ``nparams``
    parameters of the base system (the tangent state and the seeds follow them)."""

    def __init__(self, base: System):
        self.base = base
        self.nbase = len(base.state)
        self.nparams = len(base.params)


def tangent_system(system: System) -> System:
    """``system`` with the tangent ``S`` of its state along a parameter direction: state
    ``y`` then ``d(y_i)``, parameters ``p`` then their seeds ``d(p_i)`` (placeholder slots:
    :func:`emit_columns` reads the seeds from the tangent table), outputs the base's."""
    y = state(" ".join(system.state))
    S = state(" ".join(f"d({v})" for v in system.state))
    p = params(" ".join(system.params))
    dp = params(" ".join(f"d({q})" for q in system.params))
    seeds = dict(zip(y, S))
    seeds.update(zip(p, dp))
    rhs = tuple(system.rhs) + directional(system.rhs, seeds)
    slots = tuple(system.slots or range(len(system.params)))
    return System(tuple(system.state) + tuple(s.args[0] for s in S), rhs,
                  tuple(system.params) + tuple(d.args[0] for d in dp),
                  slots + (0,) * len(dp), tuple(system.outputs))


def tangent_table(seeds: np.ndarray) -> np.ndarray:
    """The tangent table of ``seeds`` (shape ``(ncol, nparams)``: column ``j``'s direction in
    the system's parameters), to append to a packed parameter vector whose
    ``I_TANGENTS`` slot is set to where it starts."""
    seeds = np.asarray(seeds, dtype=np.float64)
    return np.concatenate(([float(seeds.shape[0])], seeds.ravel()))


def _partition(prog: Program, cols: Columns):
    """Which scalar and series operations of ``prog`` (the decomposed tangent system) depend
    on a column (its tangent state or its seeds): ``(tangent scalars, tangent series)`` as
    sets of output indices."""
    nb, npb = cols.nbase, cols.nparams
    t_series = set(range(nb, 2 * nb))
    t_scalar: set[int] = set()

    def tangent(o):
        if o is None or o[0] == "c":
            return False
        kind, v = o
        return (v >= npb) if kind == "p" else (v in t_scalar if kind == "k" else v in t_series)

    for op in prog.scalar_ops:
        if tangent(op.a) or tangent(op.b):
            t_scalar.add(op.out)
    for op in prog.series_ops:
        if tangent(op.a) or (op.kind != "sin" and op.kind != "cos" and tangent(op.b)):
            t_series.add(op.out)
    # (a sine's partner operand is its cosine, of the same argument: tangent together)
    return t_scalar, t_series


def emit_columns(prog: Program, cols: Columns, order: int, name: str = "columns") -> str:
    """The LLVM IR (text) of the column kernel of ``prog`` (the decomposition of
    :func:`tangent_system` of ``cols.base``) at ``order``, unrolled (module docstring)."""
    if order < 1:
        raise ValueError("order must be at least 1")
    mod, fn, b, V = kernel_function(name, 1)
    t_k, y, _order, prm, C, cs, W, ws = fn.args
    nb, npb = cols.nbase, cols.nparams
    t_scalar, t_series = _partition(prog, cols)
    slots = prog.system.slots
    P: dict[int, object] = {i: b.load(b.gep(prm, [ir.Constant(I64, slots[i])]))
                            for i in range(npb)}
    K: dict[int, object] = {}

    def scalar(o):
        kind, v = o
        if kind == "c":
            return V.const(v)
        return P[v] if kind == "p" else K[v]

    def scalars(which):
        for op in prog.scalar_ops:
            if (op.out in t_scalar) == which:
                K[op.out] = V.apply0(op, scalar(op.a), None if op.b is None else scalar(op.b))

    deg = degrees(prog)
    S: list[list] = [[None] * (order + 1) for _ in range(prog.nseries)]
    S[prog.time_slot] = [t_k, V.const(1.0)] + [V.zero] * (order - 1)
    inv0: dict[tuple, object] = {}
    scalars(False)
    rows = [ir.Constant(I64, i) for i in range(nb)]
    _series(V, prog, (S, deg, scalar, inv0), order, False, t_series,
            [b.load(b.gep(y, [r])) for r in rows], range(nb))
    _store(b, C, cs, rows, [S[i] for i in range(nb)], order)
    for row, slot in zip(prog.system.output_rows, prog.outputs):
        base = b.mul(ir.Constant(I64, row), ws)
        for n in range(order):
            v = S[slot[1]][n] if slot[0] == "s" else (scalar(slot) if n == 0 else V.zero)
            b.store(v, b.gep(W, [b.add(base, ir.Constant(I64, n))]))
    off = b.fptosi(b.load(b.gep(prm, [ir.Constant(I64, I_TANGENTS)])), I64)
    # (no table -- the slot 0, as packed -- is no column: never prm[0] read as a count)
    has = b.icmp_signed(">", off, ir.Constant(I64, 0))
    ncol = b.select(has, b.fptosi(b.load(b.gep(prm, [b.select(has, off, ir.Constant(I64, 0))])),
                                  I64), ir.Constant(I64, 0))
    base_inv = dict(inv0)

    def column(j, _acc):
        first = b.add(b.add(off, ir.Constant(I64, 1)), b.mul(j, ir.Constant(I64, npb)))
        for i in range(npb):
            P[npb + i] = b.load(b.gep(prm, [b.add(first, ir.Constant(I64, i))]))
        scalars(True)
        at = [b.add(ir.Constant(I64, nb), b.add(b.mul(j, ir.Constant(I64, nb)), r))
              for r in rows]
        inv0.clear()
        inv0.update(base_inv)
        _series(V, prog, (S, deg, scalar, inv0), order, True, t_series,
                [b.load(b.gep(y, [a])) for a in at], range(nb, 2 * nb))
        _store(b, C, cs, at, [S[nb + i] for i in range(nb)], order)
        return None

    counted_loop(b, fn, ir.Constant(I64, 0), ncol, column)
    b.ret_void()
    return str(mod)


def _series(V, prog: Program, ctx: tuple, order: int, tangent: bool, t_series: set,
            y0: list, state_rows: range) -> None:
    """The coefficients ``0..order`` of the base's series slots (``tangent`` False) or of a
    column's (True) into ``ctx = (S, deg, scalar, inv0)``, from the initial values ``y0`` of
    the state rows ``state_rows``."""
    S, deg, scalar, inv0 = ctx
    b = V.b
    for i, v in zip(state_rows, y0):
        S[i][0] = v
    ops = [op for op in prog.series_ops if (op.out in t_series) == tangent]
    for n in range(order):
        for op in ops:
            S[op.out][n] = coefficient(V, op, n, S, deg, scalar, inv0)
        inv = V.const(1.0 / (n + 1))
        for i in state_rows:
            d = prog.derivative[i]
            v = S[d[1]][n] if d[0] == "s" else (scalar(d) if n == 0 else V.zero)
            S[i][n + 1] = b.fmul(v, inv)


def _store(b, C, cs, rows: list, series: list, order: int) -> None:
    """``C[row * cs + n] = series[n]`` for each row and its series, orders ``0..order``."""
    for row, ser in zip(rows, series):
        base = b.mul(row, cs)
        for n in range(order + 1):
            b.store(ser[n], b.gep(C, [b.add(base, ir.Constant(I64, n))]))
