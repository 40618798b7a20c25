"""A state of the flight: :class:`State` (time, position, velocity, mass), scalars or arrays;
:class:`RoundState`, a state over a round earth, with its inertial velocity and orbit."""

from __future__ import annotations

import functools

import math
from typing import Any, NamedTuple

import numpy as np

__all__ = ["State", "RoundState", "Earth", "on_earth", "ORBIT_QUANTITIES", "orbit_arrays",
           "orbit_formulas"]


class State(NamedTuple):
    """A state of the flight (scalars, or arrays of equal length for several times).

    An immutable named tuple (cheap to make: a sweep creates millions).

    Attributes
    ----------
    t : time, s
    x, z : downrange and altitude, m
    u, w : horizontal and vertical velocity, m/s
    mass : vehicle mass ``m0 - c (t - t0)``, kg
    """

    t: Any
    x: Any
    z: Any
    u: Any
    w: Any
    mass: Any

    @property
    def speed(self) -> Any:
        """Speed ``sqrt(u^2 + w^2)``, m/s."""
        return np.hypot(self.u, self.w) if isinstance(self.u, np.ndarray) else math.hypot(self.u, self.w)

    @property
    def gamma(self) -> Any:
        """Flight path angle ``atan2(w, u)``, rad."""
        return np.arctan2(self.w, self.u) if isinstance(self.u, np.ndarray) else math.atan2(self.w, self.u)

    @property
    def gamma_deg(self) -> Any:
        """Flight path angle, degrees."""
        return np.degrees(self.gamma) if isinstance(self.u, np.ndarray) else math.degrees(self.gamma)

    # the inertial velocity and the orbit: None on the paper's flat earth (RoundState's)
    speed_inertial = gamma_inertial_deg = apoapsis_alt = periapsis_alt = energy = None

    def orbit_rows(self) -> list[tuple[str, str, float, str, str]]:
        """The inertial velocity and orbit as report rows ``(quantity, symbol, value, unit,
        format)``: none on a flat earth."""
        return []

    def as_array(self) -> np.ndarray:
        """``(x, z, u, w)`` as a float array (shape (4,) or (4, n))."""
        return np.array([self.x, self.z, self.u, self.w], dtype=float)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict: t, x, z, u, w, speed, gamma_deg, mass."""
        conv = (lambda a: a.tolist()) if isinstance(self.u, np.ndarray) else float
        return {"t": conv(self.t), "x": conv(self.x), "z": conv(self.z), "u": conv(self.u),
                "w": conv(self.w), "speed": conv(self.speed), "gamma_deg": conv(self.gamma_deg),
                "mass": conv(self.mass)}


class Earth(NamedTuple):
    """The round earth a :class:`RoundState` is over: ``mu`` (m^3/s^2), ``radius`` (m),
    ``rotation_rate`` (rad/s)."""

    mu: float
    radius: float
    rotation_rate: float


#: The orbit quantities of a state over a round earth, with their units (the attributes of a
#: :class:`RoundState`, the columns of a sweep over a round earth).
ORBIT_QUANTITIES = {"speed_inertial": "m/s", "gamma_inertial_deg": "deg",
                    "apoapsis_alt": "m", "periapsis_alt": "m", "energy": "J/kg"}


def orbit_formulas(mu, R, om, z, u, w, sqrt):
    """The orbit formulas, written once over any arithmetic: numbers and numpy arrays
    (:func:`orbit_arrays`, with ``sqrt`` guarded at 0) or the expressions of
    :mod:`gravturn.engine` (whose symbolic derivatives give the sensitivities' orbit rows,
    :mod:`gravturn.sensitivities.orbit_rows`).

    ``r = R + z``, the inertial horizontal velocity ``u_i = u + om r``, the specific energy
    ``E = (u_i^2 + w^2)/2 - mu/r``, the semi-latus rectum ``p = (r u_i)^2/mu`` and the
    eccentricity ``e = sqrt(1 + 2 E p/mu)``.

    Returns
    -------
    tuple
        ``(u_i, E, p/(1 + e) - R, -mu/E - p/(1 + e) - R)``: the periapsis altitude and the
        apoapsis altitude of the ellipse (the last meaningful for ``E < 0`` only; the
        caller decides what an escape orbit's is).
    """
    r = R + z
    ui = u + om * r
    energy = 0.5 * (ui * ui + w * w) - mu / r
    p = (r * ui) ** 2 / mu
    e = sqrt(1.0 + 2.0 * energy * p / mu)
    r_p = p / (1.0 + e)
    return ui, energy, r_p - R, (-mu / energy - r_p) - R


def _guarded_sqrt(a):
    return np.sqrt(np.maximum(0.0, a))


def orbit_arrays(earth: Earth, z, u, w) -> dict[str, np.ndarray]:
    """The :data:`ORBIT_QUANTITIES` of the states ``(z, u, w)`` (arrays, or numbers) over
    ``earth``: the inertial velocity ``(u + Om r, w)``, ``E = v_i^2/2 - mu/r``, the apsides of
    the conic of angular momentum ``r u_i`` (:func:`orbit_formulas`; :class:`RoundState`'s
    and a sweep's columns); the apoapsis altitude inf on an escape orbit (``E >= 0``)."""
    z, u, w = (np.asarray(a, dtype=float) for a in (z, u, w))
    with np.errstate(divide="ignore", invalid="ignore"):
        ui, energy, peri, apo = orbit_formulas(earth.mu, earth.radius, earth.rotation_rate,
                                               z, u, w, _guarded_sqrt)
        apo = np.where(energy < 0.0, apo, np.inf)[()]  # (a number for a number)
    return {"speed_inertial": np.hypot(ui, w),
            "gamma_inertial_deg": np.degrees(np.arctan2(w, ui)),
            "apoapsis_alt": apo, "periapsis_alt": peri, "energy": energy}


class RoundState(State):
    """A (scalar) state over a round, rotating earth (``earth``, an :class:`Earth`): ``x``
    the arc length along the surface, ``z`` the altitude, ``u``, ``w`` the velocity relative
    to the ground along the local horizontal and vertical; with the velocity in the
    non-rotating frame and the Keplerian orbit through the state.  Equal to the
    :class:`State` of the same numbers (a tuple of six); made by :func:`on_earth`."""

    earth: Earth  # (in the instance's dict: a named tuple holds its six fields only)

    @functools.cached_property
    def _orbit(self) -> dict[str, np.ndarray]:
        """The orbit quantities, by :func:`orbit_arrays` (one set of formulas), made once."""
        return orbit_arrays(self.earth, self.z, self.u, self.w)

    @property
    def speed_inertial(self) -> float:
        """Speed in the non-rotating frame, m/s."""
        return float(self._orbit["speed_inertial"])

    @property
    def gamma_inertial_deg(self) -> float:
        """Path angle of the inertial velocity against the local horizontal, degrees."""
        return float(self._orbit["gamma_inertial_deg"])

    @property
    def energy(self) -> float:
        """Specific orbital energy ``v_i^2/2 - mu/r``, J/kg."""
        return float(self._orbit["energy"])

    @property
    def periapsis_alt(self) -> float:
        """Altitude of the periapsis above the earth's radius, m (below ``-radius`` never:
        a radial orbit's is ``-radius``)."""
        return float(self._orbit["periapsis_alt"])

    @property
    def apoapsis_alt(self) -> float:
        """Altitude of the apoapsis above the earth's radius, m (inf on an escape orbit)."""
        return float(self._orbit["apoapsis_alt"])

    def orbit_rows(self) -> list[tuple[str, str, float, str, str]]:
        """The inertial velocity and orbit as report rows ``(quantity, symbol, value, unit,
        format)``."""
        return [("inertial speed", "v_i", self.speed_inertial, "m/s", ".6f"),
                ("inertial gamma", "gamma_i", self.gamma_inertial_deg, "deg", ".6f"),
                ("apoapsis altitude", "z_a", self.apoapsis_alt, "m", ".3f"),
                ("periapsis altitude", "z_p", self.periapsis_alt, "m", ".3f"),
                ("orbital energy", "E", self.energy, "J/kg", ".3f")]

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict: those of :meth:`State.to_dict`, then ``speed_inertial``,
        ``gamma_inertial_deg``, ``apoapsis_alt`` (null on an escape orbit),
        ``periapsis_alt`` and ``energy``."""
        d = State.to_dict(self)
        apo = self.apoapsis_alt
        d.update(speed_inertial=self.speed_inertial, gamma_inertial_deg=self.gamma_inertial_deg,
                 apoapsis_alt=apo if math.isfinite(apo) else None,
                 periapsis_alt=self.periapsis_alt, energy=self.energy)
        return d


def on_earth(state: State | None, environment: Any) -> State | None:
    """``state`` as a :class:`RoundState` over the round earth of ``environment`` (a
    :class:`gravturn.Environment`); ``state`` itself on a flat earth (or None)."""
    if state is None or not environment.round:
        return state
    s = RoundState(*state)
    s.earth = Earth(environment.mu, environment.radius, environment.rotation_rate)
    return s
