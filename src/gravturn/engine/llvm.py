"""The Taylor-coefficient program of :mod:`.taylor` as LLVM IR, compiled by llvmlite.

The generated function has the C signature::

    void taylor(double t_k, const double *y, const double *prm, int64_t order, double *S)

and writes the normalised coefficients ``0..order`` of every series slot into ``S`` (row
``slot``, stride ``order + 1``; rows ``0..nstate-1`` are the state).  The order and every
parameter are run-time inputs: one compilation serves every tolerance and every case.  The
arithmetic is plain IEEE (no fast-math: no reassociation, so results do not depend on how a
caller batches them).  Order 0 is emitted as straight-line code; orders ``1..order-1`` as one
loop over n whose Cauchy sums run only over the terms that can be non-zero (each slot's
polynomial degree is tracked: t is of degree 1, ``m0 - c t`` too, so ``du/dt = F / m`` costs
one term per order, not n).
"""

from __future__ import annotations

import ctypes
import threading
import time as _time
from dataclasses import dataclass

from llvmlite import binding as llb
from llvmlite import ir

from .taylor import Op, Program

__all__ = ["emit", "compile_program", "Compiled"]

_F64 = ir.DoubleType()
_I64 = ir.IntType(64)
_PTR = _F64.as_pointer()
_INF_DEG = 1 << 30

_LOCK = threading.Lock()
_TARGET: list = []


def _target_machine():
    """A new target machine for the host (an MCJIT engine takes ownership of the one it is
    given and frees it with itself, so none is shared)."""
    with _LOCK:
        if not _TARGET:
            llb.initialize_native_target()
            llb.initialize_native_asmprinter()
            _TARGET.append(llb.Target.from_default_triple())
    return _TARGET[0].create_target_machine(opt=3, jit=True)


def degrees(prog: Program) -> list[int]:
    """The polynomial degree of every series slot (``_INF_DEG`` for a true series)."""
    deg = [_INF_DEG] * prog.nseries
    deg[prog.time_slot] = 1

    def d(o):
        return deg[o[1]] if o[0] == "s" else 0

    for op in prog.series_ops:
        if op.kind in ("add", "sub"):
            r = max(d(op.a), d(op.b))
        elif op.kind == "neg":
            r = d(op.a)
        elif op.kind == "mul":
            r = min(_INF_DEG, d(op.a) + d(op.b))
        elif op.kind == "div":
            r = d(op.a) if op.b[0] != "s" else _INF_DEG
        else:
            r = _INF_DEG
        deg[op.out] = r
    return deg


def _begin(prog: Program, name: str, module: str):
    """The function ``name`` of a new module, its entry builder, its arguments, the math
    intrinsics, and the scalar slots (parameters loaded once, parameter-only subexpressions
    computed once): what both emitters start with."""
    mod = ir.Module(name=module)
    fnty = ir.FunctionType(ir.VoidType(), [_F64, _PTR, _PTR, _I64, _PTR])
    fn = ir.Function(mod, fnty, name=name)
    for a, nm in zip(fn.args, ("t_k", "y", "prm", "order", "S")):
        a.name = nm
    for a in (fn.args[1], fn.args[2], fn.args[4]):
        a.add_attribute("noalias")
    intr = tuple(mod.declare_intrinsic(f"llvm.{f}", [_F64]) for f in ("exp", "sqrt", "pow"))
    b = ir.IRBuilder(fn.append_basic_block("entry"))
    prm = fn.args[2]
    params = [b.load(b.gep(prm, [ir.Constant(_I64, i)]), name=f"p_{p}")
              for i, p in enumerate(prog.system.params)]
    K: list = []

    def scalar(o):
        kind, v = o
        if kind == "c":
            return ir.Constant(_F64, v)
        return params[v] if kind == "p" else K[v]

    for op in prog.scalar_ops:
        K.append(_apply0(b, op, scalar(op.a), None if op.b is None else scalar(op.b), *intr))
    return mod, fn, b, intr, scalar


def emit(prog: Program, name: str = "taylor") -> str:
    """The LLVM IR (text) of the coefficient function of ``prog``."""
    mod, fn, b, (exp, sqrt, pow_), scalar = _begin(prog, name, f"gravturn_{name}")
    t_k, y, prm, order, S = fn.args
    zero, one = ir.Constant(_F64, 0.0), ir.Constant(_F64, 1.0)
    stride = b.add(order, ir.Constant(_I64, 1), name="stride")
    deg = degrees(prog)

    row_base = [b.mul(ir.Constant(_I64, s), stride) for s in range(prog.nseries)]

    def addr(slot, idx):
        return b.gep(S, [b.add(row_base[slot], idx)])

    def load(slot, idx):
        return b.load(addr(slot, idx))

    def store(v, slot, idx):
        b.store(v, addr(slot, idx))

    c0 = ir.Constant(_I64, 0)
    # order 0: the state, t_k, then every slot
    for i in range(prog.nstate):
        store(b.load(b.gep(y, [ir.Constant(_I64, i)])), i, c0)
    store(t_k, prog.time_slot, c0)
    val0: dict[int, object] = {i: load(i, c0) for i in range(prog.nstate)}
    val0[prog.time_slot] = t_k

    def v0(o):
        return val0[o[1]] if o[0] == "s" else scalar(o)

    for op in prog.series_ops:
        r = _apply0(b, op, v0(op.a), None if op.b is None else v0(op.b), exp, sqrt, pow_)
        val0[op.out] = r
        store(r, op.out, c0)
    c1 = ir.Constant(_I64, 1)
    has_next = b.icmp_signed(">", order, c0)
    with b.if_then(has_next):
        for i, d in enumerate(prog.derivative):
            store(v0(d), i, c1)  # y_i[1] = f_i[0] / 1

    # orders 1 .. order - 1
    pre = b.block
    head = fn.append_basic_block("order_head")
    body = fn.append_basic_block("order_body")
    done = fn.append_basic_block("done")
    b.branch(head)
    b.position_at_end(head)
    n = b.phi(_I64, name="n")
    n.add_incoming(c1, pre)
    b.cbranch(b.icmp_signed("<", n, order), body, done)
    b.position_at_end(body)
    nf = b.sitofp(n, _F64, name="nf")
    b.store(ir.Constant(_F64, 1.0), addr(prog.time_slot, c1))  # t: c_1 = 1, c_n = 0 beyond
    tval = b.select(b.icmp_signed("==", n, c1), one, zero)
    store(tval, prog.time_slot, n)

    def coef(o):
        if o[0] == "s":
            return load(o[1], n)
        return zero  # a scalar has no term of order n >= 1

    def cauchy(lo, hi, term):
        """sum_{j=lo}^{hi} term(j) for i64 bounds (inclusive); 0 if empty."""
        acc_pre = b.block
        lh = fn.append_basic_block("sum_head")
        lb = fn.append_basic_block("sum_body")
        le = fn.append_basic_block("sum_end")
        b.branch(lh)
        b.position_at_end(lh)
        j = b.phi(_I64)
        acc = b.phi(_F64)
        j.add_incoming(lo, acc_pre)
        acc.add_incoming(zero, acc_pre)
        b.cbranch(b.icmp_signed("<=", j, hi), lb, le)
        b.position_at_end(lb)
        nacc = b.fadd(acc, term(j))
        j.add_incoming(b.add(j, c1), b.block)
        acc.add_incoming(nacc, b.block)
        b.branch(lh)
        b.position_at_end(le)
        return acc

    def imin(x, y_):
        return b.select(b.icmp_signed("<", x, y_), x, y_)

    def imax(x, y_):
        return b.select(b.icmp_signed(">", x, y_), x, y_)

    def kconst(v):
        return ir.Constant(_I64, v)

    for op in prog.series_ops:
        kind, a, bb, out = op.kind, op.a, op.b, op.out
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
                lo = imax(c0, b.sub(n, kconst(db))) if db < _INF_DEG else c0
                hi = imin(n, kconst(da)) if da < _INF_DEG else n
                r = cauchy(lo, hi, lambda j, a=a, bb=bb: b.fmul(load(a[1], j),
                                                                load(bb[1], b.sub(n, j))))
        elif kind == "div":
            if bb[0] != "s":
                r = b.fdiv(load(a[1], n), scalar(bb))
            else:
                db = deg[bb[1]]
                hi = imin(n, kconst(db)) if db < _INF_DEG else n
                s_ = cauchy(c1, hi, lambda j, bb=bb, out=out: b.fmul(load(bb[1], j),
                                                                     load(out, b.sub(n, j))))
                r = b.fdiv(b.fsub(coef(a), s_), val0[bb[1]])
        elif kind == "exp":
            da = deg[a[1]]
            hi = imin(n, kconst(da)) if da < _INF_DEG else n
            s_ = cauchy(c1, hi, lambda j, a=a, out=out: b.fmul(
                b.fmul(b.sitofp(j, _F64), load(a[1], j)), load(out, b.sub(n, j))))
            r = b.fdiv(s_, nf)
        elif kind == "sqrt":
            s_ = cauchy(c1, b.sub(n, c1), lambda j, out=out: b.fmul(load(out, j),
                                                                    load(out, b.sub(n, j))))
            r = b.fdiv(b.fsub(load(a[1], n), s_), b.fmul(ir.Constant(_F64, 2.0), val0[out]))
        elif kind == "pow":
            k = ir.Constant(_F64, op.k)

            def term(j, a=a, out=out, k=k):
                w = b.fsub(b.fmul(k, b.sitofp(b.sub(n, j), _F64)), b.sitofp(j, _F64))
                return b.fmul(b.fmul(w, load(a[1], b.sub(n, j))), load(out, j))
            s_ = cauchy(c0, b.sub(n, c1), term)
            r = b.fdiv(s_, b.fmul(nf, val0[a[1]]))
        else:  # pragma: no cover
            raise ValueError(kind)
        store(r, out, n)
    n1 = b.add(n, c1)
    inv = b.fdiv(one, b.sitofp(n1, _F64))
    for i, d in enumerate(prog.derivative):
        dn = load(d[1], n) if d[0] == "s" else zero
        store(b.fmul(dn, inv), i, n1)
    n.add_incoming(n1, b.block)
    b.branch(head)
    b.position_at_end(done)
    b.ret_void()
    return str(mod)


def _apply0(b, op: Op, a, c, exp, sqrt, pow_):
    """Order-0 (plain value) form of an operation."""
    kind = op.kind
    if kind == "add":
        return b.fadd(a, c)
    if kind == "sub":
        return b.fsub(a, c)
    if kind == "mul":
        return b.fmul(a, c)
    if kind == "div":
        return b.fdiv(a, c)
    if kind == "neg":
        return b.fneg(a)
    if kind == "exp":
        return b.call(exp, [a])
    if kind == "sqrt":
        return b.call(sqrt, [a])
    if kind == "pow":
        return b.call(pow_, [a, ir.Constant(_F64, op.k)])
    raise ValueError(kind)  # pragma: no cover


@dataclass
class Compiled:
    """A compiled coefficient function: ``address`` (for numba or ctypes callers),
    ``cfunc`` (a ctypes function), and the seconds the compilation took."""

    program: Program
    address: int
    cfunc: object
    seconds: float
    engine: object  # keeps the machine code alive

    def coefficients(self, t_k: float, y, prm, order: int):
        """Coefficients as a numpy array ``(nseries, order + 1)`` (a ctypes call)."""
        import numpy as np
        y = np.ascontiguousarray(y, dtype=np.float64)
        prm = np.ascontiguousarray(prm, dtype=np.float64)
        S = np.zeros((self.program.nseries, order + 1))
        p = ctypes.POINTER(ctypes.c_double)
        self.cfunc(float(t_k), y.ctypes.data_as(p), prm.ctypes.data_as(p), int(order),
                   S.ctypes.data_as(p))
        return S


def compile_program(prog: Program, name: str = "taylor", *, order: int | None = None) -> Compiled:
    """Generate, optimise (LLVM -O3) and JIT-compile the coefficient function of ``prog``:
    the order a run-time argument (:func:`emit`), or fixed and unrolled (``order=N``,
    :func:`emit_unrolled`)."""
    t0 = _time.perf_counter()
    tm = _target_machine()
    text = emit(prog, name) if order is None else emit_unrolled(prog, order, name)
    mod = llb.parse_assembly(text)
    mod.verify()
    pto = llb.create_pipeline_tuning_options(speed_level=3)
    pb = llb.create_pass_builder(tm, pto)
    pb.getModulePassManager().run(mod, pb)
    engine = llb.create_mcjit_compiler(mod, _target_machine())
    engine.finalize_object()
    address = engine.get_function_address(name)
    p = ctypes.POINTER(ctypes.c_double)
    cfunc = ctypes.CFUNCTYPE(None, ctypes.c_double, p, p, ctypes.c_int64, p)(address)
    return Compiled(prog, address, cfunc, _time.perf_counter() - t0, engine)


def emit_unrolled(prog: Program, order: int, name: str = "taylor") -> str:
    """The coefficient function for one fixed ``order``, every order and every Cauchy sum
    unrolled into straight-line SSA code (only the state rows are written to ``S``; its
    ``order`` argument must equal ``order``).  Longer to compile than :func:`emit`, faster
    to run; the terms are summed in the same order, so both give the same numbers."""
    mod, fn, b, (exp, sqrt, pow_), scalar = _begin(prog, name, f"gravturn_{name}_o{order}")
    t_k, y, prm, _order, S = fn.args
    zero, one = ir.Constant(_F64, 0.0), ir.Constant(_F64, 1.0)
    deg = degrees(prog)
    V: list[list] = [[None] * (order + 1) for _ in range(prog.nseries)]
    for i in range(prog.nstate):
        V[i][0] = b.load(b.gep(y, [ir.Constant(_I64, i)]))
    ts = prog.time_slot
    V[ts] = [t_k, one] + [zero] * (order - 1) if order >= 1 else [t_k]

    def c(o, n):
        if o[0] == "s":
            return V[o[1]][n]
        return scalar(o) if n == 0 else zero

    def total(terms):
        acc = None
        for t in terms:
            acc = t if acc is None else b.fadd(acc, t)
        return zero if acc is None else acc

    for n in range(order):
        for op in prog.series_ops:
            kind, a, bb, out = op.kind, op.a, op.b, op.out
            if n == 0:
                r = _apply0(b, op, c(a, 0), None if bb is None else c(bb, 0), exp, sqrt, pow_)
            elif kind == "add":
                r = b.fadd(c(a, n), c(bb, n))
            elif kind == "sub":
                r = b.fsub(c(a, n), c(bb, n))
            elif kind == "neg":
                r = b.fneg(c(a, n))
            elif kind == "mul":
                if a[0] != "s":
                    r = b.fmul(scalar(a), V[bb[1]][n])
                elif bb[0] != "s":
                    r = b.fmul(V[a[1]][n], scalar(bb))
                else:
                    lo, hi = max(0, n - deg[bb[1]]), min(n, deg[a[1]])
                    r = b.fadd(zero, total(b.fmul(V[a[1]][j], V[bb[1]][n - j])
                                           for j in range(lo, hi + 1)))
            elif kind == "div":
                if bb[0] != "s":
                    r = b.fdiv(V[a[1]][n], scalar(bb))
                else:
                    hi = min(n, deg[bb[1]])
                    s_ = b.fadd(zero, total(b.fmul(V[bb[1]][j], V[out][n - j])
                                            for j in range(1, hi + 1)))
                    r = b.fdiv(b.fsub(c(a, n), s_), V[bb[1]][0])
            elif kind == "exp":
                hi = min(n, deg[a[1]])
                s_ = b.fadd(zero, total(b.fmul(b.fmul(ir.Constant(_F64, float(j)), V[a[1]][j]),
                                               V[out][n - j]) for j in range(1, hi + 1)))
                r = b.fdiv(s_, ir.Constant(_F64, float(n)))
            elif kind == "sqrt":
                s_ = b.fadd(zero, total(b.fmul(V[out][j], V[out][n - j]) for j in range(1, n)))
                r = b.fdiv(b.fsub(V[a[1]][n], s_),
                           b.fmul(ir.Constant(_F64, 2.0), V[out][0]))
            elif kind == "pow":
                s_ = b.fadd(zero, total(
                    b.fmul(b.fmul(ir.Constant(_F64, op.k * (n - j) - j), V[a[1]][n - j]),
                           V[out][j]) for j in range(n)))
                r = b.fdiv(s_, b.fmul(ir.Constant(_F64, float(n)), V[a[1]][0]))
            else:  # pragma: no cover
                raise ValueError(kind)
            V[out][n] = r
        inv = ir.Constant(_F64, 1.0 / (n + 1))
        for i, d in enumerate(prog.derivative):
            V[i][n + 1] = b.fmul(c(d, n), inv)
    for i in range(prog.nstate):
        for n in range(order + 1):
            b.store(V[i][n], b.gep(S, [ir.Constant(_I64, i * (order + 1) + n)]))
    b.ret_void()
    return str(mod)
