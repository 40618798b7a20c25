"""The command's one-line messages on stderr: ``gravturn: wrote PATH``, warnings and errors;
Python warnings shown in the same form."""

from __future__ import annotations

import sys
from typing import Iterable

__all__ = ["wrote", "warn_each", "error", "warning_line"]


def wrote(path: str, what: str = "") -> None:
    """Say on stderr that ``path`` was written (``what``: e.g. `` (12 points)``)."""
    print(f"gravturn: wrote {path}{what}", file=sys.stderr)


def warn_each(warnings: Iterable[str]) -> None:
    """One ``gravturn: warning:`` line for each of a result's warnings."""
    for w in warnings:
        print(f"gravturn: warning: {w}", file=sys.stderr)


def error(text: str) -> None:
    """One ``gravturn: error:`` line."""
    print(f"gravturn: error: {text}", file=sys.stderr)


def warning_line(message, category, filename, lineno, file=None, line=None) -> None:
    """Python warnings as the CLI's other messages: one line, no file name or source line
    (a stand-in for :func:`warnings.showwarning`)."""
    text = " ".join(str(message).split())
    print(f"gravturn: warning: {text}", file=file if file is not None else sys.stderr)
