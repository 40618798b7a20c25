"""Load: a 100,000-trajectory sweep in bounded memory, and its resumption from written chunks.

Run:  python benchmarks/bench_load.py [--n 100000] [--dir DIR]

Prints the wall time, the peak resident memory of this process (``ru_maxrss``) before and after
the sweep, and the chunks loaded when the same sweep is run again from its directory.
"""

from __future__ import annotations

import argparse
import resource
import tempfile
import time

import numpy as np

import gravturn as gt

from _timing import load


def peak_mib() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=100_000)
    ap.add_argument("--dir", default=None)
    args = ap.parse_args()
    case = gt.preset("paper-regular")
    gt.sweep(case, {"launch.gamma_deg": [80.0, 85.0]}, progress=False)  # compile / load kernels
    before = peak_mib()
    root = args.dir or tempfile.mkdtemp(prefix="gravturn-load-")
    angles = np.linspace(75.0, 89.0, args.n)
    t = time.perf_counter()
    res = gt.sweep(case, {"launch.gamma_deg": angles}, progress=False, resume_dir=root)
    dt = time.perf_counter() - t
    print(f"{args.n} trajectories in {dt:.2f} s ({args.n / dt:.0f}/s), statuses {res.counts()}; "
          f"{load()}")
    print(f"peak RSS: {before:.0f} MiB before the sweep, {peak_mib():.0f} MiB after "
          f"(result arrays: {res.inputs.nbytes * 9 / 2**20:.1f} MiB)")
    t = time.perf_counter()
    again = gt.sweep(case, {"launch.gamma_deg": angles}, progress=False, resume_dir=root)
    print(f"resumed from {root}: {again.timing['chunks_loaded']} of {again.timing['chunks']} "
          f"chunks loaded in {time.perf_counter() - t:.2f} s; identical: "
          f"{np.array_equal(again.x, res.x) and again.status.tolist() == res.status.tolist()}")


if __name__ == "__main__":
    main()
