"""The coefficient function of a decomposed system in the compact form: the order a run-time
argument (as :mod:`.looped`), the series operations a table of integers read by one loop per
order (heyoka's "compact mode"), so that the code emitted -- and the time to emit and compile
it -- does not grow with the system (the ABI of :mod:`.llvm`, scalar form).

For the huge systems of the second derivatives (the 12 quantities of a linear schedule: 8,456
series operations): :mod:`.looped` emits a loop per operation, 200,000 lines of IR whose
emission alone takes 2.3 s.  Here the common operations (sums, differences, negations,
products and quotients of series or of a series and a scalar) are one case each of a switch
over the table's operation codes; the rare ones (exp, log, sqrt, powers, sines and cosines)
a case of their own, emitted as :mod:`.looped` emits them.  The scalar operands (parameters,
parameter-only subexpressions, constants) are rows of the coefficient array like the series
(their coefficient 0 the value, the others 0), so that every operand is a row.  The same
operations in the same order as :mod:`.looped`'s: the same coefficients, to the bit.
"""

from __future__ import annotations

from llvmlite import ir

from .irbuild import F64, I64, INF_DEG, counted_loop, degrees, prologue
from .looped import loop_coefficient, order_context
from .taylor import Program

__all__ = ["emit_compact", "operation_table"]

# the table's operation codes (the rare operations: SPECIAL + their index among them)
ADD, SUB, NEG, MUL, MUL_XS, MUL_SX, DIV, DIV_SX, SPECIAL = range(9)
#: The columns of a table record: code, a's row, b's row, the output's row, a's and b's degree.
WIDTH = 6
_BIG = 1 << 40  # (a true series' degree in the table)


def operation_table(prog: Program) -> tuple[list[int], dict[tuple, int], list]:
    """``(table, scalar rows, special operations)``: the records of ``prog``'s series
    operations (:data:`WIDTH` integers each, in order), each scalar operand's row after the
    series slots (in the order of first use), the operations with a case of their own."""
    deg = degrees(prog)
    rows: dict[tuple, int] = {}
    special: list = []

    def row(o):
        if o[0] == "s":
            return o[1]
        return rows.setdefault(o, prog.nseries + len(rows))

    def degree(o):
        d = deg[o[1]] if o[0] == "s" else 0
        return _BIG if d >= INF_DEG else d

    table: list[int] = []
    for op in prog.series_ops:
        sa = op.a is not None and op.a[0] == "s"
        sb = op.b is not None and op.b[0] == "s"
        if op.kind in ("add", "sub"):
            code = ADD if op.kind == "add" else SUB
        elif op.kind == "neg":
            code = NEG
        elif op.kind == "mul":
            code = MUL if sa and sb else (MUL_XS if sb else MUL_SX)
        elif op.kind == "div":
            code = DIV if sb else DIV_SX
        else:
            code = SPECIAL + len(special)
            special.append(op)
        b_row = row(op.b) if op.b is not None and code < SPECIAL else 0
        table += [code, row(op.a) if code < SPECIAL else 0, b_row, op.out, degree(op.a),
                  degree(op.b) if op.b is not None and code < SPECIAL else 0]
    for d in prog.derivative + tuple(prog.outputs):
        row(d)
    return table, rows, special


def emit_compact(prog: Program, name: str = "taylor") -> str:
    """The LLVM IR (text) of the coefficient function of ``prog`` in the compact form (module
    docstring), the order a run-time argument."""
    table, rows, special = operation_table(prog)
    mod, fn, b, V, scalar = prologue(prog, name, 1)
    t_k, y, order, prm, C, cs, W, ws = fn.args
    c0, c1 = ir.Constant(I64, 0), ir.Constant(I64, 1)
    stride = b.add(order, c1, name="stride")
    nrows = prog.nseries + len(rows)
    S = b.alloca(F64, b.mul(ir.Constant(I64, nrows), stride), name="S")

    def at(r, idx):
        return b.gep(S, [b.add(b.mul(r, stride), idx)])

    def const_row(i):
        return ir.Constant(I64, i)

    # every row's coefficients 0 (the scalars' beyond 0 stay so), then the state, t, scalars
    def clear(j, _acc):
        b.store(V.const(0.0), b.gep(S, [j]))
    counted_loop(b, fn, c0, b.mul(ir.Constant(I64, nrows), stride), clear)
    nst = ir.Constant(I64, prog.nstate)

    def state(i, _acc):  # (the state's rows are the first)
        b.store(b.load(b.gep(y, [i])), at(i, c0))
    counted_loop(b, fn, c0, nst, state)
    b.store(t_k, at(const_row(prog.time_slot), c0))
    for o, r in rows.items():
        b.store(scalar(o), at(const_row(r), c0))

    def row_of(o):
        return o[1] if o[0] == "s" else rows[o]

    tab = _constant(mod, f"{name}_table", table)
    dtab = _constant(mod, f"{name}_derivative", [row_of(d) for d in prog.derivative])
    outs = [(r, row_of(slot)) for r, slot in zip(prog.system.output_rows, prog.outputs)]
    otab = _constant(mod, f"{name}_outputs", [v for pair in outs for v in pair] or [0])

    def order_pass(n, _acc):
        """Every slot's coefficient n, then the state's n + 1 (n = 0 too)."""
        nf = b.sitofp(n, F64, name="nf")
        with b.if_then(b.icmp_signed(">", n, c0)):
            b.store(b.select(b.icmp_signed("==", n, c1), V.const(1.0), V.const(0.0)),
                    at(const_row(prog.time_slot), n))
        ctx = order_context(fn, V, (n, nf), lambda slot, j: b.load(at(const_row(slot), j)),
                            scalar, degrees(prog))

        def operation(k, _acc):
            rec = [b.load(b.gep(tab, [c0, b.add(b.mul(k, ir.Constant(I64, WIDTH)),
                                                 ir.Constant(I64, f))])) for f in range(WIDTH)]
            _switch(b, fn, V, rec, (n, at), (special, ctx))
        counted_loop(b, fn, c0, ir.Constant(I64, len(table) // WIDTH), operation)
        n1 = b.add(n, c1)
        inv = b.fdiv(V.const(1.0), b.sitofp(n1, F64))

        def derivative(i, _acc):  # y_i[n+1] = f_i[n] / (n + 1) (f_i[0] itself at n = 0)
            v = b.load(at(b.load(b.gep(dtab, [c0, i])), n))
            b.store(b.select(b.icmp_signed("==", n, c0), v, b.fmul(v, inv)), at(i, n1))
        counted_loop(b, fn, c0, nst, derivative)

    counted_loop(b, fn, c0, order, order_pass)

    def copy_state(i, _acc):  # the state rows 0..order
        def one(j, _acc):
            b.store(b.load(at(i, j)), b.gep(C, [b.add(b.mul(i, cs), j)]))
        counted_loop(b, fn, c0, stride, one)
    counted_loop(b, fn, c0, nst, copy_state)

    def copy_output(k, _acc):  # the outputs 0..order-1
        r = b.load(b.gep(otab, [c0, b.mul(k, ir.Constant(I64, 2))]))
        src = b.load(b.gep(otab, [c0, b.add(b.mul(k, ir.Constant(I64, 2)), c1)]))

        def one(j, _acc):
            b.store(b.load(at(src, j)), b.gep(W, [b.add(b.mul(r, ws), j)]))
        counted_loop(b, fn, c0, order, one)
    counted_loop(b, fn, c0, ir.Constant(I64, len(outs)), copy_output)
    b.ret_void()
    return str(mod)


def _constant(mod: ir.Module, name: str, values: list[int]) -> ir.GlobalVariable:
    """An internal constant array of i64 ``values`` in ``mod``."""
    ty = ir.ArrayType(I64, len(values))
    g = ir.GlobalVariable(mod, ty, name=name)
    g.global_constant, g.linkage = True, "internal"
    g.initializer = ir.Constant(ty, values)
    return g


def _switch(b, fn, V, rec, where: tuple, rare: tuple) -> None:
    """The case of the record ``rec`` (its :data:`WIDTH` loaded integers) at order ``n``:
    its coefficient stored in the output's row (``where = (n, at)``, ``at(row, j)`` the
    address of a coefficient; ``rare = (the special operations, their order context)``)."""
    (n, at), (special, ctx) = where, rare
    code, ra, rb, out, da, db = rec
    c0 = ir.Constant(I64, 0)
    first = b.icmp_signed("==", n, c0)
    done = fn.append_basic_block("op_done")
    sw = b.switch(code, done)

    def case(value, body):
        block = fn.append_basic_block(f"op_{value}")
        sw.add_case(ir.Constant(I64, value), block)
        b.position_at_end(block)
        b.store(body(), at(out, n))
        b.branch(done)

    def load(r, j):
        return b.load(at(r, j))

    case(ADD, lambda: b.fadd(load(ra, n), load(rb, n)))
    case(SUB, lambda: b.fsub(load(ra, n), load(rb, n)))
    case(NEG, lambda: b.fneg(load(ra, n)))
    case(MUL_XS, lambda: b.fmul(load(ra, c0), load(rb, n)))
    case(MUL_SX, lambda: b.fmul(load(ra, n), load(rb, c0)))
    case(DIV_SX, lambda: b.fdiv(load(ra, n), load(rb, c0)))

    def product():  # sum_{j=max(0, n-db)}^{min(n, da)} a_j b_{n-j}; a_0 b_0 at order 0
        lo = b.select(b.icmp_signed(">", b.sub(n, db), c0), b.sub(n, db), c0)
        hi = b.select(b.icmp_signed("<", n, da), n, da)
        s_ = counted_loop(b, fn, lo, b.add(hi, ir.Constant(I64, 1)), lambda j, acc: b.fadd(
            acc, b.fmul(load(ra, j), load(rb, b.sub(n, j)))), V.const(0.0))
        return b.select(first, b.fmul(load(ra, c0), load(rb, c0)), s_)
    case(MUL, product)

    def quotient():  # (a_n - sum_{j=1}^{min(n, db)} b_j c_{n-j}) / b_0; a_0 / b_0 at order 0
        hi = b.select(b.icmp_signed("<", n, db), n, db)
        s_ = counted_loop(b, fn, ir.Constant(I64, 1), b.add(hi, ir.Constant(I64, 1)),
                          lambda j, acc: b.fadd(acc, b.fmul(load(rb, j), load(out, b.sub(n, j)))),
                          V.const(0.0))
        return b.select(first, b.fdiv(load(ra, c0), load(rb, c0)),
                        b.fdiv(b.fsub(load(ra, n), s_), load(rb, c0)))
    case(DIV, quotient)
    for k, op in enumerate(special):
        def rare_case(op=op):
            zero_block, later_block = fn.append_basic_block("rare0"), fn.append_basic_block("rare")
            join = fn.append_basic_block("rare_join")
            b.cbranch(first, zero_block, later_block)
            b.position_at_end(zero_block)
            v0 = V.apply0(op, ctx.load(op.a[1], c0), None if op.b is None or op.kind in (
                "sin", "cos") else (ctx.load(op.b[1], c0) if op.b[0] == "s" else
                                    ctx.scalar(op.b)))
            zb = b.block
            b.branch(join)
            b.position_at_end(later_block)
            vn = loop_coefficient(ctx, op)
            lb = b.block
            b.branch(join)
            b.position_at_end(join)
            phi = b.phi(F64)
            phi.add_incoming(v0, zb)
            phi.add_incoming(vn, lb)
            return phi
        case(SPECIAL + k, rare_case)
    b.position_at_end(done)
