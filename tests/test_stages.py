"""Stages, coasts, piecewise-constant schedules and events, against independent integration."""

import copy
import math

import numpy as np
import pytest

import gravturn as gt

import truth
from vehicles import SOUNDING

METHODS = ["III", "I", "II", "numeric"]

ENV = dict(g=9.81, rho0=1.225, scale_height=8000.0)
STAGE1 = dict(m0=3.0e5, thrust=4.5e6, mass_flow=1500.0, propellant_mass=2.1e5, area=10.0,
              cd=0.3, cl=0.05, alpha_deg=1.0, eps_deg=0.0)
STAGE2 = dict(thrust=8.0e5, mass_flow=250.0, propellant_mass=4.5e4, area=6.0, cd=0.25, cl=0.0,
              alpha_deg=-2.0, eps_deg=1.0)
TWO_STAGE = {
    "name": "two-stage",
    "environment": ENV,
    "launch": {"t0": 0.0, "x0": 0.0, "z0": 0.0, "speed": 40.0, "gamma_deg": 88.0},
    "stage": [dict(STAGE1, jettison_mass=2.0e4, coast_time=6.0), dict(STAGE2)],
}


def _fly_truth(d):
    """Stage by stage, arc by arc, with the test's own RHS (tests/truth.py)."""
    env = d["environment"]
    t, y = 0.0, None
    la = d["launch"]
    g = math.radians(la["gamma_deg"])
    y = np.array([la["x0"], la["z0"], la["speed"] * math.cos(g), la["speed"] * math.sin(g)])
    m = d["stage"][0]["m0"]
    out = []
    for st in d["stage"]:
        veh = dict(st)
        veh.setdefault("m0", m)
        sched = st.get("schedule", [])
        times = [0.0] + [e["t"] for e in sched]
        params = [dict(thrust=veh["thrust"], mass_flow=veh["mass_flow"], alpha_deg=veh["alpha_deg"],
                       eps_deg=veh["eps_deg"])]
        for e in sched:
            p = dict(params[-1])
            p.update({k: v for k, v in e.items() if k != "t"})
            params.append(p)
        left, t_ign, m_arc = veh["propellant_mass"], t, veh["m0"]
        for k, p in enumerate(params):
            t_a = t_ign + times[k]
            t_b = t_ign + times[k + 1] if k + 1 < len(times) else t_a + left / p["mass_flow"]
            left -= p["mass_flow"] * (t_b - t_a)
            f = truth.arc_rhs(env, veh, t_a, m_arc, la["z0"], thrust=p["thrust"],
                              flow=p["mass_flow"], alpha_deg=p["alpha_deg"], eps_deg=p["eps_deg"])
            y = truth.solve(f, t_a, y, t_b).y[:, -1]
            m_arc -= p["mass_flow"] * (t_b - t_a)
            t = t_b
        out.append((t, y.copy()))
        m = veh["m0"] - veh["propellant_mass"] - st.get("jettison_mass", 0.0)
        if st.get("coast_time", 0.0):
            f = truth.arc_rhs(env, veh, t, m, la["z0"], thrust=0.0, flow=0.0)
            y = truth.solve(f, t, y, t + st["coast_time"]).y[:, -1]
            t += st["coast_time"]
    return out, t, y


@pytest.mark.parametrize("method", METHODS)
def test_two_stage_matches_integration_stage_by_stage(method):
    case = gt.case_from_dict(copy.deepcopy(TWO_STAGE))
    assert case.stages[1].vehicle.m0 == pytest.approx(3.0e5 - 2.1e5 - 2.0e4)
    traj = gt.simulate(case, method, tol=1e-12)
    assert traj.status is gt.Status.BURNOUT
    burnouts, t_fin, y_fin = _fly_truth(copy.deepcopy(TWO_STAGE))
    got = traj.info["stage_burnouts"]
    assert len(got) == 2
    for (t_b, y_b), st in zip(burnouts, got):
        assert st.t == pytest.approx(t_b, rel=1e-13)
        assert truth.rel_err(st.as_array(), y_b) <= 1e-9
    assert [p.name for p in traj.phases] == ["stage 1 burn", "coast 1", "stage 2 burn"]
    assert traj.phases[1].start.mass == pytest.approx(3.0e5 - 2.1e5 - 2.0e4)
    assert traj.phases[2].end.mass == pytest.approx(7.0e4 - 4.5e4)
    # dense output is continuous across the staging and the coast
    for p in traj.phases:
        assert traj(p.start.t).as_array() == pytest.approx(p.start.as_array(), rel=1e-12, abs=1e-9)


def test_stage_mass_consistency_is_checked():
    d = copy.deepcopy(TWO_STAGE)
    d["stage"][1]["m0"] = 9.0e4
    with pytest.raises(gt.InputError, match=r"stage\.2\.m0"):
        gt.case_from_dict(d)
    d = copy.deepcopy(TWO_STAGE)
    d["stage"][0]["jettison_mass"] = 1.0e6
    with pytest.raises(gt.InputError, match="jettison_mass"):
        gt.case_from_dict(d)
    d = copy.deepcopy(TWO_STAGE)
    d["vehicle"] = dict(STAGE1)
    with pytest.raises(gt.InputError, match="vehicle/stage"):
        gt.case_from_dict(d)


SCHEDULED = {
    "environment": ENV,
    "launch": {"t0": 0.0, "x0": 0.0, "z0": 0.0, "speed": 40.0, "gamma_deg": 88.0},
    "stage": [dict(STAGE1, schedule=[{"t": 40.0, "thrust": 3.6e6, "mass_flow": 1200.0},
                                     {"t": 90.0, "alpha_deg": -1.0, "eps_deg": 0.5}])],
}


@pytest.mark.parametrize("method", METHODS)
def test_schedule_changes_land_on_segment_edges(method):
    case = gt.case_from_dict(copy.deepcopy(SCHEDULED))
    traj = gt.simulate(case, method, tol=1e-12)
    assert traj.status is gt.Status.BURNOUT
    (t_b, y_b), = _fly_truth(copy.deepcopy(SCHEDULED))[0]
    assert traj.burnout.t == pytest.approx(t_b, rel=1e-13)
    assert truth.rel_err(traj.burnout.as_array(), y_b) <= 1e-9
    edges = {s.t_start for s in traj.segments} | {s.t_end for s in traj.segments}
    assert 40.0 in edges and 90.0 in edges
    for s in traj.segments:
        assert not (s.t_start < 40.0 < s.t_end) and not (s.t_start < 90.0 < s.t_end)
    # exhaustion with the throttled flow: 40 s at 1500 kg/s then 1200 kg/s
    assert traj.burnout.t == pytest.approx(40.0 + (2.1e5 - 40.0 * 1500.0) / 1200.0, rel=1e-14)


def test_schedule_errors():
    d = copy.deepcopy(SCHEDULED)
    d["stage"][0]["schedule"].append({"t": 500.0, "thrust": 1.0})
    with pytest.raises(gt.InputError, match="before the propellant is exhausted"):
        gt.case_from_dict(d)
    d = copy.deepcopy(SCHEDULED)
    d["stage"][0]["schedule"][1]["t"] = 20.0
    with pytest.raises(gt.InputError, match="increasing"):
        gt.case_from_dict(d)
    d = copy.deepcopy(SCHEDULED)
    d["stage"][0]["schedule"][0]["throttle"] = 0.5
    with pytest.raises(gt.InputError, match=r"stage\.1\.schedule\.1\.throttle"):
        gt.case_from_dict(d)


def test_toml_round_trip_with_stages():
    for d in (TWO_STAGE, SCHEDULED):
        case = gt.case_from_dict(copy.deepcopy(d))
        assert gt.loads_case(gt.dumps_toml(case)) == case


LOOP = copy.deepcopy(SOUNDING)
LOOP["vehicle"].update(cl=1.2, alpha_deg=10.0)
LOOP["launch"].update(speed=60.0, gamma_deg=60.0)


@pytest.mark.parametrize("method", METHODS)
def test_events_loop_apogee_altitude(method):
    evs = [gt.Event(kind="path_angle", value=90.0), gt.Event(kind="path_angle", value=180.0),
           gt.Event(kind="apogee"), gt.Event(kind="altitude", value=5000.0)]
    traj = gt.simulate(gt.case_from_dict(copy.deepcopy(LOOP)), method, tol=1e-12, events=evs)
    f = truth.rhs_matrix_form(LOOP)
    fns = []
    for kind, lv in (("g", 90.0), ("g", 180.0), ("w", 0.0), ("z", 5000.0)):
        if kind == "g":
            c, s = math.cos(math.radians(lv)), math.sin(math.radians(lv))
            fn = (lambda c, s: lambda t, y: y[3] * c - y[2] * s)(c, s)
        elif kind == "w":
            fn = lambda t, y: y[3]  # noqa: E731
        else:
            fn = lambda t, y: y[1] - 5000.0  # noqa: E731
        fns.append(fn)
    fns[2].direction = -1
    sol = truth.solve(f, 0.0, truth.initial_state(LOOP)[1], truth.burn_time(LOOP), events=fns)
    want = []
    for name, times in zip(["path_angle=90", "path_angle=180", "apogee", "altitude=5000"], sol.t_events):
        for te in times:
            y = sol.sol(te)
            if name.startswith("path_angle"):
                lv = math.radians(float(name.split("=")[1]))
                if y[2] * math.cos(lv) + y[3] * math.sin(lv) <= 0:
                    continue
            want.append((name, te))
    got = [(e.name, e.t) for e in traj.events]
    assert sorted(n for n, _ in got) == sorted(n for n, _ in want)
    for name, te in want:
        match = [t for n, t in got if n == name and abs(t - te) < 1e-6]
        assert match and abs(match[0] - te) <= 1e-9 * max(te, 1.0), (name, te, got)
    # altitude 5000 crossed twice (up, then down in the loop)
    assert sum(1 for n, _ in got if n == "altitude=5000") == 2


@pytest.mark.parametrize("method", METHODS)
def test_terminal_event_ends_flight(method):
    traj = gt.simulate(gt.case_from_dict(copy.deepcopy(LOOP)), method,
                       events=[gt.Event(kind="altitude", value=8000.0, direction="rising",
                                        terminal=True)])
    assert traj.status is gt.Status.EVENT
    assert traj.end.z == pytest.approx(8000.0, abs=1e-6)
    assert "altitude=8000" in traj.message


def test_total_ideal_delta_v_sums_every_stage():
    """The rocket equation over both stages of examples/two_stage.toml: 3000 ln(120/30) +
    3125 ln(22/6) = 8219 m/s; ideal_delta_v is stage 1's alone (4158.88 m/s)."""
    import math
    from pathlib import Path
    case = gt.load_case(Path(__file__).resolve().parent.parent / "examples" / "two_stage.toml")
    truth = 3000.0 * math.log(120e3 / 30e3) + 3125.0 * math.log(22e3 / 6e3)
    assert case.total_ideal_delta_v == pytest.approx(truth, rel=1e-14)
    assert case.ideal_delta_v == pytest.approx(3000.0 * math.log(4.0), rel=1e-14)
    from gravturn.report import simulate_report
    assert f"all stages {truth:.3f} m/s" in simulate_report(gt.simulate(case, tol=1e-9))
