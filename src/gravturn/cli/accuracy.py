"""The accuracy commands: ``paper`` (the paper's Tables 1-3 and errata recomputed from its own
formulas) and ``compare`` (every method against the numerical reference)."""

from __future__ import annotations

import argparse

from ..errors import InputError
from .exits import EXIT_OK
from .inputs import check_max_steps, read_case
from .outputs import PLOT_EXTENSIONS, check_outputs, print_document, save_plot
from .stderr import warn_each

__all__ = ["cmd_paper", "cmd_compare"]


def cmd_paper(args: argparse.Namespace) -> int:
    """``gravturn paper``: Tables 1-3 and the errata."""
    from .. import paper
    from ..report import paper_report, to_json
    d = paper.reproduce()
    if args.json:
        print(to_json(d))
    else:
        from ..richreport import emit, paper_tables
        emit(lambda: paper_report(d), lambda: paper_tables(d))
    return EXIT_OK


def cmd_compare(args: argparse.Namespace) -> int:
    """``gravturn compare``: every method and its global series against the reference;
    ``--model``: the case flown flat, round and round and rotating."""
    if args.model:
        return _compare_models(args)
    from ..comparison import compare
    try:
        orders = tuple(int(v) for v in args.orders.split(","))
    except ValueError:
        raise InputError("--orders", args.orders,
                         "comma-separated integers, e.g. 5,10,20") from None
    check_max_steps(args)
    check_outputs(args, [("--plot", args.plot, PLOT_EXTENSIONS)])
    case = read_case(args)
    res = compare(case, tol=args.tol, orders=orders, n_times=args.times, max_steps=args.max_steps)
    if args.plot is not None:
        from .. import plots
        save_plot(plots.plot_convergence(res), args.plot)
    if args.json:
        print_document("gravturn.compare", case, {
            "tol": args.tol, "orders": list(orders), "n_times": args.times,
            "max_steps": args.max_steps}, res.to_dict())
    else:
        from ..richreport import compare_tables, emit
        emit(res.report, lambda: compare_tables(res))
    warn_each(res.warnings)
    return EXIT_OK


def _compare_models(args: argparse.Namespace) -> int:
    """``gravturn compare --model``: the burn-out of the flat, round and rotating earths."""
    from ..model_error import compare_models
    check_max_steps(args)
    if args.plot is not None:
        raise InputError("--plot", args.plot, "no --plot with --model (a table, no figure)")
    case = read_case(args)
    res = compare_models(case, tol=args.tol, max_steps=args.max_steps)
    if args.json:
        print_document("gravturn.compare_models", case, {
            "method": res.method, "tol": args.tol, "max_steps": args.max_steps}, res.to_dict())
    else:
        print(res.report())
    return EXIT_OK
