"""A two-stage launcher: vertical rise, pitch-over kick, staging with jettison and a coast.

Run:  python examples/two_stage.py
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

case = gt.load_case(Path(__file__).with_name("two_stage.toml"))
for k, st in enumerate(case.stages, 1):
    v = st.vehicle
    print(f"stage {k}: m0 = {v.m0:.0f} kg, burn {st.exhaust_time:.1f} s, "
          f"T/c = {v.exhaust_velocity:.0f} m/s, jettison {st.jettison_mass:.0f} kg, "
          f"coast {st.coast_time:g} s")

# Record where the flight crosses 100 km (a non-terminal event).
karman = gt.Event(kind="altitude", value=100e3, direction="rising", name="100 km")
traj = gt.simulate(case, method="III", tol=1e-12, events=[karman])
print(traj.status.value, "|", traj.message)
assert traj.status is gt.Status.BURNOUT

print("\nphases:")
for ph in traj.phases:
    print(f"  {ph.name:16s} {ph.t_start:8.2f} .. {ph.t_end:8.2f} s  z_end = {ph.end.z / 1e3:8.2f} km"
          f"  speed_end = {ph.end.speed:8.2f} m/s  ({ph.steps} steps, {ph.method})")
print("stage burn-outs:")
for k, b in enumerate(traj.info["stage_burnouts"], 1):
    print(f"  stage {k}: t = {b.t:.2f} s, z = {b.z / 1e3:.2f} km, v = {b.speed:.1f} m/s, "
          f"gamma = {b.gamma_deg:.2f} deg, m = {b.mass:.0f} kg")
for e in traj.events:
    print(f"event {e.name}: t = {e.t:.3f} s, z = {e.state.z / 1e3:.3f} km")

# The same flight by the other methods (coasts always use method III: tau and mu need a flow).
for method in ("I", "II", "numeric"):
    b = gt.simulate(case, method=method).burnout
    print(f"  {method:8s} burn-out z = {b.z:.6f} m, u = {b.u:.9f} m/s")

fig = plots.plot_trajectory(traj)
plots.save(fig, str(out / "two-stage-trajectory.png"))
plt.close(fig)
fig = plots.plot_histories(traj)
plots.save(fig, str(out / "two-stage-histories.png"))
plt.close(fig)
print(f"figures written to {out}")
