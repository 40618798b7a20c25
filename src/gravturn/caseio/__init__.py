"""Case files (TOML), built-in presets and ``--set`` overrides.

A case file has three tables, SI units, angles in degrees::

    [environment]
    g = 9.81
    rho0 = 1.225          # kg/m^3 at the launch altitude z0
    scale_height = 2.6e4  # m
    [vehicle]
    m0 = 7.77e5
    thrust = 1.555e7
    mass_flow = 2.029e3
    propellant_mass = 2.841e5
    area = 37.6
    cd = 0.15
    cl = 0.10
    alpha_deg = 2.0
    eps_deg = 0.0
    [launch]
    t0 = 0.0
    x0 = 0.0
    z0 = 0.0
    speed = 50.0          # m/s; alternatively u0 and w0
    gamma_deg = 80.0      # flight path angle at t0

An optional top-level ``name`` (a string) labels the case; :func:`dumps_toml` escapes its control
characters, so any name round-trips.  Unknown tables or keys are errors.  A case file is a regular
file of at most 1 MiB (:data:`MAX_CASE_BYTES`); errors name stage keys as ``--set`` and sweeps
do (``stage.2.mass_flow``, ``stage.1.schedule.2.t``).
Missing keys take the defaults listed in :data:`SCHEMA` (``None`` marks a required key).

The earth (``[environment]``): ``earth = "flat"`` (default, uniform ``g``) or ``"round"``
(gravity ``mu / r^2`` with ``mu`` and ``radius``; ``g`` refused there) turning at
``rotation_rate`` (rad/s, round only; positive: the surface moves downrange, eastward).

Lift-off (``[launch]``): ``rail_length`` or ``rail_release_speed`` with ``gamma_deg`` for a launch
rail (a start speed along it as ``speed``, or as ``u0`` and ``w0`` with the rail's ``gamma_deg``:
the form a written case takes where speed and angle would not give back its components);
``kick_time`` or ``kick_speed`` with ``kick_deg`` for a vertical rise from rest and a pitch-over
kick; ``speed = 0`` without ``gamma_deg`` for the analytic start from rest at gamma*.

Several stages replace ``[vehicle]`` by ``[[stage]]`` tables (the vehicle keys, ``m0`` optional
after the first, plus ``jettison_mass``, ``coast_time`` and ``[[stage.schedule]]`` entries with
``t`` (s after ignition) and any of ``thrust``, ``mass_flow``, ``alpha_deg``, ``eps_deg``).
A stage's ``interpolate = "linear"`` makes its schedule piecewise-linear (default ``"step"``);
``pitch = [[t, deg], ...]`` is a pitch program of ``pitch_angle`` (``"alpha_deg"``, the
default, or ``"eps_deg"``): knots of that angle (see :class:`gravturn.Stage`).

Events (:class:`gravturn.Event`) to locate on every flight of the case are ``[[event]]`` tables
with ``kind`` (required: apogee, altitude, vertical_speed, path_angle) and any of ``value``,
``direction`` (both, rising, falling), ``terminal`` (true/false) and ``name``; errors name them
``event.N.key``::

    [[event]]
    kind = "altitude"
    value = 10000.0
    terminal = true

The package's modules: :mod:`~gravturn.caseio.schema` (the keys and their defaults),
:mod:`~gravturn.caseio.read` (files, text and presets), :mod:`~gravturn.caseio.overrides`
(``--set``), :mod:`~gravturn.caseio.launch` (the launch table's velocity forms),
:mod:`~gravturn.caseio.build` (a raw dict validated into a Case) and
:mod:`~gravturn.caseio.write` (a case written back as a dict or TOML).
"""

from __future__ import annotations

from .build import case_from_dict
from .launch import LAUNCH_FORMS, check_one_launch_form, launch_form
from .overrides import apply_overrides, parse_override, stage_table
from .read import MAX_CASE_BYTES, load_case, loads_case, preset, preset_names
from .schema import COAST_KEYS, EVENT_KEYS, REQUIRED, SCHEDULE_KEYS, SCHEMA, STAGE_KEYS
from .write import case_to_dict, dumps_toml

__all__ = ["load_case", "preset", "case_from_dict", "case_to_dict", "dumps_toml",
           "apply_overrides", "parse_override", "stage_table", "SCHEMA", "preset_names"]
