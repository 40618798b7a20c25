"""The building blocks of the generated kernels' LLVM IR (:mod:`.unrolled`, :mod:`.looped`):
the value types, the polynomial degree of every series slot, a builder of values that are a
double or a vector of doubles, the function of the kernel ABI with its parameters loaded (per lane in the lane form), and a
counted loop."""

from __future__ import annotations

from llvmlite import ir

from .taylor import Op, Program

__all__ = ["F64", "I64", "PTR", "INF_DEG", "degrees", "Values", "kernel_function", "prologue",
           "counted_loop"]

F64 = ir.DoubleType()
I64 = ir.IntType(64)
PTR = F64.as_pointer()
#: The degree of a true series (not a polynomial).
INF_DEG = 1 << 30



def degrees(prog: Program) -> list[int]:
    """The polynomial degree of every series slot (``INF_DEG`` for a true series)."""
    deg = [INF_DEG] * prog.nseries
    deg[prog.time_slot] = 1

    def d(o):
        return deg[o[1]] if o[0] == "s" else 0

    for op in prog.series_ops:
        if op.kind in ("add", "sub"):
            r = max(d(op.a), d(op.b))
        elif op.kind == "neg":
            r = d(op.a)
        elif op.kind == "mul":
            r = min(INF_DEG, d(op.a) + d(op.b))
        elif op.kind == "div":
            r = d(op.a) if op.b[0] != "s" else INF_DEG
        else:
            r = INF_DEG
        deg[op.out] = r
    return deg


class Values:
    """An IR builder for one value type: a double, or a vector of ``lanes`` doubles."""

    def __init__(self, b: ir.IRBuilder, mod: ir.Module, lanes: int):
        self.b, self.lanes = b, lanes
        self.ty = F64 if lanes == 1 else ir.VectorType(F64, lanes)
        suffix = "f64" if lanes == 1 else f"v{lanes}f64"
        unary = ir.FunctionType(self.ty, [self.ty])
        self.exp = ir.Function(mod, unary, name=f"llvm.exp.{suffix}")
        self.sqrt = ir.Function(mod, unary, name=f"llvm.sqrt.{suffix}")
        self._mod, self._fnty, self._suffix = mod, unary, suffix
        self._unary = {"exp": self.exp, "sqrt": self.sqrt}
        self.pow = ir.Function(mod, ir.FunctionType(self.ty, [self.ty, self.ty]),
                               name=f"llvm.pow.{suffix}")
        self.zero = self.const(0.0)

    def unary(self, kind: str) -> ir.Function:
        """The intrinsic ``llvm.<kind>`` of this type: ``exp`` and ``sqrt`` are declared with
        the module, ``log``, ``sin`` and ``cos`` on first use (the IR of a system without them, and so
        its cache key, stays what it was)."""
        fn = self._unary.get(kind)
        if fn is None:
            fn = ir.Function(self._mod, self._fnty, name=f"llvm.{kind}.{self._suffix}")
            self._unary[kind] = fn
        return fn

    def const(self, v: float):
        if self.lanes == 1:
            return ir.Constant(F64, v)
        return ir.Constant(self.ty, [ir.Constant(F64, v)] * self.lanes)

    def splat(self, scalar):
        """A scalar double as a value of this type."""
        if self.lanes == 1:
            return scalar
        b = self.b
        v = b.insert_element(ir.Constant(self.ty, ir.Undefined), scalar, ir.Constant(I64, 0))
        return b.shuffle_vector(v, ir.Constant(self.ty, ir.Undefined),
                                ir.Constant(ir.VectorType(ir.IntType(32), self.lanes),
                                            [ir.Constant(ir.IntType(32), 0)] * self.lanes))

    def pack(self, values: list):
        """The doubles ``values`` as one value of this type (lane ``l`` the ``l``-th)."""
        if self.lanes == 1:
            return values[0]
        v = ir.Constant(self.ty, ir.Undefined)
        for lane, x in enumerate(values):
            v = self.b.insert_element(v, x, ir.Constant(I64, lane))
        return v

    def lane(self, v, lane: int):
        """Lane ``lane`` of ``v`` (a value of this type) as a double."""
        return v if self.lanes == 1 else self.b.extract_element(v, ir.Constant(I64, lane))

    def mad(self, a, b, c):
        """``a b + c`` by ``llvm.fmuladd``: one rounding where the machine has a fused
        multiply-add, else a product and a sum.  The scalar and the lane forms give the same
        bits because the code generator makes the same choice for a double and a vector of
        them -- a property of the backend, which holds on x86 with FMA (and without: no
        fusion in either) and on ARM64; the tests of lanes against rows and simulate, bit for
        bit, would show a machine where it does not (``llvm.fma`` would pin it, at the price
        of a library call per term on a machine without FMA)."""
        fn = self._unary.get("fmuladd")
        if fn is None:
            fn = ir.Function(self._mod, ir.FunctionType(self.ty, [self.ty] * 3),
                             name=f"llvm.fmuladd.{self._suffix}")
            self._unary["fmuladd"] = fn
        return self.b.call(fn, [a, b, c])

    def dot(self, early: list, late: list):
        """``sum(x y for x, y in early + late)`` for pairs of values (0 if both are empty):
        ``early`` as a balanced tree of sums (a left-to-right chain would wait one latency a
        term) whose leaves are pairs of products, each pair one product and one multiply-add
        (an odd one out a multiply-add onto the tree of the others); then each of ``late`` (a
        Cauchy sum's terms with the coefficient just computed) one multiply-add onto it."""
        b = self.b

        def tree(ps):
            if len(ps) == 1:
                return b.fmul(*ps[0])
            if len(ps) % 2:  # (an odd one out: onto the rest's tree)
                return self.mad(ps[0][0], ps[0][1], tree(ps[1:]))
            if len(ps) == 2:
                return self.mad(ps[0][0], ps[0][1], b.fmul(*ps[1]))
            h = len(ps) // 2
            return b.fadd(tree(ps[:h]), tree(ps[h:]))

        acc = tree(early) if early else None
        for x, y in late:
            acc = b.fmul(x, y) if acc is None else self.mad(x, y, acc)
        return self.zero if acc is None else acc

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
        if kind in ("exp", "log", "sqrt", "sin", "cos"):
            return b.call(self.unary(kind), [a])
        if kind == "pow":
            return b.call(self.pow, [a, self.const(op.k)])
        raise ValueError(kind)  # pragma: no cover


def kernel_function(name: str, lanes: int):
    """A module with the function ``name`` of the kernel ABI (:mod:`.llvm`), its entry
    builder and the value builder: ``(mod, fn, b, V)``."""
    mod = ir.Module(name=f"gravturn_{name}")
    first = F64 if lanes == 1 else PTR
    fnty = ir.FunctionType(ir.VoidType(), [first, PTR, I64, PTR, PTR, I64, PTR, I64])
    fn = ir.Function(mod, fnty, name=name)
    for a, nm in zip(fn.args, ("t_k", "y", "order", "prm", "C", "c_stride", "W", "w_stride")):
        a.name = nm
    t_arg, y, _order, prm, C, cs, W, ws = fn.args
    for a in (y, prm, C, W) + ((t_arg,) if lanes > 1 else ()):
        a.add_attribute("noalias")
    b = ir.IRBuilder(fn.append_basic_block("entry"))
    return mod, fn, b, Values(b, mod, lanes)


def prologue(prog: Program, name: str, lanes: int):
    """A module with the function ``name`` of the ABI, its entry builder, the value builder,
    and the scalar slots (parameters loaded once, parameter-only subexpressions computed once):
    what both emitters start with."""
    system = prog.system
    mod, fn, b, V = kernel_function(name, lanes)
    prm = fn.args[3]
    slots = system.slots or tuple(range(len(system.params)))
    if lanes == 1:
        params = [b.load(b.gep(prm, [ir.Constant(I64, s)]), name=f"p_{p}")
                  for s, p in zip(slots, system.params)]
    else:  # lane-minor: parameter j of lane l at prm[slot_j * lanes + l]
        vp = V.ty.as_pointer()
        params = [b.load(b.bitcast(b.gep(prm, [ir.Constant(I64, s * lanes)]), vp), align=8,
                         name=f"p_{p}") for s, p in zip(slots, system.params)]
    K: list = []

    def scalar(o):
        kind, v = o
        if kind == "c":
            return V.const(v)
        return params[v] if kind == "p" else K[v]

    for op in prog.scalar_ops:
        K.append(V.apply0(op, scalar(op.a), None if op.b is None else scalar(op.b)))
    return mod, fn, b, V, scalar


def counted_loop(b: ir.IRBuilder, fn: ir.Function, lo, stop, body, acc0=None):
    """``for j in range(lo, stop)`` (i64) around ``body(j, acc)``; with ``acc0`` (a double)
    an accumulator: ``acc = body(j, acc)``, returned at the end."""
    one = ir.Constant(I64, 1)
    pre = b.block
    head = fn.append_basic_block("loop_head")
    body_bb = fn.append_basic_block("loop_body")
    end = fn.append_basic_block("loop_end")
    b.branch(head)
    b.position_at_end(head)
    j = b.phi(I64)
    j.add_incoming(lo, pre)
    acc = None
    if acc0 is not None:
        acc = b.phi(F64)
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
