"""The scan of a burn-out quantity over one free parameter: samples, the edges of the admissible
range by bisection, the local extrema refined, and the brackets of a target's roots in it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import InputError, LaunchError
from ..model import Case
from .burnout_map import BurnoutMap
from .problem import FreeParameter, Target, wrap_deg

__all__ = ["Scan", "scan", "brackets", "check_points", "objective", "MAX_SCAN_POINTS"]

#: Most scan points over one free parameter.
MAX_SCAN_POINTS = 100_000


@dataclass(frozen=True, eq=False)
class Scan:
    """Samples of a burn-out quantity over a free parameter, with the admissible edges found
    by bisection and the local extrema refined (``q`` is NaN where no trajectory reaches the
    end; path angles are unwrapped along each admissible run)."""

    free: FreeParameter
    quantity: str
    p: np.ndarray
    q: np.ndarray
    extrema: tuple         # (p, q, "min" | "max") refined interior local extrema
    notes: tuple


def check_points(points) -> int:
    """``points`` if it is an integer 3 <= points <= 100000, else an InputError."""
    if not isinstance(points, (int, np.integer)) or not 3 <= points <= MAX_SCAN_POINTS:
        raise InputError("points", points, f"an integer 3 <= points <= {MAX_SCAN_POINTS}")
    return points


def scan(bmap: BurnoutMap, fp: FreeParameter, name: str, points: int) -> Scan:
    """Burn-out quantity ``name`` at ``points`` evenly spaced values of ``fp`` (and gamma* for a
    launch angle from rest), the edges of the admissible range located by bisection, gamma1
    unwrapped along each admissible run, every interior local extremum refined by a bounded
    optimiser (scipy ``minimize_scalar``)."""
    notes: list[str] = []
    ps = list(np.linspace(fp.lo, fp.hi, int(points)))
    rest = fp.name == "launch_angle" and bmap.case.launch.mode == "rest"
    if rest:
        _add_gamma_star(bmap.case, fp, ps, notes)
    ps = np.array(sorted(set(ps)))
    qs = np.array([bmap.value([p], name) for p in ps])
    if not rest:
        ps, qs = _with_edges(bmap, fp, name, ps, qs, notes)
    if name == "gamma1":
        qs = _unwrap_runs(qs)
    return Scan(fp, name, ps, qs, tuple(_extrema(bmap, fp, name, ps, qs)), tuple(notes))


def _add_gamma_star(case: Case, fp: FreeParameter, ps: list, notes: list[str]) -> None:
    """A start from rest admits one launch angle, gamma*: add it to the samples ``ps``."""
    import dataclasses

    from ..flight import rest_direction
    v = case.vehicle
    probe = case.replace(launch=dataclasses.replace(case.launch, gamma_deg=None))
    try:
        gs = math.degrees(rest_direction(probe, v.thrust, v.alpha_deg, v.eps_deg))
    except (LaunchError, InputError):
        gs = None
    if gs is not None and fp.lo <= gs <= fp.hi:
        ps.append(gs)
        notes.append(f"a start from rest admits only gamma* = {gs:.6f} deg; other launch "
                     f"angles need a rail ([launch] rail_length or rail_release_speed)")
    else:
        notes.append("a start from rest admits only gamma*, which is outside the range")


def _with_edges(bmap: BurnoutMap, fp: FreeParameter, name: str, ps: np.ndarray, qs: np.ndarray,
                notes: list[str]) -> tuple[np.ndarray, np.ndarray]:
    """The samples with the admissible end of every admissible/inadmissible transition,
    bisected to the edge."""
    extra_p, extra_q = [], []
    for i in range(ps.size - 1):
        ok_a, ok_b = math.isfinite(qs[i]), math.isfinite(qs[i + 1])
        if ok_a == ok_b:
            continue
        good, bad = (ps[i], ps[i + 1]) if ok_a else (ps[i + 1], ps[i])
        for _ in range(60):
            if abs(good - bad) <= 1e-12 * max(fp.width, 1.0):
                break
            mid = 0.5 * (good + bad)
            if math.isfinite(bmap.value([mid], name)):
                good = mid
            else:
                bad = mid
        extra_p.append(good)
        extra_q.append(bmap.value([good], name))
    if not extra_p:
        return ps, qs
    ps = np.concatenate([ps, extra_p])
    qs = np.concatenate([qs, extra_q])
    order = np.argsort(ps)
    notes.append(f"{len(extra_p)} edge(s) of the admissible range located by bisection "
                 f"(beyond them the flight does not reach the end of the powered flight)")
    return ps[order], qs[order]


def _extrema(bmap: BurnoutMap, fp: FreeParameter, name: str, ps: np.ndarray,
             qs: np.ndarray) -> list[tuple[float, float, str]]:
    """Every interior local extremum of each admissible run, refined within its neighbours."""
    from scipy.optimize import minimize_scalar

    extrema = []
    ok = np.isfinite(qs)
    for i in range(1, ps.size - 1):
        if not (ok[i - 1] and ok[i] and ok[i + 1]):
            continue
        for kind, sense in (("max", -1.0), ("min", 1.0)):
            if not (sense * qs[i] <= sense * qs[i - 1] and sense * qs[i] <= sense * qs[i + 1]
                    and not (qs[i] == qs[i - 1] == qs[i + 1])):
                continue
            f = objective(bmap, name, sense, qs[i], lambda p: [p])
            r = minimize_scalar(f, bounds=(ps[i - 1], ps[i + 1]), method="bounded",
                                options={"xatol": 1e-12 * max(fp.width, 1.0), "maxiter": 300})
            if math.isfinite(r.fun) and r.fun < sense * qs[i]:
                extrema.append((float(r.x), float(sense * r.fun), kind))
            else:
                extrema.append((float(ps[i]), float(qs[i]), kind))
    return extrema


def objective(bmap: BurnoutMap, name: str, sense: float, ref_q: float, point):
    """``sense * q(point(x))`` for a minimiser: +inf where inadmissible, gamma1 taken on the
    branch nearest ``ref_q``."""
    def f(x):
        v = bmap.value(point(x), name)
        if not math.isfinite(v):
            return math.inf
        if name == "gamma1":
            v = ref_q + wrap_deg(v - ref_q)
        return sense * v
    return f


def _unwrap_runs(q: np.ndarray) -> np.ndarray:
    out = q.copy()
    i = 0
    while i < q.size:
        if not math.isfinite(q[i]):
            i += 1
            continue
        j = i
        while j + 1 < q.size and math.isfinite(q[j + 1]):
            j += 1
        out[i:j + 1] = np.degrees(np.unwrap(np.radians(q[i:j + 1])))
        i = j + 1
    return out


def brackets(scan: Scan, target: Target) -> list[tuple[float, float]]:
    """Intervals of the free parameter holding a root: sign changes of q - target between
    neighbouring admissible samples, with the refined local extrema inserted (so that a target
    just inside an extremum is bracketed on both sides of it), and tangential roots."""
    gamma = target.quantity == "gamma1"
    pts = [(p, q) for p, q in zip(scan.p, scan.q)] + [(e[0], e[1]) for e in scan.extrema]
    pts.sort(key=lambda pq: pq[0])
    out: list[tuple[float, float]] = []
    tiny = 1e-12 * max(abs(target.value), 1.0)
    f = target.miss
    for e in scan.extrema:
        if abs(f(e[1])) <= tiny:
            out.append((e[0], e[0]))
    for (pa, qa), (pb, qb) in zip(pts, pts[1:]):
        if not (math.isfinite(qa) and math.isfinite(qb)) or pa == pb:
            continue
        fa, fb = f(qa), f(qb)
        if fa == 0.0:
            out.append((pa, pa))
        elif (fa < 0) != (fb < 0) and fb != 0.0:
            if gamma and abs(fa) + abs(fb) > 180.0:
                continue  # the +-180 deg wrap, not a root
            out.append((pa, pb))
    if pts and math.isfinite(pts[-1][1]) and f(pts[-1][1]) == 0.0:
        out.append((pts[-1][0], pts[-1][0]))
    dedup = []
    for a, b in sorted(set(out)):
        if dedup and a == b and dedup[-1][0] <= a <= dedup[-1][1]:
            continue
        dedup.append((a, b))
    return dedup
