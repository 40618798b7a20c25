"""The prepared run: the inputs of the one kernel call that flies a one-stage case from a
regular start to burn-out, made once per (case, method, tol, max_steps) and reused, in the
spirit of heyoka's reusable integrator object.

:func:`gravturn.simulate` runs it for the common case (one stage, no schedule or coast, a
regular start, no user events, no cut-off): one kernel call, its output taken as the
:class:`~gravturn.trajectory.FlightOutput` of one piece and one phase, the trajectory's details
made from it on first use; the sweep's batch loop (:mod:`gravturn.sweeps.chunk`) runs the very
same kernel with the same inputs, so a sweep point equals its own simulate.  Any other flight goes through
the flight plan (:func:`gravturn.flight.fly`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from . import events as ev
from .dynamics import I_ATM, I_T, I_XA, mass_of, pack, thrust_loss
from .flight import SeriesPiece, launch_warnings
from .flight.launch import thrust_warning
from .flight.layers import arc_event_table
from .layout import SERIES_CODES
from .memo import memo_of
from .model import Case
from .series import continuation as cont
from .trajectory import FlightOutput, PhaseSpan, Recipe, State, Status, Trajectory

__all__ = ["PreparedRun", "prepare", "lean_hit", "lean_run", "run_prepared", "fly_prepared",
           "trajectory_of", "simulate_recipe", "CODE"]

#: The kernel code of each series method.
CODE = SERIES_CODES


@dataclass(frozen=True, eq=False)
class PreparedRun:
    """The kernel inputs of a flight from the launch state to burn-out.

    Attributes
    ----------
    method, tol, max_steps
        What was prepared (for a one-stage case with a regular start; a series method).  The
        run holds no reference to its case: it lives in the case's memo table
        (:mod:`gravturn.memo`), which a reference back would keep alive for ever.
    code, order : int
        The kernel's method code and the series order of ``tol``.
    prm : ndarray
        The packed parameters (:func:`gravturn.dynamics.pack`).
    ys : ndarray
        The launch state in the method's variables.
    job : ndarray
        The job vector (span, tolerance, order, step budget, floors).
    events : ndarray
        The event table of the case's own events, linearised for the method.
    y_a : ndarray
        The launch state ``(x, z, u, w)``.
    kernel : int
        The address of the method's coefficient kernel at ``order``
        (:func:`gravturn.series.kernels.kernel_address`), which the step loop calls.
    t0, t1, m1 : float
        Launch and burn-out times (s), burn-out mass (kg).
    warnings : tuple of str
        The launch's warnings.
    start : State
        The launch state with its mass.
    recipe : Recipe
        The call ``simulate(case, method, tol=tol, max_steps=max_steps)`` its trajectories
        carry (:class:`gravturn.trajectory.Recipe`).
    layered, exit_area : bool
        Whether ``prm`` is the standard atmosphere's (the step loop switches the layers of a
        copy) and has an engine exit area (the thrust acting may be negative).
    """

    method: str
    tol: float
    max_steps: int
    code: int
    order: int
    prm: np.ndarray
    ys: np.ndarray
    job: np.ndarray
    events: np.ndarray
    y_a: np.ndarray
    kernel: int = field(repr=False)
    t0: float
    t1: float
    m1: float
    warnings: tuple[str, ...]
    start: State
    recipe: Recipe
    layered: bool
    exit_area: bool


def simulate_recipe(method: str, tol: float, max_steps: int, t_end: float | None,
                    events: tuple) -> Recipe:
    """The recipe of ``simulate(case, method, tol=tol, max_steps=max_steps, t_end=t_end,
    events=events)`` (the settings of ``gravturn.results.SETTINGS["gravturn.simulate"]``)."""
    return Recipe("gravturn.simulate", (("method", method), ("tol", tol),
                                        ("max_steps", max_steps), ("t_end", t_end)), events)


def prepare(case: Case, method: str, tol: float, max_steps: int) -> PreparedRun:
    """The prepared run of ``case`` (one stage, a regular start) by series ``method``, made
    once per case object and arguments (arguments assumed valid: :func:`gravturn.simulate`
    checks them)."""
    memo = memo_of(case)
    key = ("prepared", method, tol, max_steps)
    run = memo.get(key)
    if run is None:
        run = memo[key] = _prepare(case, method, tol, max_steps)
    return run


def lean_hit(case: Case, method: str, tol: float, max_steps: int) -> PreparedRun | None:
    """The prepared run :func:`lean_run` made before for these very arguments (of these
    types: a str, a float, an int), else None: arguments :func:`gravturn.simulate` checked
    when it made the run (the repeated call of one case skips the checks)."""
    if type(tol) is float and type(max_steps) is int and type(method) is str:
        return memo_of(case).get(("lean", method, tol, max_steps)) or None
    return None


def lean_run(case: Case, method: str, tol: float, max_steps: int) -> PreparedRun | None:
    """The prepared run of ``case`` if its flight is the common case (one stage without
    schedule or coast, a regular start), else None; decided once per case object."""
    memo = memo_of(case)
    key = ("lean", method, tol, max_steps)
    run = memo.get(key)
    if run is None:
        run = memo[key] = prepare(case, method, tol, max_steps) \
            if case.launch.mode == "regular" and case.single_stage else False
    return run or None


def _prepare(case: Case, method: str, tol: float, max_steps: int) -> PreparedRun:
    from .series import variables as var
    code = CODE[method]
    prm = pack(case)
    order = cont.order_for_tol(tol)
    la = case.launch
    y_a = np.array([la.x0, la.z0, la.u0, la.w0])
    ys = np.empty(4)
    var.to_series(code, y_a, prm, ys)
    s1 = {cont.METHOD_III: case.burn_time, cont.METHOD_I: case.tau1,
          cont.METHOD_II: case.mu1}[code]
    s0 = 1.0 if code == cont.METHOD_II else 0.0
    job = cont.make_job(s0, s1, tol, order, max_steps, var.floors(code, prm), 8, True)
    # the case's own events too: simulate's lean path has none, but the sweep's batch kernel
    # runs this, and a point its terminal event stops goes to the general path there
    _, _, evt = ev.build(case.events, series=True)
    prm, evt = arc_event_table(evt, code, prm, y_a, la.t0, case.t1)  # (and the layers')
    v = case.vehicle
    return PreparedRun(method=method, tol=tol, max_steps=max_steps, code=code,
                       order=order, prm=prm, ys=ys, job=job, events=evt, y_a=y_a,
                       kernel=_kernel(code, order, prm),
                       t0=la.t0, t1=case.t1, m1=v.m0 - v.propellant_mass,
                       warnings=tuple(launch_warnings(la)),
                       start=State(la.t0, la.x0, la.z0, la.u0, la.w0, v.m0),
                       recipe=simulate_recipe(method, tol, max_steps, None, ()),
                       layered=bool(prm[I_ATM] == 2.0), exit_area=bool(prm[I_XA]))


def _kernel(code: int, order: int, prm: np.ndarray) -> int:
    """The coefficient kernel of ``code`` at ``order`` for the packed ``prm`` (method III's on
    a round earth, in the layered atmosphere), with the step loop ready to call it."""
    from .series import warmup
    kernel = cont.arc_kernel_address(code, order, prm, varying=False)
    warmup.step_loop(order)
    return kernel


def run_prepared(case: Case, run: PreparedRun) -> Trajectory | None:
    """Fly the prepared run of ``case``: one kernel call and a lean trajectory, or None when
    the flight does not reach burn-out, ground impact or speed zero (the general path then
    reports it with all its details: same kernel, same numbers)."""
    return trajectory_of(case, run, fly_prepared(run))


def fly_prepared(run: PreparedRun, events: np.ndarray | None = None) -> tuple:
    """The one kernel call of ``run`` (with the event table ``events``, default the run's):
    the step loop's ``(status, n, BLOCK, s_end, x, z, u, w, EVR)``
    (:func:`gravturn.series.stepping.propagate`)."""
    prm = run.prm
    events = run.events if events is None else events
    if run.layered:  # (the step loop switches the layer of these copies)
        prm, events = prm.copy(), events.copy()
    # (compiled kernels use numba's numpy error model: no floating-point exceptions to silence)
    return cont.propagate(run.kernel, run.code, run.ys, prm, run.job, events)


def trajectory_of(case: Case, run: PreparedRun, flown: tuple) -> Trajectory | None:
    """The lean trajectory of the kernel call ``flown`` of ``run`` (:func:`fly_prepared`, with
    the run's own events), or None (:func:`run_prepared`)."""
    st, n, BLOCK, s_end, x, z, u, w, EVR = flown
    if st != cont.DONE:
        if st == cont.EVENT and EVR.shape[0] and int(EVR[-1, 0]) in (0, 1):
            return _impact(case, run, n, BLOCK, s_end, (x, z, u, w), EVR)
        return None
    code = run.code
    if code != cont.METHOD_III:  # (the conversion the sweep's batch loop makes, the same kernel)
        x, z, u, w = cont.burnout_physical(code, x, z, u, w, run.prm)
    if type(x) is not float:  # (the uncompiled kernels return numpy scalars)
        x, z, u, w = float(x), float(z), float(u), float(w)
    # (tuple.__new__: a named tuple's constructor without its argument handling)
    end = _new_tuple(State, (run.t1, x, z, u, w, run.m1))
    return Trajectory(_output(run, _BURNOUT, end, n, BLOCK, (), end), case, run.recipe)


_new_tuple = tuple.__new__
_BURNOUT = (Status.BURNOUT, "")  # the stop of a flight that reached burn-out


def _output(run: PreparedRun, stop: tuple[Status, str], end: State, n: int,
            BLOCK: np.ndarray, events: tuple, burnout: State | None) -> FlightOutput:
    """What the one kernel call of ``run`` produced (``stop``: the status and the terminal
    event's name): one piece, one phase."""
    piece = SeriesPiece(run.t0, end.t, run.prm, run.code, BLOCK, run.order, run.y_a)
    phase = _new_tuple(PhaseSpan, ("powered flight", "burn", run.method, run.start, end, n))
    return _new_tuple(FlightOutput, (
        run.method, run.tol, run.order, stop[0], stop[1], run.t0, end, n, (piece,), (phase,),
        events, burnout, () if burnout is None else (burnout,), (),
        run.warnings + end_thrust_warnings(run.prm, end.t, end.z) if run.exit_area
        else run.warnings, ""))


def end_thrust_warnings(prm: np.ndarray, t: float, z: float) -> tuple[str, ...]:
    """The warning the general path gives where the thrust acting at the end (time ``t``,
    altitude ``z``) of a one-stage flight of packed ``prm`` with an exit area is negative (a
    flight sinking back into denser air: :func:`gravturn.flight.launch.thrust_warning`);
    the sweeps' batch path gives it too."""
    return tuple(thrust_warning(1, "the arc's end", t, z, prm[I_T] - thrust_loss(prm, z)))


def _impact(case: Case, run: PreparedRun, n, BLOCK, s_end, q, EVR) -> Trajectory:
    """The lean result of a flight ended by ground impact or speed zero (the two always-on
    terminal events, rows 0 and 1 of the event table), with the conversions of the general
    path (:func:`gravturn.flight.run_arc`)."""
    from .series import variables as var
    code, prm = run.code, run.prm
    names, terminal, _ = ev.build((), series=True)
    ye = np.empty(4)
    var.to_physical(code, np.array(q), prm, ye)
    t_end = float(var.time_of(code, s_end, prm))
    stop = names[int(EVR[-1, 0])]
    status = Status.GROUND_IMPACT if stop == ev.GROUND else Status.SPEED_ZERO
    if status is Status.SPEED_ZERO:
        ye[2:] = 0.0
    mass = float(mass_of(prm, t_end))
    end = State(t_end, float(ye[0]), float(ye[1]), float(ye[2]), float(ye[3]), mass)
    raw = tuple((float(var.time_of(code, EVR[k, 1], prm)), names[int(EVR[k, 0])],
                 bool(terminal[int(EVR[k, 0])])) for k in range(EVR.shape[0]))
    return Trajectory(_output(run, (status, stop), end, n, BLOCK, raw, None), case, run.recipe)
