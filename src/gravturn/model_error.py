"""The cost of the paper's model: one case flown flat, round, and round and rotating, in the
exponential and in the standard atmosphere, and the burn-out differences
(:func:`compare_models`, ``gravturn compare CASE --model``)."""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

from .errors import InputError, LaunchError
from .methods import ROUND_METHODS
from .model import Case, Environment
from .simulation import check_max_steps, check_method, check_tol, simulate
from .trajectory import Recipe, State

__all__ = ["compare_models", "ModelComparison", "ModelRun", "OMEGA_EARTH", "MODELS"]

#: The earth's sidereal rotation rate, rad/s: the rotating model's rate for a case without one.
OMEGA_EARTH = 7.2921159e-5
#: The models flown, in order: the paper's flat earth, a round one, a round and rotating one,
#: in the case's exponential atmosphere, then the same three in the standard atmosphere.
MODELS = ("flat", "round", "round, rotating", "flat, us76", "round, us76",
          "round, rotating, us76")
#: The burn-out quantities compared, with their units.
QUANTITIES = (("x", "m"), ("z", "m"), ("u", "m/s"), ("w", "m/s"), ("speed", "m/s"),
              ("gamma_deg", "deg"))


@dataclass(frozen=True)
class ModelRun:
    """One model's flight of the case: its ``model`` (one of :data:`MODELS`), the case flown,
    its status code and its burn-out (or end) ``state``; ``note`` says why it was not flown
    (the lift-off form a round earth does not model), and ``state`` is then None."""

    model: str
    case: Case | None
    status: str
    state: State | None
    note: str = ""

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: model, status, the state (None if not flown) and the note."""
        return {"model": self.model, "status": self.status,
                "state": None if self.state is None else self.state.to_dict(),
                "note": self.note}


@dataclass(frozen=True)
class ModelComparison:
    """Outcome of :func:`compare_models`: one :class:`ModelRun` a model, flat first."""

    case: Case
    method: str
    tol: float
    runs: tuple[ModelRun, ...]
    call: Recipe | None = None

    @property
    def baseline(self) -> ModelRun:
        """The run the others are compared with: the first model flown (the paper's flat
        earth in the case's exponential atmosphere; the flat earth in the standard one for a
        case that gives it)."""
        return next((r for r in self.runs if r.state is not None), self.runs[0])

    def differences(self) -> dict[str, dict[str, float]]:
        """The burn-out difference of each flown model from the :attr:`baseline`'s, by
        quantity (``x``, ``z``, ``u``, ``w``, ``speed``, ``gamma_deg``)."""
        base = self.baseline
        if base.state is None:
            return {}
        return {r.model: {q: float(getattr(r.state, q) - getattr(base.state, q))
                          for q, _ in QUANTITIES}
                for r in self.runs if r.state is not None and r is not base}

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready dict (made by :func:`compare_models`: its head says how, and
        :func:`gravturn.rerun` compares again from it)."""
        body = {"case": self.case.name, "method": self.method, "tol": self.tol,
                "runs": [r.to_dict() for r in self.runs], "differences": self.differences()}
        return body if self.call is None else self.call.document(self.case, body)

    def report(self) -> str:
        """The burn-out state of each model and its difference from the flat earth's."""
        lines = [f"gravturn compare --model: {self.case.display_name}  (method {self.method}, "
                 f"tol {self.tol:g})", "",
                 "  model                  status     " +
                 "".join(f"{q:>14s}" for q, _ in QUANTITIES),
                 "  " + " " * 34 + "".join(f"{'(' + u + ')':>14s}" for _, u in QUANTITIES)]
        for r in self.runs:
            cells = ("".join(f"{getattr(r.state, q):14.3f}" for q, _ in QUANTITIES)
                     if r.state is not None else f"  not flown: {r.note}")
            lines.append(f"  {r.model:22s} {r.status:10s} {cells}")
        diffs = self.differences()
        if diffs:
            base = self.baseline.model
            lines += ["", "Difference from the flat earth (model - flat: what the flat model misses)"
                      if base == "flat" else f"Difference from the {base} model"]
            for model, d in diffs.items():
                lines.append(f"  {model:33s}" + "".join(f"{d[q]:+14.3f}" for q, _ in QUANTITIES))
        return "\n".join(lines)


def model_cases(case: Case) -> tuple[tuple[str, Environment | str], ...]:
    """The environment of each model of :data:`MODELS` for ``case``: the flat earth (``g`` the
    case's, or ``mu/radius^2`` for a round case), the round earth (the case's ``mu`` and
    ``radius``), the rotating one (the case's rate, or :data:`OMEGA_EARTH`), each in the
    case's exponential atmosphere and in the standard one; for a case in the standard
    atmosphere, the reason in place of the exponential ones' environments."""
    e = case.environment
    g = e.g if not e.round else e.mu / e.radius ** 2
    rate = e.rotation_rate if e.rotation_rate != 0.0 else OMEGA_EARTH
    earths = (dict(g=g), dict(earth="round", mu=e.mu, radius=e.radius),
              dict(earth="round", mu=e.mu, radius=e.radius, rotation_rate=rate))
    airs: list[dict | str] = [dict(rho0=e.rho0, scale_height=e.scale_height, p0=e.p0)
                              if not e.us76 else
                              "the case gives the standard atmosphere, no rho0 and "
                              "scale_height", dict(atmosphere="us76")]
    out: list[tuple[str, Environment | str]] = []
    for air in airs:
        for earth in earths:
            out.append((MODELS[len(out)], air if isinstance(air, str) else
                        Environment(**earth, **air)))
    return tuple(out)


def _run(model: str, case: Case, env: Environment | str, method: str, tol: float,
         max_steps: int) -> ModelRun:
    if isinstance(env, str):
        return ModelRun(model, None, "-", None, env)
    try:
        flown = replace(case, environment=env)
    except InputError as err:  # a case the model's environment refuses
        return ModelRun(model, None, "-", None, err.reason or str(err))
    try:
        traj = simulate(flown, method, tol=tol, max_steps=max_steps)
    except LaunchError as err:  # e.g. no direction from rest balances that model's gravity
        return ModelRun(model, None, "-", None, err.reason or str(err))
    state = traj.burnout if traj.burnout is not None else traj.end
    return ModelRun(model, flown, traj.status.code, state)


def compare_models(case: Case, *, method: str = "III", tol: float = 1e-12,
                   max_steps: int = 100_000) -> ModelComparison:
    """Fly ``case`` on the flat earth, a round one and a round, rotating one, in the case's
    exponential atmosphere and in the standard one (the same vehicle, exit areas included,
    and launch; eastward rotation, ``rotation_rate`` the case's or the earth's) and compare
    the burn-out states with the flat earth's: what the paper's model costs on it.

    Parameters
    ----------
    case : Case
    method : {"III", "numeric"}
        The method of every flight (methods I and II fly the flat earth only).
    tol : float
        Tolerance of every flight.
    max_steps : int
        Step budget of each flight.

    Returns
    -------
    ModelComparison
        A model the case cannot be flown in (the exponential atmosphere of a case that gives
        the standard one; a start from rest that no direction balances in that model's
        gravity and thrust acting) is listed as not flown, with the reason.
    """
    if not isinstance(case, Case):
        raise InputError("case", type(case).__name__, "a gravturn.Case")
    if method not in ROUND_METHODS:
        raise InputError("method", method, " or ".join(f'"{m}"' for m in ROUND_METHODS) +
                         " (the methods that fly a round earth)")
    method, tol, max_steps = check_method(method), check_tol(tol), check_max_steps(max_steps)
    runs = tuple(_run(model, case, env, method, tol, max_steps)
                 for model, env in model_cases(case))
    call = Recipe("gravturn.compare_models", (("method", method), ("tol", float(tol)),
                                              ("max_steps", int(max_steps))))
    return ModelComparison(case, method, tol, runs, call)

