"""The words of a flight's end: burn-out, cut-off, ground impact, a terminal event, and the
failures (non-finite value, step collapse, step budget), with the state where it happened."""

from __future__ import annotations

from .series import continuation as cont
from .trajectory import State, Status

__all__ = ["stop_message", "impact_message"]


def impact_message(t: float, x: float, u: float, w: float) -> str:
    """The message of a flight that hit the ground at ``t`` (s) at downrange ``x`` (m) with
    velocity ``(u, w)`` (m/s)."""
    return f"ground impact at t = {t:.6f} s, x = {x:.3f} m, u = {u:.3f} m/s, w = {w:.3f} m/s"


def overflow_hint(pieces: list) -> str:
    """The hint for a flight that method I or II could not continue (non-finite value, step
    collapse): their series variables are exponentials of the altitude over the scale height
    (eta = exp((z - z0)/ell), xi = exp(-(z - z0)/ell)), whose coefficients overflow where the
    flight climbs many scale heights per unit of tau or mu; method III's (x, z in powers of t)
    do not.  Empty for any other method."""
    last = pieces[-1] if pieces else None
    code = getattr(last, "code", None) if getattr(last, "kind", "") == "series" else None
    if code not in (cont.METHOD_I, cont.METHOD_II):
        return ""
    m, var = ("I", "eta = exp((z - z0)/scale_height)") if code == cont.METHOD_I else \
        ("II", "xi = exp(-(z - z0)/scale_height)")
    return (f"; method {m}'s series variables ({var} and its series in "
            f"{'tau' if m == 'I' else 'mu'}) overflow here: method III (series in t) may "
            f"reach the end")


def stop_message(status: Status, end: State, n: int, event: str, pieces: list) -> str:
    """The message of a flight that ended with ``status`` at ``end`` after ``n`` steps
    (``event``: a terminal event's name; ``pieces``: the dense output, for the hints)."""
    t = end.t
    where = (f"at t = {t:.6f} s (x = {end.x:.6g} m, z = {end.z:.6g} m, u = {end.u:.6g} m/s, "
             f"w = {end.w:.6g} m/s, speed = {end.speed:.6g} m/s)")
    if status is Status.BURNOUT:
        return f"burn-out at t = {t:.6f} s after {n} steps"
    if status is Status.CUTOFF:
        return f"cut-off at t = {t:.6f} s after {n} steps"
    if status is Status.GROUND_IMPACT:
        return impact_message(t, end.x, end.u, end.w)
    if status is Status.SPEED_ZERO:
        return f"the speed reached zero {where}"
    if status is Status.EVENT:
        return f"terminal event {event} {where}"
    if status is Status.NONFINITE:
        return f"non-finite value {where}{overflow_hint(pieces)}"
    if status is Status.STEP_COLLAPSE:
        segs = pieces[-1].segments if pieces else []
        last = abs(segs[-1][1] - segs[-1][0]) if segs else float("nan")
        return f"step size collapsed {where}; last step {last:.3g} s{overflow_hint(pieces)}"
    if status is Status.INTEGRATOR_FAILED:
        return f"DOP853 failed {where}"
    return f"stopped after {n} steps {where}"

