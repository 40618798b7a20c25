"""The two-point problem for the paper's vehicle launched off a rail: reach u1 = 2000 m/s at
burn-out by choosing the launch angle, and show that the paper's u1 = 5350 m/s is infeasible.

Run:  python examples/solve_rail_launch.py
Figures go to $GRAVTURN_EXAMPLE_DIR (a new temporary directory if unset).
"""

import os
import tempfile
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import gravturn as gt  # noqa: E402
from gravturn import plots, tpbvp  # noqa: E402

out = Path(os.environ.get("GRAVTURN_EXAMPLE_DIR") or tempfile.mkdtemp(prefix="gravturn-"))
out.mkdir(parents=True, exist_ok=True)

# Table 1 vehicle on a launch rail at 80 deg, released at 30 m/s; the rail angle is the free
# parameter of the two-point problem.
case = gt.preset("paper", ["launch.gamma_deg=80", "launch.rail_release_speed=30"])

res = tpbvp.solve(case, target="u1=2000", free="launch_angle=76:89", pair="III+II")
print(res.status.value)
print(res.verdict, "|", res.message)
for s in res.solutions:
    b = s.burnout
    print(f"  launch angle {s.free['launch_angle']:.9f} deg (shooting: "
          f"{s.reference_free['launch_angle']:.9f}); matched at t2 = {s.t2:.3f} s by "
          f"{s.pairing}; burn-out z = {b.z:.1f} m, u = {b.u:.6f} m/s, w = {b.w:.3f} m/s")
env = res.envelope
print(f"envelope of u1 over the launch angle: {env.min:.2f} (at {env.argmin:.3f} deg) .. "
      f"{env.max:.2f} m/s (at {env.argmax:.3f} deg)")
fig = plots.plot_solve(res)
plots.save(fig, str(out / "rail-u1-2000.png"))
plt.close(fig)

# The same solution from every pairing of ascending and descending series.
p0 = res.solutions[0].free["launch_angle"]
for pair in tpbvp.PAIRINGS:
    r = tpbvp.solve(case, "u1=2000", "launch_angle=75.5:77", pair=pair, points=7, check=False)
    print(f"  {pair:7s} launch angle {r.solutions[0].free['launch_angle']:.9f} deg "
          f"(difference {r.solutions[0].free['launch_angle'] - p0:+.1e})")

# The paper's headline target: infeasible, with the envelope and the physical bound.
bad = tpbvp.solve(case, target="u1=5350", free="launch_angle=76:89")
print(bad.status.value)
print(bad.message)
print("bound:", bad.bound.formula, "=", f"{bad.bound.limit:.1f} m/s")
fig = plots.plot_solve(bad)
plots.save(fig, str(out / "rail-u1-5350.png"))
plt.close(fig)
print(f"figures written to {out}")
