"""The equation engine: the equations of motion written once, as expressions, and every
coefficient kernel generated from them.

Layers, bottom up (none imports a model, trajectory, event or flight module, nor anything else
of gravturn: an import-linter contract):

- :mod:`.expr`: expressions over the state variables, the independent variable and named
  runtime parameters (``+ - * /``, integer and real powers, ``exp``, ``sqrt``, ``sin``,
  ``cos``), with structural sharing of equal subexpressions, and their values in Python
  (``evaluate``, and ``evaluator``: straight-line code generated once for many
  expressions, the event functions' and the orbit rows' Python forms);
- :mod:`.taylor`: the decomposition of a system ``y' = f(t, y; p)`` into elementary operations
  (one per distinct subexpression, as in Jorba and Zou's ``taylor`` and heyoka) and the
  recurrences of their normalised Taylor coefficients at any order (automatic differentiation
  of power series), in plain Python too (the reference back end, and with mpmath the exact
  one);
- :mod:`.irbuild`, :mod:`.unrolled`, :mod:`.looped`, :mod:`.compact`: that program as LLVM
  IR -- unrolled at one order (scalar or 8 lanes), with the order a loop, or with the order a
  loop and the operations a table (for systems of thousands of operations);
- :mod:`.llvm`: compiled by llvmlite (installed with numba) into machine code in a few tenths
  of a second, kept in a disk cache behind its sha256, with every parameter given at run time.
- :mod:`.folding`, :mod:`.derivatives`, :mod:`.variational`: symbolic derivatives of the
  expressions (built small: zeros, ones and constants folded) and the system augmented with
  its first-order variational equations, ``S_j' = (df/dy) S_j + df/dq_j``, from the one
  definition of the equations (the second derivatives' and the numeric reference's);
- :mod:`.columns`: the column kernel, the state and a run-time number of tangent columns each
  along its own parameter seeds, four at a time as vector lanes (the first derivatives of
  :func:`gravturn.sensitivity`).

The equations of gravturn's methods are written with it in :mod:`gravturn.series.formulations`;
:mod:`gravturn.series.kernels` compiles them for the step loops.
"""
