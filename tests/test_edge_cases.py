"""Edge cases found by review: epochs, the ground at the start, resonant starts, odd inputs."""

import copy
import math

import numpy as np
import pytest

import gravturn as gt
from gravturn.cli import main

import truth
from test_closed_form import closed_form

METHODS = ["III", "I", "II", "numeric"]


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("t0", [-1.0e6, 12.5, 1.0e6])
def test_result_does_not_depend_on_the_epoch(method, t0):
    base = gt.simulate(gt.preset("paper-regular"), method).burnout.as_array()
    traj = gt.simulate(gt.preset("paper-regular", [f"launch.t0={t0}"]), method)
    assert traj.status is gt.Status.BURNOUT
    assert truth.rel_err(traj.burnout.as_array(), base) <= 1e-10
    assert traj.burnout.t - t0 == pytest.approx(140.01971414489896, abs=1e-9)


def test_epochs_beyond_the_precision_bound_are_refused():
    with pytest.raises(gt.InputError, match=r"launch\.t0 = 1700000000\.0 .*mission-elapsed"):
        gt.preset("paper-regular", ["launch.t0=1.7e9"])
    for item, field in (("launch.z0=2e6", "launch.z0"), ("launch.speed=2e5", "launch.speed")):
        with pytest.raises(gt.InputError, match=field.replace(".", r"\.")):
            gt.preset("paper-regular", [item])


@pytest.mark.parametrize("method", ["III", "I", "II"])
def test_a_climb_from_the_ground_is_not_an_impact(method):
    traj = gt.simulate(gt.preset("paper-regular"), method, t_end=1e-3)
    assert traj.status is gt.Status.CUTOFF and traj.end.z > 0.0


def test_near_rest_start_all_methods_agree_and_warn():
    case = gt.preset("paper-regular", ["launch.speed=1e-3"])
    ends = {m: gt.simulate(case, m) for m in METHODS}
    statuses = {m: t.status for m, t in ends.items()}
    assert len(set(statuses.values())) == 1, statuses
    ref = ends["numeric"]
    for m, t in ends.items():
        assert abs(t.end.t - ref.end.t) <= 1e-6 * max(ref.end.t, 1e-3), (m, t.end, ref.end)
        if t.status is gt.Status.GROUND_IMPACT:
            assert t.end.w < 0.0
    assert any("nearly rest" in w for w in ends["III"].warnings)


@pytest.mark.parametrize("method", METHODS)
def test_terminal_path_angle_event_same_for_every_method(method):
    ev = [gt.Event(kind="path_angle", value=-135.0, terminal=True)]
    traj = gt.simulate(gt.preset("paper-regular"), method, events=ev)
    # gamma never reaches -135 deg (its antipode 45 deg is crossed at ~44 s): no stop
    assert traj.status is gt.Status.BURNOUT
    ev = [gt.Event(kind="path_angle", value=45.0, terminal=True)]
    traj = gt.simulate(gt.preset("paper-regular"), method, events=ev)
    assert traj.status is gt.Status.EVENT and traj.end.gamma_deg == pytest.approx(45.0, abs=1e-8)


@pytest.mark.parametrize("method", ["III", "I", "II", "numeric"])
def test_vertical_start_from_rest_at_a_resonant_thrust_to_weight(method):
    """T/W = 2 makes lambda = 1 (resonant); the vertical start is still analytic (u = 0)."""
    d = truth.case_dict(cd=0.0, cl=0.0, alpha_deg=0.0, speed=0.0, thrust=2 * 7.77e5 * 9.81)
    d["launch"].pop("gamma_deg")
    case = gt.case_from_dict(d)
    traj = gt.simulate(case, method)
    assert traj.status is gt.Status.BURNOUT and traj.info["lambda"] == pytest.approx(1.0)
    dd = copy.deepcopy(d)
    dd["launch"]["speed"] = 0.0
    ts = np.linspace(0.5, traj.t_end, 9)
    z, w = closed_form(dd, ts)
    s = traj(ts)
    assert np.all(np.abs(s.w - w) <= 1e-9 * np.abs(w)) and np.all(np.abs(s.z - z) <= 1e-9 * z)
    assert np.all(s.u == 0.0)


def test_resonant_start_with_a_normal_thrust_component_is_refused():
    # choose alpha so that lambda is exactly 1 with sin(alpha) != 0: T/m0 cos(a) = 2 g sin(g*)
    m0, g, a = 7.77e5, 9.81, math.radians(2.0)
    # cos(g*) = T sin(a)/(m0 g) and T cos(a)/m0 = 2 g sin(g*): T = 2 m0 g / sqrt(cos^2 + 4 sin^2)
    T = 2 * m0 * g / math.sqrt(math.cos(a) ** 2 + 4 * math.sin(a) ** 2)
    case = gt.preset("paper", [f"vehicle.thrust={T!r}"])
    with pytest.raises(gt.LaunchError, match="resonant"):
        gt.simulate(case)


def test_numeric_failing_at_once_still_has_dense_output(tmp_path):
    traj = gt.simulate(gt.preset("paper-regular", ["launch.speed=1e-300"]), "numeric")
    assert not traj.status.reached_end
    s = traj(traj.t_start)
    assert all(math.isfinite(v) for v in s.as_array())
    assert main(["simulate", "--preset", "paper-regular", "--set", "launch.speed=1e-300",
                 "--method", "numeric", "--csv", str(tmp_path / "a.csv")]) == 3


@pytest.mark.parametrize("text,needle", [
    ("[[stage]]\nm0=1e3\nthrust=3e4\nmass_flow=10\npropellant_mass=500\narea=1\nschedule = 3\n",
     "schedule"),
    ("[vehicle]\nm0=1" + "0" * 400 + "\nthrust=3e4\nmass_flow=10\npropellant_mass=500\narea=1\n",
     "vehicle.m0"),
])
def test_odd_case_files_give_input_errors(text, needle):
    with pytest.raises(gt.InputError, match=needle):
        gt.loads_case(text + "[launch]\nspeed = 10.0\ngamma_deg = 80.0\n")


def test_plot_to_an_unwritable_path_is_bad_input(capsys):
    code = main(["simulate", "--preset", "paper-regular", "--plot", "/nonexistent/dir/a.png"])
    assert code == 2 and "--plot" in capsys.readouterr().err


def test_minus_zero_vertical_velocity_round_trips(capsys, tmp_path):
    text = gt.dumps_toml(gt.preset("paper-regular")).replace("speed = 50.0", "u0 = -50.0") \
        .replace("gamma_deg = 80.0", "w0 = -0.0")
    case = gt.loads_case(text)
    assert case.launch.gamma_deg == 180.0
    assert gt.loads_case(gt.dumps_toml(case)) == case
    p = tmp_path / "neg0.toml"
    p.write_text(text)
    assert main(["simulate", str(p), "--json"]) in (0, 3)


def test_a_rail_never_left_is_reported():
    case = gt.preset("paper", ["launch.gamma_deg=80", "launch.rail_length=1e6"])
    traj = gt.simulate(case)
    assert traj.phases[0].name == "launch rail"
    assert any("never left" in w for w in traj.warnings)


def test_small_api_checks():
    with pytest.raises(gt.InputError, match="apogee"):
        gt.Event(kind="apogee", direction="rising")
    with pytest.raises(gt.InputError, match="tol"):
        gt.simulate(gt.preset("paper-regular"), tol=1e-16)
    # --set removes a key with an empty value and addresses stages by number
    c = gt.preset("paper-regular", ["launch.speed=", "launch.gamma_deg=", "launch.u0=3",
                                    "launch.w0=4"])
    assert c.launch.speed == 5.0


def test_set_stage_keys(tmp_path):
    import test_stages
    p = tmp_path / "two.toml"
    p.write_text(gt.dumps_toml(gt.case_from_dict(copy.deepcopy(test_stages.TWO_STAGE))))
    c = gt.load_case(p, ["stage.2.thrust=9e5", "stage.1.coast_time=3"])
    assert c.stages[1].vehicle.thrust == 9e5 and c.stages[0].coast_time == 3.0
    with pytest.raises(gt.InputError, match="stage.N.key"):
        gt.load_case(p, ["stage.3.thrust=1"])


def test_backward_arc_segments_in_time_order():
    from gravturn.simulation import propagate_state
    case = gt.preset("paper-regular")
    b = gt.simulate(case).burnout
    back = propagate_state(case, "II", b.t, b.as_array(), 0.0, tol=1e-12, ground=False)
    ts = [s.t_start for s in back.segments]
    assert ts == sorted(ts)
    assert truth.rel_err(back.end.as_array(), [0.0, 0.0, case.launch.u0, case.launch.w0]) < 1e-8
