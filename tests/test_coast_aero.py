"""A coast's own aerodynamics (issue 16): [[stage]] coast_area, coast_cd, coast_cl,
coast_alpha_deg; by default a coast flies with the burned-out stage's area, cd, cl and its
vehicle table's alpha_deg.

Truth: the coast integrated by scipy's DOP853 (rtol 1e-13) from the stage's burn-out state, with
the equations of motion (eq1_truth.rhs (eq (1) by hand)) and the coast's parameters packed here."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import gravturn as gt
from gravturn.dynamics import Aerodynamics, ArcEngine, pack_arc
from eq1_truth import rhs
from gravturn.errors import InputError

ROOT = Path(__file__).resolve().parent.parent
TEXT = (ROOT / "examples" / "two_stage.toml").read_text()
COAST = "coast_time = 5.0          # s before the second stage ignites"


def _case(extra: str) -> gt.Case:
    assert COAST in TEXT
    return gt.loads_case(TEXT.replace(COAST, "coast_time = 40.0\n" + extra))


def _coast_truth(traj, case, *, area, cd, cl, alpha_deg):
    coast = next(p for p in traj.phases if p.kind == "coast")
    b = coast.start
    st = case.stages[0]
    prm = pack_arc(case.environment, ArcEngine(0.0, 0.0, alpha_deg, st.vehicle.eps_deg),
                   Aerodynamics(area, cd, cl), m_start=b.mass, t_start=b.t,
                   x_ref=case.launch.x0, z_ref=case.launch.z0)

    def f(t, y):
        out = np.empty(4)
        rhs(t, y, prm, out)
        return out
    sol = solve_ivp(f, (b.t, coast.end.t), [b.x, b.z, b.u, b.w], method="DOP853", rtol=1e-13,
                    atol=1e-9)
    return coast, sol.y[:, -1]


@pytest.mark.parametrize("method", ["III", "numeric"])
def test_a_coast_flies_its_own_aerodynamics(method):
    case = _case("coast_area = 12.0\ncoast_cd = 1.2\ncoast_cl = 0.3\ncoast_alpha_deg = 10.0\n")
    traj = gt.simulate(case, method)
    coast, truth = _coast_truth(traj, case, area=12.0, cd=1.2, cl=0.3, alpha_deg=10.0)
    got = np.array([coast.end.x, coast.end.z, coast.end.u, coast.end.w])
    assert np.allclose(got, truth, rtol=1e-9, atol=1e-6), got - truth
    # and it is not the stage's own aerodynamics
    _, own = _coast_truth(traj, case, area=4.9, cd=0.3, cl=0.0, alpha_deg=0.0)
    assert abs(own[2] - truth[2]) > 1e-3


def test_by_default_a_coast_keeps_the_stages_aerodynamics():
    case = _case("")
    traj = gt.simulate(case)
    v = case.stages[0].vehicle
    coast, truth = _coast_truth(traj, case, area=v.area, cd=v.cd, cl=v.cl, alpha_deg=v.alpha_deg)
    got = np.array([coast.end.x, coast.end.z, coast.end.u, coast.end.w])
    assert np.allclose(got, truth, rtol=1e-9, atol=1e-6)
    assert case.stages[0].coast_aerodynamics() == {"area": v.area, "cd": v.cd, "cl": v.cl,
                                                   "alpha_deg": v.alpha_deg, "eps_deg": v.eps_deg}


def test_coast_keys_round_trip_and_are_validated():
    case = _case("coast_cd = 0.8\n")
    back = gt.loads_case(gt.dumps_toml(case))
    assert back.stages[0].coast_cd == 0.8 and back.stages[0].coast_area is None
    assert gt.case_from_dict(gt.case_to_dict(case)) == case
    with pytest.raises(InputError, match=r"stage\.1\.coast_cd"):
        _case("coast_cd = -1.0\n")
    with pytest.raises(InputError, match=r"stage\.1\.coast_alpha_deg"):
        _case("coast_alpha_deg = 95.0\n")
