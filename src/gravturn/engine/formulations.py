"""The equations of each formulation, written once as expressions (:mod:`.expr`).

Method III (the paper's eq (1) in time, section 2.1), for the state ``(x, z, u, w)`` and the
time ``s`` counted from the arc start::

    m = m0 - c s,   v = sqrt(u^2 + w^2),   rho/rho0 = exp(-(z - z0)/ell)            (2b), (4b)
    du/ds = [T (cae u - sae w)/v - kA rho/rho0 v (A u + B w)] / m
    dw/ds = [T (sae u + cae w)/v - kA rho/rho0 v (A w - B u)] / m - g               (1)

with ``kA = rho0 S / 2`` and ``A``, ``B`` the effective drag and lift coefficients (3b).  The
parameter names are the runtime inputs of every kernel generated from it.
"""

from __future__ import annotations

from .expr import exp, params, sqrt, state, time
from .taylor import System

__all__ = ["method_iii", "METHOD_III_PARAMS"]

#: Runtime parameters of method III, in the order of the kernels' parameter vector.
METHOD_III_PARAMS = ("T", "c", "m0", "kA", "A", "B", "cae", "sae", "g", "ell", "z0")


def method_iii() -> System:
    """Eq (1) in time (method III)."""
    x, z, u, w = state("x z u w")
    s = time()
    T, c, m0, kA, A, B, cae, sae, g, ell, z0 = params(" ".join(METHOD_III_PARAMS))
    m = m0 - c * s
    v = sqrt(u * u + w * w)
    drag = kA * exp(-(z - z0) / ell) * v
    du = (T * (cae * u - sae * w) / v - drag * (A * u + B * w)) / m
    dw = (T * (sae * u + cae * w) / v - drag * (A * w - B * u)) / m - g
    return System(("x", "z", "u", "w"), (u, w, du, dw), METHOD_III_PARAMS)
