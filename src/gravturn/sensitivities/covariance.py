"""Linear covariance instead of Monte Carlo: :func:`covariance`, the mean and covariance of the
end quantities of a flight whose case keys are dispersed, by first-order propagation of the
input covariance through the sensitivities (:func:`gravturn.sensitivity`),
``cov = J diag(var) J^T``, with the dispersion syntax of :func:`gravturn.monte_carlo`.

The linear answer is checked, not assumed: every key is also flown at its two sigma points
(mean -+ 2 sigma for a normal input, the two ends for a uniform one), one key at a time, and
each quantity's actual change compared with the linear one: the miss, against the quantity's
own 2-sigma band (``2 std``), is :attr:`CovarianceResult.nonlinearity` (the largest over the
keys and their sigma points).  A miss above :data:`NONLINEARITY_LIMIT`, or a sigma-point flight
that ends otherwise than the nominal one (the ground instead of burn-out), is named in
:attr:`CovarianceResult.warnings`: the linear covariance cannot be trusted there, and a Monte
Carlo run is needed.

Order 2 propagates through the second derivatives too (``gt.sensitivity(..., order=2)``): with
``y = y0 + J x + x^T H x / 2`` for independent, symmetric inputs ``x`` of variances ``v_i``
and fourth moments ``mu4_i`` (``3 v^2`` for a normal, ``9 v^2/5`` for a uniform),

    mean = y0 + sum_i H_ii v_i / 2
    cov_ab = (J V J^T)_ab + sum_{i != j} H_a,ij H_b,ij v_i v_j / 2
             + sum_i H_a,ii H_b,ii (mu4_i - v_i^2) / 4

(the third moments vanish; for normal inputs the second-order term is ``tr(H_a V H_b V)/2``);
the sigma-point check then measures the quadratic model's miss.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping, Sequence

import numpy as np

from ..caseio import case_to_dict
from ..errors import InputError
from ..simulation import simulate
from ..cli_values import dispersion_text
from ..sweeps.montecarlo import normalised_dispersions
from ..trajectory import Recipe, Status
from .result import UNITS, SensitivityResult
from .stage_keys import point_of  # (a later stage's m0 follows the stage before)

__all__ = ["covariance", "CovarianceResult", "NONLINEARITY_LIMIT", "input_moments",
           "second_order_terms"]

#: The largest miss of the linear change at a sigma point, as a fraction of the quantity's
#: 2-sigma band, that the result accepts without a warning.  A quadratic term that misses by a
#: quarter of the band adds about 1.5 % to the standard deviation and moves the mean by an
#: eighth of it.
NONLINEARITY_LIMIT = 0.25


def input_moments(spec: Mapping[str, Any]) -> tuple[float, float, tuple[float, float]]:
    """The mean, the variance and the two sigma points of a normalised dispersion
    (:func:`gravturn.sweeps.montecarlo.parse_dispersion`): a normal's mean, sigma^2 and
    mean -+ 2 sigma; a uniform's midpoint, (high - low)^2 / 12 and its two ends."""
    if spec["dist"] == "normal":
        m, s = spec["mean"], spec["sigma"]
        return m, s * s, (m - 2.0 * s, m + 2.0 * s)
    lo, hi = spec["low"], spec["high"]
    return 0.5 * (lo + hi), (hi - lo) ** 2 / 12.0, (lo, hi)


@dataclass(frozen=True, eq=False)
class CovarianceResult:
    """The linear mean and covariance of the end quantities.

    Attributes
    ----------
    dispersions : dict
        The normalised dispersion of each key (in the order given).
    mean : ndarray, shape (n,)
        The end quantities at the inputs' means (order 1: the mean of a linear model): the
        sensitivity's :attr:`~SensitivityResult.quantities` (on a round earth with the orbit's).
    cov : ndarray, shape (n, n)
        ``J diag(var) J^T`` at order 1, with the second-order term at order 2 (module
        docstring); nan in the row and column of a quantity without derivatives (an escape
        orbit's apoapsis, :attr:`warnings`).
    sensitivity : SensitivityResult
        The derivatives at the inputs' means.
    nonlinearity : ndarray, shape (n,)
        Per quantity, the largest miss of the linear change at a sigma point, as a fraction
        of the quantity's 2-sigma band (0 for a quantity that does not vary).
    warnings : tuple of str
        One line for each key whose sigma points the linear model misses (or that end the
        flight otherwise): Monte Carlo is needed there; and the sensitivity's own
        (:attr:`SensitivityResult.warnings`).
    """

    dispersions: dict
    mean: np.ndarray
    cov: np.ndarray
    sensitivity: SensitivityResult
    nonlinearity: np.ndarray
    warnings: tuple[str, ...]

    @property
    def quantities(self) -> tuple[str, ...]:
        """The end quantities, in the rows of :attr:`mean` and :attr:`cov` (those of
        :attr:`sensitivity`)."""
        return self.sensitivity.quantities

    @property
    def std(self) -> np.ndarray:
        """The standard deviations, ``sqrt(diag(cov))``."""
        return np.sqrt(np.diag(self.cov))

    @property
    def corr(self) -> np.ndarray:
        """The correlation matrix (0 where a quantity does not vary)."""
        s = self.std
        with np.errstate(invalid="ignore", divide="ignore"):
            c = self.cov / np.outer(s, s)
        return np.where(np.outer(s, s) > 0.0, c, 0.0)

    @property
    def status(self) -> Status:
        """How the flight at the means ended."""
        return self.sensitivity.status

    @property
    def recipe(self) -> Recipe:
        """The call that made it (the head of :meth:`to_dict`)."""
        sens = self.sensitivity
        return Recipe("gravturn.covariance", (
            ("dispersions", {k: dispersion_text(s) for k, s in self.dispersions.items()}),
            ("order", sens.order), ("method", sens.method), ("tol", sens.tol)))

    def to_dict(self) -> dict[str, Any]:
        """The saved document: the head (``kind`` ``gravturn.covariance``, ``case``,
        ``settings``: what :func:`gravturn.rerun` reads), then the status, the means,
        standard deviations, covariance, nonlinearity and warnings."""
        q = list(self.quantities)
        body = {"status": self.status.value, "quantities": q,
                "units": {k: UNITS[k] for k in q},
                "mean": dict(zip(q, map(float, self.mean))),
                "std": dict(zip(q, map(float, self.std))),
                "cov": [[float(x) for x in row] for row in self.cov],
                "nonlinearity": dict(zip(q, map(float, self.nonlinearity))),
                "warnings": list(self.warnings)}
        return self.recipe.document(self.sensitivity.case, body)

    def table(self, warnings: bool = True) -> str:
        """Mean, standard deviation and nonlinearity of each quantity, and (``warnings``) the
        warnings (the command prints them on stderr instead)."""
        w = max(10, max(map(len, self.quantities)))
        head = f"{'quantity':{w}s} {'mean':>16s} {'std':>14s}  unit   nonlinearity"
        rows = [f"{q:{w}s} {self.mean[i]:16.10g} {self.std[i]:14.6g}  {UNITS[q]:5s}  "
                f"{self.nonlinearity[i]:10.2e}" for i, q in enumerate(self.quantities)]
        keys = ", ".join(f"{k} {_spec_text(s)}" for k, s in self.dispersions.items())
        kind = "linear" if self.sensitivity.order == 1 else "second-order"
        title = (f"{kind} covariance of {self.sensitivity.case.display_name} at the end of "
                 f"the flight (method {self.sensitivity.method}, tol {self.sensitivity.tol:g});"
                 f" {keys}")
        return "\n".join([title, "", head] + rows +
                         [f"warning: {w}" for w in (self.warnings if warnings else ())])


def _spec_text(s: Mapping[str, Any]) -> str:
    if s["dist"] == "normal":
        return f"normal({s['mean']:.6g}, sigma {s['sigma']:.6g})"
    return f"uniform({s['low']:.6g}, {s['high']:.6g})"


def covariance(case, dispersions: Mapping[str, Any] | Sequence[tuple[str, Any]], *,
               order: int = 1, method: str = "III", tol: float = 1e-12) -> CovarianceResult:
    """The mean and covariance of the end quantities of ``case`` with its keys dispersed,
    by linear propagation through the sensitivities, and a check of the linear model at the
    inputs' sigma points.

    Parameters
    ----------
    case : Case
        What :func:`gravturn.sensitivity` takes (stages with or without schedules, the flat
        or a round earth, a regular start, a launch rail, a vertical rise and kick or a start
        from rest (order 1); on a
        round earth the orbit quantities too).
    dispersions : mapping or sequence of pairs
        As in :func:`gravturn.monte_carlo`: ``{"vehicle.thrust": ("normal", 1.5e5),
        "launch.gamma_deg": ("uniform", 79.5, 80.5)}`` (independent inputs).
    order : {1, 2}
        First-order (linear) propagation, or with the second derivatives (where
        :func:`gravturn.sensitivity` takes ``order=2``: method III on stages of constant
        engines or step schedules, coasts, events, exit areas; the numeric reference on
        constant stages and coasts): the mean's bias and the covariance's second-order term
        (module docstring).
    method, tol
        As in :func:`gravturn.sensitivity`.

    Returns
    -------
    CovarianceResult
        ``.mean``, ``.cov``, ``.std``, ``.corr``, ``.nonlinearity``, ``.warnings``.
    """
    from . import sensitivity
    if isinstance(order, bool) or order not in (1, 2):
        raise InputError("order", order, "1 (linear) or 2 (with the second derivatives)")
    specs = normalised_dispersions(case_to_dict(case), dispersions)
    keys = list(specs)
    moments = [input_moments(specs[k]) for k in keys]
    means = [m for m, _, _ in moments]
    at_mean = point_of(case, keys, means)
    sens = sensitivity(at_mean, keys, method=method, tol=tol, order=order)
    J = np.array(sens.jacobian)
    var = np.array([v for _, v, _ in moments])
    cov = (J * var) @ J.T
    mean = np.array(sens.values)
    if order == 2:
        kurt = np.array([3.0 if specs[k]["dist"] == "normal" else 1.8 for k in keys])
        d_mean, d_cov = second_order_terms(np.array(sens.hessian), var, kurt)
        mean, cov = mean + d_mean, cov + d_cov
    miss, warnings = _sigma_point_check(at_mean, sens, (keys, means, moments),
                                        2.0 * np.sqrt(np.diag(cov)))
    warnings = list(sens.warnings) + warnings  # (an orbit quantity without derivatives)
    for a in (mean, cov, miss):
        a.flags.writeable = False
    return CovarianceResult(specs, mean, cov, sens, miss, tuple(warnings))


def second_order_terms(H: np.ndarray, var: np.ndarray, kurtosis: np.ndarray
                       ) -> tuple[np.ndarray, np.ndarray]:
    """The second-order corrections of the mean and the covariance (module docstring) for the
    Hessians ``H[a, i, j]``, the inputs' variances ``var`` and their kurtoses ``mu4/v^2``."""
    d_mean = 0.5 * np.einsum("aii,i->a", H, var)
    VV = np.outer(var, var)
    off = VV - np.diag(var * var)  # i != j
    d_cov = 0.5 * np.einsum("aij,bij,ij->ab", H, H, off)
    diag = np.einsum("aii->ai", H)
    d_cov += 0.25 * (diag * ((kurtosis - 1.0) * var * var)) @ diag.T
    return d_mean, d_cov


def _sigma_point_check(at_mean, sens: SensitivityResult, inputs: tuple,
                       band: np.ndarray) -> tuple[np.ndarray, list[str]]:
    """Fly each key at its two sigma points (the others at their means) and compare each
    quantity's change with the linear one, against the quantity's 2-sigma ``band``: the
    largest miss per quantity, and the warnings."""
    keys, means, moments = inputs
    nominal = np.array(sens.values)
    varies = band > 1e-12 * np.maximum(np.abs(nominal), 1.0)
    miss = np.zeros(len(sens.quantities))
    warnings = []
    for j, k in enumerate(keys):
        worst, which = 0.0, ""
        for point in moments[j][2]:
            if point == means[j]:
                continue  # a zero sigma
            row = list(means)
            row[j] = point
            try:
                tr = simulate(point_of(at_mean, keys, row), sens.method, tol=sens.tol)
            except InputError as e:
                warnings.append(f"{k} = {point:.6g} (a sigma point) is not a valid case "
                                f"({e}): the dispersion reaches outside the model")
                continue
            if tr.status is not sens.status:
                warnings.append(f"{k} = {point:.6g} (a sigma point) ends the flight "
                                f"{tr.status.value}, the mean {sens.status.value}: the linear "
                                f"covariance cannot be trusted; run a Monte Carlo")
                continue
            with np.errstate(invalid="ignore"):  # (inf - inf: an escape orbit's apoapsis)
                actual = np.array([getattr(tr.end, q) for q in sens.quantities],
                                  dtype=float) - nominal
            step = point - means[j]
            linear = sens.jacobian[:, j] * step  # (order 2: the quadratic model's change)
            if sens.hessian is not None:
                linear = linear + 0.5 * sens.hessian[:, j, j] * step * step
            rel = np.where(varies, np.abs(actual - linear) / np.where(varies, band, 1.0), 0.0)
            miss = np.maximum(miss, rel)
            if float(rel.max()) > worst:
                worst, which = float(rel.max()), sens.quantities[int(np.argmax(rel))]
        if worst > NONLINEARITY_LIMIT:
            model = "linear" if sens.hessian is None else "quadratic"
            kind = "linear" if sens.hessian is None else "second-order"
            warnings.append(f"{k}: at its sigma points the end's {which} misses the {model} "
                            f"prediction by {worst:.0%} of its 2-sigma band (limit "
                            f"{NONLINEARITY_LIMIT:.0%}): the {kind} covariance cannot be "
                            f"trusted; run a Monte Carlo")
    return miss, warnings
