"""One chunk of a sweep: a pure function of (case text, keys, values, tol, method, max_steps),
the unit of work of local and distributed runs.

Points that share everything but the launch velocity share one validated case and one packed
parameter vector; the points of the common case (one stage, a regular start, a series method)
go through one compiled batch loop with the very inputs :func:`gravturn.simulate` gives its
kernel; a sweep over the vehicle and environment numbers of such a case is packed on arrays
(:mod:`.family`), and of a case of stages, coasts and a lift-off phase flown as a chain of
arcs (:mod:`.plan_family`, :mod:`.chain`); any other point is run by
:func:`gravturn.simulate` itself.  What a chunk takes from
the one-trajectory run path goes through one adapter, :func:`simulate_run_path`.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field
from typing import Callable, NamedTuple, Sequence

import numpy as np

from ..caseio import case_from_dict
from ..caseio.launch import LIFTOFF_KEYS
from ..dynamics import I_ATM, I_XA, mass_of
from ..errors import InputError
from ..layout import SERIES_CODES
from ..model import Case
from ..model.launch import direction_lost, velocity_components
from ..trajectory import State, Status
from .outputs import BURNOUT, CODE_OF, COLUMN, END_STATE, INVALID, N_OUT
from . import plan_checks, plan_family
from .chain import AT_EVENT, BURNT_OUT, GROUND, OTHER, SPEED_ZERO, ChainEnd, fly_chain
from .family import (FamilyInputs, accepted, family_fields, family_inputs,
                     is_family_key, refused_keys)
from .points import VELOCITY_KEYS, base_dict, describe, point_dict

__all__ = ["run_chunk", "run_job", "ChunkJob", "RunPath", "simulate_run_path"]

_FAST_METHODS = ("III", "I", "II")


@dataclass(frozen=True)
class ChunkJob:
    """What every chunk of one sweep shares (picklable: a Dask task carries it)."""

    case_text: str
    names: tuple[str, ...]
    tol: float
    method: str
    max_steps: int
    #: Called with the chunk's index just before the chunk runs (see
    #: :attr:`gravturn.sweeps.settings.RunSettings.before_chunk`).
    before_chunk: Callable[[int], None] | None = None


def run_job(job: ChunkJob, values: np.ndarray, k: int) -> tuple[np.ndarray, dict[int, str]]:
    """Run chunk ``k`` of the job: its points ``values`` (:func:`run_chunk`)."""
    if job.before_chunk is not None:
        job.before_chunk(k)
    return run_chunk(job.case_text, job.names, values, job.tol, job.method, job.max_steps)


class RunPath(NamedTuple):
    """What a chunk takes from the one-trajectory run path of :mod:`gravturn.simulation`."""

    #: :func:`gravturn.simulate`, the run of a point off the batch loop.
    simulate: Callable
    #: ``(case, method, tol, max_steps) -> (code, prm, job, evt, kernel)``: the method code,
    #: packed parameters, job vector and linearised event table simulate gives its kernel,
    #: and that kernel's address.
    prepare: Callable
    #: ``(t, x, u, w) -> str``: simulate's message of a ground impact.
    impact_message: Callable
    #: ``(end, n_steps, event) -> str``: simulate's message of a flight that ended at zero
    #: speed (``event`` empty) or at the terminal event named ``event``.
    stop_message: Callable
    #: ``(prm, t, z) -> tuple of str``: simulate's warnings at the end ``(t, z)`` of a flight
    #: of packed ``prm`` with an exit area (the thrust acting negative there).
    end_warnings: Callable


def simulate_run_path() -> RunPath:
    """The run path a chunk takes: :func:`gravturn.simulate`, the prepared run
    (:func:`gravturn.prepared.prepare`: the very kernel inputs simulate's lean path runs) and
    the stop messages (:mod:`gravturn.messages`)."""
    from ..messages import impact_message, stop_message
    from ..prepared import end_thrust_warnings, prepare
    from ..simulation import simulate

    def kernel_inputs(case: Case, method: str, tol: float, max_steps: int):
        run = prepare(case, method, tol, max_steps)
        # (a run's own warnings are its launch's, of a start below 1 m/s: no row the batch
        # takes, starts() sends those to simulate)
        return run.code, run.prm, run.job, run.events, run.kernel

    def stop_at(end: State, n_steps: int, event: str) -> str:
        return stop_message(Status.EVENT if event else Status.SPEED_ZERO, end, n_steps, event,
                            [])
    return RunPath(simulate, kernel_inputs, impact_message, stop_at,
                   end_thrust_warnings)


@dataclass
class _Batch:
    """The points of a chunk that go through the compiled batch loop, by block: the start
    state of each row, its point index and group, and the kernel inputs of each group (a
    block of groups: one for the points that share a vehicle, one per point of a family)."""

    #: The method and the coefficient kernel of every group (one kernel a batch).
    code: int = 0
    kernel: int = 0
    n_groups: int = 0
    x0: list[np.ndarray] = field(default_factory=list)
    rows: list[np.ndarray] = field(default_factory=list)
    gid: list[np.ndarray] = field(default_factory=list)
    prm: list[np.ndarray] = field(default_factory=list)
    job: list[np.ndarray] = field(default_factory=list)
    evt: list[np.ndarray] = field(default_factory=list)
    t1: list[np.ndarray] = field(default_factory=list)
    m1: list[np.ndarray] = field(default_factory=list)

    def add(self, inputs: FamilyInputs, x0: np.ndarray, rows: np.ndarray,
            gid: np.ndarray) -> None:
        """Add the groups ``inputs`` (one row each) and the points ``rows`` flying them (start
        states ``x0``, groups ``gid`` counted within ``inputs``)."""
        for store, block in zip((self.prm, self.job, self.evt, self.t1, self.m1), inputs):
            store.append(block)
        self.x0.append(x0)
        self.rows.append(rows)
        self.gid.append(gid + self.n_groups)
        self.n_groups += inputs.prm.shape[0]


class _Batches(dict):
    """A chunk's batches, one for each (method, coefficient kernel) its groups fly."""

    def of(self, code: int, kernel: int) -> _Batch:
        """The batch of the groups of method ``code`` flown by ``kernel``."""
        batch = self.get((code, kernel))
        if batch is None:
            batch = self[(code, kernel)] = _Batch(code, kernel)
        return batch


def _lanes_fit(case: Case) -> bool:
    """Whether the lanes fly ``case``: either earth, the exponential atmosphere, with an exit
    area or not (the lane kernel of the case's formulation); the rows one at a time fly the
    standard atmosphere (whose layers the lanes do not switch)."""
    return not case.environment.us76


def run_chunk(case_text: str, names: Sequence[str], values: np.ndarray, tol: float, method: str,
              max_steps: int) -> tuple[np.ndarray, dict[int, str]]:
    """Run the points ``values`` (rows; columns in the order of ``names``) of the case given as
    TOML text.

    Returns the output array (one row per point, columns
    :data:`~gravturn.sweeps.outputs.OUTPUTS`; the status as its index in
    :data:`~gravturn.sweeps.outputs.STATUS_CODES`) and the messages of the points that did not
    reach burn-out (row index -> message; also the warnings of a point).  Pure and picklable:
    the unit of work of local and distributed runs.
    """
    run = _ChunkRun(case_text, names, values, tol, method, max_steps)
    batches = _Batches()
    if not run.add_family(batches):
        for rows in run.groups():
            run.add_group(rows, batches)
    for batch in batches.values():
        run.run_batch(batch)
    return run.out, run.messages


def _starts(la, polar: np.ndarray) -> np.ndarray:
    """The batch rows' start states ``(x0, z0, speed, gamma_deg)``: the launch ``la``'s
    position and each row's polar velocity ``polar``."""
    k = polar.shape[0]
    return np.column_stack([np.full(k, la.x0), np.full(k, la.z0), polar])


class _ChunkRun:
    """The state of one :func:`run_chunk`: its inputs, output array and messages."""

    def __init__(self, case_text: str, names: Sequence[str], values: np.ndarray, tol: float,
                 method: str, max_steps: int):
        self.path = simulate_run_path()
        self.names, self.tol, self.method, self.max_steps = names, tol, method, max_steps
        self.values = np.asarray(values, dtype=float)
        self.out = np.zeros((self.values.shape[0], N_OUT))
        self.messages: dict[int, str] = {}
        self.base = base_dict(case_text)
        self.vel = [j for j, k in enumerate(names) if k in VELOCITY_KEYS]

    def general(self, i: int) -> None:
        """One point through the public API (validation and simulate)."""
        row, out, messages = self.values[i], self.out, self.messages
        try:
            c = case_from_dict(point_dict(self.base, self.names, row))
            tr = self.path.simulate(c, self.method, tol=self.tol, max_steps=self.max_steps)
        except InputError as e:  # includes LaunchError (e.g. from rest off gamma*)
            out[i, COLUMN["status"]] = INVALID
            messages[i] = f"{describe(self.names, row)}: {e}"
            return
        e = tr.end
        est = tr.error_estimate
        out[i] = (CODE_OF[tr.status.code], tr.n_steps, e.t, e.x, e.z, e.u, e.w, e.mass,
                  math.nan if est is None else est)
        if tr.status is not Status.BURNOUT:
            messages[i] = tr.message
        self.warn(i, tr.warnings)  # e.g. a start at nearly rest: the point's message says so

    @functools.cached_property
    def event_names(self) -> list[str]:
        """The names of the case's events (rows 2, 3, ... of every event table)."""
        return [e.name for e in case_from_dict(self.base).events]

    def groups(self) -> list[np.ndarray]:
        """The point indices grouped by everything but the launch velocity (bit patterns, so
        that -0.0 and 0.0 stay apart), in order of first appearance."""
        n = self.values.shape[0]
        struct = [j for j, k in enumerate(self.names) if k not in VELOCITY_KEYS]
        if struct:
            bits = np.ascontiguousarray(self.values[:, struct]).view(np.int64)
            _, first, inv = np.unique(bits, axis=0, return_index=True, return_inverse=True)
            inv = inv.ravel()
        else:
            first, inv = np.zeros(1, dtype=np.int64), np.zeros(n, dtype=np.int64)
        order_ = np.argsort(inv, kind="stable")
        splits = np.cumsum(np.bincount(inv, minlength=len(first)))[:-1]
        return np.split(order_, splits)

    def batch_case(self, d: dict) -> Case | None:
        """The validated case of a group whose points the batch loop can fly (one stage, a
        regular polar start, methods III, I, II; either earth and atmosphere: the lanes fly
        only some of them, :func:`_lanes_fit`), else None."""
        launch = d.get("launch", {})
        polar = "speed" in launch and not ("u0" in launch or "w0" in launch)
        vel_names = [self.names[j] for j in self.vel]
        simple = self.method in _FAST_METHODS and "stage" not in d and polar \
            and not any(k in launch for k in LIFTOFF_KEYS) \
            and not ("launch.u0" in vel_names or "launch.w0" in vel_names)
        if not simple:
            return None
        try:
            return case_from_dict(d)
        except InputError:
            return None  # each point's own validation explains

    def starts(self, rows: np.ndarray, launch: dict) -> tuple[np.ndarray, np.ndarray]:
        """The polar start ``(speed, gamma_deg)`` of the points ``rows`` (their launch
        velocity keys over the case's ``launch`` table) and the points the batch loop can
        start: the checks of Launch.from_speed for a regular start; other points take the
        general path (a start below 1 m/s is nearly rest: simulate warns, and so does the
        sweep)."""
        S = np.full(rows.size, float(launch["speed"]))
        gd0 = launch.get("gamma_deg")
        GD = np.full(rows.size, math.nan if gd0 is None else float(gd0))
        for j in self.vel:
            (S if self.names[j] == "launch.speed" else GD)[:] = self.values[rows, j]
        ok = (S >= 1.0) & (S <= 1.0e5) & (GD > -180.0) & (GD <= 180.0)
        # from_speed's refusal of a velocity component nonzero and subnormal, on the few
        # points where one is near it (numpy's trigonometry for the others: an ulp away from
        # cos_sin_deg's, which cannot make 1e-300 subnormal)
        with np.errstate(all="ignore"):
            rad = np.radians(GD)
            near = ok & ((np.abs(S * np.cos(rad)) < 1e-300) | (np.abs(S * np.sin(rad)) < 1e-300))
        for i in np.flatnonzero(near):
            s = float(S[i])
            ok[i] = not direction_lost(s, *velocity_components(s, float(GD[i])))
        return np.column_stack([S, GD]), ok

    def add_family(self, batches: _Batches) -> bool:
        """Add every point to the batch at once when the keys other than the launch velocity
        are vehicle and environment numbers (:mod:`.family`) of a case the batch loop flies:
        validated and packed on arrays; a point the checks reject takes the general path (its
        message).  False (nothing done) for any other sweep."""
        struct = [k for k in self.names if k not in VELOCITY_KEYS]
        gcase = self.batch_case(self.base) if all(is_family_key(k) for k in struct) else None
        if gcase is None or gcase.launch.mode == "rest":
            return self.fly_plan_family()
        if not struct or refused_keys(gcase, struct):
            return False  # (launch velocities only: the groups' batch, one case)
        n = self.values.shape[0]
        fields = family_fields(gcase, self.names, self.values)
        rows = np.arange(n)
        polar, ok = self.starts(rows, self.base.get("launch", {}))
        ok &= accepted(fields, n, gcase)
        for i in rows[~ok]:
            self.general(int(i))
        take = rows[ok]
        if take.size:
            code, _, job, _, kernel = self.path.prepare(gcase, self.method, self.tol,
                                                        self.max_steps)
            batches.of(code, kernel).add(
                family_inputs(gcase, fields, take, code, job, polar[take]),
                _starts(gcase.launch, polar[take]), take, np.arange(take.size, dtype=np.int64))
        return True

    def fly_plan_family(self) -> bool:
        """Fly every point now, as a chain of arcs (:mod:`.plan_family`), when the case is one
        of stages, coasts and a lift-off phase that chain flies and the keys are its vehicle,
        stage, environment and launch numbers; a point it does not fly takes the general path.
        False (nothing done) for any other sweep."""
        struct = [k for k in self.names if k not in VELOCITY_KEYS]
        if self.method not in _FAST_METHODS \
                or not all(plan_checks.is_plan_key(k, self.base) for k in self.names):
            return False
        try:
            case = case_from_dict(self.base)
        except InputError:
            return False  # (each point's own validation explains)
        if not plan_family.chain_flies(case) or refused_keys(case, struct) or (
                self.method != "III" and any(st.varies for st in case.stages)):
            return False  # (methods I and II refuse a varying schedule: gt.sweep refuses the
            # whole run first, RunSettings.checked; a guard for run_chunk called directly)
        from ..series import continuation as cont
        from ..series import warmup
        n = self.values.shape[0]
        stages, env = plan_checks.plan_fields(case, self.base, self.names, self.values)
        launch_ok, launch = plan_checks.launches(case, self.base, self.names, self.values)
        take = np.flatnonzero(plan_checks.accepted(stages, env, n, case) & launch_ok)
        order = cont.order_for_tol(self.tol)
        flights = plan_family.plan_links(
            case, *plan_checks.fields_at(stages, env, take, launch), take.size,
            SERIES_CODES[self.method], self.tol, order)
        flown = take[flights.rows]
        for i in np.setdiff1d(np.arange(n), flown):
            self.general(int(i))
        if flown.size:
            lanes = warmup.sweep_lanes(order)
            warmup.rows_loop(order)  # (the lift-off arcs fly row by row)
            end = fly_chain(flights.links, flights.y0, case.launch.t0, self.max_steps, lanes)
            self.write_chain(flown, end, flights.links)
            for j, w in flights.warnings.items():
                if end.ending[j] != OTHER:  # (simulate's warnings of a point flown here)
                    self.warn(int(flown[j]), w)
        return True

    def write_chain(self, r: np.ndarray, end: ChainEnd, links: list) -> None:
        """Write the points ``r`` of a chain (:func:`.chain.fly_chain`'s ``end``) that reached
        burn-out, the ground, zero speed or a terminal event of the case's, with simulate's
        words; any other through simulate."""
        OUT, C = self.out, COLUMN
        fin = end.ending != OTHER
        prm = np.empty((r.size, links[0].prm.shape[1]))
        for j, link in enumerate(links):  # (the mass from the arc flown last, its packing)
            prm[end.last == j] = link.prm[end.last == j]
        rf = r[fin]
        how = end.ending[fin]
        OUT[rf, C["status"]] = np.select([how == BURNT_OUT, how == GROUND, how == AT_EVENT],
                                         [BURNOUT, CODE_OF["ground_impact"], CODE_OF["event"]],
                                         CODE_OF["speed_zero"])
        OUT[rf, C["n_steps"]] = end.steps[fin]
        OUT[rf, C["t"]] = end.t[fin]
        for c, key in enumerate(("x", "z", "u", "w")):
            OUT[rf, C[key]] = end.y[fin, c]
        OUT[rf, C["mass"]] = mass_of(prm[fin], end.t[fin])
        OUT[rf, C["error_estimate"]] = end.error[fin]
        for i in np.flatnonzero(end.ending == GROUND).tolist():
            t, (x, _, u, w) = float(end.t[i]), end.y[i].tolist()
            self.messages[int(r[i])] = self.path.impact_message(t, x, u, w)
        for i in np.flatnonzero((end.ending == SPEED_ZERO) | (end.ending == AT_EVENT)).tolist():
            o = OUT[r[i]]
            state = State(*(float(o[C[k]]) for k in END_STATE))
            name = self.event_names[end.event[i] - 2] if end.ending[i] == AT_EVENT else ""
            self.messages[int(r[i])] = self.path.stop_message(state, int(end.steps[i]), name)
        for i in r[~fin].tolist():
            self.general(i)

    def add_group(self, rows: np.ndarray, batches: _Batches) -> None:
        """Add the points ``rows`` of one group to the batch, or run them by simulate."""
        d = point_dict(self.base, self.names, self.values[rows[0]])
        gcase = self.batch_case(d)
        if gcase is None:
            for i in rows:
                self.general(int(i))
            return
        polar, ok = self.starts(rows, d.get("launch", {}))
        for i in rows[~ok]:
            self.general(int(i))
        if not ok.any():
            return
        if not _lanes_fit(gcase) and ok.sum() < 2:  # (one row alone: simulate costs no more)
            for i in rows[ok]:
                self.general(int(i))
            return
        code, prm, job, evt, kernel = self.path.prepare(gcase, self.method, self.tol,
                                                        self.max_steps)
        v = gcase.vehicle
        inputs = FamilyInputs(prm[None], job[None], evt[None], np.array([gcase.t1]),
                              np.array([v.m0 - v.propellant_mass]))
        batches.of(code, kernel).add(inputs, _starts(gcase.launch, polar[ok]), rows[ok],
                                     np.zeros(int(ok.sum()), dtype=np.int64))

    def run_batch(self, batch: _Batch) -> None:
        """Fly the batch in the compiled batch loop (or, until it is in this machine's cache,
        one row at a time: :func:`gravturn.series.warmup.sweep_lanes`) and write its ends; a
        row that ends otherwise than at burn-out, ground impact or speed zero goes through
        simulate."""
        from ..series import continuation as cont
        from ..series import warmup
        from ..series.kernels import arc_code
        order = cont.order_for_tol(self.tol)
        kernel, prm0 = batch.kernel, batch.prm[0][0]
        if prm0[I_ATM] != 2.0:  # (the lanes do not switch the standard atmosphere's layers)
            lanes = warmup.sweep_lanes(order)
        else:
            lanes = False
            warmup.rows_loop(order)
        # (the lane kernel of the batch's formulation: its earth and air, as its kernel's)
        lane_kernel = cont.lane_kernel_address(arc_code(batch.code, prm0, False),
                                               order) if lanes else 0
        if any(e.shape[1:] != batch.evt[0].shape[1:] for e in batch.evt):  # pragma: no cover
            raise RuntimeError("sweep: event tables of different sizes")  # one per method
        rows_b = np.concatenate(batch.rows)
        gidx = np.concatenate(batch.gid)
        B = np.empty((rows_b.size, cont.B_COLUMNS))
        PRM_a, JOB_a = np.concatenate(batch.prm), np.concatenate(batch.job)
        EVT_a = np.concatenate(batch.evt)
        spec = cont.batch_spec(kernel, lane_kernel, batch.code, True)
        # (until the batch loop is in this machine's cache, or where numba would vectorise exp
        # and log across the lanes with SVML, not the C library's bits: every row alone, the
        # same bits)
        loop = cont.propagate_batch if lanes else cont.propagate_rows
        loop(spec, np.concatenate(batch.x0), PRM_a, gidx, JOB_a, EVT_a, B)
        # burn-out, ground impact or speed zero (rows 0 and 1 of the event table): what
        # simulate's lean path gives, with the same conversions; any other end goes through
        # simulate itself
        # (rows 0 and 1 of the events, then the case's: no switching event ends a flight)
        st, evn = B[:, cont.B_STATUS], B[:, cont.B_EVENT]
        take = (st == cont.DONE) | ((st == cont.EVENT) & (evn < 2 + len(self.event_names)))
        self.write_ends(batch, rows_b[take], gidx[take], B[take], PRM_a)
        for i in rows_b[~take]:
            self.general(int(i))

    def write_ends(self, batch: _Batch, r: np.ndarray, gidx: np.ndarray, Bt: np.ndarray,
                   PRM: np.ndarray) -> None:
        """Write the batch rows ``r`` that reached burn-out, the ground or speed zero (their
        batch output ``Bt``, their groups ``gidx``, the groups' packed parameters ``PRM``),
        with simulate's conversions and words."""
        from ..series import continuation as cont
        OUT, C = self.out, COLUMN
        done, evn = Bt[:, cont.B_STATUS] == cont.DONE, Bt[:, cont.B_EVENT]
        zero, at_event = ~done & (evn == 1), ~done & (evn >= 2)
        t_end = np.where(done, np.concatenate(batch.t1)[gidx], Bt[:, cont.B_T])
        OUT[r, C["status"]] = np.select([done, zero, at_event], [
            BURNOUT, CODE_OF["speed_zero"], CODE_OF["event"]], CODE_OF["ground_impact"])
        OUT[r, C["n_steps"]] = Bt[:, cont.B_STEPS]
        OUT[r, C["t"]] = t_end
        OUT[r, C["x"]] = Bt[:, cont.B_X]
        OUT[r, C["z"]] = Bt[:, cont.B_Z]
        OUT[r, C["u"]] = np.where(zero, 0.0, Bt[:, cont.B_U])
        OUT[r, C["w"]] = np.where(zero, 0.0, Bt[:, cont.B_W])
        mass = np.concatenate(batch.m1)[gidx]
        if not done.all():  # (the mass at an end short of burn-out, from its group's packing)
            short = ~done
            mass[short] = mass_of(PRM[gidx[short]], t_end[short])
        OUT[r, C["mass"]] = mass
        OUT[r, C["error_estimate"]] = Bt[:, cont.B_ERR]
        ends = r[~done]
        impact = OUT[ends, C["status"]] == CODE_OF["ground_impact"]
        # ground impacts (the common end short of burn-out) straight from the numbers, in
        # simulate's words; speed zero through simulate's message builder
        cols = [C[k] for k in ("t", "x", "u", "w")]
        for i, t, x, u, w in zip(ends[impact].tolist(), *OUT[ends[impact]][:, cols].T.tolist()):
            self.messages[i] = self.path.impact_message(t, x, u, w)
        rows = Bt[~done][~impact, cont.B_EVENT].astype(int).tolist()  # (their events' rows)
        for i, e in zip(ends[~impact].tolist(), rows):
            o = OUT[i]
            end = State(*(float(o[C[k]]) for k in END_STATE))
            event = self.event_names[e - 2] if e >= 2 else ""
            self.messages[i] = self.path.stop_message(end, int(o[C["n_steps"]]), event)
        xa = PRM[gidx, I_XA] != 0.0  # (an exit area: simulate's end warnings, after its message)
        for i, prm in zip(r[xa].tolist(), PRM[gidx[xa]]):
            self.warn(i, self.path.end_warnings(prm, float(OUT[i, C["t"]]),
                                                float(OUT[i, C["z"]])))

    def warn(self, i: int, warnings) -> None:
        """Append ``warnings`` to point ``i``'s message (simulate's warnings of that point)."""
        if warnings:
            w = "; ".join(f"warning: {x}" for x in warnings)
            self.messages[i] = f"{self.messages[i]}; {w}" if i in self.messages else w
