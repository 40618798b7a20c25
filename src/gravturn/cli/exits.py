"""The exit codes of the ``gravturn`` command, and their text that every ``--help`` ends with."""

from __future__ import annotations

__all__ = ["EXIT_OK", "EXIT_INTERNAL", "EXIT_INPUT", "EXIT_EARLY_END", "EXIT_INFEASIBLE",
           "EXIT_NOT_CONVERGED", "EXIT_NOT_FOUND", "EXIT_INTERRUPTED", "EXIT_CODES_TEXT"]

EXIT_OK = 0
EXIT_INTERNAL = 1
EXIT_INPUT = 2
EXIT_EARLY_END = 3
EXIT_INFEASIBLE = 4
EXIT_NOT_CONVERGED = 5
EXIT_NOT_FOUND = 6
#: Ctrl-C (128 + SIGINT, as a shell reports it).
EXIT_INTERRUPTED = 130

EXIT_CODES_TEXT = """exit codes:
  0  success
  1  internal error (a bug; --debug shows the traceback)
  2  bad input (case file, option or value not accepted; the message names it)
  3  the flight ended early (ground impact, non-finite value, step collapse, step budget)
  4  two-point problem infeasible (the target is outside the achievable range)
  5  two-point problem not converged (a root was bracketed but not solved)
  6  two-point problem not found (no solution found; nothing proves there is none)
"""
