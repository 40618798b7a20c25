"""Case files and text read: a regular file of at most :data:`MAX_CASE_BYTES`, UTF-8, TOML;
the built-in presets; each with its ``--set`` overrides applied before the case is validated.
"""

from __future__ import annotations

import os
import stat
import tomllib
from pathlib import Path
from typing import Any, Iterable

from ..errors import CaseFileError, InputError
from ..model import Case
from ..presets import PRESETS, preset_dict
from .build import case_from_dict
from .overrides import apply_overrides

__all__ = ["MAX_CASE_BYTES", "preset_names", "preset", "load_case", "loads_case"]

#: Largest case file read, bytes (a case file is a few hundred bytes; ``/dev/zero`` or a
#: mistaken multi-gigabyte path must not be read until memory runs out).
MAX_CASE_BYTES = 1 << 20


def preset_names() -> tuple[str, ...]:
    """Names of the built-in presets."""
    return tuple(PRESETS)


def _overrides(overrides: Any) -> tuple[str, ...]:
    """``overrides`` as a tuple of strings, or an InputError naming the argument."""
    allowed = "a list or tuple of 'section.key=value' strings (e.g. ['vehicle.cd=0.2'])"
    if isinstance(overrides, (str, bytes, dict)):
        raise InputError("overrides", overrides, allowed)
    try:
        return tuple(overrides)
    except TypeError:  # not iterable (None, a number)
        raise InputError("overrides", overrides, allowed) from None


def preset(name: str, overrides: Iterable[str] = ()) -> Case:
    """A built-in case by name, with optional ``--set`` overrides.

    Parameters
    ----------
    name : str
        One of :func:`preset_names` (see :mod:`gravturn.presets`).
    overrides : sequence of str, optional
        ``section.key=value`` strings, as ``--set`` takes them.

    Returns
    -------
    Case
        The validated case.

    Raises
    ------
    InputError
        For an unknown name, overrides that are not a list of strings, or an invalid value.
    """
    if not isinstance(name, str) or name not in PRESETS:
        raise InputError("preset", name, "one of " + ", ".join(PRESETS))
    overrides = _overrides(overrides)
    d = preset_dict(name)
    return case_from_dict(apply_overrides(d, overrides), source=f"preset {name}")


def load_case(path: str | Path, overrides: Iterable[str] = ()) -> Case:
    """Read a TOML case file, apply ``section.key=value`` overrides, validate, return a Case.

    Parameters
    ----------
    path : str or os.PathLike
        A regular file of UTF-8 TOML text, at most :data:`MAX_CASE_BYTES` (1 MiB).
    overrides : sequence of str, optional
        ``section.key=value`` strings, as ``--set`` takes them.

    Returns
    -------
    Case
        The validated case, named after the file unless it has a ``name``.

    Raises
    ------
    CaseFileError
        A file that is missing, not a regular file (a directory, a device, a pipe), larger than
        the cap, not UTF-8, or not TOML.
    InputError
        A path or overrides of the wrong type, or a case that does not validate.
    """
    if not isinstance(path, (str, os.PathLike)) or isinstance(path, bytes):
        raise InputError("path", path, "a str or os.PathLike path of a TOML case file")
    overrides = _overrides(overrides)
    p = Path(path)
    data = _read_capped(p)
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as e:
        raise CaseFileError(str(p), f"not UTF-8 text ({e.reason} at byte {e.start})") from None
    return loads_case(text, overrides, source=str(p))


def _read_capped(p: Path) -> bytes:
    """The bytes of a regular file of at most MAX_CASE_BYTES, or a CaseFileError.

    The file is opened without blocking (a FIFO is refused, not waited on) and checked with
    ``fstat`` on the open descriptor, so that what is read is what was checked.
    """
    try:
        fd = os.open(p, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_BINARY", 0))
    except FileNotFoundError:
        raise CaseFileError(str(p), "no such file") from None
    except IsADirectoryError:
        raise CaseFileError(str(p), "is a directory, not a case file") from None
    except (OSError, ValueError) as e:  # ValueError: a NUL byte in the path
        raise CaseFileError(str(p), getattr(e, "strerror", None) or str(e)) from None
    try:
        st = os.fstat(fd)
        if stat.S_ISDIR(st.st_mode):
            raise CaseFileError(str(p), "is a directory, not a case file")
        if not stat.S_ISREG(st.st_mode):
            raise CaseFileError(str(p), "not a regular file (a device, pipe or socket); "
                                "a case file is a regular TOML file")
        if st.st_size > MAX_CASE_BYTES:
            raise CaseFileError(str(p), f"{st.st_size} bytes, larger than the "
                                f"{MAX_CASE_BYTES} bytes a case file may have")
        with os.fdopen(fd, "rb", closefd=False) as f:
            data = f.read(MAX_CASE_BYTES + 1)  # the size may have changed since fstat
    except OSError as e:
        raise CaseFileError(str(p), e.strerror or str(e)) from None
    finally:
        os.close(fd)
    if len(data) > MAX_CASE_BYTES:
        raise CaseFileError(str(p), f"larger than the {MAX_CASE_BYTES} bytes a case file may have")
    return data


def loads_case(text: str, overrides: Iterable[str] = (), *, source: str = "<string>") -> Case:
    """Parse TOML text as a case (see :func:`load_case`).

    Parameters
    ----------
    text : str
        The TOML text, at most :data:`MAX_CASE_BYTES` characters.
    overrides : sequence of str, optional
        ``section.key=value`` strings, as ``--set`` takes them.
    source : str, optional
        Where the text came from, for messages and the default name.

    Returns
    -------
    Case
        The validated case.

    Raises
    ------
    CaseFileError
        Text that is not TOML (including nesting deeper than the parser can follow and integers
        of more than 4300 digits).
    InputError
        Arguments of the wrong type, or a case that does not validate.
    """
    if not isinstance(text, str):
        raise InputError("text", text if text is None else type(text).__name__,
                         "a str of TOML text (use load_case for a path)")
    if not isinstance(source, str):
        raise InputError("source", source, "a str naming where the text came from")
    overrides = _overrides(overrides)
    if len(text) > MAX_CASE_BYTES:
        raise CaseFileError(source, f"{len(text)} characters, more than the {MAX_CASE_BYTES} "
                            "a case file may have")
    d = _parse_toml(text, source)
    return case_from_dict(apply_overrides(d, overrides), source=source)


def _parse_toml(text: str, source: str) -> dict[str, Any]:
    """The raw dict of TOML text, or a CaseFileError naming ``source``."""
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise CaseFileError(source, f"invalid TOML: {e}") from None
    except RecursionError:
        raise CaseFileError(source, "invalid case file: arrays or tables nested too deeply "
                            "for the parser (a case file nests at most 3 levels)") from None
    except ValueError as e:  # an integer of more than 4300 digits (int_max_str_digits)
        raise CaseFileError(source, f"invalid TOML value: {str(e).split(':')[0]}") from None
