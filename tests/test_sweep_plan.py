"""Sweeps and Monte Carlo of cases of several stages (jettisons, coasts with their own
aerodynamics, a lift-off phase or a regular start) over stage and environment keys: the
points are checked on arrays (gravturn.sweeps.plan_checks) and fly as one chain of arcs
(gravturn.sweeps.plan_family), and each still equals its own gt.simulate to the bit, with
simulate's status, message and warnings; the points the array checks accept are exactly those
the case accepts."""

import math

import numpy as np
import pytest
from hypothesis import example, given, settings, strategies as st

import gravturn as gt
from gravturn.caseio import case_from_dict, case_to_dict
from gravturn.errors import InputError
from gravturn.model.checks import FLOORS
from gravturn.model.stage import STAGE_RANGES
from gravturn.model.vehicle import VEHICLE_RANGES
from gravturn.sweeps import plan_checks
from gravturn.sweeps.points import point_dict
from sweep_truth import count_cases, equals_simulate, spy_paths

TWO = gt.load_case("examples/two_stage.toml")  # a rise and kick, stage 1's 5 s coast


def _staged(launch=None, edit=None):
    d = case_to_dict(TWO)
    if launch is not None:
        d["launch"] = launch
    if edit is not None:
        edit(d)
    return case_from_dict(d)


def _three(d):
    """A third stage; stage 2 jettisons 2 t and coasts 3 s; stage 1's coast has its own
    drag."""
    d["stage"][1].update(jettison_mass=2000.0, coast_time=3.0)
    d["stage"].append({"thrust": 5e4, "mass_flow": 15.0, "propellant_mass": 2000.0,
                       "area": 2.0, "cd": 0.2})
    d["stage"][0]["coast_cd"] = 0.5


def _from_rest(d):
    d["stage"][0].update(thrust=1.6e6, alpha_deg=1.0)


CASES = {
    "kick": TWO,
    "regular": _staged({"speed": 100.0, "gamma_deg": 80.0}),
    "rail": _staged({"gamma_deg": 85.0, "rail_length": 20.0}),
    "three stages": _staged(edit=_three),
    "from rest": _staged({"speed": 0.0}, _from_rest),
}


def _dispersed(case, n, seed):
    rng = np.random.default_rng(seed)
    s1, s2 = case.stages[0].vehicle, case.stages[1].vehicle
    return {"stage.1.thrust": s1.thrust * rng.uniform(0.85, 1.15, n),
            "stage.1.propellant_mass": s1.propellant_mass * rng.uniform(0.9, 1.05, n),
            "stage.1.jettison_mass": rng.uniform(0.0, 1.2e4, n),
            "stage.1.coast_time": rng.uniform(1.0, 8.0, n),
            "stage.2.thrust": s2.thrust * rng.uniform(0.8, 1.2, n),
            "stage.2.cd": rng.uniform(0.0, 1.0, n),
            "environment.scale_height": rng.uniform(7e3, 9e3, n)}


def _flies_the_chain(monkeypatch, case, values, method="III"):
    """The sweep of ``values`` by ``method`` flies the chain (simulate only for the points it
    refuses and at most two others) and equals simulate point by point."""
    seen = spy_paths(monkeypatch)
    res = gt.sweep(case, values, grid=False, tol=1e-10, method=method, workers=1,
                   progress=False, invalid="mark")
    statuses = [str(s) for s in res.status]
    assert seen["chains"] >= 1 and seen["general"] <= statuses.count("invalid_input") + 2
    equals_simulate(res, case, method, 1e-10)


@pytest.mark.parametrize("method", ["III", "I", "II"])
@pytest.mark.parametrize("name", list(CASES))
def test_a_staged_sweep_is_simulate_point_by_point(monkeypatch, name, method):
    """Seven stage and environment keys at once (thrusts, stage 1's propellant and so stage
    2's mass at ignition, the jettisoned mass, the coast, a drag coefficient, the scale
    height): burn-outs, ground impacts and points the case refuses, each its own simulate;
    the chain flew every point simulate accepts."""
    _flies_the_chain(monkeypatch, CASES[name], _dispersed(CASES[name], 30, 5), method)


def test_a_coast_swept_to_or_from_zero_takes_simulate(monkeypatch):
    """A point without the case's coast (coast time 0) or with one where the case has none
    flies another plan: simulate runs it, and the sweep equals simulate."""
    seen = spy_paths(monkeypatch)
    res = gt.sweep(TWO, {"stage.1.coast_time": [0.0, 2.0, 5.0, 0.0]}, grid=False, tol=1e-9,
                   workers=1, progress=False)
    assert seen["general"] == 2
    equals_simulate(res, TWO, "III", 1e-9)


def test_a_staged_monte_carlo_builds_no_case_per_point(monkeypatch):
    """A Monte Carlo over stage keys builds one case a chunk, not one per sample."""
    calls = count_cases(monkeypatch)
    disp = {"stage.1.thrust": ("normal", 1.8e4), "stage.2.cd": ("uniform", 0.2, 0.4),
            "environment.scale_height": ("normal", 100.0)}
    res = gt.monte_carlo(TWO, disp, samples=200, seed=5, tol=1e-9, workers=1,
                         progress=False)
    assert len(calls) <= 8 and set(res.counts()) <= {"burnout", "ground_impact"}
    monkeypatch.undo()
    equals_simulate(res, TWO, "III", 1e-9)


@pytest.mark.parametrize("case, disp", [
    (CASES["three stages"], {"stage.1.thrust": ("normal", 1.8e4),
                             "stage.2.thrust": ("normal", 2.5e3)}),
    (case_from_dict({**case_to_dict(gt.preset("paper")),
                     "launch": {"kick_speed": 40.0, "kick_deg": 3.0}}),
     {"vehicle.thrust": ("normal", 1e5), "environment.scale_height": ("uniform", 7e3, 9e3)}),
], ids=["three stages", "one stage, rise and kick"])
def test_a_chain_monte_carlo_is_deterministic_over_workers_and_chunks(case, disp):
    """The same samples whatever the threads and the chunk size."""
    runs = [gt.monte_carlo(case, disp, samples=200, seed=3, tol=1e-9, workers=w,
                           chunk_size=c, progress=False)
            for w, c in ((1, None), (2, 64), (2, 77))]
    for other in runs[1:]:
        for k in ("t", "x", "z", "u", "w", "mass", "n_steps", "error_estimate"):
            np.testing.assert_array_equal(getattr(runs[0], k), getattr(other, k))


def _round(case, launch=None):
    d = case_to_dict(case)
    d["environment"] = {"earth": "round", "rotation_rate": 7.2921159e-5, "rho0": 1.225,
                        "scale_height": 8400.0}
    if launch is not None:
        d["launch"] = launch
    return case_from_dict(d)


ROUND = {"two stages, kick": _round(TWO),
         "two stages, regular": _round(TWO, {"speed": 100.0, "gamma_deg": 80.0}),
         "paper, from rest": _round(gt.preset("paper")),
         "paper, rail": _round(gt.preset("paper"), {"gamma_deg": 85.0, "rail_length": 30.0}),
         "paper, kick time": _round(gt.preset("paper"), {"kick_time": 5.0, "kick_deg": 3.0})}


@pytest.mark.parametrize("name", list(ROUND))
def test_a_sweep_on_the_round_rotating_earth_is_simulate_point_by_point(monkeypatch, name):
    """On the round, rotating earth (method III: its kernels; gamma* from rest and the rail's
    check with the effective gravity there), stage or vehicle keys and the density at z0:
    each point its own simulate, flown by the chain."""
    case = ROUND[name]
    rng = np.random.default_rng(8)
    n = 24
    if len(case.stages) > 1:
        values = _dispersed(case, n, 8)
    else:
        v = case.vehicle
        values = {"vehicle.thrust": v.thrust * rng.uniform(0.6, 1.4, n),
                  "vehicle.cd": v.cd * rng.uniform(0.0, 3.0, n),
                  "vehicle.alpha_deg": rng.uniform(-3.0, 3.0, n)}
    values["environment.rho0"] = rng.uniform(1.0, 1.4, n)
    _flies_the_chain(monkeypatch, case, values)


def _edit(case, environment=None, launch=None, **stages):
    d = case_to_dict(case)
    if environment is not None:
        d["environment"] = environment
    if launch is not None:
        d["launch"] = launch
    for k, fields in stages.items():
        (d["vehicle"] if k == "vehicle" else d["stage"][int(k[1:]) - 1]).update(fields)
    return case_from_dict(d)


LAYERED = {
    "circular orbit": gt.load_case("examples/circular_orbit.toml"),
    "two stages, exit areas": _edit(TWO, s1={"exit_area": 0.5}, s2={"exit_area": 0.3}),
    "two stages, us76, rail": _edit(TWO, {"atmosphere": "us76"},
                                    {"gamma_deg": 85.0, "rail_length": 20.0},
                                    s1={"exit_area": 0.5}),
    "paper, exit area, from rest": _edit(gt.preset("paper"), vehicle={"exit_area": 2.0}),
    "paper, us76, kick": _edit(gt.preset("paper"), {"atmosphere": "us76"},
                               {"kick_speed": 40.0, "kick_deg": 3.0}),
}


@pytest.mark.parametrize("name", list(LAYERED))
def test_a_sweep_in_the_layered_air_is_simulate_point_by_point(monkeypatch, name):
    """In the standard atmosphere (each arc starts in its state's layer; the step loop
    switches them) and with thrust against ambient pressure (exit areas: gamma* from rest and
    the rail's check with the thrust acting), on either earth: each point its own simulate,
    flown by the chain."""
    case = LAYERED[name]
    rng = np.random.default_rng(9)
    n = 20
    if len(case.stages) > 1:
        s1, s2 = case.stages[0].vehicle, case.stages[1].vehicle
        values = {"stage.1.thrust": s1.thrust * rng.uniform(0.9, 1.1, n),
                  "stage.1.propellant_mass": s1.propellant_mass * rng.uniform(0.9, 1.05, n),
                  "stage.2.thrust": s2.thrust * rng.uniform(0.6, 1.2, n),
                  "stage.2.cd": rng.uniform(0.0, 1.0, n)}
    else:
        v = case.vehicle
        values = {"vehicle.thrust": v.thrust * rng.uniform(0.8, 1.3, n),
                  "vehicle.cd": v.cd * rng.uniform(0.0, 3.0, n),
                  "vehicle.alpha_deg": rng.uniform(-3.0, 3.0, n)}
    _flies_the_chain(monkeypatch, case, values)


def test_a_negative_thrust_acting_takes_simulate_for_its_warning(monkeypatch):
    """Stage 2's 3 m^2 nozzle at low altitude: the ambient pressure outweighs its thrust where
    a short first stage leaves it falling back (simulate warns at the arc's end); those points
    take simulate, the others fly the chain, and all equal simulate."""
    case = _edit(TWO, s1={"coast_time": 20.0}, s2={"exit_area": 3.0})
    seen = spy_paths(monkeypatch)
    res = gt.sweep(case, {"stage.1.propellant_mass": [2e4, 3e4, 9e4, 8.5e4]}, tol=1e-9,
                   workers=1, progress=False)
    warned = [i for i, m in res.messages.items() if "thrust acting" in m]
    assert sorted(warned) == [0, 1] and seen["general"] == 2
    equals_simulate(res, case, "III", 1e-9)


#: Two stages with nozzles whose first, near its launch limit (thrust / p0 = 17.8 m^2).
_NOZZLES = _staged(edit=lambda d: (d["stage"][0].update(exit_area=17.0),
                                   d["stage"][1].update(exit_area=0.3)))


# --- the array checks against the case's -------------------------------------------------

_FIELDS = [(name, VEHICLE_RANGES[name], FLOORS.get(("vehicle", name)))
           for name in plan_checks.PLAN_VEHICLE_KEYS] + \
          [(name, rule, None) for name, rule in STAGE_RANGES.items()]


def _limits(case, k, name):
    """Values of a stage's field at the limits of its cross checks: propellant against the
    mass at ignition, the burn time's limits, the jettison against the burn-out mass, a later
    stage's given mass at ignition against what follows from the one before."""
    from gravturn.model.checks import MAX_BURN_TIME, MIN_BURN_TIME
    st = case.stages[k]
    v = st.vehicle
    out = {"m0": [v.propellant_mass, v.propellant_mass + st.jettison_mass],
           "propellant_mass": [v.m0, v.m0 - st.jettison_mass, v.mass_flow * MIN_BURN_TIME,
                               v.mass_flow * MAX_BURN_TIME],
           "mass_flow": [v.propellant_mass / MAX_BURN_TIME, v.propellant_mass / MIN_BURN_TIME],
           "jettison_mass": [v.m1]}.get(name, [])
    if name == "exit_area" and k == 0 and v.exit_area:  # (the thrust acting at launch)
        out += [v.thrust / 101325.0]
    if name == "m0" and k > 0:
        prev = case.stages[k - 1]
        avail = prev.vehicle.m1 - prev.jettison_mass
        out += [avail * (1 + 1e-9), avail * (1 + 2e-9), avail * (1 - 1e-9)]
    return out


def _edges(case, k, name, rule, floor):
    out = [0.0, -0.0, -1.0, 1.0, 0.5, 2.0e4, math.nan, math.inf, 1e-300, 1e300]
    for b in (rule[0], rule[1], floor, *_limits(case, k, name)):
        if b is not None:
            out += [b, math.nextafter(b, -math.inf), math.nextafter(b, math.inf)]
    return out


@st.composite
def _point(draw):
    """A staged case and up to four stage fields moved to edge values or ordinary ones."""
    case = draw(st.sampled_from([TWO, CASES["three stages"], CASES["regular"],
                                 _staged(edit=_step_schedule), _NOZZLES]))
    names, row = [], []
    for _ in range(draw(st.integers(1, 4))):
        k = draw(st.integers(0, len(case.stages) - 1))
        name, rule, floor = draw(st.sampled_from(_FIELDS))
        key = f"stage.{k + 1}.{name}"
        if key in names or not plan_checks.is_plan_key(key, case_to_dict(case)):
            continue
        own = getattr(case.stages[k].vehicle, name, None)
        own = getattr(case.stages[k], name, None) if own is None else own
        ordinary = st.floats(0.0, 3.0).map(lambda f, b=float(own or 1.0): b * f)
        names.append(key)
        row.append(draw(st.one_of(st.sampled_from(_edges(case, k, name, rule, floor)),
                                  ordinary)))
    return case, names, row


@settings(max_examples=600, deadline=None)
@given(_point())
@example((TWO, ["stage.1.m0", "stage.1.propellant_mass"], [math.inf, math.inf]))  # (inf - inf)
def test_array_checks_accept_exactly_what_the_case_accepts(point):
    """The array checks accept a point if and only if the case built from it validates
    (coasts and nozzles moved to or from zero aside: those points fly another plan or
    formulation, simulate's)."""
    case, names, row = point
    base = case_to_dict(case)
    stages, env = plan_checks.plan_fields(case, base, names, np.array([row]))
    ok = bool(plan_checks.accepted(stages, env, 1, case)[0])
    try:
        built = case_from_dict(point_dict(base, names, row))
        valid = all((a.coast_time > 0.0) == (b.coast_time > 0.0) and
                    bool(a.vehicle.exit_area) == bool(b.vehicle.exit_area)
                    for a, b in zip(built.stages, case.stages))
    except InputError:
        valid = False
    assert ok == valid, (names, row)


# --- launch keys: the kick, the rail, a regular start's velocity --------------------------

def _launched(case, launch):
    d = case_to_dict(case)
    d["launch"] = launch
    return case_from_dict(d)


_PAPER = gt.preset("paper")
LAUNCH_SWEEPS = {
    "kick angle, two stages": (TWO, {"launch.kick_deg": [-2.0, 0.5, 2.0, 4.0, 6.0]}),
    "kick speed and angle": (_launched(_PAPER, {"kick_speed": 40.0, "kick_deg": 3.0}),
                             {"launch.kick_speed": [1.0, 40.0, 150.0],
                              "launch.kick_deg": [0.5, 3.0]}),
    "kick time (some after burn-out)": (_launched(_PAPER, {"kick_time": 5.0, "kick_deg": 3.0}),
                                        {"launch.kick_time": [0.0, 5.0, 60.0, 150.0]}),
    "rail length and angle": (_launched(_PAPER, {"gamma_deg": 85.0, "rail_length": 30.0}),
                              {"launch.rail_length": [-1.0, 0.0, 30.0, 300.0],
                               "launch.gamma_deg": [20.0, 85.0, 179.0]}),
    "rail release speed and start speed": (
        _launched(_PAPER, {"gamma_deg": 80.0, "rail_release_speed": 30.0}),
        {"launch.rail_release_speed": [3.0, 30.0, 90.0], "launch.speed": [0.0, 5.0]}),
    "regular start, two stages": (_launched(TWO, {"speed": 100.0, "gamma_deg": 80.0}),
                                  {"launch.speed": [0.5, 50.0, 250.0],
                                   "launch.gamma_deg": [-10.0, 60.0, 89.0, 95.0]}),
    "from rest, speed moved off zero": (_PAPER, {"launch.speed": [0.0, 0.5, 50.0],
                                                 "vehicle.cd": [0.1, 0.3]}),
}


@pytest.mark.parametrize("method", ["III", "I"])
@pytest.mark.parametrize("name", list(LAUNCH_SWEEPS))
def test_a_sweep_over_launch_keys_is_simulate_point_by_point(monkeypatch, name, method):
    """The kick's angle, speed or time, the rail's length, angle and release speed, a regular
    start's velocity: each point's launch validated as its case's (refused values, a start
    nearly at rest, a launch of another lift-off form, a kick after burn-out take simulate)
    and flown by the chain; each point its own simulate, to the bit."""
    case, values = LAUNCH_SWEEPS[name]
    seen = spy_paths(monkeypatch)
    res = gt.sweep(case, values, tol=1e-10, method=method, workers=1, progress=False,
                   invalid="mark")
    refused = [str(s) for s in res.status].count("invalid_input")
    assert seen["chains"] >= 1 and seen["general"] == refused + _VALID_OFF_CHAIN.get(name, 0)
    equals_simulate(res, case, method, 1e-10)


#: The valid points of each launch sweep the chain leaves to simulate, by rule: a kick after
#: burn-out (150 s against a 140 s burn), a regular start below 1 m/s (the four angles at
#: 0.5 m/s, simulate's warning).
_VALID_OFF_CHAIN = {"kick time (some after burn-out)": 1, "regular start, two stages": 4}


# --- schedules and pitch programs ----------------------------------------------------------

def _step_schedule(d):
    d["stage"][0]["schedule"] = [{"t": 40.0, "thrust": 1.5e6, "mass_flow": 500.0},
                                 {"t": 80.0, "thrust": 1.8e6, "mass_flow": 600.0,
                                  "alpha_deg": 0.5}]


def _stage2_pitch(d):
    d["stage"][1].update(pitch=[[20.0, 1.0], [100.0, -1.0]], interpolate="linear")


THROTTLE = gt.load_case("examples/throttle_and_pitch.toml")
SCHEDULED = {
    "throttle bucket and pitch program (linear), kick": (THROTTLE, ("III",)),
    "the same from a regular start, a nozzle": (_edit(THROTTLE, None, {"speed": 100.0,
                                                                         "gamma_deg": 85.0},
                                                      s1={"exit_area": 0.4}), ("III",)),
    "step schedule, two stages, kick": (_staged(edit=_step_schedule), ("III", "I")),
    "stage 2's linear pitch program": (_staged(edit=_stage2_pitch), ("III",)),
}


@pytest.mark.parametrize("name", list(SCHEDULED))
def test_a_sweep_of_scheduled_stages_is_simulate_point_by_point(monkeypatch, name):
    """Stages with step or linear schedules and pitch programs (an arc an interval, method
    III's kernel of linear schedules where they vary, the thrust acting checked with its
    rate): masses, drag, the scale height and the kick swept; a propellant that runs out in
    another interval than the case's, or before the schedule's last entry, takes simulate;
    each point its own simulate."""
    case, methods = SCHEDULED[name]
    rng = np.random.default_rng(13)
    n = 16
    v = case.stages[0].vehicle
    values = {"stage.1.cd": rng.uniform(0.0, 0.6, n),
              "stage.1.propellant_mass": v.propellant_mass * rng.uniform(0.8, 1.05, n),
              "stage.1.m0": v.m0 * rng.uniform(0.97, 1.03, n),
              "environment.scale_height": rng.uniform(7e3, 9e3, n)}
    if case.launch.mode == "kick":
        values["launch.kick_deg"] = rng.uniform(1.0, 4.0, n)
    for method in methods:
        _flies_the_chain(monkeypatch, case, values, method)


def test_a_scheduled_stages_engine_keys_take_simulate(monkeypatch):
    """The vehicle's thrust of a stage with a schedule is its first knot (a linear schedule
    ramps from it): each point's case, not the chain's; equal to simulate."""
    case = _staged(edit=_step_schedule)
    seen = spy_paths(monkeypatch)
    res = gt.sweep(case, {"stage.1.thrust": [1.7e6, 1.9e6]}, tol=1e-9, workers=1,
                   progress=False)
    assert seen["chains"] == 0 and seen["general"] == 2
    equals_simulate(res, case, "III", 1e-9)


# --- the second review's cases ---------------------------------------------------------------

def test_a_launch_sweep_with_a_point_that_cannot_climb_takes_simulate_for_it(monkeypatch):
    """A launch key swept (the stop levels one a point) and a point whose vehicle cannot
    leave the rise (g = 20: thrust below weight): that point is invalid with simulate's
    words, the other flies the chain (this crashed the sweep)."""
    res = gt.sweep(TWO, {"launch.kick_deg": [2.0, 2.0], "environment.g": [9.81, 20.0]},
                   grid=False, tol=1e-9, workers=1, progress=False, invalid="mark")
    assert [str(s) for s in res.status] == ["burnout", "invalid_input"]
    equals_simulate(res, TWO, "III", 1e-9)


def test_each_lane_keeps_its_own_step_budget():
    """After the first arc the points have spent different step counts: each lane of the
    batch loop stops at its own budget (it read lane 0's, so a point flew past its budget to
    burn-out), whatever the chunks; each point its own simulate."""
    disp = {"stage.1.cd": ("uniform", 0.0, 0.4), "stage.2.thrust": ("normal", 2.5e3)}
    runs = [gt.monte_carlo(TWO, disp, samples=96, seed=4, tol=1e-9, max_steps=24, workers=1,
                           chunk_size=c, progress=False) for c in (None, 1)]
    statuses = {str(s) for s in runs[0].status}
    assert statuses == {"burnout", "max_steps"} and runs[0].n_steps.max() <= 24
    np.testing.assert_array_equal(runs[0].n_steps, runs[1].n_steps)
    equals_simulate(runs[0], TWO, "III", 1e-9, max_steps=24)


def _pitched(d):
    d["stage"][0].update(pitch=[[20.0, 1.0], [60.0, 0.0]], pitch_angle="eps_deg")


def _thrust_steps(d):
    d["stage"][0]["schedule"] = [{"t": 50.0, "thrust": 1.6e6}]


@pytest.mark.parametrize("method", ["III", "I"])
@pytest.mark.parametrize("edit, keys", [
    (_pitched, ("stage.1.thrust", "stage.1.mass_flow", "stage.1.alpha_deg")),
    (_thrust_steps, ("stage.1.mass_flow", "stage.1.alpha_deg", "stage.1.eps_deg")),
], ids=["pitch program", "thrust steps"])
def test_engine_keys_no_knot_gives_fly_the_chain(monkeypatch, edit, keys, method):
    """A scheduled stage's engine quantity that no entry or pitch row gives (the thrust of a
    stage with a pitch program, the flow of one whose schedule steps the thrust) holds the
    vehicle's value over every interval: swept, it flies the chain, each point its own
    simulate (the knot-bearing ones take simulate: the test above)."""
    case = _staged(edit=edit)
    rng = np.random.default_rng(14)
    n = 12
    v = case.stages[0].vehicle
    values = {k: getattr(v, k.split(".")[-1]) + rng.uniform(-1.0, 1.0, n) *
              (0.05 * getattr(v, k.split(".")[-1]) if "deg" not in k else 1.0) for k in keys}
    _flies_the_chain(monkeypatch, case, values, method)


def test_a_staged_sweep_on_dask_equals_the_local_run():
    """The chain inside Dask tasks: the same numbers and words as the local threads."""
    distributed = pytest.importorskip("distributed")
    values = {"stage.1.thrust": [1.75e6, 1.8e6, 1.85e6], "launch.kick_deg": [1.5, 2.0, 2.5],
              "stage.2.cd": [0.2, 0.4]}
    local = gt.sweep(TWO, values, tol=1e-9, chunk_size=5, progress=False)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        res = gt.sweep(TWO, values, tol=1e-9, chunk_size=5, progress=False, client=client)
    assert res.timing["workers"] == "dask"
    for k in ("x", "z", "u", "w", "t", "mass", "n_steps", "error_estimate"):
        assert np.array_equal(getattr(res, k), getattr(local, k), equal_nan=True)
    assert res.status.tolist() == local.status.tolist() and res.messages == local.messages


_LIFTOFF_CASES = [_launched(_PAPER, {"kick_speed": 40.0, "kick_deg": 3.0}),
                  _launched(_PAPER, {"kick_time": 5.0, "kick_deg": -2.0}),
                  _launched(_PAPER, {"gamma_deg": 85.0, "rail_length": 30.0}),
                  _launched(_PAPER, {"speed": 5.0, "gamma_deg": 80.0,
                                     "rail_release_speed": 30.0})]


@st.composite
def _liftoff_point(draw):
    """A lift-off case and its launch numbers moved to edge values or ordinary ones."""
    from gravturn.model.launch import LAUNCH_RANGES
    case = draw(st.sampled_from(_LIFTOFF_CASES))
    given = [k for k in ("rail_length", "rail_release_speed", "kick_time", "kick_speed",
                         "kick_deg") if getattr(case.launch, k) is not None]
    if case.launch.mode == "rail":
        given.append("gamma_deg")  # (the rail's angle; with a start speed, the builder's)
    names, row = [], []
    for name in draw(st.lists(st.sampled_from(given), min_size=1, unique=True)):
        lo, hi = LAUNCH_RANGES[name][:2]
        sp = case.launch.speed  # (a release speed at the start speed and an ulp either side)
        edges = [0.0, -0.0, -1.0, sp, math.nextafter(sp, 0.0), math.nextafter(sp, math.inf),
                 math.nan, math.inf, -math.inf, lo, hi, math.nextafter(lo, math.inf),
                 math.nextafter(hi, -math.inf), math.nextafter(hi, math.inf), 180.0,
                 math.nextafter(180.0, 0.0), 90.0]
        names.append(f"launch.{name}")
        row.append(draw(st.one_of(st.sampled_from(edges), st.floats(-100.0, 1e3))))
    return case, names, row


@settings(max_examples=300, deadline=None)
@given(_liftoff_point())
def test_lift_off_numbers_on_arrays_are_checked_as_the_launch_checks_them(point):
    """The lift-off numbers checked on arrays (their ranges, the release speed above the
    start speed) accept a point if and only if its launch builds, and give its fields."""
    from gravturn.caseio.build import launch_of
    case, names, row = point
    base = case_to_dict(case)
    ok, fields = plan_checks.launches(case, base, names, np.array([row]))
    try:
        la = launch_of(point_dict({"launch": base["launch"]}, names, row))
        valid = True
    except InputError:
        valid = False
    assert bool(ok[0]) == valid, (names, row)
    if valid:  # (every field to the bit, the sign of a zero component too)
        for f in plan_checks.LAUNCH_FIELDS:
            got = float(np.asarray(fields[f], dtype=float).ravel()[0])
            want = math.nan if getattr(la, f) is None else float(getattr(la, f))
            assert np.array([got]).view(np.int64)[0] == np.array([want]).view(np.int64)[0] \
                or (math.isnan(got) and math.isnan(want)), (f, got, want)


@pytest.mark.parametrize("name, values", [
    ("circular orbit", {"stage.1.exit_area": [0.0, 2.0, 5.0, 11.0],
                        "stage.2.exit_area": [0.5, 1.5, 2.5, 3.0]}),
    ("paper, exit area, from rest", {"vehicle.exit_area": [0.0, 1.0, 2.0, 150.0]}),
    ("two stages, exit areas", {"stage.2.exit_area": [0.0, 0.1, 0.3, 3.0]}),
])
def test_a_sweep_over_exit_areas_flies_the_chain(monkeypatch, name, values):
    """The nozzles' exit areas of a case that has them: each point's own thrust loss and
    checks (the thrust acting at launch, on the rail, at each stage's start and end) in the
    chain; an area of zero (another formulation) takes simulate; each point its own
    simulate."""
    case = LAYERED[name]
    seen = spy_paths(monkeypatch)
    res = gt.sweep(case, values, grid=False, tol=1e-10, workers=1, progress=False,
                   invalid="mark")
    zero = sum(np.count_nonzero(np.asarray(v) == 0.0) for v in values.values())
    refused = [str(s) for s in res.status].count("invalid_input")
    off = [i for i in range(len(res.status)) if all(np.asarray(v)[i] != 0.0
                                                     for v in values.values())
           and str(res.status[i]) == "invalid_input"]
    assert seen["chains"] >= 1 and seen["general"] == zero + len(off) and refused >= len(off)
    equals_simulate(res, case, "III", 1e-10)
