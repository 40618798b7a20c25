"""The paper's recipe for the two-point problem, faithfully: a matching polynomial of degree N.

For a target horizontal velocity u1 the matching condition is truncated to a polynomial in the
matching time tau2 (eqs 63-65 and 67-70 for I + II, 85c-89 for III + II, 96c-100 for I + III);
its roots are classified as in (48) (complex, negative, beyond burn-out, feasible) and the
extreme burn-out values are those for which a root sits at tau2 = 0 or tau2 = tau1 (66), (89),
(100) -- for N > 1, the extremes of u1(tau2) over [0, tau1], since the condition is linear in u1.

Choices (``choices=``):

``"paper"``
    As the paper computes Tables 2 and 3: a launch from rest at gamma0 = pi/4 (73a), X2 by
    (72)-(73b), R2, R3 by (82)-(83), P0, P1 by (33) and the simplified (75a), I3 = J3 = u1/v*
    (55c, 101b; circular).  N = 1 only (the paper gives no higher coefficients for this launch).
``"series"``
    The coefficients computed: X_n, R_n from gravturn's recurrences about the case's actual launch
    (regular, or the analytic start from rest at gamma*), P_n from the formal series of the
    printed (25) about mu = 0, I3 from (55c) and J3 from (93c), each truncated at N.

The polynomial of a pairing and of its reverse is the same (the matching condition is symmetric);
the recipe is given for the target u1 only, as in the paper.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import InputError
from ..model import Case
from .problem import Target

__all__ = ["recipe", "Recipe"]

_PAIR_FAMILY = {"I+II": "I+II", "II+I": "I+II", "III+II": "III+II", "II+III": "III+II",
                "I+III": "I+III", "III+I": "I+III"}
_EQS = {"I+II": "(63)-(66), (67)-(71)", "III+II": "(85c), (87)-(89)", "I+III": "(96c), (98)-(100)"}


@dataclass
class Recipe:
    """The paper's low-order answer for one pairing."""

    pairing: str
    order: int
    choices: str
    target: Target
    coefficients: list[float]      # of the polynomial in tau2, lowest power first
    roots: list[dict[str, Any]]    # {"tau2", "t2", "class"}
    extremes: dict[str, float]     # e.g. {"u11": ..., "u12": ...}
    inputs: dict[str, Any]
    equations: str

    @property
    def feasible_roots(self) -> list[dict[str, Any]]:
        return [r for r in self.roots if r["class"] in ("feasible", "indeterminate")]

    @property
    def verdict(self) -> str:
        lo, hi = min(self.extremes.values()), max(self.extremes.values())
        n = len(self.feasible_roots)
        return (f"recipe {self.pairing}, N = {self.order}, {self.choices} choices: "
                f"{n} feasible root{'s' if n != 1 else ''}; {self.target.quantity} between "
                f"{lo:.6g} and {hi:.6g} {self.target.unit}")

    def to_dict(self) -> dict[str, Any]:
        return {"pairing": self.pairing, "order": self.order, "choices": self.choices,
                "equations": self.equations, "coefficients": self.coefficients,
                "roots": self.roots, "extremes": self.extremes, "inputs": self.inputs,
                "verdict": self.verdict}


def _classify(roots: np.ndarray, tau1: float, t_star: float, t0: float) -> list[dict[str, Any]]:
    out = []
    for r in roots:
        if abs(r.imag) > 1e-12 * max(1.0, abs(r.real)):
            out.append({"tau2": [float(r.real), float(r.imag)], "t2": None, "class": "complex"})
            continue
        x = float(r.real)
        cls = "negative" if x < 0.0 else "beyond burn-out" if x > tau1 else "feasible"
        out.append({"tau2": x, "t2": t0 + x * t_star, "class": cls})
    return out


def _poly_in_tau(terms: list[tuple[float, int, bool]], n: int) -> np.ndarray:
    """Sum of c (1 - tau)^k (flag True) or c tau^k (False) as coefficients in tau, degree n."""
    out = np.zeros(n + 1)
    for c, k, shifted in terms:
        if shifted:
            for j in range(k + 1):
                out[j] += c * math.comb(k, j) * (-1.0) ** j
        else:
            out[k] += c
    return out


def recipe(case: Case, target: Target, *, pair: str = "I+II", order: int = 1,
           choices: str = "paper") -> Recipe:
    """The paper's matching polynomial of degree ``order`` for the target u1 (see module doc)."""
    from .. import paper as pp
    if pair not in _PAIR_FAMILY:
        raise InputError("pair", pair, "one of " + ", ".join(_PAIR_FAMILY))
    if choices not in ("paper", "series"):
        raise InputError("recipe choices", choices, "'paper' or 'series'")
    if target.quantity != "u1":
        raise InputError("recipe target", target.quantity, "u1",
                         "the paper gives the recipe for a horizontal burn-out velocity")
    if not isinstance(order, int) or not 1 <= order <= 12:
        raise InputError("recipe order", order, "an integer 1 <= N <= 12")
    if choices == "paper" and order != 1:
        raise InputError("recipe order", order, "1 with the paper's choices",
                         "the paper gives only the N = 1 coefficients for its launch from rest")
    fam = _PAIR_FAMILY[pair]
    vs, tau1, t_star, t0 = case.v_star, case.tau1, case.t_star, case.launch.t0
    u1 = target.value
    N = order
    inputs: dict[str, Any] = {}
    if choices == "paper":
        vals = pp.recipe_values(case, simplified=True, i3=u1 / vs, j3=u1 / vs)
        X = [0.0, 0.0, vals["X2"]]                      # X_1 = u0/v* = 0 from rest
        R = [0.0, 0.0, vals["R2"], vals["R3"]]
        P = [vals["P0"], vals["P1"]]
        I3 = J3 = u1 / vs
        inputs.update(gamma0_deg=45.0, X2=vals["X2"], P0=P[0], P1=P[1], R2=R[2], I3=I3, J3=J3)
    else:
        X, R = _series_XR(case, N + 1)
        Pc, _, rad = pp.printed_25_series(case, order=max(N, 2))
        P = list(Pc[:N + 1])
        mu1 = case.mu1
        I3 = -sum(P[n] * (n + 1) * mu1 ** n for n in range(N + 1))            # (55c)
        J3 = sum(X[n] * n * tau1 ** (n - 1) for n in range(1, N + 2))          # (93c)
        inputs.update(X=X[:N + 2], R=R[:N + 2], P=P, I3=I3, J3=J3, radius_mu_printed_25=rad)
    # the velocity matching condition L(tau) = 0, written as u1/v* = A(tau) (linear in u1)
    if fam == "I+II":
        # (63): u1/v* = I3 + sum_{n=0}^{N} (n+1) P_n (1-tau)^n + sum_{n=1}^{N} (n+1) X_{n+1} tau^n
        #       (+ X_1 for a start with u0 != 0)
        terms = [((n + 1) * P[n], n, True) for n in range(N + 1)]
        terms += [((n + 1) * X[n + 1], n, False) for n in range(0, N + 1)]
        A = _poly_in_tau(terms, N)
        A[0] += I3
        extremes_names = ("u11", "u12")
        scale = vs
    elif fam == "III+II":
        # (85c)/(87): u1/v* = I3 + sum (n+1) P_n (1-tau)^n + (1/v*) sum (n+1) R_{n+1} (m0 tau/c)^n
        terms = [((n + 1) * P[n], n, True) for n in range(N + 1)]
        terms += [((n + 1) * R[n + 1] * t_star ** n / vs, n, False) for n in range(N + 1)]
        A = _poly_in_tau(terms, N)
        A[0] += I3
        extremes_names = ("u13", "u14")
        scale = vs
    else:
        # (96c)/(98): u1 = v* J3 + sum (n+1) R_{n+1} (m0 tau/c)^n - v* sum (n+1) X_{n+1} tau^n
        terms = [((n + 1) * R[n + 1] * t_star ** n, n, False) for n in range(N + 1)]
        terms += [(-(n + 1) * X[n + 1] * vs, n, False) for n in range(N + 1)]
        A = _poly_in_tau(terms, N)
        A[0] += vs * J3
        extremes_names = ("u15", "u16")
        scale = 1.0
    # in the paper's choices I3 = J3 = u1/v*: the condition is then u1-independent in part;
    # the polynomial whose roots are tau2 is L(tau) = A(tau) - u1/scale
    coeffs, special, roots = _tau2_roots(A, u1 / scale)
    # extremes: u1 = scale * A(tau2) at tau2 = 0 and tau1 (N = 1, as (66), (89), (100)); for
    # N > 1 also its interior extremes over [0, tau1]
    vals = {extremes_names[0]: float(scale * np.polynomial.polynomial.polyval(0.0, A)),
            extremes_names[1]: float(scale * np.polynomial.polynomial.polyval(tau1, A))}
    if N > 1:
        dA = np.polynomial.polynomial.polyder(A)
        crit = [r.real for r in np.roots(dA[::-1]) if abs(r.imag) < 1e-12 and 0 < r.real < tau1] \
            if dA.size > 1 else []
        for j, c in enumerate(crit):
            vals[f"interior_{j + 1}"] = float(scale * np.polynomial.polynomial.polyval(c, A))
    return Recipe(pair, N, choices, target, [float(c) for c in coeffs],
                  special + _classify(roots, tau1, t_star, t0), vals, inputs, _EQS[fam])


def _tau2_roots(A: np.ndarray, level: float) -> tuple[np.ndarray, list, np.ndarray]:
    """The coefficients of ``L(tau) = A(tau) - level`` (those at rounding level zeroed, the
    top zeros dropped), the special root of a constant L (indeterminate or none) and the roots."""
    L = A.copy()
    L[0] -= level
    # coefficients at rounding level are zero (in I + III every tau term cancels by (102a) at
    # every order: X_n v* = R_n (m0/c)^(n-1) ... the matching time is indeterminate, tau2 = 0/0)
    size = max(float(np.max(np.abs(A))), abs(level), 1e-300)
    coeffs = np.where(np.abs(L) <= 1e-12 * size, 0.0, L)
    while coeffs.size > 1 and coeffs[-1] == 0.0:
        coeffs = coeffs[:-1]
    if coeffs.size == 1:
        return coeffs, [{"tau2": None, "t2": None,
                         "class": "indeterminate" if coeffs[0] == 0.0 else "none"}], np.array([])
    return coeffs, [], np.roots(coeffs[::-1])


def _series_XR(case: Case, n: int) -> tuple[list[float], list[float]]:
    """X_0..X_n (method I, in tau) and R_0..R_n (method III, in t) about the actual launch."""
    from ..dynamics import pack
    from ..flight import rest_prm
    from ..series import continuation as cont
    la = case.launch
    if la.mode in ("rail", "kick"):
        raise InputError("recipe launch", la.mode, "a regular start or a start from rest at gamma*",
                         "the series about launch does not describe a constrained lift-off")
    prm = pack(case).copy()
    C3 = np.zeros((4, n + 1))
    W = np.zeros((cont.NWORK, n + 2))
    if la.speed == 0.0:
        prm = rest_prm(case)
        cont.method_coefficients(cont.REST, 0.0, np.array([la.x0, la.z0, 0.0, 0.0]), n, prm, C3, W)
    else:
        cont.method_coefficients(cont.METHOD_III, 0.0, np.array([la.x0, la.z0, la.u0, la.w0]), n,
                           prm, C3, W)
    R = [float(C3[0, k]) for k in range(n + 1)]
    ell, ts = case.environment.scale_height, case.t_star
    X = [R[k] * ts ** k / ell for k in range(n + 1)]  # X_n = R_n (m0/c)^n / ell (tested identity)
    X[0] = 0.0
    return X, R
