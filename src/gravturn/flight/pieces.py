"""The dense output of one arc: a series piece (segments of a series method) or a numeric one
(a DOP853 interpolant)."""

from __future__ import annotations

import numpy as np

from ..dynamics import I_C, I_M0, mass_of
from ..series import continuation as cont
from ..series import variables as var

__all__ = ["Piece", "SeriesPiece", "NumericPiece"]


class Piece:
    """Dense output of one arc over ``[t_a, t_b]`` (either order of the two), with the arc's
    packed parameters ``prm`` and its start state ``y_a``; ``rail`` for an arc constrained to
    the launch rail or the vertical rise.  :class:`SeriesPiece` and :class:`NumericPiece` are
    the two kinds (``kind``: "series" or "numeric")."""

    __slots__ = ("t_a", "t_b", "prm", "y_a", "rail")
    kind = ""

    def __init__(self, t_a: float, t_b: float, prm: np.ndarray, y_a: np.ndarray,
                 rail: bool = False):
        self.t_a = t_a
        self.t_b = t_b
        self.prm = prm
        self.y_a = y_a
        self.rail = rail

    def mass(self, ts: np.ndarray) -> np.ndarray:
        """Mass (kg) at times ``ts``, eq (2b)."""
        return mass_of(self.prm, ts)

    def evaluate(self, ts: np.ndarray) -> np.ndarray:  # pragma: no cover - abstract
        """The state ``(x, z, u, w)`` at times ``ts``, shape ``(len(ts), 4)``."""
        raise NotImplementedError

    @property
    def segments(self) -> list:  # pragma: no cover - abstract
        """(t_start, t_end, order, step, error estimate, (coefficients, dt/ds) | None)."""
        raise NotImplementedError

    @property
    def error_estimate(self) -> float:  # pragma: no cover - abstract
        """Sum of the segments' error estimates, left to right (0 for the reference)."""
        raise NotImplementedError


class SeriesPiece(Piece):
    """The segments ``SEG`` and coefficient blocks ``COEF`` of series method ``code`` (order
    ``order``), stored together in ``BLOCK`` (segments, 5, order + 1)."""

    __slots__ = ("code", "BLOCK", "order")
    kind = "series"

    def __init__(self, t_a: float, t_b: float, prm: np.ndarray, code: int, BLOCK: np.ndarray,
                 order: int, y_a: np.ndarray, rail: bool = False):
        # the slots set here, not through Piece.__init__: simulate's lean path makes one a call
        self.t_a = t_a
        self.t_b = t_b
        self.prm = prm
        self.y_a = y_a
        self.rail = rail
        self.code = code
        self.BLOCK = BLOCK
        self.order = order

    @property
    def SEG(self):
        """(start, signed step, error estimate) of each segment."""
        return self.BLOCK[:, 4, :3]

    @property
    def COEF(self):
        """Coefficient blocks (segments, 4, order + 1)."""
        return self.BLOCK[:, :4, :]

    @property
    def S(self):
        return self.BLOCK[:, 4, 0]

    @property
    def segments(self) -> list:
        code, prm = self.code, self.prm
        dtds = 1.0 if code >= 3 else float(prm[I_M0] / prm[I_C]) * (1.0 if code == 1 else -1.0)
        out = []
        B = self.BLOCK
        for k in range(B.shape[0]):
            sk, hk, ek = B[k, 4, 0], B[k, 4, 1], B[k, 4, 2]
            out.append((float(var.time_of(code, sk, prm)), float(var.time_of(code, sk + hk, prm)),
                        self.order, float(hk), float(ek), (B[k, :4], abs(dtds))))
        return out

    @property
    def error_estimate(self) -> float:
        return cont.summed_error(self.BLOCK, self.BLOCK.shape[0])

    def evaluate(self, ts: np.ndarray) -> np.ndarray:
        out = np.empty((ts.shape[0], 4))
        if self.BLOCK.shape[0] == 0:
            out[:] = self.y_a
        else:
            var.evaluate(self.code, self.BLOCK, self.order, self.prm, ts, out)
        return out


class NumericPiece(Piece):
    """A DOP853 interpolant ``sol`` (None for an arc of no length) and its step times."""

    __slots__ = ("sol", "_steps")
    kind = "numeric"

    def __init__(self, t_a: float, t_b: float, prm: np.ndarray, *, sol, y_a: np.ndarray,
                 steps: np.ndarray, rail: bool = False):
        super().__init__(t_a, t_b, prm, y_a, rail)
        self.sol = sol
        self._steps = steps

    @property
    def segments(self) -> list:
        ts = self._steps
        return [(float(ts[k]), float(ts[k + 1]), 8, float(ts[k + 1] - ts[k]), None, None)
                for k in range(len(ts) - 1)]

    @property
    def error_estimate(self) -> float:
        return 0.0

    def evaluate(self, ts: np.ndarray) -> np.ndarray:
        if self.sol is None:
            out = np.empty((ts.shape[0], 4))
            out[:] = self.y_a
            return out
        return np.asarray(self.sol(ts)).T.reshape(ts.shape[0], 4)
