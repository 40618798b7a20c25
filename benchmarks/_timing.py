"""Timing helpers shared by the benchmark scripts (benchmarks only)."""

from __future__ import annotations

import os
import time

import numpy as np

# The scripts time the sweeps' batch loop: a first sweep compiles it in this process (what
# GRAVTURN_BACKGROUND_COMPILE=0 does), before any timing, instead of flying its rows one at a
# time while a background process compiles it (gravturn.series.warmup).  bench_cold.py sets
# it for each of its runs.
os.environ.setdefault("GRAVTURN_BACKGROUND_COMPILE", "0")


def interleaved(contenders, rounds):
    """Time per call of each ``(fn, repeat)`` in each of ``rounds`` rounds, each timing
    ``repeat`` calls of every contender in turn, so that all of them see the same spells of a
    noisy machine (after one warm-up call each: compilation, caches): ``T[round, k]``."""
    for fn, _ in contenders:
        fn()
    T = np.empty((rounds, len(contenders)))
    for r in range(rounds):
        for k, (fn, repeat) in enumerate(contenders):
            t = time.perf_counter()
            for _ in range(repeat):
                fn()
            T[r, k] = (time.perf_counter() - t) / repeat
    return T


def best(fn, rounds=3):
    """Best time of one call of ``fn`` over ``rounds`` calls, after a warm-up call."""
    return float(interleaved([(fn, 1)], rounds).min())


def compile_report():
    """What the coefficient kernels cost to compile (first use on a machine) or to load from the
    disk cache (later runs) in this process: not part of any timing."""
    from gravturn.series import kernels
    got = ", ".join(f"{c}/{o}/{lanes} lanes: {s:.2f} s"
                    for (c, o, lanes), s in sorted(kernels.compile_seconds.items()))
    print(f"\ncoefficient kernels compiled or loaded (method code/order/lanes): {got or 'none'}")


def table(rows, T, n):
    """Print contenders ``rows`` (names) with the best of their rounds ``T[:, k]`` (s per run of
    ``n`` points): total, per point, points per second."""
    print(f"{'contender':58s} {'total':>10s} {'per point':>10s} {'points/s':>10s}")
    for name, t in zip(rows, T.min(axis=0)):
        print(f"{name:58s} {t * 1e3:8.1f} ms {t / n * 1e6:7.2f} us {n / t:10.0f}")


def ratio(T, k_gt, k_ref, what):
    """Print and return the throughput of contender ``k_gt`` over that of ``k_ref``
    (> 1: ``k_gt`` is faster): best against best, and round by round (neighbours in time; the
    spread is this machine's noise)."""
    b = T[:, k_ref].min() / T[:, k_gt].min()
    q = T[:, k_ref] / T[:, k_gt]
    slower = f" (the other is {1 / b:.3g} times faster)" if b < 1 else ""
    print(f"  {what}: {b:.3g}x{slower} best against best; round by round median "
          f"{np.median(q):.3g}x, range {q.min():.3g}-{q.max():.3g}x over {T.shape[0]} rounds")
    return b


def load():
    """The load averages (1, 5, 15 min) of this machine, as ``uptime`` prints them."""
    import os
    return "load average: " + ", ".join(f"{x:.2f}" for x in os.getloadavg())
