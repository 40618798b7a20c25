"""Batch throughput: gravturn.sweep against heyoka's batch integrator, and how cost grows.

Run:  python benchmarks/bench_batch.py [--n 10000] [--tol 1e-12] [--rounds 9] [--workers 1,2]

(b) ``--n`` launch angles evenly spaced over 70..89 deg (paper-regular otherwise) to burn-out
    at ``--tol``, like for like: gravturn.sweep with ``workers=k`` threads against heyoka's
    ``taylor_adaptive_batch`` at SIMD widths 4, 8 and 16 in ``k`` processes (each process
    integrates its share of the angles; the time is the wall time of the group), for each ``k``
    of ``--workers``.  heyoka runs at the loosest tolerance whose burn-out errors (median and
    maximum over a sample of the angles, against heyoka in extended precision at tol 1e-19)
    are at most gravturn's.  heyoka runs twice: without an event (its fastest: no event
    detection, a ground impact, the lowest angles, flies on to t1 where gravturn stops) and with
    the ground event gravturn always locates, the impact state taken there (the same job;
    ``_heyoka.batch_runner``'s fastest form of it); ratios against both.
    (heyoka's ensemble_propagate_until_batch is not used: it copies the integrator for every
    batch, which costs more than the integration here.)
(c) cost against tolerance (1e-6 .. 1e-15), burn time (the propellant mass scaled) and batch
    size.
(d) the 8-lane coefficient kernel against the scalar one.

All contenders of (b) are timed in interleaved rounds in this one process (the heyoka
processes are driven from it), so every ratio compares runs that saw the same spells of a
noisy machine.
"""

from __future__ import annotations

import argparse
import os

import numpy as np

import gravturn as gt

import _heyoka
from _timing import best, compile_report, interleaved, load
from _versus import heyoka_contenders, race


def accuracy(case, angles, res, tol, sample):
    """The heyoka tolerance of equal accuracy, from a sample of the angles gravturn flies to
    burn-out: prints what was compared and returns that tolerance."""
    idx = np.flatnonzero(res.ok)
    idx = idx[np.linspace(0, idx.size - 1, sample).astype(int)]
    Y0 = _heyoka.initial_states(case, angles[idx])
    R = _heyoka.reference(case, Y0)
    G = np.stack([res.x, res.z, res.u, res.w])[:, idx]
    g_err = _heyoka.burnout_error(G, R)
    tight = gt.sweep(case, {"launch.gamma_deg": angles[idx]}, tol=1e-15, progress=False)
    t_err = _heyoka.burnout_error(np.stack([tight.x, tight.z, tight.u, tight.w]), R)
    tols = [f * tol for f in (10, 5, 2, 1, 0.5, 0.2, 0.1, 0.05, 0.02, 0.01)]
    hy_tol, h_err, tried = _heyoka.matching_tol(
        lambda t: _heyoka.burnout_error(_heyoka.batch_runner(case, Y0, t, 4)(), R), g_err, tols)
    print(f"    accuracy: {sample} of the angles that reach burn-out, burn-out state against "
          f"heyoka in extended precision (long double, tol 1e-19); error = max(position error /"
          f" distance, velocity error / speed)")
    print(f"      gravturn tol {tol:g}: median {np.median(g_err):.2e}, max {g_err.max():.2e}"
          f"  (gravturn tol 1e-15: median {np.median(t_err):.1e}, max {t_err.max():.1e})")
    print("      heyoka tolerances tried (median, max): " + "; ".join(
        f"{t:.0e}: {m:.2e}, {x:.2e}" for t, m, x in tried))
    print(f"      -> heyoka at tol {hy_tol:.0e}: median {np.median(h_err):.2e}, "
          f"max {h_err.max():.2e}")
    return hy_tol, idx, R


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=10_000)
    ap.add_argument("--tol", type=float, default=1e-12)
    ap.add_argument("--rounds", type=int, default=9)
    ap.add_argument("--workers", default="1,2", help="thread / process counts, comma-separated")
    ap.add_argument("--sample", type=int, default=48, help="angles of the accuracy check")
    ap.add_argument("--parts", default="bcd", help="which parts to run (b, c, d)")
    args = ap.parse_args()
    case = gt.preset("paper-regular")
    if "b" in args.parts:
        batch(case, args)
    if "c" in args.parts:
        growth(case, args.tol)
    if "d" in args.parts:
        (t_s, t_l), same, order = lane_kernel(1e-12)
        print(f"\n(d) coefficient recurrence, method III order {order}, per trajectory and "
              f"step: scalar {t_s * 1e9:.0f} ns, 8 lanes {t_l * 1e9:.0f} ns "
              f"({t_s / t_l:.2f}x); bit-identical: {same}; {load()}")


def batch(case, args):
    angles = np.linspace(70.0, 89.0, args.n)
    ks = [int(k) for k in args.workers.split(",")]
    print(f"(b) {args.n} launch angles 70..89 deg, paper-regular, gravturn tol {args.tol:g}, "
          f"{os.cpu_count()} CPUs, {load()}")
    res = gt.sweep(case, {"launch.gamma_deg": angles}, tol=args.tol, progress=False)
    print(f"    gravturn statuses: {res.counts()}")
    names, fns, procs = [], [], []
    for k in ks:
        names.append(f"gravturn.sweep, {k} thread(s)")
        fns.append(lambda k=k: gt.sweep(case, {"launch.gamma_deg": angles}, tol=args.tol,
                                        workers=k, progress=False))
    hy_tol = Y0 = None
    if _heyoka.available():
        hy_tol, idx, R = accuracy(case, angles, res, args.tol, args.sample)
        Y0 = _heyoka.initial_states(case, angles)
        hn, hf, procs = heyoka_contenders(case, Y0, hy_tol, idx, R, ks, "heyoka batch")
        names += hn
        fns += hf
    race(names, fns, procs, args.rounds, args.n, ks, res, case, Y0, hy_tol)

def growth(case, tol_b):
    print(f"\n(c) cost growth, gravturn.sweep of 2000 angles 80..89 deg on all cores ({load()})")
    a2 = np.linspace(80.0, 89.0, 2000)
    print(f"{'tolerance':>10s} {'us/traj':>9s} {'steps':>7s}")
    for tol in (1e-6, 1e-9, 1e-12, 1e-15):
        t = best(lambda tol=tol: gt.sweep(case, {"launch.gamma_deg": a2}, tol=tol, progress=False))
        r = gt.sweep(case, {"launch.gamma_deg": a2}, tol=tol, progress=False)
        print(f"{tol:10.0e} {t / a2.size * 1e6:9.2f} {np.mean(r.n_steps):7.1f}")
    print(f"{'burn time':>10s} {'us/traj':>9s} {'steps':>7s}")
    for frac in (0.25, 0.5, 1.0):
        c = gt.preset("paper-regular",
                      [f"vehicle.propellant_mass={case.vehicle.propellant_mass * frac!r}"])
        t = best(lambda c=c: gt.sweep(c, {"launch.gamma_deg": a2}, tol=tol_b, progress=False))
        r = gt.sweep(c, {"launch.gamma_deg": a2}, tol=tol_b, progress=False)
        print(f"{c.burn_time:8.1f} s {t / a2.size * 1e6:9.2f} {np.mean(r.n_steps):7.1f}")
    print(f"{'batch':>10s} {'us/traj':>9s}")
    for nb in (10, 100, 1000, 10_000):
        ab = np.linspace(80.0, 89.0, nb)
        t = best(lambda ab=ab: gt.sweep(case, {"launch.gamma_deg": ab}, tol=tol_b,
                                         progress=False))
        print(f"{nb:10d} {t / nb * 1e6:9.2f}")


def lane_kernel(tol):
    """(d) The coefficient recurrence of paper-regular's method III at ``tol``'s order: the
    generated scalar kernel called for 8 states against the 8-lane kernel on the same 8
    (numba loops around both, calling them by address)."""
    import numba
    from gravturn.prepared import prepare
    from gravturn.series import continuation as cont
    run = prepare(gt.preset("paper-regular"), "III", tol, 100_000)
    order, prm, ys = run.order, run.prm, run.ys
    scalar = cont.kernel_address(cont.METHOD_III, order)
    lanes = cont.lane_kernel_address(cont.METHOD_III, order)
    L = cont.LANES

    @numba.njit
    def run_scalar(n, S, Y, prm, C, W):
        for _ in range(n):
            for j in range(S.shape[0]):
                cont.call_coefficients(scalar, S[j], Y[j], order, prm, C[j], W[j])

    @numba.njit
    def run_lanes(n, S, Y, prm, C, W):
        for _ in range(n):
            cont.call_lane_coefficients(lanes, S, Y, order, prm, C, W)

    S = np.linspace(0.0, 10.0, L)
    Y = ys + np.outer(np.arange(L), [3.0, 5.0, -2.0, 1.5])
    C1, C2 = np.empty((L, 5, order + 1)), np.empty((5, order + 1, L))  # lanes: lane-minor
    W1, W2 = np.empty((L, cont.NWORK, order + 1)), np.empty((cont.NWORK, order + 1, L))
    PT = np.ascontiguousarray(np.tile(prm, (L, 1)).T)  # the lane form's parameters: lane-minor
    n = 2000
    T = interleaved([(lambda: run_scalar(n, S, Y, prm, C1, W1), 1),
                     (lambda: run_lanes(n, S, Y, PT, C2, W2), 1)], 7)
    same = np.array_equal(C1[:, :4], C2[:4].transpose(2, 0, 1))
    return T.min(axis=0) / (n * L), same, order


if __name__ == "__main__":
    main()
    compile_report()
