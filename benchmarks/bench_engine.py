"""The equation engine's kernels (gravturn.engine) against today's hand-written ones.

Prints, in one process:
- the wall time to generate and compile (LLVM -O3, llvmlite MCJIT) the method III coefficient
  function from its expressions: the loop form (order a run-time argument) and the unrolled
  form at orders 10, 15, 20, 25;
- the time of one call of the coefficients of method III at order 15 (the order of the paper
  case at tol 1e-12), each called from a numba loop (200,000 calls, 5 interleaved rounds,
  best round): the engine's loop and unrolled forms, gravturn.series.method3.coefficients (the
  numba loop kernel) and the numba kernel that gravturn.series.codegen unrolls for order 15
  (today's fast path, the baseline of the ratios);
- the first compile (or disk-cache load) of today's generated step loop in this process, for
  comparison with the engine's compile times;
- the same engine kernel called from a numba function that receives it as a first-class
  function argument (numba's WrapperAddressProtocol): that function is compiled (and cached)
  once, and a kernel compiled later at a new address runs through it without recompiling --
  the route by which one numba step loop can drive every generated kernel.

Run: ``python benchmarks/bench_engine.py`` (numba, llvmlite; no heyoka needed).
"""

from __future__ import annotations

import ctypes
import sys
import time

import numba.experimental.function_type  # noqa: F401 - registers typeof for WAP objects
import numpy as np
from numba import njit, types

import gravturn as gt
from gravturn.dynamics import P, pack
from gravturn.engine.formulations import method_iii
from gravturn.engine.llvm import compile_program
from gravturn.engine.taylor import decompose
from gravturn.series import codegen, method3

ORDER = 15
REPS = 200_000


def main() -> None:
    prog = decompose(method_iii())
    print(f"method III: {len(prog.series_ops)} series operations, "
          f"{len(prog.scalar_ops)} scalar ones")
    loop = compile_program(prog)
    print(f"compile, loop form (any order): {loop.seconds * 1e3:.0f} ms")
    unrolled = {}
    for n in (10, 15, 20, 25):
        unrolled[n] = compile_program(prog, order=n)
        print(f"compile, unrolled order {n}: {unrolled[n].seconds * 1e3:.0f} ms")
    t = time.perf_counter()
    codegen.generated_propagate(3, ORDER)
    print(f"today's generated step loop, method III order {ORDER}, compile or cache load: "
          f"{time.perf_counter() - t:.2f} s")
    gen = sys.modules[f"gravturn_generated_m3_p{ORDER}"].coefficients

    case = gt.preset("paper-regular")
    prm = pack(case)
    p = np.array([prm[getattr(P, n)] for n in
                  ["T", "C", "M0", "KA", "A", "B", "CAE", "SAE", "G", "ELL", "Z0"]])
    y = np.array([0.0, 0.0, case.launch.u0, case.launch.w0])
    dptr = ctypes.POINTER(ctypes.c_double)
    proto = ctypes.CFUNCTYPE(None, ctypes.c_double, dptr, dptr, ctypes.c_int64, dptr)
    f_loop, f_unr = proto(loop.address), proto(unrolled[ORDER].address)

    def direct(f):
        """A numba loop calling the ctypes function ``f`` (bound at compile time)."""
        @njit
        def run(reps, y, p, S):
            acc = 0.0
            for r in range(reps):
                f(1e-3 * r, y.ctypes, p.ctypes, ORDER, S.ctypes)
                acc += S[0, ORDER]
            return acc
        return run

    run_loop, run_unrolled = direct(f_loop), direct(f_unr)

    @njit
    def run_numba_loop(reps, y, prm, C, W):
        acc = 0.0
        for r in range(reps):
            method3.coefficients(1e-3 * r, y, ORDER, prm, C, W)
            acc += C[0, ORDER]
        return acc

    @njit
    def run_generated(reps, y, prm, C, W):
        acc = 0.0
        for r in range(reps):
            gen(1e-3 * r, y, prm, C, W)
            acc += C[0, ORDER]
        return acc

    sig = types.void(types.float64, types.CPointer(types.float64),
                     types.CPointer(types.float64), types.int64, types.CPointer(types.float64))

    class Kernel(types.WrapperAddressProtocol):
        def __init__(self, address):
            self._address = address

        def __wrapper_address__(self):
            return self._address

        def signature(self):
            return sig

    @njit
    def run_first_class(f, reps, y, p, S):
        acc = 0.0
        for r in range(reps):
            f(1e-3 * r, y.ctypes, p.ctypes, ORDER, S.ctypes)
            acc += S[0, ORDER]
        return acc

    S = np.zeros((prog.nseries, ORDER + 1))
    t = time.perf_counter()
    run_first_class(Kernel(loop.address), 1, y, p, S)
    t_first = time.perf_counter() - t
    later = compile_program(prog, order=ORDER)  # a kernel at a new address
    t = time.perf_counter()
    run_first_class(Kernel(later.address), 1, y, p, S)
    t_again = time.perf_counter() - t
    print(f"numba driver taking the kernel as an argument: first call {t_first:.2f} s "
          f"(compile), with a new kernel {t_again * 1e3:.2f} ms (no recompilation)")
    C = np.zeros((4, ORDER + 1))
    W = np.zeros((method3.NWORK, ORDER + 1))
    runs = {"engine, loop form": lambda r: run_loop(r, y, p, S),
            "engine, unrolled": lambda r: run_unrolled(r, y, p, S),
            "numba loop kernel (method3)": lambda r: run_numba_loop(r, y, prm, C, W),
            "numba generated, unrolled": lambda r: run_generated(r, y, prm, C, W),
            "engine unrolled, as argument": lambda r: run_first_class(Kernel(later.address),
                                                                      r, y, p, S)}
    for fn in runs.values():
        fn(10)
    best = {k: np.inf for k in runs}
    for _ in range(5):
        for k, fn in runs.items():
            t = time.perf_counter()
            fn(REPS)
            best[k] = min(best[k], (time.perf_counter() - t) / REPS)
    base = best["numba generated, unrolled"]
    print(f"\none call of the method III coefficients at order {ORDER} (best of 5 rounds of "
          f"{REPS} calls):")
    for k, v in best.items():
        print(f"  {k:30s} {v * 1e9:7.0f} ns   {v / base:5.2f}x the numba generated kernel")


if __name__ == "__main__":
    main()
