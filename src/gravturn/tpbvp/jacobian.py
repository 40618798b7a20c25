"""The exact Jacobian of the shooting's target residual, from the flight's own sensitivities
(:func:`gravturn.sensitivity`) instead of finite differences; None -- and the Newton
iteration's forward differences -- wherever a free parameter, a target or the case is outside
their scope.

A free parameter is a case key (``launch_angle``: ``launch.gamma_deg``; ``kick_deg``:
``launch.kick_deg``, the pitch-over kick's; ``alpha_deg`` and ``eps_deg``: the sum over every
stage's key, since they set every stage) or the end of the flight (``cutoff``: the state moves
with the right-hand side at the cut, ``dy/dt1 = f(t1, y)``).  The flight differentiated is the
map's own, flown to its cut (:func:`cut_case`).  A target is a row of the end state's
derivatives: the ground-relative quantities' (:func:`~gravturn.sensitivities.endpoint.
end_rows`) and, on a round earth, the orbit's (inertial speed and path angle, apoapsis,
periapsis: :func:`~gravturn.sensitivities.orbit_rows.orbit_block`, the chain rule of the
orbit's formulas from the same state derivatives).
"""

from __future__ import annotations

import dataclasses
from typing import Sequence

import numpy as np

from ..dynamics import I_T0, layered_prm
from ..series.job import METHOD_III
from ..series.kernels import rate
from ..errors import InputError, IntegrationError
from ..methods import METHODS
from ..model import Case
from ..sensitivities import check_case, sensitivity
from ..sensitivities.endpoint import QUANTITIES, end_rows
from ..sensitivities.orbit_rows import ORBIT_ROWS, orbit_block
from .burnout_map import BurnoutMap
from .problem import ORBIT_QUANTITIES, Target

__all__ = ["ExactJacobian", "ROWS", "cut_case", "scope"]

#: The targets the sensitivities give: target -> quantity of
#: :attr:`gravturn.SensitivityResult.quantities` (the orbit's on a round earth only: the
#: problem refuses them on a flat one).
ROWS = {"x1": "x", "z1": "z", "u1": "u", "w1": "w", "v1": "speed", "gamma1": "gamma_deg",
        **ORBIT_QUANTITIES}
#: The free parameters that set one key of every stage.
STAGE_KEYED = ("alpha_deg", "eps_deg")
#: The free parameters that are one launch key: free parameter -> key.
LAUNCH_KEYED = {"launch_angle": "launch.gamma_deg", "kick_deg": "launch.kick_deg"}
#: The free parameters the exact Jacobian takes.
FREE = tuple(LAUNCH_KEYED) + ("cutoff",) + STAGE_KEYED


def scope(bmap: BurnoutMap, targets: Sequence[Target]) -> str:
    """Why the exact Jacobian of ``targets`` on ``bmap`` is not computed ('' if it is): a free
    parameter or a target the sensitivities do not differentiate, a method without them (I,
    II), a case outside their scope (:func:`gravturn.sensitivities.check_case`: a start from
    rest, ...)."""
    for fp in bmap.free:
        if fp.name not in FREE:
            return f"free {fp.name}: no case key the sensitivities differentiate"
    for t in targets:
        if t.quantity not in ROWS:
            return f"target {t.quantity}: not an end quantity of the sensitivities"
    if not METHODS[bmap.method].sensitivities:
        return f"method {bmap.method} has no sensitivities"
    try:
        check_case(bmap.case, bmap.method)
    except InputError as e:
        return str(e)
    return ""


def cut_case(case: Case, t_cut: float) -> Case:
    """The case whose flight ends at ``t_cut`` and is the flight of ``case`` until then: the
    stages after the one flying at ``t_cut`` dropped, its burn (propellant) or its coast
    shortened to end there (stages of constant engines)."""
    if t_cut >= case.t_final:
        return case
    t = case.launch.t0
    last = len(case.stages) - 1
    for k, st in enumerate(case.stages):
        burn_end = t + st.exhaust_time
        head = case.stages[:k]
        if t_cut < burn_end:
            v = dataclasses.replace(st.vehicle,
                                    propellant_mass=(t_cut - t) * st.vehicle.mass_flow)
            return case.replace(stages=head + (dataclasses.replace(st, vehicle=v,
                                                                   coast_time=0.0),))
        if t_cut == burn_end:
            return case.replace(stages=head + (dataclasses.replace(st, coast_time=0.0),))
        t = burn_end + st.coast_time
        if t_cut < t or k == last:
            return case.replace(stages=head + (dataclasses.replace(
                st, coast_time=min(t_cut, t) - burn_end),))
    return case


class ExactJacobian:
    """``J(p, r)``: the Jacobian of :meth:`BurnoutMap.residual` of ``targets`` at ``p``, or None
    where it is not computed (out of :func:`scope`, or a flight the sensitivities refuse).

    Attributes
    ----------
    why : str
        Why it is never computed for this problem ('' if it is).
    flights : int
        The sensitivity flights it flew (calls of :func:`gravturn.sensitivity`; each flies the
        plain flight and carries the keys' tangent columns over its segments), also counted in
        the map's ``sensitivity_flights``.
    refused : int
        The iterates it returned None for (finite differences instead).
    """

    def __init__(self, bmap: BurnoutMap, targets: Sequence[Target]):
        self.bmap = bmap
        self.targets = tuple(targets)
        self.why = scope(bmap, targets)
        self.flights = 0
        self.refused = 0

    def keys(self, case: Case) -> list[tuple[str, ...]]:
        """The case keys of each free parameter but ``cutoff`` (its column is the rate)."""
        stages = range(1, len(case.stages) + 1)
        return [(LAUNCH_KEYED[fp.name],) if fp.name in LAUNCH_KEYED else
                tuple(f"stage.{k}.{fp.name}" for k in stages)
                for fp in self.bmap.free if fp.name != "cutoff"]

    def state_derivatives(self, p: Sequence[float]) -> np.ndarray | None:
        """``d(x, z, u, w)/dp`` (4 x k) at the end of the map's flight for ``p``, or None;
        kept in the map's :attr:`~BurnoutMap.derivatives` (a point is flown once)."""
        key = tuple(float(v) for v in p)
        store = self.bmap.derivatives
        if key not in store:
            if len(store) > 4096:
                store.clear()
            store[key] = self.fly(p)
        return store[key]

    def fly(self, p: Sequence[float]) -> np.ndarray | None:
        """The derivatives of :meth:`state_derivatives`, flown: the key columns by one
        sensitivity flight (none with only the cut-off free), the cut-off's by the rate."""
        bm = self.bmap
        t_cut = bm.t_cut(p)
        try:
            case = cut_case(bm.case_for(p), t_cut)
        except InputError:
            return None
        keys = self.keys(case)
        cols = iter(self.key_columns(case, keys, t_cut) if keys else ())
        out = [self.rate(p, t_cut, bm.state(p)) if fp.name == "cutoff" else next(cols, None)
               for fp in bm.free]
        return None if any(c is None for c in out) else np.column_stack(out)

    def key_columns(self, case: Case, keys: list[tuple[str, ...]],
                    t_cut: float) -> list[np.ndarray]:
        """``d(x, z, u, w)/d(free)`` of each group of ``keys`` (summed over the group) at the
        end of the flight of ``case`` (which ends at ``t_cut``), by one sensitivity flight;
        [] where the sensitivities refuse it (a flight that ends elsewhere)."""
        bm = self.bmap
        self.flights += 1
        bm.sensitivity_flights += 1
        try:
            res = sensitivity(case, [k for ks in keys for k in ks], method=bm.method,
                              tol=bm.tol)
        except (InputError, IntegrationError):
            return []
        if abs(res.value("t") - t_cut) > 1e-9 * max(abs(t_cut), 1.0):
            return []  # (not the map's end: a flight that ended otherwise)
        jac = res.jacobian[[res.quantities.index(q) for q in ("x", "z", "u", "w")]]
        ends = np.cumsum([len(ks) for ks in keys])
        return [jac[:, e - len(ks):e].sum(axis=1) for e, ks in zip(ends, keys)]

    def rate(self, p: Sequence[float], t_cut: float, y: np.ndarray) -> np.ndarray | None:
        """``f(t1, y)``: how the state at the cut moves with the cut-off time (the right-hand
        side with the packed parameters of the arc flying at ``t1``; in the standard
        atmosphere in the layer of ``y``)."""
        where = self.bmap.arc_at(p, t_cut)
        if where is None or where[1] is not None:
            return None  # (no arc, or a lift-off arc: not in the sensitivities' scope)
        y = np.asarray(y, dtype=float)
        # (a piece's parameters are in the layer its flight ended in: the point's layer)
        prm = layered_prm(where[0], float(y[1]))
        return rate(METHOD_III, t_cut - float(prm[I_T0]), y, prm)

    def __call__(self, p: np.ndarray, r: np.ndarray) -> np.ndarray | None:
        if self.why:
            return None
        y = self.bmap.state(p)
        dy = None if y is None else self.state_derivatives(p)
        if dy is None:
            self.refused += 1
            return None
        zero = np.zeros(dy.shape[1])  # (the end time's and mass's rows: not targets)
        y = np.asarray(y, dtype=float)
        rows = end_rows(zero, y, dy, zero)
        names = QUANTITIES
        env = self.bmap.case.environment
        if env.round:  # (the free parameters move no parameter of the earth: d_earth 0)
            rows = np.vstack([rows, orbit_block(y, dy, (env.mu, env.radius, env.rotation_rate),
                                                np.zeros((3, dy.shape[1])))])
            names = QUANTITIES + ORBIT_ROWS
        J = np.array([rows[names.index(ROWS[t.quantity])] / t.scale for t in self.targets])
        if not np.all(np.isfinite(J)):  # (a circular orbit's apsides, an escape's apoapsis)
            self.refused += 1
            return None
        return J
