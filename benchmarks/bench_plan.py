"""Monte Carlo of cases with a lift-off phase (the paper's start from rest, a launch rail, a
vertical rise and pitch-over kick) and of several stages: the chain of arcs on arrays against
each sample's case built and flown by gt.simulate, per sample, in one process (interleaved
rounds).

Run:  python benchmarks/bench_plan.py [--samples 10000] [--tol 1e-12] [--rounds 3]
                                      [--workers 1,2] [--only TEXT]

The one-stage vehicle is the paper's (``paper``: from rest; the same vehicle off an 85 deg
rail 30 m long, and in a vertical rise kicked 3 deg at 40 m/s), with the thrust (normal,
sigma 1 %), the drag coefficient (normal, sigma 0.01) and the scale height (normal, sigma
100 m) dispersed; the staged one ``examples/two_stage.toml`` (a rise and kick, stage 1's 5 s
coast, stage 2), with both stages' thrusts (sigma 1 %), stage 1's drag coefficient and the
scale height dispersed, and the same with events of its own (recorded: 20 km, the path angle
falling through 45 deg, the apogee; terminal: 500 km, not reached) and with a terminal
300 km that about half the samples reach (the flight ends there); ``examples/throttle_and_pitch.toml`` (a linear throttle bucket and
pitch program) with stage 1's drag coefficient, lift-off mass (sigma 200 kg) and the scale
height; ``examples/circular_orbit.toml`` (round rotating earth, the standard atmosphere,
nozzle exit areas, two stages) with both thrusts and stage 1's drag coefficient (seed 1),
flown to the end at ``--tol`` by method III.  ``--only``: the forms whose name holds TEXT.
``gt.monte_carlo`` with ``workers=k`` threads (the chain: ``gravturn.sweeps.plan_family``) is
timed against a loop
over the first 200 samples that builds each one's case (``gravturn.sweeps.point_case``) and
flies it with ``gt.simulate`` (the path each sample took before: the flight plan, its arcs,
the trajectory's records), on one thread; per sample, best of the rounds.
"""

from __future__ import annotations

import argparse
import dataclasses

import numpy as np

import gravturn as gt
import gravturn.sweeps as sw
from gravturn.caseio import case_from_dict, case_to_dict

from _timing import compile_report, interleaved, load


def _forms():
    from pathlib import Path
    examples = Path(__file__).resolve().parents[1] / "examples"
    paper = gt.preset("paper")

    def launched(launch):
        d = case_to_dict(paper)
        d["launch"] = launch
        return case_from_dict(d)
    return {"from rest (the paper's)": paper,
            "rail 30 m at 85 deg": launched({"gamma_deg": 85.0, "rail_length": 30.0}),
            "vertical rise, kick 3 deg at 40 m/s": launched({"kick_speed": 40.0,
                                                             "kick_deg": 3.0}),
            "two stages, rise and kick, a coast": gt.load_case(examples / "two_stage.toml"),
            "two stages, with events": dataclasses.replace(
                gt.load_case(examples / "two_stage.toml"), events=(
                    gt.Event(kind="altitude", value=2e4),
                    gt.Event(kind="path_angle", value=45.0, direction="falling"),
                    gt.Event(kind="apogee"),
                    gt.Event(kind="altitude", value=5e5, terminal=True))),
            "two stages, a terminal 300 km that half reach": dataclasses.replace(
                gt.load_case(examples / "two_stage.toml"), events=(
                    gt.Event(kind="altitude", value=3.0e5, direction="rising",
                             terminal=True),)),
            "throttle bucket and pitch program": gt.load_case(
                examples / "throttle_and_pitch.toml"),
            "circular orbit (round, us76, nozzles)": gt.load_case(
                examples / "circular_orbit.toml")}


def _dispersions(case):
    if case.stages[0].schedule:  # (its engine keys are its schedule's first knot)
        return {"stage.1.cd": ("normal", 0.01), "stage.1.m0": ("normal", 200.0),
                "environment.scale_height": ("normal", 100.0)}
    if case.environment.us76:  # (the standard atmosphere has no scale height)
        return {"stage.1.thrust": ("normal", 0.01 * case.stages[0].vehicle.thrust),
                "stage.2.thrust": ("normal", 0.01 * case.stages[1].vehicle.thrust),
                "stage.1.cd": ("normal", 0.01)}
    if len(case.stages) > 1:
        return {"stage.1.thrust": ("normal", 0.01 * case.stages[0].vehicle.thrust),
                "stage.2.thrust": ("normal", 0.01 * case.stages[1].vehicle.thrust),
                "stage.1.cd": ("normal", 0.01),
                "environment.scale_height": ("normal", 100.0)}
    return {"vehicle.thrust": ("normal", 0.01 * case.vehicle.thrust),
            "vehicle.cd": ("normal", 0.01),
            "environment.scale_height": ("normal", 100.0)}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--samples", type=int, default=10000)
    ap.add_argument("--tol", type=float, default=1e-12)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--workers", default="1,2")
    ap.add_argument("--only", default="")
    args = ap.parse_args()
    workers = [int(w) for w in args.workers.split(",")]
    n, tol = args.samples, args.tol
    forms = {k: c for k, c in _forms().items() if args.only in k}
    contenders, sizes, labels = [], [], []
    for name, case in forms.items():
        disp = _dispersions(case)
        res = gt.monte_carlo(case, disp, samples=n, seed=1, tol=tol, progress=False)
        rows = [res.inputs[i] for i in range(200)]
        for w in workers:
            contenders.append(lambda c=case, d=disp, w=w: gt.monte_carlo(
                c, d, samples=n, seed=1, tol=tol, workers=w, progress=False))
            sizes.append(n)
            labels.append((name, f"chain, {w} thread{'s' if w > 1 else ''}"))
        contenders.append(lambda c=case, r=rows, k=res.names: [
            gt.simulate(sw.point_case(c, k, x), "III", tol=tol) for x in r])
        sizes.append(200)
        labels.append((name, "case by case (point_case + simulate), 1 thread"))
        print(f"{name}: {res.counts()}")
    T = interleaved([(f, 1) for f in contenders], args.rounds) / np.array(sizes)
    best = T.min(axis=0)
    print(f"Monte Carlo of {n} samples (thrusts, cd, scale height), method III, tol {tol:g}; "
          f"best of {args.rounds} interleaved rounds, per sample; {load()}")
    per = len(workers) + 1
    for i, name in enumerate(forms):
        one = best[i * per + per - 1]
        for j in range(len(workers)):
            t = best[i * per + j]
            print(f"  {name:38s} {labels[i * per + j][1]:22s} {t * 1e6:8.1f} us "
                  f"({one / t:5.1f}x the case-by-case path's {one * 1e6:.0f} us)")


if __name__ == "__main__":
    main()
    compile_report()
