"""Resumable sweeps that verify what they resume (issue 13).

The truth of every test is a fresh run of the same sweep without ``resume_dir``: a resumed sweep
must never return a number that run would not, whatever the directory holds (another sweep's
chunks, damaged or forged files, the writes of concurrent sweeps)."""

import io
import json
import shutil
import threading
import warnings

import numpy as np
import pytest

import gravturn as gt
from gravturn.errors import InputError

import gravturn.sweeps as sw
from gravturn.sweeps.outputs import BURNOUT, COLUMN
from gravturn.sweeps.store import ChunkStore
PAPER = gt.preset("paper-regular")
PARAMS = {"launch.gamma_deg": np.linspace(80.0, 89.0, 20)}
KW = dict(tol=1e-7, chunk_size=5, workers=1, progress=False)


def _other_case():
    d = gt.case_to_dict(PAPER)
    d["vehicle"]["cd"] = 0.5
    return gt.case_from_dict(d)


def _fresh(case=PAPER, params=PARAMS, **kw):
    return gt.sweep(case, params, **{**KW, **kw})


def _assert_same(res, truth):
    assert res.status.tolist() == truth.status.tolist()
    for k in ("t", "x", "z", "u", "w", "mass", "n_steps", "error_estimate"):
        assert np.array_equal(getattr(res, k), getattr(truth, k), equal_nan=True), k
    assert res.messages == truth.messages


def _resumed(d, case=PAPER, params=PARAMS, **kw):
    """The sweep resumed from ``d``, and the warnings it gave."""
    with warnings.catch_warnings(record=True) as got:
        warnings.simplefilter("always")
        res = gt.sweep(case, params, resume_dir=d, **{**KW, **kw})
    return res, [str(w.message) for w in got]


def _chunk(d, k):
    return d / f"chunk-{k:07d}.npz"


# ---- finding 1: every chunk carries the fingerprint of its sweep ------------------------------


def test_without_its_manifest_another_sweeps_chunks_are_not_used(tmp_path):
    _resumed(tmp_path)  # sweep A fills the directory
    (tmp_path / "manifest.json").unlink()
    other = _other_case()
    res, warned = _resumed(tmp_path, other)
    _assert_same(res, _fresh(other))
    assert res.timing["chunks_loaded"] == 0
    assert any("chunk-0000000.npz" in w for w in warned)


def test_a_chunk_copied_from_another_sweep_is_recomputed(tmp_path):
    a, b = tmp_path / "a", tmp_path / "b"
    _resumed(a)
    _resumed(b, _other_case())
    shutil.copy(_chunk(a, 1), _chunk(b, 1))
    res, warned = _resumed(b, _other_case())
    _assert_same(res, _fresh(_other_case()))
    assert res.timing["chunks_loaded"] == 3
    assert [w for w in warned if "chunk-0000001.npz" in w]


def test_a_chunk_of_zeros_is_recomputed(tmp_path):
    _resumed(tmp_path)
    np.savez(_chunk(tmp_path, 2), out=np.zeros((5, len(sw.OUTPUTS))),
             messages=np.array("{}"))
    res, warned = _resumed(tmp_path)
    _assert_same(res, _fresh())
    assert [w for w in warned if "chunk-0000002.npz" in w]


def test_a_resume_with_another_invalid_policy_is_the_same_sweep(tmp_path):
    params = {"vehicle.cd": [0.1, 0.2, -0.1, 0.3, 0.4, 0.5, 0.6]}
    marked, _ = _resumed(tmp_path, params=params, invalid="mark")
    _assert_same(marked, _fresh(params=params, invalid="mark"))
    again, _ = _resumed(tmp_path, params=params, invalid="mark")
    _assert_same(again, marked)
    assert again.timing["chunks_loaded"] == 2
    # "raise" resumed from the marked chunks raises what a fresh "raise" run raises
    with pytest.raises(InputError) as fresh:
        _fresh(params=params)
    with pytest.raises(InputError) as resumed:
        _resumed(tmp_path, params=params)
    assert str(resumed.value) == str(fresh.value)
    # and the other way: chunks written under "raise" resume under "mark"
    ok = {"vehicle.cd": [0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7]}
    d = tmp_path / "raise"
    _resumed(d, params=ok)
    res, _ = _resumed(d, params=ok, invalid="mark")
    _assert_same(res, _fresh(params=ok, invalid="mark"))
    assert res.timing["chunks_loaded"] == 2


def test_a_resume_with_another_worker_count_is_the_same_sweep(tmp_path):
    # the default chunk size depends on the worker count; the results do not
    params = {"launch.gamma_deg": np.linspace(80.0, 89.0, 600)}
    kw = dict(tol=1e-6, progress=False)
    first = gt.sweep(PAPER, params, workers=1, resume_dir=tmp_path, **kw)
    res = gt.sweep(PAPER, params, workers=2, resume_dir=tmp_path, **kw)
    _assert_same(res, gt.sweep(PAPER, params, workers=2, **kw))
    _assert_same(first, res)
    assert res.timing["chunks_loaded"] == res.timing["chunks"]


def test_a_different_sweep_is_refused_with_the_reason(tmp_path):
    _resumed(tmp_path)
    with pytest.raises(InputError, match=r"resume_dir.*tol") as e:
        _resumed(tmp_path, tol=1e-8)
    assert "\n" not in str(e.value)


# ---- finding 2: damaged chunks never crash a resume; atomic, race-free writes ----------------


def _truncate(p):
    p.write_bytes(p.read_bytes()[: p.stat().st_size // 2])


def _empty(p):
    p.write_bytes(b"")


def _flip_bit(p):
    with np.load(p) as z:
        data = z["out"].tobytes()
    b = bytearray(p.read_bytes())
    at = bytes(b).index(data) + len(data) // 2  # one bit of the stored results
    b[at] ^= 0x10
    p.write_bytes(bytes(b))


def _npy(p):
    with np.load(p) as z:
        out = z["out"]
    buf = io.BytesIO()
    np.save(buf, out)
    p.write_bytes(buf.getvalue())


def _edit(p, out=None, messages=None):
    with np.load(p) as z:
        arrays = {k: z[k] for k in z.files}
    if out is not None:
        arrays["out"] = out(arrays["out"].copy())
    if messages is not None:
        arrays["messages"] = np.array(json.dumps(messages))
    with open(p, "wb") as f:
        np.savez(f, **arrays)


def _status_99(p):
    def f(o):
        o[0, 0] = 99.0
        return o
    _edit(p, out=f)


def _bad_message_key(p):
    _edit(p, messages={"one": "a message"})


@pytest.mark.parametrize("damage", [_truncate, _empty, _flip_bit, _npy, _status_99,
                                    _bad_message_key])
def test_a_damaged_chunk_is_recomputed(tmp_path, damage):
    _resumed(tmp_path)
    damage(_chunk(tmp_path, 1))
    res, warned = _resumed(tmp_path)
    _assert_same(res, _fresh())
    assert res.timing["chunks_loaded"] == 3
    assert [w for w in warned if "chunk-0000001.npz" in w]
    # recomputed and written again: the next resume loads every chunk, silently
    res, warned = _resumed(tmp_path)
    assert res.timing["chunks_loaded"] == 4 and not warned


def test_concurrent_sweeps_on_one_directory(tmp_path):
    params = {"launch.gamma_deg": np.linspace(80.0, 89.0, 60)}
    truth = _fresh(params=params)
    results, errors = [None] * 4, []

    def one(i):
        try:
            results[i] = gt.sweep(PAPER, params, resume_dir=tmp_path,
                                  **{**KW, "chunk_size": 1})
        except Exception as e:  # noqa: BLE001 - the test reports it
            errors.append(e)

    threads = [threading.Thread(target=one, args=(i,)) for i in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors, errors
    for r in results:
        _assert_same(r, truth)
    assert sorted(p.name for p in tmp_path.iterdir()) == \
        sorted(["manifest.json"] + [f"chunk-{k:07d}.npz" for k in range(60)])


# ---- finding 3: resume_dir and client are checked ------------------------------------------


def test_bad_resume_dir_and_client_are_refused(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(InputError, match="resume_dir"):
        gt.sweep(PAPER, {"vehicle.cd": [0.1]}, resume_dir="", progress=False)
    assert list(tmp_path.iterdir()) == []
    with pytest.raises(InputError, match="resume_dir"):
        gt.sweep(PAPER, {"vehicle.cd": [0.1]}, resume_dir=5, progress=False)
    with pytest.raises(InputError, match=r"client.*a dask\.distributed\.Client"):
        gt.sweep(PAPER, {"vehicle.cd": [0.1]}, client=object(), progress=False)
    with pytest.raises(InputError, match=r"client.*a dask\.distributed\.Client"):
        gt.monte_carlo(PAPER, {"vehicle.cd": ("normal", 0.01)}, samples=2, seed=1,
                       client=object(), progress=False)


def test_a_chunk_with_a_valid_checksum_but_impossible_values_is_recomputed(tmp_path):
    # a chunk written by the store itself (so fingerprint and checksum verify) that holds a
    # status code or a message key that cannot exist is still not used
    _resumed(tmp_path)
    truth = _fresh()
    store = ChunkStore(tmp_path, json.loads((tmp_path / "manifest.json").read_text()), None)
    for out, msg in ((np.array([[99.0] + [0.0] * (len(sw.OUTPUTS) - 1)] * 5), {}),
                     (np.zeros((5, len(sw.OUTPUTS))), {7: "not a row of the chunk"})):
        store.save(1, 5, 10, out, msg)
        res, warned = _resumed(tmp_path)
        _assert_same(res, truth)
        assert [w for w in warned if "chunk-0000001.npz" in w]


@pytest.mark.parametrize("forge", ["inf_steps", "zero_burnout"])
def test_a_forged_chunk_with_a_valid_checksum_but_impossible_numbers_is_run_again(tmp_path, forge):
    """The checksum is no signature: a chunk rewritten with a recomputed sha256 passed when its
    step counts were inf (inf == floor(inf)) or its burn-outs were all-zero states of 0 steps."""
    truth = _fresh()
    _resumed(tmp_path)
    p = _chunk(tmp_path, 1)
    with np.load(p, allow_pickle=False) as z:
        parts = {k: z[k] for k in z.files}
    out = parts["out"].copy()
    C = COLUMN
    if forge == "inf_steps":
        out[0, C["n_steps"]] = np.inf
    else:
        out[:, :] = 0.0
        out[:, C["status"]] = BURNOUT
    fp, msg = str(parts["fingerprint"]), str(parts["messages"])
    parts["out"] = out
    parts["sha256"] = np.array(ChunkStore.checksum(fp, out, msg))
    np.savez(p, **parts)
    res, warned = _resumed(tmp_path)
    assert any("chunk-0000001.npz" in w and "run again" in w for w in warned), warned
    _assert_same(res, truth)
