"""The model (eqs 1-4) and the derived parameters of Table 1."""

import math

import pytest

import gravturn as gt
from gravturn.errors import InputError

# Table 1 of the paper, "Calculated parameters" and "Calculated matrices", as printed.
TABLE1_PAPER = {
    "m_star": "1.198e6", "a": "5.533e1", "b": "1.129e2", "f": "7.706e-1", "t_star": "3.829e2",
    "v_star": "6.789e1", "burn_time": "1.4e2", "b11": "1.128e2", "b12": "-3.94", "b21": "3.94",
    "b22": "1.128e2", "f11": "0.118", "f12": "0.073", "f21": "-0.073", "f22": "0.118",
}


def _sig_digits(text):
    mant = text.lstrip("-").split("e")[0].replace(".", "").lstrip("0")
    return len(mant)
# shared/reference/vectors.json "table1_derived" (exact functions of the inputs).
TABLE1_EXACT = {
    "m_star": 1197560.0, "a": 55.33164768064415, "b": 112.87921229670255,
    "f": 0.7706306306306306, "t_star": 382.94726466239524, "v_star": 67.8944658944659,
    "burn_time": 140.01971414489896, "mu1": 0.6343629343629343, "b11": 112.81044933046564,
    "b12": -3.9394276973296773, "b21": 3.9394276973296773, "b22": 112.81044933046564,
    "f11": 0.11821363960608298, "f12": 0.07298192515433834, "f21": -0.07298192515433834,
    "f22": 0.11821363960608298,
}


def test_table1_matches_paper_to_its_digits():
    t = gt.preset("paper").table1()
    for name, printed in TABLE1_PAPER.items():
        d = _sig_digits(printed)
        assert float(f"{t[name]:.{d - 1}e}") == pytest.approx(float(printed), rel=1e-12), name


def test_table1_exact_values():
    t = gt.preset("paper").table1()
    for name, val in TABLE1_EXACT.items():
        assert t[name] == pytest.approx(val, rel=1e-14, abs=1e-15), name


def test_other_derived():
    c = gt.preset("paper")
    assert c.tau1 == pytest.approx(1 - c.mu1, rel=1e-15)
    assert c.ideal_delta_v == pytest.approx(3488.0898324325794, rel=1e-13)
    assert c.t1 == pytest.approx(140.01971414489896, rel=1e-15)


def test_aero_matrix_is_scaled_rotation():
    # F = [[cos a, sin a], [sin a, -cos a]] [[CD, CL], [CL, -CD]] = [[A, B], [-B, A]]  (eq 3b)
    v = gt.Vehicle(m0=1, thrust=1, mass_flow=1, propellant_mass=0.5, area=1, cd=0.3, cl=0.7,
                   alpha_deg=13.0)
    a = math.radians(13.0)
    F = [[math.cos(a) * 0.3 + math.sin(a) * 0.7, math.cos(a) * 0.7 - math.sin(a) * 0.3],
         [math.sin(a) * 0.3 - math.cos(a) * 0.7, math.sin(a) * 0.7 + math.cos(a) * 0.3]]
    A, B = v.aero_AB
    assert F[0][0] == pytest.approx(A) and F[1][1] == pytest.approx(A)
    assert F[0][1] == pytest.approx(B) and F[1][0] == pytest.approx(-B)


def test_cos_sin_deg_exact_at_right_angles():
    from gravturn.model import cos_sin_deg
    assert cos_sin_deg(90.0) == (0.0, 1.0)
    assert cos_sin_deg(-90.0) == (0.0, -1.0)
    assert cos_sin_deg(180.0) == (-1.0, 0.0)
    assert cos_sin_deg(0.0) == (1.0, 0.0)


GOOD_VEHICLE = dict(m0=7.77e5, thrust=1.555e7, mass_flow=2.029e3, propellant_mass=2.841e5,
                    area=37.6, cd=0.15, cl=0.10, alpha_deg=2.0, eps_deg=0.0)

# (field, bad value, text that must appear in the allowed range)
VEHICLE_BAD = [
    ("m0", 0.0, "0 < m0"), ("m0", -5.0, "0 < m0"), ("m0", float("nan"), "0 < m0"),
    ("m0", "heavy", "0 < m0"), ("m0", True, "0 < m0"), ("m0", float("inf"), "0 < m0"),
    ("thrust", 0.0, "0 < thrust"), ("thrust", -1.0, "0 < thrust"),
    ("mass_flow", 0.0, "0 < mass_flow"), ("mass_flow", -2.0, "0 < mass_flow"),
    ("propellant_mass", 0.0, "0 < propellant_mass"), ("propellant_mass", 7.77e5, "< m0"),
    ("propellant_mass", 8e5, "< m0"),
    # a subnormal propellant mass over a finite flow rounds to a burn time of 0 s (found by the
    # fuzz test of the case loader)
    ("propellant_mass", 5e-324, "propellant_mass >= mass_flow * 1e-06 s"),
    ("propellant_mass", 1e-3, "propellant_mass >= mass_flow * 1e-06 s"),
    ("area", 0.0, "0 < area"), ("area", -1.0, "0 < area"),
    ("cd", -0.1, "0 <= cd"), ("cd", float("nan"), "cd"),
    ("cl", float("inf"), "cl"), ("cl", None, "cl"),
    ("alpha_deg", 90.0, "-90 < alpha_deg < 90"), ("alpha_deg", -90.0, "-90 < alpha_deg < 90"),
    ("alpha_deg", 123.0, "-90 < alpha_deg < 90"),
    ("eps_deg", 95.0, "-90 < eps_deg < 90"), ("eps_deg", -90.0, "-90 < eps_deg < 90"),
]


@pytest.mark.parametrize("name,value,allowed", VEHICLE_BAD)
def test_vehicle_rejects(name, value, allowed):
    kw = dict(GOOD_VEHICLE)
    kw[name] = value
    with pytest.raises(InputError) as ei:
        gt.Vehicle(**kw)
    msg = str(ei.value)
    assert f"vehicle.{name}" in msg and allowed in msg and repr(value) in msg
    assert "\n" not in msg
    assert ei.value.field == f"vehicle.{name}"


ENV_BAD = [("g", -9.81, "0 <= g"), ("g", float("nan"), "g"), ("g", 5000.0, "g <= 1000"),
           ("rho0", -1.0, "0 <= rho0"), ("rho0", "thick", "rho0"),
           ("scale_height", 0.0, "0 < scale_height"), ("scale_height", -7000.0, "0 < scale_height")]


@pytest.mark.parametrize("name,value,allowed", ENV_BAD)
def test_environment_rejects(name, value, allowed):
    with pytest.raises(InputError) as ei:
        gt.Environment(**{name: value})
    msg = str(ei.value)
    assert f"environment.{name}" in msg and allowed in msg and repr(value) in msg


LAUNCH_BAD = [("t0", float("nan"), "t0"), ("x0", float("inf"), "x0"), ("z0", -1.0, "0 <= z0"),
              ("u0", "fast", "u0"), ("w0", float("nan"), "w0"),
              ("gamma_deg", 200.0, "-180 < gamma_deg <= 180"),
              ("gamma_deg", -180.0, "-180 < gamma_deg <= 180")]


@pytest.mark.parametrize("name,value,allowed", LAUNCH_BAD)
def test_launch_rejects(name, value, allowed):
    kw = {"u0": 10.0, "w0": 10.0}
    kw[name] = value
    with pytest.raises(InputError) as ei:
        gt.Launch(**kw)
    msg = str(ei.value)
    assert f"launch.{name}" in msg and allowed in msg


def test_launch_speed_rejects():
    with pytest.raises(InputError, match=r"launch.speed = -1.0 .*0 <= speed"):
        gt.Launch.from_speed(speed=-1.0, gamma_deg=45.0)
    with pytest.raises(InputError, match="launch.gamma_deg"):
        gt.Launch.from_speed(speed=10.0, gamma_deg=None)


def test_launch_gamma_must_match_components():
    with pytest.raises(InputError, match="contradicts"):
        gt.Launch(u0=10.0, w0=0.0, gamma_deg=30.0)
    la = gt.Launch(u0=0.0, w0=10.0)
    assert la.gamma_deg == 90.0 and la.speed == 10.0


def test_config_objects_are_frozen_and_keyword_only():
    v = gt.Vehicle(**GOOD_VEHICLE)
    with pytest.raises(AttributeError):
        v.m0 = 1.0  # type: ignore[misc]
    with pytest.raises(TypeError):
        gt.Vehicle(7.77e5, 1.555e7, 2.029e3, 2.841e5, 37.6)  # type: ignore[misc]


def test_case_rejects_wrong_types():
    with pytest.raises(InputError, match="vehicle"):
        gt.Case(vehicle={"m0": 1.0})  # type: ignore[arg-type]
