"""Saved results that re-run: every ``--json`` document of the CLI (and ``SweepResult.to_json``)
carries its ``kind``, the whole ``case`` and the ``settings`` of the run, and :func:`rerun` runs
it again from that alone::

    gravturn solve --preset paper-regular --target u1=2000 --free launch_angle=76:89 --json > r.json
    >>> res = gt.rerun("r.json")          # a TPBVPResult equal to the saved one
"""

from __future__ import annotations

import copy
import json
import os
from pathlib import Path
from typing import Any

from .caseio import case_from_dict, case_to_dict
from .errors import InputError

__all__ = ["rerun", "document", "KINDS"]

#: The kinds of saved results :func:`rerun` reads.
KINDS = ("gravturn.simulate", "gravturn.solve", "gravturn.envelope", "gravturn.compare",
         "gravturn.sweep")


def document(kind: str, case: Any, settings: dict[str, Any], body: dict[str, Any]) -> dict:
    """A saved result: ``body`` with ``kind``, ``case`` (the raw case dict) and ``settings``."""
    d = {"kind": kind, "case": case_to_dict(case), "settings": dict(settings)}
    d.update({k: v for k, v in body.items() if k not in d})
    return d


def _load(source: str | os.PathLike | dict) -> dict:
    if isinstance(source, dict):
        return source
    text = str(source)
    if not text.lstrip().startswith("{"):
        try:
            text = Path(source).read_text()
        except OSError as e:
            raise InputError("saved result", str(source), "a readable JSON file or JSON text",
                             e.strerror) from None
    try:
        return json.loads(text)
    except ValueError as e:
        raise InputError("saved result", text[:40], "JSON written by gravturn", str(e)) from None


def rerun(source: str | os.PathLike | dict) -> Any:
    """Run a saved result again: a JSON file, JSON text or the parsed dict.

    Returns the new result (a Trajectory, TPBVPResult, Envelope, Comparison or SweepResult).
    """
    d = _load(source)
    kind = d.get("kind") if isinstance(d, dict) else None
    if kind not in KINDS:
        raise InputError("saved result kind", kind, "one of " + ", ".join(KINDS))
    if kind == "gravturn.sweep":
        from .sweep import SweepResult
        return SweepResult.from_dict(d).rerun(progress=False)
    if "case" not in d or "settings" not in d:
        raise InputError("saved result", kind, "a document with its case and settings")
    case = case_from_dict(copy.deepcopy(d["case"]), source=str(d["case"].get("name", "saved")))
    s = d["settings"]
    if kind == "gravturn.simulate":
        from .simulate import simulate
        return simulate(case, s["method"], tol=s["tol"], max_steps=s["max_steps"],
                        t_end=s.get("t_end"))
    if kind == "gravturn.solve":
        from .tpbvp import solve
        return solve(case, s["target"], s["free"], pair=s["pair"], tol=s["tol"],
                     points=s["points"], t2_frac=s["t2_frac"], max_steps=s["max_steps"],
                     recipe=s.get("recipe"))
    if kind == "gravturn.envelope":
        from .tpbvp import envelope
        return envelope(case, s["free"], s["quantity"], method=s["method"], tol=s["tol"],
                        points=s["points"], max_steps=s["max_steps"])
    from .compare import compare
    return compare(case, tol=s["tol"], orders=tuple(s["orders"]), n_times=s["n_times"],
                   max_steps=s["max_steps"])
