"""Batch throughput: gravturn.sweep against heyoka's batch integrator, and how cost grows.

Run:  python benchmarks/bench_batch.py [--n 10000] [--tol 1e-12]

(b) ``--n`` launch angles evenly spaced over 70..89 deg (paper-regular otherwise) to burn-out
    at ``--tol``: gravturn.sweep on 1 and on all cores against heyoka's taylor_adaptive_batch
    (one thread, SIMD batches of the recommended size).  heyoka integrates every angle to t1
    without an event (a ground impact at low angles is not stopped), which favours it.
    (heyoka's ensemble_propagate_until_batch is not used: it copies the integrator for every
    batch, which costs more than the integration here.)
(c) cost against tolerance (1e-6 .. 1e-15), burn time (the propellant mass scaled) and batch
    size.

Every figure is measured in this run; ratios are against heyoka measured in the same process.
"""

from __future__ import annotations

import argparse
import os

import numpy as np

import gravturn as gt

import _heyoka
from _timing import best, compile_report, interleaved


def heyoka_batch(case, tol, angles):
    sys_ = _heyoka.system(case)
    if sys_ is None:
        return None
    import heyoka as hy
    la = case.launch
    bs = hy.recommended_simd_size()
    n = angles.size
    n_pad = -(-n // bs) * bs
    g = np.radians(np.concatenate([angles, np.full(n_pad - n, angles[-1])]))
    s0 = la.speed
    Y0 = np.stack([np.full(n_pad, la.x0), np.full(n_pad, la.z0), s0 * np.cos(g), s0 * np.sin(g)])
    ta = hy.taylor_adaptive_batch(sys_, Y0[:, :bs].copy(), time=np.full(bs, la.t0), tol=tol)

    def serial():
        out = np.empty((4, n_pad))
        for j in range(0, n_pad, bs):
            ta.set_time(np.full(bs, la.t0))
            ta.state[:] = Y0[:, j:j + bs]
            ta.propagate_until(np.full(bs, case.t1))
            out[:, j:j + bs] = ta.state
        return out

    return serial


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=10_000)
    ap.add_argument("--tol", type=float, default=1e-12)
    ap.add_argument("--rounds", type=int, default=7)
    args = ap.parse_args()
    case = gt.preset("paper-regular")
    angles = np.linspace(70.0, 89.0, args.n)
    cpus = os.cpu_count() or 1
    print(f"(b) {args.n} launch angles 70..89 deg, paper-regular, tol {args.tol:g}, "
          f"{cpus} CPUs; best of {args.rounds} interleaved rounds")
    contenders = []
    for wk in (1, cpus):
        contenders.append((f"gravturn.sweep, {wk} thread(s)",
                           lambda wk=wk: gt.sweep(case, {"launch.gamma_deg": angles},
                                                  tol=args.tol, workers=wk, progress=False)))
    res = gt.sweep(case, {"launch.gamma_deg": angles}, tol=args.tol, progress=False)
    print(f"    gravturn statuses: {res.counts()}")
    serial = heyoka_batch(case, args.tol, angles)
    if serial is not None:
        import heyoka as hy
        contenders.append((f"heyoka taylor_adaptive_batch (simd {hy.recommended_simd_size()}), "
                           "1 thread", serial))
    # one timing of each contender per round, so that all of them see the same spells of a
    # noisy machine; the best of the rounds for each
    T = interleaved([(fn, 1) for _, fn in contenders], args.rounds)
    rows = [(name, t) for (name, _), t in zip(contenders, T.min(axis=0))]
    if serial is not None:
        ok = res.ok
        Y = serial()[:, :args.n]
        G = np.stack([res.x, res.z, res.u, res.w])[:, ok]
        H = Y[:, ok]
        # positions relative to the distance flown, velocities to the speed (x1 passes through
        # zero near 85.5 deg, where a plain relative difference means nothing)
        r = np.hypot(H[0], H[1])
        v = np.hypot(H[2], H[3])
        dev = np.max(np.abs(G - H) / np.stack([r, r, v, v]), axis=0)
        print(f"    difference of the burn-out state, gravturn vs heyoka (position / distance, "
              f"velocity / speed): median {np.median(dev):.1e}, max {dev.max():.1e}")
    t_ref = rows[-1][1]
    print(f"{'integrator':60s} {'total':>10s} {'per traj':>10s} {'traj/s':>10s} {'vs heyoka':>12s}")
    for name, t in rows:
        print(f"{name:60s} {t * 1e3:8.1f} ms {t / args.n * 1e6:7.2f} us {args.n / t:10.0f} "
              f"{t_ref / t:11.2f}x")
    if serial is not None:
        # the throughput ratio within each round (neighbours in time): its spread is the noise
        q = T[:, -1:] / T[:, :-1]
        for k, (name, _) in enumerate(rows[:-1]):
            print(f"    {name} vs heyoka, round by round: median {np.median(q[:, k]):.2f}x "
                  f"(range {q[:, k].min():.2f}-{q[:, k].max():.2f}x over {args.rounds} rounds)")

    print("\n(c) cost growth, gravturn.sweep of 2000 angles 80..89 deg on all cores")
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
        t = best(lambda c=c: gt.sweep(c, {"launch.gamma_deg": a2}, tol=args.tol, progress=False))
        r = gt.sweep(c, {"launch.gamma_deg": a2}, tol=args.tol, progress=False)
        print(f"{c.burn_time:8.1f} s {t / a2.size * 1e6:9.2f} {np.mean(r.n_steps):7.1f}")
    print(f"{'batch':>10s} {'us/traj':>9s}")
    for nb in (10, 100, 1000, 10_000):
        ab = np.linspace(80.0, 89.0, nb)
        t = best(lambda ab=ab: gt.sweep(case, {"launch.gamma_deg": ab}, tol=args.tol,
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
    n = 2000
    T = interleaved([(lambda: run_scalar(n, S, Y, prm, C1, W1), 1),
                     (lambda: run_lanes(n, S, Y, prm, C2, W2), 1)], 7)
    same = np.array_equal(C1[:, :4], C2[:4].transpose(2, 0, 1))
    return T.min(axis=0) / (n * L), same, order


if __name__ == "__main__":
    main()
    (t_s, t_l), same, order = lane_kernel(1e-12)
    print(f"\n(d) coefficient recurrence, method III order {order}, per trajectory and step: "
          f"scalar {t_s * 1e9:.0f} ns, 8 lanes {t_l * 1e9:.0f} ns ({t_s / t_l:.2f}x); "
          f"bit-identical: {same}")
    compile_report()
