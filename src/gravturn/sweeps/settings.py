"""The settings of a sweep run, checked once: the frozen :class:`RunSettings` that
:func:`gravturn.sweep` and :func:`gravturn.monte_carlo` build from their keyword options
(:meth:`RunSettings.checked`) and that every part of the run reads, and the checks of a resume
directory, a client and a seed; :func:`chunk_hook`, the tests' seam into the chunks."""

from __future__ import annotations

import contextlib
import contextvars
import dataclasses
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Iterator

import numpy as np

from .. import _checks
from ..errors import InputError
from ..model import Case
from ..simulation import check_max_steps, check_method, check_tol
from .points import one_line

__all__ = ["RunSettings", "chunk_hook", "check_resume_dir", "check_client", "check_seed",
           "MAX_WORKERS", "SEED_LIMIT"]

#: The most threads a sweep starts (a thread per core is the useful number; 100000 threads ran,
#: twice as slowly, on the project's 2-core machine).
MAX_WORKERS = 1024
#: Seeds accepted by :func:`gravturn.monte_carlo` (numpy's generators take any; netCDF and JSON
#: readers take 64-bit integers): 0 <= seed < 2**63.
SEED_LIMIT = 2 ** 63


@dataclass(frozen=True)
class RunSettings:
    """How the points of a sweep are run: built from the keyword options of
    :func:`gravturn.sweep` or :func:`gravturn.monte_carlo` as given, then checked and
    normalised, once, by :meth:`checked`; every part of the run reads the checked copy.

    Attributes
    ----------
    method, tol, max_steps
        As for :func:`gravturn.simulate`.
    workers : int
        Threads of a local run (1: in the calling thread; None before :meth:`checked`: the
        number of CPUs).
    chunk_size : int or None
        Points per chunk; None: the resume directory's, else a default from the workers.
    invalid : {"raise", "mark"}
        The policy for a point the case validation rejects.
    retries : int
        Times a failed or lost chunk is submitted again (Dask runs).
    progress : bool or None
        A progress bar on stderr; None: when stderr is a terminal.
    client : dask.distributed.Client or None
        The cluster that runs the chunks, else local threads.
    resume_dir : Path or None
        The directory of finished chunks (resumable sweeps); any path-like before
        :meth:`checked`.
    before_chunk : callable or None
        The tests' seam into the chunks (no keyword of :func:`gravturn.sweep`: set it with
        :func:`chunk_hook`): called with a chunk's index in the worker just before that chunk
        runs; an exception it raises is that chunk's failure (fault injection, a slow chunk).
        On a Dask cluster it is sent to the workers with each chunk, so it must pickle (a
        closure reaches them as a copy, a module-level function by its name).
    """

    method: str = "III"
    tol: float = 1e-12
    max_steps: int = 100_000
    workers: int | None = None
    chunk_size: int | None = None
    invalid: str = "raise"
    retries: int = 2
    progress: bool | None = None
    client: Any = None
    resume_dir: Path | None = None
    before_chunk: Callable[[int], None] | None = None

    def checked(self, case: Any) -> "RunSettings":
        """These settings checked for ``case`` and normalised (ints, a Path, the worker
        count), or an InputError naming the first bad one: the one place the sweep's keyword
        options are checked."""
        if not isinstance(case, Case):
            raise InputError("case", type(case).__name__,
                             "a gravturn.Case (gt.load_case or gt.preset)")
        method = check_method(self.method, case)
        tol = check_tol(self.tol)
        max_steps = check_max_steps(self.max_steps)
        _checks.choice("invalid", self.invalid, ("raise", "mark"))
        workers = (os.cpu_count() or 1) if self.workers is None else self.workers
        chunk_size = self.chunk_size
        for name, v, lo, hi in (("chunk_size", 1 if chunk_size is None else chunk_size, 1,
                                 10**9), ("retries", self.retries, 0, 100),
                                ("workers", workers, 1, MAX_WORKERS)):
            _checks.integer(name, v, lo, hi)
        progress = None if self.progress is None else _checks.flag("progress", self.progress)
        root = check_resume_dir(self.resume_dir)
        check_client(self.client)
        hook = self.before_chunk if self.before_chunk is not None else _CHUNK_HOOK.get()
        if hook is not None and not callable(hook):
            raise InputError("before_chunk", type(hook).__name__,
                             "a callable of the chunk index, or None")
        return dataclasses.replace(
            self, method=method, tol=tol, max_steps=max_steps, workers=int(workers),
            chunk_size=None if chunk_size is None else int(chunk_size),
            retries=int(self.retries), progress=progress, resume_dir=root, before_chunk=hook)


_CHUNK_HOOK: contextvars.ContextVar[Callable[[int], None] | None] = \
    contextvars.ContextVar("gravturn_chunk_hook", default=None)


@contextlib.contextmanager
def chunk_hook(hook: Callable[[int], None]) -> Iterator[None]:
    """Within the ``with`` block, every sweep and Monte Carlo run started in this thread (and
    context) calls ``hook(k)`` in its worker just before chunk ``k`` runs
    (:attr:`RunSettings.before_chunk`): the seam the tests use to kill a run at a chunk, delay
    one, or fail its first attempt.  Not part of the sweep's API::

        with chunk_hook(ran.append):
            gt.sweep(case, params, chunk_size=5)
    """
    token = _CHUNK_HOOK.set(hook)
    try:
        yield
    finally:
        _CHUNK_HOOK.reset(token)


def check_resume_dir(resume_dir: Any) -> Path | None:
    """``resume_dir`` as a Path (None stays None), or an InputError naming it."""
    if resume_dir is None:
        return None
    try:
        path = os.fspath(resume_dir)
    except TypeError:
        path = None
    if not isinstance(path, str) or not path.strip():
        raise InputError("resume_dir", resume_dir if path is None else path,
                         "the path of a directory (a non-empty str or os.PathLike)")
    return Path(path)


def check_client(client: Any) -> None:
    """Refuse a ``client`` that is not a dask.distributed Client (None is a local run)."""
    if client is None:
        return
    try:
        from distributed import Client
    except ImportError:
        raise InputError("client", type(client).__name__,
                         "a dask.distributed.Client (pip install 'gravturn[dask]')") from None
    if not isinstance(client, Client):
        raise InputError("client", type(client).__name__, "a dask.distributed.Client")


def check_seed(seed: Any) -> None:
    """Refuse a Monte Carlo seed that is not an integer, 0 <= seed < :data:`SEED_LIMIT`."""
    if isinstance(seed, (bool, np.bool_)) or not isinstance(seed, (int, np.integer)) or \
            not 0 <= int(seed) < SEED_LIMIT:
        shown = seed if isinstance(seed, (int, np.integer)) and abs(int(seed)) < 10 ** 30 \
            else one_line(repr(seed), 40)
        raise InputError("seed", shown, "an integer, 0 <= seed < 2**63")
