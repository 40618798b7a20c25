"""Time per trajectory of method III on a round, rotating earth (and on one in the 1976 standard
atmosphere) against the flat earth, in one process (interleaved rounds).

Run:  python benchmarks/bench_round.py [--tol 1e-12] [--repeat 200] [--rounds 7]

The case is ``paper-regular`` (the paper's vehicle from 50 m/s at 80 deg to burn-out) flown
flat, and on the round earth turning at the earth's rate (equatorial, eastward).  Both take
simulate's lean path (one stage from a regular start: the prepared run, one kernel call); the
script also flies the first two on the general path (a cut-off just before the burn-out time sends a
flight there: the flight plan, its arcs, the trajectory's records), the path of multi-stage
cases, lift-off phases and events.  The round earth in the standard atmosphere (with the
paper's vehicle, and with a 2 m^2 nozzle exit area) takes the lean path too: one kernel call,
whose step loop switches the layer at each boundary it crosses (four here, each one step
more); it is compared with the flat earth's lean path in the exponential atmosphere and in the
standard atmosphere (the same air: the round earth's own cost).

``--mc N`` (default 2000; 0: skip) then times a Monte Carlo of ``N`` samples of thrust, drag
coefficient and area (one thread) on the flat earth, the round one and the round one in the
standard atmosphere -- their points checked and packed on arrays (``gravturn.sweeps.family``)
and flown one at a time in the compiled loop -- against the same samples' cases built and
flown one by one with ``gt.simulate`` (what a point costs off the fast path), per sample,
interleaved.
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
    ap.add_argument("--mc", type=int, default=2000)
    args = ap.parse_args()
    flat = gt.preset("paper-regular")
    e = flat.environment
    rnd = dataclasses.replace(flat, environment=gt.Environment(
        earth="round", rotation_rate=7.2921159e-5, rho0=e.rho0, scale_height=e.scale_height))
    us76 = dataclasses.replace(flat, environment=gt.Environment(
        earth="round", rotation_rate=7.2921159e-5, atmosphere="us76"))
    flat76 = dataclasses.replace(flat, environment=gt.Environment(atmosphere="us76"))
    us76x = dataclasses.replace(us76, vehicle=dataclasses.replace(flat.vehicle, exit_area=2.0),
                                stages=())
    t_cut = float(np.nextafter(flat.t_final, -np.inf))  # just before the end: the general path
    tol = args.tol
    contenders = [
        ("flat earth, simulate (lean path)", lambda: gt.simulate(flat, "III", tol=tol)),
        ("round, rotating earth (lean path)", lambda: gt.simulate(rnd, "III", tol=tol)),
        ("flat earth, general path", lambda: gt.simulate(flat, "III", tol=tol, t_end=t_cut)),
        ("round, rotating earth, general path",
         lambda: gt.simulate(rnd, "III", tol=tol, t_end=t_cut)),
        ("round, rotating earth, us76", lambda: gt.simulate(us76, "III", tol=tol)),
        ("round, rotating, us76, exit area", lambda: gt.simulate(us76x, "III", tol=tol)),
        ("flat earth, us76", lambda: gt.simulate(flat76, "III", tol=tol)),
    ]
    T = interleaved([(f, args.repeat) for _, f in contenders], args.rounds)
    best = T.min(axis=0)
    print(f"paper-regular to burn-out, method III, tol {tol:g}; best of {args.rounds} "
          f"interleaved rounds of {args.repeat} runs; {load()}")
    for (name, f), t in zip(contenders, best):
        print(f"  {name:40s} {t * 1e6:9.1f} us  steps {f().n_steps}")
    for k, j, what in ((0, 1, "round / flat time, lean path"),
                       (2, 3, "round / flat time, general path"),
                       (0, 4, "round us76 / flat time, lean paths"),
                       (0, 5, "round us76 with exit area / flat time, lean paths"),
                       (1, 4, "round us76 / round exponential time, lean paths"),
                       (6, 4, "round us76 / flat us76 time (the same air), lean paths")):
        q = T[:, j] / T[:, k]
        print(f"  {what}: {best[j] / best[k]:.2f}x best against best; "
              f"round by round median {np.median(q):.2f}x, range {q.min():.2f}-{q.max():.2f}x")


    if args.mc:
        monte_carlo((flat, rnd, us76), tol, args.mc, max(3, args.rounds // 2))


def monte_carlo(cases, tol, n, rounds):
    """Per sample: the family's Monte Carlo on each case, and a loop over the first 200
    samples that builds each one's case (``gravturn.sweeps.point_case``: the case table with
    the sample's values, validated) and flies it with gt.simulate (the point-by-point path),
    interleaved."""
    import gravturn.sweeps as sw
    disp = {"vehicle.thrust": ("normal", 1.555e7, 1.5e5), "vehicle.cd": ("uniform", 0.1, 0.2),
            "vehicle.area": ("normal", 37.6, 0.5)}
    names = ("flat earth", "round, rotating earth", "round, rotating earth, us76")
    contenders, sizes = [], []
    for case in cases:
        res = gt.monte_carlo(case, disp, samples=n, seed=3, tol=tol, workers=1, progress=False)
        rows = [res.inputs[i] for i in range(200)]
        contenders += [lambda c=case: gt.monte_carlo(c, disp, samples=n, seed=3, tol=tol,
                                                     workers=1, progress=False),
                       lambda c=case, r=rows, k=res.names: [
                           gt.simulate(sw.point_case(c, k, x), "III", tol=tol) for x in r]]
        sizes += [n, 200]
        assert set(res.counts()) == {"burnout"}, res.counts()
    T = interleaved([(f, 1) for f in contenders], rounds) / np.array(sizes)
    best = T.min(axis=0)
    print(f"Monte Carlo of {n} samples (thrust, cd, area), one thread, tol {tol:g}; best of "
          f"{rounds} interleaved rounds, per sample; {load()}")
    for i, name in enumerate(names):
        fam, one = best[2 * i], best[2 * i + 1]
        q = T[:, 2 * i + 1] / T[:, 2 * i]
        print(f"  {name:30s} packed on arrays {fam * 1e6:7.1f} us, case by case "
              f"(each sample's case built and simulated) {one * 1e6:7.1f} us: "
              f"{one / fam:.1f}x; round by round median {np.median(q):.1f}x")
    for i in (1, 2):
        q = T[:, 2 * i] / T[:, 0]
        print(f"  {names[i]} / flat earth, packed on arrays: {best[2 * i] / best[0]:.2f}x; "
              f"round by round median {np.median(q):.2f}x")


if __name__ == "__main__":
    main()
    compile_report()
