"""The result of :func:`gravturn.sensitivity`: the end quantities of the flight, their first
derivatives with respect to the case keys asked for, the plain trajectory, and the saved
document that :func:`gravturn.rerun` runs again."""

from __future__ import annotations

import functools
import operator
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..errors import InputError
from ..trajectory import Recipe, Status, Trajectory
from ..trajectory.state import ORBIT_QUANTITIES
from .endpoint import QUANTITIES, QUANTITY_UNITS
from .orbit_rows import ORBIT_ROWS, orbit_warnings

__all__ = ["SensitivityResult", "derivative_unit", "quantities_of", "empty_rows", "end_values",
           "UNITS"]

#: The unit of every quantity a result can have: :data:`~.endpoint.QUANTITY_UNITS` and, on a
#: round earth, those of the orbit (:data:`gravturn.trajectory.ORBIT_QUANTITIES`).
UNITS = {**QUANTITY_UNITS, **ORBIT_QUANTITIES}


def quantities_of(environment: Any) -> tuple[str, ...]:
    """The end quantities of a flight in ``environment`` (a :class:`gravturn.Environment`):
    :data:`~.endpoint.QUANTITIES`, and on a round earth the orbit's
    (:data:`~.orbit_rows.ORBIT_ROWS`) after them."""
    return QUANTITIES + ORBIT_ROWS if environment.round else QUANTITIES


def derivative_unit(quantity_unit: str, key_unit: str) -> str:
    """The unit of ``d(quantity)/d(key)``: ``m/N``, ``m/s per kg/s``, ``deg/deg``, ``m`` (a
    dimensionless key)."""
    if key_unit == "1":
        return quantity_unit
    if "/" in key_unit or "/" in quantity_unit:
        return f"{quantity_unit} per {key_unit}"
    return f"{quantity_unit}/{key_unit}"


@functools.lru_cache(maxsize=8)
@functools.lru_cache(maxsize=8)
def _getter(quantities: tuple[str, ...]):
    """The quantities' values of a :class:`~gravturn.trajectory.State`, as a tuple."""
    return operator.attrgetter(*quantities)


def end_values(trajectory: Trajectory, quantities: tuple[str, ...]) -> np.ndarray:
    """The values of ``quantities`` at the end of ``trajectory``, a read-only array."""
    end = trajectory.end
    if quantities is QUANTITIES:  # (the flat earth's, at once)
        values = np.array((end.t, end.x, end.z, end.u, end.w, end.speed, end.gamma_deg,
                           end.mass))
    else:
        values = np.array(_getter(quantities)(end), dtype=float)
    values.flags.writeable = False
    return values


@functools.lru_cache(maxsize=64)
def empty_rows(shape: tuple[int, ...]) -> np.ndarray:
    """A read-only empty array of ``shape`` (the event rows of a result without events)."""
    a = np.zeros(shape)
    a.flags.writeable = False
    return a


@dataclass(frozen=True, eq=False)
class SensitivityResult:
    """The end of a flight and the first derivatives of its end quantities.

    Attributes
    ----------
    wrt : tuple of str
        The case keys, as given.
    key_units : tuple of str
        The unit of each key.
    values : ndarray, shape (n,)
        The end quantities (:attr:`quantities`, ``n`` of them: 8, and 13 on a round earth)
        of the plain flight, read-only (an escape orbit's ``apoapsis_alt`` is inf).
    jacobian : ndarray, shape (n, len(wrt))
        ``jacobian[i, j] = d(quantities[i])/d(wrt[j])``, total derivatives (the end moves with
        the burn time or the ground-impact time), each per unit of its key (per degree for a
        ``*_deg`` key); read-only.  The rows of an orbit quantity that has no derivative are
        nan: an escape orbit's ``apoapsis_alt`` (``energy >= 0``), a circular orbit's apsides
        (:mod:`.orbit_rows`); :attr:`warnings` says so.
    trajectory : Trajectory
        The plain flight (:func:`gravturn.simulate` of the case, method, tolerance and
        events).
    method, tol
        How it was computed.
    events : tuple of (str, float)
        The located events, in time order: ``(name, t)`` of each, as ``trajectory.events``
        (the case's and the caller's events, recorded or terminal, and the ground impact
        where the flight ends there); an event crossed several times once per crossing.
    event_values : ndarray, shape (len(events), n)
        The quantities at each event (of the plain flight), read-only.
    event_jacobians : ndarray, shape (len(events), n, len(wrt))
        ``event_jacobians[e, i, j]``: the total derivative of ``quantities[i]`` at event ``e``
        with respect to ``wrt[j]`` (the event time moves with the keys); read-only.
    hessian : ndarray, shape (n, len(wrt), len(wrt)), or None
        With ``order=2``: ``hessian[i, j, k] = d^2(quantities[i])/d(wrt[j]) d(wrt[k])`` at the
        end (symmetric in ``j, k``), total second derivatives per unit of each key; read-only.
    """

    wrt: tuple[str, ...]
    key_units: tuple[str, ...]
    values: np.ndarray
    jacobian: np.ndarray
    trajectory: Trajectory
    method: str
    tol: float
    # ---- the events' sensitivities (.events, .event_d) ----------------------------------------
    events: tuple[tuple[str, float], ...] = ()
    event_values: np.ndarray = field(default_factory=lambda: np.zeros((0, len(QUANTITIES))))
    event_jacobians: np.ndarray = field(default=None)  # type: ignore[assignment]
    # ---- (end of the events' fields) ----------------------------------------------------------
    hessian: np.ndarray | None = None

    def __post_init__(self) -> None:
        n = len(self.quantities)
        if self.event_jacobians is None:  # no events: an empty array of the keys' width
            object.__setattr__(self, "event_jacobians", np.zeros((0, n, len(self.wrt))))
        if self.event_values.shape == (0, len(QUANTITIES)) != (0, n):  # (the default's)
            object.__setattr__(self, "event_values", np.zeros((0, n)))

    @classmethod
    def at_burnout(cls, trajectory: Trajectory, how: tuple, wrt: tuple,
                   jacobian: np.ndarray) -> "SensitivityResult":
        """The result of a flight that ends at burn-out without located events (no event
        rows, no Hessian): :func:`gravturn.sensitivity`'s one-call path, which users do not
        call.  The fields as ``__init__`` sets them, set at once (a frozen dataclass's
        ``__init__`` sets each through ``object.__setattr__``: 2 us of a 30 us call).

        Parameters
        ----------
        trajectory : Trajectory
            The plain flight, ended at burn-out.
        how : tuple
            ``(method, tol)``.
        wrt : tuple
            ``(keys, their units)``.
        jacobian : ndarray, shape (n, len(keys))
            The end's derivatives (made read-only here).

        Returns
        -------
        SensitivityResult
        """
        quantities = quantities_of(trajectory.case.environment)
        values = end_values(trajectory, quantities)
        jacobian.flags.writeable = False
        n, k = len(quantities), len(wrt[0])
        self = object.__new__(cls)
        self.__dict__.update(wrt=wrt[0], key_units=wrt[1], values=values, jacobian=jacobian,
                             trajectory=trajectory, method=how[0], tol=how[1], events=(),
                             event_values=empty_rows((0, n)),
                             event_jacobians=empty_rows((0, n, k)),
                             hessian=None)
        return self

    @property
    def quantities(self) -> tuple[str, ...]:
        """The end quantities, in the rows of :attr:`jacobian`: t, x, z, u, w, speed,
        gamma_deg, mass, and on a round earth speed_inertial, gamma_inertial_deg,
        apoapsis_alt, periapsis_alt, energy (:func:`quantities_of`)."""
        return quantities_of(self.case.environment)

    @property
    def warnings(self) -> tuple[str, ...]:
        """One line for each point (the end, an event) where an orbit quantity's derivatives
        are nan: an escape orbit's apoapsis, a circular orbit's apsides (:mod:`.orbit_rows`);
        empty on a flat earth."""
        if not self.case.environment.round:
            return ()
        points = [("the end", self.values, self.jacobian)] + [
            (f"event {n} (t = {t:.10g} s)", self.event_values[e], self.event_jacobians[e])
            for e, (n, t) in enumerate(self.events)]
        q = self.quantities
        return tuple(w for where, v, J in points for w in orbit_warnings(
            where, dict(zip(q, map(float, v))), dict(zip(q, J))))

    @property
    def status(self) -> Status:
        """How the flight ended: ``Status.BURNOUT``, ``Status.GROUND_IMPACT`` or, at a terminal
        event, ``Status.EVENT``."""
        return self.trajectory.status

    @property
    def case(self):
        """The case flown."""
        return self.trajectory.case

    def _row(self, q: str) -> int:
        quantities = self.quantities
        if q not in quantities:
            raise InputError("quantity", q, "one of " + ", ".join(quantities))
        return quantities.index(q)

    def value(self, q: str) -> float:
        """The end value of quantity ``q`` (one of :attr:`quantities`), in its unit
        (:meth:`unit`)."""
        return float(self.values[self._row(q)])

    def d(self, q: str, key: str) -> float:
        """``d(q)/d(key)`` at the end of the flight, in :meth:`unit` ``(q, key)``."""
        if key not in self.wrt:
            raise InputError("key", key, "one of the keys asked for: " + ", ".join(self.wrt))
        return float(self.jacobian[self._row(q), self.wrt.index(key)])

    @property
    def order(self) -> int:
        """1, or 2 with the second derivatives (:attr:`hessian`)."""
        return 1 if self.hessian is None else 2

    def d2(self, q: str, key1: str, key2: str) -> float:
        """``d^2(q)/d(key1) d(key2)`` at the end of the flight (``order=2``), in the unit of
        ``q`` per unit of each key."""
        if self.hessian is None:
            raise InputError("order", 1, "2 for second derivatives (gt.sensitivity(..., "
                             "order=2))")
        for key in (key1, key2):
            if key not in self.wrt:
                raise InputError("key", key, "one of the keys asked for: " + ", ".join(self.wrt))
        return float(self.hessian[self._row(q), self.wrt.index(key1), self.wrt.index(key2)])

    def unit(self, q: str, key: str | None = None) -> str:
        """The unit of quantity ``q``, or with ``key`` that of ``d(q)/d(key)``."""
        qu = UNITS[self.quantities[self._row(q)]]
        if key is None:
            return qu
        if key not in self.wrt:
            raise InputError("key", key, "one of the keys asked for: " + ", ".join(self.wrt))
        return derivative_unit(qu, self.key_units[self.wrt.index(key)])

    # ---- the events' sensitivities ------------------------------------------------------------

    def _event(self, name: str, k: int) -> int:
        """The index in :attr:`events` of crossing ``k`` of the event ``name``."""
        at = [i for i, (n, _) in enumerate(self.events) if n == name]
        if not at:
            names = sorted({n for n, _ in self.events})
            raise InputError("event", name, "one of the recorded events: " + (
                ", ".join(names) if names else "none was located"))
        if not isinstance(k, int) or isinstance(k, bool) or not -len(at) <= k < len(at):
            raise InputError("k", k, f"an index of the crossings of {name}: 0..{len(at) - 1} "
                             f"(or -{len(at)}..-1 from the last)")
        return at[k]

    def event_time(self, name: str, k: int = 0) -> float:
        """The time (s) of crossing ``k`` (0: the first, -1: the last) of the event ``name``."""
        return float(self.events[self._event(name, k)][1])

    def event_value(self, name: str, q: str, k: int = 0) -> float:
        """Quantity ``q`` at crossing ``k`` (0: the first, -1: the last) of the event ``name``,
        in :meth:`unit` ``(q)``."""
        return float(self.event_values[self._event(name, k), self._row(q)])

    def event_d(self, name: str, q: str, key: str, k: int = 0) -> float:
        """``d(q)/d(key)`` at crossing ``k`` of the event ``name``: the total derivative of
        quantity ``q`` there (the event time moves with the key, ``t``'s derivative is that
        of the event time), in :meth:`unit` ``(q, key)``.

        Parameters
        ----------
        name : str
            A located event's name (:attr:`events`; ``ground_impact`` where the flight ends
            on the ground).
        q : str
            One of :attr:`quantities`.
        key : str
            One of :attr:`wrt`.
        k : int
            Which crossing of an event crossed several times, in time order (0: the first,
            -1: the last).

        Raises
        ------
        InputError
            For a name that was not located (it names the event), a ``k`` beyond its
            crossings, an unknown quantity or key.
        """
        e = self._event(name, k)
        if key not in self.wrt:
            raise InputError("key", key, "one of the keys asked for: " + ", ".join(self.wrt))
        return float(self.event_jacobians[e, self._row(q), self.wrt.index(key)])

    def _events_body(self) -> dict[str, Any]:
        """The events of :meth:`to_dict` (none: no key, the document as before)."""
        if not self.events:
            return {}
        quantities = self.quantities
        return {"events": [
            {"name": n, "t": float(t),
             "values": {q: float(v) for q, v in zip(quantities, self.event_values[e])},
             "jacobian": {q: {k: float(self.event_jacobians[e, i, j])
                              for j, k in enumerate(self.wrt)}
                          for i, q in enumerate(quantities)}}
            for e, (n, t) in enumerate(self.events)]}

    def _events_table(self) -> list[str]:
        """The text blocks of the recorded (not terminal) events of :meth:`table`."""
        out = []
        for e, (n, t) in enumerate(self.events):
            if e == len(self.events) - 1 and self.status is not Status.BURNOUT:
                break  # the terminal event (or the ground) is the end: the main table
            out += ["", f"at event {n}, t = {t:.10g} s:", ""] + \
                self._grid(self.event_values[e], self.event_jacobians[e])
        return out

    # ---- (end of the events' sensitivities) ---------------------------------------------------

    @property
    def recipe(self) -> Recipe:
        """The call that made it (the head of :meth:`to_dict`; the events given beside the
        case's are saved with the case, as :func:`gravturn.simulate`'s)."""
        return Recipe("gravturn.sensitivity", (("wrt", list(self.wrt)),
                                               ("method", self.method), ("tol", self.tol))
                      + ((("order", 2),) if self.hessian is not None else ()),
                      self.trajectory.recipe.events)

    def to_dict(self) -> dict[str, Any]:
        """The saved document: the head (``kind`` ``gravturn.sensitivity``, ``case``,
        ``settings``: what :func:`gravturn.rerun` reads), then the status, the end values
        and the derivatives ``jacobian[quantity][key]`` with their units; where events were
        located, ``events``: for each its ``name``, ``t``, ``values`` and ``jacobian``; where
        an orbit quantity has no derivative, ``warnings`` (:attr:`warnings`; the JSON shows an
        inf or nan as null)."""
        quantities = self.quantities
        body = {
            "status": self.status.value,
            "quantities": list(quantities),
            "wrt": list(self.wrt),
            "values": {q: float(v) for q, v in zip(quantities, self.values)},
            "units": {q: UNITS[q] for q in quantities},
            "key_units": dict(zip(self.wrt, self.key_units)),
            "jacobian": {q: {k: float(self.jacobian[i, j]) for j, k in enumerate(self.wrt)}
                         for i, q in enumerate(quantities)},
        }
        body.update(self._events_body())
        if self.warnings:
            body["warnings"] = list(self.warnings)
        if self.hessian is not None:
            body["hessian"] = {q: {k1: {k2: float(self.hessian[i, j1, j2])
                                        for j2, k2 in enumerate(self.wrt)}
                                   for j1, k1 in enumerate(self.wrt)}
                               for i, q in enumerate(self.quantities)}
        return self.recipe.document(self.case, body)

    def _grid(self, values: np.ndarray, jacobian: np.ndarray) -> list[str]:
        """The lines of a table of ``values`` and their derivatives ``jacobian`` (a row per
        quantity, a column per key)."""
        head = ["quantity", "value", "unit"] + [f"d/d {k} [per {u}]" if u != "1" else
                                                f"d/d {k}" for k, u in
                                                zip(self.wrt, self.key_units)]
        rows = [[q, f"{values[i]:.10g}", UNITS[q]] +
                [f"{jacobian[i, j]:.8g}" for j in range(len(self.wrt))]
                for i, q in enumerate(self.quantities)]
        widths = [max(len(r[c]) for r in [head] + rows) for c in range(len(head))]
        fmt = [(str.ljust if c in (0, 2) else str.rjust) for c in range(len(head))]
        return ["  ".join(fmt[c](r[c], widths[c]) for c in range(len(head))).rstrip()
                for r in [head] + rows]

    def table(self, warnings: bool = True) -> str:
        """The derivatives as a text table: a row per quantity (its end value and unit), a
        column per key (``d/d key``, per the key's unit); then the same at each recorded
        event; and (``warnings``) the :attr:`warnings` (the command prints them on stderr
        instead)."""
        t = self.trajectory
        end = {Status.BURNOUT: "burn-out", Status.GROUND_IMPACT: "ground impact"}.get(
            self.status) or f"event {self.events[-1][0]}"
        title = (f"sensitivities of {t.case.display_name} at {end}, t = {t.t_end:.10g} s "
                 f"(method {self.method}, tol {self.tol:g}); each derivative in the unit of "
                 f"its quantity per unit of its key")
        return "\n".join([title, ""] + self._grid(self.values, self.jacobian) +
                         self._hessian_lines() + self._events_table() +
                         [f"warning: {w}" for w in (self.warnings if warnings else ())])

    def _hessian_lines(self) -> list[str]:
        """With ``order=2``: a line per quantity of its second derivatives, a pair of keys
        ``k1 <= k2`` each."""
        if self.hessian is None:
            return []
        out = ["", "second derivatives d2(quantity)/d(key1) d(key2), in the quantity's unit "
                   "per unit of each key:"]
        n = len(self.wrt)
        for i, q in enumerate(self.quantities):
            cells = [f"{self.wrt[a]},{self.wrt[b]} = {self.hessian[i, a, b] + 0.0:.8g} "
                     f"[{self.unit2(q, self.wrt[a], self.wrt[b])}]"
                     for a in range(n) for b in range(a, n)]
            out.append(f"  {q}: " + "; ".join(cells))
        return out

    def unit2(self, q: str, key1: str, key2: str) -> str:
        """The unit of ``d^2(q)/d(key1) d(key2)`` (:meth:`d2`): the quantity's per unit of
        each key, e.g. ``m per N^2``, ``m/s per (kg/s) per N`` (a compound unit in
        parentheses; a dimensionless key adds nothing: ``m per N`` for thrust and cd)."""
        units = [self.key_units[self.wrt.index(k)] for k in (key1, key2) if k in self.wrt]
        if len(units) != 2:
            bad = key1 if key1 not in self.wrt else key2
            raise InputError("key", bad, "one of the keys asked for: " + ", ".join(self.wrt))
        qu = UNITS[self.quantities[self._row(q)]]
        per = [f"({u})" if "/" in u or "^" in u else u for u in units if u != "1"]
        if not per:
            return qu
        if len(per) == 2 and per[0] == per[1]:
            return f"{qu} per {per[0]}^2"
        return f"{qu} per " + " per ".join(per)
