"""The residuals of the paper's (16) and (25), as printed and as corrected, for any flight state.

A physical state and acceleration are turned into the variables of method I (chi, eta in tau)
and method II (beta, xi in mu), eqs (11), (15), (23), (24); substituted into (16) or (25), the
corrected forms vanish to rounding on a true trajectory and the printed ones do not.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..model import Case
from .formulas import matrices

__all__ = ["to_method_variables", "residual_16", "residual_25", "Eq16Terms"]


def to_method_variables(case: Case, state: np.ndarray, acc: np.ndarray) -> dict[str, float]:
    """chi, eta and their tau-derivatives, and beta, xi and their mu-derivatives, from a physical
    state (x, z, u, w) and acceleration (du/dt, dw/dt) (eqs 11, 15, 23, 24)."""
    la = case.launch
    ell, vs = case.environment.scale_height, case.v_star
    k = case.t_star  # dt/dtau = m0/c
    x, z, u, w = state
    ax, az = acc
    zeta = (z - la.z0) / ell
    zp, zpp = w / vs, k * k * az / ell
    chi, chip, chipp = (x - la.x0) / ell, u / vs, k * k * ax / ell
    eta = math.exp(zeta)
    xi = math.exp(-zeta)
    return {"chi": chi, "chi1": chip, "chi2": chipp, "eta": eta, "eta1": eta * zp,
            "eta2": eta * (zpp + zp * zp), "beta": chi, "beta1": -chip, "beta2": chipp,
            "xi": xi, "xi1": xi * zp, "xi2": xi * (zp * zp - zpp)}


@dataclass(frozen=True)
class Eq16Terms:
    """The method I quantities (16) is made of, at one instant.

    Attributes
    ----------
    chi1, chi2 : float
        chi' and chi'' (d/dtau of the scaled downrange chi).
    eta, eta1, eta2 : float
        eta = exp(zeta) and its first two tau-derivatives.
    tau : float
        The burned mass fraction ``c (t - t0)/m0``.
    """

    chi1: float
    eta: float
    eta1: float
    chi2: float
    eta2: float
    tau: float

    @property
    def G(self) -> float:
        """G of (20): ``eta'^2 + eta^2 chi'^2``."""
        return self.eta1 ** 2 + self.eta ** 2 * self.chi1 ** 2


def _thrust_drag(case: Case) -> tuple[np.ndarray, np.ndarray]:
    b11, b12, b21, b22, f11, f12, f21, f22 = matrices(case)
    return np.array([[b11, b12], [b21, b22]]), np.array([[f11, f12], [f21, f22]])


def _relative(lhs: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    scale = np.maximum(np.abs(lhs), np.abs(rhs)).max()
    return (lhs - rhs) / scale


def _tau_of(case: Case, t: float) -> float:
    return case.vehicle.mass_flow * (t - case.launch.t0) / case.vehicle.m0


def _res16(case: Case, s: Eq16Terms, printed: bool) -> np.ndarray:
    a = case.a
    bm, fm = _thrust_drag(case)
    c, e, e1, c2, e2, G = s.chi1, s.eta, s.eta1, s.chi2, s.eta2, s.G
    K = 1.0 - s.tau
    if printed:
        lhs = K * e * np.array([c2 * e, e2 * e - e1 ** 2 + a * e * e])
        vec = np.array([c, e1])
        rhs = G ** -0.5 * e ** 3 * (bm @ vec) - G ** 0.5 * (fm @ vec)
    else:
        lhs = K * e * np.array([c2 * e * e, e2 * e - e1 ** 2 + a * e * e])
        vec = np.array([e * c, e1])
        rhs = e ** 3 * G ** -0.5 * (bm @ vec) - G ** 0.5 * (fm @ vec)
    return _relative(lhs, rhs)


def residual_16(case: Case, t: float, state, acc, *, printed: bool = False) -> np.ndarray:
    """Residual of (16), printed or corrected, at time ``t`` for a physical state (x, z, u, w)
    and acceleration (du/dt, dw/dt); relative to the largest term (~1e-16 when satisfied)."""
    v = to_method_variables(case, state, acc)
    terms = Eq16Terms(v["chi1"], v["eta"], v["eta1"], v["chi2"], v["eta2"], _tau_of(case, t))
    return _res16(case, terms, printed)


def residual_25(case: Case, t: float, state, acc, *, printed: bool = False) -> np.ndarray:
    """Residual of (25), printed or corrected, at time ``t`` (mu = 1 - c (t - t0)/m0); as
    :func:`residual_16`."""
    v = to_method_variables(case, state, acc)
    mu = 1.0 - _tau_of(case, t)
    a = case.a
    bp, x, xp, bpp, xpp = v["beta1"], v["xi"], v["xi1"], v["beta2"], v["xi2"]
    H = xp ** 2 + x ** 2 * bp ** 2
    bm, fm = _thrust_drag(case)
    if printed:
        lhs = mu * np.array([-bpp * x, -xpp * x + xp ** 2 + a * x * x])
        vec = np.array([bp, xp])
    else:
        lhs = mu * np.array([x * x * bpp, -xpp * x + xp ** 2 + a * x * x])
        vec = np.array([-x * bp, xp])
    rhs = x * x * H ** -0.5 * (bm @ vec) - x * H ** 0.5 * (fm @ vec)
    return _relative(lhs, rhs)
