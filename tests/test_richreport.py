"""Rich tables on a terminal carry the same numbers as the plain reports; pipes get plain text."""

import importlib
import io

import pytest

import gravturn as gt

rich = pytest.importorskip("rich")
from rich.console import Console  # noqa: E402

rr = importlib.import_module("gravturn.richreport")
PAPER = gt.preset("paper-regular")


def _render(renderables):
    con = Console(record=True, width=200, file=io.StringIO())
    for r in renderables:
        con.print(r)
    return con.export_text()


def test_simulate_tables_have_the_burnout_numbers():
    traj = gt.simulate(PAPER, tol=1e-10)
    text = _render(rr.simulate_tables(traj))
    b = traj.burnout
    for v in (f"{b.x:.3f}", f"{b.z:.3f}", f"{b.u:.6f}", f"{b.w:.6f}", f"{b.gamma_deg:.6f}"):
        assert v in text
    assert "Burn-out" in text and traj.message in text


def test_sweep_and_solve_tables():
    res = gt.sweep(PAPER, {"launch.gamma_deg": [60.0, 80.0, 85.0]}, tol=1e-9, progress=False)
    text = _render(rr.sweep_tables(res))
    assert "ground_impact" in text and "burnout" in text
    assert f"{res.summary()['stats']['z']['mean']:.6g}" in text
    r = gt.solve(PAPER, "u1=2000", "launch_angle=80:86", points=21)
    text = _render(rr.solve_tables(r))
    assert text.splitlines()[0] == r.verdict
    for s in r.solutions:
        assert f"{s.burnout.z:.3f}" in text


def test_plain_text_when_piped(capsys):
    assert not rr.use_rich(io.StringIO())
    rr.emit(lambda: "plain", lambda: ["rich"])  # pytest's captured stdout is not a terminal
    assert capsys.readouterr().out == "plain\n"


def _render_width(renderables, width):
    con = Console(record=True, width=width, file=io.StringIO())
    for r in renderables:
        con.print(r)
    return con.export_text()


@pytest.mark.parametrize("width", [80, 100])
def test_simulate_tables_have_what_the_plain_report_has(width):
    from gravturn.report import ascent_rows
    case = gt.load_case("examples/two_stage.toml")
    traj = gt.simulate(case, tol=1e-10)
    text = _render_width(rr.simulate_tables(traj), width)
    assert max(map(len, text.splitlines())) <= width
    assert f"burn time {case.burn_time:.6f} s" in text
    assert f"ideal delta-v {case.ideal_delta_v:.3f} m/s" in text
    assert "Steps" in text and "Ascent" in text
    for s in traj.segments:  # the step table, every number whole
        assert f"{s.t_end:.6f}" in text and f"{s.error_estimate:.2e}" in text
    for ph in traj.phases:
        for v in (f"{ph.end.z:.3f}", f"{ph.end.u:.6f}", f"{ph.end.w:.6f}"):
            assert v in text
    for _, value in ascent_rows(traj)[:3]:
        assert value.split(" at ")[0] in text
    text = _render_width(rr.simulate_tables(gt.simulate(gt.preset("paper"))), width)
    assert "note: the flight path angle passed 90 deg" in text


@pytest.mark.parametrize("width", [80, 100])
def test_solve_tables_never_cut_a_number(width):
    r = gt.solve(PAPER, "u1=2000", "launch_angle=70:86", points=21)
    text = _render_width(rr.solve_tables(r), width)
    assert max(map(len, text.splitlines())) <= width
    assert len(r.solutions) == 2
    for s in r.solutions:
        b = s.burnout
        for v in [f"{v:.12g}" for v in s.free.values()] + [
                f"{b.t:.6f}", f"{b.x:.3f}", f"{b.z:.3f}", f"{b.u:.6f}", f"{b.w:.6f}",
                f"{b.gamma_deg:.6f}", f"{s.t2:.6f}"]:
            assert v in text
    assert "..." not in text and "\u2026" not in text


def test_compare_and_paper_tables_fit_100_columns():
    import math
    from gravturn.comparison import compare
    from gravturn.paper import reproduce
    from gravturn.report import table_number
    c = compare(PAPER, repeat=1)
    for width in (80, 100):
        text = _render_width(rr.compare_tables(c), width)
        assert max(map(len, text.splitlines())) <= width
        for m in c.methods:
            assert f"{m.end_error:.2e}" in text
        for g in c.global_series:
            for row in g.errors:
                for e in row:
                    assert (f"{e:.1e}" if math.isfinite(e) else "diverged") in text
    d = reproduce()
    text = _render_width(rr.paper_tables(d), 100)
    assert max(map(len, text.splitlines())) <= 100
    for table in ("table1", "table2", "table3"):
        for k, v in d[table].items():
            assert table_number(v["computed"]) in text
