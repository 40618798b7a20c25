"""Second derivatives (``gt.sensitivity(..., order=2)``) of flights of several arcs -- stages
of constant engines and the coasts between or after them, the flat and the round, rotating
earth -- against truth that shares none of their derivation:

- on a flat earth, the independent variational integration of tests/test_sensitivity_stages.py
  (eq (1) of every arc written in sympy in the case keys, each ignition time and later
  stage's m0 in the keys, state and sensitivities by DOP853 at rtol 1e-13 with the saltation
  at every switching time, the end's motion by its own formulas) differentiated once more by
  central differences in each key, Richardson-extrapolated (error O(h^4));
- on a round, rotating earth, mixed central differences (Richardson-extrapolated) of the end
  of the independent Cartesian inertial integration of tests/test_round_earth.py (DOP853,
  rtol 1e-13), the orbit quantities too;

both to 1e-5 relative (the issue's bound; floor: 1e-7 of the entry's natural size), the first
derivatives of order 2 equal to order 1's to 1e-9; and gt.covariance(order=2), the command and
the refusals that stay.
"""

from __future__ import annotations

import copy
import functools
import json

import numpy as np
import pytest

import gravturn as gt
import test_sensitivity_stages as stages
from gravturn.cli import main
from gravturn.sensitivities.stage_keys import point_of
from test_round_earth import OMEGA, _truth
from test_sensitivity_stages import COASTER, FALL, QUANTITIES, _flat, _scale
from mixed_differences import mixed_difference

ENV = dict(g=9.80665, rho0=1.2, scale_height=8000.0)

#: Two stages and a coast between them, burn-out of stage 2 near 250 km.
TWO = dict(name="two", environment=ENV,
           launch=dict(t0=2.0, x0=50.0, z0=100.0, speed=80.0, gamma_deg=82.0),
           stage=[dict(m0=40000.0, thrust=8.0e5, mass_flow=250.0, propellant_mass=25000.0,
                       area=3.0, cd=0.3, cl=0.05, alpha_deg=1.0, eps_deg=0.5,
                       jettison_mass=3000.0, coast_time=5.0),
                  dict(thrust=1.5e5, mass_flow=50.0, propellant_mass=8000.0, area=2.0,
                       cd=0.27, cl=0.03, alpha_deg=-0.5, eps_deg=0.3)])

#: Two stages and a coast on a round, rotating earth: a suborbital end (energy < 0, an
#: eccentric orbit: every orbit row has derivatives).
ROUND2 = dict(name="round two", environment=dict(earth="round", rotation_rate=OMEGA,
                                                 rho0=1.225, scale_height=8400.0),
              launch=dict(x0=0.0, z0=10.0, speed=70.0, gamma_deg=86.0),
              stage=[dict(m0=1.1e5, thrust=1.7e6, mass_flow=560.0, propellant_mass=8.0e4,
                          area=4.5, cd=0.3, cl=0.02, alpha_deg=0.5, eps_deg=0.2,
                          jettison_mass=7.0e3, coast_time=6.0),
                     dict(thrust=2.4e5, mass_flow=75.0, propellant_mass=1.5e4, area=4.5,
                          cd=0.28, cl=0.1, alpha_deg=1.0)])

FAST_KEYS = ("stage.1.thrust", "stage.2.mass_flow", "stage.2.propellant_mass")
MANY_KEYS = ("launch.gamma_deg", "launch.speed", "launch.z0", "launch.x0", "stage.1.m0",
             "stage.1.thrust", "stage.1.mass_flow", "stage.1.propellant_mass", "stage.1.cd",
             "stage.1.alpha_deg", "stage.1.eps_deg", "stage.1.area", "stage.1.jettison_mass",
             "stage.1.coast_time", "stage.2.thrust", "stage.2.cl", "stage.2.alpha_deg",
             "environment.g", "environment.rho0", "environment.scale_height")
FALL_KEYS = ("launch.w0", "stage.1.thrust", "stage.1.coast_time", "stage.2.mass_flow",
             "stage.2.propellant_mass", "stage.2.cl", "environment.scale_height")
COASTER_KEYS = ("launch.gamma_deg", "stage.1.mass_flow", "stage.1.propellant_mass",
                "stage.1.coast_time", "stage.1.coast_alpha_deg", "stage.1.cd",
                "stage.1.area", "environment.rho0")


# ---- the flat earth: differences of the independent first derivatives --------------------------

def _changed(d: dict, key: str, value: float) -> dict:
    """Case dict ``d`` with ``key`` (``section.name`` or ``stage.K.name``) set to ``value``."""
    out = copy.deepcopy(d)
    section, _, name = key.rpartition(".")
    if section.startswith("stage."):
        out["stage"][int(section[6:]) - 1][name] = value
    else:
        out[section][name] = value
    return out


def _first(d: dict, keys: tuple, key: str, value: float) -> np.ndarray:
    """The independent first derivatives (``stages.reference``) of ``d`` with ``key`` at
    ``value``: the sympy system of ``d``'s arcs (the same structure, in the key symbols)
    evaluated at the changed keys, not re-derived for every step."""
    built = stages.reference_system(json.dumps(d), keys)
    reference_system = stages.reference_system
    stages.reference_system = lambda text, k: built
    try:
        return stages.reference(_changed(d, key, value), keys)[1]
    finally:
        stages.reference_system = reference_system


@functools.lru_cache(maxsize=None)
def _truth_hessian(text: str, keys: tuple, rel_h: float = 1e-3) -> np.ndarray:
    """``H[q, a, b] = d/dk_b (dq/dk_a)`` by central differences of the independent first
    derivatives at steps ``h`` and ``h/2``, Richardson-extrapolated."""
    d = json.loads(text)
    flat = _flat(d)
    H = np.zeros((len(QUANTITIES), len(keys), len(keys)))
    for b, kb in enumerate(keys):
        x0 = flat[kb]
        h = rel_h * max(abs(x0), 1.0)

        def D(step):
            return (_first(d, keys, kb, x0 + step) - _first(d, keys, kb, x0 - step)) / (2 * step)
        H[:, :, b] = (4.0 * D(0.5 * h) - D(h)) / 3.0
    return H


def _misses(got: np.ndarray, want: np.ndarray, d: dict, keys: tuple, values) -> list:
    """The entries of the Hessian ``got`` off ``want`` by more than 1e-5 relative plus 1e-7 of
    the entry's natural size (the quantity's over the two keys')."""
    flat = _flat(d)
    kscale = np.array([max(abs(flat[k]), 1.0) for k in keys])
    floor = 1e-7 * _scale(values, d, keys)[:, :, None] / kscale[None, None, :]
    bad = np.abs(got - want) > 1e-5 * np.abs(want) + floor
    return [(QUANTITIES[i], keys[a], keys[b], got[i, a, b], want[i, a, b])
            for i, a, b in zip(*np.nonzero(bad))]


def _check_flat(d: dict, keys: tuple, status: gt.Status) -> gt.SensitivityResult:
    case = gt.case_from_dict(d)
    res = gt.sensitivity(case, list(keys), tol=1e-12, order=2)
    values, jac, hit = stages.reference(d, keys)
    assert res.status is status and hit == (status is gt.Status.GROUND_IMPACT)
    assert res.hessian.shape == (len(QUANTITIES), len(keys), len(keys))
    np.testing.assert_array_equal(res.hessian, res.hessian.transpose(0, 2, 1))
    # the first derivatives of order 2: order 1's, and the independent ones
    floor = 1e-9 * _scale(values, d, keys)
    first = gt.sensitivity(case, list(keys), tol=1e-12).jacobian
    assert np.all(np.abs(res.jacobian - first) <= 1e-9 * np.abs(first) + floor)
    assert stages._misses(res.jacobian, jac, floor, keys) == []
    assert _misses(res.hessian, _truth_hessian(json.dumps(d), keys), d, keys, values) == []
    return res


def test_two_stages_and_a_coast_equal_differences_of_an_independent_integration():
    res = _check_flat(TWO, FAST_KEYS, gt.Status.BURNOUT)
    # (the burn time m_p/c of the last stage: t_cc = 2 m_p/c^3, t_{c m_p} = -1/c^2 exactly)
    assert res.d2("t", "stage.2.mass_flow", "stage.2.mass_flow") == \
        pytest.approx(2.0 * 8000.0 / 50.0 ** 3, rel=1e-12)
    assert res.d2("t", "stage.2.mass_flow", "stage.2.propellant_mass") == \
        pytest.approx(-1.0 / 50.0 ** 2, rel=1e-12)


def test_angle_keys_at_zero_angles_of_two_stages_equal_differences():
    """At a zero angle of attack and thrust angle (cl 0) the packing's A, cos and sin of
    alpha + eps have no first derivative along the angles but a second (-A, -cos, -sin): the
    kernel carries them all the same (before, the flight of several arcs stopped with a
    KeyError), and the second derivatives equal the independent differences."""
    d = copy.deepcopy(TWO)
    for st in d["stage"]:
        st.update(alpha_deg=0.0, eps_deg=0.0, cl=0.0)
    _check_flat(d, ("stage.2.alpha_deg", "stage.1.eps_deg"), gt.Status.BURNOUT)


@pytest.mark.slow
@pytest.mark.parametrize("d, keys, status", [
    (TWO, MANY_KEYS, gt.Status.BURNOUT),
    (FALL, FALL_KEYS, gt.Status.GROUND_IMPACT),
    (COASTER, COASTER_KEYS, gt.Status.BURNOUT),
], ids=["every-kind-of-key", "ground-in-the-last-stage", "final-coast"])
def test_second_derivatives_of_flights_of_arcs(d, keys, status):
    res = _check_flat(d, keys, status)
    if status is gt.Status.GROUND_IMPACT:  # the altitude stays 0 at the moved end
        assert not res.hessian[QUANTITIES.index("z")].any()


# ---- the round, rotating earth: mixed differences of the independent end -----------------------

ROWS = ("t", "x", "z", "speed", "gamma_deg", "speed_inertial", "gamma_inertial_deg",
        "apoapsis_alt", "periapsis_alt", "energy")


#: The relative steps of the differences where the default's (2e-3) is not the best
#: compromise of the truncation (O(h^4)) and the integration's noise (over h^2).
STEPS = {"launch.gamma_deg": 5e-4, "stage.1.thrust": 5e-4, "environment.mu": 1e-3,
         "stage.2.alpha_deg": 2e-2, "environment.rotation_rate": 4e-3,
         "stage.1.coast_time": 4e-3, "environment.scale_height": 4e-3,
         "stage.1.propellant_mass": 4e-3, "stage.1.cd": 4e-3, "stage.2.mass_flow": 4e-3}


def _mixed(case: gt.Case, a: tuple, b: tuple, steps: dict) -> np.ndarray:
    """``d2(row)/da db`` of the independent end by the four-point mixed difference at steps
    ``h`` and ``h/2`` (``h``: ``steps[key]``, else 2e-3, of the key's value),
    Richardson-extrapolated (``a``, ``b``: ``(key, value)``; one key twice: the three-point
    second difference); a later stage's m0 follows the stage before (``point_of``)."""
    (ka, va), (kb, vb) = a, b
    ha, hb = steps.get(ka, 2e-3) * abs(va), steps.get(kb, 2e-3) * abs(vb)

    def end(da, db):
        keys, vals = ([ka], [va + da + db]) if ka == kb else ([ka, kb], [va + da, vb + db])
        t = _truth(point_of(case, keys, vals))
        return np.array([t[q] for q in ROWS])

    return mixed_difference(end, ha, hb, ka == kb)


def _check_round(keys: tuple, pairs: list, steps: dict) -> None:
    case = gt.case_from_dict(ROUND2)
    res = gt.sensitivity(case, list(keys), order=2, tol=1e-12)
    assert res.status is gt.Status.BURNOUT and res.value("energy") < 0.0
    first = gt.sensitivity(case, list(keys), tol=1e-12).jacobian
    values = np.abs(np.asarray(res.values))
    env = {k: v for k, v in ROUND2["environment"].items() if k != "earth"}
    flat = _flat(dict(ROUND2, environment=env)) | {"environment.mu": case.environment.mu}
    size = np.maximum(values, 1.0)[:, None] / np.array([abs(flat[k]) for k in keys])[None, :]
    assert np.all(np.abs(res.jacobian - first) <= 1e-9 * np.abs(first) + 1e-9 * size)
    for ka, kb in pairs:
        a, b = (ka, flat[ka]), (kb, flat[kb])
        got = np.array([res.d2(q, ka, kb) for q in ROWS])
        want = _mixed(case, a, b, steps)
        floor = 1e-7 * np.abs(np.array([res.value(q) for q in ROWS])) / (abs(a[1]) * abs(b[1]))
        assert np.all(np.abs(got - want) <= 1e-5 * np.abs(want) + floor), (ka, kb, got, want)


def test_two_stages_on_a_round_rotating_earth_equal_mixed_differences():
    _check_round(("stage.2.thrust", "environment.mu"),
                 [("stage.2.thrust", "environment.mu"), ("environment.mu", "environment.mu"),
                  ("stage.2.thrust", "stage.2.thrust")], {})


@pytest.mark.slow
def test_every_kind_of_key_on_a_round_rotating_earth():
    keys = ("launch.gamma_deg", "stage.1.thrust", "stage.1.propellant_mass", "stage.1.cd",
            "stage.1.coast_time", "stage.2.mass_flow", "stage.2.alpha_deg", "environment.mu",
            "environment.rotation_rate", "environment.scale_height")
    _check_round(keys, [("stage.1.thrust", "launch.gamma_deg"),
                        ("launch.gamma_deg", "launch.gamma_deg"),
                        ("stage.1.propellant_mass", "stage.1.cd"),
                        ("stage.1.coast_time", "environment.scale_height"),
                        ("stage.2.mass_flow", "stage.2.mass_flow"),
                        ("stage.2.alpha_deg", "stage.2.alpha_deg"),
                        ("environment.mu", "stage.1.thrust"),
                        ("environment.rotation_rate", "stage.2.alpha_deg")], STEPS)


# ---- covariance, the command, the refusals that stay ------------------------------------------

def test_second_order_covariance_of_two_stages_shifts_the_mean_by_the_hessian_term():
    sig = np.array([4.0e3, 0.4, 40.0])  # (the uniform dispersion's standard deviation)
    disp = {"stage.1.thrust": ("normal", sig[0]), "stage.2.mass_flow": ("normal", sig[1]),
            "stage.2.propellant_mass": ("uniform", 8000.0 - sig[2] * 3 ** 0.5,
                                        8000.0 + sig[2] * 3 ** 0.5)}
    case = gt.case_from_dict(TWO)
    lin, quad = gt.covariance(case, disp), gt.covariance(case, disp, order=2)
    assert quad.sensitivity.order == 2 and quad.to_dict()["settings"]["order"] == 2
    values = np.asarray(quad.sensitivity.values)
    term = 0.5 * np.einsum("qjj,j->q", np.asarray(quad.sensitivity.hessian), sig ** 2)
    # (to the rounding of the mean's sum)
    assert np.all(np.abs(quad.mean - values - term) <= 1e-12 * np.abs(term)
                  + 4e-16 * np.abs(values)), (quad.mean - values, term)
    # the independent Hessian's term (the keys at their nominal values)
    want = 0.5 * np.einsum("qjj,j->q", _truth_hessian(json.dumps(TWO), FAST_KEYS), sig ** 2)
    assert np.all(np.abs(quad.mean - values - want) <= 1e-5 * np.abs(want)
                  + 1e-9 * np.maximum(np.abs(values), 1.0)), (quad.mean - values, want)


def test_the_command_on_a_case_file_of_two_stages(tmp_path, capsys):
    path = tmp_path / "two.toml"
    path.write_text(gt.dumps_toml(gt.case_from_dict(TWO)))
    args = ["sensitivity", str(path), "--wrt", "stage.1.thrust", "--wrt", "stage.2.mass_flow",
            "--wrt", "stage.2.propellant_mass", "--order", "2"]
    assert main(args + ["--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    res = gt.sensitivity(gt.case_from_dict(TWO), list(FAST_KEYS), order=2)
    assert doc["hessian"]["z"]["stage.1.thrust"]["stage.2.mass_flow"] == \
        res.d2("z", "stage.1.thrust", "stage.2.mass_flow")
    assert np.array_equal(gt.rerun(doc).hessian, res.hessian)
    assert main(args) == 0
    assert "second derivatives" in capsys.readouterr().out


def _kick() -> gt.Case:
    d = copy.deepcopy(TWO)
    d["launch"] = dict(kick_speed=60.0, kick_deg=2.0)
    return gt.case_from_dict(d)


# (events are covered since: test_sensitivity_second_events.py; by the numeric reference too:
# test_sensitivity_numeric_second.py, in the standard atmosphere too,
# test_sensitivity_second_us76.py; a kick was refused by the numeric reference, naming the
# order: it takes it since, checked against the lift-off truth in
# test_sensitivity_second_liftoff.py)
def test_the_numeric_reference_after_a_kick_agrees_with_method_iii():
    keys = ["stage.2.thrust", "launch.kick_deg", "stage.1.mass_flow"]
    iii = gt.sensitivity(_kick(), keys, order=2)
    num = gt.sensitivity(_kick(), keys, order=2, method="numeric")
    assert num.status is iii.status is gt.Status.BURNOUT
    scale = np.abs(iii.hessian).max(axis=(1, 2), keepdims=True) + 1e-300
    assert np.all(np.abs(num.hessian - iii.hessian) <= 1e-8 * scale)
