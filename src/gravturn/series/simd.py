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
``math.exp``; and the stores ``C[i, n] = name`` and ``W[i, n] = name``.
"""

from __future__ import annotations

import ast

from .. import dynamics

__all__ = ["lane_intrinsic"]


def _parse(body: list[str]):
    """(kind, target, expr) for each generated statement: kind "let" or "store"."""
    out = []
    for line in body:
        node = ast.parse(line.strip()).body[0]
        if not isinstance(node, ast.Assign) or len(node.targets) != 1:
            raise ValueError(f"simd: not an assignment: {line!r}")
        tgt = node.targets[0]
        if isinstance(tgt, ast.Name):
            out.append(("let", tgt.id, node.value))
        elif isinstance(tgt, ast.Subscript) and isinstance(tgt.value, ast.Name):
            idx = tuple(e.value for e in tgt.slice.elts)
            out.append(("store", (tgt.value.id, idx), node.value))
        else:
            raise ValueError(f"simd: unsupported target in {line!r}")
    return out


def lane_intrinsic(body: list[str], lanes: int):
    """A numba intrinsic ``coefficients_lanes(s_k, Y, prm, CL, WL)`` that runs the generated
    statements ``body`` (the body of a generated ``coefficients(s_k, y, prm, C, W)``) for
    ``lanes`` trajectories: ``s_k[l]``, ``Y[l, :]`` in, ``CL[l]``, ``WL[l]`` out (all
    C-contiguous float64 arrays)."""
    from llvmlite import ir
    from numba import types
    from numba.core import cgutils
    from numba.extending import intrinsic

    stmts = _parse(body)
    dbl = ir.DoubleType()
    vty = ir.VectorType(dbl, lanes)

    @intrinsic
    def coefficients_lanes(typingctx, s_k, Y, prm, CL, WL):
        sig = types.void(s_k, Y, prm, CL, WL)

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

            def splat(x):
                v = ir.Constant(vty, ir.Undefined)
                for j in range(lanes):
                    v = builder.insert_element(v, x, ir.Constant(ir.IntType(32), j))
                return v

            def gather(k, arr, tail):
                v = ir.Constant(vty, ir.Undefined)
                for j in range(lanes):
                    x = builder.load(ptr(k, arr, j, *tail))
                    v = builder.insert_element(v, x, ir.Constant(ir.IntType(32), j))
                return v

            env: dict[str, object] = {"s_k": gather(0, a_s, ())}
            prm_cache: dict[int, object] = {}

            def ev(node):
                if isinstance(node, ast.BinOp):
                    a, b = ev(node.left), ev(node.right)
                    op = type(node.op)
                    if op is ast.Add:
                        return builder.fadd(a, b)
                    if op is ast.Sub:
                        return builder.fsub(a, b)
                    if op is ast.Mult:
                        return builder.fmul(a, b)
                    if op is ast.Div:
                        return builder.fdiv(a, b)
                    raise ValueError(f"simd: operator {op.__name__}")
                if isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.USub):
                    return builder.fneg(ev(node.operand))
                if isinstance(node, ast.Constant):
                    return ir.Constant(vty, [float(node.value)] * lanes)
                if isinstance(node, ast.Name):
                    return env[node.id]
                if isinstance(node, ast.Subscript) and isinstance(node.value, ast.Name):
                    if node.value.id == "prm":
                        i = getattr(dynamics, node.slice.id)
                        if i not in prm_cache:
                            prm_cache[i] = splat(builder.load(ptr(2, a_p, i)))
                        return prm_cache[i]
                    if node.value.id == "y":
                        return gather(1, a_y, (node.slice.value,))
                if isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute):
                    arg = ev(node.args[0])
                    if node.func.attr == "sqrt":
                        return builder.call(sqrt_v, [arg])
                    if node.func.attr == "exp":
                        v = ir.Constant(vty, ir.Undefined)
                        for j in range(lanes):
                            jj = ir.Constant(ir.IntType(32), j)
                            x = builder.call(exp_s, [builder.extract_element(arg, jj)])
                            v = builder.insert_element(v, x, jj)
                        return v
                raise ValueError(f"simd: unsupported expression {ast.dump(node)}")

            for kind, tgt, expr in stmts:
                val = ev(expr)
                if kind == "let":
                    env[tgt] = val
                    continue
                name, (i, n) = tgt
                k, arr = (3, a_c) if name == "C" else (4, a_w)
                for j in range(lanes):
                    x = builder.extract_element(val, ir.Constant(ir.IntType(32), j))
                    builder.store(x, ptr(k, arr, j, i, n))
            return context.get_dummy_value()

        return sig, codegen

    return coefficients_lanes
