"""Case files (TOML), presets and --set overrides."""

from pathlib import Path

import pytest

import gravturn as gt
from gravturn.errors import CaseFileError, InputError

PAPER_REGULAR_TOML = """
[environment]
g = 9.81
rho0 = 1.225          # kg/m^3 at the launch altitude z0
scale_height = 2.6e4  # m
[vehicle]
m0 = 7.77e5
thrust = 1.555e7
mass_flow = 2.029e3
propellant_mass = 2.841e5
area = 37.6
cd = 0.15
cl = 0.10
alpha_deg = 2.0
eps_deg = 0.0
[launch]
t0 = 0.0
x0 = 0.0
z0 = 0.0
speed = 50.0
gamma_deg = 80.0
"""


def test_issue_example_equals_preset(tmp_path):
    p = tmp_path / "v.toml"
    p.write_text(PAPER_REGULAR_TOML)
    c = gt.load_case(p)
    ref = gt.preset("paper-regular")
    assert c.environment == ref.environment and c.vehicle == ref.vehicle and c.launch == ref.launch
    assert c.name == "v"


def test_components_alternative():
    text = PAPER_REGULAR_TOML.replace("speed = 50.0", "u0 = 3.0").replace("gamma_deg = 80.0", "w0 = 4.0")
    c = gt.loads_case(text)
    assert (c.launch.u0, c.launch.w0, c.launch.speed) == (3.0, 4.0, 5.0)


@pytest.mark.parametrize("patch,field", [
    (("[launch]", "[launch]\nfoo = 1"), "launch.foo"),
    (("[vehicle]", "[vehicle]\nmass = 1"), "vehicle.mass"),
    (("[environment]", "[weather]\nwind = 3\n[environment]"), "weather"),
    (("speed = 50.0", "speed = 50.0\nu0 = 1.0"), "launch.speed"),
    (("speed = 50.0", "u0 = 50.0"), "launch.gamma_deg/u0"),
    (("speed = 50.0\ngamma_deg = 80.0", "u0 = 50.0"), "launch.w0"),
])
def test_unknown_or_inconsistent_keys(patch, field):
    with pytest.raises(InputError) as ei:
        gt.loads_case(PAPER_REGULAR_TOML.replace(*patch))
    assert field in str(ei.value)


def test_missing_required_vehicle_key():
    with pytest.raises(InputError, match=r"vehicle\.thrust .*required"):
        gt.loads_case(PAPER_REGULAR_TOML.replace("thrust = 1.555e7\n", ""))


def test_missing_velocity():
    text = PAPER_REGULAR_TOML.replace("speed = 50.0", "").replace("gamma_deg = 80.0", "")
    with pytest.raises(InputError, match=r"launch\.speed"):
        gt.loads_case(text)


def test_wrong_type_names_field_and_range():
    with pytest.raises(InputError, match=r"vehicle\.m0 = 'heavy' .*0 < m0 <= 1e\+12 \(kg\)"):
        gt.loads_case(PAPER_REGULAR_TOML.replace("m0 = 7.77e5", 'm0 = "heavy"'))


def test_bad_toml_and_missing_file(tmp_path):
    with pytest.raises(CaseFileError, match="invalid TOML"):
        gt.loads_case("[vehicle\nm0 = 1")
    with pytest.raises(CaseFileError, match="no such file"):
        gt.load_case(tmp_path / "nope.toml")
    with pytest.raises(CaseFileError, match="directory"):
        gt.load_case(tmp_path)
    bad = tmp_path / "bin.toml"
    bad.write_bytes(b"\xff\xfe\x00")
    with pytest.raises(CaseFileError, match="UTF-8"):
        gt.load_case(bad)


def test_overrides():
    c = gt.preset("paper-regular", ["vehicle.cd=0.3", "launch.gamma_deg=70", "environment.g=9.8"])
    assert c.vehicle.cd == 0.3 and c.launch.gamma_deg == 70.0 and c.environment.g == 9.8


@pytest.mark.parametrize("item,field", [
    ("vehicle.cd", "--set"), ("cd=0.3", "--set"), ("vehicle.cd=abc", "vehicle.cd"),
    ("rocket.cd=0.3", "rocket.cd"), ("vehicle.color=1", "vehicle.color"),
    ("vehicle.cd=-1", "vehicle.cd"),
])
def test_bad_overrides(item, field):
    with pytest.raises(InputError) as ei:
        gt.preset("paper-regular", [item])
    assert field in str(ei.value)


def test_unknown_preset():
    with pytest.raises(InputError, match="preset = 'moon'.*paper, paper-regular"):
        gt.preset("moon")


@pytest.mark.parametrize("name", ["paper", "paper-regular"])
def test_round_trip(name):
    c = gt.preset(name)
    again = gt.loads_case(gt.dumps_toml(c))
    assert again == c
    assert gt.case_from_dict(gt.case_to_dict(c)) == c


def test_round_trip_components():
    c = gt.loads_case(PAPER_REGULAR_TOML.replace("speed = 50.0", "u0 = 0.1").replace(
        "gamma_deg = 80.0", "w0 = 0.3"))
    assert gt.loads_case(gt.dumps_toml(c)) == c


@pytest.mark.parametrize("speed, gamma", [(5.0, 80.0), (12.3, 33.3), (0.7, 89.0)])
def test_a_rail_launch_with_a_start_speed_round_trips(speed, gamma):
    """A rail start with a speed whose speed and angle do not give back its components is
    written as u0, w0 and the rail's gamma_deg (it was written without the angle, so the file,
    a sweep's points and a saved result's rerun were refused: a rail needs its angle), and
    reads back to the same launch; the components with an angle stay refused without a
    rail."""
    base = gt.case_to_dict(gt.preset("paper"))
    base["launch"] = {"speed": speed, "gamma_deg": gamma, "rail_release_speed": 40.0}
    c = gt.case_from_dict(base)
    d = gt.case_to_dict(c)
    assert gt.case_from_dict(d) == c and gt.loads_case(gt.dumps_toml(c)) == c
    if "u0" in d["launch"]:
        assert d["launch"]["gamma_deg"] == gamma
        no_rail = {k: v for k, v in d["launch"].items() if k != "rail_release_speed"}
        with pytest.raises(InputError, match="not both"):
            gt.case_from_dict({**d, "launch": no_rail})
    res = gt.sweep(c, {"vehicle.cd": [0.1, 0.2]}, tol=1e-9, workers=1, progress=False,
                   invalid="mark")
    assert "invalid_input" not in {str(s) for s in res.status}


def test_the_rail_form_with_components_keeps_them_and_its_angle():
    """A rail launch written as u0, w0 and the rail's gamma_deg: a key of the components form
    leaves its components and angle alone (a Monte Carlo's nominal of launch.w0 is the case's,
    not 0), one of the speed form converts them but keeps the rail's own angle."""
    from gravturn.caseio import apply_overrides
    from gravturn.sweeps.montecarlo import nominal_value
    base = gt.case_to_dict(gt.preset("paper"))
    base["launch"] = {"speed": 5.0, "gamma_deg": 80.0, "rail_release_speed": 40.0}
    c = gt.case_from_dict(base)
    d = gt.case_to_dict(c)
    assert "u0" in d["launch"] and nominal_value(d, "launch.w0") == c.launch.w0
    base["launch"] = {"u0": 1.0, "w0": 10.0, "gamma_deg": 84.289406863, "rail_length": 30.0}
    c = gt.case_from_dict(base)
    p = gt.case_from_dict(apply_overrides(gt.case_to_dict(c),
                                          [f"launch.speed={c.launch.speed!r}"]))
    assert p.launch.gamma_deg == c.launch.gamma_deg


def test_a_burn_time_past_the_limit_by_rounding_is_an_input_error():
    """A stage whose schedule gives no flow and whose exhaustion, computed interval by
    interval, lands an ulp past the burn-time limit: an InputError naming the flow (it was a
    ValueError from max() of nothing)."""
    c, prop, ta = 587.9930255374159, 5879930255.374159, 8824789.243360575
    v = gt.Vehicle(m0=prop * 2, thrust=c * 3000, mass_flow=c, propellant_mass=prop, area=1.0)
    with pytest.raises(InputError, match="mass_flow"):
        gt.Stage(vehicle=v, schedule=[gt.ScheduleEntry(t=ta, thrust=c * 2900)])


def test_paper_preset_is_from_rest():
    c = gt.preset("paper")
    assert c.launch.speed == 0.0 and c.launch.gamma_deg is None
    assert c.vehicle.alpha_deg == 2.0 and c.vehicle.eps_deg == 0.0


# ------------------------------------------------------------------------------------------
# issue 13: case files that crashed, API type checks, messages

import math  # noqa: E402
import os  # noqa: E402

import numpy as np  # noqa: E402
from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from gravturn.cli import main  # noqa: E402

STAGED_TOML = """
[[stage]]
m0 = 7.77e5
thrust = 1.555e7
mass_flow = 2.029e3
propellant_mass = 2.841e5
area = 37.6
jettison_mass = 1.0e5
[[stage]]
thrust = 3.0e6
mass_flow = 1.0e3
propellant_mass = 2.0e5
area = 10.0
[launch]
speed = 50.0
gamma_deg = 80.0
"""


def _one_line_input_error(text, field=None):
    with pytest.raises(InputError) as ei:
        gt.loads_case(text)
    msg = str(ei.value)
    assert "\n" not in msg and len(msg) < 600, msg
    if field is not None:
        assert field in msg, msg
    return msg


@pytest.mark.parametrize("text,needle", [
    ("a = " + "[" * 600 + "]" * 600, "nested too deeply"),
    ("a = " + "{b = " * 600 + "1" + "}" * 600, "nested too deeply"),
    (PAPER_REGULAR_TOML.replace("m0 = 7.77e5", "m0 = " + "9" * 5000), "4300 digits"),
])
def test_parser_limits_are_case_file_errors(text, needle):
    with pytest.raises(CaseFileError, match=needle):
        gt.loads_case(text)


@pytest.mark.parametrize("patch,field", [
    (("m0 = 7.77e5", "m0 = 1e308"), "vehicle.m0"),
    (("thrust = 1.555e7", "thrust = 1e308"), "vehicle.thrust"),
    (("area = 37.6", "area = 1e308"), "vehicle.area"),
    (("mass_flow = 2.029e3", "mass_flow = 1e-300"), "vehicle.mass_flow"),
    (("scale_height = 2.6e4", "scale_height = 1e308"), "environment.scale_height"),
    (("scale_height = 2.6e4", "scale_height = 5e-324"), "environment.scale_height"),
    (("cd = 0.15", "cd = 1e300"), "vehicle.cd"),
    (("cl = 0.10", "cl = -1e300"), "vehicle.cl"),
    (("m0 = 7.77e5", "m0 = 1e-300\npropellant_mass = 5e-301"), "vehicle.m0"),
])
def test_huge_and_tiny_values_are_refused(patch, field):
    text = PAPER_REGULAR_TOML.replace(*patch)
    if "propellant_mass = 5e-301" in text:
        text = text.replace("propellant_mass = 2.841e5\n", "")
    _one_line_input_error(text, field)


def test_schedule_flow_too_small_names_the_stage_and_entry():
    text = STAGED_TOML.replace("jettison_mass = 1.0e5\n",
                               "jettison_mass = 1.0e5\n[[stage.schedule]]\nt = 10.0\n"
                               "mass_flow = 1e-300\n")
    _one_line_input_error(text, "stage.1.schedule.1.mass_flow")
    # a flow within its range that makes the propellant last beyond the longest burn time
    text = text.replace("mass_flow = 1e-300", "mass_flow = 1e-8")
    msg = _one_line_input_error(text, "stage.1.schedule.1.mass_flow")
    assert "1e+07 s" in msg


@pytest.mark.parametrize("patch,field", [
    (("mass_flow = 1.0e3", "mass_flow = -1.0"), "stage.2.mass_flow"),
    (("area = 10.0", "area = 0.0"), "stage.2.area"),
    (("thrust = 3.0e6", "thrust = 3.0e6\ncoast_time = -1.0"), "stage.2.coast_time"),
    (("jettison_mass = 1.0e5", "jettison_mass = 1.0e9"), "stage.1.jettison_mass"),
    (("thrust = 3.0e6", "thrust = 3.0e6\nm0 = 3.0e5"), "stage.2.m0"),
    (("area = 10.0", "area = 10.0\n[[stage.schedule]]\nt = -1.0\nthrust = 1.0"),
     "stage.2.schedule.1.t"),
    (("area = 10.0", "area = 10.0\n[[stage.schedule]]\nt = 1e6\nthrust = 1.0"),
     "stage.2.schedule.1.t"),
    (("area = 10.0", "area = 10.0\n[[stage.schedule]]\nt = 1.0\nthrust = 1.0\n"
      "[[stage.schedule]]\nt = 0.5\nthrust = 2.0"), "stage.2.schedule.2.t"),
    (("area = 10.0", "area = 10.0\n[[stage.schedule]]\nthrust = 1.0"), "stage.2.schedule.1.t"),
])
def test_stage_errors_name_the_stage_as_sweep_keys_do(patch, field):
    msg = _one_line_input_error(STAGED_TOML.replace(*patch), field)
    assert "stage[" not in msg


def test_coast_time_is_bounded_like_the_burn_time():
    from gravturn.model import MAX_BURN_TIME, MAX_COAST_TIME
    assert MAX_COAST_TIME == MAX_BURN_TIME
    text = STAGED_TOML.replace("jettison_mass = 1.0e5", "jettison_mass = 1.0e5\ncoast_time = 1e14")
    _one_line_input_error(text, "stage.1.coast_time")
    ok = gt.loads_case(text.replace("1e14", "1e7"))
    assert ok.stages[0].coast_time == 1e7


def test_empty_case_file_says_what_is_missing():
    msg = _one_line_input_error("", "launch is missing")
    assert "speed and gamma_deg" in msg and "u0 and w0" in msg and "None" not in msg
    msg = _one_line_input_error("[launch]\n", "launch.speed is missing")
    assert "None" not in msg
    msg = _one_line_input_error(PAPER_REGULAR_TOML.replace("thrust = 1.555e7\n", ""),
                                "vehicle.thrust is missing")
    assert "None" not in msg


def test_denormal_launch_speed_is_refused_truthfully():
    msg = _one_line_input_error(PAPER_REGULAR_TOML.replace("speed = 50.0", "speed = 5e-324"),
                                "launch.speed = 5e-324")
    assert "90 deg" not in msg and "contradicts" not in msg and "underflow" in msg
    _one_line_input_error(PAPER_REGULAR_TOML.replace("speed = 50.0", "u0 = 5e-324").replace(
        "gamma_deg = 80.0", "w0 = 1.0"), "launch.u0")
    # small but normal speeds keep their direction
    c = gt.loads_case(PAPER_REGULAR_TOML.replace("speed = 50.0", "speed = 1e-300"))
    assert c.launch.gamma_deg == 80.0


def test_long_values_are_cut_in_messages():
    msg = _one_line_input_error(PAPER_REGULAR_TOML.replace("m0 = 7.77e5", "m0 = -" + "9" * 400),
                                "vehicle.m0")
    assert "9" * 41 not in msg and "400 digits" in msg
    msg = _one_line_input_error(PAPER_REGULAR_TOML.replace("cd = 0.15", 'cd = "' + "x" * 500 + '"'),
                                "vehicle.cd")
    assert "x" * 41 not in msg and "..." in msg


def test_control_characters_in_keys_stay_on_one_line():
    _one_line_input_error(PAPER_REGULAR_TOML.replace("[launch]", '[launch]\n"a\\nb" = 1'), "a\\nb")


# --- files --------------------------------------------------------------------------------

def test_case_file_size_is_capped(tmp_path):
    from gravturn.caseio import MAX_CASE_BYTES
    big = tmp_path / "big.toml"
    big.write_bytes(b"#" * (MAX_CASE_BYTES + 1))
    with pytest.raises(CaseFileError, match="larger than"):
        gt.load_case(big)
    with pytest.raises(CaseFileError, match="more than"):
        gt.loads_case("#" * (MAX_CASE_BYTES + 1))


@pytest.mark.skipif(not os.path.exists("/dev/zero"), reason="no /dev/zero")
def test_devices_and_pipes_are_refused_without_reading(tmp_path):
    with pytest.raises(CaseFileError, match="not a regular file"):
        gt.load_case("/dev/zero")
    fifo = tmp_path / "fifo.toml"
    os.mkfifo(fifo)  # nobody writes: opening it for reading must not block
    with pytest.raises(CaseFileError, match="not a regular file"):
        gt.load_case(fifo)


@pytest.mark.skipif(not os.path.exists("/dev/zero"), reason="no /dev/zero")
def test_cli_exits_2_with_one_line_on_bad_case_files(tmp_path, capsys):
    deep = tmp_path / "deep.toml"
    deep.write_text("a = " + "[" * 600 + "]" * 600)
    huge = tmp_path / "huge.toml"
    huge.write_text(PAPER_REGULAR_TOML.replace("m0 = 7.77e5", "m0 = 1e308"))
    for path in ("/dev/zero", deep, huge):
        capsys.readouterr()
        assert main(["simulate", str(path)]) == 2
        err = capsys.readouterr().err.strip()
        assert err and "\n" not in err and "Traceback" not in err, err


# --- API argument types -------------------------------------------------------------------

@pytest.mark.parametrize("call,field", [
    (lambda: gt.loads_case(None), "text"),
    (lambda: gt.loads_case(b"[vehicle]"), "text"),
    (lambda: gt.loads_case(PAPER_REGULAR_TOML, None), "overrides"),
    (lambda: gt.loads_case(PAPER_REGULAR_TOML, "vehicle.cd=0.2"), "overrides"),
    (lambda: gt.load_case(0), "path"),
    (lambda: gt.load_case(None), "path"),
    (lambda: gt.load_case("x.toml", 5), "overrides"),
    (lambda: gt.preset("paper", None), "overrides"),
    (lambda: gt.preset("paper", 3), "overrides"),
    (lambda: gt.preset(["paper"]), "preset"),
    (lambda: gt.preset(None), "preset"),
    (lambda: gt.preset("paper", [None]), "--set"),
])
def test_api_types_give_input_errors(call, field):
    with pytest.raises(InputError) as ei:
        call()
    assert ei.value.field == field or str(ei.value).startswith(field), str(ei.value)
    assert "\n" not in str(ei.value)


# --- names: dumps_toml escapes them so that a case round-trips ----------------------------

def test_name_with_newline_round_trips_and_sweeps():
    c = gt.preset("paper-regular").replace(name="a\nb\t\"c\"\\d\x00\x7f\x1b")
    again = gt.loads_case(gt.dumps_toml(c))
    assert again.name == c.name and again == c
    res = gt.sweep(c, {"launch.gamma_deg": [80.0, 81.0]}, workers=1, progress=False)
    assert len(res) == 2


def test_lone_surrogates_in_names_are_refused():
    with pytest.raises(InputError, match="name"):
        gt.preset("paper-regular").replace(name="a\ud800")


@settings(max_examples=300, deadline=None, derandomize=True, database=None,
          suppress_health_check=list(HealthCheck))
@given(st.text())
def test_any_name_round_trips(name):
    c = gt.preset("paper-regular").replace(name=name)
    text = gt.dumps_toml(c)
    again = gt.loads_case(text, source="x.toml")
    assert again.name == (name or "x")
    assert again.environment == c.environment and again.vehicle == c.vehicle
    assert again.launch == c.launch
    text.encode("utf-8")  # what a file can hold


@pytest.mark.parametrize("value", [np.float64(0.2), np.float32(0.25), np.int64(0), 1])
def test_numpy_numbers_are_numbers(value):
    v = gt.Vehicle(m0=7.77e5, thrust=1.555e7, mass_flow=2.029e3, propellant_mass=2.841e5,
                   area=37.6, cd=value)
    assert type(v.cd) is float and v.cd == float(value)
    assert math.isfinite(v.cd)
    with pytest.raises(InputError, match="vehicle.cd"):
        gt.Vehicle(m0=7.77e5, thrust=1.555e7, mass_flow=2.029e3, propellant_mass=2.841e5,
                   area=37.6, cd=np.bool_(True))


def test_set_with_an_empty_value_is_no_silent_removal(capsys):
    """--set vehicle.cd= dropped the key silently (cd 0.0 flown, exit 0), and a misspelt
    vehicle.cdx= passed: an empty shell variable.  A removal now says so, and an empty value
    for a key the case does not have is refused."""
    from gravturn.cli import main
    with pytest.warns(UserWarning, match=r"removes vehicle\.cd"):
        case = gt.preset("paper-regular", ["vehicle.cd="])
    assert case.vehicle.cd == 0.0  # the documented default
    for item in ("vehicle.cdx=", "launch.kick_speed= "):
        with pytest.raises(gt.InputError, match="the case has no"):
            gt.preset("paper-regular", [item])
    assert main(["simulate", "--preset", "paper-regular", "--set", "vehicle.cdx="]) == 2
    capsys.readouterr()
    assert main(["simulate", "--preset", "paper-regular", "--set", "vehicle.cd="]) == 0
    err = capsys.readouterr().err
    assert "gravturn: warning: --set vehicle.cd= removes vehicle.cd" in err


def test_set_values_that_break_the_toml_reader_are_refused():
    """A 5000-digit integer (ValueError) or 600 brackets (RecursionError) exited 1."""
    from gravturn.cli import main
    for raw in ("9" * 5000, "[" * 600, "[" * 200 + "]" * 200):
        with pytest.raises(gt.InputError):
            gt.preset("paper-regular", [f"vehicle.cd={raw}"])
        assert main(["simulate", "--preset", "paper-regular", "--set", f"vehicle.cd={raw}"]) == 2


def test_set_of_the_other_launch_form_converts_the_launch():
    """--set launch.u0 on a speed/gamma case collided with it; now it switches the form, and
    both forms at once are refused (the last would win)."""
    case = gt.preset("paper-regular", ["launch.u0=10"])
    assert case.launch.u0 == 10.0
    assert case.launch.w0 == pytest.approx(50.0 * math.sin(math.radians(80.0)), rel=1e-15)
    back = gt.preset("paper-regular", ["launch.gamma_deg=85"])
    assert back.launch.gamma_deg == 85.0 and back.launch.speed == pytest.approx(50.0, rel=1e-15)
    with pytest.raises(gt.InputError, match="one launch form"):
        gt.preset("paper-regular", ["launch.u0=1", "launch.speed=30"])


# ---- cold review: stage keys of --set -------------------------------------------------------

SCHEDULED_TOML = STAGED_TOML.replace(
    "area = 10.0\n", "area = 10.0\n[[stage.schedule]]\nt = 50.0\nthrust = 2.0e6\n")


def test_a_stage_key_on_a_single_vehicle_case_says_to_use_vehicle_keys():
    with pytest.raises(InputError) as ei:
        gt.preset("paper-regular", ["stage.1.cd=0.1"])
    msg = str(ei.value)
    assert "vehicle.cd" in msg and "no [[stage]] tables" in msg, msg
    assert "<= 0" not in msg and "\n" not in msg


def test_set_a_schedule_entry_of_a_stage():
    c = gt.loads_case(SCHEDULED_TOML, ["stage.2.schedule.1.t=20", "stage.2.schedule.1.mass_flow=900"])
    e = c.stages[1].schedule[0]
    assert (e.t, e.thrust, e.mass_flow) == (20.0, 2.0e6, 900.0)
    assert c.stages[0].schedule == ()
    # the same case written out by hand
    by_hand = gt.loads_case(SCHEDULED_TOML.replace("t = 50.0\n", "t = 20.0\nmass_flow = 900.0\n"))
    assert c.stages == by_hand.stages


def test_a_set_schedule_value_is_validated_as_usual():
    with pytest.raises(InputError, match=r"stage\.2\.schedule\.1\.t"):
        gt.loads_case(SCHEDULED_TOML, ["stage.2.schedule.1.t=-5"])
    with pytest.raises(InputError, match=r"stage\.2\.schedule\.1\.bogus.*unknown key"):
        gt.loads_case(SCHEDULED_TOML, ["stage.2.schedule.1.bogus=1"])


@pytest.mark.parametrize("item,needles", [
    ("stage.2.schedule.2.t=20", ["1 <= M <= 1", "stage 2's [[stage.schedule]] entries"]),
    ("stage.1.schedule.1.t=20", ["stage 1 has none", "stage.N.schedule.M.t of a stage with"]),
    ("stage.3.cd=0.1", ["1 <= N <= 2"]),
    ("stage.2.sched.1.t=20", ["stage.N.KEY or stage.N.schedule.M.KEY"]),
])
def test_a_schedule_entry_or_stage_out_of_range_is_named(item, needles):
    with pytest.raises(InputError) as ei:
        gt.loads_case(SCHEDULED_TOML, [item])
    msg = str(ei.value)
    assert "\n" not in msg
    for n in needles:
        assert n in msg, msg


def test_dumped_stages_take_an_override_of_an_earlier_stage_mass(tmp_path):
    """A later stage's ``m0`` follows from the stage before (its burn-out mass less the
    jettisoned mass): a dumped case leaves it out, so that the file read back with an override
    of stage 1's ``m0`` is that case (stage 2 ignites 1e4 kg heavier), not a refused one."""
    case = gt.load_case(Path(__file__).parents[1] / "examples" / "two_stage.toml")
    path = tmp_path / "dumped.toml"
    path.write_text(gt.dumps_toml(case))
    assert gt.load_case(path) == case
    heavier = gt.load_case(path, ["stage.1.m0=1.3e5"])
    first = case.stages[0]
    assert heavier.stages[1].vehicle.m0 == pytest.approx(
        1.3e5 - first.vehicle.propellant_mass - first.jettison_mass, rel=1e-15)


def test_a_later_stage_mass_equal_to_rounding_is_left_out_too():
    """A Python-built stage 2 whose m0 is its stage 1's burn-out less jettison computed in
    another order (22000.09999999999 against 22000.1) is written without it as well, so that
    the file takes an override of stage 1's m0 (a new user's trial: it was refused)."""
    s1 = gt.Stage(vehicle=gt.Vehicle(m0=120000.3, thrust=1.8e6, mass_flow=600.0,
                                     propellant_mass=90000.1, area=4.9, cd=0.3),
                  jettison_mass=8000.1)
    m0 = 120000.3 - (90000.1 + 8000.1)
    assert m0 != s1.vehicle.m1 - s1.jettison_mass  # (the two orders round apart)
    s2 = gt.Stage(vehicle=gt.Vehicle(m0=m0, thrust=2.5e5, mass_flow=80.0,
                                     propellant_mass=1.6e4, area=4.9, cd=0.3))
    case = gt.preset("paper-regular").replace(vehicle=None, stages=(s1, s2))
    text = gt.dumps_toml(case)
    heavier = gt.loads_case(text, ["stage.1.m0=1.3e5"])
    assert heavier.stages[1].vehicle.m0 == pytest.approx(1.3e5 - 90000.1 - 8000.1, rel=1e-14)

