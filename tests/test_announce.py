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
