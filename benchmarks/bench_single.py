"""Time per trajectory: gravturn's series methods against scipy DOP853 (and heyoka if installed).

Run:  python benchmarks/bench_single.py [--tol 1e-9,1e-12,1e-15] [--repeat 200]

At tol 1e-15 DOP853 cannot reach the series' accuracy (its rtol floor is 2.3e-14); it is then
run at that floor and its (larger) error is shown beside its time.

heyoka runs twice: at its best (no event) and with the terminal ground event, the stop every
gravturn flight looks for on every step (like for like with gravturn's flight).

Every figure is measured in this one run and printed as a ratio to the DOP853 baseline measured
in the same process, at equal accuracy: the DOP853 rtol is the loosest of a scan whose burn-out
error does not exceed gravturn's.  Errors are against the 30-digit burn-out state of the
paper-regular case (shared/reference/vectors.json, case_A: heyoka quad precision + mpmath).
"""

from __future__ import annotations

import argparse
import math

import numpy as np

import gravturn as gt

import _heyoka
from _timing import compile_report, interleaved, load

REF = np.array([130546.852481893017725965195965, 71753.6983086151548534795844297,
                2328.92531230849741625536371932, 777.415310518491126942893028537])


def rel_err(y):
    return float(np.max(np.abs(np.asarray(y) - REF) / np.maximum(np.abs(REF), 1.0)))


def heyoka_runner(case, tol):
    """heyoka's run of ``case`` to burn-out at ``tol`` (:func:`_heyoka.runner`), or None when
    heyoka is not installed."""
    return _heyoka.runner(case, tol) if _heyoka.available() else None


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--tol", default="1e-9,1e-12,1e-15", help="comma-separated tolerances")
    ap.add_argument("--repeat", type=int, default=200)
    args = ap.parse_args()
    case = gt.preset("paper-regular")
    for tol in (float(t) for t in args.tol.split(",")):
        one_tolerance(case, tol, args)
        print()


def one_tolerance(case, tol, args):

    print(f"paper-regular to burn-out, tol {tol:g}; best of 5 interleaved rounds of "
          f"{args.repeat} runs; {load()}")
    # DOP853 at equal accuracy (baseline)
    gt_err = rel_err(gt.simulate(case, "III", tol=tol).burnout.as_array())
    rtol = None
    for r in np.logspace(-6, math.log10(2.3e-14), 40):
        if rel_err(gt.simulate(case, "numeric", tol=float(r)).end.as_array()) <= gt_err:
            rtol = float(r)
            break
    if rtol is None:
        rtol = 2.3e-14
    dop = lambda: gt.simulate(case, "numeric", tol=rtol)  # noqa: E731
    names = ["scipy DOP853 (baseline)"]
    settings = [f"rtol {rtol:.2e}"]
    contenders = [(dop, max(3, args.repeat // 50))]
    errors = [rel_err(dop().end.as_array())]
    for m in ("III", "I", "II"):
        f = lambda m=m: gt.simulate(case, m, tol=tol)  # noqa: E731
        names.append(f"gravturn method {m}")
        settings.append(f"tol {tol:g}")
        contenders.append((f, args.repeat))
        errors.append(rel_err(f().burnout.as_array()))
    hy_run = heyoka_runner(case, tol)
    if hy_run is not None:
        # heyoka without events (its best setting) and with the terminal ground event (the
        # task gravturn's flight does: it always stops at a ground impact)
        hy_ground = _heyoka.runner(case, tol, t_events=[_heyoka.ground_event()])
        for run, what in ((hy_ground, "heyoka + ground event"),
                          (hy_run, "heyoka taylor_adaptive")):
            names.append(what)
            settings.append(f"tol {tol:g}")
            contenders.append((run, args.repeat))
            errors.append(rel_err(run()))
    T = interleaved(contenders, 5)
    times = T.min(axis=0)
    rows = list(zip(names, settings, times, errors))
    t_dop = times[0]
    print(f"{'integrator':28s} {'setting':16s} {'time/traj':>12s} {'burn-out err':>13s} "
          f"{'DOP853/this':>12s}")
    for name, setting, t, e in rows:
        print(f"{name:28s} {setting:16s} {t * 1e6:10.1f} us {e:13.2e} {t_dop / t:11.1f}x")
    if hy_run is not None:
        for j, what in ((-1, "heyoka"), (-2, "heyoka with the ground event")):
            q = T[:, 1] / T[:, j]
            print(f"gravturn III / {what} time ratio: {rows[1][2] / rows[j][2]:.2f} (best "
                  f"against best); round by round: median {np.median(q):.2f}, range "
                  f"{q.min():.2f}-{q.max():.2f}")


if __name__ == "__main__":
    main()
    compile_report()
