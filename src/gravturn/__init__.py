"""gravturn: rocket gravity-turn ascent trajectories by analytic power-series methods.

Quick start:

    import gravturn as gt
    case = gt.preset("paper-regular")          # or gt.load_case("vehicle.toml")
    traj = gt.simulate(case, method="III", tol=1e-12)
    traj.status, traj.burnout.u, traj(60.0).z

Methods: ``"III"`` Taylor series in time, ``"I"`` series in the burned-mass fraction tau,
``"II"`` series in the residual-mass fraction mu (all continued step by step), and
``"numeric"`` (scipy DOP853, the reference).  The two-point problem: ``gt.solve``,
``gt.envelope`` (see :mod:`gravturn.tpbvp`); the paper's own formulas: :mod:`gravturn.paper`.
Any start state, forward or backward in time: ``gt.propagate``.  Every method against the
reference: ``gt.compare``.  Derivatives of the end of the flight with respect to case keys:
``gt.sensitivity``.
"""

# (no ``from __future__ import annotations`` here: it would export ``gt.annotations``)
from typing import TYPE_CHECKING

# The public names are imported on first use (PEP 562), so that ``import gravturn`` loads no
# kernel module: the ``gravturn`` command decides how its step loops run (compiled by numba,
# or interpreted for a one-trajectory command) before they are imported (gravturn._jit).  The
# imports below are what a static reader (type checkers, the API docs) sees.
if TYPE_CHECKING:
    from . import errors
    from .caseio import (case_from_dict, case_to_dict, dumps_toml, load_case, loads_case,
                         preset, preset_names)
    from .errors import CaseFileError, GravturnError, InputError, IntegrationError, LaunchError
    from .events import Event, EventRecord
    from .model import Case, Environment, Launch, ScheduleEntry, Stage, Vehicle
    from .simulation import METHODS, propagate, simulate
    from .sweeps import SweepResult, monte_carlo, sweep
    from .reruns import rerun
    from .sensitivities import CovarianceResult, SensitivityResult, covariance, sensitivity
    from .tpbvp import envelope, solve
    from .trajectory import Phase, Segment, State, Status, Trajectory
    # no module is named after a function the package exports (gt.simulate, gt.compare,
    # gt.sweep are functions; their modules are simulation, comparison, sweeps)
    from .comparison import compare
    from .model_error import compare_models

__version__ = "0.1.0"

#: The module of each public name (imported on first use).
_HOME = {
    **dict.fromkeys(("case_from_dict", "case_to_dict", "dumps_toml", "load_case", "loads_case",
                     "preset", "preset_names"), "caseio"),
    **dict.fromkeys(("CaseFileError", "GravturnError", "InputError", "IntegrationError",
                     "LaunchError"), "errors"),
    **dict.fromkeys(("Event", "EventRecord"), "events"),
    **dict.fromkeys(("Case", "Environment", "Launch", "ScheduleEntry", "Stage", "Vehicle"),
                    "model"),
    **dict.fromkeys(("METHODS", "propagate", "simulate"), "simulation"),
    **dict.fromkeys(("SweepResult", "monte_carlo", "sweep"), "sweeps"),
    "rerun": "reruns",
    **dict.fromkeys(("SensitivityResult", "sensitivity", "CovarianceResult", "covariance"),
                    "sensitivities"),
    **dict.fromkeys(("envelope", "solve"), "tpbvp"),
    **dict.fromkeys(("Phase", "Segment", "State", "Status", "Trajectory"), "trajectory"),
    "compare": "comparison",
    "compare_models": "model_error",
}

_PLOTS = ("plot_trajectory", "plot_histories", "plot_simulation", "plot_convergence",
          "plot_envelope", "plot_envelope2", "plot_matching", "plot_solve", "plot_sweep",
          "plot_sensitivity", "plot_covariance")


def __getattr__(name: str):
    """A public name, imported from its module on first use; ``gt.plot_*``: the figures of
    :mod:`gravturn.plots` (matplotlib is an optional extra and never imported by the core); a
    submodule (``gt.sweeps``, ``gt.errors``), imported."""
    import importlib
    import importlib.util
    if name in _HOME:
        value = getattr(importlib.import_module(f".{_HOME[name]}", __name__), name)
    elif name in _PLOTS:
        value = getattr(importlib.import_module(".plots", __name__), name)
    elif not name.startswith("__") and importlib.util.find_spec(f"{__name__}.{name}"):
        return importlib.import_module(f".{name}", __name__)  # a submodule: gt.sweeps, ...
    else:
        raise AttributeError(f"module 'gravturn' has no attribute {name!r}")
    if name not in _PLOTS:
        globals()[name] = value  # later uses find it directly
    return value


def __dir__():
    return sorted(set(globals()) | set(__all__) | set(_PLOTS))


__all__ = [
    "Case", "Environment", "Vehicle", "Launch", "Stage", "ScheduleEntry", "Event", "EventRecord",
    "load_case", "loads_case", "preset", "preset_names", "case_from_dict", "case_to_dict",
    "dumps_toml",
    "simulate", "propagate", "compare", "compare_models", "METHODS", "solve", "envelope", "sweep", "monte_carlo", "SweepResult", "rerun",
    "sensitivity", "SensitivityResult", "covariance", "CovarianceResult",
    "Trajectory", "State", "Segment", "Phase", "Status",
    "errors", "GravturnError", "InputError", "CaseFileError", "LaunchError", "IntegrationError",
    "__version__",
]
