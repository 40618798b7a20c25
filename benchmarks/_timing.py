"""Timing helpers shared by the benchmark scripts (benchmarks only)."""

from __future__ import annotations

import time

import numpy as np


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
