"""The resumable store of a sweep: finished chunks written to a directory beside a manifest of
the sweep, each file fingerprinted, checksummed and written atomically, and read back only if
it verifies.  The on-disk format (:data:`FORMAT`) is that of every earlier release."""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import tempfile
import warnings
from pathlib import Path
from typing import Any, Callable, Mapping, Sequence

import numpy as np

from ..errors import InputError
from .outputs import CODE_OF, COLUMN, END_STATE, N_OUT, STATUS_CODES
from .points import one_line

__all__ = ["ChunkStore", "FORMAT", "MANIFEST_MAX", "sha256", "canonical", "write_atomic",
           "fsync_dir", "read_manifest", "check_manifest", "sweep_manifest", "open_dir"]

#: Format of a resume directory (manifest and chunks); another format is not read.
FORMAT = "gravturn.sweep.chunks/2"


def sha256(*parts: bytes | str) -> str:
    """The hex sha256 of ``parts``, each followed by a NUL byte (text as UTF-8)."""
    h = hashlib.sha256()
    for p in parts:
        h.update(p.encode() if isinstance(p, str) else p)
        h.update(b"\0")
    return h.hexdigest()


def canonical(d: Mapping[str, Any]) -> str:
    """The canonical JSON text of ``d`` (sorted keys, no spaces): what a fingerprint hashes."""
    return json.dumps(d, sort_keys=True, separators=(",", ":"), allow_nan=False)


def fsync_dir(root: Path) -> None:
    """Make a rename in ``root`` durable (where the platform can: not on Windows)."""
    try:
        fd = os.open(root, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def write_atomic(root: Path, name: str, write: Callable[[Any], None],
                 replace: bool = True) -> bool:
    """Write ``root/name`` whole or not at all: a temporary file of a unique name in ``root``,
    flushed and fsynced, then renamed over ``name`` (``replace``) or linked to it only if
    ``name`` does not exist yet (then False when it already did), and the directory fsynced.
    Concurrent writers never share a temporary file."""
    fd, tmp = tempfile.mkstemp(dir=root, prefix=f".{name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as f:
            write(f)
            f.flush()
            os.fsync(f.fileno())
        if replace:
            os.replace(tmp, root / name)
        else:
            try:
                os.link(tmp, root / name)
            except FileExistsError:
                return False
            finally:
                os.unlink(tmp)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise
    fsync_dir(root)
    return True


class ChunkStore:
    """Chunks written to a directory with a manifest (resumable sweeps).

    The manifest describes the sweep; every chunk file carries, besides its results, the
    fingerprint of its sweep and of its bounds, and a sha256 checksum of its content.  A chunk
    is used only if it reads, verifies and holds plausible values (status codes and step
    counts that exist, message keys that are rows of the chunk); any other chunk is run again,
    with a :class:`RuntimeWarning` naming it and the reason.  Files are written atomically
    (unique temporary file, fsync, rename, fsync of the directory), so that concurrent sweeps
    on one directory never collide and a killed sweep leaves whole files or none.
    """

    def __init__(self, root: Path, manifest: dict[str, Any], old: dict[str, Any] | None):
        self.root = root
        self.fingerprint = manifest["fingerprint"]
        data = json.dumps(manifest, indent=1).encode()
        if old is None:
            if not write_atomic(root, "manifest.json", lambda f: f.write(data), replace=False):
                # another sweep created it meanwhile: it must be this same sweep
                check_manifest(root, manifest, read_manifest(root, warn=False))
        elif old.get("fingerprint") != manifest["fingerprint"]:  # unreadable or an older format
            write_atomic(root, "manifest.json", lambda f: f.write(data))

    def path(self, k: int) -> Path:
        """The file of chunk ``k``."""
        return self.root / f"chunk-{k:07d}.npz"

    def check_places(self, nchunks: int) -> None:
        """Refuse, before any computation, a directory in which a chunk cannot be written (a
        directory or another non-file in a chunk's place)."""
        for k in range(nchunks):
            p = self.path(k)
            if p.exists() and not p.is_file() and not p.is_symlink():
                raise InputError("resume_dir", str(self.root), "a directory whose chunk files "
                                 "can be written", f"{p.name} is a directory or a device; "
                                 "remove it")

    def chunk_fingerprint(self, k: int, a: int, b: int) -> str:
        """The fingerprint of chunk ``k`` (rows ``a:b``) of this sweep."""
        return sha256(self.fingerprint, f"chunk {k}: rows {a}:{b}")

    @staticmethod
    def checksum(fp: str, out: np.ndarray, msg_text: str) -> str:
        """The sha256 a chunk file of fingerprint ``fp`` records of its content."""
        return sha256(fp, np.ascontiguousarray(out, dtype="<f8").tobytes(), msg_text)

    def load(self, k: int, a: int, b: int) -> tuple[np.ndarray, dict[int, str]] | None:
        """The chunk ``k`` (rows ``a:b``) if it is there and verifies, else None (with a
        warning when a file was there but not used)."""
        p = self.path(k)
        if not p.exists():
            return None
        got, reason = self._read(p, self.chunk_fingerprint(k, a, b), b - a)
        if got is None:
            warnings.warn(f"resume_dir {self.root}: {p.name} {reason}; it is run again",
                          RuntimeWarning, stacklevel=2)
        return got

    def _read(self, p: Path, fp: str, n: int):
        try:
            with open(p, "rb") as f:
                if f.read(4) != b"PK\x03\x04":
                    return None, "is not an .npz archive (empty, or another kind of file)"
                f.seek(0)
                with np.load(f, allow_pickle=False) as z:
                    files = set(z.files)
                    need = {"format", "fingerprint", "sha256", "out", "messages"}
                    if not need <= files:
                        return None, ("is not a chunk of this gravturn format (no " +
                                      ", ".join(sorted(need - files)) + ")")
                    fmt, fp_got = str(z["format"]), str(z["fingerprint"])
                    sha, out, msg_text = str(z["sha256"]), z["out"], str(z["messages"])
        except Exception as e:  # noqa: BLE001 - truncated, empty, bad CRC, not a zip, ...
            return None, f"cannot be read ({type(e).__name__}: {one_line(e, 80)})"
        if fmt != FORMAT:
            return None, f"is of another format ({one_line(fmt, 40)!r})"
        if fp_got != fp:
            return None, "belongs to another sweep or chunk (its fingerprint differs)"
        if out.dtype != np.float64 or out.shape != (n, N_OUT):
            return None, f"holds an array of the wrong shape or type ({out.dtype}, {out.shape})"
        if self.checksum(fp, out, msg_text) != sha:
            return None, "does not match its checksum (damaged)"
        st, steps = out[:, COLUMN["status"]], out[:, COLUMN["n_steps"]]
        if not (np.all((st >= 0) & (st < len(STATUS_CODES)) & (st == np.floor(st))) and
                np.all(np.isfinite(steps) & (steps >= 0) & (steps == np.floor(steps)))):
            return None, "holds status codes or step counts that do not exist"
        done = st == CODE_OF["burnout"]  # a burn-out is a finite state after >= 1 step
        states = out[done][:, [COLUMN[k] for k in END_STATE]]
        if not np.all(np.isfinite(states)) or np.any(out[done, COLUMN["n_steps"]] < 1):
            return None, "holds a burn-out with no step or a non-finite end state"
        try:
            raw = json.loads(msg_text)
            msg = {int(i): m for i, m in raw.items()}
            if not all(type(i) is str and i == str(int(i)) for i in raw) or \
                    not all(0 <= i < n and isinstance(m, str) for i, m in msg.items()):
                raise ValueError
        except (ValueError, TypeError, AttributeError, RecursionError):
            return None, "holds messages that are not row -> text"
        return (out, msg), None

    def save(self, k: int, a: int, b: int, out: np.ndarray, messages: dict[int, str]) -> None:
        """Write chunk ``k`` (rows ``a:b``): its outputs and messages, atomically."""
        fp = self.chunk_fingerprint(k, a, b)
        out = np.ascontiguousarray(out, dtype="<f8")
        msg_text = json.dumps({str(i): m for i, m in sorted(messages.items())})

        def write(f):
            np.savez(f, format=np.array(FORMAT), fingerprint=np.array(fp),
                     sha256=np.array(self.checksum(fp, out, msg_text)), out=out,
                     messages=np.array(msg_text))
        try:
            write_atomic(self.root, self.path(k).name, write)
        except OSError as e:
            raise InputError("resume_dir", str(self.root), "a writable directory",
                             one_line(e)) from None


#: The largest manifest.json read (bytes): a real one is a few kB.
MANIFEST_MAX = 1 << 20


def read_manifest(root: Path, warn: bool = True, stacklevel: int = 2) -> dict[str, Any] | None:
    """The manifest of ``root``: None if absent; ``{}`` if unreadable or of another format
    (it is then replaced: the chunks verify by themselves)."""
    p = root / "manifest.json"
    try:
        if p.exists() and not p.is_file():
            raise IsADirectoryError(f"{p.name} is not a regular file")
        with open(p, "rb") as f:
            raw = f.read(MANIFEST_MAX + 1)  # a manifest is a few kB; never read a device whole
    except FileNotFoundError:
        return None
    except OSError as e:
        raise InputError("resume_dir", str(root), "a readable directory", one_line(e)) from None
    try:
        if len(raw) > MANIFEST_MAX:
            raise ValueError("too large")
        old = json.loads(raw.decode("utf-8"))
        if not isinstance(old, dict) or old.get("format") != FORMAT:
            raise ValueError("another format")
    except (ValueError, RecursionError):
        if warn:
            warnings.warn(f"resume_dir {root}: manifest.json is unreadable or of another "
                          "format; it is replaced (each chunk is verified on its own)",
                          RuntimeWarning, stacklevel=stacklevel)
        return {}
    return old


def check_manifest(root: Path, manifest: dict[str, Any], old: dict[str, Any] | None) -> None:
    """Refuse, with the reason, a directory whose manifest describes another sweep."""
    if not old or old.get("fingerprint") == manifest["fingerprint"]:
        return
    words = {"case": "the case", "names": "the swept keys", "valuessha256": "the points",
             "n": "the number of points", "chunk_size": "chunk_size", "tol": "tol",
             "method": "method", "max_steps": "max_steps"}
    diff = [w for k, w in words.items() if old.get(k) != manifest.get(k)]
    for k in ("chunk_size", "tol", "method", "max_steps"):
        if k in diff:
            diff[diff.index(k)] = f"{k} ({one_line(repr(old.get(k)), 30)} there, " \
                                  f"{manifest.get(k)!r} here)"
    raise InputError("resume_dir", str(root),
                     "an empty directory or one holding this same sweep",
                     "its manifest.json describes another sweep; different: " +
                     (", ".join(diff) if diff else "the fingerprint"))




def open_dir(root: Path) -> dict[str, Any] | None:
    """Create the resume directory ``root`` if need be and read its manifest
    (:func:`read_manifest`); an InputError when it cannot be created."""
    try:
        root.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise InputError("resume_dir", str(root), "a writable directory", one_line(e)) from None
    return read_manifest(root, warn=True, stacklevel=4)


def sweep_manifest(case_text: str, names: Sequence[str], values: np.ndarray, chunk_size: int,
                   tol: float, method: str, max_steps: int) -> dict[str, Any]:
    """The manifest of a sweep: everything a chunk's numbers depend on, and its fingerprint.

    Not the workers, nor the invalid policy: that only decides whether a rejected point
    raises, on loaded chunks as on new ones."""
    spec = {"format": FORMAT, "case": case_text, "names": list(names),
            "values_sha256": sha256(np.ascontiguousarray(values, dtype="<f8").tobytes()),
            "n": int(values.shape[0]), "chunk_size": chunk_size, "tol": tol, "method": method,
            "max_steps": max_steps}
    return dict(spec, fingerprint=sha256(canonical(spec)))
