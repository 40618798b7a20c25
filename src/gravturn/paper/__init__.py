"""The paper's printed formulas, kept apart from the solvers, and the reproduction of its tables.

Nothing here is used by :func:`gravturn.simulate`; these are the paper's own expressions, as
printed and (where they are wrong) as corrected, so that a reader can check every number of
Tables 1-3 and see what each formula gets right and wrong.  Equation numbers are the paper's.

* Method I, the low orders (21)-(22), printed and corrected: :func:`method1_low_orders`; the
  order-tau balance (19a,b) they come from: :func:`eq19_order1`, :func:`solve_eq19_order1`.
* Method III, the cubic (7)-(10) and its lift-off forms (79)-(83): :func:`method3_cubic`,
  :func:`cubic_from_rest_82_83`.
* Method II exactly as printed: exponents (31a), P0, Q0 (33), P1, Q1 (74) and simplified (75),
  P2, P3, Q2, Q3 (38)-(39), the trajectory (40) and burn-out constants (55):
  :class:`PrintedMethodII`; its formal series from the printed (25): :func:`printed_25_series`.
* The residuals of (16) and (25), printed and corrected, for any state: :func:`residual_16`,
  :func:`residual_25`.
* The global single expansion of each method about launch with its radius of convergence and a
  warning beyond it: :func:`global_series` (from :mod:`gravturn.global_series`).
* Tables 1-3 and the errata: :func:`table1`, :func:`table2`, :func:`table3`, :func:`errata`,
  :func:`reproduce`.

The modules: :mod:`~gravturn.paper.formulas` (methods I and III), :mod:`~gravturn.paper.method2`
(method II as printed), :mod:`~gravturn.paper.residuals`, :mod:`~gravturn.paper.tables`,
:mod:`~gravturn.paper.errata` with :mod:`~gravturn.paper.evidence`.
"""

from __future__ import annotations

from typing import Any

from ..global_series import BeyondRadiusWarning, GlobalSeries, global_series
from ..model import Case
from .errata import errata
from .formulas import (PAPER_GAMMA0, PAPER_U1, cubic_from_rest_82_83, eq19_order1,
                       method1_low_orders, method3_cubic, solve_eq19_order1)
from .method2 import PrintedMethodII, printed_25_series
from .residuals import residual_16, residual_25, to_method_variables
from .tables import recipe_values, table1, table2, table3
from .tables import TABLE1_PRINTED, TABLE2_PRINTED, TABLE3_PRINTED  # noqa: F401 - the printed tables

__all__ = [
    "method1_low_orders", "eq19_order1", "solve_eq19_order1", "method3_cubic", "cubic_from_rest_82_83", "PrintedMethodII",
    "printed_25_series", "residual_16", "residual_25", "to_method_variables",
    "GlobalSeries", "global_series", "BeyondRadiusWarning", "table1", "table2", "table3",
    "errata", "reproduce", "PAPER_U1", "PAPER_GAMMA0",
]


def reproduce(case: Case | None = None) -> dict[str, Any]:
    """Everything ``gravturn paper --json`` prints: Tables 1-3 and the errata."""
    return {"table1": table1(case), "table2": table2(case), "table3": table3(case),
            "errata": errata(case)}
