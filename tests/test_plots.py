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


def _png_ok(path, size=None):
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 5000
    if size is not None:  # the IHDR width and height: the figure's own size, never stretched
        assert (int.from_bytes(data[16:20], "big"), int.from_bytes(data[20:24], "big")) == size


def _outside(fig):
    """The text drawn outside the canvas (tick labels of ticks in view, titles, labels,
    legends, annotations), and the figure's tight bounding box if it exceeds the figure."""
    import matplotlib.text as mtext
    fig.canvas.draw()
    r = fig.canvas.get_renderer()
    bb = fig.bbox
    out = []
    tb = fig.get_tightbbox(r)
    if tb.x0 < -0.01 or tb.y0 < -0.01 or tb.x1 > fig.get_figwidth() + 0.01 \
            or tb.y1 > fig.get_figheight() + 0.01:
        out.append(("tight bbox", tb.bounds))

    def beyond(t):
        e = t.get_window_extent(r)
        return e.x0 < bb.x0 - 1 or e.y0 < bb.y0 - 1 or e.x1 > bb.x1 + 1 or e.y1 > bb.y1 + 1

    ticks = set()
    for ax in fig.axes:
        for axis in (ax.xaxis, ax.yaxis):
            lo, hi = sorted(axis.get_view_interval())
            for t in axis.get_major_ticks() + axis.get_minor_ticks():
                ticks.update((id(t.label1), id(t.label2)))
                loc = t.get_loc()
                if not ax.axison or loc is None or not lo - 1e-9 * (hi - lo) <= loc <= hi + 1e-9 * (hi - lo):
                    continue  # not drawn
                out += [(lab.get_text(), "tick") for lab in (t.label1, t.label2)
                        if lab.get_visible() and lab.get_text() and beyond(lab)]
    out += [(t.get_text(), "text") for t in fig.findobj(mtext.Text)
            if id(t) not in ticks and t.get_visible() and t.get_text() and beyond(t)]
    return out


def _canvas_ok(fig, figsize, tmp_path=None):
    """Nothing outside the canvas, the canvas of the requested size, and (with tmp_path) the
    saved PNG of exactly figsize * DPI pixels."""
    assert _outside(fig) == []
    assert tuple(fig.get_size_inches()) == pytest.approx(figsize)
    assert fig.canvas.get_width_height() == tuple(round(v * fig.dpi) for v in figsize)
    if tmp_path is not None:
        plots.save(fig, tmp_path / "fig.png")
        _png_ok(tmp_path / "fig.png", tuple(round(v * plots.DPI) for v in figsize))


def _titles(fig):
    return [fig._suptitle.get_text() if fig._suptitle else ""] + [ax.get_title() for ax in fig.axes]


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
    cmp_ = importlib.import_module("gravturn.comparison").compare(PAPER, tol=1e-9, orders=(5, 10),
                                                               n_times=5, repeat=1)
    fig = plots.plot_convergence(cmp_)
    assert len(fig.axes) == 3 and all(len(ax.lines) >= 2 for ax in fig.axes)
    assert _outside(fig) == []
    for ax, g in zip(fig.axes, cmp_.global_series):  # the table's numbers, unclipped
        lines = {l.get_label(): l for l in ax.lines}
        for N, row in zip(g.orders, g.errors):
            got = lines[f"N = {N}"].get_ydata()
            for v, d in zip(row, got):
                assert (d == v) if np.isfinite(v) and v > 0 else np.isnan(d)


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


# ---- what each figure draws, in its unit, inside its canvas -----------------------------------

def _synthetic_comparison():
    from types import SimpleNamespace as NS

    from gravturn.comparison import GlobalResult
    times = [0.5, 1.0, 2.0, 5.0, 10.0, 35.0, 70.0, 140.0]
    g = [GlobalResult("III", 4.9, [5, 10], times,
                      [[1e-9, 1e-7, 1e-5, 1e-3, 0.2, 30.0, 1e10, 2.7e49],
                       [0.0, 1e-14, 1e-10, 1e-6, 1e-2, 300.0, 1e20, np.inf]]),
         GlobalResult("I", 4.9, [5, 10], times,
                      [[1e-9, 1e-7, 1e-5, 1e-3, 0.2, 30.0, 1e3, 1e5],
                       [1e-16, 1e-14, 1e-10, 1e-6, 1e-2, 300.0, np.inf, np.inf]])]
    return NS(case=NS(launch=NS(t0=0.0), name="synthetic"), global_series=g,
              methods=[NS(method="III", max_error_over_flight=3e-12)])


def test_convergence_draws_the_true_errors_and_marks_the_diverged(tmp_path):
    cmp_ = _synthetic_comparison()
    fig = plots.plot_convergence(cmp_)
    _canvas_ok(fig, (9.2, 3.8), tmp_path)
    for ax, g in zip(fig.axes, cmp_.global_series):
        lines = {l.get_label(): l for l in ax.lines}
        for N, row in zip(g.orders, g.errors):
            want = np.array([v if np.isfinite(v) and v > 0 else np.nan for v in row])
            got = lines[f"N = {N}"].get_ydata()
            assert np.array_equal(np.isnan(got), np.isnan(want))
            assert np.allclose(got[~np.isnan(got)], want[~np.isnan(want)], rtol=0)  # unclipped
            inf_t = [t for t, v in zip(g.times, row) if not np.isfinite(v)]
            if inf_t:
                mark = lines[f"N = {N}: diverged (overflow)"]
                assert list(mark.get_xdata()) == inf_t
        lo, hi = ax.get_ylim()
        finite = [v for gg in cmp_.global_series for row in gg.errors for v in row
                  if np.isfinite(v) and v > 0]
        assert lo < min(finite) and hi > max(finite)  # 2.7e49 is on the axis, not at 1e17
    notes = [t.get_text() for t in fig.axes[0].texts]
    assert "2.7e+49" in notes


def test_infeasible_solve_wraps_its_title_and_keeps_its_size(tmp_path):
    r = gt.solve(PAPER, "u1=5000", "launch_angle=78:86", points=15)
    assert r.status.code == "infeasible" and len(r.verdict) > 150
    fig = plots.plot_solve(r)
    _canvas_ok(fig, (6.4, 4.6), tmp_path)  # the 1625 px wide image is 832 px, as asked
    assert "\n" in fig.axes[0].get_title()
    assert fig.axes[0].get_title().replace("\n", " ") == r.verdict
    head = fig._suptitle.get_text()
    assert "u1 = 5000 m/s" in head and "78..86 deg" in head


def test_solve_with_one_free_parameter_has_units(tmp_path):
    r = gt.solve(PAPER, "u1=2000", "launch_angle=78:86", points=21)
    fig = plots.plot_solve(r)
    _canvas_ok(fig, (16, 4.6), tmp_path)
    ax = fig.axes[0]
    labels = [l.get_label() for l in ax.lines]
    assert "target 2000 m/s" in labels
    assert ax.get_ylabel() == "u1 at burn-out [m/s]" and ax.get_xlabel() == "launch_angle [deg]"
    head = fig._suptitle.get_text().replace("\n", " ")
    assert "target u1 = 2000 m/s" in head
    assert f"launch_angle = {r.solutions[0].free['launch_angle']:.6g} deg" in head
    for a in fig.axes:
        assert "[" in a.get_xlabel() and "[" in a.get_ylabel()


def test_solve_with_two_free_parameters_draws_the_solutions_in_their_plane(tmp_path):
    r = gt.solve(PAPER, ["u1=2000", "w1=1000"], ["launch_angle=78:86", "cutoff"], points=15)
    assert r.envelope is None and r.solutions
    fig = plots.plot_solve(r)
    _canvas_ok(fig, (16, 4.6), tmp_path)
    ax = fig.axes[0]
    f1, f2 = r.free
    assert ax.get_xlabel() == "launch_angle [deg]" and ax.get_ylabel() == "cutoff [s]"
    lo, hi = ax.get_xlim()
    assert lo < f1.lo and hi > f1.hi and hi - lo < 1.2 * f1.width  # not 0..1
    box = next(l for l in ax.lines if l.get_label() == "searched range")
    assert min(box.get_xdata()) == f1.lo and max(box.get_ydata()) == f2.hi
    sol = next(l for l in ax.lines if l.get_label().startswith("solution 1"))
    assert sol.get_xdata()[0] == r.solutions[0].free["launch_angle"]
    assert sol.get_ydata()[0] == r.solutions[0].free["cutoff"]


def test_solve_without_solution_or_envelope_states_the_verdict():
    from types import SimpleNamespace as NS

    from gravturn.tpbvp.problem import FreeParameter, Target
    r = NS(solutions=[], envelope=None, message="nothing found " * 20, verdict="not found: x",
           targets=(Target("u1", 2000.0),), free=(FreeParameter("launch_angle", 78, 86),
                                                 FreeParameter("cutoff", 1, 140)))
    fig = plots.plot_solve(r)
    assert not fig.axes[0].axison  # no empty 0..1 panel
    assert fig.axes[0].texts[0].get_text().replace("\n", " ") == r.message.strip()
    assert _outside(fig) == []


def test_envelope_in_km(tmp_path):
    r = gt.solve(PAPER, "z1=60000", "launch_angle=78:86", points=15)
    env = r.envelope
    fig = plots.plot_envelope(env, target=60000.0, solutions=r.solutions)
    _canvas_ok(fig, (6.4, 4.2), tmp_path)
    ax = fig.axes[0]
    assert ax.get_ylabel() == "z1 at burn-out [km]"
    line = ax.lines[0]
    assert np.allclose(line.get_xdata(), env.p)
    assert np.allclose(line.get_ydata(), env.q / 1e3, equal_nan=True)
    marks = {l.get_label(): l for l in ax.lines}
    assert marks["target 60 km"].get_ydata()[0] == pytest.approx(60.0)
    mx = next(l for k, l in marks.items() if k.startswith("max"))
    assert mx.get_ydata()[0] == pytest.approx(env.max / 1e3) and " km at " in mx.get_label()


@pytest.mark.parametrize("key,unit", [("launch.gamma_deg", "deg"), ("vehicle.thrust", "N"),
                                      ("stage.2.mass_flow", "kg/s"), ("vehicle.cd", "-"),
                                      ("launch.z0", "km"), ("stage.1.coast_time", "s"),
                                      ("launch.rail_release_speed", "m/s"),
                                      ("environment.rho0", "kg/m\u00b3"), ("z", "km"),
                                      ("mass", "kg"), ("vehicle.propellant_mass", "kg")])
def test_every_key_has_its_unit(key, unit):
    assert plots.unit_of(key)[0] == unit
    assert plots.axis_label(key) == f"{key} [{unit}]"


def test_sweep_over_one_key_draws_the_quantity_asked_in_its_unit(tmp_path):
    res = gt.sweep(PAPER, {"launch.gamma_deg": np.linspace(60, 89, 30)}, tol=1e-8,
                   progress=False)
    for q, k, unit in (("z", 1e-3, "km"), ("x", 1e-3, "km"), ("speed", 1.0, "m/s"),
                       ("gamma_deg", 1.0, "deg"), ("t", 1.0, "s"), ("mass", 1.0, "kg")):
        fig = plots.plot_sweep(res, quantity=q)
        _canvas_ok(fig, (6.4, 4.2))
        ax = fig.axes[0]
        assert ax.get_xlabel() == "launch.gamma_deg [deg]" and ax.get_ylabel().endswith(f"[{unit}]")
        line = next(l for l in ax.lines if l.get_label() == "burn-out")
        order = np.argsort(res.inputs[:, 0])
        ok = res.ok[order]
        assert np.allclose(line.get_xdata(), res.inputs[order, 0][ok])
        assert np.allclose(line.get_ydata(), res.column(q)[order][ok] * k)
        plt.close(fig)
    with pytest.raises(gt.InputError, match="quantity"):
        plots.plot_sweep(res, quantity="launch.gamma_deg")


def test_sweep_over_a_two_key_grid_is_a_map(tmp_path):
    g = np.linspace(70, 89, 6)
    th = np.linspace(1.45e7, 1.65e7, 4)
    res = gt.sweep(PAPER, {"launch.gamma_deg": g, "vehicle.thrust": th}, tol=1e-8, progress=False)
    fig = plots.plot_sweep(res, "speed")
    _canvas_ok(fig, (6.4, 4.2), tmp_path)
    ax = fig.axes[0]
    assert not ax.patches  # not a histogram
    mesh = ax.collections[0]
    Z = np.where(res.ok, res.speed, np.nan).reshape(res.shape).T
    got = np.ma.filled(mesh.get_array().astype(float), np.nan).reshape(Z.shape)
    assert np.allclose(got, Z, equal_nan=True)
    assert ax.get_xlabel() == "launch.gamma_deg [deg]" and ax.get_ylabel() == "vehicle.thrust [N]"
    assert fig.axes[1].get_ylabel() == "speed at burn-out [m/s]"  # the colour bar
    bad = next((l for l in ax.lines if l.get_label() == "no burn-out"), None)
    assert (bad is None) == bool(res.ok.all())
    if bad is not None:
        assert len(bad.get_xdata()) == int((~res.ok).sum())


def test_monte_carlo_title_has_one_format_and_a_unit(tmp_path):
    import re
    mc = gt.monte_carlo(PAPER, {"vehicle.thrust": ("normal", 1e5)}, samples=50, seed=1,
                        tol=1e-8, progress=False)
    fig = plots.plot_sweep(mc, "z")
    _canvas_ok(fig, (6.4, 4.2), tmp_path)
    ax = fig.axes[0]
    title = ax.get_title().replace("\n", " ")
    m = re.search(r"mean (-?\d+\.(\d+)) km, std (\d+\.(\d+)) km", title)
    assert m, title
    assert len(m.group(2)) == len(m.group(4))  # the same number of decimals
    z = mc.z[mc.ok] / 1e3
    assert float(m.group(1)) == pytest.approx(z.mean(), abs=10 ** -len(m.group(2)))
    assert float(m.group(3)) == pytest.approx(z.std(ddof=1), abs=10 ** -len(m.group(4)))
    assert ax.get_xlabel() == "altitude z at burn-out [km]"
    # (the bins as the histogram makes them: the range of the values, not the patches'
    # edges summed back, which move a value on an edge by a rounding)
    counts, edges = np.histogram(z, bins=min(60, max(10, int(np.sqrt(z.size)))))  # (10 here)
    assert [p.get_height() for p in ax.patches] == list(counts)
    assert ax.patches[0].get_x() == pytest.approx(edges[0], rel=1e-12)
    p50 = [l.get_xdata()[0] for l in ax.lines if l.get_linestyle() == "--"]
    assert p50 == [pytest.approx(np.percentile(z, 50))]


def test_flight_figures_stay_inside_their_canvas(tmp_path):
    traj = gt.simulate(gt.preset("paper"), tol=1e-10)
    _canvas_ok(plots.plot_trajectory(traj), (6.4, 4.2), tmp_path)
    _canvas_ok(plots.plot_histories(traj), (12, 6))
    _canvas_ok(plots.plot_simulation(traj), (12, 10.5))


def test_cli_sweep_plot_draws_the_chosen_quantity(tmp_path, monkeypatch, capsys):
    """--quantity chooses what --plot draws (the figure always showed z)."""
    from gravturn import plots
    from gravturn.cli import main
    seen = {}
    real = plots.plot_sweep

    def spy(res, quantity="z", **kw):
        fig = real(res, quantity=quantity, **kw)
        seen["q"], seen["y"], seen["u"] = quantity, fig.axes[0].lines[0].get_ydata(), res.u
        return fig
    monkeypatch.setattr(plots, "plot_sweep", spy)
    out = tmp_path / "s.png"
    assert main(["sweep", "--preset", "paper-regular", "--param", "launch.gamma_deg=80:85:4",
                 "--plot", str(out), "--quantity", "u", "--no-progress"]) == 0
    assert out.is_file() and seen["q"] == "u"
    np.testing.assert_allclose(seen["y"], seen["u"], rtol=1e-15)  # u in m/s, as drawn
    with pytest.raises(SystemExit) as ei:  # argparse: a usage error, exit 2
        main(["sweep", "--preset", "paper-regular", "--param", "launch.gamma_deg=80:85:4",
              "--quantity", "zz"])
    assert ei.value.code == 2


def test_two_parameter_envelope_is_a_map_in_km(tmp_path):
    """The grid drawn cell by cell in the figure unit (z1 in km), the inadmissible cells blank,
    the min and max marked where they are, the colour bar with its unit."""
    env = gt.envelope(PAPER, ["launch_angle=78:86", "alpha_deg=-2:4"], "z1", points=7, tol=1e-9)
    fig = plots.plot_envelope2(env)
    _canvas_ok(fig, (6.4, 4.6), tmp_path)
    ax = fig.axes[0]
    mesh = ax.collections[0]
    got = np.ma.filled(mesh.get_array().astype(float), np.nan).reshape(env.q.T.shape)
    assert np.allclose(got, env.q.T * 1e-3, equal_nan=True, rtol=1e-15, atol=0)
    assert np.isnan(got).sum() == 49 - env.admissible > 0
    assert ax.get_xlabel() == "launch_angle [deg]" and ax.get_ylabel() == "alpha_deg [deg]"
    assert fig.axes[1].get_ylabel() == "z1 at burn-out [km]"
    marks = {l.get_label().split()[0]: l for l in ax.lines}
    assert (marks["max"].get_xdata()[0], marks["max"].get_ydata()[0]) == env.argmax
    assert (marks["min"].get_xdata()[0], marks["min"].get_ydata()[0]) == env.argmin
    assert f"{env.max * 1e-3:.6g} km" in marks["max"].get_label()
    assert "blank" in ax.get_title()


def test_cli_envelope_with_two_free_parameters_plots_the_map(tmp_path, capsys):
    out = tmp_path / "e2.png"
    assert main(["envelope", "--preset", "paper-regular", "--free", "launch_angle=78:86",
                 "--free", "alpha_deg=-2:4", "--quantity", "u1", "--points", "5", "--tol",
                 "1e-9", "--plot", str(out)]) == 0
    _png_ok(out, (round(6.4 * plots.DPI), round(4.6 * plots.DPI)))
    assert f"wrote {out}" in capsys.readouterr().err


def test_sensitivity_bars_are_the_relative_derivatives():
    """One bar per key, each d(z)/d(key) * key / z (the percent change of z per percent of
    the key); a key at 0 (an angle of 0 deg) drawn per unit and labelled so."""
    case = gt.preset("paper-regular", ["vehicle.eps_deg=0"])
    keys = ["vehicle.thrust", "vehicle.cd", "launch.gamma_deg", "vehicle.eps_deg"]
    s = gt.sensitivity(case, keys)
    fig = gt.plot_sensitivity(s, "z")
    ax = fig.axes[0]
    widths = [p.get_width() for p in ax.patches]
    z = s.value("z")
    want = [s.d("z", "vehicle.thrust") * case.vehicle.thrust / z,
            s.d("z", "vehicle.cd") * case.vehicle.cd / z,
            s.d("z", "launch.gamma_deg") * case.launch.gamma_deg / z,
            s.d("z", "vehicle.eps_deg") / z]
    assert np.allclose(widths, want, rtol=1e-12)
    labels = [t.get_text() for t in ax.get_yticklabels()]
    assert labels[:3] == keys[:3] and labels[3] == "vehicle.eps_deg (per deg)"
    assert widths[1] < 0 < widths[0]  # more drag, lower burn-out; more thrust, higher
    plt.close(fig)


def test_covariance_ellipses_span_the_standard_deviations():
    """The 1-sigma ellipse of two quantities reaches one standard deviation from the mean along
    each axis (a property of the Gaussian's ellipse), the 3-sigma one three; with a Monte Carlo
    run its points are drawn too."""
    case = gt.preset("paper-regular")
    disp = {"vehicle.thrust": ("normal", 1.5e5), "launch.gamma_deg": ("normal", 0.2)}
    cv = gt.covariance(case, disp)
    mc = gt.monte_carlo(case, disp, samples=500, seed=2, progress=False)
    fig = gt.plot_covariance(cv, "x", "u", mc=mc)
    ax = fig.axes[0]
    i, j = cv.quantities.index("x"), cv.quantities.index("u")
    kx = plots.unit_of("x")[1]
    lines = {ln.get_label(): ln for ln in ax.get_lines()}
    for n in (1, 3):
        ln = lines[f"{n}-sigma (linear)"]
        dx = np.abs(np.asarray(ln.get_xdata()) / kx - cv.mean[i]).max()
        du = np.abs(np.asarray(ln.get_ydata()) - cv.mean[j]).max()
        assert dx == pytest.approx(n * cv.std[i], rel=1e-3)
        assert du == pytest.approx(n * cv.std[j], rel=1e-3)
    assert lines["Monte Carlo (500 points)"].get_xdata().size == 500
    plt.close(fig)
