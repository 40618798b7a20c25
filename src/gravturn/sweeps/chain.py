"""A flight of several arcs for many points at once: the arcs one after the other, each
flown for every point still flying by one call of the sweep's batch loops
(:func:`gravturn.series.batch.propagate_batch` or
:func:`~gravturn.series.batch.propagate_rows`), the state handed on between arcs as
:func:`gravturn.flight.fly` hands it on (physical ``(x, z, u, w)`` at the time reached,
the step budget left, the error estimates summed in the order flown).

A :class:`Link` is one arc of every point: its method code, kernels, packed parameters,
linearised events and job vectors (their start and step budget filled in when the link is
flown), the end it is planned to (the time at which it is done) and what
ends it and lets the flight go on (its own terminal event, reaching its planned end, one
segment of a start from rest).  :func:`fly_chain` flies the links and says, for each point,
how the flight ended: at the last link's end (burn-out), on the ground, at zero speed, or
in some other way, which the caller gives to :func:`gravturn.simulate` (one point at a time,
for its message and figures).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..layout import (B_COLUMNS, B_ERR, B_EVENT, B_STATUS, B_STEPS, B_T, B_U, B_W, B_X, B_Z, DONE,
                      EVENT, I_ATM, I_C, I_M0, I_T0, J_FIRST, J_FLOOR,
                      J_MAX_STEPS, J_ORDER, J_S0, J_S1, J_SAMPLES, J_TOL, JOB_SIZE, MAX_STEPS,
                      RAIL, REST)
from .. import events as ev
from ..dynamics import cos_sin_deg_each, thrust_losses
from ..flight.launch import kick_speed
from ..flight.layers import start_layers
from ..series import continuation as cont
from ..series.variables import floors

__all__ = ["Link", "ChainEnd", "arc_jobs", "s_of", "fly_chain", "fly_link", "RUNNING", "BURNT_OUT",
           "GROUND", "SPEED_ZERO", "OTHER", "AT_EVENT"]

#: What :func:`fly_chain` says of a point: still flying (only between links), at the last
#: link's planned end, on the ground, at zero speed, or otherwise (the caller's to run), or
#: at one of the case's terminal events (``ChainEnd.event``: its row in the events).
RUNNING, BURNT_OUT, GROUND, SPEED_ZERO, OTHER, AT_EVENT = range(6)


@dataclass(frozen=True)
class Link:
    """One arc of every point of a chain (row ``i`` of each array: point ``i``'s).

    Attributes
    ----------
    code : int
        The method code of the arc (:mod:`gravturn.series.job`: 1, 2, 3, the rail, the start
        from rest).
    kernel, lane_kernel : int
        The addresses of its coefficient kernel and of its lane kernel (0: every row alone,
        :func:`~gravturn.series.batch.propagate_rows`).
    prm : ndarray, shape (k, n_params)
        Each point's packed parameters of the arc.
    events : ndarray, shape (k, n_events, EV_COLUMNS)
        Each point's event table linearised for the arc (row 0 the ground, row 1 the speed's
        zero, then the case's events: :func:`gravturn.events.build`).
    job : ndarray, shape (k, JOB_SIZE)
        Each point's job vector (:func:`arc_jobs`); the start ``J_S0`` and the step budget are
        set by :func:`fly_chain` from where the flight is.
    t_stop : ndarray, shape (k,)
        The time at which the arc is done (its end ``J_S1`` as a time).
    stop : int
        The index of the arc's own terminal event (the release from the rail, the kick), the
        end that lets the flight go on; -1 for none.
    done_goes_on : bool
        Whether the flight goes on after the arc is done at ``t_stop`` (a stage's burn or
        coast with an arc after it, a vertical rise ended by a kick time); else being done
        ends the chain there (burn-out) if this is the last link, and is any other end (the
        caller's) before it.
    turn_deg : ndarray or None
        After the arc's own stop: each row's velocity turned to this flight path angle (deg),
        its speed kept (:func:`gravturn.flight.launch.turned`: the pitch-over kick).
    case_events : int
        How many of the case's events follow rows 0 and 1 (a terminal one that ends an arc
        the flight may end in ends it ``AT_EVENT``).
    release_events : tuple of gravturn.Event
        The case's terminal events checked where the arc lets the flight go on (a rail's or a
        vertical rise's end, simulate's rules): a row where one holds there and was crossed
        since the launch, or where one is crossed by the kick's turn, ends as ``OTHER``
        (simulate's, for its event).
    thrust, thrust_rate, t_a : ndarray, float, ndarray
        The engine's thrust at the start ``t_a`` of the planned arc and its rate, where the
        stage has an exit area: a row whose thrust acting (``thrust + thrust_rate (t - t_a) -
        exit_area p(z)``, :func:`gravturn.dynamics.thrust_losses`) is negative where it is
        checked has simulate's warning, and ends as ``OTHER`` (the caller's, for its words).
    check_start, check_end : bool
        Whether the thrust acting is checked where the link starts (the planned arc's start:
        a stage's ignition, a schedule interval's start) and where it ends.
    """

    code: int
    kernel: int
    lane_kernel: int
    prm: np.ndarray
    events: np.ndarray
    job: np.ndarray
    t_stop: np.ndarray
    stop: int = -1
    done_goes_on: bool = False
    turn_deg: np.ndarray | None = None
    case_events: int = 0
    release_events: tuple = ()
    thrust: np.ndarray | None = None
    thrust_rate: float = 0.0
    t_a: np.ndarray | None = None
    check_start: bool = False
    check_end: bool = False

    @property
    def one_segment(self) -> bool:
        """The start from rest: one series segment, whose end (the step budget of one) lets
        the flight go on."""
        return self.code == REST

    @property
    def ends_here(self) -> bool:
        """Whether the flight may end in this arc, on the ground or at zero speed, with no word
        of the caller's; not on a rail or in a vertical rise (simulate then warns that it was
        never left: such a row ends as ``OTHER``)."""
        return self.code != RAIL

    @property
    def layered(self) -> bool:
        """The arc flies the standard atmosphere: each row starts in the layer its state moves
        into (:func:`gravturn.flight.layers.start_layer`, set in its parameters and switching
        events), every row alone (the lanes do not switch layers)."""
        return bool(self.prm.shape[0]) and self.prm[0, I_ATM] == 2.0


@dataclass
class ChainEnd:
    """How every point's flight ended (row ``i``: point ``i``'s).

    Attributes
    ----------
    ending : ndarray of int
        ``RUNNING`` (only between links), ``BURNT_OUT``, ``GROUND``, ``SPEED_ZERO``,
        ``AT_EVENT`` or ``OTHER``.
    t : ndarray
        The time reached, s.
    y : ndarray, shape (k, 4)
        The physical state reached.
    steps : ndarray of int
        The steps flown, all links.
    error : ndarray
        The error estimates summed in the order flown.
    last : ndarray of int
        The index of the link flown last.
    event : ndarray of int
        ``AT_EVENT``: the row of the case's terminal event in the events (2 the first).
    """

    ending: np.ndarray
    t: np.ndarray
    y: np.ndarray
    steps: np.ndarray
    error: np.ndarray
    last: np.ndarray
    event: np.ndarray


def s_of(code: int, t: np.ndarray, prm: np.ndarray) -> np.ndarray:
    """:func:`gravturn.series.variables.s_of` of every row (the same operations)."""
    if code >= 3:
        return t - prm[:, I_T0]
    tau = prm[:, I_C] * (t - prm[:, I_T0]) / prm[:, I_M0]
    return tau if code == 1 else 1.0 - tau


def arc_jobs(code: int, prm: np.ndarray, s1: np.ndarray, tol: float, order: int,
             first: bool) -> np.ndarray:
    """The job vectors of an arc of method ``code`` to ``s1`` (one per row of ``prm``), as
    :func:`gravturn.series.job.make_job` with :func:`gravturn.series.variables.floors` makes
    them (eight event samples a step); the start and the step budget are :func:`fly_chain`'s."""
    k = prm.shape[0]
    job = np.zeros((k, JOB_SIZE))
    job[:, J_S1], job[:, J_TOL], job[:, J_ORDER] = s1, tol, order
    job[:, J_SAMPLES] = 8
    job[:, J_FIRST] = 1.0 if first else 0.0
    job[:, J_FLOOR:J_FLOOR + 4] = floors(code, prm)
    return job


def _turned(y: np.ndarray, gamma_deg: np.ndarray) -> None:
    """Every row's velocity turned to its ``gamma_deg``, its speed kept, in place: the
    operations of :func:`gravturn.flight.launch.turned` on the rows (its
    :func:`~gravturn.flight.launch.kick_speed`; the trigonometry once a distinct angle)."""
    c, s = cos_sin_deg_each(gamma_deg)
    sp = kick_speed(y[:, 2], y[:, 3])
    y[:, 2], y[:, 3] = sp * c, sp * s


def fly_chain(links: list[Link], y0: np.ndarray, t0: float, max_steps: int,
              lanes: bool) -> ChainEnd:
    """Fly ``links`` one after the other for every row, from the physical states ``y0`` (k, 4)
    at ``t0``, within ``max_steps`` steps in all.

    ``lanes``: whether a link with a lane kernel flies in the batch loop's lanes
    (:func:`~gravturn.series.batch.propagate_batch`; the caller's choice,
    :func:`gravturn.series.warmup.sweep_lanes`), else every row alone
    (:func:`~gravturn.series.batch.propagate_rows`, the same numbers).  A row goes on to the
    next link where its arc ended as the link says; it ends on the ground or at zero speed at
    rows 0 and 1 of its events, at a terminal event of the case's where the flight may end
    (``AT_EVENT``); anything else (the step budget spent, a non-finite value, a planned end
    where none lets the flight go on) ends it as ``OTHER``.
    """
    k = y0.shape[0]
    end = ChainEnd(np.full(k, RUNNING), np.full(k, float(t0)), np.array(y0, dtype=float),
                   np.zeros(k, dtype=np.int64), np.zeros(k), np.zeros(k, dtype=np.int64),
                   np.full(k, -1, dtype=np.int64))
    for j, link in enumerate(links):
        rows = np.flatnonzero(end.ending == RUNNING)
        if rows.size == 0:
            break
        left = max_steps - end.steps[rows]
        short = left <= 0
        end.ending[rows[short]] = OTHER
        rows, left = rows[~short], left[~short]
        if link.check_start:
            rows, left = _acting(end, link, rows, left)
        if link.layered:
            _start_layers(link, rows, end.t[rows], end.y[rows])
        JOB = link.job[rows].copy()
        JOB[:, J_S0] = s_of(link.code, end.t[rows], link.prm[rows])
        JOB[:, J_MAX_STEPS] = 1 if link.one_segment else left
        OUT = np.empty((rows.size, B_COLUMNS))
        fly_link(link, rows, end.y[rows], JOB, OUT, lanes and link.lane_kernel != 0)
        going = _fold(end, link, rows, OUT, j, last=j == len(links) - 1)
        if link.turn_deg is not None or link.release_events:
            _release(end, link, rows[going], y0[rows[going]])
        if link.check_end:
            _acting(end, link, rows, left)
    end.ending[end.ending == RUNNING] = OTHER  # (none should be: the last link ends every flight)
    return end


def _acting(end: ChainEnd, link: Link, rows: np.ndarray, left: np.ndarray) -> tuple:
    """``rows`` (and their step budgets ``left``) but those whose thrust acting is negative
    where they are, which end as ``OTHER``."""
    loss = thrust_losses(link.prm[rows], end.y[rows, 1])
    bad = link.thrust[rows] + link.thrust_rate * (end.t[rows] - link.t_a[rows]) - loss < 0.0
    end.ending[rows[bad]] = OTHER
    return rows[~bad], left[~bad]


def _start_layers(link: Link, rows: np.ndarray, t: np.ndarray, y: np.ndarray) -> None:
    """Each row's parameters and switching events of ``link`` in the layer of the standard
    atmosphere its state ``y`` at ``t`` moves into towards the link's planned end (what
    :func:`gravturn.flight.layers.arc_event_table` does at an arc's start)."""
    for i, layer in zip(rows.tolist(), start_layers(y, t, link.t_stop[rows]).tolist()):
        cont.set_layer(link.prm[i], link.events[i], layer)


def fly_link(link: Link, rows: np.ndarray, X0: np.ndarray, JOB: np.ndarray, OUT: np.ndarray,
             lanes: bool) -> None:
    """The rows ``rows`` of ``link`` flown from the physical states ``X0`` with the jobs
    ``JOB``, their ends written into ``OUT`` (the batch loops' output rows)."""
    spec = cont.batch_spec(link.kernel, link.lane_kernel if lanes else 0, link.code, False)
    loop = cont.propagate_batch if lanes else cont.propagate_rows
    with np.errstate(all="ignore"):  # (the interpreted loops, GRAVTURN_NO_JIT, warn)
        loop(spec, X0, link.prm[rows], np.arange(rows.size, dtype=np.int64), JOB,
             link.events[rows], OUT)


def _fold(end: ChainEnd, link: Link, rows: np.ndarray, OUT: np.ndarray, j: int,
          last: bool) -> np.ndarray:
    """Where each of ``rows`` is after ``link`` (its batch output ``OUT``); which of them go
    on from the arc's own stop or from its planned end (a mask of ``rows``)."""
    st, ev = OUT[:, B_STATUS], OUT[:, B_EVENT]
    end.steps[rows] += OUT[:, B_STEPS].astype(np.int64)
    end.error[rows] += OUT[:, B_ERR]
    end.last[rows] = j
    done = st == DONE
    own = (st == EVENT) & (ev == link.stop) if link.stop >= 0 else np.zeros(rows.size, bool)
    seg = (st == MAX_STEPS) if link.one_segment else np.zeros(rows.size, bool)
    ground = (st == EVENT) & (ev == 0)
    zero = (st == EVENT) & (ev == 1)
    case_event = (st == EVENT) & (ev >= 2) & (ev < 2 + link.case_events)
    end.t[rows] = np.where(done, link.t_stop[rows], OUT[:, B_T])
    end.y[rows] = OUT[:, [B_X, B_Z, B_U, B_W]]
    end.y[rows[zero], 2:] = 0.0
    done_on = done if link.done_goes_on else np.zeros(rows.size, bool)
    how = np.full(rows.size, OTHER)
    how[own | seg | done_on] = RUNNING
    if last and not link.done_goes_on:
        how[done] = BURNT_OUT
    if link.ends_here:
        how[ground] = GROUND
        how[zero] = SPEED_ZERO
        how[case_event] = AT_EVENT
        end.event[rows[case_event]] = ev[case_event]
    end.ending[rows] = how
    return own | done_on


def _release(end: ChainEnd, link: Link, rows: np.ndarray, y_launch: np.ndarray) -> None:
    """The ``rows`` released from a rail or a vertical rise (``y_launch``: their launch
    states), as :func:`gravturn.flight.fly` releases them: a row where a terminal event of
    ``link.release_events`` holds at the release and was crossed since the launch ends as
    ``OTHER``; the others' velocities turned by the kick (``link.turn_deg``), a row whose
    turn crosses one of those events ending as ``OTHER`` too."""
    y = end.y[rows]
    stopped = np.zeros(rows.size, dtype=bool)
    if link.release_events:
        stopped[:] = [any(ev.holds(e, yr) and ev.jump((e,), ya, yr)
                          for e in link.release_events) for ya, yr in zip(y_launch, y)]
    if link.turn_deg is not None:
        before = y.copy()
        _turned(y, link.turn_deg[rows])
        end.y[rows] = y
        # (a turn keeps the position: no altitude's function changes across it)
        turning = tuple(e for e in link.release_events if e.kind != "altitude")
        if turning:
            stopped |= np.array([bool(ev.jump(turning, a, b)) for a, b in zip(before, y)],
                                dtype=bool)
    end.ending[rows[stopped]] = OTHER
