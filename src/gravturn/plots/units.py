"""The unit each case key, result field and two-point quantity is drawn in, and the axis labels
that name it (no matplotlib needed)."""

from __future__ import annotations

__all__ = ["unit_of", "axis_label"]

#: The unit of every case key and result field, by its last dotted component (``launch.gamma_deg``
#: -> ``gamma_deg``), as ``(unit shown, factor from SI)``: altitudes and ranges in km.  A key not
#: listed takes the unit its suffix implies (``_deg``, ``_mass``, ``_time``, ``_speed``,
#: ``_length``), else none.
_UNITS: dict[str, tuple[str, float]] = {
    # results
    "x": ("km", 1e-3), "z": ("km", 1e-3), "u": ("m/s", 1.0), "w": ("m/s", 1.0),
    "speed": ("m/s", 1.0), "gamma_deg": ("deg", 1.0), "t": ("s", 1.0), "mass": ("kg", 1.0),
    "x1": ("km", 1e-3), "z1": ("km", 1e-3), "u1": ("m/s", 1.0), "w1": ("m/s", 1.0),
    "v1": ("m/s", 1.0), "gamma1": ("deg", 1.0),
    # environment
    "g": ("m/s\u00b2", 1.0), "rho0": ("kg/m\u00b3", 1.0), "scale_height": ("km", 1e-3),
    # vehicle and stages
    "m0": ("kg", 1.0), "thrust": ("N", 1.0), "mass_flow": ("kg/s", 1.0),
    "propellant_mass": ("kg", 1.0), "area": ("m\u00b2", 1.0), "cd": ("-", 1.0), "cl": ("-", 1.0),
    "alpha_deg": ("deg", 1.0), "eps_deg": ("deg", 1.0), "jettison_mass": ("kg", 1.0),
    "coast_time": ("s", 1.0),
    # launch
    "t0": ("s", 1.0), "x0": ("km", 1e-3), "z0": ("km", 1e-3), "u0": ("m/s", 1.0),
    "w0": ("m/s", 1.0), "rail_length": ("m", 1.0), "rail_release_speed": ("m/s", 1.0),
    "kick_time": ("s", 1.0), "kick_speed": ("m/s", 1.0), "kick_deg": ("deg", 1.0),
    # free parameters of the two-point problem
    "cutoff": ("s", 1.0), "launch_angle": ("deg", 1.0),
}
_SUFFIX_UNITS = (("_deg", ("deg", 1.0)), ("_mass", ("kg", 1.0)), ("_time", ("s", 1.0)),
                 ("_speed", ("m/s", 1.0)), ("_length", ("m", 1.0)), ("_flow", ("kg/s", 1.0)))


def unit_of(key: str) -> tuple[str, float]:
    """The unit a figure shows a case key or result field in, and the factor from SI.

    Parameters
    ----------
    key : str
        A sweep key (``launch.gamma_deg``, ``stage.2.thrust``), a result field (``z``,
        ``speed``) or a two-point quantity (``z1``).

    Returns
    -------
    (str, float)
        The unit (``"deg"``, ``"km"``, ``"-"`` for a dimensionless key, ``""`` if unknown) and
        the factor that converts the SI value to it (1e-3 for km).
    """
    name = str(key).rsplit(".", 1)[-1]
    if name in _UNITS:
        return _UNITS[name]
    for suffix, unit in _SUFFIX_UNITS:
        if name.endswith(suffix):
            return unit
    return ("", 1.0)


def axis_label(key: str, what: str | None = None) -> str:
    """``"launch.gamma_deg [deg]"``: a key (or ``what``) with the unit of :func:`unit_of`."""
    unit = unit_of(key)[0]
    return f"{what or key} [{unit}]" if unit else (what or key)
