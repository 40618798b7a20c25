"""Per-object memo tables kept beside, not inside, frozen configuration objects.

A case's packed parameters and its prepared runs are computed once per case object and reused
(a sweep or a loop calls :func:`gravturn.simulate` on one case many times).  The tables are
keyed by the object's identity, with a weak reference that drops the entry when the object
goes, so the configuration objects hold no caches and stay plain values (equal cases share
nothing; a case is never mutated).
"""

from __future__ import annotations

import functools
import weakref
from typing import Any

__all__ = ["memo_of"]

_TABLES: dict[int, tuple[weakref.ref, dict]] = {}


def memo_of(obj: Any) -> dict:
    """The memo table of ``obj`` (a weakly referenceable object), created empty on first use."""
    key = id(obj)
    entry = _TABLES.get(key)
    if entry is not None and entry[0]() is obj:
        return entry[1]
    table: dict = {}
    _TABLES[key] = (weakref.ref(obj, functools.partial(_drop, key)), table)
    return table


def _drop(key: int, ref: weakref.ref, tables: dict = _TABLES) -> None:
    # ``tables`` bound at definition: at interpreter exit the module's globals may be gone
    entry = tables.get(key)
    if entry is not None and entry[0] is ref:  # not a newer object at the same address
        del tables[key]
