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
