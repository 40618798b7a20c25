"""What the command writes: every output path checked before the run (extension, directory,
no input or other output, ``--no-clobber``), files and figures written and said on stderr, and
the JSON document of a result on stdout."""

from __future__ import annotations

import argparse
import os
from pathlib import Path
from typing import Sequence

from ..errors import InputError
from .stderr import wrote

__all__ = ["PLOT_EXTENSIONS", "CSV_EXTENSIONS", "OUT_EXTENSIONS", "HTML_EXTENSIONS",
           "check_outputs", "try_write", "save_plot", "write_text", "print_document"]

#: Allowed extensions of each kind of output (the path is used exactly as given).
PLOT_EXTENSIONS = (".png", ".pdf", ".svg")
CSV_EXTENSIONS = (".csv",)
OUT_EXTENSIONS = (".csv", ".json", ".nc")
HTML_EXTENSIONS = (".html", ".htm")


def _same(a: str, b: str) -> bool:
    """Whether two paths name one file (the same inode, or the same resolved path)."""
    try:
        if os.path.exists(a) and os.path.exists(b):
            return os.path.samefile(a, b)
    except OSError:
        pass
    return os.path.realpath(a) == os.path.realpath(b)


def _inside(path: str, directory: str) -> bool:
    d = os.path.realpath(directory)
    return os.path.commonpath([os.path.realpath(path), d]) == d


def check_outputs(args: argparse.Namespace, outputs: Sequence[tuple[str, str | None, tuple]],
                  resume: str | None = None) -> None:
    """Refuse, before the run, every output path that could not be written as asked.

    ``outputs`` are (option, path or None, allowed extensions).  A path is used exactly as given:
    it must end in an allowed extension, name no directory, lie in an existing writable
    directory, be no input of the run (the case file), no other output and not inside the
    ``--resume`` directory; with ``--no-clobber`` it must not exist.
    """
    case = getattr(args, "case", None)
    seen: list[tuple[str, str]] = []
    if resume is not None:
        _check_resume(resume, case)
    for opt, path, allowed in outputs:
        if path is None:
            continue
        parent = _check_path(opt, path, allowed, case, resume)
        for other_opt, other in seen:
            if _same(path, other):
                raise InputError(opt, path, f"a path other than that of {other_opt} "
                                 "(two outputs, two files)")
        if getattr(args, "no_clobber", False) and os.path.lexists(path):
            raise InputError(opt, path, "a path that does not exist yet (--no-clobber)")
        try_write(opt, path, parent)
        seen.append((opt, path))


def _check_resume(resume: str, case: str | None) -> None:
    """Refuse a ``--resume`` directory that is blank, a file, the case file or not writable."""
    if not resume.strip():
        raise InputError("--resume", resume, "a directory path")
    if os.path.exists(resume) and not os.path.isdir(resume):
        raise InputError("--resume", resume, "a directory (this path is a file)")
    if case and _same(resume, case):
        raise InputError("--resume", resume, "a directory other than the case file")
    top = os.path.abspath(resume)
    while not os.path.exists(top):  # the nearest existing ancestor is made writable
        top = os.path.dirname(top)
    if not os.path.isdir(top) or not os.access(top, os.W_OK | os.X_OK):
        raise InputError("--resume", resume, "a writable directory",
                         f"{top} is not a writable directory")


def _check_path(opt: str, path: str, allowed: tuple, case: str | None,
                resume: str | None) -> str:
    """Refuse one output path that is blank, a directory, of another extension, in no writable
    directory, read-only, the case file or inside ``resume``; return its directory."""
    if not path.strip():
        raise InputError(opt, path, "a file path")
    if path.endswith(os.sep) or os.path.isdir(path):
        raise InputError(opt, path, "a file path, not a directory")
    ext = os.path.splitext(path)[1].lower()
    if ext not in allowed:
        raise InputError(opt, path, "a path ending in " + ", ".join(allowed),
                         "the path is used as given, no extension is added")
    parent = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(parent):
        raise InputError(opt, path, "a path in an existing directory",
                         f"no directory {parent}")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise InputError(opt, path, "a path in a writable directory",
                         f"{parent} is not writable")
    if os.path.exists(path) and not os.access(path, os.W_OK):
        raise InputError(opt, path, "a writable file", "the file is read-only")
    if case and _same(path, case):
        raise InputError(opt, path, "a path other than the case file (an input of the run)")
    if resume is not None and _inside(path, resume):
        raise InputError(opt, path, "a path outside the --resume directory")
    return parent


def try_write(opt: str, path: str, parent: str) -> None:
    """Create and remove a file beside ``path``: os.access says yes to root everywhere, and a
    file system can refuse files anyway (/sys, /proc, read-only mounts); find it out before
    the run, not after."""
    import tempfile
    try:
        fd, tmp = tempfile.mkstemp(dir=parent, prefix=".gravturn-", suffix=".probe")
        os.close(fd)
        os.unlink(tmp)
    except OSError as e:
        raise InputError(opt, path, "a path in a directory where files can be written",
                         e.strerror or str(e)) from None


def save_plot(fig, path: str) -> None:
    """Save the figure ``fig`` of :mod:`gravturn.plots` as ``path`` (``--plot``), close it and
    say so."""
    from .. import plots
    try:
        plots.save(fig, path)
    except OSError as e:
        raise InputError("--plot", path, "a writable file path", e.strerror) from None
    finally:
        plots.close(fig)
    wrote(path)


def write_text(opt: str, path: str, text: str, what: str = "") -> None:
    """Write ``text`` as the file ``path`` of option ``opt`` (UTF-8) and say so."""
    try:
        Path(path).write_text(text, encoding="utf-8")
    except OSError as e:
        raise InputError(opt, path, "a writable file path", e.strerror) from None
    wrote(path, what)


def print_document(kind: str, case, settings: dict, data: dict) -> None:
    """Print a result as one JSON object on stdout: the saved-result document of
    :func:`gravturn.results.document` (its kind, the case, the settings, the data)."""
    from ..report import to_json
    from ..results import document
    print(to_json(document(kind, case, settings, data)))
