"""The coefficient function of a decomposed system with the order a run-time argument: orders
``1..order-1`` as one loop over n, each Cauchy sum a loop over only the terms that can be
non-zero (the ABI of :mod:`.llvm`, scalar form; for the high orders of the global series)."""

from __future__ import annotations

from llvmlite import ir

from .irbuild import F64, I64, INF_DEG, counted_loop, degrees, prologue
from .taylor import Program

__all__ = ["emit_loop"]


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

    for op in prog.series_ops:
        r = V.apply0(op, v0(op.a), None if op.b is None else v0(op.b))
        val0[op.out] = r
        store(r, op.out, c0)
    with b.if_then(b.icmp_signed(">", order, c0)):
        for i, d in enumerate(prog.derivative):
            store(v0(d), i, c1)  # y_i[1] = f_i[0] / 1

    def order_pass(n, _acc):
        """Every slot's coefficient n, then the state's n + 1."""
        nf = b.sitofp(n, F64, name="nf")
        store(b.select(b.icmp_signed("==", n, c1), one, zero), prog.time_slot, n)

        for op in prog.series_ops:
            store(_loop_coefficient(fn, V, op, n, nf, load, scalar, deg, val0), op.out, n)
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


def _loop_coefficient(fn, V, op, n, nf, load, scalar, deg: list, val0: dict):
    """Coefficient ``n`` (an i64 value; ``nf`` as a double) of the slot ``op`` makes, from the
    coefficients ``load(slot, j)`` of the slots before it and of its own lower orders, as an
    IR value (``val0``: the order-0 values)."""
    b = V.b
    kind, a, bb, out = op.kind, op.a, op.b, op.out
    zero = V.const(0.0)
    c0, c1 = ir.Constant(I64, 0), ir.Constant(I64, 1)

    def coef(o):
        return load(o[1], n) if o[0] == "s" else zero

    def cauchy(lo, hi, term):
        """sum_{j=lo}^{hi} term(j) for i64 bounds (inclusive); 0 if empty."""
        return counted_loop(b, fn, lo, b.add(hi, c1), lambda j, acc: b.fadd(acc, term(j)),
                             zero)

    def imin(x, y_):
        return b.select(b.icmp_signed("<", x, y_), x, y_)

    def imax(x, y_):
        return b.select(b.icmp_signed(">", x, y_), x, y_)

    def bound(d):
        return ir.Constant(I64, d)

    if kind == "add":
        r = b.fadd(coef(a), coef(bb))
    elif kind == "sub":
        r = b.fsub(coef(a), coef(bb))
    elif kind == "neg":
        r = b.fneg(coef(a))
    elif kind == "mul":
        if a[0] != "s":
            r = b.fmul(scalar(a), load(bb[1], n))
        elif bb[0] != "s":
            r = b.fmul(load(a[1], n), scalar(bb))
        else:
            da, db = deg[a[1]], deg[bb[1]]
            lo = imax(c0, b.sub(n, bound(db))) if db < INF_DEG else c0
            hi = imin(n, bound(da)) if da < INF_DEG else n
            r = cauchy(lo, hi, lambda j, a=a, bb=bb: b.fmul(load(a[1], j),
                                                            load(bb[1], b.sub(n, j))))
    elif kind == "div":
        if bb[0] != "s":
            r = b.fdiv(load(a[1], n), scalar(bb))
        else:
            db = deg[bb[1]]
            hi = imin(n, bound(db)) if db < INF_DEG else n
            s_ = cauchy(c1, hi, lambda j, bb=bb, out=out: b.fmul(load(bb[1], j),
                                                                 load(out, b.sub(n, j))))
            r = b.fdiv(b.fsub(coef(a), s_), val0[bb[1]])
    elif kind == "exp":
        da = deg[a[1]]
        hi = imin(n, bound(da)) if da < INF_DEG else n
        s_ = cauchy(c1, hi, lambda j, a=a, out=out: b.fmul(
            b.fmul(b.sitofp(j, F64), load(a[1], j)), load(out, b.sub(n, j))))
        r = b.fdiv(s_, nf)
    elif kind == "sqrt":
        s_ = cauchy(c1, b.sub(n, c1), lambda j, out=out: b.fmul(load(out, j),
                                                                load(out, b.sub(n, j))))
        r = b.fdiv(b.fsub(load(a[1], n), s_), b.fmul(V.const(2.0), val0[out]))
    elif kind == "pow":
        k = V.const(op.k)

        def term(j, a=a, out=out, k=k):
            w = b.fsub(b.fmul(k, b.sitofp(b.sub(n, j), F64)), b.sitofp(j, F64))
            return b.fmul(b.fmul(w, load(a[1], b.sub(n, j))), load(out, j))
        s_ = cauchy(c0, b.sub(n, c1), term)
        r = b.fdiv(s_, b.fmul(nf, val0[a[1]]))
    else:  # pragma: no cover
        raise ValueError(kind)
    return r
