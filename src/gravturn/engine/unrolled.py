"""The coefficient function of a decomposed system at one order, every order and every Cauchy
sum unrolled into straight-line SSA code (scalar or lane form; the ABI of :mod:`.llvm`)."""

from __future__ import annotations

from llvmlite import ir

from .irbuild import I64, degrees, prologue
from .taylor import Program

__all__ = ["emit", "coefficient", "scalar_products"]


def emit(prog: Program, order: int, name: str = "taylor", lanes: int = 1) -> str:
    """The LLVM IR (text) of the coefficient function of ``prog`` at ``order``, unrolled
    (module docstring; ``lanes > 1``: the lane form)."""
    if order < 1:
        raise ValueError("order must be at least 1")
    system = prog.system
    mod, fn, b, V, scalar = prologue(prog, name, lanes)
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
            S[i][0] = b.load(b.gep(y, [ir.Constant(I64, i)]))
        tk = t_arg
    else:  # Y[l * nstate + i]: gather each state variable's lanes
        for i in range(nst):
            S[i][0] = V.pack([b.load(b.gep(y, [ir.Constant(I64, lane * nst + i)]))
                              for lane in range(lanes)])
        tk = load_vec(t_arg, ir.Constant(I64, 0))
    ts = prog.time_slot
    S[ts] = [tk, one] + [V.zero] * (order - 1)

    def c(o, n):
        if o[0] == "s":
            return S[o[1]][n]
        return scalar(o) if n == 0 else V.zero

    inv0: dict[tuple, object] = {}  # 1 / b_0 of each series divisor (0.5 / c_0 of a root), once
    products = scalar_products(prog)

    for n in range(order):
        for op in prog.series_ops:
            S[op.out][n] = coefficient(V, op, n, S, deg, scalar, inv0, products)
        inv = V.const(1.0 / (n + 1))
        for i, d in enumerate(prog.derivative):
            S[i][n + 1] = b.fmul(c(d, n), inv)
    # outputs are defined to orders < order (the last pass computes the operations of order
    # order - 1), which is what the event functions read
    step = ir.Constant(I64, lanes)
    for i in range(nst):
        base = b.mul(ir.Constant(I64, i), cs)
        for n in range(order + 1):
            store_vec(S[i][n], C, b.add(base, b.mul(ir.Constant(I64, n), step)))
    for row, slot in zip(system.output_rows, prog.outputs):
        base = b.mul(ir.Constant(I64, row), ws)
        for n in range(order):
            store_vec(c(slot, n), W, b.add(base, b.mul(ir.Constant(I64, n), step)))
    b.ret_void()
    return str(mod)


def scalar_products(prog: Program) -> dict[int, tuple]:
    """The series slots of ``prog`` that are a scalar times a series: ``slot -> (the scalar
    operand, the series slot)``, whose sums and differences :func:`coefficient` fuses."""
    out = {}
    for op in prog.series_ops:
        if op.kind == "mul" and (op.a[0] == "s") != (op.b[0] == "s"):
            out[op.out] = (op.b, op.a[1]) if op.a[0] == "s" else (op.a, op.b[1])
    return out


def coefficient(V, op, n: int, S: list, deg: list, scalar, inv0: dict, products: dict):
    """Coefficient ``n`` of the slot ``op`` makes (its operands' coefficients ``0..n`` and its
    own ``0..n-1`` are in ``S``), as an IR value; ``inv0`` keeps the reciprocals of leading
    coefficients computed once.  Products go into multiply-adds (:meth:`~.irbuild.Values.
    mad`): the Cauchy sums' terms (:meth:`~.irbuild.Values.dot`), and a sum or difference
    of which an operand is one of ``products`` (:func:`scalar_products`) -- the same
    operations in the scalar and the lane forms."""
    b = V.b
    one = V.const(1.0)
    kind, a, bb, out = op.kind, op.a, op.b, op.out

    def c(o, m):
        if o[0] == "s":
            return S[o[1]][m]
        return scalar(o) if m == 0 else V.zero

    def recip(key, num, lead):  # num / lead, once for each key (1 / b_0, 0.5 / c_0)
        if key not in inv0:
            inv0[key] = b.fdiv(num, lead)
        return inv0[key]

    def plus(o, addend, negate=False):  # coefficient n of (-)o plus addend
        return _plus(V, (o, n, negate), addend, c, scalar, products)

    def minus(o, s_):  # coefficient n of o less s_
        return plus(o, b.fneg(s_))

    if kind in ("add", "sub") and bb[0] == "s" and bb[1] in products:
        return plus(bb, c(a, n), kind == "sub")
    if kind in ("add", "sub") and a[0] == "s" and a[1] in products:
        return plus(a, c(bb, n) if kind == "add" else b.fneg(c(bb, n)))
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
            r = V.dot([(S[a[1]][j], S[bb[1]][n - j]) for j in js if 0 < j < n],
                      [(S[a[1]][j], S[bb[1]][n - j]) for j in js if j in (0, n)])
    elif kind == "div":
        if bb[0] != "s":
            r = b.fdiv(S[a[1]][n], scalar(bb))
        else:
            hi = min(n, deg[bb[1]])
            # (b_n q_0 last: b_n is the coefficient just computed)
            s_ = V.dot(*_early_late([(S[bb[1]][j], S[out][n - j]) for j in range(1, hi + 1)],
                                    hi == n))
            r = b.fmul(minus(a, s_), recip(("div", bb[1]), one, S[bb[1]][0]))
    elif kind in ("exp", "sin", "cos"):  # exp: c' = c a'; sin, cos: s' = k a', k' = -s a'
        p = S[out] if kind == "exp" else S[bb[1]]  # itself, or the partner
        hi = min(n, deg[a[1]])
        terms = [(b.fmul(V.const(float(j)), S[a[1]][j]), p[n - j]) for j in range(1, hi + 1)]
        r = b.fmul(V.dot(*_early_late(terms, hi == n)),
                   V.const((-1.0 if kind == "cos" else 1.0) / n))
    elif kind == "log":  # c_n = (a_n - (1/n) sum_{j=1}^{n-1} j c_j a_{n-j}) / a_0
        lo = max(1, n - deg[a[1]])
        terms = [(b.fmul(V.const(float(j)), S[out][j]), S[a[1]][n - j]) for j in range(lo, n)]
        s_ = b.fmul(V.dot(terms, []), V.const(1.0 / n))
        r = b.fmul(minus(a, s_), recip(("div", a[1]), one, S[a[1]][0]))  # (as a divisor's)
    elif kind == "sqrt":
        s_ = V.dot([(S[out][j], S[out][n - j]) for j in range(1, n)], [])
        r = b.fmul(minus(a, s_), recip(("sqrt", out), V.const(0.5), S[out][0]))
    elif kind == "pow":
        s_ = V.dot([(b.fmul(V.const(op.k * (n - j) - j), S[a[1]][n - j]), S[out][j])
                    for j in range(1, n)],
                   [(b.fmul(V.const(op.k * n), S[a[1]][n]), S[out][0])])
        r = b.fmul(b.fmul(s_, V.const(1.0 / n)), recip(("div", a[1]), one, S[a[1]][0]))
    else:  # pragma: no cover
        raise ValueError(kind)
    return r


def _early_late(terms: list, last: bool) -> tuple[list, list]:
    """A Cauchy sum's terms split for :meth:`~.irbuild.Values.dot`: the last one apart when
    ``last`` (it holds the coefficient just computed)."""
    return (terms[:-1], terms[-1:]) if last and terms else (terms, [])


def _plus(V, at: tuple, addend, c, scalar, products: dict):
    """Coefficient ``n`` of the operand ``o`` (``at = (o, n, negate)``; negated if asked)
    plus ``addend``: one multiply-add where ``o`` is a scalar times a series (``products``:
    ``p s + x``, ``(-p) s + x``, the negation exact), else a sum."""
    o, n, negate = at
    b = V.b
    if o[0] == "s" and o[1] in products:
        p, sl = products[o[1]]
        return V.mad(b.fneg(scalar(p)) if negate else scalar(p), c(("s", sl), n), addend)
    return b.fsub(addend, c(o, n)) if negate else b.fadd(c(o, n), addend)
