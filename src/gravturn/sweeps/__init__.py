"""Batch sweeps and Monte Carlo dispersions: many trajectories of one case, to burn-out.

``sweep(case, {"launch.gamma_deg": angles, "vehicle.alpha_deg": alphas}, tol=1e-12)`` runs every
point of the grid (or, with ``grid=False``, of the zipped arrays) and returns a
:class:`SweepResult`: arrays of the end state, status, steps and error estimate of each point,
with the swept values beside them.  ``monte_carlo(case, {"vehicle.thrust": ("normal", 2e3)},
samples=1000, seed=1)`` draws the points from dispersions and adds summary statistics.

How a sweep runs
----------------
Keys are the ``section.key`` names of ``--set`` (``environment.*``, ``vehicle.*``, ``launch.*``,
``stage.N.*``, ``stage.N.schedule.M.*`` for an existing schedule entry); a point is the case
with those values applied, validated exactly as a case file is.  With ``invalid="raise"`` a
value outside its key's own range (the model's range tables) is refused before any point
runs, with the error a run of that point gives; cross-field checks (``propellant_mass <
m0``) are met as the points run, and the error is always that of the first rejected point
in point order, whatever the workers, chunk size or resume state.  Points are cut into
chunks; a chunk is a pure function of the case text and its values
(:func:`~gravturn.sweeps.chunk.run_chunk`), run on a thread pool of ``workers`` threads (the
compiled kernels release the GIL), on a Dask cluster (``client=``), or one after the other.

Inside a chunk, points that share everything but the launch velocity share one validated case
and one packed parameter vector, and all points that fly the common case -- one stage, a
regular start, a series method -- go through one compiled loop that calls the very kernel
:func:`gravturn.simulate` calls, with the same inputs: a sweep equals the one-at-a-time runs
bit for bit (tested).  In the exponential atmosphere, on either earth, with an exit area or
none, that loop flies eight points side by side with the case's 8-lane kernel
(:func:`gravturn.series.continuation.propagate_batch`; until it is in the machine's cache,
one at a time: :func:`gravturn.series.warmup.sweep_lanes`); in the standard atmosphere one
at a time with the case's own kernel (:func:`gravturn.series.continuation.propagate_rows`,
which switches each row's layers); an exit area's end warnings as simulate gives them.  The
groups of each kernel fly a batch of their own.  A case of several stages (jettisons, coasts),
of stages with step or linear schedules and pitch programs, or with a lift-off phase (a start
from rest, a rail, a vertical rise and kick), on either earth and in either atmosphere, flies
as one chain of arcs for all its points (:mod:`.plan_family`, :mod:`.chain`): the lift-off arc
row by row, each stage's intervals and coast in the same loops, the state handed on as
:func:`gravturn.flight.fly` hands it on, with the case's events or none -- again each point
its own simulate to the bit; a flight that ends at a terminal event of the case's ends there
in the loops too, with simulate's status and words (but in a lift-off phase: simulate's).
Any other point (the ``numeric`` method, a flight that ends otherwise than at burn-out, the
ground, zero speed or such an event, a point whose flight plan or warnings differ from the
chain's) is run by :func:`gravturn.simulate` itself.

Speed (docs/benchmarks.md): a sweep over launch keys (``launch.gamma_deg``, ``launch.speed``,
...) shares one case and runs at a few microseconds per trajectory; so does a sweep or Monte
Carlo over the numbers of ``[vehicle]`` and ``[environment]`` (:mod:`.family`: checked and
packed on arrays), on either earth, in either atmosphere, with an exit area or none (8 us a
point on a round earth, 35 in the standard atmosphere's rows, on this project's AMD
machine); a chain over the vehicle, stage, environment and lift-off numbers (checked on
arrays, :mod:`.plan_checks`) at 8-16 us a sample from rest, off a rail, after a kick or on
two stages, 18-33 us with a throttle bucket and pitch program, 70-90 us on the round earth
in the standard atmosphere with nozzles.  Over the other keys (the round earth's numbers, an
exit area where the case has none, a schedule's entries, the launch time or position) each
distinct value builds, validates and packs a case of its own (a group, about 250 us), whose
points then fly the same loops, or every point is a case of its own, flown by simulate
(several hundred us to a few ms a point).

With ``resume_dir`` every finished chunk is written to that directory with a manifest of the
sweep; running the same sweep again loads the chunks already there and runs only the missing
ones, so a killed sweep loses at most the chunks in flight.  Each chunk file carries the
fingerprint of its sweep (a sha256 of the case text, the keys and points, tol, method,
max_steps and the chunk's bounds) and a sha256 checksum of its content: a chunk that cannot be
read, belongs to another sweep or does not verify is run again, with a ``RuntimeWarning``
naming it and the reason, never used.  The worker count and the ``invalid`` policy do not enter
the fingerprint, because the numbers do not depend on them: a resume with other workers takes
the directory's chunk size, and ``invalid="raise"`` raises on a loaded rejected point what a
fresh run raises.  Resume files written by earlier releases stay readable: the format
(``gravturn.sweep.chunks/2``) and the fingerprints are unchanged.  Files are written
atomically (a temporary file of a unique name, fsync, rename, fsync of the directory), so
concurrent sweeps may share a directory.

Memory
------
A sweep holds its result arrays and its points: about 88 + 24 x (number of keys) bytes per
point at its peak (measured for a 1e6-point sweep of one key: 105 bytes per point by
tracemalloc, 111 by the peak RSS), plus about 210 bytes for each point that does not reach
burn-out (its message), plus one chunk per worker.  Exports hold their whole text:
``to_json`` about 1.6 kB per point, ``to_csv`` about 0.7 kB; netCDF writes the arrays.  A sweep
whose estimate (:func:`~gravturn.sweeps.points.memory_estimate`) exceeds half of the physical
memory is refused before it runs, with the estimate in the message.

The modules
-----------
``points`` (keys, values, the table of points, the case of a point, memory), ``settings`` (the
frozen :class:`~gravturn.sweeps.settings.RunSettings`, checked once), ``chunk`` (one chunk, and
the one adapter to the one-trajectory run path), ``family`` (one stage's points checked and
packed on arrays), ``chain``, ``plan_family``, ``plan_checks`` and ``stage_intervals`` (the
chain of arcs of stages and lift-off phases), ``executors`` (serial, threads, Dask; progress),
``store`` (the resume directory), ``driver`` (chunks, resume, the first rejected point, the
result), ``result`` and ``export`` (:class:`SweepResult` and its saved forms), ``montecarlo``
(dispersions and :func:`monte_carlo`), ``outputs`` (the columns and status codes they share).
The text forms of the command line (``LO:HI:N``, ``normal:SIGMA``) are read by
:mod:`gravturn.cli_values`.
"""

from __future__ import annotations

import os
from typing import Any, Mapping

from .. import _checks
from ..caseio import case_to_dict
from ..model import Case
from .chunk import run_chunk
from .driver import run_points
from .montecarlo import monte_carlo, parse_dispersion
from .outputs import OUTPUTS, STATUS_CODES
from .points import build_points, memory_estimate, point_case
from .result import SweepResult
from .settings import RunSettings

__all__ = ["sweep", "monte_carlo", "SweepResult", "RunSettings", "run_chunk", "STATUS_CODES",
           "OUTPUTS", "parse_dispersion", "point_case", "memory_estimate"]


def sweep(case: Case, params: Mapping[str, Any], *, grid: bool = True, tol: float = 1e-12,
          method: str = "III", max_steps: int = 100_000, workers: int | None = None,
          chunk_size: int | None = None, progress: bool | None = None, client: Any = None,
          resume_dir: str | os.PathLike | None = None, invalid: str = "raise",
          retries: int = 2) -> SweepResult:
    """Run many trajectories of ``case`` to burn-out.

    Parameters
    ----------
    case : Case
        The nominal case; each point overrides some of its values.
    params : mapping of str to array_like
        ``{"section.key": values}`` with the keys of ``--set`` (``launch.gamma_deg``,
        ``vehicle.cd``, ``environment.rho0``, ``stage.2.thrust``, ``stage.1.schedule.1.t``,
        ...), SI units, degrees.
    grid : bool
        True: every combination (the Cartesian product, first key slowest).  False: the arrays
        are zipped (equal lengths), one point per index.
    tol, method, max_steps
        As for :func:`gravturn.simulate`.
    workers : int, optional
        Threads of the local run (default: the number of CPUs).  1 runs in this thread.
    chunk_size : int, optional
        Points per chunk (the unit of parallel work, of resumption and of Dask tasks); default
        about a quarter of the points per worker, between 64 and 4096.
    progress : bool, optional
        A rich progress bar on stderr; default: only when stderr is a terminal.
    client : dask.distributed.Client, optional
        Run the chunks on this Dask cluster instead of local threads; results stream back as
        chunks finish, and a chunk whose worker is lost is run again (``retries`` times).
    resume_dir : path, optional
        Write each finished chunk there and skip chunks already written by an earlier run of
        the same sweep.
    invalid : {"raise", "mark"}
        A point whose values the case validation rejects: raise :class:`InputError` naming the
        point (default), or mark it ``"invalid_input"`` with the message and go on.  Under
        ``"raise"`` the first point with a value outside its key's own range is refused
        before any point runs; otherwise the error is that of the first rejected point in
        point order (chunks after a rejecting one are cancelled, those before it finish).
    retries : int
        Times a failed or lost chunk is submitted again (Dask runs).

    Returns
    -------
    SweepResult
        Equal, point for point and bit for bit, to ``gt.simulate`` of each point's case.

    Notes
    -----
    The keyword options are checked once, into a frozen
    :class:`~gravturn.sweeps.settings.RunSettings` that the run reads.
    """
    run = RunSettings(method=method, tol=tol, max_steps=max_steps, workers=workers,
                      chunk_size=chunk_size, invalid=invalid, retries=retries,
                      progress=progress, client=client, resume_dir=resume_dir).checked(case)
    grid = _checks.flag("grid", grid)
    return run_points(case, build_points(params, grid, case_to_dict(case)), run)
