"""gt.sensitivity(..., order=2) of flights that start from rest along gamma* (method III and
the numeric reference), against the independent flight of tests/test_sensitivity_rest.py
(its own power series from rest by a root finder on eq (1)'s orders, then DOP853 at rtol
1e-13: none of gravturn's recurrence, jets, kernels or variational equations):
Richardson-extrapolated mixed central
second differences of that flight,

    H_aa = [F(+a) - 2 F + F(-a)]/h_a^2,
    H_ab = [F(+a +b) - F(+a -b) - F(-a +b) + F(-a -b)]/(4 h_a h_b),

at steps ``h`` and ``h/2`` combined as ``(4 D(h/2) - D(h))/3``: 1e-4 of the value for
thrust, mass and gravity (as in that file: their exponent lambda = 0.958 is near 1), 1 m or
s for the launch's, 1e-2 for the others (that file's 1e-3 for the angles leaves the truth's
integration noise over h^2 at 1e-5 of their entries on two stages; 1e-2, 3e-7).  A Hessian entry is right
within 1e-5 of itself or 1e-7 of its natural size (the quantity's value, at least 1, over the
two keys' values); the first derivatives of order 2 are order 1's to 1e-9.
"""

from __future__ import annotations

import numpy as np
import pytest

import gravturn as gt
import test_sensitivity_rest as rest
from gravturn.sensitivities.stage_keys import point_of
from refusals import assert_refused

QUANTITIES = rest.QUANTITIES


def _step(key: str, value: float) -> float:
    r = 1e-4 if key in rest._FINE else 1e-2
    return 1.0 if key.startswith("launch.") else r * abs(value) if value else r


def _truth_hessian(case: gt.Case, keys: dict, s_a: float, at="end", level=None) -> np.ndarray:
    """``(8, k, k)``: the second differences of the truth's ``at`` row (module docstring):
    ``"end"`` the flight's end, or an altitude ``level``'s first crossing (the end of a
    flight that a terminal event there ends)."""
    names, values = list(keys), np.array(list(keys.values()), dtype=float)
    m_ref = case.stages[0].vehicle.m0  # (the differences of the mass without its rounding)
    levels = () if level is None else (level,)

    def F(dv):
        return rest._truth(point_of(case, names, list(values + dv)), s_a, levels, m_ref)[at]
    n, h0 = len(names), np.array([_step(k, v) for k, v in keys.items()])
    F0 = F(np.zeros(n))

    def D(h):
        H = np.zeros((len(QUANTITIES), n, n))
        for a in range(n):
            ea = np.eye(n)[a] * h[a]
            H[:, a, a] = (F(ea) - 2.0 * F0 + F(-ea)) / h[a] ** 2
            for b in range(a + 1, n):
                eb = np.eye(n)[b] * h[b]
                H[:, a, b] = H[:, b, a] = (F(ea + eb) - F(ea - eb) - F(eb - ea)
                                           + F(-ea - eb)) / (4.0 * h[a] * h[b])
        return H
    return (4.0 * D(0.5 * h0) - D(h0)) / 3.0


def _check(case: gt.Case, keys: dict, s_a: float, level=None, terminal=False) -> float:
    """Order 2 of ``case`` along ``keys`` by method III and by the numeric reference against
    the truth (module docstring), at its end (a terminal altitude event at ``level``:
    there); the worst error in allowances."""
    events = [] if level is None else [gt.Event(kind="altitude", value=level,
                                                terminal=terminal)]
    want = _truth_hessian(case, keys, s_a, level if terminal else "end", level)
    return max(_one_method(case, keys, events, want, method, terminal)
               for method in ("III", "numeric"))


def _one_method(case: gt.Case, keys: dict, events: list, want: np.ndarray, method: str,
                terminal: bool) -> float:
    r2 = gt.sensitivity(case, list(keys), method=method, tol=1e-12, order=2, events=events)
    r1 = gt.sensitivity(case, list(keys), method=method, tol=1e-12, events=events)
    assert r2.trajectory.method == method
    scale1 = np.abs(r1.jacobian).max(axis=0, keepdims=True)
    assert np.all(np.abs(r2.jacobian - r1.jacobian) <= 1e-9 * (np.abs(r1.jacobian) + scale1))
    got = r2.hessian[[r2.quantities.index(q) for q in QUANTITIES]]
    terminal = terminal or r2.trajectory.status is gt.Status.GROUND_IMPACT
    if terminal:  # (the altitude held there: exactly 0; the truth's differences, rounding)
        assert not np.any(got[QUANTITIES.index("z")])
        got, want = np.delete(got, QUANTITIES.index("z"), 0), \
            np.delete(want, QUANTITIES.index("z"), 0)
    # (the entry's natural size: the quantity's value over the two keys')
    kscale = np.array([abs(v) or 1.0 for v in keys.values()])
    values = np.maximum(np.abs(np.array([r2.value(q) for q in QUANTITIES])), 1.0)
    if terminal:
        values = np.delete(values, QUANTITIES.index("z"))
    natural = values[:, None, None] / np.multiply.outer(kscale, kscale)
    units = np.abs(got - want) / (1e-5 * np.abs(want) + 1e-7 * natural)
    bad = np.argwhere(units > 1.0)
    assert not bad.size, [(method, i, a, b, got[i, a, b], want[i, a, b]) for i, a, b in bad]
    return float(units.max())


def test_the_paper_case_from_rest_at_second_order():
    case = gt.load_case("examples/paper.toml")
    keys = {k: rest.PAPER_KEYS[k] for k in ("vehicle.thrust", "vehicle.cd")}
    assert _check(case, keys, 5.0) <= 1.0


@pytest.mark.slow
def test_the_paper_case_from_rest_at_second_order_in_more_keys():
    case = gt.load_case("examples/paper.toml")
    keys = {k: rest.PAPER_KEYS[k] for k in (
        "vehicle.thrust", "vehicle.m0", "environment.g", "vehicle.alpha_deg",
        "vehicle.eps_deg", "vehicle.mass_flow", "vehicle.propellant_mass", "vehicle.cl",
        "environment.rho0", "environment.scale_height", "launch.x0")}
    assert _check(case, keys, 5.0) <= 1.0


@pytest.mark.slow
@pytest.mark.parametrize("level", [200.0, 2.0e4], ids=["on-the-rest-segment", "free"])
def test_a_terminal_event_from_rest_at_second_order(level):
    # (200 m is crossed at t = 6.2 s, on the rest segment (to 8.7 s); 20 km in free flight)
    case = gt.load_case("examples/paper.toml")
    # (the keys of gamma* and lambda: the air's move the flight at 200 m too little for
    # mixed differences of the truth -- theirs at the end, in the test before)
    keys = {k: rest.PAPER_KEYS[k] for k in ("vehicle.thrust", "vehicle.m0",
                                              "vehicle.alpha_deg", "vehicle.eps_deg")}
    assert _check(case, keys, 5.0, level, terminal=True) <= 1.0


@pytest.mark.slow
def test_two_stages_with_a_coast_from_rest_at_second_order():
    keys = {k: rest.TWO_STAGE_KEYS[k] for k in (
        "stage.1.thrust", "stage.1.m0", "stage.1.alpha_deg", "stage.1.eps_deg",
        "stage.1.mass_flow", "stage.1.jettison_mass", "stage.1.coast_time",
        "stage.2.thrust", "environment.g", "launch.z0", "launch.t0")}
    assert _check(gt.case_from_dict(rest.TWO_STAGE), keys, 2.0) <= 1.0


@pytest.mark.slow
def test_a_flight_from_rest_to_the_ground_at_second_order():
    keys = {"stage.1.thrust": 19620.0, "stage.1.alpha_deg": 15.0, "stage.1.cd": 0.3,
            "stage.1.propellant_mass": 200.0, "launch.z0": 50.0}
    case = gt.case_from_dict(rest.HOP)
    assert gt.simulate(case).status is gt.Status.GROUND_IMPACT
    assert _check(case, keys, 1.0) <= 1.0


def test_second_derivatives_of_a_scheduled_start_from_rest_are_refused():
    stage = dict(rest.HOP["stage"][0], interpolate="step", pitch_angle="eps_deg",
                 pitch=[[5.0, 6.0]])
    case = gt.case_from_dict(dict(rest.HOP, stage=[stage]))
    assert gt.sensitivity(case, "stage.1.cd").jacobian.shape == (8, 1)  # (order 1 flies it)
    assert_refused(lambda: gt.sensitivity(case, "stage.1.cd", order=2), "order",
                   "start from rest")
