"""Monte Carlo over vehicle keys: gravturn.monte_carlo against heyoka's batch integrator with
runtime parameters, like for like, and where gravturn's time per sample goes.

Run:  python benchmarks/bench_mc.py [--samples 10000] [--tol 1e-12] [--rounds 5]
                                    [--workers 1,2] [--profile 2000]

``--samples`` samples of paper-regular (launch at 80 deg) with the thrust (normal, sigma 1 %),
the drag coefficient (normal, sigma 0.01) and the scale height (normal, sigma 2 %) dispersed
(``gt.monte_carlo``, seed 1), each flown to burn-out at ``--tol``: gravturn with ``workers=k``
threads against heyoka's ``taylor_adaptive_batch`` at SIMD widths 4, 8 and 16 with the same
three values as runtime parameters (``hy.par[0..2]``, ``pars=`` per batch: the very samples
gravturn drew), in ``k`` processes, for each ``k`` of ``--workers``.  heyoka runs at the
loosest tolerance whose burn-out errors (median and maximum over a sample, against heyoka in
extended precision at tol 1e-19 with the same parameters) are at most gravturn's, without an
event (its fastest) and with the ground event gravturn always locates (the same job,
``_heyoka.batch_runner``'s fastest form of it).  All contenders are timed in interleaved rounds driven from this one process.

Then (``--profile N``, 0 to skip) cProfile of ``gt.monte_carlo`` of N samples on one thread:
the 15 entries of most own time.
"""

from __future__ import annotations

import argparse
import cProfile
import io
import os
import pstats

import numpy as np

import gravturn as gt

import _heyoka
from _timing import compile_report, load
from _versus import heyoka_contenders, race


def dispersions(case):
    return {"vehicle.thrust": ("normal", 0.01 * case.vehicle.thrust),
            "vehicle.cd": ("normal", 0.01),
            "environment.scale_height": ("normal", 0.02 * case.environment.scale_height)}


def accuracy(case, Y0, P, res, tol, sample):
    idx = np.flatnonzero(res.ok)
    idx = idx[np.linspace(0, idx.size - 1, sample).astype(int)]
    R = _heyoka.reference(case, Y0[:, idx], P[:, idx])
    g_err = _heyoka.burnout_error(np.stack([res.x, res.z, res.u, res.w])[:, idx], R)
    tols = [f * tol for f in (10, 5, 2, 1, 0.5, 0.2, 0.1, 0.05, 0.02, 0.01)]
    hy_tol, h_err, tried = _heyoka.matching_tol(
        lambda t: _heyoka.burnout_error(
            _heyoka.batch_runner(case, Y0[:, idx], t, 4, P[:, idx])(), R), g_err, tols)
    print(f"    accuracy: {sample} of the samples, burn-out state against heyoka in extended "
          f"precision (long double, tol 1e-19, same parameters); error = max(position error / "
          f"distance, velocity error / speed)")
    print(f"      gravturn tol {tol:g}: median {np.median(g_err):.2e}, max {g_err.max():.2e}")
    print("      heyoka tolerances tried (median, max): " + "; ".join(
        f"{t:.0e}: {m:.2e}, {x:.2e}" for t, m, x in tried))
    print(f"      -> heyoka at tol {hy_tol:.0e}: median {np.median(h_err):.2e}, "
          f"max {h_err.max():.2e}")
    return hy_tol, idx, R


def _stats_text(text):
    """pstats' table without its header lines, with the paths of gravturn and of the
    interpreter's library shortened."""
    src = os.path.dirname(os.path.dirname(os.path.abspath(gt.__file__))) + os.sep
    lib = os.path.dirname(os.__file__) + os.sep
    site = os.path.dirname(os.path.dirname(np.__file__)) + os.sep
    return "\n".join(
        line.replace(src, "").replace(site, "").replace(lib, "") for line in text.splitlines()
        if line.strip() and not line.lstrip().startswith(("Ordered by", "List red"))
        and "function calls" not in line)


def profile(case, n, tol):
    gt.monte_carlo(case, dispersions(case), samples=64, seed=2, tol=tol, workers=1,
                   progress=False)
    pr = cProfile.Profile()
    pr.enable()
    res = gt.monte_carlo(case, dispersions(case), samples=n, seed=1, tol=tol, workers=1,
                         progress=False)
    pr.disable()
    s = io.StringIO()
    st = pstats.Stats(pr, stream=s)
    print(f"\ncProfile of gt.monte_carlo, {n} samples, 1 thread ({load()}): "
          f"{st.total_tt:.2f} s under the profiler, {st.total_tt / n * 1e6:.0f} us per sample; "
          f"statuses {res.counts()}")
    st.sort_stats("tottime").print_stats(15)
    print(_stats_text(s.getvalue()))
    by_file = {}
    for (file, _, _), (_, _, tt, _, _) in st.stats.items():
        key = file.split("/src/")[-1] if "/src/gravturn/" in file else (
            "numpy" if "/numpy/" in file else "other (builtins, stdlib, ...)")
        by_file[key] = by_file.get(key, 0.0) + tt
    print("\nown time by file (the 10 largest): " + "; ".join(
        f"{k} {v / st.total_tt:.0%}" for k, v in sorted(by_file.items(),
                                                        key=lambda kv: -kv[1])[:10]))
    s.seek(0)
    s.truncate()
    st.sort_stats("cumulative").print_stats(15)
    print("\nby cumulative time:")
    print(_stats_text(s.getvalue()))
    s.seek(0)
    s.truncate()
    st.sort_stats("cumulative").print_callees(r"chunk.py:\d+\(add_group\)")
    print("\nwhat the per-sample loop of a chunk (add_group) calls:")
    print(_stats_text(s.getvalue()))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--samples", type=int, default=10_000)
    ap.add_argument("--tol", type=float, default=1e-12)
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--workers", default="1,2", help="thread / process counts, comma-separated")
    ap.add_argument("--sample", type=int, default=32, help="samples of the accuracy check")
    ap.add_argument("--profile", type=int, default=2000, help="samples profiled (0: none)")
    args = ap.parse_args()
    case = gt.preset("paper-regular")
    n = args.samples
    ks = [int(k) for k in args.workers.split(",")]
    disp = dispersions(case)
    print(f"Monte Carlo, {n} samples of paper-regular, "
          + ", ".join(f"{k} normal sigma {s[1]:g}" for k, s in disp.items())
          + f"; gravturn tol {args.tol:g}; {os.cpu_count()} CPUs, {load()}")
    res = gt.monte_carlo(case, disp, samples=n, seed=1, tol=args.tol, progress=False)
    print(f"    gravturn statuses: {res.counts()}")
    assert tuple(res.names) == _heyoka.PAR_KEYS, res.names
    names, fns, procs = [], [], []
    for k in ks:
        names.append(f"gravturn.monte_carlo, {k} thread(s)")
        fns.append(lambda k=k: gt.monte_carlo(case, disp, samples=n, seed=1, tol=args.tol,
                                              workers=k, progress=False))
    hy_tol = Y0 = P = None
    if _heyoka.available():
        P = np.ascontiguousarray(res.inputs.T)
        Y0 = np.repeat(_heyoka.initial_states(case, [case.launch.gamma_deg]), n, axis=1)
        hy_tol, idx, R = accuracy(case, Y0, P, res, args.tol, args.sample)
        hn, hf, procs = heyoka_contenders(case, Y0, hy_tol, idx, R, ks, "heyoka batch + pars", P)
        names += hn
        fns += hf
    race(names, fns, procs, args.rounds, n, ks, res, case, Y0, hy_tol, P)
    if args.profile:
        profile(case, args.profile, args.tol)


if __name__ == "__main__":
    main()
    compile_report()
