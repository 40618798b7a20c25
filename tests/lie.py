"""The Taylor coefficients of an engine system by sympy (exact, independent of the engine's
recurrences): its expressions as sympy expressions, and repeated total derivatives of the
right-hand sides (Lie derivatives)."""

import math

import mpmath
import numpy as np
import sympy as sp

from gravturn.engine import expr as E


def to_sympy(e, syms, t):
    """An engine expression as a sympy expression (state and parameter names -> symbols)."""
    memo = {}
    for n in E.walk([e]):
        a = [memo[id(x)] if isinstance(x, E.Expr) else x for x in n.args]
        op = n.op
        r = {"var": lambda: syms[a[0]], "param": lambda: syms[a[0]], "time": lambda: t,
             "const": lambda: sp.Rational(a[0]),
             "add": lambda: a[0] + a[1], "sub": lambda: a[0] - a[1],
             "mul": lambda: a[0] * a[1], "div": lambda: a[0] / a[1], "neg": lambda: -a[0],
             "pow": lambda: a[0] ** sp.Rational(a[1]),
             "exp": lambda: sp.exp(a[0]), "log": lambda: sp.log(a[0]),
             "sqrt": lambda: sp.sqrt(a[0]),
             "sin": lambda: sp.sin(a[0]), "cos": lambda: sp.cos(a[0])}[op]()
        memo[id(n)] = r
    return memo[id(e)]


def lie_coefficients(system, point, prm, t_k, order):
    """y_i^(n)(t_k)/n! by sympy: D f = df/dt + sum_j df/dy_j f_j, the exact derivatives
    evaluated at the point (binary fractions, exactly the doubles given) in 50-digit
    arithmetic (mpmath, each expression once through its common subexpressions: the same
    doubles as sympy's own exact evaluation, 3-6 times faster)."""
    t = sp.Symbol("t")
    syms = {n: sp.Symbol(n) for n in system.state + system.params}
    psubs = {syms[n]: sp.Rational(v) for n, v in zip(system.params, prm)}  # exact binary
    f = [to_sympy(r, syms, t).subs(psubs) for r in system.rhs]
    args = [syms[n] for n in system.state] + [t]
    out = np.zeros((len(system.state), order + 1))
    with mpmath.workdps(50):
        at = [mpmath.mpf(float(v)) for v in list(point) + [t_k]]  # (a double is exact in mpf)
        for i, name in enumerate(system.state):
            g = syms[name]
            for n in range(order + 1):
                value = sp.lambdify(args, g, modules="mpmath", cse=True)(*at)
                out[i, n] = float(value) / math.factorial(n)
                if n < order:
                    g = sp.diff(g, t) + sum(sp.diff(g, syms[s]) * fj
                                            for s, fj in zip(system.state, f))
    return out
