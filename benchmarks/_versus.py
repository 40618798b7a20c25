"""gravturn's batch runs against heyoka's batch integrator at every width, in 1..k processes,
timed in interleaved rounds and reported as throughput ratios (bench_batch.py, bench_mc.py)."""

from __future__ import annotations

import numpy as np

import _heyoka
from _timing import interleaved, load, ratio, table

#: heyoka's SIMD batch widths tried.
WIDTHS = (4, 8, 16)


#: heyoka's two settings: without events (its fastest: a ground impact flies on to t1), and
#: with the ground event every gravturn flight locates, the impact state taken there (the same
#: job as gravturn's: ``_heyoka.batch_runner(..., ground=True)``).
SETTINGS = ((False, ""), (True, " + ground event"))


def heyoka_contenders(case, Y0, hy_tol, idx, R, ks, label, P=None):
    """``(names, fns, procs)``: heyoka's batch runs of the states ``Y0`` (runtime parameters
    ``P``) in each of :data:`SETTINGS`, at each width in ``k`` processes for each ``k`` of
    ``ks``; the one-process runs print their burn-out error on the accuracy sample ``idx``
    against the reference ``R``."""
    from _procs import Procs
    names, fns, procs = [], [], []
    for ground, what in SETTINGS:
        for k in ks:
            for wd in WIDTHS:
                if k == 1:
                    fn = _heyoka.batch_runner(case, Y0, hy_tol, wd, P, ground)
                    e = _heyoka.burnout_error(fn()[:, idx], R)
                    print(f"      heyoka{what} width {wd} (order {fn.order}): median "
                          f"{np.median(e):.2e}, max {e.max():.2e}")
                else:
                    fn = Procs(k, case, Y0, hy_tol, wd, P, ground)
                    procs.append(fn)
                names.append(f"{label}{what}, width {wd}, tol {hy_tol:.0e}, {k} process(es)")
                fns.append(fn)
    return names, fns, procs


def race(names, fns, procs, rounds, n, ks, res=None, case=None, Y0=None, hy_tol=None, P=None):
    """Time the contenders (gravturn's ``len(ks)`` runs first, then heyoka's) in ``rounds``
    interleaved rounds, print the table of ``n`` trajectories, and, with heyoka, gravturn's
    burn-out deviation from it (``res``) and the ratio of each gravturn run to heyoka's best
    width on as many cores."""
    print(f"    best of {rounds} interleaved rounds of one run of each")
    T = interleaved([(fn, 1) for fn in fns], rounds)
    for p in procs:
        p.close()
    table(names, T, n)
    if hy_tol is None:
        return
    ok = res.ok
    H = _heyoka.batch_runner(case, Y0, hy_tol, 4, P)()[:, ok]
    dev = _heyoka.burnout_error(np.stack([res.x, res.z, res.u, res.w])[:, ok], H)
    print(f"    gravturn vs heyoka over all {ok.sum()} burn-outs: median {np.median(dev):.1e},"
          f" max {dev.max():.1e}")
    print(f"  throughput of gravturn over heyoka's at its best width, on as many cores "
          f"({load()}):")
    for s, (_, what) in enumerate(SETTINGS):
        for i, k in enumerate(ks):
            first = len(ks) + (s * len(ks) + i) * len(WIDTHS)
            cols = [first + j for j in range(len(WIDTHS))]
            kb = min(cols, key=lambda c: T[:, c].min())
            ratio(T, i, kb, f"gravturn {k} thread(s) vs heyoka{what} width "
                  f"{WIDTHS[cols.index(kb)]}, {k} process(es)")
