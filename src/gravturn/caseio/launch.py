"""The ``[launch]`` table: its two forms of the launch velocity (``speed`` and ``gamma_deg``, or
``u0`` and ``w0``), the conversion between them, and the :class:`gravturn.Launch` it gives.
"""

from __future__ import annotations

import functools
import math
from typing import Any, Iterable

from ..errors import MISSING, InputError
from ..model import Launch

__all__ = ["LAUNCH_FORMS", "LIFTOFF_KEYS", "launch_form", "check_one_launch_form",
           "launch_from_table", "launch_to_table"]

#: The two forms of the launch velocity (a case gives one of them).
LAUNCH_FORMS = (("speed", "gamma_deg"), ("u0", "w0"))
#: The keys of the lift-off forms (launch rail, vertical rise and kick).
LIFTOFF_KEYS = ("rail_length", "rail_release_speed", "kick_time", "kick_speed", "kick_deg")


@functools.lru_cache(maxsize=256)
def _polar_of(u0: float, w0: float) -> tuple[float, float | None]:
    """Speed and flight path angle of the launch velocity ``(u0, w0)``: the shortest decimals
    from which :meth:`gravturn.Launch.from_speed` gives back exactly ``(u0, w0)`` (so that a
    case written ``speed = 40.0, gamma_deg = 86.5`` and stored as components, because
    ``hypot(u0, w0)`` is 39.99999999999999, is swept at speed 40 and 86.5 degrees), else
    ``hypot`` and ``atan2``."""
    s0, g0 = math.hypot(u0, w0), math.degrees(math.atan2(w0, u0))
    if s0 == 0.0:
        return 0.0, None
    cands = [(ds + dg, float(f"{s0:.{ds}g}"), float(f"{g0:.{dg}g}"))
             for ds in range(1, 18) for dg in range(1, 18)]
    for _, sc, gc in sorted(cands, key=lambda c: c[0]):
        try:
            la = Launch.from_speed(speed=sc, gamma_deg=gc)
        except InputError:
            continue
        if (la.u0, la.w0) == (u0, w0):
            return sc, gc
    return s0, g0


def launch_form(launch: dict[str, Any], name: str) -> None:
    """Put the launch table in the form of the key ``launch.name`` (in place): speed and
    gamma_deg for those keys, u0 and w0 for these, converting the velocity of the case
    (whatever form the file or :func:`~gravturn.caseio.case_to_dict` wrote it in), so that a
    swept or ``--set`` key overrides the case's launch velocity instead of colliding with it.
    A rail's ``gamma_deg`` beside its components (:func:`launch_to_table`'s form) is its angle:
    kept in either conversion."""
    comp = "u0" in launch or "w0" in launch
    if name in ("speed", "gamma_deg") and comp:
        s, g = _polar_of(float(launch.pop("u0", 0.0)), float(launch.pop("w0", 0.0)))
        launch["speed"] = s
        if g is not None and "gamma_deg" not in launch:  # (a rail keeps its own angle)
            launch["gamma_deg"] = g
    elif name in ("u0", "w0") and not comp and ("speed" in launch or "gamma_deg" in launch):
        s, g = launch.pop("speed", 0.0), launch.pop("gamma_deg", None)
        u0 = w0 = 0.0
        if g is not None and s > 0.0:
            la = Launch.from_speed(speed=s, gamma_deg=g)
            u0, w0 = la.u0, la.w0
        launch["u0"], launch["w0"] = u0, w0


def check_one_launch_form(keys: Iterable[str], what: str) -> None:
    """Refuse keys of both launch-velocity forms together (which one wins would depend on
    their order): ``launch.speed``/``launch.gamma_deg`` with ``launch.u0``/``launch.w0``."""
    keys = list(keys)
    polar = [k for k in keys if k in ("launch.speed", "launch.gamma_deg")]
    cart = [k for k in keys if k in ("launch.u0", "launch.w0")]
    if polar and cart:
        raise InputError(what, f"{polar[0]} and {cart[0]}",
                         "keys of one launch form: speed and gamma_deg, or u0 and w0")


def launch_from_table(t: dict[str, Any], has_table: bool = True) -> Launch:
    """The Launch of a ``[launch]`` table with its defaults filled in.

    Parameters
    ----------
    t : dict
        The table's keys (those of ``SCHEMA["launch"]``), defaults applied.
    has_table : bool, optional
        Whether the case has a ``[launch]`` table at all (for the message when the launch
        velocity is missing).

    Returns
    -------
    Launch
        The validated launch: one velocity form, or a lift-off form (rail, kick, from rest).

    Raises
    ------
    InputError
        Keys of both velocity forms, half of the components, or no launch velocity.
    """
    has_polar = "speed" in t or "gamma_deg" in t
    has_comp = "u0" in t or "w0" in t
    common = {k: t[k] for k in ("t0", "x0", "z0")}
    common.update({k: t[k] for k in LIFTOFF_KEYS if k in t})
    if "kick_deg" in t and not has_polar and not has_comp:
        t = dict(t, speed=0.0)
        has_polar = True
    # (a rail's angle with the components of a start speed along it: the form a rail launch
    # with a speed is written in when speed and angle would not give back its components)
    rail_angle = has_comp and "speed" not in t and "gamma_deg" in t and (
        "rail_length" in t or "rail_release_speed" in t)
    if has_polar and has_comp and not rail_angle:
        given = [k for k in ("speed", "gamma_deg", "u0", "w0") if k in t]
        raise InputError("launch." + "/".join(given), [t[k] for k in given],
                         "either speed (and gamma_deg) or u0 and w0, not both (but a rail's "
                         "gamma_deg with u0 and w0 along it)")
    if has_comp:
        for k in ("u0", "w0"):
            if k not in t:
                raise InputError(f"launch.{k}", MISSING, "u0 and w0 given together (m/s)")
        return Launch(u0=t["u0"], w0=t["w0"], gamma_deg=t["gamma_deg"] if rail_angle else None,
                      **common)
    if "speed" not in t and ("rail_length" in t or "rail_release_speed" in t):
        t = dict(t, speed=0.0)
    if "speed" not in t:
        if not has_table:
            raise InputError("launch", MISSING, "a [launch] table with speed and gamma_deg, "
                             "or u0 and w0 (m/s, deg)")
        raise InputError("launch.speed", MISSING, "speed (0 <= speed <= 1e5 m/s) and gamma_deg, "
                         "or u0 and w0", "the launch velocity must be given")
    return Launch.from_speed(speed=t["speed"], gamma_deg=t.get("gamma_deg"), **common)


def launch_to_table(l: Launch) -> dict[str, Any]:
    """The ``[launch]`` table of a Launch, the inverse of :func:`launch_from_table`: speed and
    gamma_deg where they give back the launch's exact components, else u0 and w0."""
    launch: dict[str, Any] = {"t0": l.t0, "x0": l.x0, "z0": l.z0}
    for k in LIFTOFF_KEYS:
        if getattr(l, k) is not None:
            launch[k] = getattr(l, k)
    if l.speed > 0.0:
        polar = Launch.from_speed(speed=l.speed, gamma_deg=l.gamma_deg)
        if (polar.u0, polar.w0) == (l.u0, l.w0):
            launch.update(speed=l.speed, gamma_deg=l.gamma_deg)
        else:
            launch.update(u0=l.u0, w0=l.w0)
            if l.mode == "rail":  # (the rail's angle: a rail launch needs it)
                launch["gamma_deg"] = l.gamma_deg
    else:
        launch["speed"] = 0.0
        if l.gamma_deg is not None and l.kick_deg is None:
            launch["gamma_deg"] = l.gamma_deg
    return launch
