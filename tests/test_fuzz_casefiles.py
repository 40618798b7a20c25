"""Fuzzing of case files (issue 13): random TOML documents built from the real schema
(:data:`gravturn.caseio.SCHEMA`, the stage and schedule keys) with mutated values -- huge, tiny,
subnormal, negative, nan/inf, numeric strings, wrong types, deep nesting, long strings, control
characters -- fed to :func:`gravturn.loads_case`, to :func:`gravturn.simulate` (a short step
budget) and, for some, to ``gravturn simulate FILE``.  Only :class:`gravturn.GravturnError`
subclasses may be raised, each message one line, and the CLI never exits 1 (internal error).

Profiles: the default runs 300 documents; ``-m slow`` runs the long profile (6,000).
"""

from __future__ import annotations

import contextlib
import io
import math
import os
import tempfile

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import gravturn as gt
from gravturn.caseio import SCHEDULE_KEYS, SCHEMA, STAGE_KEYS
from gravturn.cli import main

COUNT = {"documents": 0, "valid": 0, "simulated": 0, "cli": 0}

GOOD = {
    "environment": {"g": 9.81, "rho0": 1.225, "scale_height": 2.6e4},
    "vehicle": {"m0": 7.77e5, "thrust": 1.555e7, "mass_flow": 2.029e3,
                "propellant_mass": 2.841e5, "area": 37.6, "cd": 0.15, "cl": 0.10,
                "alpha_deg": 2.0, "eps_deg": 0.0},
    "launch": {"speed": 50.0, "gamma_deg": 80.0},
}
LAUNCH_FORMS = [
    {"speed": 50.0, "gamma_deg": 80.0}, {"u0": 3.0, "w0": 40.0}, {"speed": 0.0},
    {"rail_length": 10.0, "gamma_deg": 85.0}, {"rail_release_speed": 30.0, "gamma_deg": 85.0},
    {"kick_time": 5.0, "kick_deg": 2.0}, {"kick_speed": 40.0, "kick_deg": 2.0},
]


class Raw(str):
    """Text written into the document as is (a TOML literal the writer does not quote)."""


NUMBERS = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([0.0, -0.0, 1.0, -1.0, 1e308, -1e308, 1e-300, 5e-324, -5e-324,
                     2.2250738585072014e-308, 1e5, 1e5 + 1e-9, 1e7, 1e7 * (1 + 1e-15), 1e12,
                     1e12 * 1.0000001, 1e-9, 1e-3, 89.99999999999999, 90.0, 180.0, -180.0,
                     1e14, 1e-6, 0.999999e-6]),
    st.integers(-10 ** 30, 10 ** 30),
    st.sampled_from([10 ** 400, -10 ** 400, 2 ** 63, 2 ** 64 + 1]),
)
CONTROL = st.text(st.characters(max_codepoint=0x9F, categories=("Cc",)), min_size=1, max_size=4)
STRINGS = st.one_of(
    st.sampled_from(["nan", "inf", "-inf", "1e308", "50", "", " 1", "0x10", "heavy"]),
    st.text(max_size=12), CONTROL,
    st.integers(1000, 200_000).map(lambda n: "x" * n),
)
LITERALS = st.sampled_from([
    Raw("nan"), Raw("+inf"), Raw("-inf"), Raw("1979-05-27T07:32:00Z"), Raw("07:32:00"),
    Raw("1979-05-27"), Raw("0x7fffffffffffffff"), Raw("0o777"), Raw("0b101"), Raw("1_000.5"),
    Raw("9" * 4400), Raw("-" + "9" * 5000), Raw("1e999"), Raw("{}"), Raw("[]"),
    Raw("{ a = 1 }"), Raw("'literal'"),
])


@st.composite
def nested(draw):
    depth = draw(st.sampled_from([2, 10, 50, 200, 600, 1200]))
    if draw(st.booleans()):
        return Raw("[" * depth + "1" + "]" * depth)
    return Raw("{ a = " * depth + "1" + " }" * depth)


VALUES = st.one_of(NUMBERS, NUMBERS, NUMBERS, STRINGS, LITERALS, st.booleans(), nested(),
                   st.lists(st.floats(allow_nan=False), max_size=3))
KEYS = st.one_of(
    st.sampled_from(sorted({k for t in SCHEMA.values() for k in t} | set(STAGE_KEYS)
                           | set(SCHEDULE_KEYS))),
    st.text(max_size=6), CONTROL.map(lambda c: "k" + c))


def _toml(v) -> str:
    if isinstance(v, Raw):
        return str(v)
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, str):
        return '"' + "".join({"\\": "\\\\", '"': '\\"'}.get(c) or
                             (f"\\u{ord(c):04x}" if ord(c) < 0x20 or 0x7F <= ord(c) <= 0x9F
                              else c) for c in v) + '"'
    if isinstance(v, list):
        return "[" + ", ".join(_toml(x) for x in v) + "]"
    raise AssertionError(v)


def _key(k: str) -> str:
    if k and all(c.isascii() and (c.isalnum() or c in "_-") for c in k):
        return k
    return _toml(k)


def _mutate(draw, table: dict, keys) -> dict:
    t = dict(table)
    for _ in range(draw(st.sampled_from([0, 0, 0, 0, 0, 1, 1, 2, 3]))):
        action = draw(st.integers(0, 5))
        if action == 0 and t:
            t.pop(draw(st.sampled_from(sorted(t))))
        elif action == 1:
            t[draw(keys)] = draw(VALUES)
        elif t:
            t[draw(st.sampled_from(sorted(t)))] = draw(VALUES)
    return t


@st.composite
def documents(draw):
    """A case document: the schema's tables, a launch form, maybe [[stage]] tables with
    schedules, each mutated; sometimes raw lines or characters spliced into the text."""
    lines = []
    if draw(st.integers(0, 4)) == 0:
        lines.append(f"name = {_toml(draw(st.one_of(STRINGS, VALUES)))}")
    staged = draw(st.integers(0, 3)) == 0
    sections = ["environment", "launch"] + ([] if staged else ["vehicle"])
    if draw(st.integers(0, 15)) == 0:
        sections.append(draw(st.sampled_from(["vehicle", "weather", "stage"])))
    for sec in sections:
        if draw(st.integers(0, 12)) == 0:
            continue  # a missing table
        base = draw(st.sampled_from(LAUNCH_FORMS)) if sec == "launch" else GOOD.get(sec, {})
        t = _mutate(draw, base, st.one_of(st.sampled_from(sorted(SCHEMA.get(sec, {"x": 0}))),
                                          KEYS))
        lines.append(f"[{sec}]")
        lines += [f"{_key(k)} = {_toml(v)}" for k, v in t.items()]
    if staged:
        for k in range(draw(st.integers(1, 3))):
            veh = dict(GOOD["vehicle"])
            if k:
                veh.pop("m0")
                veh.update(thrust=3e6, mass_flow=1e3, propellant_mass=1e5)
            veh["jettison_mass"] = draw(st.sampled_from([0.0, 5e4, 1e5]))
            veh["coast_time"] = draw(st.sampled_from([0.0, 2.0, 1e7, 1e14]))
            t = _mutate(draw, veh, st.one_of(st.sampled_from(sorted(STAGE_KEYS)), KEYS))
            lines.append("[[stage]]")
            lines += [f"{_key(kk)} = {_toml(v)}" for kk, v in t.items()]
            for j in range(draw(st.integers(0, 2))):
                entry = {"t": 10.0 * (j + 1), draw(st.sampled_from(SCHEDULE_KEYS[1:])):
                         draw(st.sampled_from([1e6, 1e3, 1.0, 1e-300, 0.0]))}
                entry = _mutate(draw, entry, st.one_of(st.sampled_from(SCHEDULE_KEYS), KEYS))
                lines.append("[[stage.schedule]]")
                lines += [f"{_key(kk)} = {_toml(v)}" for kk, v in entry.items()]
    text = "\n".join(lines) + "\n"
    if draw(st.integers(0, 10)) == 0:  # splice raw characters anywhere
        at = draw(st.integers(0, len(text)))
        text = text[:at] + draw(st.text(max_size=10)) + text[at:]
    return text


def _check_error(e: BaseException) -> None:
    assert isinstance(e, gt.GravturnError), f"foreign {type(e).__name__}: {e}"
    msg = str(e)
    assert msg and "\n" not in msg and len(msg) < 1200, msg


def _run(text: str, n: int) -> None:
    COUNT["documents"] += 1
    try:
        case = gt.loads_case(text)
    except Exception as e:  # noqa: BLE001 - what is raised is the test
        _check_error(e)
        case = None
    if case is not None:
        COUNT["valid"] += 1
        assert math.isfinite(case.burn_time) and case.burn_time > 0
        assert all(math.isfinite(v) for v in case.table1().values())
        assert gt.loads_case(gt.dumps_toml(case)) == case  # what sweeps write reads back
        try:
            traj = gt.simulate(case, "III", max_steps=40)
            COUNT["simulated"] += 1
            assert traj.status is not None
        except Exception as e:  # noqa: BLE001
            _check_error(e)
    if n % 10 == 0:  # the CLI reading the same text from a file
        COUNT["cli"] += 1
        with tempfile.TemporaryDirectory() as d:
            path = os.path.join(d, "case.toml")
            with open(path, "w", encoding="utf-8", errors="surrogatepass") as f:
                f.write(text)
            out, err = io.StringIO(), io.StringIO()
            with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
                code = main(["simulate", path, "--max-steps", "40"])
        assert code in (0, 2, 3, 4), (code, err.getvalue()[-300:])
        if code == 2:
            lines = [ln for ln in err.getvalue().splitlines() if ln.strip()]
            assert len(lines) == 1, err.getvalue()[-600:]


def _settings(n: int):
    return settings(max_examples=n, deadline=None, derandomize=True, database=None,
                    suppress_health_check=list(HealthCheck))


_N = [0]


@_settings(300)
@given(documents())
def test_fuzz_case_documents(text):
    _N[0] += 1
    _run(text, _N[0])


@pytest.mark.slow  # the full run; test_fuzz_case_documents is its fast twin (same documents)
@_settings(6000)
@given(documents())
def test_fuzz_case_documents_long(text):
    _N[0] += 1
    _run(text, _N[0])


def test_fuzz_case_documents_count():
    """Runs after the fuzz tests (file order): prints what was fuzzed."""
    print(f"case documents fuzzed: {COUNT}")
    if not COUNT["documents"]:
        pytest.skip("the fuzz tests did not run in this session")
    assert COUNT["documents"] >= 300 and COUNT["valid"] > 0 and COUNT["cli"] > 0
