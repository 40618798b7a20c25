"""The atmospheres: the paper's exponential one (eq 4b) and the U.S. Standard Atmosphere 1976,
both written as *layers* of one form that the series kernels expand.

In a layer with base altitude ``zb`` (geometric) and ``Hb`` (geopotential, ``H = R0 z/(R0 +
z)``), density and pressure are::

    rho = rho_b exp(-k1 (H - Hb) - k2 (z - zb)) (1 + a (H - Hb))^e_rho
    p   = p_b   exp(-k1 (H - Hb) - k2 (z - zb)) (1 + a (H - Hb))^e_p

- a layer of the standard with temperature gradient ``L``: ``T = Tb (1 + a (H - Hb))``,
  ``a = L/Tb``, ``e_p = -g0 M0/(R* L)``, ``e_rho = e_p - 1`` (``rho = p M0/(R* T)``), ``k1 =
  k2 = 0``;
- an isothermal layer of the standard: ``k1 = g0 M0/(R* Tb)``, ``a = 0``;
- above 86 km geometric (issue 17's continuation of the standard): ``k2 = 1/Hs``, ``Hs =
  R* T86/(M0 g86)``, ``g86 = g0 (R0/(R0 + 86 km))^2``;
- (the exponential atmosphere, eq (4b), is not a layer of this form: the kernels read its
  ``rho0``, ``scale_height`` and ``p0`` directly, :func:`gravturn.dynamics.air_ratios`).

The standard's layers meet at fixed altitudes, where the density's derivative jumps: a flight
that crosses one ends its series arc there and goes on in the next layer (like a change of a
stage's schedule; :mod:`gravturn.flight.runner`).  The standard is defined from 0 to 86 km;
below 0 the first layer's power law is continued.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..layout import US76_R0

__all__ = ["ATMOSPHERES", "Layer", "US76_LAYERS", "US76_TOP", "us76", "layer_index",
           "layer_indices", "R0", "G0", "M0", "RSTAR", "P_SEA", "T_SEA", "H_SCALE_TOP"]

#: The atmosphere models of ``[environment] atmosphere``.
ATMOSPHERES = ("exponential", "us76")

#: The constants of the 1976 standard: the earth radius of its geopotential altitude (m), the
#: sea-level gravity (m/s^2), the mean molar mass of air (kg/mol), the gas constant (J/(mol
#: K)), sea-level pressure (Pa) and temperature (K).
R0, G0, M0, RSTAR = US76_R0, 9.80665, 0.0289644, 8.31432
P_SEA, T_SEA = 101325.0, 288.15
#: ``g0 M0 / R*``, K/m: the hydrostatic constant of every layer.
_GMR = G0 * M0 / RSTAR
#: The standard's layers: base geopotential altitude (m) and temperature gradient (K/m).
_BASES = ((0.0, -0.0065), (11000.0, 0.0), (20000.0, 0.001), (32000.0, 0.0028),
          (47000.0, 0.0), (51000.0, -0.0028), (71000.0, -0.002))
#: The top of the standard's layers, geometric altitude (m): above it the exponential
#: continuation.
US76_TOP = 86000.0


@dataclass(frozen=True)
class Layer:
    """One layer of the module docstring's form, for geometric altitudes ``z_lo <= z <
    z_hi`` (m); ``temperature`` is its temperature at the base (K)."""

    z_lo: float
    z_hi: float
    h_base: float
    z_base: float
    k1: float
    k2: float
    a: float
    e_rho: float
    e_p: float
    rho_base: float
    p_base: float
    temperature: float

    def ratios(self, z: float) -> tuple[float, float]:
        """``(rho/rho_b, p/p_b)`` at geometric altitude ``z`` (the form the kernels expand)."""
        dh = R0 * z / (R0 + z) - self.h_base
        base = -self.k1 * dh - self.k2 * (z - self.z_base)
        lg = math.log(1.0 + self.a * dh)
        return math.exp(base + self.e_rho * lg), math.exp(base + self.e_p * lg)

    def state(self, z: float) -> tuple[float, float, float]:
        """``(density kg/m^3, pressure Pa, temperature K)`` at ``z``."""
        dr, pr = self.ratios(z)
        return self.rho_base * dr, self.p_base * pr, self.temperature * (
            1.0 + self.a * (R0 * z / (R0 + z) - self.h_base))


def _geometric(h: float) -> float:
    return R0 * h / (R0 - h)


def _us76_layers() -> tuple[Layer, ...]:
    layers = []
    t, p = T_SEA, P_SEA
    for i, (hb, lapse) in enumerate(_BASES):
        h_top = _BASES[i + 1][0] if i + 1 < len(_BASES) else R0 * US76_TOP / (R0 + US76_TOP)
        rho = p * M0 / (RSTAR * t)
        z_lo = -math.inf if i == 0 else _geometric(hb)
        z_hi = _geometric(h_top) if i + 1 < len(_BASES) else US76_TOP
        if lapse == 0.0:
            lay = Layer(z_lo, z_hi, hb, _geometric(hb), _GMR / t, 0.0, 0.0, 0.0, 0.0, rho, p, t)
        else:
            e_p = -_GMR / lapse
            lay = Layer(z_lo, z_hi, hb, _geometric(hb), 0.0, 0.0, lapse / t, e_p - 1.0, e_p,
                        rho, p, t)
        layers.append(lay)
        _, p = lay.state(z_hi)[:2]
        t = t + lapse * (h_top - hb)
    g86 = G0 * (R0 / (R0 + US76_TOP)) ** 2
    hs = RSTAR * t / (M0 * g86)
    rho = p * M0 / (RSTAR * t)
    layers.append(Layer(US76_TOP, math.inf, 0.0, US76_TOP, 0.0, 1.0 / hs, 0.0, 0.0, 0.0, rho,
                        p, t))
    return tuple(layers)


#: The eight layers of the standard atmosphere of issue 17: its seven from 0 to 86 km, then
#: the exponential continuation above 86 km.
US76_LAYERS = _us76_layers()
#: The scale height of the continuation above 86 km, m (about 5621 m).
H_SCALE_TOP = 1.0 / US76_LAYERS[-1].k2


def layer_index(z: float, rising: bool = True, layers: tuple[Layer, ...] = US76_LAYERS) -> int:
    """The layer of geometric altitude ``z``; exactly on a boundary, the one above it when
    ``rising`` (the flight moves up), else the one below."""
    for i, lay in enumerate(layers):
        if z < lay.z_hi or (z == lay.z_hi and not rising):
            return i
    return len(layers) - 1


def layer_indices(z, rising, layers: tuple[Layer, ...] = US76_LAYERS) -> np.ndarray:
    """:func:`layer_index` of every altitude of the array ``z`` (``rising``: one flag, or
    one a point), found at once: the same layers (a NaN's the last, as there)."""
    tops = np.array([lay.z_hi for lay in layers[:-1]])
    z = np.asarray(z, dtype=float)
    return np.where(np.broadcast_to(rising, z.shape), np.searchsorted(tops, z, side="right"),
                    np.searchsorted(tops, z, side="left"))


def us76(z: float) -> tuple[float, float, float]:
    """The U.S. Standard Atmosphere 1976 at geometric altitude ``z`` (m): ``(density kg/m^3,
    pressure Pa, temperature K)`` (above 86 km: the exponential continuation, at the 86 km
    temperature)."""
    return US76_LAYERS[layer_index(z)].state(z)
