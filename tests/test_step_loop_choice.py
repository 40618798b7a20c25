"""How the ``gravturn`` command runs its step loops (gravturn.cli.choose_step_loops): the
commands that fly a handful of trajectories interpret them (numba neither imported nor
compiling) with the same numbers as the compiled loops; solve and envelope use the compiled
loop when this machine's cache holds it; sweep always compiles."""

import json
import os
import subprocess
import sys

import pytest

from gravturn import _jit
from gravturn._cachepath import kernel_cache_path, loop_marker

RUN = ("import sys, json; from gravturn.cli import run; sys.argv = ['gravturn'] + "
       "json.loads(sys.argv[1]); rc = run(); "
       "print('numba' in sys.modules, file=sys.stderr); sys.exit(rc)")


def _command(argv, **env):
    """The console script's entry point run in a fresh process: (exit code, stdout, whether
    numba was imported)."""
    e = {k: v for k, v in os.environ.items() if k != "GRAVTURN_NO_JIT"}
    e.update(env)
    out = subprocess.run([sys.executable, "-c", RUN, json.dumps(argv)], capture_output=True,
                         text=True, timeout=600, env=e)
    return out.returncode, out.stdout, out.stderr.strip().splitlines()[-1] == "True"


@pytest.mark.skipif(not _jit.JIT_ENABLED, reason="the compiled loops need numba")
@pytest.mark.parametrize("argv", [
    ["simulate", "--preset", "paper-regular", "--json"],
    pytest.param(["simulate", "--preset", "paper-regular", "--method", "I", "--tol", "1e-9",
                  "--json"], marks=pytest.mark.slow),
    # from rest: the hand-written kernel
    pytest.param(["simulate", "--preset", "paper", "--json"], marks=pytest.mark.slow),
    # the global series beyond its radius: logarithms of negative numbers, nan both ways
    ["compare", "--preset", "paper-regular", "--json"],
])
def test_one_trajectory_commands_interpret_the_loops_with_the_compiled_numbers(argv):
    """simulate imports no numba, and its document equals the compiled loops' to the bit."""
    code, text, numba = _command(argv)
    assert code == 0 and not numba
    code_c, text_c, numba_c = _command(argv, GRAVTURN_NO_JIT="0")
    assert code_c == 0 and numba_c

    def numbers(t):
        def strip(x):  # the timings of the runs differ, and nan is not nan
            if isinstance(x, dict):
                return {k: strip(v) for k, v in x.items() if k not in ("timing", "time_s")}
            if isinstance(x, list):
                return [strip(v) for v in x]
            return "nan" if isinstance(x, float) and x != x else x
        return strip(json.loads(t))
    assert numbers(text) == numbers(text_c)


def _choice(command, **env):
    """``GRAVTURN_NO_JIT`` as choose_step_loops leaves it for ``command`` in a fresh process."""
    e = {k: v for k, v in os.environ.items() if k != "GRAVTURN_NO_JIT"}
    e.update(env)
    code = ("import os, sys; from gravturn.cli import choose_step_loops; "
            "choose_step_loops(sys.argv[1]); print(os.environ.get('GRAVTURN_NO_JIT', ''))")
    out = subprocess.run([sys.executable, "-c", code, command], capture_output=True, text=True,
                         timeout=120, env=e, check=True)
    return out.stdout.strip()


def test_solve_compiles_only_what_the_cache_holds(tmp_path):
    """solve and envelope interpret the loops until the compiled one is cached, then use it;
    the one-trajectory commands always interpret; sweep always compiles; the user's own
    GRAVTURN_NO_JIT is kept."""
    env = {"GRAVTURN_CACHE_DIR": str(tmp_path)}
    assert _choice("solve", **env) == "1" and _choice("envelope", **env) == "1"
    assert _choice("simulate", **env) == "1" and _choice("sweep", **env) == ""
    marker = loop_marker(kernel_cache_path(str(tmp_path)), "step")
    os.makedirs(os.path.dirname(marker), exist_ok=True)
    open(marker, "w").close()
    assert _choice("solve", **env) == "" and _choice("envelope", **env) == ""
    assert _choice("simulate", **env) == "1"
    assert _choice("simulate", GRAVTURN_NO_JIT="0", **env) == "0"
    assert _choice("sweep", GRAVTURN_NO_JIT="1", **env) == "1"


@pytest.mark.skipif(not _jit.JIT_ENABLED or _jit.CACHE_DIR is None
                    or _jit.CACHE_DIR != kernel_cache_path(),
                    reason="the marker is written beside numba's disk cache")
def test_compiling_the_step_loop_leaves_the_marker():
    """The compiled loop, once in the disk cache, is marked so (what solve reads); here the
    test session's cache, where the loop is compiled already (a fresh process loads it)."""
    marker = loop_marker(_jit.CACHE_DIR, "step")
    if os.path.exists(marker):
        os.remove(marker)
    subprocess.run([sys.executable, "-c", "from gravturn.series import warmup; "
                    "warmup.step_loop(8)"], check=True, timeout=600,
                   env={k: v for k, v in os.environ.items() if k != "GRAVTURN_NO_JIT"})
    assert os.path.exists(marker)
