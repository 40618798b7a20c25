"""The text of titles: a case's name, text wrapped to fit the figure's width, and a mean and a
deviation printed in one format (no matplotlib needed)."""

from __future__ import annotations

import math
import textwrap
from typing import Any

__all__ = ["case_name", "wrap", "axes_title", "same_format"]


def case_name(case) -> str:
    """The case's name for a title (control characters escaped; see Case.display_name)."""
    return getattr(case, "display_name", None) or getattr(case, "name", "") or "case"


def wrap(text: str, fig: Any, fontsize: float = 10.0, share: float = 1.0) -> str:
    """``text`` wrapped to lines that fit ``share`` of the figure's width at ``fontsize``."""
    chars = max(20, int(share * fig.get_figwidth() * 72.0 / (0.55 * fontsize)))
    return "\n".join(textwrap.wrap(str(text), chars, break_long_words=True)) or str(text)


def axes_title(ax: Any, text: str, width: float | None = None) -> None:
    """An axes title in 9 pt, wrapped to ``width`` (a share of the figure; default the axes'
    width now)."""
    if width is None:
        width = ax.get_position().width
    ax.set_title(wrap(text, ax.figure, 9, width), fontsize=9)


def same_format(mean: float, std: float) -> tuple[str, str]:
    """Mean and standard deviation with the same number of decimals (three significant
    digits of the deviation), never in exponent notation for one and not the other."""
    if math.isfinite(std) and std > 0:
        d = min(10, max(0, 2 - math.floor(math.log10(std))))
    else:
        d = 6
    if abs(mean) >= 1e9 or abs(std) >= 1e9:
        return f"{mean:.4e}", f"{std:.3e}"
    return f"{mean:.{d}f}", f"{std:.{d}f}"
