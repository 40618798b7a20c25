"""Exact Jacobians against finite differences in the two-point problem's Newton iterations,
measured in this one process: Newton iterations, trajectories flown and wall time of each solve
with ``gravturn.tpbvp.solver.solve(..., exact=True)`` (the sensitivities' Jacobian where they
serve) and ``exact=False`` (forward differences everywhere, as before), and the ratio of their times.

Run:  python benchmarks/bench_tpbvp_jacobian.py [--rounds 3] [--only NAME]

For each problem and each way, per Newton phase (the kD search from the grid on method III's
map, the DOP853 shooting check): the iterations (summed over the starting points), the plain
flights the map flew in them and the sensitivity flights (calls of ``gt.sensitivity``: each
flies the plain flight and the flight with its variational equations), and the solutions of
the two ways, which agree to 1e-8.  Times are the best of ``--rounds`` interleaved solves.
"""

from __future__ import annotations

import argparse
import copy
import time
import tomllib
from pathlib import Path

import numpy as np

import gravturn as gt
from gravturn.tpbvp import solver
from gravturn.tpbvp.problem import parse_free, parse_target

ROOT = Path(__file__).resolve().parents[1]


def two_stage_regular() -> gt.Case:
    """examples/two_stage.toml with its kick removed: a regular start at 60 m/s and 88 deg."""
    d = tomllib.loads((ROOT / "examples" / "two_stage.toml").read_text())
    d["launch"] = {"speed": 60.0, "gamma_deg": 88.0}
    return gt.case_from_dict(d)


def round_orbit() -> gt.Case:
    """docs/theory.md's circular orbit on a round earth (a kick: out of the sensitivities'
    scope, finite differences both ways)."""
    s1 = gt.Stage(vehicle=gt.Vehicle(m0=1.2e5, thrust=1.8e6, mass_flow=600.0,
                                     propellant_mass=9.0e4, area=4.9, cd=0.3),
                  jettison_mass=8.0e3, coast_time=5.0)
    s2 = gt.Stage(vehicle=gt.Vehicle(m0=2.2e4, thrust=3.0e5, mass_flow=90.0,
                                     propellant_mass=1.8e4, area=4.9, cd=0.3, cl=0.1))
    env = gt.Environment(rho0=1.225, scale_height=8.4e3, earth="round",
                         rotation_rate=7.2921159e-5)
    return gt.Case(environment=env, stages=(s1, s2),
                   launch=gt.Launch(kick_speed=60.0, kick_deg=3.0))


#: name: (case, targets, free, options of SolveOptions)
PROBLEMS = {
    "E: gamma1 over cutoff (paper-regular, docs/tutorial.md: one free parameter)":
        (lambda: gt.preset("paper-regular"), ["gamma1=30"], ["cutoff"], {"pair": "III+II"}),
    "A: z1, gamma1 over launch_angle, cutoff (paper-regular)":
        (lambda: gt.preset("paper-regular"), ["z1=40000", "gamma1=25"],
         ["launch_angle=75:85", "cutoff=60:140"], {"pair": "III+II"}),
    "B: u1, z1 over launch_angle, alpha_deg (paper-regular)":
        (lambda: gt.preset("paper-regular"), ["u1=2350", "z1=70000"],
         ["launch_angle=76:89", "alpha_deg=-3:3"], {"pair": "III"}),
    "C: z1, gamma1, v1 over launch_angle, cutoff, alpha_deg (two stages)":
        (two_stage_regular, ["z1=336000", "gamma1=16", "v1=4670"],
         ["launch_angle=86:89.5", "cutoff=200:355", "alpha_deg=-1:2"], {"pair": "III"}),
    "D: circular orbit over kick_deg, cutoff, alpha_deg (round earth)":
        (round_orbit, ["periapsis1=120000", "apoapsis1=120000"],
         ["kick_deg=2:2.5", "cutoff=325:340", "alpha_deg=-1:0"], {"pair": "III", "tol": 1e-10}),
}


class Recorder:
    """Wraps ``solver.shoot`` and ``solver.least_squares``: per map method, the iterations,
    plain flights and sensitivity flights of their Newton iterations, and their time."""

    def __init__(self):
        self.rows: dict[str, np.ndarray] = {}
        self.shoot, self.least_squares = solver.shoot, solver.least_squares

    def wrap(self, fn):
        def run(bmap, conds, p0, **kw):
            f0, s0, t0 = bmap.flights, bmap.sensitivity_flights, time.perf_counter()
            nr = fn(bmap, conds, p0, **kw)
            row = self.rows.setdefault(bmap.method, np.zeros(4))
            row += (nr.iterations, bmap.flights - f0, bmap.sensitivity_flights - s0,
                    time.perf_counter() - t0)
            return nr
        return run

    def __enter__(self):
        solver.shoot, solver.least_squares = self.wrap(self.shoot), self.wrap(self.least_squares)
        return self

    def __exit__(self, *exc):
        solver.shoot, solver.least_squares = self.shoot, self.least_squares


def solve_once(problem, exact: bool):
    make, targets, free, opts = problem
    case = make()
    ts = [parse_target(t) for t in targets]
    fs = [parse_free(f, case) for f in free]
    options = solver.SolveOptions(**opts)
    with Recorder() as rec:
        t = time.perf_counter()
        res = solver.solve(case, ts, fs, options, exact=exact)
        dt = time.perf_counter() - t
    return res, rec.rows, dt


def phases(rows) -> str:
    """The Newton phases of one solve, as text."""
    return "; ".join(f"{'check (DOP853)' if m == 'numeric' else 'search (' + m + ')'}: "
                     f"{it:.0f} it, {fl:.0f} plain + {sf:.0f} sensitivity flights, "
                     f"{1e3 * dt:.1f} ms" for m, (it, fl, sf, dt) in rows.items()) or \
        "no Newton of the shooting (Brent and the matching)"


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--only", default="", help="run the problems whose name starts with this")
    a = ap.parse_args()
    for name, problem in PROBLEMS.items():
        if not name.startswith(a.only):
            continue
        print(name)
        solve_once(problem, True)  # (warm-up: compilation, caches)
        best = {True: np.inf, False: np.inf}
        out = {}
        for _ in range(a.rounds):
            for exact in (False, True):
                res, rows, dt = solve_once(problem, exact)
                best[exact] = min(best[exact], dt)
                out[exact] = (res, rows)
        for exact in (False, True):
            res, rows = out[exact]
            how = "exact Jacobians     " if exact else "finite differences  "
            print(f"  {how} {res.status.name}, {best[exact]:.3f} s: {phases(rows)}")
        p = [[list(s.free.values()) for s in out[e][0].solutions] for e in (False, True)]
        diff = max((abs(x - y) / max(abs(x), 1.0) for a_, b_ in zip(*p) for x, y in
                    zip(a_, b_)), default=0.0)
        print(f"  solutions {p[1]}; largest relative difference {diff:.1e}; time ratio "
              f"exact / differences = {best[True] / best[False]:.2f}")


if __name__ == "__main__":
    main()
