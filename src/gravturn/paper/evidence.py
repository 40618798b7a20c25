"""The quantities the errata's evidence is made of, each computed once, on first use.

:class:`ErrataInputs` holds the two cases the errata are checked on (the paper's vehicle from
rest, Table 1, and the ``paper-regular`` start) and, as cached attributes, what several entries
of :mod:`gravturn.paper.errata` share: the printed formulas evaluated, gravturn's recurrences and
trajectories, and the recipe's values with Table 2's choices.
"""

from __future__ import annotations

import math
from functools import cached_property

import numpy as np

from ..dynamics import I_T0, pack
from ..series.job import METHOD_III
from ..series.kernels import rate
from ..model import Case
from ..series import continuation as cont
from ..simulation import simulate
from .formulas import PAPER_GAMMA0, PAPER_U1, cubic_from_rest_82_83, matrices
from .formulas import method1_low_orders, method3_cubic
from .method2 import PrintedMethodII, printed_25_series
from .tables import paper_case, recipe_values, regular_case, true_from_rest

__all__ = ["ErrataInputs", "RESIDUAL_TIME_S"]

#: The time (s) of the ``paper-regular`` flight at which the residuals of (16), (25) are shown.
RESIDUAL_TIME_S = 60.0


def _coefficients(code: int, case: Case, y0: np.ndarray) -> np.ndarray:
    """The first five coefficients (order 4) of a method's series about launch (its kernel)."""
    C = np.zeros((4, 5))
    W = np.zeros((cont.NWORK, 6))
    cont.method_coefficients(code, 0.0, y0, 4, pack(case), C, W)
    return C


class ErrataInputs:
    """The cases of the errata and the numbers their entries share.

    Parameters
    ----------
    case : Case, optional
        The paper's vehicle (Table 1, from rest); the ``paper`` preset unless given.  The checks
        of a regular start use the ``paper-regular`` preset (50 m/s at 80 deg).
    """

    def __init__(self, case: Case | None = None) -> None:
        self.reg = regular_case()
        self.paper = case or paper_case()

    @cached_property
    def m1(self) -> dict[str, float]:
        """(21)-(22), printed and corrected, for the regular start."""
        return method1_low_orders(self.reg)

    @cached_property
    def c3(self) -> dict[str, float]:
        """(7), (9) and (80) for the regular start."""
        return method3_cubic(self.reg)

    @cached_property
    def coef1(self) -> np.ndarray:
        """X_n, Z_n (n <= 4) of gravturn's method I recurrence for the regular start."""
        la, vs = self.reg.launch, self.reg.v_star
        return _coefficients(cont.METHOD_I, self.reg,
                             np.array([0.0, 1.0, la.u0 / vs, la.w0 / vs]))

    @cached_property
    def s3_recurrence(self) -> float:
        """S3 of gravturn's method III recurrence for the regular start."""
        la = self.reg.launch
        C = _coefficients(cont.METHOD_III, self.reg, np.array([la.x0, la.z0, la.u0, la.w0]))
        return float(C[1, 3])

    @cached_property
    def state_and_acc(self) -> tuple[np.ndarray, np.ndarray]:
        """The regular flight's state (x, z, u, w) and acceleration at :data:`RESIDUAL_TIME_S`."""
        t = RESIDUAL_TIME_S
        s = simulate(self.reg, "III", tol=1e-13)(t)
        y = np.array([s.x, s.z, s.u, s.w])
        prm = pack(self.reg)
        return y, rate(METHOD_III, t - float(prm[I_T0]), y, prm)[2:]

    @cached_property
    def series25(self) -> tuple[np.ndarray, np.ndarray, float]:
        """P, Q and the radius in mu of the printed (25)'s formal series, to order 24."""
        return printed_25_series(self.paper, order=24)

    @cached_property
    def m2(self) -> PrintedMethodII:
        """The printed method II from rest with the simplified (75)."""
        return PrintedMethodII.from_case(self.paper, simplified=True, u0=0.0, w0=0.0)

    @cached_property
    def m2_full(self) -> PrintedMethodII:
        """The printed method II from rest with the full (74)."""
        return PrintedMethodII.from_case(self.paper, simplified=False, u0=0.0, w0=0.0)

    @cached_property
    def rest(self) -> dict[str, float]:
        """The true coefficients of the paper's vehicle from rest, along gamma*."""
        return true_from_rest(self.paper)

    @cached_property
    def b11_b12(self) -> tuple[float, float]:
        """b11, b12 of the paper's thrust matrix (13a)."""
        b11, b12, *_ = matrices(self.paper)
        return b11, b12

    @cached_property
    def table2_values(self) -> dict[str, float]:
        """The recipe's values with Table 2's choices ((75), I3 = J3 = u1/v* for u1 = 5350)."""
        return self.recipe_for(PAPER_U1)

    def recipe_for(self, u1: float) -> dict[str, float]:
        """The recipe's values with the paper's choices for the target ``u1`` (m/s)."""
        vs = self.paper.v_star
        return recipe_values(self.paper, simplified=True, i3=u1 / vs, j3=u1 / vs)

    def method2_at_burnout(self) -> tuple[float, float]:
        """xi and dxi/dmu at mu1 of the regular flight, from gravturn's method II series."""
        return method2_at(simulate(self.reg, "II", tol=1e-13), self.reg.mu1)

    def recipe_n2(self, gamma0: float = PAPER_GAMMA0) -> dict[str, float]:
        """A1, A2 of (68) with Table 2's coefficients: X2 by (73b), P1 by (75a), P2 by
        (38)-(39), and X3 = R3 (m0/c)^3/ell with R3 by (83) (method I's coefficients are method
        III's rescaled, X_n = R_n (m0/c)^n/ell, the relation the paper uses for n = 2 in
        (102a)-(102d); (22a) itself is singular at v0 = 0)."""
        case = self.paper
        b11, b12 = self.b11_b12
        X2 = 0.5 * (b11 * math.cos(gamma0) + b12 * math.sin(gamma0))
        X3 = (cubic_from_rest_82_83(case, gamma0)["R3"] * case.t_star ** 3
              / case.environment.scale_height)
        P1, P2 = self.m2.P[1], self.m2.P[2]
        A1 = 2 * X2 - 6 * P2 - 2 * P1
        A2 = 3 * (P2 + X3)
        return {"X2": X2, "X3": X3, "A1": A1, "A2": A2}


def method2_at(traj, mu: float) -> tuple[float, float]:
    """xi and dxi/dmu at ``mu`` from the stored series of a method II trajectory (its last
    segment containing ``mu``): the corrected (25) solved by gravturn, not the paper's (40)."""
    for piece in reversed(traj.pieces):
        if piece.kind != "series" or piece.code != 2:
            continue
        for (s0, h, _), C in zip(piece.SEG[::-1], piece.COEF[::-1]):
            if min(s0, s0 + h) - 1e-12 <= mu <= max(s0, s0 + h) + 1e-12:
                d = mu - s0
                poly = np.polynomial.polynomial
                return (float(poly.polyval(d, C[1])),
                        float(poly.polyval(d, poly.polyder(C[1]))))
    raise ValueError(f"no method II segment contains mu = {mu}")
