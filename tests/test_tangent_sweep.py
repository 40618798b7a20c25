"""The tangent sweep (gravturn.series.tangents) at its edges, and the arguments gt.sensitivity
remembers: what the end-to-end sensitivity tests (against independent truths) do not reach."""

from __future__ import annotations

import numpy as np
import pytest

import gravturn as gt
from gravturn.errors import InputError
from gravturn.prepared import fly_prepared, prepare
from gravturn.sensitivities.tangent_flight import params_of, with_tangents
from gravturn.series.kernels import arc_code, column_kernel_address
from gravturn.series.tangents import tangent_sweep


def _setup(ncol):
    run = prepare(gt.preset("paper-regular"), "III", 1e-9, 10_000)
    code = arc_code(run.code, run.prm)
    seeds = np.zeros((ncol, len(params_of(code))))
    seeds[:, params_of(code)["T"]] = 1.0
    return run, column_kernel_address(code, run.order), with_tangents(run.prm, seeds)


def test_no_segment_leaves_the_start_tangents():
    run, k, prm = _setup(2)
    y0 = np.concatenate((run.y_a, [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0]))
    B = fly_prepared(run)[2]
    TB, yT = tangent_sweep(k, B, 0, y0, prm, run.order)
    assert TB.shape[0] == 0
    np.testing.assert_array_equal(yT, y0[4:])


def test_a_state_of_another_column_count_is_refused():
    run, k, prm = _setup(2)  # the table says 2 columns: 12 rows
    flown = fly_prepared(run)
    with pytest.raises(ValueError, match="4 per tangent column"):
        tangent_sweep(k, flown[2], flown[1], np.zeros(8), prm, run.order)
    with pytest.raises(ValueError, match="4 per tangent column"):  # no table at all
        tangent_sweep(k, flown[2], flown[1], np.zeros(4), run.prm, run.order)


def test_a_remembered_argument_check_still_refuses_what_it_refused():
    case = gt.preset("paper-regular")
    gt.sensitivity(case, "vehicle.thrust", order=1, tol=1e-9)
    for bad in (dict(order=True), dict(tol=True)):  # (refused when new: refused after 1)
        with pytest.raises(InputError):
            gt.sensitivity(case, "vehicle.thrust", **{"tol": 1e-9, "order": 1, **bad})
    with pytest.raises(InputError):
        gt.sensitivity(case, "vehicle.thrust", events=np.zeros(2))


def _env_case(env, gamma_deg):
    d = gt.case_to_dict(gt.preset("paper-regular"))
    d["launch"]["gamma_deg"] = gamma_deg
    if env != "flat":
        d["environment"] = {"earth": "round", "rotation_rate": 7.2921159e-5}
    if env == "us76":
        d["environment"]["atmosphere"] = "us76"
    return gt.case_from_dict(d)


@pytest.mark.parametrize("env", ["flat", "round", "us76"])
@pytest.mark.parametrize("gamma_deg", [83.0, 40.0], ids=["burn-out", "ground"])
def test_the_one_call_flight_is_the_plain_flight_and_the_general_path(monkeypatch, env,
                                                                       gamma_deg):
    """gt.sensitivity's one-call path (the state and its tangent columns in one step loop)
    against the plain flight (gt.simulate: the same steps, the same end) and the general
    path (taken for a recorded event the flight never reaches: the tangents swept over the
    plain flight's stored segments, or its arcs in the standard atmosphere) -- the same
    derivatives to rounding (the end of a step is summed by powers in the one and by
    Horner in the other)."""
    case = _env_case(env, gamma_deg)
    keys = ("vehicle.thrust", "vehicle.cd", "launch.gamma_deg", "vehicle.mass_flow",
            "environment.scale_height" if env != "us76" else "vehicle.area", "launch.speed")
    plain = gt.simulate(case, tol=1e-12)
    assert plain.status is (gt.Status.BURNOUT if gamma_deg > 80 else gt.Status.GROUND_IMPACT)
    never = gt.Event(kind="altitude", value=1e7, name="never")
    import gravturn.sensitivities as sens
    lean = []
    real = sens.lean_tangents
    monkeypatch.setattr(sens, "lean_tangents", lambda *a: lean.append(1) or real(*a))
    for n in (1, 2, 6):
        res = gt.sensitivity(case, keys[:n], tol=1e-12)
        assert len(lean) == 1  # (the one-call path flew it)
        assert res.trajectory.n_steps == plain.n_steps
        np.testing.assert_array_equal(np.array(res.trajectory.end), np.array(plain.end))
        general = gt.sensitivity(case, keys[:n], tol=1e-12, events=(never,))
        assert len(lean) == 1  # (and not the general path)
        lean.clear()
        assert [name for name, _ in general.events] == [name for name, _ in res.events]
        # (element by element: each row to rounding of itself, a floor of its key's column)
        jac = general.jacobian
        floor = 1e-15 * np.max(np.abs(jac), axis=0)
        assert np.all(np.abs(res.jacobian - jac) <= 1e-12 * np.abs(jac) + floor), (env, n)


def _lean_call(case, keys):
    """The arguments of lean_tangents for ``keys`` of ``case`` (tol 1e-10), as
    gt.sensitivity makes them."""
    from gravturn.sensitivities.endpoint import tangent_plan
    from gravturn.sensitivities.keys import chain_of, check_wrt
    run = prepare(case, "III", 1e-10, 100_000)
    tp, motion = tangent_plan(run, chain_of(case, *check_wrt(case, keys)))
    return [(run.kernel, tp.kernel), run.code, run.job, run.events, (tp.prm, tp.y0),
            np.vstack(motion[:4])]


def test_the_one_call_flight_refuses_a_state_of_another_column_count():
    from gravturn.series.tangents import lean_tangents
    call = _lean_call(gt.preset("paper-regular"), ("vehicle.thrust", "vehicle.cd"))
    prm_t, y0 = call[4]
    call[4] = (prm_t, y0[:8].copy())  # (the table says 2 columns: 12 rows)
    with pytest.raises(ValueError, match="4 per tangent column"):
        lean_tangents(*call)


def test_a_tangent_that_is_not_finite_takes_the_general_path(monkeypatch):
    """A tangent column that overflows ends the one-call loop (its finiteness checks read
    every row), not the plain flight: gt.sensitivity then takes the general path, whose
    answer is the flight's (here the one-call loop is given an overflowing start tangent)."""
    import gravturn.sensitivities as sens
    from gravturn.layout import NONFINITE
    real = sens.lean_tangents

    def overflowing(*call):
        prm_t, y0 = call[4]
        y0 = y0.copy()
        y0[4 + 2] = 1e300  # (the first column's u)
        out = real(*call[:4], (prm_t, y0), call[5])
        assert out[0] == NONFINITE  # (the loop ended)
        ended.append(out[1])
        return out
    ended = []
    case = gt.preset("paper-regular")
    want = gt.sensitivity(case, ("vehicle.thrust", "vehicle.cd"), tol=1e-12)
    monkeypatch.setattr(sens, "lean_tangents", overflowing)
    got = gt.sensitivity(case, ("vehicle.thrust", "vehicle.cd"), tol=1e-12)
    assert ended and got.status is gt.Status.BURNOUT
    assert got.trajectory.n_steps == want.trajectory.n_steps > ended[0]
    floor = 1e-15 * np.max(np.abs(want.jacobian), axis=0)
    assert np.all(np.abs(got.jacobian - want.jacobian) <= 1e-12 * np.abs(want.jacobian) + floor)
