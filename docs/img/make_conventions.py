"""Draw docs/img/conventions.png: the frame, angles and forces of gravturn's model (eqs 1-3).

Run:  python docs/img/make_conventions.py [OUTPUT.png]

Angles are exaggerated for legibility (gamma = 30 deg, alpha = 16 deg, eps = 12 deg); the
directions follow the model exactly: thrust along R(alpha + eps) vhat, effective drag A along
-vhat, effective lift B along the counter-clockwise normal R(90 deg) vhat, weight along -z.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.patches import Arc, FancyArrowPatch, Polygon  # noqa: E402

GAMMA, ALPHA, EPS = 30.0, 16.0, 12.0   # deg, exaggerated
C_V, C_AXIS, C_T, C_D, C_L, C_W = "#1f77b4", "0.35", "#d62728", "#9467bd", "#2ca02c", "#8c564b"


def unit(deg: float) -> np.ndarray:
    a = math.radians(deg)
    return np.array([math.cos(a), math.sin(a)])


def arrow(ax, start, vec, color, lw=2.4, style="-|>", ls="-", z=3):
    ax.add_patch(FancyArrowPatch(tuple(start), tuple(np.asarray(start) + vec),
                                 arrowstyle=style, mutation_scale=18, color=color, lw=lw,
                                 linestyle=ls, zorder=z, shrinkA=0, shrinkB=0))


def angle_arc(ax, centre, radius, a_from, a_to, color, label, label_r=None, fontsize=15):
    ax.add_patch(Arc(centre, 2 * radius, 2 * radius, theta1=a_from, theta2=a_to, color=color,
                     lw=1.6, zorder=2))
    # arrow head at the end of the arc, pointing counter-clockwise
    end = np.asarray(centre) + radius * unit(a_to)
    tangent = unit(a_to + 90.0)
    ax.add_patch(FancyArrowPatch(tuple(end - 0.02 * tangent), tuple(end), arrowstyle="-|>",
                                 mutation_scale=11, color=color, lw=1.2, zorder=2))
    mid = 0.5 * (a_from + a_to)
    pos = np.asarray(centre) + (label_r or radius + 0.16) * unit(mid)
    ax.text(*pos, label, color=color, fontsize=fontsize, ha="center", va="center")


def main(out: Path) -> None:
    fig, ax = plt.subplots(figsize=(8.6, 7.0))
    ax.set_aspect("equal")
    ax.axis("off")
    P = np.array([0.0, 0.0])                       # the rocket's centre of mass
    v_hat = unit(GAMMA)
    axis_hat = unit(GAMMA + ALPHA)
    t_hat = unit(GAMMA + ALPHA + EPS)
    n_hat = unit(GAMMA + 90.0)

    # the rocket body along its axis (a slender hexagon with a nose)
    L, Wd = 1.1, 0.16
    side = unit(GAMMA + ALPHA + 90.0)
    tail, nose = P - 0.5 * L * axis_hat, P + 0.45 * L * axis_hat
    body = [tail + Wd / 2 * side, nose + Wd / 2 * side, nose + 0.28 * axis_hat,
            nose - Wd / 2 * side, tail - Wd / 2 * side]
    ax.add_patch(Polygon(body, closed=True, fc="0.88", ec="0.3", lw=1.2, zorder=1))

    # horizontal reference through P (for gamma) and the rocket axis (for alpha, eps)
    ax.plot([P[0], P[0] + 1.9], [P[1], P[1]], color="0.5", lw=1.0, ls=":", zorder=0)
    ax.plot(*zip(P, P + 2.15 * axis_hat), color=C_AXIS, lw=1.1, ls="--", zorder=0)
    ax.text(*(P + 1.75 * axis_hat - 0.07 * side), "rocket axis", color=C_AXIS,
            fontsize=11, ha="left", va="top", rotation=GAMMA + ALPHA,
            rotation_mode="anchor")

    # velocity, thrust, effective drag and lift, weight
    arrow(ax, P, 2.35 * v_hat, C_V, lw=2.8)
    ax.text(*(P + 2.48 * v_hat + np.array([0.08, -0.06])), r"$\mathbf{v} = v\,\hat{\mathbf{v}}$",
            color=C_V, fontsize=15, ha="left", va="center")
    arrow(ax, P, 1.95 * t_hat, C_T, lw=2.8)
    ax.text(*(P + 2.0 * t_hat + np.array([-0.1, 0.05])),
            r"thrust $T\,R(\alpha+\varepsilon)\,\hat{\mathbf{v}}$", color=C_T, fontsize=14,
            ha="right", va="bottom")
    arrow(ax, P, -1.3 * v_hat, C_D)
    ax.text(*(P - 1.42 * v_hat + np.array([0.0, -0.05])),
            "effective drag\n" r"$-\frac{1}{2}\rho S v^2 A\,\hat{\mathbf{v}}$",
            color=C_D, fontsize=13, ha="right", va="top")
    arrow(ax, P, 1.15 * n_hat, C_L)
    ax.text(*(P + 1.25 * n_hat + np.array([-0.05, 0.0])),
            "effective lift\n" r"$+\frac{1}{2}\rho S v^2 B\,\hat{\mathbf{n}}$",
            color=C_L, fontsize=13, ha="right", va="bottom")
    arrow(ax, P, np.array([0.0, -1.35]), C_W)
    ax.text(P[0] + 0.08, P[1] - 1.2, r"weight $-m g\,\hat{\mathbf{z}}$", color=C_W, fontsize=13,
            ha="left", va="center")

    # angles: gamma from +x to v, alpha from v to the axis, eps from the axis to the thrust
    angle_arc(ax, P, 0.95, 0.0, GAMMA, "k", r"$\gamma$", label_r=1.1)
    angle_arc(ax, P, 1.3, GAMMA, GAMMA + ALPHA, C_AXIS, r"$\alpha$", label_r=1.45)
    angle_arc(ax, P, 1.62, GAMMA + ALPHA, GAMMA + ALPHA + EPS, C_T, r"$\varepsilon$",
              label_r=1.8)
    ax.plot(*P, "ko", ms=5, zorder=4)

    # the earth-fixed frame, bottom right
    O = np.array([1.45, -1.8])
    arrow(ax, O, np.array([0.8, 0.0]), "k", lw=1.8)
    arrow(ax, O, np.array([0.0, 0.8]), "k", lw=1.8)
    ax.text(O[0] + 0.88, O[1], r"$x$ (downrange)", fontsize=13, va="center", ha="left")
    ax.text(O[0], O[1] + 0.9, r"$z$ (up)", fontsize=13, va="bottom", ha="center")
    ax.plot([O[0] - 0.3, O[0] + 2.0], [O[1] - 0.12, O[1] - 0.12], color="0.55", lw=3,
            solid_capstyle="butt")
    ax.text(O[0] + 1.95, O[1] - 0.2, "ground z = 0, uniform g", fontsize=10, color="0.4",
            ha="right", va="top")

    # the conventions in words
    note = ("$\\hat{\\mathbf{v}} = (\\cos\\gamma, \\sin\\gamma)$,  "
            "$\\hat{\\mathbf{n}} = R(90^\\circ)\\,\\hat{\\mathbf{v}}$ (counter-clockwise normal)\n"
            "$A = C_D\\cos\\alpha + C_L\\sin\\alpha$,   $B = C_L\\cos\\alpha - C_D\\sin\\alpha$\n"
            "positive $\\alpha$, $\\varepsilon$ and $B$ (as drawn) turn the velocity "
            "counter-clockwise")
    ax.text(0.5, 0.0, note, transform=ax.transAxes, fontsize=12, ha="center", va="top",
            linespacing=1.6)
    ax.set_title("gravturn conventions (angles exaggerated)", fontsize=14)
    ax.set_xlim(-2.2, 3.6)
    ax.set_ylim(-2.25, 2.7)
    fig.savefig(out, dpi=110, bbox_inches="tight")
    plt.close(fig)


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else Path(__file__).with_name("conventions.png"))
