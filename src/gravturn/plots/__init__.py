"""Figures (matplotlib, the optional ``[plot]`` extra; never imported by the core).

Every function accepts ``ax=`` (or ``axes=``) to draw into existing axes and returns the figure.
Importing this package does not import matplotlib: each figure imports pyplot when it draws.
The figures by family: :mod:`~gravturn.plots.flight` (one flight),
:mod:`~gravturn.plots.convergence` (the global series of a comparison),
:mod:`~gravturn.plots.twopoint` (envelopes and solves), :mod:`~gravturn.plots.sweeps` (sweeps
and Monte Carlo runs), :mod:`~gravturn.plots.derivatives` (sensitivities and covariances); what they share: :mod:`~gravturn.plots.units`,
:mod:`~gravturn.plots.titles`, :mod:`~gravturn.plots.canvas`.
"""

# in the order the API page (docs/api.md) lists them: units, saving, then the figures by family
from .units import unit_of, axis_label
from .canvas import FORMATS, DPI, save, close, pyplot
from .convergence import plot_convergence
from .flight import plot_trajectory, plot_histories, plot_simulation
from .twopoint import plot_envelope, plot_envelope2, plot_matching, plot_solve
from .sweeps import SWEEP_QUANTITIES, plot_sweep
from .derivatives import plot_covariance, plot_sensitivity

__all__ = ["plot_sweep", "plot_sensitivity", "plot_covariance", "plot_convergence", "plot_trajectory", "plot_histories",
           "plot_simulation", "plot_envelope", "plot_envelope2", "plot_matching", "plot_solve",
           "save", "close", "pyplot",
           "FORMATS", "DPI", "SWEEP_QUANTITIES", "unit_of", "axis_label"]
