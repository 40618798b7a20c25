"""The command line, run in-process (and the installed console script, run as a user runs it:
one success and one refusal, for its exit codes)."""

import csv
import json
import subprocess
import sys
from pathlib import Path

import pytest

import gravturn as gt
from gravturn.cli import main

import truth
from vehicles import IMPACT


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_simulate_report(capsys):
    code, out, err = run(capsys, "simulate", "--preset", "paper-regular")
    assert code == 0 and err == ""
    assert "Burn-out" in out and "130546.852" in out and "2328.925312" in out


def test_simulate_json_is_one_object(capsys):
    code, out, _ = run(capsys, "simulate", "--preset", "paper-regular", "--json", "--method", "I")
    assert code == 0
    d = json.loads(out)
    assert d["status"] == "burnout" and d["method"] == "I" and d["tol"] == 1e-12
    assert isinstance(d["segments"], list) and d["segments"]
    b = d["burnout"]
    assert truth.rel_err([b["x"], b["z"], b["u"], b["w"]], truth.CASE_A["burnout"]) < 1e-11
    # the case in the JSON re-creates the same case
    assert gt.case_from_dict(d["case"]) == gt.preset("paper-regular")


def test_ground_impact_exit_code_and_end(capsys, tmp_path):
    p = tmp_path / "impact.toml"
    case = gt.case_from_dict(IMPACT["low_thrust_30deg"])
    p.write_text(gt.dumps_toml(case))
    code, out, _ = run(capsys, "simulate", str(p), "--json")
    assert code == 3
    d = json.loads(out)
    assert d["status"] == "ground_impact" and "end" in d and "burnout" not in d
    t_ref = truth.integrate(IMPACT["low_thrust_30deg"])[0]
    assert abs(d["end"]["t"] - t_ref) < 1e-9


def test_csv(capsys, tmp_path):
    p = tmp_path / "out.csv"
    code, _, _ = run(capsys, "simulate", "--preset", "paper-regular", "--csv", str(p))
    assert code == 0
    rows = [r for r in csv.reader(p.open()) if not r[0].startswith("#")]  # ascent figures
    assert rows[0][0] == "t [s]" and rows[0][1] == "x [m]" and rows[0][3] == "u [m/s]"
    comments = [ln for ln in p.read_text().splitlines() if ln.startswith("#")]
    assert any(ln.startswith("# max_q [Pa] = ") for ln in comments), comments
    ts = [float(r[0]) for r in rows[1:]]
    assert ts[0] == 0.0 and ts == sorted(ts) and ts[-1] == pytest.approx(140.01971414489896)
    last = [float(v) for v in rows[-1][1:5]]
    assert truth.rel_err(last, truth.CASE_A["burnout"]) < 1e-11


def test_set_override(capsys):
    code, out, _ = run(capsys, "simulate", "--preset", "paper-regular", "--set", "launch.gamma_deg=85",
                       "--set", "vehicle.alpha_deg=0", "--set", "vehicle.cl=0", "--json")
    assert code == 0
    b = json.loads(out)["burnout"]
    assert truth.rel_err([b["x"], b["z"], b["u"], b["w"]], truth.CASE_B["burnout"]) < 1e-11


@pytest.mark.parametrize("argv,needle", [
    (["simulate", "--preset", "paper-regular", "--set", "vehicle.m0=-1"], "vehicle.m0"),
    (["simulate", "--preset", "paper-regular", "--set", "vehicle.foo=1"], "vehicle.foo"),
    (["simulate", "--preset", "nope"], "preset"),
    (["simulate", "/no/such/file.toml"], "no such file"),
    (["simulate"], "CASE"),
    (["simulate", "--preset", "paper-regular", "--tol", "0"], "tol"),
    (["simulate", "--preset", "paper-regular", "--tol", "abc"], "--tol"),
    (["simulate", "--preset", "paper-regular", "--method", "IV"], "--method"),
    (["simulate", "--preset", "paper", "--set", "launch.gamma_deg=45"], "launch.gamma_deg"),
    (["simulate", "--preset", "paper-regular", "--t-end", "999"], "t_end"),
    (["frobnicate"], "invalid choice"),
])
def test_bad_input_exit_2_one_line(capsys, argv, needle):
    try:
        code = main(argv)
    except SystemExit as e:  # argparse usage errors
        code = e.code
    err = capsys.readouterr().err
    assert code == 2
    assert needle in err and "Traceback" not in err
    assert len([ln for ln in err.splitlines() if ln.startswith("gravturn: error")]) == 1


def test_debug_shows_traceback(capsys):
    code = main(["--debug", "simulate", "--preset", "paper-regular", "--set", "vehicle.m0=-1"])
    err = capsys.readouterr().err
    assert code == 2 and "Traceback" in err


def test_help_lists_exit_codes(capsys):
    with pytest.raises(SystemExit) as ei:
        main(["simulate", "--help"])
    assert ei.value.code == 0
    out = capsys.readouterr().out
    assert "exit codes" in out and "3  the flight ended early" in out


CONSOLE_SCRIPT = Path(sys.executable).with_name("gravturn")


@pytest.mark.skipif(not CONSOLE_SCRIPT.exists(), reason="the gravturn command is not installed")
def test_the_console_script_prints_and_exits_as_main_returns(capsys):
    """The rest of this file calls gravturn.cli.main in-process (a process costs ~1 s of
    imports); here the ``gravturn`` command of [project.scripts] itself runs."""
    for argv, code in ((["simulate", "--preset", "paper-regular"], 0),
                       (["simulate", "--preset", "paper-regular", "--set", "vehicle.m0=-1"], 2)):
        out = subprocess.run([str(CONSOLE_SCRIPT), *argv], capture_output=True, text=True,
                             timeout=300)
        assert out.returncode == code == main(argv), out.stderr
        assert out.stdout == capsys.readouterr().out and "Traceback" not in out.stderr
