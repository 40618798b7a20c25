"""Every method against an independent tight integration of eq (1), and the reference vectors."""

import math

import numpy as np
import pytest

import gravturn as gt

import truth
from vehicles import IMPACT, REGULAR

SERIES = ("III", "I", "II")


@pytest.mark.parametrize("method", SERIES + ("numeric",))
@pytest.mark.parametrize("name", REGULAR)
def test_burnout_matches_independent_integration(name, method):
    d = REGULAR[name]
    t_ref, y_ref, impacted, _ = truth.integrate(d)
    assert not impacted
    traj = gt.simulate(gt.case_from_dict(d), method, tol=1e-12)
    assert traj.status is gt.Status.BURNOUT
    assert traj.burnout is not None
    assert traj.burnout.t == pytest.approx(t_ref, rel=1e-15)
    assert truth.rel_err(traj.burnout.as_array(), y_ref) <= 1e-10


@pytest.mark.parametrize("method", SERIES)
@pytest.mark.parametrize("ref", [truth.CASE_A, truth.CASE_B])
def test_burnout_matches_30_digit_reference(ref, method):
    kw = {k: v for k, v in ref.items() if k != "burnout"}
    traj = gt.simulate(gt.case_from_dict(truth.case_dict(**kw)), method, tol=1e-12)
    assert truth.rel_err(traj.burnout.as_array(), ref["burnout"]) <= 1e-11


@pytest.mark.parametrize("method", SERIES + ("numeric",))
@pytest.mark.parametrize("name", IMPACT)
def test_ground_impact_time_and_state(name, method):
    d = IMPACT[name]
    t_ref, y_ref, impacted, _ = truth.integrate(d)
    assert impacted
    traj = gt.simulate(gt.case_from_dict(d), method, tol=1e-12)
    assert traj.status is gt.Status.GROUND_IMPACT
    assert traj.burnout is None
    assert abs(traj.end.t - t_ref) <= 1e-10 * max(t_ref, 1.0)
    assert truth.rel_err(traj.end.as_array(), y_ref) <= 1e-10
    assert abs(traj.end.z) < 1e-6


@pytest.mark.parametrize("method", SERIES + ("numeric",))
def test_dense_output_matches_integration(method):
    d = REGULAR["lift_negative_alpha"]
    _, _, _, sol = truth.integrate(d)
    traj = gt.simulate(gt.case_from_dict(d), method, tol=1e-12)
    ts = np.linspace(0.0, traj.t_end, 57)
    s = traj(ts)
    want = sol(ts)
    for k in range(len(ts)):
        assert truth.rel_err([s.x[k], s.z[k], s.u[k], s.w[k]], want[:, k]) <= 1e-9
    one = traj(33.3)
    assert isinstance(one.x, float) and one.mass == pytest.approx(d["vehicle"]["m0"] - 33.3 * d["vehicle"]["mass_flow"])
    with pytest.raises(gt.InputError, match=r"t = 1000.0 .*span"):
        traj(1000.0)


def test_cutoff_time():
    d = REGULAR["table1_alpha2"]
    _, y_ref, _, _ = truth.integrate(d, t_end=77.0)
    for method in SERIES + ("numeric",):
        traj = gt.simulate(gt.case_from_dict(d), method, t_end=77.0)
        assert traj.status is gt.Status.CUTOFF and traj.end.t == 77.0
        assert truth.rel_err(traj.end.as_array(), y_ref) <= 1e-10


def test_segments_report():
    traj = gt.simulate(gt.preset("paper-regular"), "III", tol=1e-12)
    segs = traj.segments
    assert len(segs) == traj.n_steps > 5
    assert segs[0].t_start == 0.0 and segs[-1].t_end == pytest.approx(traj.t_end, rel=1e-15)
    for a, b in zip(segs, segs[1:]):
        assert a.t_end == pytest.approx(b.t_start, rel=1e-15)
    assert all(s.order == 15 for s in segs)
    # the first segment's radius estimate is the distance to the singularity at t = -4.93 s
    assert segs[0].radius_estimate == pytest.approx(truth.RADIUS_CASE_A, rel=1e-3)
    assert all(s.step < s.radius_estimate for s in segs)


@pytest.mark.parametrize("kw,field", [
    (dict(method="IV"), "method"), (dict(tol=0.0), "tol"), (dict(tol=1.0), "tol"),
    (dict(tol=float("nan")), "tol"), (dict(max_steps=0), "max_steps"),
    (dict(t_end=500.0), "t_end"), (dict(t_end=-1.0), "t_end"),
])
def test_simulate_argument_errors(kw, field):
    with pytest.raises(gt.InputError) as ei:
        gt.simulate(gt.preset("paper-regular"), **kw)
    assert ei.value.field == field


@pytest.mark.parametrize("kw,field", [
    (dict(tol=True), "tol"), (dict(max_steps=True), "max_steps"), (dict(method="iii"), "method"),
    (dict(tol="1e-12"), "tol"), (dict(throw=1), "throw"), (dict(events=None), "events"),
    # (a float equal to the run's int: found in the memo but for its type, refused by the checks)
    (dict(max_steps=100000.0), "max_steps"),
])
def test_repeated_call_still_checks_its_arguments(kw, field):
    """A repeated call of one case takes its prepared run without the checks; a call whose
    arguments differ in type (a bool, a string) or value is still checked and refused."""
    case = gt.preset("paper-regular")
    first = gt.simulate(case, "III", tol=1e-12, max_steps=100000)
    again = gt.simulate(case, "III", tol=1e-12, max_steps=100000)
    assert again.burnout == first.burnout and again.n_steps == first.n_steps
    with pytest.raises(gt.InputError) as ei:
        gt.simulate(case, **(dict(method="III", tol=1e-12) | kw))
    assert ei.value.field == field


def test_max_steps_status():
    traj = gt.simulate(gt.preset("paper-regular"), "III", max_steps=3)
    assert traj.status is gt.Status.MAX_STEPS and traj.n_steps == 3
    assert "stopped after 3 steps" in traj.message
    with pytest.raises(gt.IntegrationError, match="step budget"):
        gt.simulate(gt.preset("paper-regular"), "III", max_steps=3, throw=True)


@pytest.mark.parametrize("method", ["III", "I", "II", "numeric"])
def test_throw_raises_for_a_ground_impact_on_every_path(method):
    """A one-stage regular start at a low angle hits the ground (the lean path of simulate
    flies it): throw=True raises with the trajectory attached, as on the general path."""
    low = truth.case_dict(gamma_deg=12.0, speed=50.0)
    traj = gt.simulate(gt.case_from_dict(low), method)
    assert traj.status is gt.Status.GROUND_IMPACT
    with pytest.raises(gt.IntegrationError, match="ground") as ei:
        gt.simulate(gt.case_from_dict(low), method, throw=True)
    assert ei.value.trajectory.status is gt.Status.GROUND_IMPACT


def test_step_collapse_when_speed_vanishes():
    # thrust below weight, straight up: the rocket stops (v -> 0) before burn-out
    d = truth.case_dict(thrust=5.0e6, gamma_deg=90.0, speed=50.0, cl=0.0, cd=0.0)
    for method in SERIES:
        traj = gt.simulate(gt.case_from_dict(d), method)
        assert traj.status is gt.Status.SPEED_ZERO, traj.status
        assert traj.end.speed < 1.0 and all(math.isfinite(v) for v in traj.end.as_array())
        assert "speed" in traj.message


def test_to_dict_is_complete():
    d = gt.simulate(gt.preset("paper-regular")).to_dict()
    assert {"status", "method", "tol", "segments", "burnout"} <= set(d)
    assert set(d["burnout"]) >= {"t", "x", "z", "u", "w"}
    e = gt.simulate(gt.case_from_dict(IMPACT["low_thrust_30deg"])).to_dict()
    assert e["status"] == "ground_impact" and "end" in e and "burnout" not in e


def test_lean_trajectory_survives_copy_and_pickle():
    """The lean burn-out trajectory makes some fields on first use; a copied or pickled one
    (a Dask worker sends them back pickled) still makes them, equal to the original's."""
    import copy
    import pickle
    traj = gt.simulate(gt.preset("paper-regular"), "III", tol=1e-9)
    for other in (copy.deepcopy(traj), pickle.loads(pickle.dumps(traj)), copy.copy(traj)):
        assert other.message == traj.message and other.message.startswith("burn-out at t = ")
        assert other.error_estimate == traj.error_estimate
        assert other.info["stage_burnouts"][0] == traj.burnout
        assert other.phases[0].end == traj.end
        assert np.array_equal(other(np.linspace(0.0, 140.0, 5)).as_array(),
                              traj(np.linspace(0.0, 140.0, 5)).as_array())
