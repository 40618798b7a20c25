"""Methods I, II and III against the numerical reference, and the paper's single global series.

Run:  python examples/compare_methods.py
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
from gravturn.comparison import compare  # noqa: E402

out = Path(os.environ.get("GRAVTURN_EXAMPLE_DIR") or tempfile.mkdtemp(prefix="gravturn-"))
out.mkdir(parents=True, exist_ok=True)

case = gt.preset("paper-regular")  # Table 1 vehicle, 50 m/s at 80 deg
res = compare(case, tol=1e-12, orders=(5, 10, 20, 40), repeat=1)
print(res.report())

for m in res.methods:
    assert m.status == "burnout" and m.end_error < 1e-11, m
for g in res.global_series:
    print(f"method {g.method}: one series about launch converges within {g.radius_s:.3f} s "
          f"of a {case.burn_time:.2f} s burn")

fig = plots.plot_convergence(res)
plots.save(fig, str(out / "convergence.png"))
plt.close(fig)

# Tolerance in, error out: the step-by-step series reach the tolerance asked for.
ref = res.reference.burnout.as_array()
print("\ntol     method III error at burn-out  steps  order")
for tol in (1e-6, 1e-9, 1e-12):
    t = gt.simulate(case, "III", tol=tol)
    err = max(abs(a - r) / max(abs(r), 1.0) for a, r in zip(t.burnout.as_array(), ref))
    print(f"{tol:7.0e} {err:28.2e} {t.n_steps:6d} {t.order:6d}")
print(f"figure written to {out}")
