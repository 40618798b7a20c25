"""Where the chunks of a sweep run: one after the other in the calling thread, on a pool of
threads (the compiled kernels release the GIL), or on a Dask cluster, with a progress bar.

Under ``invalid="raise"`` a chunk that rejects a point stops the chunks after it (those not
yet started are cancelled) while every chunk before it finishes, so that the caller can raise
the error of the first rejected point in point order, whatever the timing."""

from __future__ import annotations

import concurrent.futures as cf
import sys
from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

from ..errors import GravturnError, InputError
from .chunk import ChunkJob, run_job

__all__ = ["Work", "BadPoint", "execute", "run_serial", "run_threads", "run_dask", "progress_bar"]

#: The output array and the messages of one chunk (:func:`gravturn.sweeps.chunk.run_chunk`).
ChunkResult = tuple[np.ndarray, dict[int, str]]


class BadPoint(Exception):
    """A chunk ``k`` with a rejected point under invalid="raise" (``err``: its InputError)."""

    def __init__(self, k: int, err: InputError):
        super().__init__(k, err)
        self.k, self.err = k, err


@dataclass(frozen=True, eq=False)
class Work:
    """The chunks to run: the job they share, the points, each chunk's bounds, the chunks
    still to run, and ``finish(k, result)``, called once per finished chunk (in the worker
    thread of a local run), which raises :class:`BadPoint` for a chunk that rejects a point."""

    job: ChunkJob
    values: np.ndarray
    bounds: list[tuple[int, int]]
    todo: list[int]
    finish: Callable[[int, ChunkResult], None]

    def task(self, k: int) -> ChunkResult:
        """Run chunk ``k`` here."""
        a, b = self.bounds[k]
        return run_job(self.job, self.values[a:b], k)


def execute(work: Work, workers: int, client: Any,
            retries: int) -> tuple[dict[int, InputError], int]:
    """Run ``work`` on ``client`` (a Dask cluster), else on ``workers`` threads, else here.

    Returns the rejecting chunks (index -> the InputError of its first rejected point) and
    the number of chunks submitted again (Dask)."""
    bad: dict[int, InputError] = {}
    retried = 0
    if client is not None and work.todo:
        retried = run_dask(work, client, retries, bad)
    elif workers > 1 and len(work.todo) > 1:
        run_threads(work, workers, bad)
    else:
        run_serial(work, bad)
    return bad, retried


def run_serial(work: Work, bad: dict[int, InputError]) -> None:
    """Run the chunks one after the other, up to the first that rejects a point."""
    for k in work.todo:
        try:
            work.finish(k, work.task(k))
        except BadPoint as e:
            bad[e.k] = e.err
            break


def run_threads(work: Work, workers: int, bad: dict[int, InputError]) -> None:
    """Run the chunks on a pool of ``workers`` threads; a chunk that rejects a point is
    recorded in ``bad`` and cancels the chunks after it."""
    with cf.ThreadPoolExecutor(max_workers=workers) as ex:
        # each chunk is finished in its worker thread, so that no future holds its results
        # (they would double the memory of the sweep until the end)
        futs = {ex.submit(lambda k: work.finish(k, work.task(k)), k): k for k in work.todo}
        try:
            for f in cf.as_completed(futs):
                if f.cancelled():
                    continue
                try:
                    f.result()
                except BadPoint as e:
                    bad[e.k] = e.err
                    for g, j in futs.items():
                        if j > e.k:
                            g.cancel()
        except BaseException:
            for f in futs:
                f.cancel()
            raise


def run_dask(work: Work, client: Any, retries: int, bad: dict[int, InputError]) -> int:
    """Run the chunks on a Dask cluster; a chunk that rejects a point (invalid="raise") is
    recorded in ``bad`` and cancels the chunks after it, as the local runs do.  A chunk whose
    worker is lost is submitted again, ``retries`` times at most; returns how many were."""
    try:
        from distributed import as_completed
    except ImportError:
        raise InputError("client", type(client).__name__,
                         "a dask.distributed Client (pip install 'gravturn[dask]')") from None
    attempts = {k: 0 for k in work.todo}
    retried = 0

    def submit(k):
        a, b = work.bounds[k]
        return client.submit(run_job, work.job, work.values[a:b], k, pure=False,
                             retries=retries)
    futs = {}
    for k in work.todo:
        futs[submit(k)] = k
    ac = as_completed(list(futs))
    for f in ac:
        k = futs.pop(f)
        if bad and k > min(bad):
            continue  # cancelled: a chunk before it rejects a point
        try:
            res = f.result()
        except GravturnError:
            raise
        except Exception as e:  # noqa: BLE001 - a lost worker (KilledWorker), a transport error
            attempts[k] += 1
            if attempts[k] > retries:
                raise GravturnError(f"sweep: chunk {k} failed {attempts[k]} times on the "
                                    f"cluster: {type(e).__name__}: {e}") from None
            retried += 1
            g = submit(k)
            futs[g] = k
            ac.add(g)
            continue
        try:
            work.finish(k, res)
        except BadPoint as e:
            bad[e.k] = e.err
            for g, j in futs.items():
                if j > e.k:
                    g.cancel()
    return retried


def progress_bar(enabled: bool | None, total: int):
    """A rich progress bar of ``total`` points on stderr, started, as ``(progress, task)``; or
    None when not ``enabled`` (None: when stderr is a terminal) or rich is not installed."""
    if enabled is None:
        enabled = sys.stderr.isatty()
    if not enabled:
        return None
    try:
        from rich.console import Console
        from rich.progress import (BarColumn, MofNCompleteColumn, Progress, TextColumn,
                                   TimeRemainingColumn)
    except ImportError:
        return None
    p = Progress(TextColumn("sweep"), BarColumn(), MofNCompleteColumn(), TimeRemainingColumn(),
                 console=Console(stderr=True), transient=True)
    p.start()
    task = p.add_task("sweep", total=total)
    return p, task
