"""Where a sweep's time goes: the pieces of one lane step, timed alone.

Run:  python benchmarks/bench_lanes.py [--tol 1e-12] [--reps 20000]

On paper-regular at ``--tol`` (method III), with eight lanes of launch states, numba loops call
each piece ``--reps`` times (best of 5 interleaved rounds): the 8-lane coefficient kernel, the
scalar kernel on the same eight states, and the quiet lane step (``gravturn.series.lanes.
quiet_steps``: step size, the always-on events' no-root tests, the state at the step's end and
its error estimate).  Printed per trajectory and step, with the ratios to the 8-lane kernel.
"""

from __future__ import annotations

import argparse
import time

import numba
import numpy as np

import gravturn as gt
from gravturn.prepared import prepare
from gravturn.series import continuation as cont
from gravturn.series import lanes as ln

from _timing import load


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--tol", type=float, default=1e-12)
    ap.add_argument("--reps", type=int, default=20000)
    args = ap.parse_args()
    run = prepare(gt.preset("paper-regular"), "III", args.tol, 100000)
    order, L = run.order, cont.LANES
    lane_k = cont.lane_kernel_address(cont.METHOD_III, order)
    scalar_k = cont.kernel_address(cont.METHOD_III, order)
    Y = np.tile(run.ys, (L, 1)) + np.outer(np.arange(L), [0.0, 0.0, 1.0, 1.0])
    PL, JL, EL = np.tile(run.prm, (L, 1)), np.tile(run.job, (L, 1)), np.tile(run.events, (L, 1, 1))

    @numba.njit
    def drive(n, piece, Y, PL, JL, EL):
        F = np.empty((ln.F_ROWS, L))
        N = np.empty((3, L), np.int64)
        ln.start_lanes(L, JL, F, N)
        PT = np.empty((PL.shape[1], L))
        EW = np.empty((EL.shape[1], EL.shape[2], L))
        ln.lane_inputs(PL, EL, PT, EW)
        CT = np.empty((5, order + 1, L))
        WT = np.empty((cont.NWORK, order + 1, L))
        C = np.empty((5, order + 1))
        W = np.empty((cont.NWORK, order + 1))
        P2 = np.empty((2, order + 1, L))
        cont.call_lane_coefficients(lane_k, F[ln.F_S], Y, order, PT, CT, WT)
        acc = 0.0
        for _ in range(n):
            if piece == 0:
                cont.call_lane_coefficients(lane_k, F[ln.F_S], Y, order, PT, CT, WT)
            elif piece == 1:
                for j in range(L):
                    cont.call_coefficients(scalar_k, F[ln.F_S, j], Y[j], order, PL[j], C, W)
            else:
                ln.quiet_steps(cont.METHOD_III, Y, CT, WT, EW, N, F, P2)
            acc += CT[0, order, 0] + C[0, order] + F[ln.F_SN, 0]
        return acc

    names = ("8-lane coefficient kernel", "scalar kernel, lane by lane", "quiet lane step")
    for piece in range(3):
        drive(10, piece, Y, PL, JL, EL)
    best = [np.inf] * 3
    for _ in range(5):
        for piece in range(3):
            t = time.perf_counter()
            drive(args.reps, piece, Y, PL, JL, EL)
            best[piece] = min(best[piece], (time.perf_counter() - t) / args.reps / L)
    print(f"paper-regular, method III, tol {args.tol:g} (order {order}), {L} lanes; best of 5 "
          f"interleaved rounds of {args.reps} calls; {load()}")
    for name, b in zip(names, best):
        print(f"  {name:30s} {b * 1e9:7.1f} ns per trajectory and step   "
              f"{b / best[0]:5.2f}x the 8-lane kernel")


if __name__ == "__main__":
    main()
