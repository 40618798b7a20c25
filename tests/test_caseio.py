"""Case files (TOML), presets and --set overrides."""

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
    with pytest.raises(InputError, match=r"vehicle\.m0 = 'heavy' .*0 < m0 < inf \(kg\)"):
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


def test_paper_preset_is_from_rest():
    c = gt.preset("paper")
    assert c.launch.speed == 0.0 and c.launch.gamma_deg is None
    assert c.vehicle.alpha_deg == 2.0 and c.vehicle.eps_deg == 0.0
