"""The equation engine: the equations of motion written once, as expressions, and every kernel
generated from them.

Layers, bottom up (none imports a model, trajectory, event or flight module):

- :mod:`.expr`: expressions over the state variables, the independent variable and named
  runtime parameters (``+ - * /``, integer and real powers, ``exp``, ``sqrt``), with
  structural sharing of equal subexpressions;
- :mod:`.taylor`: the decomposition of a system ``y' = f(t, y; p)`` into elementary operations
  (one per distinct subexpression, as in Jorba and Zou's ``taylor`` and heyoka) and the
  recurrences of their normalised Taylor coefficients at any order (automatic differentiation
  of power series), as a program of plain steps that every back end reads;
- :mod:`.llvm`: that program as LLVM IR, compiled by llvmlite (installed with numba) into
  machine code in a few tens of milliseconds, with the order and every parameter given at run
  time.

Status (see the closing notes of issue 14): this layer generates the Taylor coefficients of
method III's equations, checked against a symbolic re-derivation and against the hand-written
recurrences; the step loop, events and sweeps do not use it yet.
"""
