"""Fuzzing resume directories (issue 13): whatever a resume directory holds, a resumed sweep
returns exactly what a fresh run returns, or refuses the directory with an InputError; it never
raises anything else and never uses a damaged or foreign chunk.

Each example fills a directory with a real sweep, then applies 1-4 drawn damages (truncation,
bit flips, zero fill, random bytes, a chunk of another sweep, swapped or deleted chunks, a
directory or a symlink to /dev/zero in a chunk's place, a damaged or foreign manifest,
left-over temporary files) and resumes: 40 examples in the default set, 120 in the full run
(``-m slow``); ``HYPOTHESIS_PROFILE=long`` runs ten times more of each.
"""

from __future__ import annotations

import os
import shutil
import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import gravturn as gt
from gravturn.errors import GravturnError, InputError

LONG = os.environ.get("HYPOTHESIS_PROFILE") == "long"
K = 10 if LONG else 1
PAPER = gt.preset("paper-regular")
PARAMS = {"launch.gamma_deg": np.linspace(80.0, 89.0, 12)}
KW = dict(tol=1e-7, chunk_size=4, workers=1, progress=False)
NCHUNKS = 3
COUNT = {"resumes": 0, "refused": 0, "damages": 0, "resumes_full": 0}
#: examples of the fuzz test: the default set's, and its full twin's (-m slow)
FAST, FULL = 40, 120


def _run(d=None, case=PAPER):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        return gt.sweep(case, PARAMS, resume_dir=d, **KW)


@pytest.fixture(scope="module")
def fixtures(tmp_path_factory):
    """The fresh truth, and directories of this sweep and of another (cd = 0.5)."""
    truth = _run()
    good = tmp_path_factory.mktemp("good")
    _run(good)
    d = gt.case_to_dict(PAPER)
    d["vehicle"]["cd"] = 0.5
    foreign = tmp_path_factory.mktemp("foreign")
    _run(foreign, gt.case_from_dict(d))
    return truth, good, foreign, tmp_path_factory


def _chunk(d, k):
    return d / f"chunk-{k:07d}.npz"


DAMAGES = ["truncate", "flip", "zeros", "random", "foreign", "swap", "delete", "directory",
           "devzero", "manifest_garbage", "manifest_delete", "manifest_foreign", "tmpfile",
           "empty"]


def _damage(draw, d, foreign, kind):
    k = draw(st.integers(0, NCHUNKS - 1))
    p = _chunk(d, k)
    if kind in ("truncate", "flip", "zeros", "random", "empty") and p.is_file():
        data = bytearray(p.read_bytes())
        if kind == "truncate":
            data = data[:draw(st.integers(0, max(0, len(data) - 1)))]
        elif kind == "flip" and data:
            i = draw(st.integers(0, len(data) - 1))
            data[i] ^= 1 << draw(st.integers(0, 7))
        elif kind == "zeros":
            data = bytearray(len(data))
        elif kind == "random":
            data = bytearray(draw(st.binary(min_size=0, max_size=2000)))
        else:
            data = bytearray()
        p.write_bytes(bytes(data))
    elif kind == "foreign":
        q = _chunk(foreign, draw(st.integers(0, NCHUNKS - 1)))
        if p.is_dir():
            shutil.rmtree(p)
        elif p.exists() or p.is_symlink():
            p.unlink()
        shutil.copy(q, p)
    elif kind == "swap":
        j = draw(st.integers(0, NCHUNKS - 1))
        q = _chunk(d, j)
        if p.is_file() and q.is_file() and j != k:
            a, b = p.read_bytes(), q.read_bytes()
            p.write_bytes(b)
            q.write_bytes(a)
    elif kind == "delete":
        if p.is_dir():
            shutil.rmtree(p)
        elif p.exists() or p.is_symlink():
            p.unlink()
    elif kind == "directory":
        if p.is_file() or p.is_symlink():
            p.unlink()
        p.mkdir(exist_ok=True)
    elif kind == "devzero":
        if p.is_dir():
            shutil.rmtree(p)
        elif p.exists() or p.is_symlink():
            p.unlink()
        p.symlink_to("/dev/zero")
    elif kind == "manifest_garbage":
        (d / "manifest.json").write_bytes(draw(st.binary(max_size=200)))
    elif kind == "manifest_delete":
        (d / "manifest.json").unlink(missing_ok=True)
    elif kind == "manifest_foreign":
        shutil.copy(foreign / "manifest.json", d / "manifest.json")
    elif kind == "tmpfile":
        (d / f".chunk-{k:07d}.npz.{draw(st.integers(0, 99))}.tmp").write_bytes(b"partial")


def _settings(n):
    return settings(max_examples=n * K, deadline=None, derandomize=True, database=None,
                    suppress_health_check=list(HealthCheck))


@_settings(FAST)
@given(data=st.data())
def test_fuzz_resume_directories(fixtures, data):
    _damage_and_resume(fixtures, data.draw)


@pytest.mark.slow  # the full run; test_fuzz_resume_directories is its fast twin (same damages)
@_settings(FULL)
@given(data=st.data())
def test_fuzz_resume_directories_full(fixtures, data):
    COUNT["resumes_full"] += 1
    _damage_and_resume(fixtures, data.draw)


def _damage_and_resume(fixtures, draw):
    truth, good, foreign, factory = fixtures
    d = factory.mktemp("fuzz")
    shutil.copytree(good, d, dirs_exist_ok=True)
    kinds = draw(st.lists(st.sampled_from(DAMAGES), min_size=1, max_size=4))
    for kind in kinds:
        _damage(draw, d, foreign, kind)
        COUNT["damages"] += 1
    COUNT["resumes"] += 1
    try:
        res = _run(d)
    except InputError as e:  # a directory of another sweep, or a chunk place that is a
        COUNT["refused"] += 1  # directory: refused in one line, before any computation
        msg = str(e)
        assert "\n" not in msg.strip()
        assert ("manifest_foreign" in kinds and "another sweep" in msg) or \
            ("directory" in kinds and "is a directory" in msg), (kinds, msg)
        return
    except GravturnError as e:  # pragma: no cover - any other refusal is a finding
        raise AssertionError(f"{kinds}: {type(e).__name__}: {e}") from None
    assert res.status.tolist() == truth.status.tolist(), kinds
    for k in ("t", "x", "z", "u", "w", "mass", "n_steps", "error_estimate"):
        assert np.array_equal(getattr(res, k), getattr(truth, k), equal_nan=True), (kinds, k)
    assert res.messages == truth.messages
    # and the directory now holds verified chunks: a second resume loads and equals them
    again = _run(d)
    assert np.array_equal(again.z, truth.z, equal_nan=True)


def test_zz_fuzz_resume_counts():
    print(f"fuzzed resume directories: {COUNT}")
    fast = COUNT["resumes"] - COUNT["resumes_full"]
    if not fast:
        pytest.skip("the fuzz test did not run in this session (-k?)")
    assert fast >= FAST * K


@pytest.mark.slow  # the count of the full run; test_zz_fuzz_resume_counts counts the fast one
def test_zz_fuzz_resume_counts_full():
    print(f"fuzzed resume directories: {COUNT}")
    if not COUNT["resumes_full"]:
        pytest.skip("the full fuzz test did not run in this session (-k?)")
    assert COUNT["resumes_full"] >= FULL * K
