"""The run of a sweep's points: cut into chunks, the chunks of a resume directory loaded, the
others run by an executor, the first rejected point raised (``invalid="raise"``) whatever the
workers, chunk size or resume state, and the :class:`SweepResult` assembled."""

from __future__ import annotations

import math
import threading
import time
from typing import Any, Sequence

import numpy as np

from ..caseio import dumps_toml
from ..errors import InputError
from ..model import Case
from .chunk import ChunkJob
from .executors import BadPoint, Work, execute, progress_bar
from .outputs import COLUMN, INVALID, N_OUT, STATUS_CODES
from .points import Points, describe, point_error, refuse_out_of_range
from .result import SweepResult
from .settings import RunSettings
from .store import ChunkStore, check_manifest, open_dir, sweep_manifest

__all__ = ["run_points", "default_chunk_size"]


def default_chunk_size(n: int, workers: int, dask: bool) -> int:
    """About a quarter of the ``n`` points per worker (8 per Dask run), between 64 and 4096."""
    return min(4096, max(64, -(-n // (4 * (8 if dask else workers)))))


class _Collector:
    """The output array and messages of a run, filled chunk by chunk (from worker threads),
    each chunk checked for a rejected point and written to the store first."""

    def __init__(self, names: Sequence[str], values: np.ndarray, invalid: str,
                 bounds: list[tuple[int, int]]):
        self.names, self.values, self.invalid, self.bounds = names, values, invalid, bounds
        # column-major: each output column is contiguous, and the result's arrays are views of
        # it (no copy at the end: the peak memory is this array, the points and two index
        # columns)
        self.out = np.empty((values.shape[0], N_OUT), order="F")
        self.messages: dict[int, str] = {}
        self.lock = threading.Lock()
        self.store: ChunkStore | None = None
        self.bar: Any = None
        self.done = 0

    def invalid_error(self, a: int, out: np.ndarray, msg: dict[int, str]) -> InputError | None:
        """invalid="raise": the InputError of the first rejected point of a chunk."""
        if self.invalid != "raise":
            return None
        bad = np.nonzero(out[:, COLUMN["status"]] == INVALID)[0]
        if not bad.size:
            return None
        i = int(bad[0])
        where, inner = msg[i].split(": ", 1) if ": " in msg.get(i, "") else \
            (describe(self.names, self.values[a + i]), msg.get(i, "rejected"))
        return point_error(a + i, where, inner)  # the case's own words

    def put(self, a: int, b: int, out: np.ndarray, msg: dict[int, str]) -> None:
        """Place a chunk's results (rows ``a:b``)."""
        self.out[a:b] = out
        self.messages.update({a + i: m for i, m in msg.items()})

    def finish(self, k: int, res: tuple[np.ndarray, dict[int, str]]) -> None:
        """Take the results of chunk ``k``: check, store and place them."""
        a, b = self.bounds[k]
        out, msg = res
        err = self.invalid_error(a, out, msg)
        if err is not None:
            raise BadPoint(k, err)
        if self.store is not None:
            self.store.save(k, a, b, out, msg)
        with self.lock:
            self.put(a, b, out, msg)
            self.done += b - a
            if self.bar is not None:
                self.bar[0].update(self.bar[1], completed=self.done)

    def resume(self, store: ChunkStore) -> tuple[list[int], int, int | None]:
        """Load the chunks ``store`` holds: the chunks still to run, how many were loaded,
        and the first loaded chunk with a rejected point under invalid="raise" (or None)."""
        todo, loaded, first_bad = [], 0, None
        for k, (a, b) in enumerate(self.bounds):
            got = store.load(k, a, b)
            if got is None:
                todo.append(k)
                continue
            self.put(a, b, *got)
            loaded += 1
            if first_bad is None and self.invalid == "raise" and \
                    (got[0][:, COLUMN["status"]] == INVALID).any():
                first_bad = k
        if first_bad is not None:  # what a fresh run raises: chunks before it run first
            todo = [k for k in todo if k < first_bad]
        return todo, loaded, first_bad

    def raise_loaded(self, k: int) -> None:
        """Raise the error of the first rejected point of the loaded chunk ``k``."""
        a, b = self.bounds[k]
        err = self.invalid_error(a, self.out[a:b], {i - a: m for i, m in self.messages.items()
                                                    if a <= i < b})
        if err is not None:
            raise err


def run_points(case: Case, pts: Points, settings: RunSettings, *,
               dispersions: dict[str, dict[str, Any]] | None = None,
               seed: int | None = None) -> SweepResult:
    """Run the points ``pts`` of ``case`` with ``settings``: a :class:`SweepResult`."""
    t_start = time.perf_counter()
    s = settings
    case_text = dumps_toml(case)
    names, values = pts.names, pts.values
    if s.invalid == "raise":
        refuse_out_of_range(case_text, names, values)
    n = values.shape[0]
    old = None if s.resume_dir is None else open_dir(s.resume_dir)
    chunk_size = s.chunk_size
    if chunk_size is None and old and isinstance(old.get("chunk_size"), int) and \
            old["chunk_size"] >= 1:
        # the default chunk size depends on the worker count, the results do not: a resume
        # with other workers takes the chunks of the directory
        chunk_size = old["chunk_size"]
    if chunk_size is None:
        chunk_size = default_chunk_size(n, s.workers, s.client is not None)
    chunk_size = int(chunk_size)
    bounds = [(a, min(a + chunk_size, n)) for a in range(0, n, chunk_size)]
    col = _Collector(names, values, s.invalid, bounds)
    todo, loaded, first_bad = list(range(len(bounds))), 0, None
    if s.resume_dir is not None:
        manifest = sweep_manifest(case_text, names, values, chunk_size, s.tol, s.method,
                                  s.max_steps)
        check_manifest(s.resume_dir, manifest, old)
        col.store = ChunkStore(s.resume_dir, manifest, old)
        col.store.check_places(len(bounds))
        todo, loaded, first_bad = col.resume(col.store)
    col.bar = progress_bar(s.progress, n)
    col.done = n - sum(bounds[k][1] - bounds[k][0] for k in todo)
    job = ChunkJob(case_text, tuple(names), s.tol, s.method, s.max_steps, s.before_chunk)
    try:
        bad, retried = execute(Work(job, values, bounds, todo, col.finish), s.workers,
                               s.client, s.retries)
    finally:
        if col.bar is not None:
            col.bar[0].stop()
    if bad:
        raise bad[min(bad)]
    if first_bad is not None:
        col.raise_loaded(first_bad)
    seconds = time.perf_counter() - t_start
    timing = {"seconds": seconds, "points_per_second": n / seconds if seconds > 0 else math.inf,
              "chunks": len(bounds), "chunks_loaded": loaded, "chunks_retried": retried,
              "workers": "dask" if s.client is not None else s.workers}
    return _result(case, pts, s, col, timing, dispersions, seed)


def _result(case: Case, pts: Points, s: RunSettings, col: _Collector, timing: dict[str, Any],
            dispersions: dict[str, dict[str, Any]] | None, seed: int | None) -> SweepResult:
    """The :class:`SweepResult` of a finished run, its arrays views of the output array."""
    OUT = col.out
    codes = OUT[:, COLUMN["status"]].astype(np.intp)
    status = np.array(STATUS_CODES, dtype=object)[codes]
    inv = codes == INVALID
    del codes
    if inv.any():
        for j in range(2, N_OUT):
            OUT[inv, j] = math.nan
    del inv
    cols = {k: OUT[:, COLUMN[k]] for k in ("t", "x", "z", "u", "w", "mass", "error_estimate")}
    return SweepResult(names=tuple(pts.names), inputs=pts.values, status=status,
                       n_steps=OUT[:, COLUMN["n_steps"]].astype(np.int64),
                       messages=col.messages, case=case, method=s.method, tol=s.tol,
                       max_steps=s.max_steps, shape=pts.shape, coords=pts.coords,
                       dispersions=dispersions, seed=seed, timing=timing, invalid=s.invalid,
                       **cols)
