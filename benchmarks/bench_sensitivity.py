"""The cost of first-order sensitivities to n = 1, 3, 10 case keys against one plain trajectory,
measured in this one process (interleaved rounds, ratios best against best).

Run:  python benchmarks/bench_sensitivity.py [--tol 1e-12] [--rounds 7] [--repeat 300]

Two levels, on the paper-regular case to burn-out (method III):

- the loops: the tangent sweep (``tangent_sweep``: the column kernel, one tangent column per
  key, over the plain flight's stored segments) against the plain step loop ``propagate``
  (the one kernel call of ``gt.simulate``'s prepared run); then the plain loop, the sweep and
  the total derivatives of the end together (``flight_jacobians``: the motion of the end);
- the API: ``gt.sensitivity(case, keys)`` (the key checks, its one plain flight, which gives
  its trajectory too, the tangents, the end's derivatives, the result) against
  ``gt.simulate(case)``.

The issue's target is (1 + n) plain runs for n keys.
"""

from __future__ import annotations

import argparse

import numpy as np

import gravturn as gt
from gravturn.prepared import fly_prepared, prepare
from gravturn.sensitivities.endpoint import flight_jacobians, plain_flight
from gravturn.sensitivities.keys import chain_of, check_wrt
from gravturn.sensitivities.tangent_flight import seeds_of, with_tangents
from gravturn.series import continuation as cont
from gravturn.series.kernels import arc_code, column_kernel_address
from gravturn.series.tangents import tangent_sweep

from _timing import interleaved, load

KEYS = {
    1: ("vehicle.thrust",),
    3: ("vehicle.thrust", "vehicle.cd", "launch.gamma_deg"),
    10: ("vehicle.thrust", "vehicle.mass_flow", "vehicle.propellant_mass", "vehicle.cd",
         "vehicle.cl", "vehicle.area", "vehicle.alpha_deg", "launch.gamma_deg", "launch.speed",
         "environment.scale_height"),
}


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--tol", type=float, default=1e-12)
    ap.add_argument("--rounds", type=int, default=7)
    ap.add_argument("--repeat", type=int, default=300)
    a = ap.parse_args()
    case = gt.preset("paper-regular")
    run = prepare(case, "III", a.tol, 100_000)

    def plain_loop():
        cont.propagate(run.kernel, run.code, run.ys, run.prm, run.job, run.events)

    contenders = [("plain step loop (propagate)", plain_loop),
                  ("gt.simulate", lambda: gt.simulate(case, tol=a.tol))]
    flown = fly_prepared(run)
    code = arc_code(run.code, run.prm)
    for n, keys in KEYS.items():
        chains = chain_of(case, *check_wrt(case, keys))
        seeds, dy0 = seeds_of(chains, code)
        kernel = column_kernel_address(code, run.order)
        prm_t = with_tangents(run.prm, seeds)
        y0 = np.concatenate((run.y_a, dy0.ravel()))
        contenders.append((f"n={n:2d}: tangent sweep over the plain loop's {flown[1]} segments",
                           lambda k=kernel, y=y0, p=prm_t: tangent_sweep(
                               k, flown[2], flown[1], y, p, run.order)))
        contenders.append((f"n={n:2d}: plain loop + tangents + end derivatives",
                           lambda c=chains: flight_jacobians(run, c, (), plain_flight(
                               run, run.events))))
        contenders.append((f"n={n:2d}: gt.sensitivity", lambda k=keys: gt.sensitivity(
            case, k, tol=a.tol)))
    T = interleaved([(fn, a.repeat) for _, fn in contenders], a.rounds)
    best = T.min(axis=0)
    print(f"paper-regular to burn-out, method III, tol {a.tol:g}; best of {a.rounds} rounds of "
          f"{a.repeat} calls; {load()}")
    print(f"{'contender':72s} {'time':>10s} {'/ plain':>8s}  target (1 + n)")
    for k, (name, _) in enumerate(contenders):
        ref = 1 if "gt." in name else 0  # loops against the loop, the API against simulate
        n = next((m for m in KEYS if name.startswith(f"n={m:2d}")), None)
        target = f"{1 + n:d}" if n else ""
        print(f"{name:72s} {best[k] * 1e6:8.1f} us {best[k] / best[ref]:7.2f}x  {target}")


if __name__ == "__main__":
    main()
