"""SIMD lanes: the generated coefficient recurrence of several trajectories at once.

The generated kernels of :mod:`gravturn.series.codegen` are straight-line scalar code, and the
coefficient recurrence is bound by the floating-point throughput of one lane (some 2,000
multiplications and additions per step at order 15).  A sweep runs many trajectories through
the same recurrence, so this module turns the generated statements into LLVM IR on vectors of
``lanes`` doubles (``<lanes x double>``): each operation of the scalar code becomes one vector
operation, lane ``l`` being trajectory ``l``.  numba compiles it as an intrinsic inside the
generated batch kernel (cached on disk with it).

Exactness: the vector code performs, lane by lane, the very operations of the scalar code in the
same order -- IEEE addition, subtraction, multiplication, division and square root are correctly
rounded, element-wise in a vector as in a scalar; ``exp`` is called per lane, the same function
the scalar code calls; no fast-math flags, so nothing is contracted or reordered.  A lane's
coefficients are therefore bit-identical to the scalar kernel's (tested), and the sweep's
results stay equal to one-at-a-time :func:`gravturn.simulate` runs.

Only the statements the generator writes are understood: ``name = expression`` over names,
float literals, ``prm[I_*]``, ``y[i]``, ``+ - * /``, unary minus, ``math.sqrt`` and
``math.exp``; and the stores ``C[i, n] = name`` and ``W[i, n] = name`` (to the lane-minor
``CT[i, n, :]`` and ``WT[i, n, :]``).
"""

from __future__ import annotations

import re

from .. import dynamics

__all__ = ["lane_intrinsic", "quiet_intrinsics"]


_TOKEN = re.compile(r"\s*(?:(\d+\.\d*(?:[eE][-+]?\d+)?|\d+(?:[eE][-+]?\d+)?)|"
                    r"([A-Za-z_][A-Za-z_0-9.]*)|(.))")


def _tokens(text: str) -> list[tuple[str, str]]:
    out = []
    for num, name, op in _TOKEN.findall(text):
        if num:
            out.append(("num", num))
        elif name:
            out.append(("name", name))
        elif op.strip():
            out.append(("op", op))
    return out


class _Parser:
    """Python's precedence for the generated expressions: ``+ -`` below ``* /`` below unary
    minus, left-associative; atoms are numbers, names, ``name[i, ...]``, ``f(x)`` and
    parentheses.  (Not :mod:`ast`: its parser can fail with a SystemError when called from a
    thread on CPython 3.11.7, gh-106905, and sweeps import generated modules from threads.)"""

    def __init__(self, text: str) -> None:
        self.t = _tokens(text)
        self.i = 0

    def peek(self):
        return self.t[self.i] if self.i < len(self.t) else ("end", "")

    def take(self, want=None):
        tok = self.peek()
        if want is not None and tok[1] != want:
            raise ValueError(f"simd: expected {want!r}, found {tok[1]!r}")
        self.i += 1
        return tok

    def expr(self):
        node = self.term()
        while self.peek() in (("op", "+"), ("op", "-")):
            op = self.take()[1]
            node = ("bin", op, node, self.term())
        return node

    def term(self):
        node = self.unary()
        while self.peek() in (("op", "*"), ("op", "/")):
            op = self.take()[1]
            node = ("bin", op, node, self.unary())
        return node

    def unary(self):
        if self.peek() == ("op", "-"):
            self.take()
            return ("neg", self.unary())
        return self.atom()

    def atom(self):
        kind, text = self.take()
        if kind == "num":
            return ("num", float(text))
        if kind == "op" and text == "(":
            node = self.expr()
            self.take(")")
            return node
        if kind != "name":
            raise ValueError(f"simd: unexpected {text!r}")
        if self.peek() == ("op", "["):
            self.take()
            idx = [self.take()[1]]
            while self.peek() == ("op", ","):
                self.take()
                idx.append(self.take()[1])
            self.take("]")
            return ("sub", text, tuple(idx))
        if self.peek() == ("op", "("):
            self.take()
            arg = self.expr()
            self.take(")")
            return ("call", text, arg)
        return ("name", text)

    def whole(self):
        node = self.expr()
        if self.peek()[0] != "end":
            raise ValueError(f"simd: trailing {self.peek()[1]!r}")
        return node


def _parse(body: list[str]):
    """(kind, target, expression tree) for each generated statement: kind "let" (a name) or
    "store" (``C[i, n]`` or ``W[i, n]``)."""
    out = []
    for line in body:
        target, _, expr = line.strip().partition(" = ")
        tree = _Parser(expr).whole()
        tgt = _Parser(target).whole()
        if tgt[0] == "name":
            out.append(("let", tgt[1], tree))
        elif tgt[0] == "sub" and tgt[1] in ("C", "W"):
            out.append(("store", (tgt[1], tuple(int(i) for i in tgt[2])), tree))
        else:
            raise ValueError(f"simd: unsupported target in {line!r}")
    return out


def lane_intrinsic(body: list[str], lanes: int):
    """A numba intrinsic ``coefficients_lanes(s_k, Y, prm, CT, WT)`` that runs the generated
    statements ``body`` (the body of a generated ``coefficients(s_k, y, prm, C, W)``) for
    ``lanes`` trajectories: ``s_k[l]``, ``Y[l, :]`` in; out, lane-minor, ``CT[i, n, l]`` for
    the scalar kernel's ``C[i, n]`` and ``WT[i, n, l]`` for its ``W[i, n]``, each a whole
    vector store (all C-contiguous float64 arrays, the last axis of ``CT`` and ``WT`` of
    length ``lanes``)."""
    from llvmlite import ir
    from numba import types
    from numba.core import cgutils
    from numba.extending import intrinsic

    stmts = _parse(body)
    dbl = ir.DoubleType()
    vty = ir.VectorType(dbl, lanes)

    @intrinsic
    def coefficients_lanes(typingctx, s_k, Y, prm, CT, WT):
        sig = types.void(s_k, Y, prm, CT, WT)

        def codegen(context, builder, signature, args):
            tys = signature.args
            arrs = [context.make_array(t)(context, builder, a) for t, a in zip(tys, args)]
            a_s, a_y, a_p, a_c, a_w = arrs
            idx = context.get_value_type(types.intp)
            mod = builder.module
            sqrt_v = cgutils.get_or_insert_function(mod, ir.FunctionType(vty, [vty]),
                                                    f"llvm.sqrt.v{lanes}f64")
            exp_s = cgutils.get_or_insert_function(mod, ir.FunctionType(dbl, [dbl]), "llvm.exp.f64")

            def ptr(k, arr, *inds):
                return cgutils.get_item_pointer(context, builder, tys[k], arr,
                                                [ir.Constant(idx, i) for i in inds])

            lane = [ir.Constant(ir.IntType(32), j) for j in range(lanes)]

            def pack(xs):
                """The vector of the scalars ``xs`` (one per lane)."""
                v = ir.Constant(vty, ir.Undefined)
                for j, x in enumerate(xs):
                    v = builder.insert_element(v, x, lane[j])
                return v

            def unpack(v):
                return [builder.extract_element(v, lane[j]) for j in range(lanes)]

            def gather(k, arr, tail):
                return pack([builder.load(ptr(k, arr, j, *tail)) for j in range(lanes)])

            env: dict[str, object] = {"s_k": gather(0, a_s, ())}
            prm_cache: dict[int, object] = {}

            def ev(node):
                kind = node[0]
                if kind == "bin":
                    a, b = ev(node[2]), ev(node[3])
                    return {"+": builder.fadd, "-": builder.fsub, "*": builder.fmul,
                            "/": builder.fdiv}[node[1]](a, b)
                if kind == "neg":
                    return builder.fneg(ev(node[1]))
                if kind == "num":
                    return ir.Constant(vty, [node[1]] * lanes)
                if kind == "name":
                    return env[node[1]]
                if kind == "sub" and node[1] == "prm":
                    i = getattr(dynamics, node[2][0])
                    if i not in prm_cache:
                        prm_cache[i] = pack([builder.load(ptr(2, a_p, i))] * lanes)
                    return prm_cache[i]
                if kind == "sub" and node[1] == "y":
                    return gather(1, a_y, (int(node[2][0]),))
                if kind == "call" and node[1] == "math.sqrt":
                    return builder.call(sqrt_v, [ev(node[2])])
                if kind == "call" and node[1] == "math.exp":
                    return pack([builder.call(exp_s, [x]) for x in unpack(ev(node[2]))])
                raise ValueError(f"simd: unsupported expression {node!r}")

            for kind, tgt, expr in stmts:
                val = ev(expr)
                if kind == "let":
                    env[tgt] = val
                    continue
                name, (i, n) = tgt
                k, arr = (3, a_c) if name == "C" else (4, a_w)
                builder.store(val, builder.bitcast(ptr(k, arr, i, n, 0), vty.as_pointer()),
                              align=8)
            return context.get_dummy_value()

        return sig, codegen

    return coefficients_lanes


def quiet_intrinsics(order: int, lanes: int):
    """The SIMD forms of :func:`gravturn.series.lanes.quiet_event_by_lane` and
    :func:`~gravturn.series.lanes.quiet_state_by_lane` for ``order`` (same arguments, the
    scratch vectors ``g`` and ``hp`` unused; same results to the bit): every loop over the
    orders unrolled, each operation one vector operation on the ``lanes`` lanes of the
    lane-minor arrays.

    A weight of an event that is zero is skipped exactly as the scalar step skips it (a vector
    select on the uniform condition: the sum is left as it was, not added a zero); the tests'
    comparisons are ordered (false on NaN) as the scalar ones are, and Python's ``!=`` on the
    weights is unordered, as there.
    """
    from llvmlite import ir
    from numba import types
    from numba.core import cgutils
    from numba.extending import intrinsic

    from . import event_location as evl

    dbl = ir.DoubleType()
    vty = ir.VectorType(dbl, lanes)
    i64 = ir.IntType(64)

    def tools(context, builder, signature, args):
        tys = signature.args
        arrs = {}
        for k, (t, a) in enumerate(zip(tys, args)):
            if isinstance(t, types.Array):
                arrs[k] = context.make_array(t)(context, builder, a)
        fabs = cgutils.get_or_insert_function(builder.module, ir.FunctionType(vty, [vty]),
                                              f"llvm.fabs.v{lanes}f64")

        def ptr(k, *inds):
            idx = [i if isinstance(i, ir.Value) else ir.Constant(i64, i) for i in inds]
            return cgutils.get_item_pointer(context, builder, tys[k], arrs[k], idx)

        def vload(k, *inds):
            return builder.load(builder.bitcast(ptr(k, *inds, 0), vty.as_pointer()), align=8)

        def vstore(v, k, *inds):
            builder.store(v, builder.bitcast(ptr(k, *inds, 0), vty.as_pointer()), align=8)

        def splat(x):
            v = ir.Constant(vty, ir.Undefined)
            for j in range(lanes):
                v = builder.insert_element(v, x, ir.Constant(ir.IntType(32), j))
            return v

        def const(x):
            return ir.Constant(vty, [float(x)] * lanes)

        def powers(hs):
            hp = [const(1.0)]
            for _ in range(order):
                hp.append(builder.fmul(hp[-1], hs))
            return hp

        return ptr, vload, vstore, splat, const, powers, lambda v: builder.call(fabs, [v])

    @intrinsic
    def quiet_event(typingctx, CT, WT, HS, ev, e, order_, g, hp, QF):
        sig = types.void(CT, WT, HS, ev, e, order_, g, hp, QF)

        def codegen(context, builder, signature, args):
            ptr, vload, vstore, splat, const, powers, fabs = tools(context, builder, signature,
                                                                   args)
            e_idx = args[4]
            hp = powers(vload(2))

            def weight(col):
                return builder.load(ptr(3, e_idx, col))

            g = [const(0.0) for _ in range(order + 1)]
            zero = ir.Constant(dbl, 0.0)
            for i in range(4):
                a = weight(evl.E_A0 + i)
                nz = builder.fcmp_unordered("!=", a, zero)
                av = splat(a)
                for n in range(order + 1):
                    g[n] = builder.select(nz, builder.fadd(g[n], builder.fmul(av, vload(0, i, n))),
                                          g[n])
            a = weight(evl.E_AW)
            nz = builder.fcmp_unordered("!=", a, zero)
            av = splat(a)
            for n in range(order):
                g[n] = builder.select(nz, builder.fadd(g[n], builder.fmul(av, vload(1, 2, n))),
                                      g[n])
            g[0] = builder.fadd(g[0], splat(weight(evl.E_C)))
            edir = weight(evl.E_DIR)
            bound = const(0.0)
            for n in range(1, order + 1):
                bound = builder.fadd(bound, fabs(builder.fmul(g[n], hp[n])))
            quiet = builder.fcmp_ordered(">", fabs(g[0]), bound)
            d1 = builder.fmul(g[1], hp[1])
            dvar = const(0.0)
            for n in range(2, order + 1):
                dvar = builder.fadd(dvar, builder.fmul(const(n), fabs(builder.fmul(g[n], hp[n]))))
            z = const(0.0)
            away_down = builder.and_(builder.fcmp_ordered(">=", g[0], z),
                                     builder.fcmp_ordered(">", d1, dvar))
            away_up = builder.and_(builder.fcmp_ordered("<=", g[0], z),
                                   builder.fcmp_ordered(">", builder.fneg(d1), dvar))
            down = builder.fcmp_ordered("<", edir, zero)
            up = builder.fcmp_ordered(">", edir, zero)
            f = ir.Constant(ir.VectorType(ir.IntType(1), lanes), [0] * lanes)
            quiet = builder.or_(quiet, builder.or_(builder.select(down, away_down, f),
                                                   builder.select(up, away_up, f)))
            vstore(builder.select(quiet, const(1.0), const(0.0)), 8)
            return context.get_dummy_value()

        return sig, codegen

    @intrinsic
    def quiet_state(typingctx, CT, HS, SC, order_, hp, YN, EN):
        sig = types.void(CT, HS, SC, order_, hp, YN, EN)

        def codegen(context, builder, signature, args):
            ptr, vload, vstore, splat, const, powers, fabs = tools(context, builder, signature,
                                                                   args)
            hp = powers(vload(1))
            for i in range(4):
                acc = vload(0, i, 0)
                for n in range(1, order + 1):
                    acc = builder.fadd(acc, builder.fmul(vload(0, i, n), hp[n]))
                vstore(acc, 5, i)
            ahp = fabs(hp[order])
            err = const(0.0)
            for i in range(4):
                e_i = builder.fdiv(builder.fmul(fabs(vload(0, i, order)), ahp), vload(2, i))
                err = builder.select(builder.fcmp_ordered(">", e_i, err), e_i, err)
            vstore(err, 6)
            return context.get_dummy_value()

        return sig, codegen

    return quiet_event, quiet_state
