"""The numba cache directory (issue 13): never a fixed, predictable directory in the
world-writable temporary directory."""

import os
import subprocess
import sys
import tempfile

import pytest

from gravturn._cachepath import source_hash

import gravturn._jit as jit

PROBE = """
import os, stat, sys, warnings
warnings.simplefilter("always")
import gravturn._jit as j
d = j.CACHE_DIR
print(repr(d))
if d is not None:
    st = os.stat(d)
    print(oct(stat.S_IMODE(st.st_mode)), st.st_uid == os.getuid())
"""


@pytest.mark.skipif(not jit.JIT_ENABLED, reason="no numba cache without the JIT")
def test_unwritable_cache_falls_back_to_a_private_directory(tmp_path):
    blocker = tmp_path / "a-file"
    blocker.write_text("")  # a directory below a regular file cannot be made, even by root
    env = {k: v for k, v in os.environ.items()
           if k not in ("GRAVTURN_CACHE_DIR", "NUMBA_CACHE_DIR", "XDG_CACHE_HOME")}
    env["HOME"] = str(blocker / "home")
    env["XDG_CACHE_HOME"] = str(blocker / "cache")
    runs = []
    for _ in range(2):
        out = subprocess.run([sys.executable, "-c", PROBE], env=env, capture_output=True,
                             text=True, timeout=120)
        assert out.returncode == 0, out.stderr
        path_line, mode_line = out.stdout.strip().splitlines()
        path = eval(path_line)  # noqa: S307 - our own repr of a str
        assert mode_line == "0o700 True"
        predictable = os.path.join(tempfile.gettempdir(), f"gravturn-numba-{source_hash()}")
        assert path != predictable and not path.startswith(str(blocker))
        warning = [ln for ln in out.stderr.splitlines() if "RuntimeWarning" in ln]
        assert len(warning) == 1 and "not writable" in warning[0]
        runs.append(path)
        assert not os.path.exists(path)  # removed at exit
    assert runs[0] != runs[1]  # per process


def test_cache_dir_helper_in_process(tmp_path, monkeypatch):
    blocker = tmp_path / "f"
    blocker.write_text("")
    monkeypatch.setenv("GRAVTURN_CACHE_DIR", str(blocker / "x"))
    with pytest.warns(RuntimeWarning, match="not writable"):
        d = jit._cache_dir()
    assert d is not None and os.path.isdir(d) and (os.stat(d).st_mode & 0o777) == 0o700
    os.rmdir(d)
    monkeypatch.setenv("GRAVTURN_CACHE_DIR", str(tmp_path / "ok"))
    assert jit._cache_dir().startswith(str(tmp_path / "ok"))
