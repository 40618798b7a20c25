"""The Taylor-coefficient program of :mod:`.taylor` as LLVM IR, compiled by llvmlite.

One generated function per system and order, every order and every Cauchy sum unrolled into
straight-line SSA code (only the rows a caller reads touch memory), or one for every order
with the order a loop (:func:`emit_loop`, for the high orders of a global series).  Its C
signature::

    void f(double t_k, const double *y, int64_t order, const double *prm,
           double *C, int64_t c_stride, double *W, int64_t w_stride)

writes the normalised coefficients ``0..order`` of state variable ``i`` to
``C[i * c_stride + n]`` and those of the system's output ``r`` (:attr:`.taylor.System.outputs`)
to ``W[row_r * w_stride + n]``; parameter ``j`` is read from ``prm[slot_j]``
(:attr:`.taylor.System.slots`), so that a kernel reads a packed parameter vector as it is.
An unrolled function's ``order`` must be the order it was generated for.

The *lane* form (``lanes=L``) computes ``L`` expansions at once, one per SIMD lane::

    void f(const double *t_k, const double *Y, int64_t order, const double *prm,
           double *CT, int64_t c_stride, double *WT, int64_t w_stride)

with ``t_k[l]``, ``Y[l * nstate + i]`` and the lane-minor outputs
``CT[i * c_stride + n * L + l]``, ``WT[row * w_stride + n * L + l]``; the parameters are
shared.  Each vector operation is, lane by lane, the scalar function's operation, so a lane
gives the numbers of the scalar kernel (``exp`` and ``sqrt`` per lane).

The arithmetic is plain IEEE (no fast-math: nothing is reassociated or contracted); sums are
balanced trees (a left-to-right chain waits one addition latency per term), with the terms
that involve the coefficient of the order being computed added last.
"""

from __future__ import annotations

import ctypes
import hashlib
import os
import threading
import time as _time
from dataclasses import dataclass

from llvmlite import binding as llb
from llvmlite import ir

from .taylor import Op, Program

__all__ = ["emit", "emit_loop", "compile_program", "Compiled", "SIGNATURE"]

_F64 = ir.DoubleType()
_I64 = ir.IntType(64)
_PTR = _F64.as_pointer()
_INF_DEG = 1 << 30

_LOCK = threading.Lock()
_TARGET: list = []

#: The ctypes prototype of a generated function (both forms).
SIGNATURE = ctypes.CFUNCTYPE(None, ctypes.c_double, ctypes.POINTER(ctypes.c_double),
                             ctypes.c_int64, ctypes.POINTER(ctypes.c_double),
                             ctypes.POINTER(ctypes.c_double), ctypes.c_int64,
                             ctypes.POINTER(ctypes.c_double), ctypes.c_int64)


def _target_machine():
    """A new target machine for the host (an MCJIT engine takes ownership of the one it is
    given and frees it with itself, so none is shared)."""
    with _LOCK:
        if not _TARGET:
            llb.initialize_native_target()
            llb.initialize_native_asmprinter()
            _TARGET.append(llb.Target.from_default_triple())
    return _TARGET[0].create_target_machine(cpu=llb.get_host_cpu_name(),
                                            features=llb.get_host_cpu_features().flatten(),
                                            opt=3, jit=True)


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


class _Builder:
    """An IR builder for one value type: a double, or a vector of ``lanes`` doubles."""

    def __init__(self, b: ir.IRBuilder, mod: ir.Module, lanes: int):
        self.b, self.lanes = b, lanes
        self.ty = _F64 if lanes == 1 else ir.VectorType(_F64, lanes)
        suffix = "f64" if lanes == 1 else f"v{lanes}f64"
        unary = ir.FunctionType(self.ty, [self.ty])
        self.exp = ir.Function(mod, unary, name=f"llvm.exp.{suffix}")
        self.sqrt = ir.Function(mod, unary, name=f"llvm.sqrt.{suffix}")
        self.pow = ir.Function(mod, ir.FunctionType(self.ty, [self.ty, self.ty]),
                               name=f"llvm.pow.{suffix}")
        self.zero = self.const(0.0)

    def const(self, v: float):
        if self.lanes == 1:
            return ir.Constant(_F64, v)
        return ir.Constant(self.ty, [ir.Constant(_F64, v)] * self.lanes)

    def splat(self, scalar):
        """A scalar double as a value of this type."""
        if self.lanes == 1:
            return scalar
        b = self.b
        v = b.insert_element(ir.Constant(self.ty, ir.Undefined), scalar, ir.Constant(_I64, 0))
        return b.shuffle_vector(v, ir.Constant(self.ty, ir.Undefined),
                                ir.Constant(ir.VectorType(ir.IntType(32), self.lanes),
                                            [ir.Constant(ir.IntType(32), 0)] * self.lanes))

    def total(self, early: list, late: list):
        """``sum(early) + sum(late)``, each a balanced tree (0 if both are empty)."""
        def tree(ts):
            if not ts:
                return None
            if len(ts) == 1:
                return ts[0]
            h = len(ts) // 2
            return self.b.fadd(tree(ts[:h]), tree(ts[h:]))
        a, c = tree(early), tree(late)
        if a is None:
            return self.zero if c is None else c
        return a if c is None else self.b.fadd(a, c)

    def apply0(self, op: Op, a, c):
        """Order-0 (plain value) form of an operation."""
        b = self.b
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
            return b.call(self.exp, [a])
        if kind == "sqrt":
            return b.call(self.sqrt, [a])
        if kind == "pow":
            return b.call(self.pow, [a, self.const(op.k)])
        raise ValueError(kind)  # pragma: no cover


def _prologue(prog: Program, name: str, lanes: int):
    """A module with the function ``name`` of the ABI, its entry builder, the value builder,
    and the scalar slots (parameters loaded once, parameter-only subexpressions computed once):
    what both emitters start with."""
    system = prog.system
    mod = ir.Module(name=f"gravturn_{name}")
    first = _F64 if lanes == 1 else _PTR
    fnty = ir.FunctionType(ir.VoidType(), [first, _PTR, _I64, _PTR, _PTR, _I64, _PTR, _I64])
    fn = ir.Function(mod, fnty, name=name)
    for a, nm in zip(fn.args, ("t_k", "y", "order", "prm", "C", "c_stride", "W", "w_stride")):
        a.name = nm
    t_arg, y, _order, prm, C, cs, W, ws = fn.args
    for a in (y, prm, C, W) + ((t_arg,) if lanes > 1 else ()):
        a.add_attribute("noalias")
    b = ir.IRBuilder(fn.append_basic_block("entry"))
    V = _Builder(b, mod, lanes)
    slots = system.slots or tuple(range(len(system.params)))
    params = [V.splat(b.load(b.gep(prm, [ir.Constant(_I64, s)]), name=f"p_{p}"))
              for s, p in zip(slots, system.params)]
    K: list = []

    def scalar(o):
        kind, v = o
        if kind == "c":
            return V.const(v)
        return params[v] if kind == "p" else K[v]

    for op in prog.scalar_ops:
        K.append(V.apply0(op, scalar(op.a), None if op.b is None else scalar(op.b)))
    return mod, fn, b, V, scalar


def emit(prog: Program, order: int, name: str = "taylor", lanes: int = 1) -> str:
    """The LLVM IR (text) of the coefficient function of ``prog`` at ``order``, unrolled
    (module docstring; ``lanes > 1``: the lane form)."""
    if order < 1:
        raise ValueError("order must be at least 1")
    system = prog.system
    mod, fn, b, V, scalar = _prologue(prog, name, lanes)
    t_arg, y, _order, prm, C, cs, W, ws = fn.args
    vec_ptr = V.ty.as_pointer()

    def load_vec(ptr, index):
        p = b.gep(ptr, [index])
        return b.load(p) if lanes == 1 else b.load(b.bitcast(p, vec_ptr), align=8)

    def store_vec(val, ptr, index):
        p = b.gep(ptr, [index])
        if lanes == 1:
            b.store(val, p)
        else:
            b.store(val, b.bitcast(p, vec_ptr), align=8)

    one = V.const(1.0)
    deg = degrees(prog)
    nst = prog.nstate
    S: list[list] = [[None] * (order + 1) for _ in range(prog.nseries)]
    if lanes == 1:
        for i in range(nst):
            S[i][0] = b.load(b.gep(y, [ir.Constant(_I64, i)]))
        tk = t_arg
    else:  # Y[l * nstate + i]: gather each state variable's lanes
        for i in range(nst):
            v = ir.Constant(V.ty, ir.Undefined)
            for lane in range(lanes):
                x = b.load(b.gep(y, [ir.Constant(_I64, lane * nst + i)]))
                v = b.insert_element(v, x, ir.Constant(_I64, lane))
            S[i][0] = v
        tk = load_vec(t_arg, ir.Constant(_I64, 0))
    ts = prog.time_slot
    S[ts] = [tk, one] + [V.zero] * (order - 1)

    def c(o, n):
        if o[0] == "s":
            return S[o[1]][n]
        return scalar(o) if n == 0 else V.zero

    inv0: dict[tuple, object] = {}  # 1 / b_0 of each series divisor (0.5 / c_0 of a root), once

    for n in range(order):
        for op in prog.series_ops:
            kind, a, bb, out = op.kind, op.a, op.b, op.out
            if n == 0:
                r = V.apply0(op, c(a, 0), None if bb is None else c(bb, 0))
            elif kind == "add":
                r = b.fadd(c(a, n), c(bb, n))
            elif kind == "sub":
                r = b.fsub(c(a, n), c(bb, n))
            elif kind == "neg":
                r = b.fneg(c(a, n))
            elif kind == "mul":
                if a[0] != "s":
                    r = b.fmul(scalar(a), S[bb[1]][n])
                elif bb[0] != "s":
                    r = b.fmul(S[a[1]][n], scalar(bb))
                else:
                    lo, hi = max(0, n - deg[bb[1]]), min(n, deg[a[1]])
                    js = range(lo, hi + 1)
                    r = V.total([b.fmul(S[a[1]][j], S[bb[1]][n - j]) for j in js if 0 < j < n],
                                [b.fmul(S[a[1]][j], S[bb[1]][n - j]) for j in js
                                 if j in (0, n)])
            elif kind == "div":
                if bb[0] != "s":
                    r = b.fdiv(S[a[1]][n], scalar(bb))
                else:
                    hi = min(n, deg[bb[1]])
                    s_ = V.total([b.fmul(S[bb[1]][j], S[out][n - j]) for j in range(1, hi + 1)],
                                 [])
                    key = ("div", bb[1])
                    if key not in inv0:
                        inv0[key] = b.fdiv(one, S[bb[1]][0])
                    r = b.fmul(b.fsub(c(a, n), s_), inv0[key])
            elif kind == "exp":
                hi = min(n, deg[a[1]])
                terms = [b.fmul(b.fmul(V.const(float(j)), S[a[1]][j]), S[out][n - j])
                         for j in range(1, hi + 1)]
                late = terms[-1:] if hi == n else []
                r = b.fmul(V.total(terms[:len(terms) - len(late)], late), V.const(1.0 / n))
            elif kind == "sqrt":
                s_ = V.total([b.fmul(S[out][j], S[out][n - j]) for j in range(1, n)], [])
                key = ("sqrt", out)
                if key not in inv0:
                    inv0[key] = b.fdiv(V.const(0.5), S[out][0])
                r = b.fmul(b.fsub(S[a[1]][n], s_), inv0[key])
            elif kind == "pow":
                s_ = V.total([b.fmul(b.fmul(V.const(op.k * (n - j) - j), S[a[1]][n - j]),
                                     S[out][j]) for j in range(1, n)],
                             [b.fmul(b.fmul(V.const(op.k * n), S[a[1]][n]), S[out][0])])
                key = ("div", a[1])  # 1 / a_0, as for a divisor
                if key not in inv0:
                    inv0[key] = b.fdiv(one, S[a[1]][0])
                r = b.fmul(b.fmul(s_, V.const(1.0 / n)), inv0[key])
            else:  # pragma: no cover
                raise ValueError(kind)
            S[out][n] = r
        inv = V.const(1.0 / (n + 1))
        for i, d in enumerate(prog.derivative):
            S[i][n + 1] = b.fmul(c(d, n), inv)
    # outputs are defined to orders < order (the last pass computes the operations of order
    # order - 1), which is what the event functions read
    step = ir.Constant(_I64, lanes)
    for i in range(nst):
        base = b.mul(ir.Constant(_I64, i), cs)
        for n in range(order + 1):
            store_vec(S[i][n], C, b.add(base, b.mul(ir.Constant(_I64, n), step)))
    for row, slot in zip(system.output_rows, prog.outputs):
        base = b.mul(ir.Constant(_I64, row), ws)
        for n in range(order):
            store_vec(c(slot, n), W, b.add(base, b.mul(ir.Constant(_I64, n), step)))
    b.ret_void()
    return str(mod)


def _counted_loop(b: ir.IRBuilder, fn: ir.Function, lo, stop, body, acc0=None):
    """``for j in range(lo, stop)`` (i64) around ``body(j, acc)``; with ``acc0`` (a double)
    an accumulator: ``acc = body(j, acc)``, returned at the end."""
    one = ir.Constant(_I64, 1)
    pre = b.block
    head = fn.append_basic_block("loop_head")
    body_bb = fn.append_basic_block("loop_body")
    end = fn.append_basic_block("loop_end")
    b.branch(head)
    b.position_at_end(head)
    j = b.phi(_I64)
    j.add_incoming(lo, pre)
    acc = None
    if acc0 is not None:
        acc = b.phi(_F64)
        acc.add_incoming(acc0, pre)
    b.cbranch(b.icmp_signed("<", j, stop), body_bb, end)
    b.position_at_end(body_bb)
    new = body(j, acc)
    j.add_incoming(b.add(j, one), b.block)
    if acc is not None:
        acc.add_incoming(new, b.block)
    b.branch(head)
    b.position_at_end(end)
    return acc


def emit_loop(prog: Program, name: str = "taylor") -> str:
    """The LLVM IR (text) of the coefficient function of ``prog`` with the order a run-time
    argument (scalar form): orders ``1..order-1`` as one loop over n whose Cauchy sums run
    only over the terms that can be non-zero (each slot's polynomial degree is tracked).
    Slower to run than :func:`emit`, and as fast to compile at any order: for the high orders
    of the global series."""
    mod, fn, b, V, scalar = _prologue(prog, name, 1)
    t_k, y, order, prm, C, cs, W, ws = fn.args
    zero, one = V.const(0.0), V.const(1.0)
    c0, c1 = ir.Constant(_I64, 0), ir.Constant(_I64, 1)
    stride = b.add(order, c1, name="stride")
    S = b.alloca(_F64, b.mul(ir.Constant(_I64, prog.nseries), stride), name="S")
    deg = degrees(prog)
    row_base = [b.mul(ir.Constant(_I64, slot), stride) for slot in range(prog.nseries)]

    def addr(slot, idx):
        return b.gep(S, [b.add(row_base[slot], idx)])

    def load(slot, idx):
        return b.load(addr(slot, idx))

    def store(v, slot, idx):
        b.store(v, addr(slot, idx))

    for i in range(prog.nstate):
        store(b.load(b.gep(y, [ir.Constant(_I64, i)])), i, c0)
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
        nf = b.sitofp(n, _F64, name="nf")
        store(b.select(b.icmp_signed("==", n, c1), one, zero), prog.time_slot, n)

        def coef(o):
            return load(o[1], n) if o[0] == "s" else zero

        def cauchy(lo, hi, term):
            """sum_{j=lo}^{hi} term(j) for i64 bounds (inclusive); 0 if empty."""
            return _counted_loop(b, fn, lo, b.add(hi, c1), lambda j, acc: b.fadd(acc, term(j)),
                                 zero)

        def imin(x, y_):
            return b.select(b.icmp_signed("<", x, y_), x, y_)

        def imax(x, y_):
            return b.select(b.icmp_signed(">", x, y_), x, y_)

        def bound(d):
            return ir.Constant(_I64, d)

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
                    lo = imax(c0, b.sub(n, bound(db))) if db < _INF_DEG else c0
                    hi = imin(n, bound(da)) if da < _INF_DEG else n
                    r = cauchy(lo, hi, lambda j, a=a, bb=bb: b.fmul(load(a[1], j),
                                                                    load(bb[1], b.sub(n, j))))
            elif kind == "div":
                if bb[0] != "s":
                    r = b.fdiv(load(a[1], n), scalar(bb))
                else:
                    db = deg[bb[1]]
                    hi = imin(n, bound(db)) if db < _INF_DEG else n
                    s_ = cauchy(c1, hi, lambda j, bb=bb, out=out: b.fmul(load(bb[1], j),
                                                                         load(out, b.sub(n, j))))
                    r = b.fdiv(b.fsub(coef(a), s_), val0[bb[1]])
            elif kind == "exp":
                da = deg[a[1]]
                hi = imin(n, bound(da)) if da < _INF_DEG else n
                s_ = cauchy(c1, hi, lambda j, a=a, out=out: b.fmul(
                    b.fmul(b.sitofp(j, _F64), load(a[1], j)), load(out, b.sub(n, j))))
                r = b.fdiv(s_, nf)
            elif kind == "sqrt":
                s_ = cauchy(c1, b.sub(n, c1), lambda j, out=out: b.fmul(load(out, j),
                                                                        load(out, b.sub(n, j))))
                r = b.fdiv(b.fsub(load(a[1], n), s_), b.fmul(V.const(2.0), val0[out]))
            elif kind == "pow":
                k = V.const(op.k)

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

    _counted_loop(b, fn, c1, order, order_pass)
    # copy out: the state rows 0..order, the outputs 0..order-1
    copies = [(i, C, b.mul(ir.Constant(_I64, i), cs), stride) for i in range(prog.nstate)]
    copies += [(slot[1], W, b.mul(ir.Constant(_I64, row), ws), order)
               for row, slot in zip(prog.system.output_rows, prog.outputs) if slot[0] == "s"]
    for slot, dest, base, count in copies:
        def copy(j, _acc, slot=slot, dest=dest, base=base):
            b.store(load(slot, j), b.gep(dest, [b.add(base, j)]))
        _counted_loop(b, fn, c0, count, copy)
    b.ret_void()
    return str(mod)


@dataclass
class Compiled:
    """A compiled coefficient function: ``address`` (for numba or ctypes callers),
    ``cfunc`` (a ctypes function), and the seconds its compilation (or its load from the
    object cache) took."""

    program: Program
    order: int | None  # None: the loop form, any order
    lanes: int
    address: int
    cfunc: object
    seconds: float
    cached: bool
    engine: object  # keeps the machine code alive

    def coefficients(self, t_k: float, y, prm, order: int | None = None):
        """The state's coefficients as a numpy array ``(nstate, order + 1)`` (a ctypes call of
        the scalar form; ``order`` defaults to, and must equal, the compiled one)."""
        C, _ = self.coefficients_and_outputs(t_k, y, prm, order)
        return C

    def coefficients_and_outputs(self, t_k: float, y, prm, order: int | None = None):
        """``(C, W)``: the state rows and the rows ``W[row]`` of the outputs (others zero)."""
        import numpy as np
        if self.lanes != 1:
            raise ValueError("coefficients() calls the scalar form")
        order = self.order if order is None else order
        if self.order is not None and order != self.order:
            raise ValueError(f"this kernel was generated for order {self.order}, not {order}")
        y = np.ascontiguousarray(y, dtype=np.float64)
        prm = np.ascontiguousarray(prm, dtype=np.float64)
        C = np.zeros((self.program.nstate, order + 1))
        rows = self.program.system.output_rows
        W = np.zeros((max(rows, default=-1) + 1, order + 1))
        p = ctypes.POINTER(ctypes.c_double)
        self.cfunc(float(t_k), y.ctypes.data_as(p), order, prm.ctypes.data_as(p),
                   C.ctypes.data_as(p), order + 1, W.ctypes.data_as(p), order + 1)
        return C, W


def _object_cache(directory: str | None, key: str):
    """The (notify, getbuffer) pair of llvmlite's object cache, storing the machine code in
    ``directory/<key>.o`` behind its sha256 (written atomically), and a list that says whether
    it was loaded.  A file whose digest does not match (truncated, damaged) is not loaded: the
    code is compiled again and the file rewritten."""
    loaded = [False]
    if directory is None:
        return None, None, loaded
    path = os.path.join(directory, key + ".o")

    def notify(_module, buffer):
        try:
            os.makedirs(directory, exist_ok=True)
            tmp = f"{path}.{os.getpid()}.{threading.get_ident()}.tmp"
            with open(tmp, "wb") as fh:
                fh.write(hashlib.sha256(buffer).digest() + buffer)
            os.replace(tmp, path)
        except OSError:
            pass  # no cache: the next process compiles again

    def getbuffer(_module):
        data = cached_object(path)
        loaded[0] = data is not None
        return data

    return notify, getbuffer, loaded


def cached_object(path: str) -> bytes | None:
    """The machine code stored at ``path`` if its sha256 matches, else None."""
    try:
        with open(path, "rb") as fh:
            data = fh.read()
    except OSError:
        return None
    digest, code = data[:32], data[32:]
    if len(data) <= 32 or hashlib.sha256(code).digest() != digest:
        return None
    return code


def compile_program(prog: Program, order: int | None, name: str = "taylor", *, lanes: int = 1,
                    cache_dir: str | None = None) -> Compiled:
    """Generate, optimise (LLVM -O3) and JIT-compile the coefficient function of ``prog`` at
    ``order`` (module docstring), or with the order a run-time argument (``order=None``,
    :func:`emit_loop`, scalar form).  With ``cache_dir``, the machine code is kept there, keyed
    by a hash of the IR, the LLVM version and the host CPU, and loaded instead of compiled
    when present."""
    t0 = _time.perf_counter()
    if order is None and lanes != 1:
        raise ValueError("the loop form has no lanes")
    text = emit_loop(prog, name) if order is None else emit(prog, order, name, lanes)
    tm = _target_machine()
    key = hashlib.sha256("\n".join([text, ".".join(map(str, llb.llvm_version_info)),
                                    llb.get_host_cpu_name(),
                                    llb.get_host_cpu_features().flatten()]).encode()
                         ).hexdigest()[:32]
    notify, getbuffer, loaded = _object_cache(cache_dir, key)
    mod = llb.parse_assembly(text)
    mod.verify()
    engine = llb.create_mcjit_compiler(mod, tm)
    if notify is not None:
        engine.set_object_cache(notify, getbuffer)
    if getbuffer is None or cached_object(os.path.join(cache_dir, key + ".o")) is None:
        pto = llb.create_pipeline_tuning_options(speed_level=3)
        pb = llb.create_pass_builder(_target_machine(), pto)
        pb.getModulePassManager().run(mod, pb)
    engine.finalize_object()
    address = engine.get_function_address(name)
    return Compiled(prog, order, lanes, address, SIGNATURE(address),
                    _time.perf_counter() - t0, loaded[0], engine)
