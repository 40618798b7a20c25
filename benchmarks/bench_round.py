"""Time per trajectory of method III on a round, rotating earth against the flat earth, in one
process (interleaved rounds).

Run:  python benchmarks/bench_round.py [--tol 1e-12] [--repeat 200] [--rounds 7]

The case is ``paper-regular`` (the paper's vehicle from 50 m/s at 80 deg to burn-out) flown
flat, and on the round earth turning at the earth's rate (equatorial, eastward).  Both take
simulate's lean path (one stage from a regular start: the prepared run, one kernel call); the
script also flies both on the general path (a cut-off just before the burn-out time sends a
flight there: the flight plan, its arcs, the trajectory's records), the path of multi-stage
cases, lift-off phases and events.
"""

from __future__ import annotations

import argparse
import dataclasses

import numpy as np

import gravturn as gt

from _timing import compile_report, interleaved, load


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--tol", type=float, default=1e-12)
    ap.add_argument("--repeat", type=int, default=200)
    ap.add_argument("--rounds", type=int, default=7)
    args = ap.parse_args()
    flat = gt.preset("paper-regular")
    e = flat.environment
    rnd = dataclasses.replace(flat, environment=gt.Environment(
        earth="round", rotation_rate=7.2921159e-5, rho0=e.rho0, scale_height=e.scale_height))
    t_cut = float(np.nextafter(flat.t_final, -np.inf))  # just before the end: the general path
    tol = args.tol
    contenders = [
        ("flat earth, simulate (lean path)", lambda: gt.simulate(flat, "III", tol=tol)),
        ("round, rotating earth (lean path)", lambda: gt.simulate(rnd, "III", tol=tol)),
        ("flat earth, general path", lambda: gt.simulate(flat, "III", tol=tol, t_end=t_cut)),
        ("round, rotating earth, general path",
         lambda: gt.simulate(rnd, "III", tol=tol, t_end=t_cut)),
    ]
    T = interleaved([(f, args.repeat) for _, f in contenders], args.rounds)
    best = T.min(axis=0)
    print(f"paper-regular to burn-out, method III, tol {tol:g}; best of {args.rounds} "
          f"interleaved rounds of {args.repeat} runs; {load()}")
    for (name, f), t in zip(contenders, best):
        print(f"  {name:40s} {t * 1e6:9.1f} us  steps {f().n_steps}")
    for k, what in ((0, "lean path"), (2, "general path")):
        q = T[:, k + 1] / T[:, k]
        print(f"  round / flat time, {what}: {best[k + 1] / best[k]:.2f}x best against best; "
              f"round by round median {np.median(q):.2f}x, range {q.min():.2f}-{q.max():.2f}x")


if __name__ == "__main__":
    main()
    compile_report()
