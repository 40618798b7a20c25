"""Calling the lane form of a generated kernel (gravturn.engine.llvm) from a test, by ctypes."""

import ctypes

import numpy as np

P = ctypes.POINTER(ctypes.c_double)


def call_lanes(compiled, S, Y, order: int, prm, CT, WT) -> None:
    """Lane ``l`` of ``compiled`` (a lane kernel) expands the state ``Y[l]`` about ``S[l]``
    with the parameters ``prm`` (one vector for every lane, or a row per lane) into the
    lane-minor ``CT[i, n, l]`` and the outputs ``WT[row, n, l]``."""
    lanes = CT.shape[2]
    f = ctypes.CFUNCTYPE(None, P, P, ctypes.c_int64, P, P, ctypes.c_int64, P,
                         ctypes.c_int64)(compiled.address)
    prm = np.asarray(prm, dtype=np.float64)
    if prm.ndim == 1:
        prm = np.tile(prm, (lanes, 1))
    prm = np.ascontiguousarray(prm.T)  # the lane form reads its parameters lane-minor
    f(S.ctypes.data_as(P), Y.ctypes.data_as(P), order, prm.ctypes.data_as(P),
      CT.ctypes.data_as(P), (order + 1) * lanes, WT.ctypes.data_as(P), (order + 1) * lanes)
