"""The run's inputs read from the arguments: the case (a case file or ``--preset``, with its
``--set`` overrides), the ``--event`` specs, the ``--max-steps`` bound."""

from __future__ import annotations

import argparse

from ..errors import InputError
from ..model import MAX_STEPS

__all__ = ["check_max_steps", "parse_event", "read_case", "read_case_with_events"]


def check_max_steps(args: argparse.Namespace) -> None:
    """Refuse a ``--max-steps`` outside 1 to :data:`gravturn.model.MAX_STEPS`."""
    v = getattr(args, "max_steps", None)
    if v is not None and not 1 <= v <= MAX_STEPS:
        raise InputError("--max-steps", v, f"an integer, 1 <= max_steps <= {MAX_STEPS:.0e}")


_EVENT_SPEC = "KIND=VALUE[:DIRECTION][:terminal], e.g. altitude=1e4:rising:terminal or apogee"


def parse_event(spec: str):
    """An ``--event`` value as a :class:`gravturn.Event`: ``KIND=VALUE``, then optionally
    ``:DIRECTION`` (rising, falling, both) and ``:terminal``; ``apogee`` needs no value."""
    from ..events import KINDS, Event
    head, *mods = spec.split(":")
    kind, eq, raw = (part.strip() for part in head.partition("="))
    if kind not in KINDS:
        raise InputError("--event", spec, _EVENT_SPEC + "; KIND one of " + ", ".join(KINDS))
    if not eq and kind != "apogee":
        raise InputError("--event", spec, _EVENT_SPEC, f"{kind} needs a value")
    kw: dict = {"kind": kind}
    if eq:
        try:
            kw["value"] = float(raw)
        except ValueError:
            raise InputError("--event", spec, _EVENT_SPEC, f"{raw!r} is not a number") from None
    for m in (m.strip() for m in mods):
        if m == "terminal" and "terminal" not in kw:
            kw["terminal"] = True
        elif m in ("rising", "falling", "both") and "direction" not in kw \
                and "terminal" not in kw:
            kw["direction"] = m
        else:
            raise InputError("--event", spec, _EVENT_SPEC, f"{m!r} is not expected there")
    try:
        return Event(**kw)
    except InputError as e:
        raise InputError("--event", spec, e.allowed, f"{e.field}: {e.reason}" if e.reason
                         else e.field) from None


def read_case(args: argparse.Namespace):
    """The case of the arguments: the case file or ``--preset`` (one of them), with the
    ``--set`` overrides applied."""
    from ..caseio import load_case, preset
    if args.case and args.preset:
        raise InputError("CASE/--preset", f"{args.case} and --preset {args.preset}",
                         "a case file or --preset NAME, not both")
    if args.preset:
        return preset(args.preset, args.overrides)
    if not args.case:
        raise InputError("CASE", None, "a TOML case file or --preset NAME")
    return load_case(args.case, args.overrides)


def read_case_with_events(args: argparse.Namespace):
    """The case of the arguments with the ``--event`` events added to its own (so that the
    saved case holds them: a rerun flies them again).  The events are read first: a bad one
    is refused before the case file is read."""
    events = tuple(parse_event(s) for s in args.events)
    case = read_case(args)
    return case.replace(events=case.events + events) if events else case
