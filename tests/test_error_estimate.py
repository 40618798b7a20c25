"""The tolerance means what it says: the true burn-out error is within 10x of tol.

The truth is the 30-digit burn-out state of shared/reference/vectors.json (cases A and B) and a
tight independent integration for two more vehicles.
"""

import pytest

import gravturn as gt

import truth
from vehicles import REGULAR

TOLS = [1e-6, 1e-8, 1e-10, 1e-12, 1e-14]


def _cases():
    for ref in (truth.CASE_A, truth.CASE_B):
        kw = {k: v for k, v in ref.items() if k != "burnout"}
        yield truth.case_dict(**kw), ref["burnout"]
    for name in ("thrust_vector_eps", "upper_stage_60km"):
        d = REGULAR[name]
        yield d, truth.integrate(d)[1]


CASES = list(_cases())


@pytest.mark.parametrize("method", ["III", "I", "II"])
@pytest.mark.parametrize("tol", TOLS)
@pytest.mark.parametrize("k", range(len(CASES)))
def test_true_error_within_10x_of_tol(k, tol, method):
    d, y_true = CASES[k]
    traj = gt.simulate(gt.case_from_dict(d), method, tol=tol)
    err = truth.rel_err(traj.burnout.as_array(), y_true)
    floor = 3e-13 if k >= 2 else 0.0  # the scipy truth of the last two cases: good to ~2e-13
    assert err <= 10 * tol + floor
    if tol >= 1e-12:  # above the rounding floor the error is not far below tol either
        assert err >= tol / 100
    # the reported estimate does not understate the error (where the truth can tell)
    if err > 10 * floor:
        assert traj.error_estimate >= err
