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

The columns go four at a time as the lanes of a vector (:data:`WIDTH`, :func:`emit_columns`):
the same operations in each lane as in a column alone, so the same bits.

Why columns: one compiled kernel per formulation and order whatever the keys, and code whose
size does not grow with their number (measured on method III at order 15: the unrolled
variational kernel of two quantities ran at half the speed per operation of the kernel of
one, its straight-line code past the instruction cache; a column is a loop over one body).
"""

from __future__ import annotations

import contextlib

import numpy as np
from llvmlite import ir

from ..layout import I_TANGENTS
from .derivatives import directional
from .expr import params, state
from .irbuild import F64, I64, Values, counted_loop, degrees, kernel_function
from .taylor import Program, System
from .unrolled import coefficient, scalar_products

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


#: The columns computed together, as the lanes of one vector (AVX2's four doubles): the
#: tangent recurrences are linear in the columns and share the base series, so a group of
#: columns costs little more than one (the base's coefficients broadcast to the lanes).
WIDTH = 4


def emit_columns(prog: Program, cols: Columns, order: int, name: str = "columns",
                 width: int = WIDTH) -> str:
    """The LLVM IR (text) of the column kernel of ``prog`` (the decomposition of
    :func:`tangent_system` of ``cols.base``) at ``order``, unrolled (module docstring).

    The columns are computed ``width`` at a time as the lanes of a vector (a group; the last
    one padded with copies of the last column, whose results are not stored) while two or
    more remain, the last single one alone; every lane does a column's operations in the
    scalar column's order, so a column's coefficients do not depend on its group
    (``width`` 1: one at a time)."""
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
    deg = degrees(prog)
    S: list[list] = [[None] * (order + 1) for _ in range(prog.nseries)]
    S[prog.time_slot] = [t_k, V.const(1.0)] + [V.zero] * (order - 1)
    inv0: dict[tuple, object] = {}
    base = _Base(prog, P, K, S, inv0, deg)
    _scalar_ops(V, prog, base.scalar, K, False, t_scalar)
    rows = [ir.Constant(I64, i) for i in range(nb)]
    _series(V, prog, (S, deg, base.scalar, inv0), order, False, t_series,
            [b.load(b.gep(y, [r])) for r in rows], range(nb))
    _store(b, C, cs, rows, [S[i] for i in range(nb)], order)
    for row, slot in zip(prog.system.output_rows, prog.outputs):
        at = b.mul(ir.Constant(I64, row), ws)
        for n in range(order):
            v = S[slot[1]][n] if slot[0] == "s" else (base.scalar(slot) if n == 0 else V.zero)
            b.store(v, b.gep(W, [b.add(at, ir.Constant(I64, n))]))
    off = b.fptosi(b.load(b.gep(prm, [ir.Constant(I64, I_TANGENTS)])), I64)
    # (no table -- the slot 0, as packed -- is no column: never prm[0] read as a count)
    has = b.icmp_signed(">", off, ir.Constant(I64, 0))
    ncol = b.select(has, b.fptosi(b.load(b.gep(prm, [b.select(has, off, ir.Constant(I64, 0))])),
                                  I64), ir.Constant(I64, 0))
    group = _Group(base, cols, (t_scalar, t_series), order, (y, prm, C, cs, off, ncol))
    start = ir.Constant(I64, 0)
    if width > 1:  # the groups while two or more columns remain: (ncol + width - 2) // width
        ngroups = b.sdiv(b.add(ncol, ir.Constant(I64, width - 2)), ir.Constant(I64, width))
        V4 = Values(b, mod, width)
        counted_loop(b, fn, start, ngroups,
                     lambda g, _a: group.emit(V4, b.mul(g, ir.Constant(I64, width)), width))
        start = b.select(b.icmp_signed("<", ncol, b.mul(ngroups, ir.Constant(I64, width))),
                         ncol, b.mul(ngroups, ir.Constant(I64, width)))
    counted_loop(b, fn, start, ncol, lambda j, _a: group.emit(V, j, 1))
    b.ret_void()
    return str(mod)


class _Base:
    """The base system's values in the kernel (parameters ``P``, scalar slots ``K``, series
    ``S``, leading reciprocals ``inv0``), which each group of columns reads."""

    def __init__(self, prog, P, K, S, inv0, deg):
        self.prog, self.P, self.K, self.S, self.inv0, self.deg = prog, P, K, S, inv0, deg

    def scalar(self, o):
        kind, v = o
        if kind == "c":
            return ir.Constant(F64, v)
        return self.P[v] if kind == "p" else self.K[v]


def _scalar_ops(V, prog: Program, scalar, K: dict, tangent: bool, t_scalar: set) -> None:
    """The scalar operations of the base (``tangent`` False) or of a column (True) into
    ``K``, their operands by ``scalar``."""
    for op in prog.scalar_ops:
        if (op.out in t_scalar) == tangent:
            K[op.out] = V.apply0(op, scalar(op.a), None if op.b is None else scalar(op.b))


class _Splat:
    """A base series seen by a group's lanes: its coefficients broadcast on first use."""

    def __init__(self, row, bcast):
        self.row, self.bcast = row, bcast

    def __getitem__(self, n):
        return self.bcast(self.row[n])


class _Group:
    """The emitter of one group of columns (``width`` lanes, 1: a column alone)."""

    def __init__(self, base: _Base, cols: Columns, parts, order: int, args):
        self.base, self.cols, self.parts, self.order, self.args = base, cols, parts, order, args

    def emit(self, V, j0, width: int):
        """The columns ``j0 .. j0 + width - 1`` (those below the count: the others load the
        last column and store nothing)."""
        y, prm, C, cs, off, ncol = self.args
        t_scalar, t_series = self.parts
        bs, b = self.base, V.b
        nb, npb = self.cols.nbase, self.cols.nparams
        js = [b.add(j0, ir.Constant(I64, lane)) for lane in range(width)]
        valid = [b.icmp_signed("<", j, ncol) for j in js]
        last = b.sub(ncol, ir.Constant(I64, 1))
        loads = [b.select(ok, j, last) for j, ok in zip(js, valid)] if width > 1 else js
        bcast = _broadcaster(V)

        def gather(index):  # one double of each lane's column: prm or y at index(j)
            return V.pack([b.load(index(j)) for j in loads])

        seeds = {npb + i: gather(lambda j, i=i: b.gep(prm, [
            b.add(b.add(b.add(off, ir.Constant(I64, 1)), b.mul(j, ir.Constant(I64, npb))),
                  ir.Constant(I64, i))])) for i in range(npb)}
        K: dict[int, object] = {}

        def scalar(o):
            kind, v = o
            if kind == "c":
                return V.const(v)
            if kind == "p":
                return seeds[v] if v >= npb else bcast(bs.P[v])
            return K[v] if v in t_scalar else bcast(bs.K[v])

        _scalar_ops(V, bs.prog, scalar, K, True, t_scalar)
        S = [[None] * (self.order + 1) if i in t_series else _Splat(row, bcast)
             for i, row in enumerate(bs.S)]
        inv0 = {k: bcast(v) for k, v in bs.inv0.items()}
        y0 = [gather(lambda j, r=r: b.gep(y, [b.add(ir.Constant(I64, nb + r),
                                                    b.mul(j, ir.Constant(I64, nb)))]))
              for r in range(nb)]
        _series(V, bs.prog, (S, bs.deg, scalar, inv0), self.order, True, t_series, y0,
                range(nb, 2 * nb))
        for lane, (j, ok) in enumerate(zip(js, valid)):
            with b.if_then(ok) if width > 1 else contextlib.nullcontext():
                at = [b.add(ir.Constant(I64, nb), b.add(b.mul(j, ir.Constant(I64, nb)),
                                                        ir.Constant(I64, r)))
                      for r in range(nb)]
                _store(b, C, cs, at, [[V.lane(v, lane) for v in S[nb + r]]
                                      for r in range(nb)], self.order)
        return None


def _broadcaster(V):
    """A function broadcasting a base value (a double) to ``V``'s type, once each."""
    if V.lanes == 1:
        return lambda v: v
    done: dict[int, object] = {}

    def bcast(v):
        if isinstance(v, ir.Constant):
            return V.const(v.constant)
        key = id(v)
        if key not in done:
            done[key] = (v, V.splat(v))
        return done[key][1]
    return bcast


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
    products = scalar_products(prog)
    for n in range(order):
        for op in ops:
            S[op.out][n] = coefficient(V, op, n, S, deg, scalar, inv0, products)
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
