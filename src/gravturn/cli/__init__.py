"""The ``gravturn`` command line: a thin layer over the public API.

Exit codes (also printed by ``gravturn --help``)::

    0  success
    1  internal error (a bug: please report it; --debug shows the traceback)
    2  bad input: a case file, option or value that is not accepted (the message names it)
    3  the flight ended early: ground impact, non-finite value, step collapse, step budget
    4  two-point problem infeasible: the target is outside the achievable range
    5  two-point problem not converged: a root was bracketed but not solved
    6  two-point problem not found: the search found no solution and nothing proves there is
       none (a step budget that ended the flights, a k-parameter search that met no root)

The package: :mod:`~gravturn.cli.parser` (the arguments of every subcommand),
:mod:`~gravturn.cli.flights` (simulate, propagate, report), :mod:`~gravturn.cli.accuracy`
(paper, compare), :mod:`~gravturn.cli.twopoint` (solve, envelope), :mod:`~gravturn.cli.sweep`,
:mod:`~gravturn.cli.sensitivity`;
below them :mod:`~gravturn.cli.inputs` (the case, events, step budget),
:mod:`~gravturn.cli.outputs` (output paths checked, files written),
:mod:`~gravturn.cli.stderr` (one-line messages) and :mod:`~gravturn.cli.exits` (exit codes).
This module is :func:`main`: the subcommand dispatched, and every error as one line and an
exit code.
"""

from __future__ import annotations

import os
import sys
import traceback
import warnings
from typing import Sequence

from ..errors import GravturnError, InputError
from .accuracy import cmd_compare, cmd_paper
from .exits import (EXIT_CODES_TEXT, EXIT_EARLY_END, EXIT_INFEASIBLE, EXIT_INPUT, EXIT_INTERNAL,
                    EXIT_INTERRUPTED, EXIT_NOT_CONVERGED, EXIT_NOT_FOUND, EXIT_OK)
from .flights import cmd_propagate, cmd_report, cmd_simulate
from .inputs import parse_event
from .parser import build_parser
from .sensitivity import cmd_sensitivity
from .stderr import error, warning_line
from .sweep import cmd_sweep
from .twopoint import cmd_envelope, cmd_solve

__all__ = ["main", "run", "choose_step_loops", "build_parser", "parse_event", "EXIT_OK", "EXIT_INTERNAL", "EXIT_INPUT",
           "EXIT_EARLY_END", "EXIT_INFEASIBLE", "EXIT_NOT_CONVERGED", "EXIT_NOT_FOUND",
           "EXIT_CODES_TEXT"]

#: The function of each subcommand: its parsed arguments in, its exit code out.
COMMANDS = {"simulate": cmd_simulate, "propagate": cmd_propagate, "report": cmd_report,
            "paper": cmd_paper, "compare": cmd_compare,
            "solve": cmd_solve, "envelope": cmd_envelope, "sweep": cmd_sweep,
            "sensitivity": cmd_sensitivity}


def run() -> int:
    """The ``gravturn`` console script (and ``python -m gravturn.cli``): the process's step
    loops chosen for its command (:func:`choose_step_loops`), then :func:`main`."""
    command = next((a for a in sys.argv[1:] if a in COMMANDS), None)
    if command is not None:
        choose_step_loops(command)
    return main()


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``gravturn`` console script; returns the exit code."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if not args.command:
        parser.print_help()
        return EXIT_INPUT
    shown = warnings.showwarning
    warnings.showwarning = warning_line  # one line each, no source line of gravturn's
    try:
        return COMMANDS[args.command](args)
    except InputError as e:
        _traceback(args)
        error(str(e))
        return EXIT_INPUT
    except GravturnError as e:
        _traceback(args)
        error(str(e))
        return EXIT_EARLY_END
    except KeyboardInterrupt:
        print("gravturn: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except BrokenPipeError:  # output piped into a reader that stopped (e.g. head)
        try:
            sys.stdout = open(os.devnull, "w")
        except OSError:
            pass
        return EXIT_OK
    except Exception as e:  # noqa: BLE001 - the last line of defence: one line, exit 1
        _traceback(args)
        print(f"gravturn: internal error: {type(e).__name__}: {e} (run with --debug for the "
              f"traceback)", file=sys.stderr)
        return EXIT_INTERNAL
    finally:
        warnings.showwarning = shown


#: The commands that fly a handful of trajectories: their step loops run interpreted (numba is
#: neither imported nor compiling; the coefficient kernels are the same compiled ones, the
#: numbers the same).  Measured on this project's machine (docs/benchmarks.md, "Cold start"):
#: ``simulate`` 0.9 s interpreted against 1.5 s compiled and cached, 13 s compiling.
INTERPRETED = ("simulate", "propagate", "report", "paper", "compare", "sensitivity")
#: The commands that fly tens to hundreds of trajectories: compiled loops if they are in this
#: machine's cache already, else interpreted (a one-off command does not wait for numba).
CACHED_OR_INTERPRETED = ("solve", "envelope")


def choose_step_loops(command: str) -> None:
    """Choose how the step loops of ``command`` run: interpreted (``GRAVTURN_NO_JIT=1`` for
    this process) for :data:`INTERPRETED`, and for :data:`CACHED_OR_INTERPRETED` unless this
    machine's cache holds the compiled loop; compiled (numba, once per machine) otherwise --
    ``sweep``, whose batch loop runs thousands of trajectories.  Nothing is chosen when the
    user set ``GRAVTURN_NO_JIT`` or the kernels are imported already (``main`` called in a
    Python session): the choice made then stays."""
    if os.environ.get("GRAVTURN_NO_JIT", "").strip() or "gravturn._jit" in sys.modules:
        return
    from .._cachepath import loops_cached
    if command in INTERPRETED or (command in CACHED_OR_INTERPRETED and not loops_cached()):
        os.environ["GRAVTURN_NO_JIT"] = "1"
        # the interpreted kernels follow numba's numpy error model: a division by zero or an
        # overflow gives inf or nan (whose status the step loop reports), silently, as
        # compiled (their math functions: gravturn._jit.kmath)
        import numpy as np
        np.seterr(all="ignore")


def _traceback(args) -> None:
    """With ``--debug``, the traceback of the error being handled."""
    if args.debug:
        traceback.print_exc()
