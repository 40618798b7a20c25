"""Linear schedules and pitch programs (gravturn.Stage interpolate = "linear"): the schedule's
semantics, the case-file keys, the refusals, and the series of method III on a varying arc.

The end-to-end accuracy against an independent integration is in
tests/test_linear_schedule_reference.py; here the pieces are checked against closed forms and
mpmath.
"""

from __future__ import annotations

import math
from pathlib import Path

import mpmath as mp
import numpy as np
import pytest

import gravturn as gt
from gravturn.cli import main
from gravturn.model import ScheduleEntry, Stage, Vehicle

VEH = dict(m0=1.0e5, thrust=1.6e6, mass_flow=500.0, propellant_mass=7.0e4, area=5.0, cd=0.3,
           cl=0.1, alpha_deg=1.0, eps_deg=0.0)
ENV = dict(g=9.81, rho0=1.225, scale_height=8.5e3)
LAUNCH = dict(speed=40.0, gamma_deg=87.0)


def _stage(entries, interpolate="linear", **veh):
    return Stage(vehicle=Vehicle(**dict(VEH, **veh)), interpolate=interpolate,
                 schedule=tuple(ScheduleEntry(**e) for e in entries))


def _case(stage):
    return gt.Case(environment=gt.Environment(**ENV), launch=gt.Launch.from_speed(**LAUNCH),
                   stages=(stage,))


# ----------------------------------------------------------------------------------------------
# semantics


def test_knots_are_interpolated_and_held_after_the_last():
    st = _stage([dict(t=20.0, thrust=1.2e6), dict(t=50.0, alpha_deg=-3.0)])
    ivs = st.intervals()
    assert [(a, b) for a, b, _ in ivs][:2] == [(0.0, 20.0), (20.0, 50.0)]
    p0, p1, p2 = (p for _, _, p in ivs)
    # thrust: knots (0, 1.6e6), (20, 1.2e6), then held
    assert p0["thrust"] == 1.6e6 and p0["thrust_rate"] == pytest.approx(-2.0e4, rel=1e-15)
    assert p1["thrust"] == pytest.approx(1.2e6, rel=1e-15) and p1["thrust_rate"] == 0.0
    # alpha: knots (0, 1), (50, -3): one ramp across the thrust entry at 20 s
    assert p0["alpha_deg_rate"] == pytest.approx(-0.08, rel=1e-14)
    assert p1["alpha_deg"] == pytest.approx(1.0 - 0.08 * 20.0, rel=1e-14)
    assert p1["alpha_deg_rate"] == pytest.approx(-0.08, rel=1e-14)
    assert p2["alpha_deg"] == -3.0 and p2["alpha_deg_rate"] == 0.0
    assert st.varies
    # the same entries as steps: the values jump, nothing varies
    step = _stage([dict(t=20.0, thrust=1.2e6), dict(t=50.0, alpha_deg=-3.0)], "step")
    assert not step.varies
    assert [p["thrust"] for _, _, p in step.intervals()] == [1.6e6, 1.2e6, 1.2e6]


def test_a_linear_flow_gives_a_quadratic_mass_and_the_exhaustion_root():
    # flow 500 -> 300 kg/s over 0..100 s, then held: burned(t) = 500 t - t^2 (t <= 100)
    st = _stage([dict(t=100.0, mass_flow=300.0)])
    for t in (0.0, 10.0, 55.5, 100.0):
        assert st.mass_at(t) == pytest.approx(1.0e5 - (500.0 * t - t * t), rel=1e-15)
    # 40,000 kg by 100 s; the other 30,000 kg at 300 kg/s: 100 s more
    assert st.exhaust_time == pytest.approx(200.0, rel=1e-14)
    assert st.mass_at(st.exhaust_time) == pytest.approx(3.0e4, rel=1e-14)


def test_exhaustion_before_the_last_entry_is_refused():
    # a ramp to 200 kg/s at 300 s: burned(t) = 500 t - t^2/2 reaches 7e4 kg at
    # t = 500 - sqrt(500^2 - 1.4e5) = 168.338 s (closed form), before the entry
    with pytest.raises(gt.InputError, match=r"stage.schedule.1.t .*0 < t < 168\.338 "):
        _stage([dict(t=300.0, mass_flow=200.0)])


def test_total_ideal_delta_v_is_the_integral_of_thrust_over_mass():
    st = _stage([dict(t=40.0, thrust=1.1e6, mass_flow=450.0), dict(t=90.0, thrust=1.3e6)])
    case = _case(st)
    mp.mp.dps = 30
    want = mp.mpf(0)
    for ta, tb, p in st.intervals():
        want += mp.quad(lambda s: (p["thrust"] + p["thrust_rate"] * s)
                        / (p["m_start"] - (p["mass_flow"] + p["mass_flow_rate"] * s / 2) * s),
                        [0, tb - ta])
    assert case.total_ideal_delta_v == pytest.approx(float(want), rel=1e-13)


def test_interpolate_is_validated():
    with pytest.raises(gt.InputError, match=r"stage.interpolate .*one of \"step\", \"linear\""):
        _stage([], "cubic")


# ----------------------------------------------------------------------------------------------
# pitch programs


def test_a_pitch_program_is_knots_of_its_angle():
    st = Stage(vehicle=Vehicle(**VEH), interpolate="linear", pitch_angle="eps_deg",
               pitch=((10.0, 2.0), (30.0, -1.0)),
               schedule=(ScheduleEntry(t=20.0, thrust=1.4e6),))
    ivs = st.intervals()
    assert [a for a, _, _ in ivs] == [0.0, 10.0, 20.0, 30.0]
    eps = [(p["eps_deg"], p["eps_deg_rate"]) for _, _, p in ivs]
    assert eps[0] == (0.0, pytest.approx(0.2, rel=1e-15))      # 0 -> 2 deg over 0..10 s
    assert eps[1][0] == pytest.approx(2.0, rel=1e-15) and eps[1][1] == pytest.approx(-0.15)
    assert eps[2][0] == pytest.approx(0.5, rel=1e-14)            # halfway from 2 to -1
    assert eps[3] == (-1.0, 0.0)                                 # held after the last row
    # the thrust ramps from 1.6 MN at ignition to 1.4 MN at 20 s, across the row at 10 s
    assert ivs[1][2]["thrust"] == pytest.approx(1.5e6, rel=1e-15)


@pytest.mark.parametrize("kw, field", [
    (dict(pitch=((10.0, 2.0), (5.0, 1.0))), "stage.pitch.2"),          # not increasing
    (dict(pitch=((0.0, 2.0),)), "stage.pitch.1"),                       # t > 0
    (dict(pitch=((10.0, 95.0),)), "stage.pitch.1"),                     # |angle| < 90
    (dict(pitch=((10.0,),)), "stage.pitch.1"),                          # two numbers a row
    (dict(pitch=((10.0, float("nan")),)), "stage.pitch.1"),
    (dict(pitch=((10.0, 1.0), (500.0, 2.0))), "stage.pitch.2"),         # after burn-out
    (dict(pitch="up"), "stage.pitch"),
    (dict(pitch=((10.0, 1.0),), pitch_angle="gamma_deg"), "stage.pitch_angle"),
    (dict(pitch=((10.0, 1.0),), schedule=(ScheduleEntry(t=5.0, alpha_deg=1.0),)),
     "stage.schedule.1.alpha_deg"),                                     # the angle twice
])
def test_pitch_program_errors_name_the_field(kw, field):
    with pytest.raises(gt.InputError) as err:
        Stage(vehicle=Vehicle(**VEH), **kw)
    assert err.value.field == field
    assert "\n" not in str(err.value)


CASE_TEXT = """
[environment]
g = 9.81
rho0 = 1.225
scale_height = 8.5e3
[launch]
speed = 40.0
gamma_deg = 87.0
[[stage]]
m0 = 1.0e5
thrust = 1.6e6
mass_flow = 500.0
propellant_mass = 7.0e4
area = 5.0
cd = 0.3
interpolate = "linear"
pitch = [[20.0, 2.0], [60.0, -1.0]]
[[stage.schedule]]
t = 20.0
thrust = 1.4e6
"""


def test_case_file_keys_and_round_trip():
    case = gt.loads_case(CASE_TEXT)
    st = case.stages[0]
    assert st.interpolate == "linear"
    assert [(e.t, e.thrust) for e in st.schedule] == [(20.0, 1.4e6)]
    assert st.pitch == ((20.0, 2.0), (60.0, -1.0)) and st.pitch_angle == "alpha_deg"
    again = gt.loads_case(gt.dumps_toml(case))
    assert again == case
    traj = gt.simulate(case)
    assert traj.status is gt.Status.BURNOUT


@pytest.mark.parametrize("edit, field", [
    ('interpolate = "linear"', None),
    ('interpolate = "smooth"', "stage.1.interpolate"),
    ('pitch = [[20.0, 2.0], [60.0]]', "stage.1.pitch.2"),
    ('pitch = "up"', "stage.1.pitch"),
    ('pitch_angle = "gamma"', "stage.1.pitch_angle"),
])
def test_case_file_errors_name_the_field(edit, field):
    key = edit.split(" =")[0]
    if key == "pitch_angle":  # a new key of the [[stage]] table, before its schedule
        text = CASE_TEXT.replace("[[stage.schedule]]", edit + "\n[[stage.schedule]]", 1)
    else:
        line = next(ln for ln in CASE_TEXT.splitlines() if ln.startswith(key + " ="))
        text = CASE_TEXT.replace(line, edit)
    if field is None:
        gt.loads_case(text)
        return
    with pytest.raises(gt.InputError) as err:
        gt.loads_case(text)
    assert err.value.field == field


def test_pitch_angle_without_a_pitch_table_is_refused():
    text = CASE_TEXT.replace('pitch = [[20.0, 2.0], [60.0, -1.0]]', 'pitch_angle = "eps_deg"')
    with pytest.raises(gt.InputError) as err:
        gt.loads_case(text)
    assert err.value.field == "stage.1.pitch_angle"


def test_set_overrides_the_interpolation(tmp_path, capsys):
    path = tmp_path / "c.toml"
    path.write_text(CASE_TEXT.replace('interpolate = "linear"\n', ""))
    step = gt.load_case(path)
    lin = gt.load_case(path, ['stage.1.interpolate="linear"'])
    assert step.stages[0].interpolate == "step" and lin.stages[0].interpolate == "linear"
    assert main(["simulate", str(path), "--set", 'stage.1.interpolate="linear"']) == 0
    assert "Burn-out" in capsys.readouterr().out
    # unquoted, a word is no TOML value: the message says how to quote it
    assert main(["simulate", str(path), "--set", "stage.1.interpolate=linear"]) == 2
    assert """--set 'stage.1.interpolate="linear"'""" in capsys.readouterr().err


# ----------------------------------------------------------------------------------------------
# refusals


@pytest.mark.parametrize("method", ["I", "II"])
def test_methods_i_and_ii_refuse_a_varying_schedule(method, capsys, tmp_path):
    case = gt.loads_case(CASE_TEXT)
    with pytest.raises(gt.InputError) as err:
        gt.simulate(case, method)
    assert err.value.field == "method" and "III" in str(err.value)
    with pytest.raises(gt.InputError):
        gt.propagate(case, 10.0, (0.0, 300.0, 5.0, 60.0), 30.0, method=method)
    path = tmp_path / "c.toml"
    path.write_text(CASE_TEXT)
    assert main(["simulate", str(path), "--method", method]) == 2
    err_text = capsys.readouterr().err
    assert "method" in err_text and len(err_text.strip().splitlines()) == 1
    # a linear schedule that changes nothing continuously is a step schedule: I and II fly it
    flat = _case(_stage([dict(t=20.0, thrust=1.6e6)]))
    assert not flat.stages[0].varies
    assert gt.simulate(flat, method).status is gt.Status.BURNOUT


def test_a_start_from_rest_needs_a_constant_first_interval():
    # the paper's from-rest vehicle with a thrust ramp: from ignition (refused, naming the
    # entry), and from an entry at 5 s on (flown: the rest series covers part of the constant
    # first interval, free flight the rest; III against the reference)
    base = gt.preset("paper")
    v = base.vehicle
    ramp = ScheduleEntry(t=60.0, thrust=0.9 * v.thrust)
    early = gt.Case(environment=base.environment, launch=base.launch,
                    stages=(Stage(vehicle=v, interpolate="linear", schedule=(ramp,)),))
    with pytest.raises(gt.InputError) as err:
        gt.simulate(early)
    assert err.value.field == "stage.1.schedule.1.thrust" and "from rest" in str(err.value)
    late = gt.Case(environment=base.environment, launch=base.launch, stages=(
        Stage(vehicle=v, interpolate="linear",
              schedule=(ScheduleEntry(t=5.0, thrust=v.thrust), ramp)),))
    traj = gt.simulate(late)
    ref = gt.simulate(late, "numeric", tol=1e-13)
    assert traj.status is gt.Status.BURNOUT and traj.phases[0].kind == "rest"
    assert np.allclose(traj.burnout.as_array(), ref.burnout.as_array(), rtol=1e-10, atol=1e-4)


def test_pitch_angle_needs_a_pitch_program():
    with pytest.raises(gt.InputError) as err:
        Stage(vehicle=Vehicle(**VEH), pitch_angle="eps_deg")
    assert err.value.field == "stage.pitch_angle"


def test_ideal_delta_v_of_a_stage_follows_its_schedule():
    # a thrust ramp at constant flow: stage 1's figure (the report's) is the integral of
    # T(t)/m(t) (mpmath), and for one stage it is the total
    st = _stage([dict(t=60.0, thrust=1.0e6)])
    case = _case(st)
    mp.mp.dps = 30
    ta, tb, p = st.intervals()[0]
    want = mp.quad(lambda t: (1.6e6 - 1.0e4 * t) / (1.0e5 - 500.0 * t), [0, 60])
    want += 1.0e6 / 500.0 * mp.log((1.0e5 - 500.0 * 60) / (1.0e5 - 7.0e4))
    assert case.ideal_delta_v == pytest.approx(float(want), rel=1e-13)
    assert case.total_ideal_delta_v == pytest.approx(float(want), rel=1e-13)


def test_the_two_point_problem_refuses_a_varying_schedule():
    case = gt.loads_case(CASE_TEXT)
    with pytest.raises(gt.InputError) as err:
        gt.solve(case, "v1=2500", "launch_angle=80:89")
    assert err.value.field == "stage.1.interpolate"


def test_compare_skips_methods_i_and_ii_with_a_note():
    case = gt.loads_case(CASE_TEXT)
    cmp = gt.compare(case, orders=(5,), repeat=1)
    assert [m.method for m in cmp.methods] == ["III", "numeric"]
    assert sum("method I skipped" in n or "method II skipped" in n for n in cmp.warnings) >= 2


def test_a_ramp_during_a_lift_off_phase_is_refused_and_after_it_flies():
    text = CASE_TEXT.replace("speed = 40.0\ngamma_deg = 87.0",
                             "kick_speed = 60.0\nkick_deg = 2.0")
    # the thrust ramps from ignition on (knots at 0 and 20 s): the vertical rise is flown
    # while it varies
    with pytest.raises(gt.InputError) as err:
        gt.simulate(gt.loads_case(text))
    # named: the knot the ramp runs to, the quantity, and how the rise ends
    assert err.value.field == "stage.1.schedule.1.thrust"
    assert "vertical rise (until kick_speed = 60 m/s)" in str(err.value)
    # hold the thrust until 12 s (the rise ends near 9 s; the pitch program's first knot is at
    # 20 s, so alpha ramps from ignition: move it to after the rise too): then the ramps fly
    held = text.replace("pitch = [[20.0, 2.0], [60.0, -1.0]]",
                        "pitch = [[12.0, 0.0], [20.0, 2.0], [60.0, -1.0]]")
    held = held.replace("[[stage.schedule]]\nt = 20.0",
                        "[[stage.schedule]]\nt = 12.0\nthrust = 1.6e6\n"
                        "[[stage.schedule]]\nt = 20.0")
    case = gt.loads_case(held)
    traj = gt.simulate(case)
    assert traj.status is gt.Status.BURNOUT
    assert traj.info["pitch_over_kick_time"] < 12.0
    ref = gt.simulate(case, "numeric", tol=1e-13)
    assert np.allclose(traj.burnout.as_array(), ref.burnout.as_array(), rtol=1e-10, atol=1e-4)


# ----------------------------------------------------------------------------------------------
# method III's series on a varying arc, against mpmath


@pytest.mark.slow  # ~11 s: mpmath's ODE solver at 50 digits; by default the varying arcs are
# flown against a DOP853 reference of their own (test_linear_schedule_reference.py)
def test_varying_arc_series_are_the_taylor_coefficients_of_the_solution():
    """The coefficients of method III on an arc where thrust, flow, alpha and eps all vary:
    against the Taylor coefficients of the exact solution through the same state, from
    mpmath's ODE solver (odefun at 50 digits) sampled at 21 points 0.01 s apart and fitted by
    the interpolating polynomial of degree 20 (its coefficients of order <= 8 are those of the
    Taylor series to far below 1e-11: the series' radius is seconds, the data good to 50
    digits)."""
    from gravturn.dynamics import Aerodynamics, ArcEngine, pack_arc
    from gravturn.series import continuation as cont

    env = gt.Environment(**ENV)
    T0, dT, c0, dc = 1.5e6, -4.0e3, 480.0, -1.2
    al0, dal, ep0, dep = 2.0, -0.15, 0.5, 0.07  # deg, deg/s
    m0, t_a, z_ref = 9.0e4, 3.0, 0.0
    area, cd, cl = 5.0, 0.3, 0.1
    prm = pack_arc(env, ArcEngine(thrust=T0, mass_flow=c0, alpha_deg=al0, eps_deg=ep0,
                                  thrust_rate=dT, mass_flow_rate=dc, alpha_deg_rate=dal,
                                  eps_deg_rate=dep),
                   Aerodynamics(area, cd, cl), m_start=m0, t_start=t_a, x_ref=0.0, z_ref=z_ref)
    s_k = 7.0  # expansion point, s after the arc start
    y = np.array([1.2e3, 4.5e3, 260.0, 610.0])
    order = 8
    C = np.zeros((4, order + 1))
    W = np.zeros((cont.NWORK, order + 1))
    cont.method_coefficients(cont.METHOD_III, s_k, y, order, prm, C, W, varying=True)

    mp.mp.dps = 50
    rad = mp.pi / 180

    def f(s, Y):  # s: time since the arc start
        x, z, u, w = Y
        T = T0 + dT * s
        m = m0 - (c0 + dc * s / 2) * s
        al = (al0 + dal * s) * rad
        ae = al + (ep0 + dep * s) * rad
        A = cd * mp.cos(al) + cl * mp.sin(al)
        B = cl * mp.cos(al) - cd * mp.sin(al)
        v = mp.sqrt(u * u + w * w)
        q = mp.mpf(env.rho0) / 2 * area * mp.exp(-(z - z_ref) / env.scale_height) * v
        return [u, w, (T * (mp.cos(ae) * u - mp.sin(ae) * w) / v - q * (A * u + B * w)) / m,
                (T * (mp.sin(ae) * u + mp.cos(ae) * w) / v - q * (A * w - B * u)) / m - env.g]

    sol = mp.odefun(f, s_k, [mp.mpf(float(v)) for v in y])
    h, N = mp.mpf("0.01"), 20
    V = mp.matrix([[(j * h) ** n for n in range(N + 1)] for j in range(N + 1)])
    samples = [sol(s_k + j * h) for j in range(N + 1)]
    for i in range(4):
        want = mp.lu_solve(V, mp.matrix([samples[j][i] for j in range(N + 1)]))
        for n in range(order + 1):
            scale = abs(float(want[n])) + 1e-14 * abs(float(want[0])) * 0.5 ** n
            assert abs(C[i, n] - float(want[n])) <= 1e-11 * scale, (i, n, C[i, n], want[n])


def test_the_html_report_names_the_linear_schedule_and_the_pitch_program():
    from gravturn.htmlreport import report_html
    case = gt.loads_case(CASE_TEXT)
    page = report_html(gt.simulate(case))
    assert "1 schedule entries" in page
    assert "a pitch program of alpha_deg (2 rows)" in page
    assert "interpolated linearly" in page


def test_a_free_attitude_that_a_schedule_gives_is_refused_up_front(capsys):
    # the example's pitch program gives eps: a free eps_deg would move only its knot at
    # ignition (and every such point would be refused as a ramp during the vertical rise)
    example = str(Path(__file__).resolve().parent.parent / "examples" / "throttle_and_pitch.toml")
    assert main(["envelope", example, "--free", "eps_deg=-1:1",
                 "--quantity", "z1"]) == 2
    err = capsys.readouterr().err
    assert "eps_deg is scheduled on stage 1" in err and len(err.strip().splitlines()) == 1
