"""The flight plan: a pure function of the case, the arcs of every stage's schedule and coast in
time order, every stage igniting on time (no integration)."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import numpy as np

from ..dynamics import pack_arc
from ..model import Case, Stage

__all__ = ["PlannedArc", "plan", "stage_arcs"]


@dataclass(frozen=True)
class PlannedArc:
    """One arc of the flight plan: constant kind of motion over ``[t_a, t_b]`` (s).

    Attributes
    ----------
    t_a, t_b : float
        Start and end; ``t_b`` is cut at the plan's ``t_end`` where that falls inside.
    prm : ndarray
        The packed parameters (:func:`gravturn.dynamics.pack_arc`).
    kind : {"burn", "coast"}
    stage : int
        The stage's index (from 0).
    phase : str
        The phase's name as the reports give it ("powered flight", "stage 2 burn", "coast 1").
    settings : dict
        A burn's engine settings at ``t_a`` (:meth:`gravturn.Stage.intervals`); empty for a coast.
    stage_end : bool
        ``t_b`` is the stage's burn-out (a burn's last interval, not cut).
    cut : bool
        ``t_b`` is the plan's ``t_end`` (the flight stops there).
    m_end : float
        The mass at the (uncut) end by the schedule (kg).
    t_ign : float
        The ignition time of the arc's stage (s).
    """

    t_a: float
    t_b: float
    prm: np.ndarray = field(repr=False)
    kind: str
    stage: int
    phase: str
    settings: dict = field(repr=False)
    stage_end: bool
    cut: bool
    m_end: float
    t_ign: float


def stage_arcs(case: Case, stage: Stage, t_ign: float) -> list[tuple[float, float, dict, np.ndarray]]:
    """The powered arcs of ``stage`` ignited at ``t_ign``: ``(t_a, t_b, params, prm)`` for each
    interval of its schedule (:meth:`gravturn.Stage.intervals`, times after ignition), with
    the packed parameters (rates included for a linear schedule)."""
    env, la, veh = case.environment, case.launch, stage.vehicle
    out = []
    for ta, tb, p in stage.intervals():
        prm = pack_arc(env, thrust=p["thrust"], mass_flow=p["mass_flow"], m_start=p["m_start"],
                       t_start=t_ign + ta, area=veh.area, cd=veh.cd, cl=veh.cl,
                       alpha_deg=p["alpha_deg"], eps_deg=p["eps_deg"], x_ref=la.x0,
                       z_ref=la.z0, thrust_rate=p["thrust_rate"],
                       mass_flow_rate=p["mass_flow_rate"], alpha_deg_rate=p["alpha_deg_rate"],
                       eps_deg_rate=p["eps_deg_rate"])
        out.append((ta, tb, p, prm))
    return out


def plan(case: Case, t_end: float | None = None) -> list[PlannedArc]:
    """The arcs of the flight plan of ``case`` from ``launch.t0`` (to ``t_end`` if given).

    Each stage's burn is one arc per interval of its schedule, then its coast (if any); the
    next stage ignites at the end of the coast.  The lift-off phases are not arcs: they are
    flown within the first burn arcs (:func:`gravturn.flight.fly`).
    """
    la = case.launch
    n = len(case.stages)
    out: list[PlannedArc] = []
    t = la.t0
    for k, stage in enumerate(case.stages):
        veh = stage.vehicle
        name = f"stage {k + 1} burn" if n > 1 else "powered flight"
        arcs = stage_arcs(case, stage, t)
        for j, (ta, tb, p, prm) in enumerate(arcs):
            a = _cut(PlannedArc(t_a=t + ta, t_b=t + tb, prm=prm, kind="burn", stage=k,
                                phase=name, settings=p, stage_end=j == len(arcs) - 1,
                                cut=False, m_end=stage.mass_at(tb), t_ign=t), t_end)
            out.append(a)
            if a.cut:
                return out
        t = t + arcs[-1][1]
        if stage.coast_time > 0.0:
            prm = pack_arc(case.environment, thrust=0.0, mass_flow=0.0,
                           m_start=veh.m1 - stage.jettison_mass, t_start=t, x_ref=la.x0,
                           z_ref=la.z0, **stage.coast_aerodynamics())
            a = _cut(PlannedArc(t_a=t, t_b=t + stage.coast_time, prm=prm, kind="coast",
                                stage=k, phase=f"coast {k + 1}", settings={}, stage_end=False,
                                cut=False, m_end=veh.m1 - stage.jettison_mass, t_ign=t),
                     t_end)
            out.append(a)
            if a.cut:
                return out
            t = t + stage.coast_time
    return out


def _cut(a: PlannedArc, t_end: float | None) -> PlannedArc:
    """``a`` ended at ``t_end`` if that is at or before its end (no longer a stage's end)."""
    if t_end is None or t_end > a.t_b:
        return a
    return dataclasses.replace(a, t_b=t_end, stage_end=False, cut=True)
