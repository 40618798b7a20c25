"""Output paths of the command line (issue 13): an output never replaces an input or another
output, a path is used exactly as given (one path, one file), every output is checked before the
run, empty paths are refused, every file written is said on stderr; step budgets are bounded;
a sweep in which no point succeeds exits non-zero."""

import os
import sys

import pytest

import gravturn as gt
import gravturn.comparison  # noqa: F401 - imported before any trap (they bind simulate on import)
import gravturn.simulation  # noqa: F401
import gravturn.sweeps  # noqa: F401
import gravturn.tpbvp  # noqa: F401
from gravturn.cli import main

# the modules whose entry points the CLI calls; replaced below by a trap, so that a refusal is
# proven to come before the run
SIM = sys.modules["gravturn.simulation"]
SWEEP = sys.modules["gravturn.sweeps"]


def run(capsys, *argv):
    try:
        code = main([str(a) for a in argv])
    except SystemExit as e:  # argparse usage errors
        code = e.code
    out, err = capsys.readouterr()
    return code, out, err


def one_error_line(err, needle):
    lines = [ln for ln in err.splitlines() if ln.startswith("gravturn: error")]
    assert len(lines) == 1, err
    assert needle in lines[0], err
    assert "Traceback" not in err


@pytest.fixture
def no_run(monkeypatch):
    """Every computation fails the test: the refusal must come before the run."""
    def trap(*a, **k):
        raise AssertionError("the run started before the outputs were checked")
    for mod, name in ((SIM, "simulate"), (SWEEP, "sweep"), (SWEEP, "monte_carlo")):
        monkeypatch.setattr(mod, name, trap)
    tp, cm = sys.modules["gravturn.tpbvp"], sys.modules["gravturn.comparison"]
    monkeypatch.setattr(tp, "solve", trap)
    monkeypatch.setattr(tp, "envelope", trap)
    monkeypatch.setattr(cm, "compare", trap)


@pytest.fixture
def case_file(tmp_path):
    p = tmp_path / "mycase.toml"
    p.write_text(gt.dumps_toml(gt.preset("paper-regular")))
    return p


SIMULATE = ["simulate", "--preset", "paper-regular"]
SWEEP_ARGS = ["sweep", "--preset", "paper-regular", "--param", "launch.gamma_deg=80:86:3",
              "--no-progress", "--tol", "1e-8"]


# ---- an output is never an input ------------------------------------------------------------

def test_csv_onto_the_case_file_is_refused(capsys, case_file, no_run):
    before = case_file.read_text()
    code, _, err = run(capsys, "simulate", case_file, "--csv", case_file)
    assert code == 2 and case_file.read_text() == before
    one_error_line(err, "--csv")
    # the same file by another name (a relative path, a symbolic link) is the same file
    link = case_file.parent / "link.csv"
    os.symlink(case_file, link)
    code, _, err = run(capsys, "simulate", case_file, "--csv", link)
    assert code == 2 and case_file.read_text() == before
    one_error_line(err, "--csv")


@pytest.mark.parametrize("cmd", [
    ["compare"], ["envelope", "--free", "launch_angle=78:86", "--quantity", "z1"],
    ["solve", "--target", "u1=2000", "--free", "launch_angle=78:86"],
    ["sweep", "--param", "launch.gamma_deg=80:86:3"]])
def test_plot_onto_the_case_file_is_refused(capsys, tmp_path, cmd, no_run):
    p = tmp_path / "case.png"  # a case file whose name a plot could take
    p.write_text(gt.dumps_toml(gt.preset("paper-regular")))
    before = p.read_text()
    code, _, err = run(capsys, cmd[0], p, *cmd[1:], "--plot", p)
    assert code == 2 and p.read_text() == before
    one_error_line(err, "--plot")


def test_two_outputs_on_one_path_are_refused(capsys, tmp_path, no_run):
    p = tmp_path / "same.png"
    code, _, err = run(capsys, *SIMULATE, "--csv", p, "--plot", p)
    assert code == 2 and not p.exists()
    one_error_line(err, "--csv")  # a .png is no CSV path
    # one file under two names: a symbolic link, a hard link
    h = tmp_path / "h.csv"
    h.write_text("old\n")
    (tmp_path / "link.png").symlink_to(h)
    os.link(h, tmp_path / "hard.png")
    for other in ("link.png", "hard.png"):
        code, _, err = run(capsys, *SIMULATE, "--csv", h, "--plot", tmp_path / other)
        assert code == 2 and h.read_text() == "old\n"
        one_error_line(err, "--plot")
        assert "--csv" in err
    code, _, err = run(capsys, *SWEEP_ARGS, "--out", h, "--plot", tmp_path / "link.png")
    assert code == 2 and h.read_text() == "old\n"
    one_error_line(err, "--plot")


def test_outputs_inside_the_resume_directory_are_refused(capsys, tmp_path, no_run):
    d = tmp_path / "chunks"
    code, _, err = run(capsys, *SWEEP_ARGS, "--resume", d, "--out", d / "manifest.json")
    assert code == 2 and not d.exists()
    one_error_line(err, "--out")


def test_resume_onto_the_case_file_or_a_file_is_refused(capsys, case_file, no_run):
    before = case_file.read_text()
    code, _, err = run(capsys, "sweep", case_file, "--param", "launch.gamma_deg=80:86:3",
                       "--resume", case_file)
    assert code == 2 and case_file.read_text() == before
    one_error_line(err, "--resume")


# ---- a path is used as given: one path, one file ---------------------------------------------

def test_simulate_plot_writes_one_file_and_nothing_beside_it(capsys, tmp_path):
    pytest.importorskip("matplotlib")
    notes = tmp_path / "notes-histories.png"
    notes.write_bytes(b"someone else's file")
    code, _, err = run(capsys, *SIMULATE, "--plot", tmp_path / "notes.png")
    assert code == 0
    assert notes.read_bytes() == b"someone else's file"
    assert sorted(os.listdir(tmp_path)) == ["notes-histories.png", "notes.png"]
    assert (tmp_path / "notes.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert f"wrote {tmp_path / 'notes.png'}" in err


@pytest.mark.parametrize("opt,path,allowed", [
    ("--plot", "fig", ".png"), ("--plot", "fig.jpg", ".svg"), ("--plot", "fig.PNG.txt", ".pdf"),
    ("--csv", "hist", ".csv"), ("--csv", "hist.txt", ".csv")])
def test_a_missing_or_unknown_extension_is_refused(capsys, tmp_path, no_run, opt, path, allowed):
    code, _, err = run(capsys, *SIMULATE, opt, tmp_path / path)
    assert code == 2 and os.listdir(tmp_path) == []
    one_error_line(err, opt)
    assert allowed in err


def test_a_directory_is_refused(capsys, tmp_path, no_run):
    for opt in ("--plot", "--csv"):
        code, _, err = run(capsys, *SIMULATE, opt, tmp_path)
        assert code == 2 and os.listdir(tmp_path) == []
        one_error_line(err, opt)
        assert "directory" in err
    # a directory named like a file
    d = tmp_path / "fig.png"
    d.mkdir()
    code, _, err = run(capsys, *SIMULATE, "--plot", d)
    assert code == 2 and d.is_dir() and not (tmp_path / "fig.png.png").exists()
    one_error_line(err, "--plot")
    # the plot of a directory path never becomes PATH.png
    code, _, err = run(capsys, *SIMULATE, "--plot", f"{tmp_path}/")
    assert code == 2 and os.listdir(tmp_path) == ["fig.png"]


def test_sweep_out_extensions(capsys, tmp_path, no_run):
    code, _, err = run(capsys, *SWEEP_ARGS, "--out", tmp_path / "r.txt")
    assert code == 2
    one_error_line(err, "--out")
    assert ".csv" in err and ".json" in err and ".nc" in err


# ---- overwriting is allowed; --no-clobber refuses it ------------------------------------------

def test_overwrite_by_default_and_no_clobber(capsys, tmp_path, monkeypatch):
    p = tmp_path / "h.csv"
    p.write_text("old\n")
    code, _, err = run(capsys, *SIMULATE, "--csv", p)
    first = next(ln for ln in p.read_text().splitlines() if not ln.startswith("#"))
    assert code == 0 and first.startswith("t [s]")  # (ascent figures as '#' lines above)
    p.write_text("old\n")
    def trap(*a, **k):
        raise AssertionError("ran")
    monkeypatch.setattr(SIM, "simulate", trap)
    code, _, err = run(capsys, *SIMULATE, "--csv", p, "--no-clobber")
    assert code == 2 and p.read_text() == "old\n"
    one_error_line(err, "--csv")
    assert "--no-clobber" in err


# ---- checked before the run -----------------------------------------------------------------

@pytest.mark.parametrize("opt,name", [("--out", "r.csv"), ("--plot", "r.png")])
def test_sweep_output_in_a_missing_directory_is_refused_before_the_run(capsys, tmp_path, no_run,
                                                                       opt, name):
    code, _, err = run(capsys, *SWEEP_ARGS, opt, tmp_path / "nonexistent-dir" / name)
    assert code == 2
    one_error_line(err, opt)
    assert "nonexistent-dir" in err


def test_output_under_a_file_is_refused_before_the_run(capsys, case_file, no_run):
    code, _, err = run(capsys, "simulate", case_file, "--csv", case_file / "h.csv")
    assert code == 2
    one_error_line(err, "--csv")


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into read-only directories")
def test_output_in_a_read_only_directory_is_refused_before_the_run(capsys, tmp_path, no_run):
    d = tmp_path / "ro"
    d.mkdir()
    d.chmod(0o500)
    try:
        code, _, err = run(capsys, *SWEEP_ARGS, "--out", d / "r.csv")
    finally:
        d.chmod(0o700)
    assert code == 2
    one_error_line(err, "--out")


def test_read_only_directory_is_refused_even_for_root(capsys, tmp_path, no_run, monkeypatch):
    """os.access is what decides (root passes it for a mode-0500 directory, so it is faked)."""
    real = os.access
    monkeypatch.setattr(os, "access", lambda p, m, **k: False if str(p) == str(tmp_path)
                        else real(p, m, **k))
    code, _, err = run(capsys, *SWEEP_ARGS, "--out", tmp_path / "r.csv")
    assert code == 2
    one_error_line(err, "--out")
    assert "writable" in err


# ---- empty values ------------------------------------------------------------------------

@pytest.mark.parametrize("argv,opt", [
    (SIMULATE + ["--csv", ""], "--csv"), (SIMULATE + ["--plot", ""], "--plot"),
    (["compare", "--preset", "paper-regular", "--plot", ""], "--plot"),
    (SWEEP_ARGS + ["--out", ""], "--out"), (SWEEP_ARGS + ["--plot", ""], "--plot"),
    (SWEEP_ARGS + ["--resume", ""], "--resume"), (SWEEP_ARGS + ["--scheduler", ""], "--scheduler"),
    (SWEEP_ARGS + ["--resume", "  "], "--resume")])
def test_empty_paths_are_refused(capsys, tmp_path, monkeypatch, no_run, argv, opt):
    monkeypatch.chdir(tmp_path)
    code, _, err = run(capsys, *argv)
    assert code == 2 and os.listdir(tmp_path) == []
    one_error_line(err, opt)


# ---- every output is said ------------------------------------------------------------------

def test_every_output_says_wrote_path(capsys, tmp_path):
    pytest.importorskip("matplotlib")
    h, f = tmp_path / "h.csv", tmp_path / "f.svg"
    code, out, err = run(capsys, *SIMULATE, "--csv", h, "--plot", f)
    assert code == 0 and h.exists() and f.exists()
    assert f"gravturn: wrote {h}" in err.splitlines() and f"gravturn: wrote {f}" in err.splitlines()
    assert "wrote" not in out
    o, p = tmp_path / "r.csv", tmp_path / "r.png"
    code, out, err = run(capsys, *SWEEP_ARGS, "--out", o, "--plot", p, "--json")
    assert code == 0 and o.exists() and p.exists()
    assert f"gravturn: wrote {o} (3 points)" in err.splitlines()
    assert f"gravturn: wrote {p}" in err.splitlines()
    code, out, err = run(capsys, "compare", "--preset", "paper-regular", "--orders", "4",
                         "--times", "3", "--tol", "1e-8", "--plot", tmp_path / "c.pdf")
    assert code == 0, err
    assert f"gravturn: wrote {tmp_path / 'c.pdf'}" in err.splitlines()


# ---- step budget ------------------------------------------------------------------------

@pytest.mark.parametrize("value", [2**63 - 512, 2**63 - 1, 2**64, 10**9 + 1, 0, -3])
def test_max_steps_bounded_at_the_cli(capsys, value, no_run):
    for argv in (SIMULATE, SWEEP_ARGS, ["compare", "--preset", "paper-regular"]):
        code, _, err = run(capsys, *argv, "--max-steps", value)
        assert code == 2
        one_error_line(err, "--max-steps")


@pytest.mark.parametrize("value", [2**63 - 512, 2**63 - 1, 10**9 + 1])
def test_max_steps_bounded_in_the_library(value):
    case = gt.preset("paper-regular")
    with pytest.raises(gt.InputError, match="max_steps"):
        gt.simulate(case, max_steps=value)
    with pytest.raises(gt.InputError, match="max_steps"):
        gt.sweep(case, {"launch.gamma_deg": [80.0]}, max_steps=value, progress=False)
    assert gt.simulate(case, max_steps=10**9, tol=1e-8).status is gt.Status.BURNOUT


# ---- a sweep in which nothing succeeds -------------------------------------------------------

def test_monte_carlo_with_no_valid_point_exits_3(capsys):
    code, out, err = run(capsys, "sweep", "--preset", "paper-regular", "--disperse",
                         "vehicle.cd=uniform:-2:-1", "--samples", "4", "--no-progress")
    assert code == 3
    one_error_line(err, "no point of the sweep succeeded")
    assert "invalid_input 4" in err


def test_sweep_with_some_points_ok_exits_0(capsys):
    code, _, err = run(capsys, "sweep", "--preset", "paper-regular", "--disperse",
                       "vehicle.cd=uniform:-0.2:0.4", "--samples", "8", "--seed", "3",
                       "--no-progress", "--tol", "1e-8")
    assert code == 0 and "error" not in err


def test_an_output_the_file_system_refuses_is_found_before_the_run(monkeypatch, capsys):
    """os.access says yes to root everywhere: /sys refused the file only after the sweep ran."""
    from gravturn.cli import main
    if not os.path.isdir("/sys/kernel"):
        pytest.skip("no /sys here")

    def no_run(*a, **k):
        raise AssertionError("the sweep ran before its output was found unwritable")
    monkeypatch.setattr(SWEEP, "sweep", no_run)
    code = main(["sweep", "--preset", "paper-regular", "--param", "launch.gamma_deg=70:89:400",
                 "--method", "numeric", "--out", "/sys/kernel/r.csv", "--no-progress"])
    assert code == 2 and "--out" in capsys.readouterr().err


@pytest.mark.filterwarnings("default::RuntimeWarning")  # as a user's Python shows them
def test_resume_warnings_are_one_line_each(tmp_path, capsys):
    """A refused chunk printed two lines (sweep.py:1377: RuntimeWarning ... and its source,
    before the sweep became the package gravturn.sweeps)."""
    from gravturn.cli import main
    argv = ["sweep", "--preset", "paper-regular", "--param", "launch.gamma_deg=80:89:40",
            "--chunk-size", "10", "--resume", str(tmp_path / "r"), "--no-progress"]
    assert main(argv) == 0
    capsys.readouterr()
    for k in range(4):
        (tmp_path / "r" / f"chunk-{k:07d}.npz").write_bytes(b"damaged")
    assert main(argv) == 0
    err = [ln for ln in capsys.readouterr().err.splitlines() if ln.strip()]
    assert len(err) == 4 and all(ln.startswith("gravturn: warning: resume_dir") for ln in err), err


def test_reports_escape_control_characters_of_the_case_name(capsys):
    from gravturn.cli import main
    case = gt.preset("paper-regular").replace(name="a\nb\x00c\x1b[31m")
    assert case.display_name == "a\\nb\\x00c\\x1b[31m"
    from gravturn.report import simulate_report
    head = simulate_report(gt.simulate(case)).splitlines()[0]
    assert "\x1b" not in head and "\x00" not in head and "a\\nb" in head
