"""The cost of first-order sensitivities to n = 1, 3, 10 case keys against one plain trajectory,
measured in this one process (interleaved rounds, ratios best against best).

Run:  python benchmarks/bench_sensitivity.py [--tol 1e-12] [--rounds 7] [--repeat 300]

Two levels, on the paper-regular case to burn-out (method III):

- the step loop: ``propagate_state`` with the variational kernel of the keys' kernel quantities
  (dimension 4 (1 + m), m the kernel quantities the keys move) against ``propagate`` with the
  plain kernel (the one kernel call of ``gt.simulate``'s prepared run); then with the total
  derivatives of the end (``end_jacobian``: the chain rule, the motion of the end);
- the API: ``gt.sensitivity(case, keys)`` (its plain trajectory, the key checks, the chain
  rule, the augmented loop) against ``gt.simulate(case)``.

The issue's target is (1 + n) plain runs for n keys.
"""

from __future__ import annotations

import argparse

import gravturn as gt
from gravturn.prepared import prepare
from gravturn.sensitivities.endpoint import end_jacobian
from gravturn.sensitivities.keys import chain_of, check_wrt, internal_wrt
from gravturn.engine.variational import variational
from gravturn.series import continuation as cont
from gravturn.series.formulations import method_iii
from gravturn.series.kernels import variational_kernel_address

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
    for n, keys in KEYS.items():
        chains = chain_of(case, *check_wrt(case, keys))
        wrt = internal_wrt(chains)
        kernel = variational_kernel_address(cont.METHOD_III, run.order, wrt)
        y0 = variational(method_iii(), wrt).initial_state(run.y_a)
        contenders.append((f"n={n:2d}: augmented step loop ({len(wrt)} kernel quantities, "
                           f"dimension {4 * (1 + len(wrt))})",
                           lambda k=kernel, y=y0: cont.propagate_state(
                               k, run.code, y, run.prm, run.job, run.events)))
        contenders.append((f"n={n:2d}: augmented loop + end derivatives",
                           lambda c=chains, w=wrt: end_jacobian(run, c, w)))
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
