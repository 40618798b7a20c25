"""The equation engine's kernels (gravturn.engine, from gravturn.series.formulations).

Prints, in one process:
- the wall time to generate and compile (LLVM -O3, llvmlite MCJIT, no disk cache) the method
  III coefficient function from its expressions: unrolled at orders 10, 15, 20, 25, the 8-lane
  form at order 15, the loop form (any order);
- the time of one set of method III coefficients at order 15 (the order of the paper case at
  tol 1e-12), each called by address from a numba loop (200,000 calls, 5 interleaved rounds,
  best round): the unrolled kernel (what the step loop calls; the baseline of the ratios),
  the loop form, the 8-lane kernel per trajectory, and the engine's kernel of linear schedules
  (gravturn.series.formulations.method_iii_linear: thrust, flow and angles linear in time,
  sine and cosine series of the angles) on the same constant arc.

Run: ``python benchmarks/bench_engine.py`` (numba, llvmlite; no heyoka needed).
"""

from __future__ import annotations

import numpy as np
from numba import njit

import gravturn as gt
from gravturn.dynamics import pack
from gravturn.engine.llvm import compile_program
from gravturn.engine.taylor import decompose
from gravturn.series import continuation as cont
from gravturn.series.formulations import method_iii, method_iii_linear

from _timing import interleaved, load

ORDER = 15
REPS = 200_000


@njit
def _by_address(reps, kernel, y, order, prm, C, W):
    acc = 0.0
    for r in range(reps):
        cont.call_coefficients(kernel, 1e-3 * r, y, order, prm, C, W)
        acc += C[0, order]
    return acc


@njit
def _lanes_by_address(reps, kernel, S, Y, order, prm, CT, WT):
    acc = 0.0
    for r in range(reps):
        S[0] = 1e-3 * r
        cont.call_lane_coefficients(kernel, S, Y, order, prm, CT, WT)
        acc += CT[0, order, 0]
    return acc


def main() -> None:
    prog = decompose(method_iii())
    print(f"method III: {len(prog.series_ops)} series operations, "
          f"{len(prog.scalar_ops)} scalar ones")
    unrolled = {}
    for n in (10, 15, 20, 25):
        unrolled[n] = compile_program(prog, n)
        print(f"compile, unrolled order {n}: {unrolled[n].seconds * 1e3:.0f} ms")
    lanes = compile_program(prog, ORDER, "lanes", lanes=cont.LANES)
    print(f"compile, 8 lanes, order {ORDER}: {lanes.seconds * 1e3:.0f} ms")
    loop = compile_program(prog, None, "loop")
    print(f"compile, loop form (any order): {loop.seconds * 1e3:.0f} ms")
    linear = compile_program(decompose(method_iii_linear()), ORDER, "linear")
    print(f"compile, linear schedules, unrolled order {ORDER}: {linear.seconds * 1e3:.0f} ms")

    case = gt.preset("paper-regular")
    prm = pack(case)
    y = np.array([0.0, 0.0, case.launch.u0, case.launch.w0])
    C = np.zeros((5, ORDER + 1))
    W = np.zeros((cont.NWORK, ORDER + 1))
    L = cont.LANES
    S = np.zeros(L)
    Y = np.tile(y, (L, 1))
    PT = np.ascontiguousarray(np.tile(prm, (L, 1)).T)  # lane-minor parameters
    CT = np.zeros((5, ORDER + 1, L))
    WT = np.zeros((cont.NWORK, ORDER + 1, L))
    runs = {
        "engine, unrolled (the step loop's)": lambda r: _by_address(r, unrolled[ORDER].address, y,
                                                                    ORDER, prm, C, W),
        "engine, loop form": lambda r: _by_address(r, loop.address, y, ORDER, prm, C, W),
        "engine, 8 lanes (per trajectory)": lambda r: _lanes_by_address(r // L, lanes.address, S,
                                                                        Y, ORDER, PT, CT, WT),
        "engine, linear schedules (unrolled)": lambda r: _by_address(r, linear.address, y,
                                                                     ORDER, prm, C, W),
    }
    for f in runs.values():
        f(10)  # compile the numba drivers
    T = interleaved([(lambda f=f: f(REPS), 1) for f in runs.values()], 5).min(axis=0) / REPS
    print(f"\none set of method III coefficients at order {ORDER} (best of 5 rounds of "
          f"{REPS} calls; {load()}):")
    for (name, _), t in zip(runs.items(), T):
        print(f"  {name:36s} {t * 1e9:6.0f} ns   {t / T[0]:5.2f}x the unrolled kernel")


if __name__ == "__main__":
    main()
