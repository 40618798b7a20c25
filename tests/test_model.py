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


# ------------------------------------------------------------------------------------------
# issue 13: Case.replace, argument types, bounds that keep every derived quantity finite

import itertools  # noqa: E402

import numpy as np  # noqa: E402


def test_replace_vehicle_of_a_single_vehicle_case():
    c = gt.preset("paper-regular")
    v = gt.Vehicle(**dict(GOOD_VEHICLE, cd=0.3))
    r = c.replace(vehicle=v)
    assert r.vehicle == v and r.stages == (gt.Stage(vehicle=v),) and r.single_stage
    assert r.launch == c.launch and r.environment == c.environment and r.name == c.name
    assert c.vehicle.cd == 0.15  # the original is untouched
    assert gt.simulate(r).status.code == "burnout"


def test_replace_vehicle_of_a_staged_case_keeps_the_stage_plan():
    v = gt.Vehicle(**GOOD_VEHICLE)
    st1 = gt.Stage(vehicle=v, jettison_mass=1.0e5, coast_time=2.0,
                   schedule=(gt.ScheduleEntry(t=10.0, thrust=1.4e7),))
    st2 = gt.Stage(vehicle=gt.Vehicle(m0=v.m1 - 1.0e5, thrust=3e6, mass_flow=1e3,
                                      propellant_mass=2e5, area=10.0))
    c = gt.Case(stages=(st1, st2), launch=gt.Launch.from_speed(speed=50.0, gamma_deg=80.0))
    r = c.replace(vehicle=gt.Vehicle(**dict(GOOD_VEHICLE, cd=0.3)))
    assert r.vehicle.cd == 0.3 and r.stages[0].schedule == st1.schedule
    assert r.stages[0].coast_time == 2.0 and r.stages[1] == st2
    # a first stage whose burn-out no longer feeds the second: the chain is checked
    with pytest.raises(InputError, match="stage.2.m0"):
        c.replace(vehicle=gt.Vehicle(**dict(GOOD_VEHICLE, propellant_mass=2.0e5)))
    # stages= replaces the whole list, the vehicle follows
    one = c.replace(stages=(gt.Stage(vehicle=v),))
    assert one.single_stage and one.vehicle == v


@pytest.mark.parametrize("kw,field", [
    ({"vehicle": {"m0": 1.0}}, "vehicle"), ({"colour": "red"}, "colour"),
    ({"stages": gt.Stage(vehicle=gt.Vehicle(**GOOD_VEHICLE))}, "stages"),
])
def test_replace_refuses_wrong_types(kw, field):
    with pytest.raises(InputError, match=field):
        gt.preset("paper-regular").replace(**kw)


@pytest.mark.parametrize("kw,field", [
    ({"stages": gt.Stage(vehicle=gt.Vehicle(**GOOD_VEHICLE))}, "stages"),
    ({"stages": 5}, "stages"), ({"stages": None}, "stages"),
    ({"stages": (gt.Vehicle(**GOOD_VEHICLE),)}, "stages[1]"),
    ({"vehicle": gt.Vehicle(**GOOD_VEHICLE), "stages": ("x",)}, "stages[1]"),
    ({"vehicle": 5, "stages": (gt.Stage(vehicle=gt.Vehicle(**GOOD_VEHICLE)),)}, "vehicle"),
])
def test_case_argument_types(kw, field):
    with pytest.raises(InputError) as ei:
        gt.Case(**kw)
    assert ei.value.field == field, str(ei.value)


@pytest.mark.parametrize("schedule", [5, None, gt.ScheduleEntry(t=1.0, thrust=1.0)])
def test_stage_schedule_must_be_a_sequence(schedule):
    with pytest.raises(InputError, match="stage.schedule"):
        gt.Stage(vehicle=gt.Vehicle(**GOOD_VEHICLE), schedule=schedule)


def test_denormal_velocity_components_are_refused():
    with pytest.raises(InputError, match="launch.speed = 5e-324.*underflow"):
        gt.Launch.from_speed(speed=5e-324, gamma_deg=80.0)
    with pytest.raises(InputError, match="launch.w0"):
        gt.Launch(u0=1.0, w0=-5e-324)
    # straight up, the component is the speed itself: a subnormal one is refused too
    with pytest.raises(InputError, match="launch.speed"):
        gt.Launch.from_speed(speed=5e-324, gamma_deg=90.0)


BOUNDS = {  # (smallest, largest) accepted value of every field that sets a derived quantity
    "m0": (1e-3, 1e12), "thrust": (1e-6, 1e12), "mass_flow": (1e-9, 1e9),
    "area": (5e-324, 1e6), "cd": (0.0, 1e3), "cl": (-1e3, 1e3),
    "g": (0.0, 1e3), "rho0": (0.0, 1e3), "scale_height": (1e-3, 1e9),
}


@pytest.mark.parametrize("name", sorted(BOUNDS))
def test_field_bounds_are_enforced_just_outside(name):
    lo, hi = BOUNDS[name]
    section = "environment" if name in ("g", "rho0", "scale_height") else "vehicle"
    for bad in (hi * 1.0000001, 1e308) + ((lo * 0.999999,) if lo > 1e-300 else ()):
        with pytest.raises(InputError, match=f"{section}.{name}"):
            if section == "vehicle":
                gt.Vehicle(**dict(GOOD_VEHICLE, **{name: bad}))
            else:
                gt.Environment(**{name: bad})


def test_derived_quantities_are_finite_at_every_corner_of_the_box():
    """Every combination of extreme accepted values gives finite derived parameters (Table 1,
    the packed kernel parameters, exhaust velocity, thrust/weight)."""
    from gravturn.dynamics import pack
    n = 0
    for m0, thrust, flow, area, cd, sh, g, rho0 in itertools.product(
            BOUNDS["m0"], BOUNDS["thrust"], BOUNDS["mass_flow"], BOUNDS["area"], BOUNDS["cd"],
            BOUNDS["scale_height"], (9.81, 1e3), BOUNDS["rho0"]):
        for prop in (0.5 * m0, flow * 1e-6 * 1.01, min(flow * 1e7 * 0.99, 0.999 * m0)):
            try:
                v = gt.Vehicle(m0=m0, thrust=thrust, mass_flow=flow, propellant_mass=prop,
                               area=area, cd=cd, cl=-1e3)
            except InputError:
                continue  # the burn time is out of range for this flow
            c = gt.Case(vehicle=v, environment=gt.Environment(g=g, rho0=rho0, scale_height=sh),
                        launch=gt.Launch.from_speed(speed=1e5, gamma_deg=45.0))
            values = list(c.table1().values()) + [v.exhaust_velocity, v.thrust / (v.m0 * g),
                                                  c.ideal_delta_v, c.t_final]
            values += list(pack(c))
            assert all(math.isfinite(x) for x in values), (m0, thrust, flow, area, sh, prop)
            assert c.a > 0 and c.b > 0 and c.t_star > 0 and c.v_star > 0
            n += 1
    assert n > 100


def test_launch_lift_off_values_are_bounded():
    for kw, field in [({"rail_length": 1e300, "gamma_deg": 80.0}, "rail_length"),
                      ({"rail_release_speed": 1e300, "gamma_deg": 80.0}, "rail_release_speed"),
                      ({"kick_time": 1e300, "kick_deg": 2.0}, "kick_time"),
                      ({"kick_speed": 1e300, "kick_deg": 2.0}, "kick_speed")]:
        with pytest.raises(InputError, match=f"launch.{field}"):
            gt.Launch(**kw)


def test_schedule_values_are_bounded():
    for kw, field in [({"t": 1e300, "thrust": 1.0}, "t"), ({"t": 1.0, "thrust": 1e300}, "thrust"),
                      ({"t": 1.0, "mass_flow": 1e-300}, "mass_flow"),
                      ({"t": 1.0, "mass_flow": 1e300}, "mass_flow")]:
        with pytest.raises(InputError, match=f"schedule.{field}"):
            gt.ScheduleEntry(**kw)


@pytest.mark.parametrize("value", [np.int64(3), np.float32(2.5), np.float64(1.0), 7])
def test_numpy_numbers_are_accepted_like_python_numbers(value):
    la = gt.Launch(t0=value, u0=np.int64(1), w0=np.float32(1.0))
    assert type(la.t0) is float and la.t0 == float(value) and type(la.u0) is float
    with pytest.raises(InputError, match="launch.t0"):
        gt.Launch(t0=np.bool_(False))
    with pytest.raises(InputError, match="launch.t0"):
        gt.Launch(t0=1 + 0j)
