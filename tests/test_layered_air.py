"""The standard atmosphere and thrust against ambient pressure (issue 17): the case keys and
their refusals, the equations written once (each formulation against the reference's
right-hand side), the flight split at the layer boundaries, and physical laws (a burn in
vacuum is the same with any exit area; a flight run backwards comes back to its start).

The burn-out states against an independent integration are in test_atmosphere_reference.py."""

from __future__ import annotations

import dataclasses
import math
import tomllib

import numpy as np
import pytest

import gravturn as gt
from gravturn.caseio import case_from_dict, case_to_dict, dumps_toml
from gravturn.dynamics import I_ATM, Aerodynamics, ArcEngine, pack_arc
from eq1_truth import rhs
from gravturn.layout import EV_COLUMNS
from gravturn.series.layer_switch import set_layer
from gravturn.engine.expr import evaluate
from gravturn.errors import InputError
from gravturn.model.atmosphere import US76_LAYERS, US76_TOP, layer_index, us76
from gravturn.series.formulations import AIR_CODES, FORMULATIONS, RAIL
from eq1_truth import make_rail_rhs
from gravturn.flight.launch import rail_prm

OMEGA = 7.2921159e-5


def _case(atmosphere="us76", exit_area=0.0, **env) -> gt.Case:
    base = gt.preset("paper-regular")
    e = dict(atmosphere=atmosphere, **env)
    if atmosphere == "exponential":
        e.update(rho0=base.environment.rho0, scale_height=base.environment.scale_height)
    return dataclasses.replace(base, environment=gt.Environment(**e),
                               vehicle=dataclasses.replace(base.vehicle, exit_area=exit_area),
                               stages=())


# --- the case keys ---------------------------------------------------------------------------

def test_keys_round_trip_through_a_case_file():
    d = case_to_dict(gt.preset("paper-regular"))
    d["environment"] = {"atmosphere": "us76", "earth": "round", "rotation_rate": OMEGA}
    d["vehicle"]["exit_area"] = 0.8
    case = case_from_dict(d)
    assert case.environment.us76 and case.vehicle.exit_area == 0.8
    assert case_from_dict(tomllib.loads(dumps_toml(case))) == case
    out = case_to_dict(case)
    assert "rho0" not in out["environment"] and "scale_height" not in out["environment"]
    d["environment"] = {"p0": 9.0e4}
    assert case_from_dict(tomllib.loads(dumps_toml(case_from_dict(d)))).environment.p0 == 9.0e4
    # the paper's case files are written as they always were
    assert case_to_dict(gt.preset("paper-regular"))["environment"] == {
        "g": 9.81, "rho0": 1.225, "scale_height": 2.6e4}
    assert "exit_area" not in case_to_dict(gt.preset("paper-regular"))["vehicle"]


@pytest.mark.parametrize("table,field,allowed", [
    ({"atmosphere": "us76", "rho0": 1.0}, "environment.rho0",
     'no rho0 with environment.atmosphere = "us76"'),
    ({"atmosphere": "us76", "scale_height": 8.0e3}, "environment.scale_height",
     'no scale_height with environment.atmosphere = "us76"'),
    ({"atmosphere": "us76", "p0": 1.0e5}, "environment.p0", "no p0 with"),
    ({"atmosphere": "isa"}, "environment.atmosphere", '"exponential" or "us76"'),
    ({"p0": -1.0}, "environment.p0", "0 <= p0 <= 1e+09 (Pa)"),
])
def test_environment_keys_refused(table, field, allowed):
    from test_round_earth import assert_environment_refused
    assert_environment_refused(table, field, allowed)


def test_exit_area_refused_out_of_range_and_where_the_thrust_would_be_negative():
    d = case_to_dict(gt.preset("paper-regular"))
    d["vehicle"]["exit_area"] = -1.0
    with pytest.raises(InputError, match=r"0 <= exit_area <= 1e\+06") as ei:
        case_from_dict(d)
    assert ei.value.field == "vehicle.exit_area"
    # thrust 1.555e7 N at 101325 Pa: the acting thrust is negative above 153.47 m^2
    limit = 1.555e7 / 101325.0
    d["vehicle"]["exit_area"] = limit * 1.001
    with pytest.raises(InputError, match="would be negative") as ei:
        case_from_dict(d)
    assert ei.value.field == "vehicle.exit_area" and f"{limit:.6g}" in str(ei.value)
    d["vehicle"]["exit_area"] = limit * 0.999
    case_from_dict(d)  # accepted: positive at launch


def test_methods_i_and_ii_the_start_from_rest_and_the_derivatives_refuse():
    for case in (_case(), _case("exponential", exit_area=0.5)):
        for m in ("I", "II"):
            with pytest.raises(InputError, match='"III" or "numeric"') as ei:
                gt.simulate(case, m)
            assert ei.value.field == "method"
        # (the numeric reference's first derivatives since: test_sensitivity_numeric_us76.py;
        # its second ones too since, test_sensitivity_numeric_second.py and
        # test_sensitivity_second_us76.py)
    # from rest (flown: tests/test_rest_round.py) a launch angle must be gamma*'s
    with pytest.raises(InputError, match="gamma\\*") as ei:
        gt.simulate(dataclasses.replace(_case(), launch=gt.Launch(gamma_deg=80.0)))
    assert ei.value.field == "launch.gamma_deg"
    from gravturn.paper import global_series
    with pytest.raises(InputError) as ei:
        global_series(_case())
    assert ei.value.field == "environment.atmosphere"


# --- the equations written once --------------------------------------------------------------

def _layered_prm(round_earth: bool, varying: bool, layer: int, exit_area: float,
                 us76: bool = True):
    env = dict(earth="round", rotation_rate=OMEGA) if round_earth else {}
    env = gt.Environment(**env, **(dict(atmosphere="us76") if us76 else
                                   dict(rho0=1.1, scale_height=8.0e3, p0=9.0e4)))
    rates = dict(thrust_rate=-3.0e3, mass_flow_rate=0.5, alpha_deg_rate=0.02,
                 eps_deg_rate=-0.01) if varying else {}
    prm = pack_arc(env, ArcEngine(1.1e7, 3.9e3, 2.0, 1.0, exit_area=exit_area, **rates),
                   Aerodynamics(90.0, 0.3, 0.1), m_start=9.0e5, t_start=4.0, x_ref=0.0,
                   z_ref=30.0)
    if us76:  # in the layer asked for
        set_layer(prm, np.zeros((0, EV_COLUMNS)), layer)
    return prm


#: (code, base, varying, round earth, air) of every kernel of the air beyond the paper's
_CODES = [(code,) + key for key, code in AIR_CODES.items()]


@pytest.mark.parametrize("layer", [0, 1, 2, 6, 7])
@pytest.mark.parametrize("code,base,varying,round_earth,air",
                         [c for c in _CODES if c[1] != RAIL],
                         ids=[str(c[0]) for c in _CODES if c[1] != RAIL])
def test_formulation_equals_the_reference_rhs(code, base, varying, round_earth, air, layer):
    """Each formulation of the air beyond the paper's (what the kernels are generated from)
    against the numeric reference's right-hand side, at states inside layers of the standard
    (or in the exponential atmosphere with an exit area)."""
    system = FORMULATIONS[code]()
    prm = _layered_prm(round_earth, varying, layer, 4.0 if air.loss else 0.0, air.us76)
    lay = US76_LAYERS[layer]
    z = min(max(lay.z_lo, -500.0), 1.0e5) + 0.4 * (min(lay.z_hi, 1.2e5) - max(lay.z_lo, -500.0))
    values = dict(zip(system.params, (float(prm[k]) for k in system.slots)))
    for t_rel, y in ((0.0, (1.0e3, z, 300.0, 700.0)), (7.5, (5.0e4, z, 1900.0, -40.0))):
        values.update(zip(system.state, y))
        out = np.empty(4)
        rhs(4.0 + t_rel, np.array(y), prm, out)
        got = [evaluate(e, values, t_rel) for e in system.rhs]
        np.testing.assert_allclose(got, out, rtol=1e-13, atol=1e-13 * np.abs(out).max())


@pytest.mark.parametrize("code,base,varying,round_earth,air",
                         [c for c in _CODES if c[1] == RAIL],
                         ids=[str(c[0]) for c in _CODES if c[1] == RAIL])
def test_rail_formulation_equals_the_reference_rail(code, base, varying, round_earth, air):
    system = FORMULATIONS[code]()
    prm = rail_prm(_layered_prm(round_earth, False, 0, 4.0 if air.loss else 0.0, air.us76),
                   85.0, 0.0, 0.0)
    values = dict(zip(system.params, (float(prm[k]) for k in system.slots)))
    f = make_rail_rhs(prm)
    cr, sr = math.cos(math.radians(85.0)), math.sin(math.radians(85.0))
    for t_rel, z, v in ((0.0, 3.0, 1.2), (2.0, 60.0, 35.0)):
        y = (z / sr * cr, z, v * cr, v * sr)  # on the rail, moving along it
        values.update(zip(system.state, y))
        want = f(4.0 + t_rel, np.array(y))
        got = [evaluate(e, values, t_rel) for e in system.rhs]
        np.testing.assert_allclose(got, want, rtol=1e-13, atol=1e-13 * np.abs(want).max())


def test_the_layer_form_is_the_standard_atmosphere():
    """The layers' form (what the kernels expand) gives the standard's density and pressure:
    continuous at every boundary, each layer's base state the previous layer's top, the
    hydrostatic law dp/dz = -rho g(z) within each layer (g = g0 (R0/(R0 + z))^2 below 86 km,
    by central differences), the ideal gas rho = p M0/(R* T)."""
    R0, g0 = 6356766.0, 9.80665
    for lo, hi in zip(US76_LAYERS, US76_LAYERS[1:]):
        zb = hi.z_lo
        np.testing.assert_allclose(lo.state(zb)[:2], hi.state(zb)[:2], rtol=1e-13)
    for lay in US76_LAYERS[:-1]:
        for z in np.linspace(max(lay.z_lo, 0.0), lay.z_hi, 5)[1:-1]:
            rho, p, T = lay.state(z)
            h = 1e-4 * max(z, 1.0)
            dp = (lay.state(z + h)[1] - lay.state(z - h)[1]) / (2 * h)
            g = g0 * (R0 / (R0 + z)) ** 2
            assert dp == pytest.approx(-rho * g, rel=1e-6)
            assert rho == pytest.approx(p * 0.0289644 / (8.31432 * T), rel=1e-13)
    assert layer_index(US76_TOP) == len(US76_LAYERS) - 1
    assert layer_index(US76_TOP, rising=False) == len(US76_LAYERS) - 2
    assert us76(0.0)[1] == 101325.0 and us76(0.0)[2] == 288.15


# --- the flight in layers --------------------------------------------------------------------

@pytest.mark.parametrize("method", ["III", "numeric"])
def test_the_flight_is_split_at_the_layer_boundaries(method):
    """Every layer boundary the flight crosses is the end of a series segment (method III
    switches the layer in its step loop: one piece) or of an arc (the reference: a piece per
    layer), and no other segment crosses one."""
    tr = gt.simulate(_case(), method, tol=1e-12)
    assert tr.status is gt.Status.BURNOUT
    if method == "III":
        assert len(tr.output.pieces) == 1
        edges = [seg.t_end for seg in tr.segments[:-1]]
    else:
        edges = [p.t_b for p in tr.output.pieces[:-1]]
    bounds = [lay.z_hi for lay in US76_LAYERS[:-1] if lay.z_hi < tr.end.z]
    z_edges = np.array([tr(t).z for t in edges])
    for b in bounds:
        assert np.min(np.abs(z_edges - b)) <= 1e-9 * b, b
    if method == "numeric":
        assert len(edges) == len(bounds)
    for seg in tr.segments:  # no segment has a boundary strictly inside it
        za, zb = tr(seg.t_start).z, tr(seg.t_end).z
        assert not any(min(za, zb) + 1e-6 < b < max(za, zb) - 1e-6 for b in bounds)


@pytest.mark.parametrize("method", ["III", "numeric"])
def test_a_backward_run_comes_back_to_the_launch(method):
    """Flown back from burn-out through every layer it crossed, the flight returns to its
    launch state (the equations are deterministic: the same trajectory backwards)."""
    case = _case(exit_area=3.0, earth="round", rotation_rate=OMEGA)
    fwd = gt.simulate(case, method, tol=1e-12)
    back = gt.propagate(case, fwd.end.t, fwd.end[1:5], case.launch.t0, method, tol=1e-12)
    la = case.launch
    s = back.end
    assert s.z == pytest.approx(la.z0, abs=1e-5)
    assert s.x == pytest.approx(la.x0, abs=1e-5)
    assert math.hypot(s.u - la.u0, s.w - la.w0) < 1e-7 * case.launch.speed


def test_in_vacuum_the_exit_area_changes_nothing():
    """With no air (rho0 = 0, p0 = 0) an exit area takes nothing from the thrust."""
    base = _case("exponential", rho0=0.0, p0=0.0)
    with_exit = _case("exponential", exit_area=2.5, rho0=0.0, p0=0.0)
    for m in ("III", "numeric"):
        a = gt.simulate(base, m, tol=1e-12).end
        b = gt.simulate(with_exit, m, tol=1e-12).end
        np.testing.assert_allclose(b[:5], a[:5], rtol=1e-12)


def test_back_pressure_costs_what_the_pressure_integral_says():
    """A vertical climb in vacuum-thin air (no drag, pressure only): the vertical speed the
    exit area costs is exactly int Ae p(z(t))/m(t) dt along the flight that has it (the
    thrust stays vertical, gravity is uniform)."""
    base = gt.Case(environment=gt.Environment(rho0=0.0, p0=1.0e5, scale_height=8.0e3),
                   vehicle=gt.Vehicle(m0=1.0e4, thrust=3.0e5, mass_flow=100.0,
                                      propellant_mass=5.0e3, area=1.0),
                   launch=gt.Launch.from_speed(speed=1.0, gamma_deg=90.0))
    ae = 1.0e-2  # 1 kN at launch: 0.3 % of the thrust
    lossy = dataclasses.replace(base, vehicle=dataclasses.replace(base.vehicle, exit_area=ae),
                                stages=())
    a = gt.simulate(base, "numeric", tol=1e-13)
    b = gt.simulate(lossy, "numeric", tol=1e-13)
    ts = np.linspace(0.0, a.end.t, 4001)
    z = np.array([b(t).z for t in ts])
    m = 1.0e4 - 100.0 * ts
    lost = np.trapezoid(ae * 1.0e5 * np.exp(-z / 8.0e3) / m, ts)
    assert a.end.w - b.end.w == pytest.approx(lost, rel=1e-5)
    assert b.end.w < a.end.w


def test_a_sweep_over_the_exit_area_is_each_points_simulate():
    case = _case(exit_area=1.0)
    res = gt.sweep(case, {"vehicle.exit_area": [0.0, 1.0, 4.0]}, tol=1e-11)
    for i, ae in enumerate((0.0, 1.0, 4.0)):
        c = dataclasses.replace(case, vehicle=dataclasses.replace(case.vehicle, exit_area=ae),
                                stages=())
        want = gt.simulate(c, tol=1e-11).end
        assert res.z[i] == pytest.approx(want.z, rel=1e-14)
        assert res.u[i] == pytest.approx(want.u, rel=1e-14)


def test_the_paper_cases_keep_the_paper_kernels():
    """A case of the paper's model packs no layered atmosphere (its kernels stay eq (1)'s)."""
    from gravturn.dynamics import pack
    assert pack(gt.preset("paper-regular"))[I_ATM] == 0.0
    assert pack(_case("exponential", exit_area=1.0))[I_ATM] == 1.0
    assert pack(_case())[I_ATM] == 2.0


@pytest.mark.parametrize("key", [(3, False, False, (False, True)), (3, True, True, (True, True)),
                                 (3, False, True, (True, False))])
def test_layered_kernels_against_mpmath(key):
    """The generated kernels of the air beyond the paper's (a logarithm and exponentials of
    the altitude's series), unrolled at order 12 and in the loop form at 40, against the
    recurrences at 50 digits: the series summed at half its radius agree to 1e-13 of its
    size."""
    from gravturn.engine.taylor import decompose
    from gravturn.series.formulations import Air
    from test_engine import assert_kernels_match_mpmath
    base, varying, round_earth, air = key[:3] + (Air(*key[3]),)
    code = AIR_CODES[(base, varying, round_earth, air)]
    prm = _layered_prm(round_earth, varying, 2, 4.0 if air.loss else 0.0, air.us76)
    t, y = 1.5, [2.0e4, 2.5e4, 900.0, 650.0]
    assert_kernels_match_mpmath(decompose(FORMULATIONS[code]()), t, y, prm)


def test_the_two_point_problem_in_the_standard_atmosphere_shoots():
    """No descending series flies the standard atmosphere: the default pairing is the
    shooting one, a matching one is refused; the root re-flown by the reference meets the
    target."""
    case = _case()
    with pytest.raises(InputError) as ei:
        gt.solve(case, "z1=60000", "launch_angle=75:89", pair="III+II")
    assert ei.value.field == "pair" and "standard atmosphere" in str(ei.value)
    res = gt.solve(case, "z1=60000", "launch_angle=75:89", tol=1e-11, points=21)
    assert res.status.code == "solved" and all(s.pairing == "III" for s in res.solutions)
    for sol in res.solutions:
        c = dataclasses.replace(case, launch=gt.Launch.from_speed(
            speed=case.launch.speed, gamma_deg=sol.free["launch_angle"]))
        assert gt.simulate(c, "numeric", tol=1e-13).burnout.z == pytest.approx(60000.0,
                                                                               abs=1e-3)


def test_the_max_mach_number_in_the_standard_atmosphere():
    """Max Mach number: the speed over the standard's speed of sound sqrt(1.4 R* T/M0)
    (temperature of an independent us76, tests/atmos_truth.py), the largest over the flight
    below 86 km; none in the exponential atmosphere."""
    from atmos_truth import us76 as truth_us76
    tr = gt.simulate(gt.preset("orbital"))
    a = tr.ascent
    mach = []
    for t in np.linspace(tr.t_start, tr.end.t, 2001):
        s = tr(t)
        if s.z <= 86000.0:
            mach.append(s.speed / math.sqrt(1.4 * 8.31432 * truth_us76(s.z)[2] / 0.0289644))
    assert max(mach) <= a.max_mach * (1 + 1e-12)
    assert a.max_mach == pytest.approx(max(mach), rel=1e-3)  # (the grid at the 86 km edge)
    s = tr(a.t_max_mach)
    assert a.max_mach == pytest.approx(
        s.speed / math.sqrt(1.4 * 8.31432 * truth_us76(s.z)[2] / 0.0289644), rel=1e-12)
    assert gt.simulate(gt.preset("paper-regular")).ascent.max_mach is None


def test_a_case_file_with_us76_refuses_the_exponential_keys_at_any_value():
    """In a case file (or --set) rho0, scale_height and p0 are refused with the standard
    atmosphere even at their default values: given, they would be dropped without a word."""
    for key, value in (("rho0", 1.225), ("scale_height", 2.6e4), ("p0", 101325.0)):
        d = case_to_dict(gt.preset("paper-regular"))
        d["environment"] = {"atmosphere": "us76", key: value}
        with pytest.raises(InputError, match="no .* with environment.atmosphere") as ei:
            case_from_dict(d)
        assert ei.value.field == f"environment.{key}"


@pytest.mark.parametrize("t_end", [None, 90.0], ids=["lean path", "general path"])
def test_a_negative_acting_thrust_in_flight_is_a_warning(t_end):
    """Launched at 6 km where the thrust acting is positive, the vehicle falls back to the
    ground, where the pressure (2.1 p0) times the exit area exceeds the thrust: the flight's
    warnings say so, with the numbers."""
    c = gt.Case(environment=gt.Environment(rho0=1.2, scale_height=8000.0, p0=1e5),
                vehicle=gt.Vehicle(m0=1e4, thrust=2e5, mass_flow=60.0, propellant_mass=6e3,
                                   area=1.0, exit_area=1.5),
                launch=gt.Launch.from_speed(z0=6000.0, speed=50.0, gamma_deg=-10.0))
    tr = gt.simulate(c, t_end=t_end)
    assert tr.status is gt.Status.GROUND_IMPACT
    want = 2e5 - 1.5 * 1e5 * math.exp(6000.0 / 8000.0)
    assert any("thrust acting" in w and "negative" in w and f"{want:.6g} N" in w
               for w in tr.warnings), tr.warnings
    assert not gt.simulate(_case(exit_area=1.0)).warnings


def test_the_html_report_gives_the_orbit_on_a_round_earth(tmp_path):
    from gravturn.cli import main
    out = tmp_path / "o.html"
    assert main(["report", "--preset", "orbital", "-o", str(out)]) == 0
    b = gt.simulate(gt.preset("orbital")).burnout
    page = out.read_text()
    assert "U.S. Standard Atmosphere 1976" in page and "apoapsis altitude" in page
    assert f"{b.apoapsis_alt:.3f} m" in page and f"{b.speed_inertial:.6f} m/s" in page


def test_a_sweep_on_a_round_earth_gives_the_orbit_of_each_point(tmp_path):
    """The orbit columns of a sweep over a round earth (speed_inertial, gamma_inertial_deg,
    apoapsis_alt, periapsis_alt, energy: arrays by the RoundState formulas) equal each
    point's simulate, and reach the statistics, the CSV and the Dataset; a flat sweep has
    none."""
    case = gt.preset("orbital")
    values = [4.4e6, 4.5e6, 4.6e6]
    res = gt.sweep(case, {"stage.1.thrust": values})
    for i, v in enumerate(values):
        s2 = dataclasses.replace(case.stages[0], vehicle=dataclasses.replace(
            case.stages[0].vehicle, thrust=v))
        b = gt.simulate(dataclasses.replace(case, stages=(s2,) + case.stages[1:],
                                            vehicle=None)).burnout
        for q in ("speed_inertial", "gamma_inertial_deg", "apoapsis_alt", "periapsis_alt",
                  "energy"):
            assert res.column(q)[i] == pytest.approx(getattr(b, q), rel=1e-12), q
    assert "apoapsis_alt" in res.summary()["stats"]
    csv = res.to_csv(tmp_path / "r.csv")
    assert "periapsis_alt [m]" in csv.splitlines()[0]
    flat = gt.sweep(gt.preset("paper-regular"), {"launch.gamma_deg": [79.0, 80.0]})
    assert flat.orbit == {} and "apoapsis" not in flat.to_csv()


def _coasting() -> gt.Case:
    base = gt.preset("paper-regular")
    st = dataclasses.replace(base.stages[0], coast_time=400.0)
    return dataclasses.replace(base, environment=gt.Environment(atmosphere="us76"), stages=(st,))


def test_a_start_within_rounding_of_a_boundary_rising_through_it_switches():
    """Launched 1e-11 m below the top of the lowest layer (an event's zero to rounding at the
    start), the flight still moves into the layer above: the same burn-out as the reference
    and as a start on the boundary."""
    zb = US76_LAYERS[0].z_hi
    ends = []
    for z0 in (zb - 1e-11, zb):
        c = dataclasses.replace(_case(), launch=gt.Launch.from_speed(z0=z0, speed=50.0,
                                                                     gamma_deg=80.0))
        for m in ("III", "numeric"):
            tr = gt.simulate(c, m, tol=1e-12)
            assert tr.status is gt.Status.BURNOUT
            ends.append(tr.end.z)
    np.testing.assert_allclose(ends, ends[0], rtol=1e-9)


def test_a_coast_from_a_boundary_falling_flies_the_layer_below():
    """Horizontal on a boundary and falling (w = 0): the layer below, as the reference."""
    case, zb = _coasting(), US76_LAYERS[0].z_hi
    t0 = case.t1 + 10.0
    got = [gt.propagate(case, t0, (0.0, zb, 300.0, 0.0), t0 + 30.0, m, tol=1e-12).end
           for m in ("III", "numeric")]
    assert got[0].z == pytest.approx(got[1].z, rel=1e-10)
    assert got[0].w == pytest.approx(got[1].w, rel=1e-10)


@pytest.mark.parametrize("tol", [1e-6, 1e-9, 1e-12])
def test_an_apogee_just_above_a_boundary_comes_back_into_the_layer_below(tol):
    """Apogees 0 to 0.3 m above a boundary (the step that crosses it up crosses it down
    again before its first sample): the descent flies the layer below, as the reference."""
    case, zb = _coasting(), US76_LAYERS[0].z_hi
    t0 = case.t1 + 10.0
    for w in np.linspace(31.31, 31.39, 9):
        a = gt.propagate(case, t0, (0.0, zb - 50.0, 100.0, w), t0 + 40.0, "III", tol=tol)
        b = gt.propagate(case, t0, (0.0, zb - 50.0, 100.0, w), t0 + 40.0, "numeric",
                         tol=1e-12)
        assert a.end.z == pytest.approx(b.end.z, abs=max(1e3 * tol, 1e-4)), w  # (missed: 6.5 m)
