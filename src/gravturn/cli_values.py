"""The text forms of sweep values and dispersions, as the command line takes them
(``--param KEY=LO:HI:N``, ``--disperse KEY=normal:SIGMA``) and saved settings record them:
text to numbers, for the CLI, :func:`gravturn.rerun` and the dispersion specs of
:func:`gravturn.monte_carlo`."""

from __future__ import annotations

import math

import numpy as np

from .errors import InputError
from .sweeps.points import check_memory

__all__ = ["parse_values", "dispersion_from_text", "dispersion_text"]

_DISPERSION_TEXT = "normal:SIGMA, normal:MEAN:SIGMA or uniform:LOW:HIGH"


def parse_values(spec: str, field_: str = "--param") -> np.ndarray:
    """Values of a CLI ``--param KEY=SPEC``: ``LO:HI:N`` (N evenly spaced values, ends
    included), ``a,b,c`` (a list) or one number."""
    text = spec.strip()
    try:
        if ":" in text:
            parts = text.split(":")
            if len(parts) != 3:
                raise ValueError
            lo, hi, k = float(parts[0]), float(parts[1]), int(parts[2])
            if k < 1 or not (math.isfinite(lo) and math.isfinite(hi)):
                raise ValueError
            check_memory(field_, k)
            return np.linspace(lo, hi, k)
        vals = np.array([float(p) for p in text.split(",")], dtype=float)
        if not np.isfinite(vals).all():
            raise ValueError
        return vals
    except InputError:
        raise
    except ValueError:
        raise InputError(field_, spec, "LO:HI:N (N >= 1 evenly spaced values), a,b,c or one "
                         "finite number") from None


def dispersion_from_text(spec: str, field_: str) -> tuple:
    """A dispersion as the CLI writes it, ``normal:0.5`` / ``normal:85:0.5`` /
    ``uniform:84:86``, as the tuple ``("normal", 0.5)`` ... that
    :func:`gravturn.sweeps.montecarlo.parse_dispersion` checks."""
    parts = spec.split(":")
    try:
        return (parts[0].strip(),) + tuple(float(p) for p in parts[1:])
    except ValueError:
        raise InputError(field_, spec, _DISPERSION_TEXT) from None


def dispersion_text(spec: dict) -> str:
    """A normalised dispersion (:func:`gravturn.sweeps.montecarlo.parse_dispersion`) as the
    text ``--disperse`` takes (the inverse of :func:`dispersion_from_text`),
    ``normal:MEAN:SIGMA`` or ``uniform:LOW:HIGH``, which parses back to it."""
    keys = ("mean", "sigma") if spec["dist"] == "normal" else ("low", "high")
    return ":".join([spec["dist"]] + [repr(float(spec[q])) for q in keys])
