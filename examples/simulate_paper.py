"""Fly the paper's vehicle (Table 1) from launch to burn-out by every method.

Run:  python examples/simulate_paper.py
Figures go to $GRAVTURN_EXAMPLE_DIR (a new temporary directory if unset).
"""

import os
import tempfile
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import gravturn as gt  # noqa: E402
from gravturn import plots  # noqa: E402

out = Path(os.environ.get("GRAVTURN_EXAMPLE_DIR") or tempfile.mkdtemp(prefix="gravturn-"))
out.mkdir(parents=True, exist_ok=True)

# The paper's printed Table 1 (examples/paper.toml) is the built-in preset "paper".
case = gt.load_case(Path(__file__).with_name("paper.toml"))
assert case == gt.preset("paper")
print("Table 1, calculated parameters:")
for k, v in case.table1().items():
    print(f"  {k:10s} {v:12.6g}")

# From rest: the only direction with a unique trajectory is gamma*.
traj = gt.simulate(case, method="III", tol=1e-12)
print(f"\nfrom rest: gamma* = {traj.info['gamma_star_deg']:.6f} deg, "
      f"lambda = {traj.info['lambda']:.4f}")
print(traj.status.value, "|", traj.message)
b = traj.burnout
print(f"burn-out: x = {b.x:.3f} m, z = {b.z:.3f} m, u = {b.u:.6f} m/s, w = {b.w:.6f} m/s, "
      f"gamma = {b.gamma_deg:.3f} deg")

# The regular start (50 m/s at 80 deg) by each method: they agree to the tolerance.
regular = gt.preset("paper-regular")
print("\npaper-regular, burn-out by method:")
for method in gt.METHODS:
    t = gt.simulate(regular, method=method, tol=1e-12)
    e = t.burnout
    print(f"  {method:8s} {t.status.code:8s} steps {t.n_steps:3d}  x = {e.x:.6f}  z = {e.z:.6f}"
          f"  u = {e.u:.9f}  w = {e.w:.9f}")

t3 = gt.simulate(regular, method="III")
print("\nfirst and last segments (order, step, error and radius estimates):")
print(" ", t3.segments[0])
print(" ", t3.segments[-1])
print(f"dense output: z(60 s) = {t3(60.0).z:.6f} m")

for name, tr in (("paper-rest", traj), ("paper-regular", t3)):
    fig = plots.plot_trajectory(tr)
    plots.save(fig, str(out / f"{name}-trajectory.png"))
    plt.close(fig)
    fig = plots.plot_histories(tr)
    plots.save(fig, str(out / f"{name}-histories.png"))
    plt.close(fig)
print(f"\nfigures written to {out}")
