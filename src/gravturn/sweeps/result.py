"""The result of a sweep or Monte Carlo run, :class:`SweepResult`: one row per point, the
counts, statistics and plain-text report; its saved forms are in :mod:`.export`."""

from __future__ import annotations

import dataclasses
import functools
import os
from dataclasses import dataclass, field
from typing import Any, Mapping

import numpy as np

from ..errors import InputError
from ..model import Case
from . import export
from ..trajectory.state import ORBIT_QUANTITIES
from .outputs import COLUMN

__all__ = ["SweepResult"]


@dataclass(frozen=True, eq=False)
class SweepResult:
    """Outcome of a sweep: one row per point.

    Attributes
    ----------
    names : tuple of str
        The swept keys (``section.key``).
    inputs : ndarray, shape (n, len(names))
        The values of each point.
    status : ndarray of str
        ``"burnout"`` when the point reached burn-out, else how it ended (a
        :class:`gravturn.Status` code) or ``"invalid_input"``; ``messages`` says why.
    t, x, z, u, w, mass : ndarray
        End state of each point (burn-out, or where it stopped), SI units; NaN for invalid points.
    n_steps : ndarray of int
    error_estimate : ndarray
        Summed error estimate of the series (NaN for the numeric method and invalid points).
    messages : dict
        Row index -> message, for every point that did not reach burn-out, and the warnings of
        any point that had some (``"warning: ..."``, e.g. a start at nearly rest).
    case, method, tol, max_steps
        What was run.
    shape, coords
        Grid shape and the values along each axis (``grid=True``), else None.
    dispersions, seed
        The Monte Carlo specification, else None.
    timing : dict
        Wall time, points per second, chunks, retried chunks, chunks loaded from ``resume_dir``.
    """

    names: tuple[str, ...]
    inputs: np.ndarray
    status: np.ndarray
    t: np.ndarray
    x: np.ndarray
    z: np.ndarray
    u: np.ndarray
    w: np.ndarray
    mass: np.ndarray
    n_steps: np.ndarray
    error_estimate: np.ndarray
    messages: dict[int, str]
    case: Case
    method: str
    tol: float
    max_steps: int
    shape: tuple[int, ...] | None = None
    coords: dict[str, np.ndarray] | None = None
    dispersions: dict[str, dict[str, Any]] | None = None
    seed: int | None = None
    timing: dict[str, Any] = field(default_factory=dict)
    invalid: str | None = None

    def __len__(self) -> int:
        return int(self.inputs.shape[0])

    @property
    def policy(self) -> str:
        """The invalid-point policy of the run: the one it recorded, else the only one under
        which its points can be (``"mark"`` for a Monte Carlo run or one holding invalid
        points, ``"raise"`` otherwise)."""
        if self.invalid is not None:
            return self.invalid
        return "mark" if self.dispersions is not None or \
            "invalid_input" in set(self.status) else "raise"

    def __repr__(self) -> str:
        """At most 6 lines of 100 characters: points, keys, counts, burn-out z and speed."""
        from ..display import sweep_repr
        return sweep_repr(self)

    def _repr_html_(self) -> str:
        """A compact table for Jupyter (:func:`gravturn.display.sweep_html`)."""
        from ..display import sweep_html
        return sweep_html(self)

    @property
    def ok(self) -> np.ndarray:
        """Mask of the points that reached burn-out."""
        return self.status == "burnout"

    @property
    def all_invalid(self) -> bool:
        """True when every point was rejected by the case validation (status
        ``"invalid_input"``): a sweep or Monte Carlo run that computed nothing, e.g. because
        its values are outside what the case accepts (the CLI exits non-zero on it)."""
        return bool(len(self)) and bool(np.all(self.status == "invalid_input"))

    @property
    def speed(self) -> np.ndarray:
        """End speed, m/s."""
        return np.hypot(self.u, self.w)

    @property
    def gamma_deg(self) -> np.ndarray:
        """End flight path angle, degrees."""
        return np.degrees(np.arctan2(self.w, self.u))

    @functools.cached_property
    def orbit(self) -> dict[str, np.ndarray]:
        """On a round earth, the orbit through each end state (:data:`gravturn.trajectory.
        ORBIT_QUANTITIES`: ``speed_inertial``, ``gamma_inertial_deg``, ``apoapsis_alt``
        (inf on an escape orbit), ``periapsis_alt``, ``energy``); empty on a flat earth.
        Each point over its own earth: a swept or dispersed ``environment.mu``, ``radius`` or
        ``rotation_rate`` is that point's value.  Computed once."""
        env = self.case.environment
        if not env.round:
            return {}
        from ..trajectory import Earth, orbit_arrays
        earth = {"mu": env.mu, "radius": env.radius, "rotation_rate": env.rotation_rate}
        for key in earth:
            if f"environment.{key}" in self.names:
                earth[key] = self.column(f"environment.{key}").reshape(np.shape(self.z))
        return orbit_arrays(Earth(**earth), self.z, self.u, self.w)

    def column(self, name: str) -> np.ndarray:
        """An input (``launch.gamma_deg``) or output (``x``, ``speed``, ...; on a round earth
        the orbit's, :attr:`orbit`) column by name."""
        if name in self.names:
            return self.inputs[:, self.names.index(name)]
        if name in ("speed", "gamma_deg"):
            return getattr(self, name)
        if name in COLUMN:
            return getattr(self, name)
        orbit = self.orbit
        if name in orbit:
            return orbit[name]
        raise InputError("column", name, "one of " + ", ".join(self.names) + ", " +
                         ", ".join(list(COLUMN) + ["speed", "gamma_deg"] + list(orbit)))

    def counts(self) -> dict[str, int]:
        """Number of points by status."""
        names, counts = np.unique(self.status, return_counts=True)
        return {str(k): int(v) for k, v in zip(names, counts)}

    def summary(self) -> dict[str, Any]:
        """Statistics of the end state over the points that reached burn-out: mean, standard
        deviation, min, 5 / 50 / 95 % percentiles, max of x, z, u, w, speed, gamma_deg, and on a
        round earth of the orbit's quantities (:attr:`orbit`; an escape orbit's infinite
        apoapsis left out of its statistics)."""
        ok = self.ok
        out: dict[str, Any] = {"points": len(self), "counts": self.counts()}
        stats = {}
        orbit = self.orbit
        for name, unit in (("x", "m"), ("z", "m"), ("u", "m/s"), ("w", "m/s"), ("speed", "m/s"),
                           ("gamma_deg", "deg")) + tuple(
                               (k, ORBIT_QUANTITIES[k]) for k in orbit):
            a = self.column(name)[ok]
            a = a[np.isfinite(a)]  # (an escape orbit's apoapsis is inf)
            if a.size == 0:
                continue
            p5, p50, p95 = np.percentile(a, [5, 50, 95])
            stats[name] = {"unit": unit, "mean": float(a.mean()),
                           "std": float(a.std(ddof=1)) if a.size > 1 else 0.0,
                           "min": float(a.min()), "p5": float(p5), "p50": float(p50),
                           "p95": float(p95), "max": float(a.max())}
        out["stats"] = stats
        return out

    # ---- exports (gravturn.sweeps.export) ----------------------------------------------

    def to_dict(self) -> dict[str, Any]:
        """Plain data (JSON-ready; NaN as null) that :meth:`from_dict` reads back."""
        return export.to_dict(self)

    def to_json(self, path: str | os.PathLike | None = None) -> str:
        """JSON text of :meth:`to_dict` (written to ``path`` if given)."""
        return export.to_json(self, path)

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> "SweepResult":
        """Read back :meth:`to_dict` (e.g. a saved JSON file).

        Every field is checked: a document that is not one :meth:`to_dict` writes (ragged
        arrays, an unknown status, a wrong type) raises :class:`InputError` naming the field.
        """
        return export.from_dict(cls, d)

    @classmethod
    def from_json(cls, text_or_path: str | os.PathLike) -> "SweepResult":
        """Read a JSON text or file written by :meth:`to_json` (an unreadable file or text
        that is not JSON raises :class:`InputError`)."""
        return export.from_json(cls, text_or_path)

    def to_csv(self, path: str | os.PathLike | None = None) -> str:
        """CSV text, one line per point: the swept values then the outputs; units in the
        header; empty fields for values that do not exist (invalid points)."""
        return export.to_csv(self, path)

    def to_xarray(self):
        """An ``xarray.Dataset`` (needs the ``netcdf`` extra): on a grid, one dimension per key
        with its values as coordinates; else a ``point`` dimension.  The status is stored as
        integer flags with CF ``flag_values`` / ``flag_meanings``.  The attributes ``seed`` and
        ``max_steps`` are integers when they fit in 32 bits (netCDF3 has no wider ones), else
        their decimal text; ``seed`` is -1 when there is none."""
        return export.to_xarray(self)

    def to_netcdf(self, path: str | os.PathLike) -> None:
        """Write :meth:`to_xarray` as netCDF (netCDF4 if installed, else netCDF3 via scipy)."""
        export.to_netcdf(self, path)

    # ---- running again and reporting ----------------------------------------------------

    def rerun(self, **kwargs: Any) -> "SweepResult":
        """Run the same points again, e.g. after loading a saved result: a grid as the same
        grid, other points zipped, with the run's invalid-point policy (``invalid``, else
        "mark" where the result holds invalid points or is a Monte Carlo run); ``kwargs``
        override the settings."""
        from . import sweep as run_sweep
        kw = dict(tol=self.tol, method=self.method, max_steps=self.max_steps,
                  invalid=self.policy)
        kw.update(kwargs)
        if self.shape is not None and self.coords is not None:
            params = {k: self.coords[k] for k in self.names}
            res = run_sweep(self.case, params, grid=True, **kw)
        else:
            params = {k: self.inputs[:, j] for j, k in enumerate(self.names)}
            res = run_sweep(self.case, params, grid=False, **kw)
        return dataclasses.replace(res, dispersions=self.dispersions, seed=self.seed)

    def report(self) -> str:
        """Plain-text summary: counts by status, then the statistics of the end state."""
        s = self.summary()
        head = (f"sweep of {len(self)} points over {', '.join(self.names)} ({self.method}, "
                f"tol {self.tol:g})")
        t = self.timing
        if t.get("seconds"):
            head += f": {t['seconds']:.3g} s, {t['points_per_second']:.4g} points/s"
        lines = [head, "status: " + ", ".join(f"{k} {v}" for k, v in s["counts"].items())]
        if s["stats"]:
            labels = {k: f"{k} [{st['unit']}]" for k, st in s["stats"].items()}
            w = max(len("burn-out"), *(len(v) for v in labels.values()))
            cols = ("mean", "std", "min", "p5", "p50", "p95", "max")
            lines.append(f"{'burn-out':<{w}}" + "".join(f"{q:>16}" for q in cols))
            for k, st in s["stats"].items():
                lines.append(f"{labels[k]:<{w}}" + "".join(f"{st[q]:>16.9g}" for q in cols))
        for i, msg in list(sorted(self.messages.items()))[:5]:
            lines.append(f"point {i}: {msg}")
        if len(self.messages) > 5:
            lines.append(f"... and {len(self.messages) - 5} more points that did not reach "
                         "burn-out")
        return "\n".join(lines)


