"""Equations of motion (1) as pure kernels, and the packing of a case into kernel parameters.

The right-hand side in first-order form, for the state ``y = (x, z, u, w)``::

    m(t) = m0 - c (t - t0)                                             (2b)
    m du/dt = T [cos(ae) u - sin(ae) w]/v - k rho/rho0 v (A u + B w)
    m dw/dt = T [sin(ae) u + cos(ae) w]/v - k rho/rho0 v (-B u + A w) - m g      (1)

with ``ae = alpha + eps``, ``k = rho0 S / 2``, ``rho/rho0 = exp(-(z - z0)/ell)`` (4b), and
``A``, ``B`` the effective drag and lift coefficients of eq (3b) (see :mod:`gravturn.model`).
"""

from __future__ import annotations

import math

import numpy as np

from ._jit import kernel
from .model import Case

__all__ = ["pack", "rhs", "P"]

# Indices into the packed parameter vector shared by every kernel (module constants, so that the
# compiled kernels see them as literals).
I_T, I_C, I_M0, I_T0, I_KA, I_A, I_B, I_CAE, I_SAE, I_G, I_ELL, I_Z0, I_X0, I_VSTAR, I_AW = range(15)
I_B11, I_B12, I_B21, I_B22, I_F11, I_F12, I_F21, I_F22 = range(15, 23)
N_PARAMS = 23


class P:
    """Named indices into the packed parameter vector (for Python callers)."""

    T, C, M0, T0, KA, A, B, CAE, SAE, G, ELL, Z0, X0, VSTAR, AW = range(15)
    B11, B12, B21, B22, F11, F12, F21, F22 = range(15, 23)
    SIZE = N_PARAMS


def pack(case: Case) -> np.ndarray:
    """The physical and dimensionless parameters of ``case`` as a float64 vector (do not modify).

    The layout is given by :class:`P`; kernels index it with those constants.  Computed once per
    case and kept on it.
    """
    p = case._packed
    if p is None:
        p = _pack(case)
        object.__setattr__(case, "_packed", p)
    return p


def _pack(case: Case) -> np.ndarray:
    env, veh, lau = case.environment, case.vehicle, case.launch
    A, B = veh.aero_AB
    cae, sae = veh.thrust_cos_sin
    (b11, b12), (b21, b22) = case.b_ij
    (f11, f12), (f21, f22) = case.f_ij
    p = np.empty(P.SIZE)
    p[P.T] = veh.thrust
    p[P.C] = veh.mass_flow
    p[P.M0] = veh.m0
    p[P.T0] = lau.t0
    p[P.KA] = 0.5 * env.rho0 * veh.area
    p[P.A] = A
    p[P.B] = B
    p[P.CAE] = cae
    p[P.SAE] = sae
    p[P.G] = env.g
    p[P.ELL] = env.scale_height
    p[P.Z0] = lau.z0
    p[P.X0] = lau.x0
    p[P.VSTAR] = case.v_star
    p[P.AW] = case.a
    p[P.B11], p[P.B12], p[P.B21], p[P.B22] = b11, b12, b21, b22
    p[P.F11], p[P.F12], p[P.F21], p[P.F22] = f11, f12, f21, f22
    return p


@kernel
def rhs(t, y, prm, out):
    """Time derivative of ``y = (x, z, u, w)`` by eq (1), written into ``out``."""
    u = y[2]
    w = y[3]
    v = math.sqrt(u * u + w * w)
    m = prm[I_M0] - prm[I_C] * (t - prm[I_T0])
    k = prm[I_KA] * math.exp(-(y[1] - prm[I_Z0]) / prm[I_ELL]) * v
    A = prm[I_A]
    B = prm[I_B]
    T = prm[I_T]
    ca = prm[I_CAE]
    sa = prm[I_SAE]
    out[0] = u
    out[1] = w
    out[2] = (T * (ca * u - sa * w) / v - k * (A * u + B * w)) / m
    out[3] = (T * (sa * u + ca * w) / v - k * (-B * u + A * w)) / m - prm[I_G]
