"""Messages that point to the method that works (issue 13)."""

import pytest

import gravturn as gt

import truth


def test_nonfinite_of_methods_i_and_ii_says_the_variables_overflow_and_suggests_iii():
    """Launched at 1e5 m/s into a 1 m scale height, eta = exp(z/ell) overflows within a few
    ms: methods I and II stop NONFINITE; method III reaches burn-out, as DOP853 does."""
    over = dict(speed=1e5, scale_height=1.0, alpha_deg=2.0)
    d = truth.case_dict(**over)
    t_end, y_end, impacted, _ = truth.integrate(d)
    assert not impacted and t_end == pytest.approx(truth.burn_time(d))
    case = gt.case_from_dict(d)
    iii = gt.simulate(case, "III", tol=1e-12)
    assert iii.status is gt.Status.BURNOUT
    assert truth.rel_err(iii.burnout.as_array(), y_end) <= 1e-9
    for method, var in (("I", "eta"), ("II", "xi")):
        traj = gt.simulate(case, method, tol=1e-12)
        assert traj.status is gt.Status.NONFINITE
        msg = traj.message
        assert "overflow" in msg and var in msg and "method III" in msg, msg
        assert "\n" not in msg
    assert "method III" not in iii.message
