"""Every figure renders, draws what it says (data checked against the results), accepts ax=,
and every command's --plot writes an image."""

import importlib

import numpy as np
import pytest

mpl = pytest.importorskip("matplotlib")
mpl.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import gravturn as gt  # noqa: E402
from gravturn import plots  # noqa: E402
from gravturn.cli import main  # noqa: E402

PAPER = gt.preset("paper-regular")


@pytest.fixture(autouse=True)
def _close():
    yield
    plt.close("all")


def _png_ok(path):
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 5000


def test_trajectory_and_histories_draw_the_flight(tmp_path):
    traj = gt.simulate(gt.preset("paper"), tol=1e-10)
    fig = plots.plot_trajectory(traj)
    line = fig.axes[0].lines[0]
    s = traj.sample(400, include_segment_ends=True)
    assert np.allclose(line.get_xdata(), s.x / 1e3) and np.allclose(line.get_ydata(), s.z / 1e3)
    labels = [l.get_label() for l in fig.axes[0].lines]
    assert "burn-out" in labels and any("lift-off" in l for l in labels)
    fig = plots.plot_histories(traj)
    assert len(fig.axes) == 6
    gamma = fig.axes[3].lines[0].get_ydata()
    assert np.all(np.isfinite(gamma))  # the start from rest is drawn at gamma*, not atan2(0, 0)
    assert gamma[0] == pytest.approx(traj.info["gamma_star_deg"])
    fig, ax = plt.subplots()
    assert plots.plot_trajectory(traj, ax=ax) is fig
    plots.save(fig, str(tmp_path / "t.png"))
    _png_ok(tmp_path / "t.png")


def test_envelope_matching_and_sweep_figures():
    r = gt.solve(PAPER, "u1=2000", "launch_angle=78:86", points=21)
    fig = plots.plot_solve(r)
    assert len(fig.axes) >= 2
    env_ax = fig.axes[0]
    marks = {l.get_label(): l for l in env_ax.lines}
    mx = next(l for k, l in marks.items() if k.startswith("max"))
    assert mx.get_xdata()[0] == r.envelope.argmax and mx.get_ydata()[0] == r.envelope.max
    assert any(k.startswith("target 2000") for k in marks)
    fig = plots.plot_matching(r.solutions[0])
    assert fig.axes
    res = gt.sweep(PAPER, {"launch.gamma_deg": np.linspace(60, 89, 30)}, tol=1e-8, progress=False)
    fig = plots.plot_sweep(res, "z")
    lab = [l.get_label() for l in fig.axes[0].lines]
    assert "burn-out" in lab and any(l.startswith("ground_impact") for l in lab)
    mc = gt.monte_carlo(PAPER, {"vehicle.thrust": ("normal", 1e5)}, samples=50, seed=1, tol=1e-8,
                        progress=False)
    fig = plots.plot_sweep(mc, "z")
    assert sum(p.get_height() for p in fig.axes[0].patches) == 50


def test_convergence_figure():
    cmp_ = importlib.import_module("gravturn.compare").compare(PAPER, tol=1e-9, orders=(5, 10),
                                                               n_times=5, repeat=1)
    fig = plots.plot_convergence(cmp_)
    assert len(fig.axes) == 3 and all(len(ax.lines) >= 2 for ax in fig.axes)


@pytest.mark.parametrize("argv", [
    ["simulate", "--preset", "paper"],
    ["compare", "--preset", "paper-regular", "--orders", "4,8", "--times", "4"],
    ["solve", "--preset", "paper-regular", "--target", "u1=2000", "--free", "launch_angle=78:86",
     "--points", "15"],
    ["envelope", "--preset", "paper-regular", "--free", "launch_angle=78:86", "--quantity", "z1",
     "--points", "15"],
    ["sweep", "--preset", "paper-regular", "--param", "launch.gamma_deg=70:89:20", "--no-progress"],
], ids=["simulate", "compare", "solve", "envelope", "sweep"])
def test_cli_plot_writes_an_image(argv, tmp_path, capsys):
    out = tmp_path / "fig.png"
    assert main(argv + ["--plot", str(out)]) == 0
    _png_ok(out)


def test_gt_plot_functions_accept_axes():
    traj = gt.simulate(PAPER, tol=1e-9)
    for name in ("plot_trajectory", "plot_histories", "plot_convergence", "plot_envelope",
                 "plot_matching", "plot_solve", "plot_sweep"):
        assert getattr(gt, name) is getattr(plots, name)
    fig, axes = plt.subplots(2, 3)
    assert gt.plot_histories(traj, axes=axes) is fig
    r = gt.solve(PAPER, "u1=2000", "launch_angle=78:86", points=15)
    fig, axes = plt.subplots(1, 3)
    assert gt.plot_solve(r, axes=axes) is fig
    fig, ax = plt.subplots()
    assert gt.plot_envelope(r.envelope, ax=ax, target=2000.0) is fig
    with pytest.raises(AttributeError):
        gt.plot_nothing  # noqa: B018
