"""gt.rerun reads a saved document defensively (issue 13): its own schema per kind, refused with
one InputError naming the field, never a foreign exception, never the text of the file; and
every --json of the CLI (sweep too) re-runs."""

import copy
import functools
import json
import os

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

import gravturn as gt
from gravturn import results
from gravturn.cli import main
from gravturn.errors import GravturnError, InputError


def _json(argv, capsys):
    code = main(argv + ["--json"])
    out, err = capsys.readouterr()
    return code, json.loads(out)


@pytest.fixture(scope="module")
def simulate_doc():
    case = gt.preset("paper-regular")
    tr = gt.simulate(case, "II", tol=1e-9)
    return results.document("gravturn.simulate", case, {
        "method": "II", "tol": 1e-9, "max_steps": 100_000, "t_end": None}, tr.to_dict())


# ---- the schema of the settings -------------------------------------------------------------

@pytest.mark.parametrize("key", ["method", "tol", "max_steps", "t_end"])
def test_a_missing_setting_names_the_field(simulate_doc, key):
    d = copy.deepcopy(simulate_doc)
    del d["settings"][key]
    with pytest.raises(InputError, match=f"settings.{key}"):
        gt.rerun(d)


@pytest.mark.parametrize("key,value", [("method", "IV"), ("method", ["III"]), ("tol", "1e-9"),
                                       ("tol", 1e300), ("max_steps", 2**63 - 512),
                                       ("max_steps", 1.5), ("max_steps", True),
                                       ("t_end", {"a": 1})])
def test_a_wrong_setting_names_the_field(simulate_doc, key, value):
    d = copy.deepcopy(simulate_doc)
    d["settings"][key] = value
    with pytest.raises(InputError, match=f"settings.{key}"):
        gt.rerun(d)


def test_unknown_settings_and_settings_of_another_type_are_refused(simulate_doc):
    d = copy.deepcopy(simulate_doc)
    d["settings"]["workers"] = 3
    with pytest.raises(InputError, match="settings.workers"):
        gt.rerun(d)
    for bad in (None, [], "III", 5):
        d["settings"] = bad
        with pytest.raises(InputError, match="settings"):
            gt.rerun(d)
    with pytest.raises(InputError, match="settings"):
        results.document("gravturn.simulate", gt.preset("paper-regular"), {"method": "III"}, {})


def test_the_case_must_be_an_object(simulate_doc):
    for bad in (None, [], "paper", 3):
        d = copy.deepcopy(simulate_doc)
        d["case"] = bad
        with pytest.raises(InputError, match="case"):
            gt.rerun(d)


# ---- files that are not documents -----------------------------------------------------------

@pytest.mark.parametrize("content", [b"SECRET_TOKEN=hunter2\xff\xfe not utf-8",
                                     b"SECRET_TOKEN=hunter2 plain text",
                                     b"{\"SECRET_TOKEN\": hunter2}",
                                     b"\x00" * 100])
def test_a_file_that_is_no_document_is_refused_without_its_content(tmp_path, content):
    p = tmp_path / "r.json"
    p.write_bytes(content)
    with pytest.raises(InputError) as ei:
        gt.rerun(p)
    msg = str(ei.value)
    assert "SECRET" not in msg and "hunter2" not in msg and "\n" not in msg
    assert "saved result" in msg
    with pytest.raises(InputError) as ei:  # the same content given as text or bytes
        gt.rerun(content)
    assert "SECRET" not in str(ei.value) and "hunter2" not in str(ei.value)


def test_proc_environ_is_not_echoed(monkeypatch):
    if not os.path.exists("/proc/self/environ"):
        pytest.skip("no /proc")
    with open("/proc/self/environ", "rb") as f:
        first = f.read().split(b"\0")[0].decode("utf-8", "replace")
    with pytest.raises(InputError) as ei:
        gt.rerun("/proc/self/environ")
    assert first[:12] not in str(ei.value)


def test_a_large_file_is_refused_unread(tmp_path, monkeypatch):
    monkeypatch.setattr(results, "MAX_BYTES", 1000)
    p = tmp_path / "big.json"
    p.write_text(json.dumps({"kind": "gravturn.simulate", "pad": "x" * 2000}))
    with pytest.raises(InputError, match="at most"):
        gt.rerun(p)


def test_dev_zero_is_refused():
    if not os.path.exists("/dev/zero"):
        pytest.skip("no /dev/zero")
    with pytest.raises(InputError, match="MiB"):
        gt.rerun("/dev/zero")


@pytest.mark.parametrize("depth", [65, 1000, 100_000])
def test_deep_nesting_is_refused(depth, simulate_doc):
    text = '{"kind": "gravturn.simulate", "case": ' + "[" * depth + "]" * depth + "}"
    with pytest.raises(InputError, match="nested|deep"):
        gt.rerun(text)
    d = copy.deepcopy(simulate_doc)
    inner = leaf = {}
    for _ in range(depth if depth < 5000 else 5000):
        leaf["a"] = {}
        leaf = leaf["a"]
    d["case"]["vehicle"]["extra"] = inner
    with pytest.raises(InputError, match="nested|deep"):
        gt.rerun(d)


@pytest.mark.parametrize("text,needle", [
    ('{"kind": "gravturn.simulate", "settings": {"tol": NaN}}', "NaN"),
    ('{"kind": "gravturn.simulate", "kind": "gravturn.solve"}', "kind"),
    ('{"kind": "gravturn.simulate", "settings": {"max_steps": 1' + "0" * 5000 + '}}',
     "saved result"),
    ('[1, 2]', "object"), ('{"kind": 5}', "kind")])
def test_odd_json(text, needle):
    with pytest.raises(InputError, match=needle):
        gt.rerun(text)


def test_not_a_source():
    for bad in (None, 5, 1.5, object(), ["a"]):
        with pytest.raises(InputError, match="saved result"):
            gt.rerun(bad)


# ---- what must re-run ------------------------------------------------------------------------

def test_a_monte_carlo_run_with_invalid_samples_reruns(tmp_path):
    mc = gt.monte_carlo(gt.preset("paper-regular"), {"vehicle.cd": ("uniform", -0.3, 0.4)},
                        samples=12, seed=4, tol=1e-8, progress=False)
    assert 0 < mc.counts().get("invalid_input", 0) < 12
    p = tmp_path / "mc.json"
    mc.to_json(p)
    again = gt.rerun(p)
    assert again.status.tolist() == mc.status.tolist()
    assert np.array_equal(again.x, mc.x, equal_nan=True)


def test_cli_sweep_json_has_kind_and_case_and_reruns(capsys):
    code, d = _json(["sweep", "--preset", "paper-regular", "--param", "launch.gamma_deg=80:86:3",
                     "--param", "vehicle.cd=0.1,0.2", "--tol", "1e-8"], capsys)
    assert code == 0 and d["kind"] == "gravturn.sweep" and "case" in d
    assert d["points"] == 6  # the summary is still there
    r = gt.rerun(d)
    assert isinstance(r, gt.SweepResult) and len(r) == 6 and r.counts() == d["counts"]
    assert r.summary()["stats"]["z"]["mean"] == d["stats"]["z"]["mean"]
    code, d = _json(["sweep", "--preset", "paper-regular", "--disperse",
                     "vehicle.cd=uniform:-0.3:0.4", "--samples", "10", "--seed", "5",
                     "--tol", "1e-8"], capsys)
    assert code == 0 and d["settings"]["seed"] == 5
    r = gt.rerun(json.dumps(d))
    assert r.counts() == d["counts"] and r.seed == 5
    code, d = _json(["sweep", "--preset", "paper-regular", "--param", "launch.gamma_deg=80,84",
                     "--param", "vehicle.cd=0.1,0.2", "--zip", "--tol", "1e-8"], capsys)
    assert len(gt.rerun(d)) == 2


def test_a_sweep_document_is_checked_before_from_dict(tmp_path):
    res = gt.sweep(gt.preset("paper-regular"), {"launch.gamma_deg": [80.0, 84.0, 86.0]},
                   tol=1e-8, progress=False)
    good = res.to_dict()
    assert len(gt.rerun(good)) == 3
    bad = []
    d = copy.deepcopy(good); d["results"]["x"] = d["results"]["x"][:2]; bad.append((d, "results.x"))
    d = copy.deepcopy(good); d["results"]["status"][0] = "teleported"; bad.append((d, "status"))
    d = copy.deepcopy(good); d["messages"] = {"x": "y"}; bad.append((d, "messages"))
    d = copy.deepcopy(good); d["messages"] = {"99": "y"}; bad.append((d, "messages"))
    d = copy.deepcopy(good); d["names"] = ["a", "a"]; bad.append((d, "names"))
    d = copy.deepcopy(good); d["inputs"] = {}; bad.append((d, "inputs"))
    d = copy.deepcopy(good); del d["results"]; d["settings"] = {}; bad.append((d, "settings"))
    d = copy.deepcopy(good); d["grid"]["shape"] = [2]; bad.append((d, "grid"))
    d = copy.deepcopy(good); d["tol"] = "1e-8"; bad.append((d, "tol"))
    d = copy.deepcopy(good); d["results"]["n_steps"][0] = 1.5; bad.append((d, "n_steps"))
    d = copy.deepcopy(good); d["results"]["t"][1] = 10**400; bad.append((d, "results.t"))
    for d, field in bad:
        with pytest.raises(InputError, match=field):
            gt.rerun(d)


# ---- the fuzzer -------------------------------------------------------------------------------

@functools.lru_cache(maxsize=None)
def _base_documents():
    """The documents the fuzzer mutates (made on its first draw, not when the file is
    collected: a run that does not fuzz neither flies nor compiles anything for them)."""
    case = gt.preset("paper-regular")
    tr = gt.simulate(case, "III", tol=1e-8)
    sim = results.document("gravturn.simulate", case, {"method": "III", "tol": 1e-8,
                                                        "max_steps": 1000, "t_end": None},
                           {"status": tr.status.code})
    env = results.document("gravturn.envelope", case, {
        "free": "launch_angle=78.0:86.0", "quantity": "z1", "method": "III", "tol": 1e-8,
        "points": 5, "max_steps": 1000}, {})
    sol = results.document("gravturn.solve", case, {
        "target": ["u1=2000"], "free": ["launch_angle=78.0:86.0"], "pair": "III+II",
        "tol": 1e-8, "points": 5, "t2_frac": 0.5, "max_steps": 1000, "recipe": None}, {})
    cmp_ = results.document("gravturn.compare", case, {"tol": 1e-8, "orders": [4],
                                                       "n_times": 3, "max_steps": 1000}, {})
    swp = results.document("gravturn.sweep", case, {
        "method": "III", "tol": 1e-8, "max_steps": 1000, "invalid": "mark",
        "param": {"launch.gamma_deg": "80,84"}, "grid": True, "disperse": None,
        "samples": None, "seed": None}, {})
    pts = gt.sweep(case, {"launch.gamma_deg": [80.0, 84.0]}, tol=1e-8, progress=False).to_dict()
    return [sim, env, sol, cmp_, swp, pts]


ODD = st.one_of(
    st.none(), st.booleans(), st.integers(), st.integers(min_value=2**62, max_value=2**70),
    st.just(10**400), st.floats(allow_nan=False), st.just(1e308), st.just(-1e308), st.just(5e-324),
    st.text(max_size=20), st.just("III"), st.just("gravturn.sweep"), st.lists(st.integers(), max_size=3),
    st.dictionaries(st.text(max_size=5), st.integers(), max_size=3), st.builds(lambda: [[[[[[]]]]]]))  # a fresh list each time


def _paths(obj, prefix=()):
    yield prefix
    if len(prefix) > 8:
        return
    if isinstance(obj, dict):
        for k, v in obj.items():
            yield from _paths(v, prefix + (k,))
    elif isinstance(obj, list):
        for k, v in enumerate(obj[:3]):
            yield from _paths(v, prefix + (k,))


@st.composite
def crafted(draw):
    d = copy.deepcopy(draw(st.sampled_from(_base_documents())))
    for _ in range(draw(st.integers(1, 3))):
        paths = [p for p in _paths(d) if p]
        if not paths:
            break
        path = draw(st.sampled_from(paths))
        parent = d
        for k in path[:-1]:
            parent = parent[k]
        op = draw(st.sampled_from(["drop", "replace", "nest", "wrap"]))
        key = path[-1]
        if op == "drop":
            if isinstance(parent, dict):
                del parent[key]
            else:
                parent.pop(key)
        elif op == "replace":
            parent[key] = draw(ODD)
        elif op == "nest":
            deep = v = {}
            for _ in range(draw(st.sampled_from([10, 70, 500]))):
                v["n"] = {}
                v = v["n"]
            parent[key] = deep
        else:
            parent[key] = [parent[key]]
    form = draw(st.sampled_from(["dict", "text", "bytes", "garbled"]))
    if form == "dict":
        return d
    text = json.dumps(d)
    if form == "text":
        return text
    data = text.encode()
    if form == "bytes":
        return data
    k = draw(st.integers(0, len(data) - 1))
    return data[:k] + draw(st.sampled_from([b"\xff", b"\xc3", b"\x00", b"]", b"NaN", b""])) + data[k + 1:]


def _only_gravturn_errors(doc, run):
    try:
        kind, case, s = results.read(doc)
    except GravturnError:
        return
    if run and kind == "gravturn.simulate":  # the cheap kind is also run, to the end
        try:
            gt.rerun(doc)
        except GravturnError:
            pass


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(crafted())
def test_fuzz_crafted_documents(doc):
    """Mutated documents (keys dropped, wrong types, deep nesting, huge numbers, non-UTF-8 or
    broken JSON) raise only GravturnError subclasses."""
    _only_gravturn_errors(doc, run=True)


@pytest.mark.slow  # the full run; test_fuzz_crafted_documents is its fast twin (200 examples)
@settings(max_examples=20_000, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(crafted())
def test_fuzz_crafted_documents_long(doc):
    _only_gravturn_errors(doc, run=True)


# --- SweepResult.rerun keeps what the run was (issue 13) ------------------------------------

def test_saved_grid_reruns_as_the_same_grid():
    case = gt.preset("paper-regular")
    res = gt.sweep(case, {"launch.gamma_deg": [80.0, 82.0], "vehicle.cd": [0.1, 0.2, 0.3]},
                   tol=1e-9, progress=False)
    back = gt.SweepResult.from_dict(json.loads(res.to_json()))
    again = back.rerun(progress=False)
    assert again.shape == res.shape == (2, 3)
    assert set(again.coords) == set(res.coords)
    np.testing.assert_array_equal(again.inputs, res.inputs)
    np.testing.assert_array_equal(again.z, res.z)   # a fresh run of the same points


def test_saved_monte_carlo_with_invalid_samples_reruns_with_its_policy():
    case = gt.preset("paper-regular")
    mc = gt.monte_carlo(case, {"vehicle.cd": ("normal", 0.15, 0.2)}, samples=40, seed=3,
                        tol=1e-9, progress=False)
    assert mc.invalid == "mark" and "invalid_input" in set(mc.status)  # cd < 0 is refused
    back = gt.SweepResult.from_dict(json.loads(mc.to_json()))
    assert back.invalid == "mark"
    again = back.rerun(progress=False)  # raised with invalid="raise" before
    np.testing.assert_array_equal(again.status, mc.status)
    np.testing.assert_array_equal(again.z, mc.z)
    assert again.seed == 3 and again.dispersions == mc.dispersions
