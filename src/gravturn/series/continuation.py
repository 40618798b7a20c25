"""Step-by-step continuation of the series solutions (any of methods I, II, III): one import
for the names of the step loop, which lives in seven modules.

One series about the launch point converges only within a small radius (4.9 s for the seed vehicle
started at 50 m/s and 80 deg, against a 140 s burn), so every method is used piecewise: expand
about s_k, choose an order and a step from the tolerance, evaluate at s_k + h, repeat.  Events
(ground impact, speed zero, apogee, altitude and flight-path-angle crossings) are sign changes of
event functions on each step's polynomial, terminal or recorded.  Radius estimates of the
segments are made from the stored coefficients when asked for (:mod:`gravturn.series.radius`).

- :mod:`gravturn.series.job`: the method and status codes, the ``job`` vector
  (:func:`make_job`) and :func:`order_for_tol`;
- :mod:`gravturn.series.kernels`: the compiled coefficient kernels the step loops call
  (:func:`kernel_address`, generated from :mod:`gravturn.series.formulations`);
- :mod:`gravturn.series.event_location`: event types, the event table
  (:func:`linearize_events`), event functions, crossings and their location;
- :mod:`gravturn.series.stepping`: one step, the step loop :func:`propagate`,
  :func:`summed_error`, :func:`burnout_physical`;
- :mod:`gravturn.series.layer_switch`: the layers of the standard atmosphere switched in the
  step loop (:func:`set_layer`);
- :mod:`gravturn.series.lanes`: ``LANES`` trajectories in lock step
  (:func:`propagate_lanes`);
- :mod:`gravturn.series.batch`: the sweep kernels :func:`propagate_batch` and
  :func:`propagate_rows`.

``import gravturn.series.continuation as cont`` reaches every public name of the seven.
"""

from __future__ import annotations

from . import batch, event_location, job, kernels, lanes, layer_switch, stepping
from .batch import *  # noqa: F401,F403
from .layer_switch import *  # noqa: F401,F403
from .event_location import *  # noqa: F401,F403
from .job import *  # noqa: F401,F403
from .kernels import *  # noqa: F401,F403
from .lanes import *  # noqa: F401,F403
from .stepping import *  # noqa: F401,F403

__all__ = [*job.__all__, *kernels.__all__, *event_location.__all__, *stepping.__all__,
           *(n for n in lanes.__all__ if n != "LANES"), *batch.__all__, *layer_switch.__all__]

