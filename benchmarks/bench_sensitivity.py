"""The cost of first-order sensitivities to n = 1, 3, 10 case keys against one plain trajectory,
measured in this one process (interleaved rounds, ratios best against best), gravturn's and
heyoka's (``var_ode_sys``) side by side.

Run:  python benchmarks/bench_sensitivity.py [--tol 1e-12] [--rounds 7] [--repeat 300]

On the paper-regular case to burn-out (method III), gravturn at two levels, and heyoka:

- the loops: the tangent sweep (``tangent_sweep``: the column kernel, one tangent column per
  key, over the plain flight's stored segments) against the plain step loop ``propagate``
  (the one kernel call of ``gt.simulate``'s prepared run); the plain loop then the sweep
  (the two loops); then the plain loop, the sweep and the total derivatives of the end
  together (``flight_jacobians``: the motion of the end);
- the API: ``gt.sensitivity(case, keys)`` (the key checks, its one plain flight, which gives
  its trajectory too, the tangents, the end's derivatives, the result) against
  ``gt.simulate(case)``;
- heyoka (when installed): ``taylor_adaptive`` of eq (1) to burn-out at the same tolerance
  (``_heyoka.runner``, as ``bench_single.py`` runs it) against the same with the first-order
  variational equations of the keys (``var_ode_sys``, compact mode off and on, and with
  LLVM's fast-math flags, which gravturn's kernels do not use, :data:`SETTINGS`): the keys of
  eq (1) as runtime parameters, ``launch.gamma_deg`` and ``launch.speed`` as parameters
  whose columns start at the launch state's derivatives, one column per key; the propellant
  mass moves only the end time (its derivative ``f(t1) / mass_flow`` is not integrated, and
  not timed, as the end's motion for the mass flow).  Its derivatives of the burn-out state
  are checked against ``gt.sensitivity``'s before the timing.

One thread each (``OPENBLAS_NUM_THREADS=1``; heyoka's ``taylor_adaptive`` runs in the calling
thread).  The issue's target is (1 + n) plain runs for n keys, and no slower than heyoka's
variational integration.
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse  # noqa: E402

import numpy as np  # noqa: E402

import gravturn as gt  # noqa: E402
from gravturn.prepared import fly_prepared, prepare  # noqa: E402
from gravturn.sensitivities.endpoint import flight_jacobians, plain_flight, tangent_plan  # noqa: E402
from gravturn.sensitivities.keys import chain_of, check_wrt  # noqa: E402
from gravturn.sensitivities.tangent_flight import params_of, seeds_of, with_tangents  # noqa: E402
from gravturn.series import continuation as cont  # noqa: E402
from gravturn.series.kernels import arc_code, column_kernel_address  # noqa: E402
from gravturn.series.tangents import tangent_sweep  # noqa: E402

import _heyoka  # noqa: E402
from _timing import interleaved, load, ratio  # noqa: E402

KEYS = {
    1: ("vehicle.thrust",),
    3: ("vehicle.thrust", "vehicle.cd", "launch.gamma_deg"),
    10: ("vehicle.thrust", "vehicle.mass_flow", "vehicle.propellant_mass", "vehicle.cd",
         "vehicle.cl", "vehicle.area", "vehicle.alpha_deg", "launch.gamma_deg", "launch.speed",
         "environment.scale_height"),
}


#: heyoka's settings tried, by name: plain IEEE arithmetic as gravturn's kernels (compact mode
#: off, heyoka's default, and on), and LLVM's fast-math flags (``fast_math=True``, which
#: gravturn's kernels do not use: no like for like, shown beside).
SETTINGS = {"compact off": {}, "compact on": {"compact_mode": True},
            "fast_math": {"fast_math": True}}
IEEE = ("compact off", "compact on")


def heyoka_contenders(case, tol):
    """heyoka's contenders ``(name, run, ref)`` (``ref``: the name of the plain run of the
    same arithmetic): its plain runs, and its variational runs for each n at each of
    :data:`SETTINGS`, after checking the derivatives of the burn-out state against
    ``gt.sensitivity``'s."""
    plain = {"": _heyoka.runner(case, tol), " fast_math": _heyoka.runner(case, tol,
                                                                         fast_math=True)}
    print(f"heyoka tol {tol:g}: plain order {plain[''].order}, {plain[''].steps()} steps; "
          "d(x, z, u, w)/dkey at burn-out, largest difference over the column's largest:")
    out = [(f"heyoka plain{m}", run, f"heyoka plain{m}") for m, run in plain.items()]
    for n, keys in KEYS.items():
        hk = [k for k in keys if k not in _heyoka.END_KEYS]
        res = gt.sensitivity(case, keys, tol=tol)
        G = np.array([[res.d(q, k) for k in keys] for q in "xzuw"])
        for name, options in SETTINGS.items():
            run = _heyoka.runner(case, tol, hk, **options)
            D = _heyoka.total_derivatives(case, run, keys)
            err = np.abs(D - G).max(axis=0) / np.abs(G).max(axis=0)
            print(f"  n={n:2d} var_ode_sys, {name:11s}: {len(hk)} columns (dimension "
                  f"{4 * (1 + len(hk))}), order {run.order}, {run.steps()} steps; against "
                  f"gt.sensitivity {err.max():.1e} ({keys[int(err.argmax())]})")
            out.append((f"n={n:2d}: heyoka var_ode_sys, {name}", run,
                        "heyoka plain fast_math" if "fast_math" in options else "heyoka plain"))
    return out


def gravturn_contenders(case, tol):
    """gravturn's contenders ``(name, fn, ref)``: the plain loop and ``gt.simulate``, and for
    each n the tangent sweep, the loop with the end's derivatives, and ``gt.sensitivity``."""
    run = prepare(case, "III", tol, 100_000)
    loop, api = "plain step loop (propagate)", "gt.simulate"

    def plain_loop():
        cont.propagate(run.kernel, run.code, run.ys, run.prm, run.job, run.events)

    out = [(loop, plain_loop, loop), (api, lambda: gt.simulate(case, tol=tol), api)]
    flown = fly_prepared(run)
    code = arc_code(run.code, run.prm)
    for n, keys in KEYS.items():
        chains = chain_of(case, *check_wrt(case, keys))
        seeds, dy0 = seeds_of(chains, params_of(code))
        kernel = column_kernel_address(code, run.order)
        prm_t = with_tangents(run.prm, seeds)
        y0 = np.concatenate((run.y_a, dy0.ravel()))
        out.append((f"n={n:2d}: tangent sweep over the plain loop's {flown[1]} segments",
                    lambda k=kernel, y=y0, p=prm_t: tangent_sweep(
                        k, flown[2], flown[1], y, p, run.order), loop))
        out.append((f"n={n:2d}: plain loop, then the tangent sweep (the two loops)",
                    lambda k=kernel, y=y0, p=prm_t: (plain_loop(), tangent_sweep(
                        k, flown[2], flown[1], y, p, run.order)), loop))
        plan = tangent_plan(run, chains)
        out.append((f"n={n:2d}: plain loop + tangents + end derivatives",
                    lambda c=chains, p=plan: flight_jacobians(run, c, (), plain_flight(
                        run, run.events), p), loop))
        out.append((f"n={n:2d}: gt.sensitivity", lambda k=keys: gt.sensitivity(
            case, k, tol=tol), api))
    return out


def summary(names, T):
    """Per n: each one's sensitivities against its own plain run, and gravturn's against
    heyoka's variational run at its faster IEEE setting (best against best; round by round)."""
    best = T.min(axis=0)
    k = {name: i for i, name in enumerate(names)}
    hp = k.get("heyoka plain")
    if hp is not None:
        ratio(T, k["gt.simulate"], hp, "plain: gt.simulate's throughput / heyoka's")
    for n in KEYS:
        sens = k[f"n={n:2d}: gt.sensitivity"]
        loops = k[f"n={n:2d}: plain loop + tangents + end derivatives"]
        print(f"n={n:2d}: gt.sensitivity {best[sens] / best[k['gt.simulate']]:.2f} gt.simulate "
              f"runs (target {1 + n})")
        if hp is None:
            continue
        var = {m: k[f"n={n:2d}: heyoka var_ode_sys, {m}"] for m in SETTINGS}
        mode = min(IEEE, key=lambda m: best[var[m]])
        fm = best[var["fast_math"]] / best[k["heyoka plain fast_math"]]
        print(f"       heyoka var_ode_sys ({mode}) {best[var[mode]] / best[hp]:.2f} heyoka plain "
              f"runs (fast_math: {fm:.2f} of its plain runs)")
        ratio(T, sens, var[mode], f"gt.sensitivity's throughput / heyoka var_ode_sys's ({mode})")
        ratio(T, k[f"n={n:2d}: plain loop, then the tangent sweep (the two loops)"], var[mode],
              "gravturn's two loops / heyoka's")
        ratio(T, loops, var[mode], "gravturn's loop + tangents + end derivatives / heyoka's")
        ratio(T, sens, var["fast_math"], "gt.sensitivity / heyoka var_ode_sys fast_math")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--tol", type=float, default=1e-12)
    ap.add_argument("--rounds", type=int, default=7)
    ap.add_argument("--repeat", type=int, default=300)
    a = ap.parse_args()
    case = gt.preset("paper-regular")
    contenders = gravturn_contenders(case, a.tol)
    if _heyoka.available():
        contenders += heyoka_contenders(case, a.tol)
    names = [name for name, _, _ in contenders]
    T = interleaved([(fn, a.repeat) for _, fn, _ in contenders], a.rounds)
    best = T.min(axis=0)
    print(f"paper-regular to burn-out, method III, tol {a.tol:g}; best of {a.rounds} rounds of "
          f"{a.repeat} calls, one thread each; {load()}")
    print(f"{'contender':72s} {'time':>10s} {'/ plain':>8s}  target (1 + n)")
    for name, _, ref in contenders:
        i = names.index(name)
        n = next((m for m in KEYS if name.startswith(f"n={m:2d}")), None)
        target = f"{1 + n:d}" if n else ""
        print(f"{name:72s} {best[i] * 1e6:8.1f} us {best[i] / best[names.index(ref)]:7.2f}x  "
              f"{target}")
    summary(names, T)


if __name__ == "__main__":
    main()
