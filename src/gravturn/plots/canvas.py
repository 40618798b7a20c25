"""The canvas: pyplot on a backend that draws without a screen, the new-or-given axes of a
figure, the colour map, and saving and releasing a figure."""

from __future__ import annotations

import os
import sys
from typing import Any

import numpy as np

from ..errors import GravturnError, InputError

__all__ = ["FORMATS", "DPI", "pyplot", "save", "close", "figure_and_axes", "colour_map"]

#: The file formats :func:`save` writes, by extension.
FORMATS = (".png", ".pdf", ".svg")
#: Resolution of :func:`save`: an image is ``figsize * DPI`` pixels, whatever its content.
DPI = 130


def pyplot() -> Any:
    """``matplotlib.pyplot``, imported on first use, on the Agg backend (files, no window)
    unless a file backend is already chosen or the session is interactive (a console, Jupyter).

    Raises
    ------
    GravturnError
        Without matplotlib (the optional ``[plot]`` extra).
    """
    try:
        import matplotlib
        if matplotlib.get_backend().lower() not in ("agg", "pdf", "svg", "ps", "cairo") \
                and not _interactive():
            matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError as e:  # pragma: no cover - depends on the environment
        raise GravturnError("plots need matplotlib: pip install 'gravturn[plot]'") from e
    return plt


def _interactive() -> bool:
    return hasattr(sys, "ps1") or "ipykernel" in sys.modules


def save(fig: Any, path: str | os.PathLike) -> None:
    """Save a figure to exactly ``path`` (one file; nothing is appended to the name); the format
    is the extension, one of :data:`FORMATS`, or an InputError.  A PNG is the figure's size
    times :data:`DPI` pixels."""
    ext = os.path.splitext(os.fspath(path))[1].lower()
    if ext not in FORMATS:
        raise InputError("path", os.fspath(path), "a path ending in " + ", ".join(FORMATS))
    # the figure's own size (no bbox_inches="tight"): every figure keeps its text inside
    # itself, so an image is figsize * DPI pixels whatever its titles say
    fig.savefig(path, format=ext[1:], dpi=DPI)


def close(fig: Any) -> None:
    """Release a figure made by :mod:`gravturn.plots` (pyplot keeps every figure until
    closed); without pyplot imported there is nothing to release."""
    plt = sys.modules.get("matplotlib.pyplot")
    if plt is not None:
        plt.close(fig)


def figure_and_axes(ax: Any, figsize: tuple[float, float]) -> tuple[Any, Any, bool]:
    """The figure of ``ax``, or (``ax`` None) a new figure of ``figsize`` with one axes; the
    flag says the figure is new, to be laid out by the caller once drawn."""
    plt = pyplot()
    if ax is None:
        fig, ax = plt.subplots(figsize=figsize)
        return fig, ax, True
    return ax.figure, ax, False


def colour_map(ax: Any, a: Any, b: Any, Z: Any, label: str) -> None:
    """``Z[i, j]`` over the grid ``(a[i], b[j])``, one cell a point, the NaN cells blank, with
    a colour bar labelled ``label``."""
    mesh = ax.pcolormesh(a, b, np.ma.masked_invalid(Z.T), shading="nearest", cmap="viridis")
    cb = ax.figure.colorbar(mesh, ax=ax)
    cb.set_label(label)
