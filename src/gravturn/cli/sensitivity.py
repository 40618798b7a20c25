"""The ``sensitivity`` command: the derivatives of the end of a flight with respect to case
keys (:func:`gravturn.sensitivity`), and at the events located (``--event``, the case's
``[[event]]`` tables), as tables with units or one JSON document."""

from __future__ import annotations

import argparse

from .exits import EXIT_OK
from .inputs import read_case_with_events
from .stderr import warn_each

__all__ = ["cmd_sensitivity"]


def cmd_sensitivity(args: argparse.Namespace) -> int:
    """``gravturn sensitivity``: the table of derivatives (or ``--json``, the saved result
    that ``gt.rerun`` runs again)."""
    from ..sensitivities import sensitivity
    case = read_case_with_events(args)  # (the --event events saved with the case)
    res = sensitivity(case, args.wrt, method=args.method, tol=args.tol, order=args.order)
    if args.json:
        from ..report import to_json
        print(to_json(res.to_dict()))
    else:
        print(res.table(warnings=False))
    warn_each(res.trajectory.warnings)
    warn_each(res.warnings)  # (an orbit quantity without derivatives: an escape orbit)
    located = {name for name, _ in res.events}
    warn_each(f"the event {e.name!r} was not located: the flight does not reach it (or ends "
              f"before), so it has no derivatives" for e in case.events if e.name not in located)
    return EXIT_OK
