"""The coefficient function of a decomposed system with the order a run-time argument: orders
``1..order-1`` as one loop over n, each Cauchy sum a loop over only the terms that can be
non-zero (the ABI of :mod:`.llvm`, scalar form; for the high orders of the global series)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

from llvmlite import ir

from .irbuild import F64, I64, INF_DEG, Values, counted_loop, degrees, prologue
from .taylor import Program

__all__ = ["emit_loop", "order_context", "loop_coefficient"]


def emit_loop(prog: Program, name: str = "taylor") -> str:
    """The LLVM IR (text) of the coefficient function of ``prog`` with the order a run-time
    argument (scalar form): orders ``1..order-1`` as one loop over n whose Cauchy sums run
    only over the terms that can be non-zero (each slot's polynomial degree is tracked).
    Slower to run than :func:`emit`, and as fast to compile at any order: for the high orders
    of the global series."""
    mod, fn, b, V, scalar = prologue(prog, name, 1)
    t_k, y, order, prm, C, cs, W, ws = fn.args
    zero, one = V.const(0.0), V.const(1.0)
    c0, c1 = ir.Constant(I64, 0), ir.Constant(I64, 1)
    stride = b.add(order, c1, name="stride")
    S = b.alloca(F64, b.mul(ir.Constant(I64, prog.nseries), stride), name="S")
    deg = degrees(prog)
    row_base = [b.mul(ir.Constant(I64, slot), stride) for slot in range(prog.nseries)]

    def addr(slot, idx):
        return b.gep(S, [b.add(row_base[slot], idx)])

    def load(slot, idx):
        return b.load(addr(slot, idx))

    def store(v, slot, idx):
        b.store(v, addr(slot, idx))

    for i in range(prog.nstate):
        store(b.load(b.gep(y, [ir.Constant(I64, i)])), i, c0)
    store(t_k, prog.time_slot, c0)
    val0: dict[int, object] = {i: load(i, c0) for i in range(prog.nstate)}
    val0[prog.time_slot] = t_k

    def v0(o):
        return val0[o[1]] if o[0] == "s" else scalar(o)

    for op in prog.series_ops:  # (the b of a sine or cosine is its partner: not an operand)
        r = V.apply0(op, v0(op.a), None if op.b is None or op.kind in _PAIRED else v0(op.b))
        val0[op.out] = r
        store(r, op.out, c0)
    with b.if_then(b.icmp_signed(">", order, c0)):
        for i, d in enumerate(prog.derivative):
            store(v0(d), i, c1)  # y_i[1] = f_i[0] / 1

    def order_pass(n, _acc):
        """Every slot's coefficient n, then the state's n + 1."""
        nf = b.sitofp(n, F64, name="nf")
        store(b.select(b.icmp_signed("==", n, c1), one, zero), prog.time_slot, n)

        at = _Order(fn, V, n, nf, load, scalar, deg, val0)
        for op in prog.series_ops:
            store(loop_coefficient(at, op), op.out, n)
        n1 = b.add(n, c1)
        inv = b.fdiv(one, b.sitofp(n1, F64))
        for i, d in enumerate(prog.derivative):
            dn = load(d[1], n) if d[0] == "s" else zero
            store(b.fmul(dn, inv), i, n1)

    counted_loop(b, fn, c1, order, order_pass)
    # copy out: the state rows 0..order, the outputs 0..order-1
    copies = [(i, C, b.mul(ir.Constant(I64, i), cs), stride) for i in range(prog.nstate)]
    copies += [(slot[1], W, b.mul(ir.Constant(I64, row), ws), order)
               for row, slot in zip(prog.system.output_rows, prog.outputs) if slot[0] == "s"]
    for slot, dest, base, count in copies:
        def copy(j, _acc, slot=slot, dest=dest, base=base):
            b.store(load(slot, j), b.gep(dest, [b.add(base, j)]))
        counted_loop(b, fn, c0, count, copy)
    b.ret_void()
    return str(mod)


_PAIRED = ("sin", "cos")


@dataclass(frozen=True)
class _Order:
    """What the coefficients of one order ``n`` (an i64 value; ``nf`` as a double) are emitted
    from: the function and its value builder, ``load(slot, j)`` (the coefficients of the slots
    before and of a slot's own lower orders), ``scalar(operand)``, the polynomial degree of
    every slot and ``val0`` (the order-0 values)."""

    fn: ir.Function
    V: Values
    n: ir.Value
    nf: ir.Value
    load: Callable
    scalar: Callable
    deg: list
    val0: dict

    def coef(self, o):
        """Coefficient n of the operand ``o`` (a scalar has none beyond order 0)."""
        return self.load(o[1], self.n) if o[0] == "s" else self.V.const(0.0)

    def cauchy(self, lo, hi, term):
        """sum_{j=lo}^{hi} term(j) for i64 bounds (inclusive); 0 if empty."""
        b = self.V.b
        return counted_loop(b, self.fn, lo, b.add(hi, ir.Constant(I64, 1)),
                            lambda j, acc: b.fadd(acc, term(j)), self.V.const(0.0))

    def top(self, slot: int):
        """``min(n, degree of slot)``: the last j whose coefficient of ``slot`` can be non-zero."""
        d, b = self.deg[slot], self.V.b
        if d >= INF_DEG:
            return self.n
        return b.select(b.icmp_signed("<", self.n, ir.Constant(I64, d)), self.n,
                        ir.Constant(I64, d))

    def bottom(self, slot: int):
        """``max(0, n - degree of slot)``: the first j with coefficient ``n - j`` of ``slot``
        possibly non-zero."""
        d, b = self.deg[slot], self.V.b
        c0 = ir.Constant(I64, 0)
        if d >= INF_DEG:
            return c0
        x = b.sub(self.n, ir.Constant(I64, d))
        return b.select(b.icmp_signed(">", c0, x), c0, x)

    def product(self, x: int, y: int, lo):
        """``sum_{j=lo}^{top(x)} x_j y_{n-j}`` (series slots ``x``, ``y``)."""
        b, n = self.V.b, self.n
        return self.cauchy(lo, self.top(x),
                           lambda j: b.fmul(self.load(x, j), self.load(y, b.sub(n, j))))


class _Leading(dict):
    """The order-0 coefficient of a slot, loaded where first asked for (for a function that
    keeps them in memory only: :mod:`.compact`)."""

    def __init__(self, load: Callable):
        super().__init__()
        self._load = load

    def __missing__(self, slot: int):
        v = self[slot] = self._load(slot, ir.Constant(I64, 0))
        return v


def order_context(fn: ir.Function, V: Values, n: tuple, load: Callable, scalar: Callable,
                  deg: list) -> _Order:
    """What :func:`loop_coefficient` emits coefficient ``n = (the order, as a double)`` from,
    in a function that keeps every coefficient in memory (``load(slot, j)``): the order-0
    coefficients loaded from it where a formula needs them."""
    return _Order(fn, V, n[0], n[1], load, scalar, deg, _Leading(load))


def loop_coefficient(at: _Order, op):
    """Coefficient ``n`` of the slot ``op`` makes (:class:`_Order`), as an IR value."""
    b, V, n, load = at.V.b, at.V, at.n, at.load
    kind, a, bb, out = op.kind, op.a, op.b, op.out
    c1 = ir.Constant(I64, 1)
    if kind in ("add", "sub"):
        return (b.fadd if kind == "add" else b.fsub)(at.coef(a), at.coef(bb))
    if kind == "neg":
        return b.fneg(at.coef(a))
    if kind == "mul":
        if a[0] != "s":
            return b.fmul(at.scalar(a), load(bb[1], n))
        if bb[0] != "s":
            return b.fmul(load(a[1], n), at.scalar(bb))
        return at.product(a[1], bb[1], at.bottom(bb[1]))
    if kind == "div":
        if bb[0] != "s":
            return b.fdiv(load(a[1], n), at.scalar(bb))
        s_ = at.product(bb[1], out, c1)
        return b.fdiv(b.fsub(at.coef(a), s_), at.val0[bb[1]])
    if kind in ("exp",) + _PAIRED:  # c_n = (1/n) sum j a_j p_{n-j}: p itself, or the partner
        p = out if kind == "exp" else bb[1]
        s_ = at.cauchy(c1, at.top(a[1]), lambda j: b.fmul(
            b.fmul(b.sitofp(j, F64), load(a[1], j)), load(p, b.sub(n, j))))
        return b.fdiv(b.fneg(s_) if kind == "cos" else s_, at.nf)
    if kind == "log":  # c_n = (a_n - (1/n) sum_{j=1}^{n-1} j c_j a_{n-j}) / a_0
        s_ = at.cauchy(c1, b.sub(n, c1), lambda j: b.fmul(
            b.fmul(b.sitofp(j, F64), load(out, j)), load(a[1], b.sub(n, j))))
        return b.fdiv(b.fsub(load(a[1], n), b.fdiv(s_, at.nf)), at.val0[a[1]])
    if kind == "sqrt":
        s_ = at.cauchy(c1, b.sub(n, c1), lambda j: b.fmul(load(out, j),
                                                          load(out, b.sub(n, j))))
        return b.fdiv(b.fsub(load(a[1], n), s_), b.fmul(V.const(2.0), at.val0[out]))
    if kind == "pow":
        k = V.const(op.k)

        def term(j):
            w = b.fsub(b.fmul(k, b.sitofp(b.sub(n, j), F64)), b.sitofp(j, F64))
            return b.fmul(b.fmul(w, load(a[1], b.sub(n, j))), load(out, j))
        s_ = at.cauchy(ir.Constant(I64, 0), b.sub(n, c1), term)
        return b.fdiv(s_, b.fmul(at.nf, at.val0[a[1]]))
    raise ValueError(kind)  # pragma: no cover
