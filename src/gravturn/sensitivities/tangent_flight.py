"""The tangents of an arc's flight, one column per case key: each key's seeds (its chain to
the formulation's parameters and to the initial state), the tangent table in a copy of the
arc's parameters, and the sweep of the column kernel over the plain flight's segments
(:func:`gravturn.series.tangents.tangent_sweep`).

Column ``j`` is ``dy/dk_j`` at fixed time for key ``k_j``: it starts at ``dy0/dk_j`` and
moves along the parameter direction ``dp/dk_j`` (the key's :class:`~.keys.KeyChain`), so no
matrix from the kernel's quantities to the keys is formed afterwards, and the kernel is one
per formulation and order whatever the keys (:mod:`gravturn.engine.columns`).
"""

from __future__ import annotations

import functools
from typing import Callable, Sequence

import numpy as np

from ..layout import I_ATM, I_TANGENTS
from ..series import warmup
from ..series.formulations import FORMULATIONS
from ..series.kernels import arc_code, column_kernel_address
from ..series.tangents import tangent_sweep
from .keys import KeyChain

__all__ = ["STATE", "Tangents", "TangentPlan", "params_of", "seeds_of", "with_tangents", "fly_tangents",
           "split"]

#: The state rows of method III's formulations, whose initial values a key may move.
STATE = ("x", "z", "u", "w")


@functools.lru_cache(maxsize=None)
def params_of(code: int) -> dict[str, int]:
    """The index of each parameter of formulation ``code`` (its seeds' order)."""
    return {p: i for i, p in enumerate(FORMULATIONS[code]().params)}


def seeds_of(chains: Sequence[KeyChain], index: dict[str, int]
             ) -> tuple[np.ndarray, np.ndarray]:
    """``(seeds, dy0)`` of the keys of ``chains`` for a formulation of parameters ``index``
    (:func:`params_of`): ``seeds[j, i] = d(param i)/d(key j)``, ``dy0[j, r] = d(state r at
    the start)/d(key j)``."""
    seeds = np.zeros((len(chains), len(index)))
    dy0 = np.zeros((len(chains), len(STATE)))
    for j, ch in enumerate(chains):
        for name, d in ch.internal:
            if name in STATE:
                dy0[j, STATE.index(name)] += d
            else:  # (a key this formulation lacks is refused before: a KeyError is a bug)
                seeds[j, index[name]] += d
    return seeds, dy0


def with_tangents(prm: np.ndarray, seeds: np.ndarray) -> np.ndarray:
    """A copy of the packed parameters ``prm`` with the tangent table of ``seeds``
    (:func:`gravturn.engine.columns.tangent_table`) after them; its ``I_TANGENTS`` slot says
    where the table starts."""
    from ..engine.columns import tangent_table
    out = np.concatenate((prm, tangent_table(seeds)))
    out[I_TANGENTS] = prm.shape[0]
    return out


class Tangents:
    """The tangents of a flight: ``block`` the dense output of the state and every column
    (the segments of :func:`~gravturn.series.tangents.tangent_sweep`) and ``end`` the columns
    at the flight's end, ``S[:, j] = dy/dk_j`` (4 x keys)."""

    __slots__ = ("block", "end")

    def __init__(self, block: np.ndarray, end: np.ndarray):
        self.block, self.end = block, end


class TangentPlan:
    """What a tangent sweep over an arc needs besides the plain flight, made once: the column
    kernel of the arc's formulation, its parameters with the keys' tangent table, the state
    and the keys' tangents at its start, the series order, the number of keys, and whether
    the sweep switches layers (then it runs on a copy of the parameters)."""

    __slots__ = ("kernel", "prm", "y0", "order", "nkeys", "layered")

    def __init__(self, code: int, order: int, prm: np.ndarray, y0: np.ndarray,
                 seeds_for: Callable[[dict[str, int]], tuple[np.ndarray, np.ndarray]]):
        acode = arc_code(code, prm)
        seeds, dy0 = seeds_for(params_of(acode))
        self.kernel = column_kernel_address(acode, order)
        warmup.tangent_loop(order, self.kernel)
        self.prm = with_tangents(prm, seeds)
        self.y0 = np.concatenate((y0, dy0.ravel()))
        self.order, self.nkeys, self.layered = order, seeds.shape[0], prm[I_ATM] == 2.0

    def sweep(self, flight: tuple) -> Tangents:
        """The tangents over the plain flight ``flight = (BLOCK, n)`` (its segment blocks and
        their number)."""
        block, n = flight
        prm = self.prm.copy() if self.layered else self.prm
        TB, yT = tangent_sweep(self.kernel, block, n, self.y0, prm, self.order)
        return Tangents(TB, split(yT, self.nkeys))


def fly_tangents(code: int, order: int, prm: np.ndarray, flight: tuple, y0: np.ndarray,
                 seeds_for: Callable[[dict[str, int]], tuple[np.ndarray, np.ndarray]]
                 ) -> Tangents:
    """The keys' tangents over the plain flight ``flight = (BLOCK, n)`` (its segment blocks
    and their number) of an arc of method ``code`` (method III), series ``order`` and packed
    parameters ``prm``, launched from the state ``y0``: ``seeds_for(index)`` gives the seeds
    and initial tangents ``(seeds, dy0)`` of the keys for the arc's formulation of parameters
    ``index`` (:func:`seeds_of`, :func:`params_of`); :class:`TangentPlan` made and swept."""
    return TangentPlan(code, order, prm, y0, seeds_for).sweep(flight)


def split(yT: np.ndarray, nkeys: int) -> np.ndarray:
    """The columns ``S`` (4 x ``nkeys``) of the tangent rows ``yT`` (column after column)."""
    return np.asarray(yT, dtype=float).reshape(nkeys, len(STATE)).T
