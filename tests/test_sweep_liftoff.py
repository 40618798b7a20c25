"""Sweeps and Monte Carlo of a one-stage case with a lift-off phase (the start from rest, a
launch rail, a vertical rise and pitch-over kick) over vehicle and environment keys: every
point flies as a chain of two arcs on arrays (gravturn.sweeps.chain,
gravturn.sweeps.plan_family) and still equals its own gt.simulate, to the bit, with
simulate's status, message and warnings; the points the chain does not fly (refused
lift-offs, kicks after burn-out, a spent step budget) take simulate itself."""

import math

import numpy as np
import pytest

import gravturn as gt
from gravturn.caseio import case_from_dict, case_to_dict
from gravturn.layout import METHOD_III, RAIL, REST
from gravturn.series import continuation as cont
from sweep_truth import equals_simulate, spy_paths

PAPER = gt.preset("paper")  # the paper's launch: from rest


def _with_launch(launch):
    d = case_to_dict(PAPER)
    d["launch"] = launch
    return case_from_dict(d)


FORMS = {
    "rest": PAPER,
    "rail length": _with_launch({"gamma_deg": 85.0, "rail_length": 30.0}),
    "rail speed": _with_launch({"gamma_deg": 80.0, "rail_release_speed": 30.0}),
    "kick speed": _with_launch({"kick_speed": 40.0, "kick_deg": 3.0}),
    "kick time": _with_launch({"kick_time": 5.0, "kick_deg": 3.0}),
}


def _dispersed(case, n, seed):
    rng = np.random.default_rng(seed)
    v = case.vehicle
    return {"vehicle.thrust": v.thrust * rng.uniform(0.6, 1.4, n),
            "vehicle.cd": v.cd * rng.uniform(0.0, 3.0, n),
            "vehicle.m0": v.m0 * rng.uniform(0.95, 1.05, n),
            "vehicle.alpha_deg": rng.uniform(-3.0, 3.0, n),
            "environment.g": rng.uniform(9.0, 10.5, n),
            "environment.scale_height": rng.uniform(6e3, 9e3, n)}


@pytest.mark.parametrize("method", ["III", "I", "II"])
@pytest.mark.parametrize("form", list(FORMS))
def test_a_liftoff_sweep_is_simulate_point_by_point(monkeypatch, form, method):
    """Six vehicle and environment keys at once, every point its own vehicle: burn-outs,
    ground impacts and refused points (too little thrust to leave the rail, no direction from
    rest), each point its own simulate; the chain flew the points simulate accepts."""
    case = FORMS[form]
    seen = spy_paths(monkeypatch)
    res = gt.sweep(case, _dispersed(case, 40, 7), grid=False, tol=1e-10, method=method,
                   workers=1, progress=False, invalid="mark")
    assert seen["chains"] >= 1
    statuses = [str(s) for s in res.status]
    assert "burnout" in statuses
    refused = statuses.count("invalid_input")
    # (simulate ran only the refused points, for their messages, and the rare others)
    assert seen["general"] <= refused + 2, (seen, statuses)
    equals_simulate(res, case, method, 1e-10)


def test_a_liftoff_family_ends_on_the_ground_as_simulate_says(monkeypatch):
    """Low thrust off a steep rail: ground impacts in the chain, with simulate's words."""
    case = FORMS["rail length"]
    seen = spy_paths(monkeypatch)
    thrust = case.vehicle.thrust * np.linspace(0.75, 0.9, 12)
    res = gt.sweep(case, {"vehicle.thrust": thrust, "vehicle.cd": [0.0, 0.6]}, tol=1e-9,
                   workers=1, progress=False, invalid="mark")
    assert "ground_impact" in {str(s) for s in res.status} and seen["general"] == 0
    equals_simulate(res, case, "III", 1e-9)


def test_a_start_from_rest_near_resonance_carries_simulates_warning(monkeypatch):
    """The paper's vehicle departs from rest with lambda 0.96, 1.0 at 2 % less thrust: the
    thrusts where it is within 1e-2 of 1 are flown in the chain and carry simulate's
    near-resonance warning."""
    seen = spy_paths(monkeypatch)
    thrust = PAPER.vehicle.thrust * np.linspace(0.965, 0.995, 15)
    res = gt.sweep(PAPER, {"vehicle.thrust": thrust}, tol=1e-9, workers=1, progress=False)
    warned = [i for i, m in res.messages.items() if "near resonance" in m]
    assert 0 < len(warned) < 15 and seen["general"] == 0
    equals_simulate(res, PAPER, "III", 1e-9)


def test_kicks_after_burn_out_and_spent_step_budgets_take_simulate(monkeypatch):
    """A kick time after burn-out (the rise never left: simulate's warning) and a step budget
    spent before burn-out are run by simulate itself, and equal it."""
    case = _with_launch({"kick_time": 5.0, "kick_deg": 3.0})
    seen = spy_paths(monkeypatch)
    # propellant for 3-8 s of burn (2029 kg/s): the kick at 5 s comes after some burn-outs
    res = gt.sweep(case, {"vehicle.propellant_mass": 2029.0 * np.linspace(3.0, 8.0, 6)},
                   tol=1e-9, workers=1, progress=False)
    # (burns of 3, 4 and 5 s end at or before the kick at 5 s)
    assert seen["general"] == int(np.count_nonzero(np.linspace(3.0, 8.0, 6) <= 5.0))
    equals_simulate(res, case, "III", 1e-9)
    seen["general"] = 0
    res = gt.sweep(FORMS["kick speed"], {"vehicle.cd": [0.1, 0.2]}, tol=1e-9, max_steps=3,
                   workers=1, progress=False)
    assert seen["general"] == 2 and {str(s) for s in res.status} == {"max_steps"}
    equals_simulate(res, FORMS["kick speed"], "III", 1e-9, max_steps=3)


@pytest.mark.parametrize("code", [METHOD_III, RAIL, REST])
def test_the_burn_out_state_of_a_physical_arc_is_its_own(code):
    """burnout_physical hands back the state of the arcs flown in physical variables (method
    III, the rail, the start from rest) unchanged (the chain's rail arc may end at its time)."""
    prm = np.full(60, 2.5)
    assert cont.burnout_physical(code, 1.0, 2.0, 3.0, 4.0, prm) == (1.0, 2.0, 3.0, 4.0)


# --- the review's cases: chunks the chain flies no point of, and the points whose words or
# refusal the chain must get right (each caught a plausible mistake the tests above missed)

def _sweep_equals_simulate(case, values, method="III", **kw):
    res = gt.sweep(case, values, tol=1e-9, method=method, workers=1, progress=False,
                   invalid="mark", **kw)
    equals_simulate(res, case, method, 1e-9)
    return res


def test_a_chunk_whose_points_the_chain_cannot_fly_takes_simulate():
    """No direction from rest (alpha 80 deg), a kick after burn-out, every point refused by
    the checks, a Monte Carlo in chunks of one: simulate answers for each point."""
    assert [str(s) for s in _sweep_equals_simulate(
        PAPER, {"vehicle.alpha_deg": [80.0]}).status] == ["invalid_input"]
    late = _with_launch({"kick_time": 500.0, "kick_deg": 3.0})
    res = _sweep_equals_simulate(late, {"vehicle.cd": [0.1, 0.2]})
    assert all("never left" in m for m in res.messages.values()) and len(res.messages) == 2
    _sweep_equals_simulate(PAPER, {"vehicle.m0": [1000.0, 2000.0]})
    mc = gt.monte_carlo(PAPER, {"vehicle.alpha_deg": ("uniform", 0.0, 89.0)}, samples=12,
                        seed=1, chunk_size=1, tol=1e-9, workers=1, progress=False,
                        invalid="mark")
    assert "invalid_input" in {str(s) for s in mc.status}
    equals_simulate(mc, PAPER, "III", 1e-9)


def test_a_flight_that_stalls_on_the_rail_has_simulates_warning():
    """A rail start with a speed whose vehicle stalls on the rail: simulate says the rail was
    never left; so does the sweep (the chain leaves such ends to simulate)."""
    case = _with_launch({"speed": 10.0, "gamma_deg": 85.0, "rail_length": 300.0})
    res = _sweep_equals_simulate(case, {"vehicle.thrust": [3e6, 5e6, 1.555e7]})
    assert [str(s) for s in res.status][:2] == ["speed_zero", "speed_zero"]
    assert "never left" in res.messages[0]


@pytest.mark.parametrize("method", ["III", "I"])
def test_refused_and_near_resonance_points_from_rest_keep_their_own_words(method):
    """Points the checks refuse (propellant above the lift-off mass) between points near
    resonance: each point's message and values are its own (not a neighbour's)."""
    n = 12
    thrust = PAPER.vehicle.thrust * np.linspace(0.965, 0.995, n)
    prop = np.where(np.arange(n) % 3 == 0, 9.0e5, PAPER.vehicle.propellant_mass)
    res = _sweep_equals_simulate(PAPER, {"vehicle.thrust": thrust,
                                         "vehicle.propellant_mass": prop}, method,
                                 grid=False)
    statuses = [str(s) for s in res.status]
    assert statuses.count("invalid_input") == 4
    assert any("near resonance" in m for m in res.messages.values())


def test_a_start_from_rest_with_a_launch_angle_refuses_the_points_off_gamma_star():
    """A launch angle given for a start from rest must be gamma* within 1e-3 deg: the
    thrusts that move gamma* further are refused, as simulate refuses them."""
    from gravturn.flight.launch import rest_direction
    v = PAPER.vehicle
    gstar = math.degrees(rest_direction(PAPER, v.thrust, v.alpha_deg, v.eps_deg))
    case = _with_launch({"speed": 0.0, "gamma_deg": gstar})
    res = _sweep_equals_simulate(case, {"vehicle.thrust": v.thrust * np.array(
        [1.0, 1.0 + 1e-7, 1.05, 0.95])})
    assert [str(s) for s in res.status] == ["burnout", "burnout", "invalid_input",
                                            "invalid_input"]


@pytest.mark.parametrize("method", ["I", "II"])
def test_a_kick_exactly_at_burn_out_takes_simulate(method):
    """The kick time equal to the burn time, to the bit: the rise is never left (simulate's
    words and numbers, which the chain would miss by ulps in tau or mu)."""
    case = _with_launch({"kick_time": PAPER.burn_time, "kick_deg": 3.0})
    res = _sweep_equals_simulate(case, {"vehicle.cd": [0.1, 0.2]}, method)
    assert all("never left" in m for m in res.messages.values())


def test_a_vertical_stall_in_a_coast_ends_at_zero_speed_exactly():
    """Straight up from a regular start, a short first stage, a long coast: the speed's zero
    ends the flight in the coast with u = w = 0 exactly, as simulate ends it."""
    d = case_to_dict(gt.load_case("examples/two_stage.toml"))
    d["launch"] = {"speed": 50.0, "gamma_deg": 90.0}
    d["stage"][0]["coast_time"] = 400.0
    case = case_from_dict(d)
    res = _sweep_equals_simulate(case, {"stage.1.propellant_mass": [2e4, 3e4]})
    assert [str(s) for s in res.status] == ["speed_zero", "speed_zero"]
    assert np.all(res.u == 0.0) and np.all(res.w == 0.0)


def test_a_resonant_start_from_rest_is_refused_and_its_neighbours_warned():
    """The thrust whose lambda is 1 (closed form: lambda = g sin(gamma*)/a0 = 1 with
    cos(gamma*) = T sin(ae)/(m0 g) gives T = 2 m0 g / sqrt(cos^2 ae + 4 sin^2 ae)): refused,
    as simulate refuses it; thrusts 1e-6 away are flown with the near-resonance warning."""
    from gravturn.model import cos_sin_deg
    from gravturn.series.liftoff import gamma_star
    v, g = PAPER.vehicle, PAPER.environment.g
    cae, sae = cos_sin_deg(v.alpha_deg + v.eps_deg)
    lo = 2.0 * v.m0 * g / math.sqrt(cae * cae + 4.0 * sae * sae)
    assert abs(gamma_star(lo, v.m0, g, cae, sae)[1] - 1.0) < 1e-9
    res = _sweep_equals_simulate(PAPER, {"vehicle.thrust": [lo, lo * (1 + 1e-6),
                                                            lo * (1 - 1e-6)]})
    assert str(res.status[0]) == "invalid_input"
    assert all("near resonance" in res.messages[i] for i in (1, 2))
