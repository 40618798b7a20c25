"""Generated, order-specialised series kernels (the fast path).

The loop kernels of :mod:`method1`, :mod:`method2`, :mod:`method3` handle any order.  For the
orders the tolerances use, this module writes straight-line Python source -- every Cauchy sum
unrolled, every index a constant -- for the coefficient recurrence of a method at a fixed order,
together with a copy of the step loop :func:`gravturn.series.stepping.propagate` that calls
it, into a module file in the kernel cache directory (:data:`gravturn._jit.CACHE_DIR`), and imports
it; numba compiles it once per machine and caches it on disk like every other kernel.  The
recurrences are the same as the loop kernels' (tested to agree to rounding).

Set ``GRAVTURN_NO_CODEGEN=1`` to use the loop kernels only.
"""

from __future__ import annotations

import importlib.util
import inspect
import os
import re
import sys
import textwrap
import threading
import time
from typing import Callable

from .. import _jit
from .._announce import announce

__all__ = ["generated_propagate", "generated_batch", "source", "ENABLED", "compile_seconds",
           "compile_summary", "MAX_ORDER"]

#: The paper's names of the method codes.
_NAMES = {1: "I", 2: "II", 3: "III"}

ENABLED = _jit.JIT_ENABLED and os.environ.get("GRAVTURN_NO_CODEGEN", "").strip() in ("", "0")
#: Orders above this use the loop kernels (the unrolled source grows as order^2).
MAX_ORDER = 24
_CACHE: dict[tuple[int, int], Callable] = {}
_BATCH: dict[tuple[int, int], Callable] = {}
_LANES: dict[tuple[int, int], Callable] = {}
#: Wall time spent generating and compiling (first use on a machine) or loading (later): by
#: ``(method, order)`` the step loop, by ``(method, order, "batch")`` the sweep's batch loop.
compile_seconds: dict[tuple, float] = {}
_LOCK = threading.RLock()  # one thread generates and compiles a kernel at a time


# ------------------------------------------------------------------------------------------
# unrolled series arithmetic as source text


def _sum(terms: list[str]) -> str:
    """The sum of ``terms`` as a balanced tree of additions, parenthesised.

    A left-to-right chain of n additions costs n add latencies (the kernel is latency bound:
    each Cauchy sum waits for the one before it); a balanced tree costs log2(n) and leaves the
    additions independent, so the core overlaps them.  Strict IEEE still holds: the order is
    fixed by the parentheses, the same bits wherever the code runs."""
    if len(terms) == 1:
        return terms[0]
    h = len(terms) // 2
    return f"({_sum(terms[:h])} + {_sum(terms[h:])})"


def _sum_late(old: list[str], new: list[str]) -> str:
    """``old + new``: the terms made of coefficients of earlier orders summed first, those that
    involve the coefficient of the order being computed (just produced, at the end of the
    recurrence's dependency chain) added last, so that the chain waits for one multiplication
    and two additions per sum instead of the whole tree."""
    if not old or not new:
        return _sum(old or new)
    return f"({_sum(old)} + {_sum(new)})"


def _mul(a: str, b: str, n: int) -> str:
    if n == 0:
        return f"{a}0*{b}0"
    return _sum_late([f"{a}{j}*{b}{n - j}" for j in range(1, n)], [f"{a}0*{b}{n}", f"{a}{n}*{b}0"])


def _half_sum(a: str, b: str, lo: int, n: int) -> str:
    """``sum_{j=lo}^{n-lo} a_j b_{n-j}`` for a symmetric product (a = b): the pairs j, n-j
    counted once and doubled, the middle term once; for lo = 0 the pair of the newest
    coefficient (j = 0, n) added last."""
    terms = [f"{a}{j}*{b}{n - j}" for j in range(max(lo, 1), (n + 1) // 2)]
    s = f"2.0*{_sum(terms)}" if terms else ""
    if n % 2 == 0:
        s = (f"({s} + " if s else "") + f"{a}{n // 2}*{b}{n // 2}" + (")" if s else "")
    if lo == 0 and n > 0:
        s = (f"({s} + " if s else "") + f"2.0*{a}0*{b}{n}" + (")" if s else "")
    return s


def _square(a: str, n: int) -> str:
    return _half_sum(a, a, 0, n)


def _inv(n: int) -> str:
    """The literal ``1/n`` (round-tripping repr): a multiplication instead of a division."""
    return repr(1.0 / n)


def _sqrt(a: str, s: str, n: int, half_inv: str) -> str:
    # s_n = (a_n - sum_{j=1}^{n-1} s_j s_{n-j}) / (2 s_0), the division a multiplication by
    # half_inv = 0.5 / s_0 (computed once: a division costs some 14 cycles of latency, and
    # every order of the recurrence would wait for one)
    rest = _half_sum(s, s, 1, n) if n > 1 else ""
    return f"({a}{n}" + (f" - {rest}" if rest else "") + f") * {half_inv}"


def _recip(a: str, r: str, n: int) -> str:
    return "-" + _sum_late([f"{a}{j}*{r}{n - j}" for j in range(1, n)], [f"{a}{n}*{r}0"]) + \
        f" * {r}0"


def _exp_neg_over(dz: str, e: str, n: int, scale: str) -> str:
    # e = exp(-(z - z0)/ell): n e_n = -sum_{k=1}^{n} k z_k e_{n-k} / ell, and k z_k is the
    # coefficient dz_{k-1} of z' (w for method III), used as it is; ``scale`` names -1/ell
    # (computed once), so e_n = sum(...) * (scale * (1/n))
    return _sum([f"{dz}{k - 1}*{e}{n - k}" for k in range(1, n + 1)]) + \
        f" * ({scale} * {_inv(n)})"


def _div_acc(num: str, den: str, q: str, n: int) -> str:
    # q = num / den: q_n = (num_n - sum_{j=1}^{n} den_j q_{n-j}) / den_0, the division a
    # multiplication by i{den}0 = 1 / den_0 (computed once)
    rest = _sum_late([f"{den}{j}*{q}{n - j}" for j in range(1, n)],
                     [f"{den}{n}*{q}0"]) if n else ""
    return f"({num}" + (f" - {rest}" if rest else "") + f") * i{den}0"


# ------------------------------------------------------------------------------------------
# the three methods


def _method3(p: int) -> list[str]:
    """Method III with 7.5 series products per order (the loop kernel uses 9): v by sqrt and
    1/v by reciprocal; the force ``(alpha u + beta w, -beta u + alpha w)`` with
    ``alpha = T cos(ae)/v - k E v A``, ``beta = -T sin(ae)/v - k E v B`` is a complex product
    ``(alpha - i beta)(u + i w)``, done with Gauss's three real products."""
    L = ["    T = prm[I_T]", "    c = prm[I_C]", "    kA = prm[I_KA]", "    A = prm[I_A]",
         "    B = prm[I_B]", "    ca = prm[I_CAE]", "    sa = prm[I_SAE]", "    g = prm[I_G]",
         "    ell = prm[I_ELL]", "    nie = -1.0 / ell", "    m_k = prm[I_M0] - c * s_k",
         "    im = 1.0 / m_k",
         "    Tca = T * ca", "    Tsa = T * sa", "    kAA = kA * A", "    kAB = kA * B",
         "    x0 = y[0]", "    z0 = y[1]", "    u0 = y[2]", "    w0 = y[3]"]
    for n in range(p):
        L.append(f"    V{n} = {_square('u', n)} + {_square('w', n)}")
        if n == 0:
            L.append("    v0 = math.sqrt(V0)")
            L.append("    i0 = 1.0 / v0")
            L.append("    hv0 = 0.5 * i0")
            L.append("    E0 = math.exp(-(z0 - prm[I_Z0]) / ell)")
        else:
            L.append(f"    v{n} = {_sqrt('V', 'v', n, 'hv0')}")
            L.append(f"    i{n} = {_recip('v', 'i', n)}")
            L.append(f"    E{n} = {_exp_neg_over('w', 'E', n, 'nie')}")
        L.append(f"    D{n} = {_mul('E', 'v', n)}")
        L.append(f"    al{n} = Tca * i{n} - kAA * D{n}")     # alpha
        L.append(f"    bt{n} = Tsa * i{n} + kAB * D{n}")     # b = -beta
        L.append(f"    ab{n} = al{n} + bt{n}")
        L.append(f"    dm{n} = w{n} - u{n}")
        L.append(f"    cp{n} = u{n} + w{n}")
        L.append(f"    k1 = {_mul('u', 'ab', n)}")
        L.append(f"    k2 = {_mul('al', 'dm', n)}")
        L.append(f"    k3 = {_mul('bt', 'cp', n)}")
        grav = " - m_k * g" if n == 0 else (" + c * g" if n == 1 else "")
        L.append("    fx = k1 - k3")
        L.append(f"    fz = k1 + k2{grav}")
        # (n + 1) u_{n+1} = (f_n + c n u_n) / m: the division by m and by n + 1 one
        # multiplication by im_{n+1} = 1 / (m (n + 1)), off the recurrence's critical path
        L.append(f"    im{n + 1} = im * {_inv(n + 1)}")
        if n == 0:
            L.append("    u1 = fx * im1")
            L.append("    w1 = fz * im1")
        else:
            L.append(f"    u{n + 1} = (fx + c * {n}.0 * u{n}) * im{n + 1}")
            L.append(f"    w{n + 1} = (fz + c * {n}.0 * w{n}) * im{n + 1}")
        L.append(f"    x{n + 1} = u{n} * {_inv(n + 1)}")
        L.append(f"    z{n + 1} = w{n} * {_inv(n + 1)}")
    for n in range(p + 1):
        L.append(f"    C[0, {n}] = x{n}")
        L.append(f"    C[1, {n}] = z{n}")
        L.append(f"    C[2, {n}] = u{n}")
        L.append(f"    C[3, {n}] = w{n}")
    for n in range(p):
        L.append(f"    W[2, {n}] = v{n}")
    return L


def _method12(p: int, which: int) -> list[str]:
    """Method I (which = 1: chi, eta in tau) or II (which = 2: beta, xi in mu)."""
    L = ["    a = prm[I_AW]", "    b11 = prm[I_B11]", "    b12 = prm[I_B12]", "    b21 = prm[I_B21]",
         "    b22 = prm[I_B22]", "    f11 = prm[I_F11]", "    f12 = prm[I_F12]",
         "    f21 = prm[I_F21]", "    f22 = prm[I_F22]",
         "    K0 = 1.0 - s_k" if which == 1 else "    K0 = s_k",
         "    X0 = y[0]", "    Y0 = y[1]", "    P0 = y[2]", "    Q0 = y[3]"]
    for n in range(p):
        L.append(f"    E{n} = {_mul('Y', 'P', n)}")
        L.append(f"    Qq{n} = {_square('Q', n)}")
        L.append(f"    G{n} = Qq{n} + {_square('E', n)}")
        if n == 0:
            L.append("    sG0 = math.sqrt(G0)")
            L.append("    iG0 = 1.0 / sG0")
            L.append("    hG0 = 0.5 * iG0")
        else:
            L.append(f"    sG{n} = {_sqrt('G', 'sG', n, 'hG0')}")
            L.append(f"    iG{n} = {_recip('sG', 'iG', n)}")
        L.append(f"    e2{n} = {_square('Y', n)}")
        if which == 1:
            L.append(f"    e3{n} = {_mul('e2', 'Y', n)}")
            L.append(f"    th{n} = {_mul('e3', 'iG', n)}")
            L.append(f"    thE{n} = {_mul('th', 'E', n)}")
            L.append(f"    thQ{n} = {_mul('th', 'Q', n)}")
            L.append(f"    sE{n} = {_mul('sG', 'E', n)}")
            L.append(f"    sQ{n} = {_mul('sG', 'Q', n)}")
            L.append(f"    eQ{n} = {_mul('Y', 'Qq', n)}")
            L.append(f"    R1 = b11 * thE{n} + b12 * thQ{n} - f11 * sE{n} - f12 * sQ{n}")
            L.append(f"    R2 = b21 * thE{n} + b22 * thQ{n} - f21 * sE{n} - f22 * sQ{n}")
            r2 = f"R2 + K0 * (eQ{n} - a * e3{n})"
            if n:
                r2 += f" - (eQ{n - 1} - a * e3{n - 1})"
            L.append(f"    r2 = {r2}")
            L.append(f"    dA{n} = K0 * e3{n}" + (f" - e3{n - 1}" if n else ""))
            L.append(f"    dB{n} = K0 * e2{n}" + (f" - e2{n - 1}" if n else ""))
            if n == 0:
                L.append("    idA0 = 1.0 / dA0")
                L.append("    idB0 = 1.0 / dB0")
            L.append(f"    d1{n} = {_div_acc('R1', 'dA', 'd1', n)}")
            L.append(f"    d2{n} = {_div_acc('r2', 'dB', 'd2', n)}")
        else:
            L.append(f"    th{n} = {_mul('e2', 'iG', n)}")
            L.append(f"    xs{n} = {_mul('Y', 'sG', n)}")
            L.append(f"    thE{n} = {_mul('th', 'E', n)}")
            L.append(f"    thQ{n} = {_mul('th', 'Q', n)}")
            L.append(f"    xE{n} = {_mul('xs', 'E', n)}")
            L.append(f"    xQ{n} = {_mul('xs', 'Q', n)}")
            L.append(f"    R1 = -b11 * thE{n} + b12 * thQ{n} + f11 * xE{n} - f12 * xQ{n}")
            L.append(f"    R2 = -b21 * thE{n} + b22 * thQ{n} + f21 * xE{n} - f22 * xQ{n}")
            r2 = f"K0 * (Qq{n} + a * e2{n}) - R2"
            if n:
                r2 += f" + Qq{n - 1} + a * e2{n - 1}"
            L.append(f"    r2 = {r2}")
            L.append(f"    dA{n} = K0 * e2{n}" + (f" + e2{n - 1}" if n else ""))
            L.append(f"    dB{n} = K0 * Y{n}" + (f" + Y{n - 1}" if n else ""))
            if n == 0:
                L.append("    idA0 = 1.0 / dA0")
                L.append("    idB0 = 1.0 / dB0")
            L.append(f"    d1{n} = {_div_acc('R1', 'dA', 'd1', n)}")
            L.append(f"    d2{n} = {_div_acc('r2', 'dB', 'd2', n)}")
        L.append(f"    P{n + 1} = d1{n} * {_inv(n + 1)}")
        L.append(f"    Q{n + 1} = d2{n} * {_inv(n + 1)}")
        L.append(f"    X{n + 1} = P{n} * {_inv(n + 1)}")
        L.append(f"    Y{n + 1} = Q{n} * {_inv(n + 1)}")
    for n in range(p + 1):
        L.append(f"    C[0, {n}] = X{n}")
        L.append(f"    C[1, {n}] = Y{n}")
        L.append(f"    C[2, {n}] = P{n}")
        L.append(f"    C[3, {n}] = Q{n}")
    for n in range(p):
        L.append(f"    W[2, {n}] = sG{n}")
    return L


_HEADER = '''"""Generated by gravturn.series.codegen: method {method}, order {order}. Do not edit."""
import math

import numba
import numpy as np

from gravturn.dynamics import (I_A, I_AW, I_B, I_B11, I_B12, I_B21, I_B22, I_C, I_CAE, I_ELL,
                               I_F11, I_F12, I_F21, I_F22, I_G, I_KA, I_M0, I_SAE, I_T, I_VSTAR,
                               I_X0, I_Z0)
from gravturn._jit import inline_kernel
from gravturn.series.lanes import LANES
from gravturn.series.codegen import body as _body
from gravturn.series.simd import lane_intrinsic, quiet_intrinsics
{imports}

# strict IEEE arithmetic (no fast-math flags): the same source gives the same bits wherever
# LLVM inlines it, which the sweep's bit-equality with simulate relies on (fast math gained ~10%
# and broke it: an inlined copy rounded an error estimate differently)
_jit = numba.njit(cache=True, nogil=True, error_model="numpy")

# the recurrence below on LANES trajectories at once, as vector instructions (bit-identical)
coefficients_lanes = lane_intrinsic(_body({method}, {order}), LANES)
# the quiet steps' event tests and state update on LANES trajectories at once (bit-identical)
quiet_event, quiet_state = quiet_intrinsics({order}, LANES)


@_jit
def coefficients(s_k, y, prm, C, W):
'''


def _function_source(fn, name: str) -> str:
    src = textwrap.dedent(inspect.getsource(fn.py_func if hasattr(fn, "py_func") else fn))
    lines = src.splitlines()
    start = next(i for i, ln in enumerate(lines) if ln.startswith(f"def {name}("))
    return "\n".join(lines[start:])


def compile_summary() -> str:
    """:data:`compile_seconds` as one line (``method/order[/batch]: seconds``), or "none"."""
    return ", ".join(f"{'/'.join(str(x) for x in k)}: {v:.2f} s"
                     for k, v in sorted(compile_seconds.items(), key=str)) or "none"


def body(method: int, order: int) -> list[str]:
    """The statements of the generated ``coefficients`` of ``method`` (1, 2, 3) at ``order``."""
    return _method3(order) if method == 3 else _method12(order, method)


def _imports(copies) -> str:
    """The import lines of the names the copied functions read from their modules' globals
    (the kernels, tables and constants they call and index with), each from the module whose
    ``__all__`` lists it.  ``copies``: pairs of a function and the text of its copy; a name
    that the copy no longer reads (a call replaced by the generated kernel's) or that the
    generated module defines itself (:data:`_DEFINED`) is left out."""
    homes = [importlib.import_module(f"gravturn.series.{m}") for m in _HOMES]
    by_home: dict[str, set[str]] = {}
    for fn, text in copies:
        py = getattr(fn, "py_func", fn)
        code = text.replace(py.__doc__ or "", "")
        for name in py.__code__.co_names:
            if (name in _DEFINED or name not in py.__globals__ or
                    inspect.ismodule(py.__globals__[name]) or
                    not re.search(rf"\b{name}\b", code)):
                continue
            home = next((m.__name__ for m in homes if name in m.__all__), None)
            if home is None:
                raise RuntimeError(f"codegen: {name}, which the step loop uses, is in no "
                                   "module's __all__")
            by_home.setdefault(home, set()).add(name)
    return "\n".join(textwrap.fill(f"from {home} import ({', '.join(sorted(names))})", 96,
                                   subsequent_indent=" " * (len(home) + 14))
                     for home, names in sorted(by_home.items()))


#: The modules whose public names the copied step loops may use (see :func:`_imports`).
_HOMES = ("job", "recurrence", "event_location", "stepping", "lanes", "batch", "variables",
          "arithmetic")

#: What the generated module defines or imports itself: its recurrence, the SIMD kernels, the
#: copies, the lane width.
_DEFINED = {"coefficients", "coefficients_lanes", "quiet_event", "quiet_state", "propagate",
            "quiet_steps", "propagate_lanes", "propagate_batch", "LANES"}


def source(method: int, order: int) -> str:
    """Python source of the generated module for ``method`` (1, 2, 3) and ``order``: the
    unrolled recurrences, the step loop :func:`~gravturn.series.stepping.propagate` calling
    them, its lock-step lane version :func:`~gravturn.series.lanes.propagate_lanes` calling
    their SIMD form (:mod:`gravturn.series.simd`) and a copy of its quiet lane steps
    (:func:`~gravturn.series.lanes.quiet_steps`) calling the SIMD event tests and state update
    (:func:`gravturn.series.simd.quiet_intrinsics`), and the batch loop
    :func:`~gravturn.series.batch.propagate_batch` calling both (copied from their source, so
    that they cannot drift apart; the names they use imported from where they live)."""
    from . import batch, lanes, stepping
    fns = (stepping.propagate, lanes.quiet_steps, lanes.propagate_lanes, batch.propagate_batch)
    prop, quiet, lanes, whole = (_function_source(fn, getattr(fn, "py_func", fn).__name__)
                                 for fn in fns)

    def call_generated(text: str, call: str, generated: str) -> str:
        if call not in text:
            raise RuntimeError(f"codegen: the step loop no longer calls {call.split('(')[0]} "
                               "as expected")
        return text.replace(call, generated)

    prop = call_generated(prop, "method_coefficients(method, s, y, order, prm, C, W)",
                          "coefficients(s, y, prm, C, W)")
    quiet = call_generated(quiet, "quiet_event_by_lane(CT, WT, HS, ev, e, order, g, hp, QF)",
                           "quiet_event(CT, WT, HS, ev, e, order, g, hp, QF)")
    quiet = call_generated(quiet, "quiet_state_by_lane(CT, HS, SC, order, hp, YN, EN)",
                           "quiet_state(CT, HS, SC, order, hp, YN, EN)")
    lanes = call_generated(lanes, "coefficients_by_lane(method, S, Y, order, prm, CT, WT)",
                           "coefficients_lanes(S, Y, prm, CT, WT)")
    imports = _imports(zip(fns, (prop, quiet, lanes, whole)))
    return (_HEADER.format(method=method, order=order, imports=imports) +
            "\n".join(body(method, order)) + "\n\n\n@_jit\n" + prop +
            "\n\n\n@inline_kernel\n" + quiet + "\n\n\n@_jit\n" + lanes +
            "\n\n\n@_jit\n" + whole + "\n")


def generated_propagate(method: int, order: int) -> Callable | None:
    """The compiled step loop specialised for ``method`` and ``order`` (None if unavailable).

    Thread-safe: the sweep's threads ask for the same kernel at once on its first use; one
    writes, imports and compiles it, the others wait for it."""
    key = (method, order)
    if key in _CACHE:
        return _CACHE[key]
    if not (ENABLED and _jit.JIT_ENABLED) or method not in (1, 2, 3) or not 4 <= order <= MAX_ORDER:
        return None
    with _LOCK:
        if key in _CACHE:
            return _CACHE[key]
        return _generate(method, order)


def _generate(method: int, order: int) -> Callable | None:
    key = (method, order)
    t = time.perf_counter()
    name = f"gravturn_generated_m{method}_p{order}"
    path = os.path.join(_jit.CACHE_DIR, name + ".py")
    src = source(method, order)
    try:
        old = open(path).read() if os.path.exists(path) else None
        if old != src:
            tmp = path + f".{os.getpid()}.{threading.get_ident()}.tmp"
            with open(tmp, "w") as fh:
                fh.write(src)
            os.replace(tmp, path)  # atomic: concurrent processes see a whole file
        spec = importlib.util.spec_from_file_location(name, path)
        mod = importlib.util.module_from_spec(spec)
        sys.modules[name] = mod
        spec.loader.exec_module(mod)
    except OSError:
        return None
    fn = mod.propagate
    with announce(f"compiling the kernels of method {_NAMES[method]}, order {order} (once per "
                  "machine)"):
        _warm_up(fn, method, order)  # compile (first use on the machine) or load from the cache
    _BATCH[key] = mod.propagate_batch
    _LANES[key] = mod.propagate_lanes
    compile_seconds[key] = time.perf_counter() - t
    _CACHE[key] = fn  # last: the lock-free readers see a complete entry
    return fn


def generated_batch(method: int, order: int) -> Callable | None:
    """The batch loop of the generated module for ``method`` and ``order`` (None if
    unavailable); compiled on its first call (once per machine, then loaded from the disk
    cache)."""
    if generated_propagate(method, order) is None:
        return None
    key = (method, order)
    fn = _BATCH[key]
    if (method, order, "batch") not in compile_seconds:
        with _LOCK:
            if (method, order, "batch") not in compile_seconds:
                t = time.perf_counter()
                with announce(f"compiling the batch kernels of method {_NAMES[method]}, order "
                              f"{order} (once per machine)"):
                    _warm_up_batch(fn, method, order)  # compile (first use) or load
                compile_seconds[(method, order, "batch")] = time.perf_counter() - t
    return fn


def _tiny_problem(method: int, order: int):
    import numpy as np
    from ..dynamics import N_PARAMS
    from .event_location import linearize_events
    from .job import make_job
    prm = np.zeros(N_PARAMS)
    prm[0], prm[1], prm[2], prm[10], prm[13], prm[14] = 1.0, 1.0, 10.0, 1.0, 1.0, 1.0
    prm[15] = prm[18] = 1.0
    s0, s1 = (0.0, 0.1) if method != 2 else (1.0, 0.9)
    ev = linearize_events(np.array([[3.0, 0.0, -1.0, 0.0]]), method, prm)  # speed sign, recorded
    return prm, make_job(s0, s1, 1e-6, order, 3, np.ones(4)), ev


def _warm_up(fn: Callable, method: int, order: int) -> None:
    """Call ``fn`` once on a small valid problem with the argument types of real calls."""
    import numpy as np
    prm, job, ev = _tiny_problem(method, order)
    with np.errstate(all="ignore"):
        fn(method, np.array([0.0, 1.0, 0.5, 0.5]), prm, job, ev)


def _warm_up_batch(fn: Callable, method: int, order: int) -> None:
    """Call the batch loop ``fn`` once on two rows of one group (so that the lane loop is
    compiled too) with the argument types of the sweep's calls."""
    import numpy as np
    from .batch import B_COLUMNS
    prm, job, ev = _tiny_problem(method, order)
    X0 = np.array([[0.0, 1.0, 0.7, 45.0], [0.0, 1.0, 0.7, 40.0]])
    with np.errstate(all="ignore"):
        fn(method, X0, True, prm[None, :].copy(), np.zeros(2, dtype=np.int64), job[None, :].copy(),
           ev[None].copy(), np.empty((2, B_COLUMNS)))
