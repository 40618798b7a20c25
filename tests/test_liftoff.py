"""Lift-off: the analytic start from rest at gamma*, launch rails, vertical rise and kick."""

import math

import numpy as np
import pytest

import gravturn as gt
from gravturn.cli import main

import truth

# shared/reference/vectors.json, "from_rest_self_consistent" (sympy re-derivation)
GAMMA_STAR_DEG = 85.91727854491666
LAMBDA = 0.9578615526024197
R2, S2, R3, S3 = 0.36365728401254743, 5.094824744353901, -0.013806212156259563, 0.009217859416648835
R3_EQ83, S3_EQ83 = 0.00031654252649569226, 0.008704266154566308

METHODS = ["III", "I", "II", "numeric"]


def _from_rest_series(order=8):
    from gravturn.dynamics import pack, with_gamma_star
    from gravturn.series import liftoff
    case = gt.preset("paper")
    prm = with_gamma_star(pack(case), math.radians(GAMMA_STAR_DEG))
    return case, liftoff.rest_series(prm, 0.0, 0.0, order)


def test_from_rest_coefficients_are_the_true_ones_not_83():
    _, C = _from_rest_series()
    assert C[0, 2] == pytest.approx(R2, rel=1e-12) and C[1, 2] == pytest.approx(S2, rel=1e-12)
    assert C[0, 3] == pytest.approx(R3, rel=1e-10) and C[1, 3] == pytest.approx(S3, rel=1e-10)
    assert abs(C[0, 3] - R3_EQ83) > 0.01 and abs(C[1, 3] - S3_EQ83) > 5e-4


def test_from_rest_series_satisfies_eq1():
    """The analytic start solves eq (1): accelerations of the polynomial equal the RHS."""
    case, C = _from_rest_series(order=24)
    d = truth.case_dict(alpha_deg=2.0, speed=50.0)  # the Table 1 vehicle; launch unused
    f = truth.rhs_matrix_form(d)
    P = np.polynomial.polynomial
    for t in (0.5, 2.0, 5.0):
        y = [P.polyval(t, C[i]) for i in range(4)]
        acc = [P.polyval(t, P.polyder(C[i])) for i in (2, 3)]
        rhs = f(t, np.array(y))
        assert acc == pytest.approx(rhs[2:], rel=1e-10, abs=1e-10)
        assert math.degrees(math.atan2(y[3], y[2])) == pytest.approx(GAMMA_STAR_DEG, abs=2.0)


@pytest.mark.parametrize("method", METHODS)
def test_seed_from_rest_flies_to_burnout_and_matches_integration(method):
    case = gt.preset("paper")
    traj = gt.simulate(case, method, tol=1e-12)
    assert traj.status is gt.Status.BURNOUT
    assert traj.info["gamma_star_deg"] == pytest.approx(GAMMA_STAR_DEG, rel=1e-12)
    assert traj.info["lambda"] == pytest.approx(LAMBDA, rel=1e-12)
    assert traj.info["rest_radius_s"] > 30.0
    ts = np.linspace(0.0, traj.t_end, 200)
    assert np.all(traj(ts).z[1:] > 0.0)
    # independent integration started from the analytic series at the end of its segment
    rest = traj.phases[0]
    assert rest.kind == "rest" and rest.end.t > 1.0
    d = truth.case_dict(alpha_deg=2.0)
    sol = truth.solve(truth.rhs_matrix_form(d), rest.end.t,
                      [rest.end.x, rest.end.z, rest.end.u, rest.end.w], case.t1)
    assert truth.rel_err(traj.burnout.as_array(), sol.y[:, -1]) <= 1e-9


def test_paper_launch_at_45_deg_is_refused(capsys):
    case = gt.preset("paper", ["launch.gamma_deg=45"])
    with pytest.raises(gt.LaunchError) as ei:
        gt.simulate(case)
    msg = str(ei.value)
    assert "gamma*" in msg and "85.917" in msg and "rail" in msg and "kick" in msg
    code = main(["simulate", "--preset", "paper", "--set", "launch.gamma_deg=45", "--json"])
    out, err = capsys.readouterr()
    assert code == 2 and out == "" and "launch.gamma_deg = 45.0" in err


def test_gamma_star_given_is_accepted():
    t1 = gt.simulate(gt.preset("paper", [f"launch.gamma_deg={GAMMA_STAR_DEG}"]))
    t2 = gt.simulate(gt.preset("paper"))
    assert t1.burnout.as_array().tolist() == t2.burnout.as_array().tolist()


def test_no_consistent_direction_is_refused():
    # |T sin(alpha+eps)| > m0 g: the thrust's normal component exceeds the weight
    case = gt.preset("paper", ["vehicle.eps_deg=40"])
    with pytest.raises(gt.LaunchError, match="no launch direction from rest"):
        gt.simulate(case)


def _rail_truth(d, gamma_deg, release_speed=None, length=None):
    env, veh, la = d["environment"], d["vehicle"], d["launch"]
    t0 = la["t0"]
    f_rail = truth.arc_rhs(env, veh, t0, veh["m0"], la["z0"], rail_gamma_deg=gamma_deg)
    e = np.array([math.cos(math.radians(gamma_deg)), math.sin(math.radians(gamma_deg))])
    v0 = la.get("speed", 0.0)
    y0 = [la["x0"], la["z0"], v0 * e[0], v0 * e[1]]
    if release_speed is not None:
        def rel(t, y):
            return math.hypot(y[2], y[3]) - release_speed
    else:
        def rel(t, y):
            return (y[0] - la["x0"]) * e[0] + (y[1] - la["z0"]) * e[1] - length
    rel.terminal = True
    rel.direction = 1
    s1 = truth.solve(f_rail, t0, y0, t0 + truth.burn_time(d), events=[rel])
    t_rel, y_rel = s1.t_events[0][0], s1.y_events[0][0]
    f = truth.arc_rhs(env, veh, t0, veh["m0"], la["z0"])

    def ground(t, y):
        return y[1]
    ground.terminal = True
    ground.direction = -1
    s2 = truth.solve(f, t_rel, y_rel, t0 + truth.burn_time(d), events=[ground])
    return t_rel, y_rel, s2.t[-1], s2.y[:, -1], s2.status == 1


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("gamma_deg,release,length", [
    (80.0, 30.0, None), (60.0, None, 80.0), (95.0, 25.0, None), (120.0, None, 40.0),
])
def test_rail_launch_matches_constrained_then_free_integration(method, gamma_deg, release, length):
    d = truth.case_dict(alpha_deg=2.0, speed=0.0, gamma_deg=gamma_deg)
    if release is not None:
        d["launch"]["rail_release_speed"] = release
    else:
        d["launch"]["rail_length"] = length
    case = gt.case_from_dict(d)
    traj = gt.simulate(case, method, tol=1e-12)
    t_rel, y_rel, t_end, y_end, impacted = _rail_truth(d, gamma_deg, release, length)
    assert traj.phases[0].name == "launch rail"
    assert traj.phases[0].end.t == pytest.approx(t_rel, rel=1e-10)
    assert truth.rel_err(traj.phases[0].end.as_array(), y_rel) <= 1e-9
    assert traj.status is (gt.Status.GROUND_IMPACT if impacted else gt.Status.BURNOUT)
    assert traj.end.t == pytest.approx(t_end, rel=1e-10)
    assert truth.rel_err(traj.end.as_array(), y_end) <= 1e-9
    names = [e.name for e in traj.events]
    assert "rail release" in names


def test_rail_on_which_the_vehicle_cannot_accelerate_is_refused():
    # T/m0 = 20 m/s^2 along the rail vs g sin(gamma0) = 9.81: fine; make the thrust too weak
    case = gt.preset("paper", ["launch.gamma_deg=80", "launch.rail_release_speed=30",
                               "vehicle.thrust=7.0e6"])
    with pytest.raises(gt.LaunchError, match="cannot accelerate on the rail"):
        gt.simulate(case)


@pytest.mark.parametrize("kw,field", [
    ({"rail_length": 10.0}, "launch.gamma_deg"),
    ({"rail_length": 10.0, "rail_release_speed": 3.0, "gamma_deg": 80.0}, "rail_length/rail_release_speed"),
    ({"rail_length": 10.0, "gamma_deg": 80.0, "kick_deg": 3.0, "kick_time": 5.0}, "rail_*/kick_*"),
    ({"kick_deg": 3.0}, "kick_time/kick_speed"),
    ({"kick_time": 3.0}, "kick_deg"),
    ({"kick_time": 3.0, "kick_deg": 95.0}, "launch.kick_deg"),
    ({"rail_length": -1.0, "gamma_deg": 80.0}, "launch.rail_length"),
    ({"rail_length": 10.0, "gamma_deg": 180.0}, "launch.gamma_deg"),
])
def test_lift_off_key_errors(kw, field):
    d = truth.case_dict(speed=0.0)
    d["launch"].pop("gamma_deg")
    d["launch"].update(kw)
    with pytest.raises(gt.InputError) as ei:
        gt.case_from_dict(d)
    assert field in str(ei.value)


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("kick", [{"kick_time": 8.0}, {"kick_speed": 60.0}])
def test_vertical_rise_and_kick(method, kick):
    d = truth.case_dict(alpha_deg=0.0, cl=0.0, speed=0.0)
    d["launch"].pop("gamma_deg")
    d["launch"].update(kick, kick_deg=4.0)
    case = gt.case_from_dict(d)
    traj = gt.simulate(case, method, tol=1e-12)
    env, veh = d["environment"], d["vehicle"]
    f_up = truth.arc_rhs(env, veh, 0.0, veh["m0"], 0.0, rail_gamma_deg=90.0)
    if "kick_time" in kick:
        s1 = truth.solve(f_up, 0.0, [0, 0, 0, 0], kick["kick_time"])
        t_k, y_k = s1.t[-1], s1.y[:, -1]
    else:
        def hit(t, y):
            return y[3] - kick["kick_speed"]
        hit.terminal = True
        hit.direction = 1
        s1 = truth.solve(f_up, 0.0, [0, 0, 0, 0], 100.0, events=[hit])
        t_k, y_k = s1.t_events[0][0], s1.y_events[0][0]
    sp = math.hypot(y_k[2], y_k[3])
    y_k = [y_k[0], y_k[1], sp * math.sin(math.radians(4.0)), sp * math.cos(math.radians(4.0))]
    s2 = truth.solve(truth.arc_rhs(env, veh, 0.0, veh["m0"], 0.0), t_k, y_k, truth.burn_time(d))
    assert traj.phases[0].name == "vertical rise"
    assert traj.phases[0].end.t == pytest.approx(t_k, rel=1e-10)
    assert traj.status is gt.Status.BURNOUT
    assert truth.rel_err(traj.burnout.as_array(), s2.y[:, -1]) <= 1e-9
    k = [e for e in traj.events if e.name == "pitch-over kick"][0]
    assert k.t == pytest.approx(t_k, rel=1e-10)
