"""A wait longer than half a second says what it is for on stderr (compiling kernels)."""

import time

from gravturn._announce import announce


def test_a_long_wait_is_announced_with_its_duration(capsys):
    with announce("compiling the kernels of method III, order 15 (once per machine)",
                  after=0.05):
        time.sleep(0.3)
    err = capsys.readouterr().err.splitlines()
    assert err[0] == "gravturn: compiling the kernels of method III, order 15 (once per machine)..."
    assert err[1].startswith("gravturn: compiling the kernels") and " done in 0." in err[1]


def test_a_short_wait_says_nothing(capsys):
    with announce("loading", after=0.5):
        time.sleep(0.01)
    time.sleep(0.6)  # the timer must have been cancelled, not merely late
    assert capsys.readouterr().err == ""


def test_quiet(capsys, monkeypatch):
    monkeypatch.setenv("GRAVTURN_QUIET", "1")
    with announce("compiling", after=0.01):
        time.sleep(0.1)
    assert capsys.readouterr().err == ""


def test_a_wait_for_what_the_cache_holds_says_loading_not_compiling(capsys, monkeypatch,
                                                                     tmp_path):
    """A step loop whose marker is in this machine's cache is announced as loaded (numba's
    import and its machine code can take over half a second), one that is not as compiled
    once per machine; the marker is left after the first."""
    from gravturn import _jit
    from gravturn._announce import compiling_or_loading
    from gravturn._cachepath import loop_marker
    from gravturn.series import warmup
    assert compiling_or_loading("the X loop", True) == \
        "loading the X loop (compiled on this machine before)"
    assert compiling_or_loading("the X loop", False) == \
        "compiling the X loop (once per machine)"
    monkeypatch.setattr(_jit, "CACHE_DIR", str(tmp_path))
    monkeypatch.setattr(warmup, "_DONE", set())
    monkeypatch.setattr(_jit, "JIT_ENABLED", True)
    slow = lambda: time.sleep(0.7)  # noqa: E731
    warmup._once("new", "the new loop", slow)
    open(loop_marker(str(tmp_path), "old"), "w").close()
    warmup._once("old", "the old loop", slow)
    err = capsys.readouterr().err.splitlines()
    assert err[0] == "gravturn: compiling the new loop (once per machine)..."
    assert err[2] == "gravturn: loading the old loop (compiled on this machine before)..."
    assert (tmp_path / "new-loop.compiled").exists()
