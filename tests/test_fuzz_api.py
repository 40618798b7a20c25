"""Fuzzing the public Python API: every call with arguments of the wrong type, out of range or
absurd either works or raises a :class:`gravturn.GravturnError` (one line naming the argument),
never a foreign exception (TypeError, AttributeError, OverflowError, numba's TypingError...).

Each test draws which arguments to spoil and with what (``WEIRD``: None, bools, strings, lists,
nested arrays, NaN, infinities, 10**400, 2**63, numpy scalars, complex numbers, datetime64,
masked arrays, objects) and keeps the others valid.  ``HYPOTHESIS_PROFILE=long`` runs ten times
more examples; the counts go into ``FUZZ_COUNT`` (printed with ``pytest -s``).
"""

from __future__ import annotations

import math
import os
import signal
from contextlib import contextmanager
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import gravturn as gt
from gravturn.errors import GravturnError

LONG = os.environ.get("HYPOTHESIS_PROFILE") == "long"
K = 10 if LONG else 1
FUZZ_COUNT: dict[str, int] = {}

#: The least a call may cost before it counts as unbounded (a value that should have been
#: refused, such as a step budget of 2**62 or a billion scan points).
CALL_SECONDS = 60


def _settings(n):
    return settings(max_examples=n * K, deadline=None, derandomize=True,
                    suppress_health_check=list(HealthCheck), database=None)


class _Obj:
    """An object of no type gravturn knows."""


WEIRD = [None, True, False, 0, 1, -1, 3, 2**31, 2**63, -(2**63), 10**400, 0.0, -0.0, 1e-300,
         5e-324, -1.0, 1e308, math.nan, math.inf, -math.inf, np.int64(7), np.float32(1e-3),
         np.float64(np.nan), 1 + 2j, "", " ", "III", "abc", "1e-9", "\n", "x" * 300, b"bytes",
         [], ["III"], [1.0, 2.0], (1,), {}, {"a": 1}, set(), np.ones((2, 2)), np.array([]),
         np.array([1.0, math.nan]), np.datetime64("2020-01-01"),
         np.ma.masked_array([1.0, 2.0], mask=[0, 1]), _Obj(), Path("/nonexistent/x"), object]

weird = st.sampled_from(WEIRD)


@contextmanager
def _bounded(what):
    """Fail a call that runs for more than CALL_SECONDS (an input that should be refused)."""
    def alarm(signum, frame):
        raise AssertionError(f"{what}: still running after {CALL_SECONDS} s")
    old = signal.signal(signal.SIGALRM, alarm)
    signal.alarm(CALL_SECONDS)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)


def _call(what, fn, /, *args, **kwargs):
    """Run fn; a GravturnError must be one line naming something; nothing else may escape."""
    name = what
    FUZZ_COUNT[name] = FUZZ_COUNT.get(name, 0) + 1
    with _bounded(name):
        try:
            return fn(*args, **kwargs)
        except GravturnError as e:
            msg = str(e)
            assert msg.strip() and "\n" not in msg.strip(), (name, args, kwargs, msg)
            assert len(msg) < 1000, (name, len(msg))
            return None


@pytest.fixture(scope="module", autouse=True)
def _in_scratch_dir(tmp_path_factory):
    """Run in a directory of its own: a spoiled path argument ("abc", "") must not write into
    the checkout."""
    old = os.getcwd()
    os.chdir(tmp_path_factory.mktemp("fuzz-api-cwd"))
    yield
    os.chdir(old)


@pytest.fixture(scope="module")
def case():
    return gt.preset("paper-regular")


def _spoil(draw, valid: dict, names=None) -> dict:
    """valid with a drawn subset of its keys replaced by weird values."""
    out = dict(valid)
    keys = list(valid) if names is None else names
    for k in draw(st.lists(st.sampled_from(keys), min_size=1, max_size=3, unique=True)):
        out[k] = draw(weird)
    return out


@_settings(600)
@given(st.data())
def test_fuzz_simulate(case, data):
    kw = _spoil(data.draw, {"method": "III", "tol": 1e-9, "max_steps": 2000, "t_end": 60.0,
                            "events": (), "throw": False})
    method = kw.pop("method")
    traj = _call("simulate", gt.simulate, case, method, **kw)
    if traj is not None:
        assert isinstance(traj, gt.Trajectory)
        t = data.draw(weird)
        _call("trajectory_call", traj, t)


@_settings(300)
@given(st.data())
def test_fuzz_case_objects(data):
    valid = {"m0": 7.77e5, "thrust": 1.555e7, "mass_flow": 2.029e3, "propellant_mass": 2.841e5,
             "area": 37.6, "cd": 0.15, "cl": 0.1, "alpha_deg": 2.0, "eps_deg": 0.0}
    veh = _call("Vehicle", gt.Vehicle, **_spoil(data.draw, valid))
    env = _call("Environment", gt.Environment,
                **_spoil(data.draw, {"g": 9.81, "rho0": 1.225, "scale_height": 2.6e4}))
    launch = _call("Launch", gt.Launch, **_spoil(data.draw, {"u0": 10.0, "w0": 40.0}))
    ev = _call("Event", gt.Event, **_spoil(data.draw, {"kind": "altitude", "value": 1e4,
                                                       "direction": "both", "terminal": False,
                                                       "name": "x"}))
    base = gt.preset("paper-regular")
    parts = {"environment": env if env is not None else base.environment,
             "vehicle": veh if veh is not None else base.vehicle,
             "launch": launch if launch is not None else base.launch,
             "stages": (), "name": "fuzz"}
    case = _call("Case", gt.Case, **_spoil(data.draw, parts))
    _call("Case.replace", base.replace, **_spoil(data.draw, {"vehicle": base.vehicle,
                                                            "name": "n"}))
    if ev is not None:
        _call("simulate(events)", gt.simulate, base, tol=1e-6, max_steps=500, t_end=20.0,
              events=[ev])
    if case is not None:
        _call("simulate(case)", gt.simulate, case, tol=1e-6, max_steps=500, t_end=20.0)


@_settings(300)
@given(st.data())
def test_fuzz_case_loading(data):
    _call("loads_case", gt.loads_case, data.draw(weird), data.draw(st.sampled_from([(), weird])))
    _call("load_case", gt.load_case, data.draw(weird))
    _call("preset", gt.preset, data.draw(st.sampled_from(["paper", "paper-regular", *WEIRD])),
          data.draw(st.sampled_from([(), ["vehicle.cd=0.2"], *WEIRD])))
    _call("case_from_dict", gt.case_from_dict, data.draw(weird))
    _call("case_to_dict", gt.case_to_dict, data.draw(weird))
    _call("dumps_toml", gt.dumps_toml, data.draw(weird))
    _call("rerun", gt.rerun, data.draw(weird))


@_settings(200)
@given(st.data())
def test_fuzz_sweep_calls(case, tmp_path_factory, data):
    good = {"params": {"launch.gamma_deg": [80.0, 81.0]}, "tol": 1e-6, "method": "III",
            "max_steps": 2000, "workers": 1, "chunk_size": None, "progress": False,
            "client": None, "resume_dir": None, "invalid": "mark", "retries": 2, "grid": True}
    kw = _spoil(data.draw, good)
    if data.draw(st.booleans()):
        kw["params"] = {data.draw(st.sampled_from(["launch.gamma_deg", "vehicle.cd",
                                                   "launch.speed", *WEIRD[:6]])):
                        data.draw(weird)}
    if isinstance(kw["resume_dir"], Path):
        kw["resume_dir"] = tmp_path_factory.mktemp("resume")
    params = kw.pop("params")
    res = _call("sweep", gt.sweep, case, params, **kw)
    if res is not None:
        assert isinstance(res, gt.SweepResult)
        _call("SweepResult.from_dict", gt.SweepResult.from_dict,
              _spoil(data.draw, res.to_dict()))


@_settings(150)
@given(st.data())
def test_fuzz_monte_carlo_calls(case, data):
    good = {"dispersions": {"vehicle.cd": ("normal", 0.01)}, "samples": 3, "seed": 1,
            "tol": 1e-6, "workers": 1, "progress": False, "invalid": "mark"}
    kw = _spoil(data.draw, good)
    if data.draw(st.booleans()):
        kw["dispersions"] = {"vehicle.cd": data.draw(st.sampled_from(
            [("normal", *WEIRD[:3]), ("uniform", 1e308, -1e308), ("uniform", -1e308, 1e308),
             ("uniform", -math.inf, 1.0), ("normal", 0.1, 1e308), ("normal", -0.0),
             ("gauss", 1.0), ("normal",), ("normal", math.nan), ("uniform", 1.0),
             {"dist": "normal", "sigma": 0.01}, {"dist": "uniform", "low": 0, "high": 1e400},
             *WEIRD]))}
    _call("monte_carlo", gt.monte_carlo, case, **kw)


@_settings(120)
@given(st.data())
def test_fuzz_two_point_calls(case, data):
    good = {"target": "u1=2000", "free": "launch_angle=76:89", "pair": "III+II", "tol": 1e-9,
            "points": 5, "t2_frac": 0.5, "check": False, "recipe": None, "max_steps": 2000}
    kw = _spoil(data.draw, good)
    target, free = kw.pop("target"), kw.pop("free")
    _call("solve", gt.solve, case, target, free, **kw)
    good = {"free": "launch_angle=76:89", "quantity": "z1", "method": "III", "tol": 1e-9,
            "points": 5, "max_steps": 2000}
    kw = _spoil(data.draw, good)
    free, quantity = kw.pop("free"), kw.pop("quantity")
    _call("envelope", gt.envelope, case, free, quantity, **kw)


def test_zz_fuzz_api_counts():
    """Runs after the fuzz tests above (file order): how many calls each surface got."""
    print(f"fuzzed API calls: {FUZZ_COUNT} (total {sum(FUZZ_COUNT.values())})")
    if len(FUZZ_COUNT) < 10:
        pytest.skip("not every fuzz test ran in this session (-k?)")
    assert sum(FUZZ_COUNT.values()) >= 3000 * K
