"""Monte Carlo dispersions: the dispersion specs of sweep keys normalised, the samples drawn
from them, and :func:`monte_carlo`, a sweep over those samples."""

from __future__ import annotations

import math
import os
from typing import Any, Mapping, Sequence

import numpy as np

from .. import _checks
from ..caseio import case_to_dict, launch_form, stage_table
from ..errors import InputError
from ..model import Case
from .driver import run_points
from .points import build_points, check_key, check_memory
from .result import SweepResult
from .settings import RunSettings, check_seed

__all__ = ["monte_carlo", "parse_dispersion", "dispersion_pairs", "normalised_dispersions",
           "nominal_value", "draw"]


def nominal_value(base: dict[str, Any], key: str) -> float | None:
    """The nominal value of the sweep key ``key`` in the case dict ``base`` (the centre of a
    normal dispersion without a mean), or None when the case has no number there."""
    section, name = key.rsplit(".", 1)
    if section == "launch" and name in ("speed", "gamma_deg", "u0", "w0"):
        launch = dict(base.get("launch", {}))
        launch_form(launch, name)  # the nominal in the form asked for, whatever the case's
        v = launch.get(name)
        return float(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else None
    if section.startswith("stage."):
        t = stage_table(base, section, name, key, key)
    else:
        t = base.get(section, {})
    v = t.get(name)
    return float(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else None


def parse_dispersion(key: str, spec: Any, nominal: float | None) -> dict[str, Any]:
    """Normalise a dispersion spec: ``("normal", sigma)`` (about the nominal value),
    ``("normal", mean, sigma)``, ``("uniform", low, high)``, the same as a dict
    (``{"dist": "normal", "sigma": 0.5}``), or the CLI text ``normal:0.5`` /
    ``normal:85:0.5`` / ``uniform:84:86``."""
    field_ = f"dispersion of {key}"
    if isinstance(spec, str):
        from ..cli_values import dispersion_from_text
        spec = dispersion_from_text(spec, field_)
    if isinstance(spec, Mapping):
        d = dict(spec)
    elif isinstance(spec, (tuple, list)) and spec and isinstance(spec[0], str):
        kind, nums = spec[0], list(spec[1:])
        if kind not in ("normal", "uniform"):
            raise InputError(f"{field_}: dist", kind, '"normal" or "uniform"')
        if kind == "normal" and len(nums) == 1:
            d = {"dist": "normal", "sigma": nums[0]}
        elif kind == "normal" and len(nums) == 2:
            d = {"dist": "normal", "mean": nums[0], "sigma": nums[1]}
        elif kind == "uniform" and len(nums) == 2:
            d = {"dist": "uniform", "low": nums[0], "high": nums[1]}
        else:
            raise InputError(field_, spec, "(\"normal\", sigma), (\"normal\", mean, sigma) or "
                             "(\"uniform\", low, high)")
    else:
        raise InputError(field_, spec, "(\"normal\", sigma), (\"normal\", mean, sigma) or "
                         "(\"uniform\", low, high)")
    dist = d.get("dist")
    allowed = {"normal": {"dist", "mean", "sigma"}, "uniform": {"dist", "low", "high"}}
    if dist not in allowed:
        raise InputError(f"{field_}: dist", dist, '"normal" or "uniform"')
    extra = set(d) - allowed[dist]
    if extra:
        raise InputError(f"{field_}: {sorted(extra)[0]}", d[sorted(extra)[0]],
                         "keys " + ", ".join(sorted(allowed[dist])))

    def num(name: str) -> float:
        return _checks.real(f"{field_}: {name}", d.get(name), allowed="a finite number") + 0.0
    if dist == "normal":
        if "mean" not in d:
            if nominal is None:
                raise InputError(f"{field_}: mean", None,
                                 "a mean: the case gives no value for this key (a key of "
                                 "another model, e.g. environment.mu on a flat earth, or one "
                                 "this case does not use)")
            d["mean"] = nominal
        mean, sigma = num("mean"), num("sigma")
        if sigma < 0:
            raise InputError(f"{field_}: sigma", sigma, "sigma >= 0")
        return {"dist": "normal", "mean": mean, "sigma": sigma}
    lo, hi = num("low"), num("high")
    if not lo <= hi:
        raise InputError(f"{field_}: low/high", [lo, hi], "low <= high")
    if not math.isfinite(hi - lo):
        raise InputError(f"{field_}: low/high", [lo, hi],
                         "a finite width high - low (numpy cannot sample a wider interval)")
    return {"dist": "uniform", "low": lo, "high": hi}


def normalised_dispersions(base: dict[str, Any], dispersions: Any) -> dict[str, dict]:
    """The dispersions of ``dispersions`` (a mapping or pairs, :func:`dispersion_pairs`) each
    key checked against the case dict ``base`` and normalised (:func:`parse_dispersion`),
    in the order given."""
    specs = {}
    for k, spec in dispersion_pairs(dispersions):
        check_key(k, base)
        specs[k] = parse_dispersion(k, spec, nominal_value(base, k))
    return specs


def dispersion_pairs(dispersions: Any) -> list[tuple[str, Any]]:
    """The (key, spec) pairs of a mapping or of a sequence of pairs (the order and repeats of
    a command line); a key given twice is refused, as a repeated ``--param`` is."""
    shape = 'a non-empty mapping {"section.key": spec} or a sequence of (key, spec) pairs'
    if isinstance(dispersions, Mapping):
        pairs = list(dispersions.items())
    elif isinstance(dispersions, (list, tuple)) and \
            all(isinstance(p, (list, tuple)) and len(p) == 2 for p in dispersions):
        pairs = [(k, spec) for k, spec in dispersions]
    else:
        raise InputError("dispersions", type(dispersions).__name__, shape)
    if not pairs:
        raise InputError("dispersions", "empty", shape)
    seen = set()
    for k, _ in pairs:
        if isinstance(k, str) and k in seen:
            raise InputError("dispersions", k, "each key once", "a repeated key")
        if isinstance(k, str):
            seen.add(k)
    return pairs


def monte_carlo(case: Case, dispersions: Mapping[str, Any] | Sequence[tuple[str, Any]], *,
                samples: int, seed: int = 0,
                tol: float = 1e-12, method: str = "III", max_steps: int = 100_000,
                workers: int | None = None, chunk_size: int | None = None,
                progress: bool | None = None, client: Any = None,
                resume_dir: str | os.PathLike | None = None, invalid: str = "mark",
                retries: int = 2) -> SweepResult:
    """A sweep over sampled dispersions (Monte Carlo).

    Parameters
    ----------
    dispersions : mapping of str to spec, or sequence of (str, spec) pairs
        ``{"vehicle.thrust": ("normal", 2000.0), "launch.gamma_deg": ("uniform", 84, 86)}``;
        a normal spec without a mean is centred on the case's nominal value
        (see :func:`parse_dispersion`).  As pairs (e.g. the ``--disperse`` options in the
        order given) a key given twice is refused.
    samples : int
        Number of points.
    seed : int, default 0
        Seed of :func:`numpy.random.default_rng`, ``0 <= seed < 2**63``; the same seed gives
        the same points (the CLI's ``--seed`` has the same default).  Keys are sampled in
        the order given.
    invalid : {"mark", "raise"}
        A sample the case validation rejects (a negative drag coefficient from a wide normal,
        say) is marked ``"invalid_input"`` by default and left out of the statistics.

    Other Parameters
    ----------------
    tol, method, max_steps, workers, chunk_size, progress, client, resume_dir, retries
        As in :func:`gravturn.sweep`; checked into one
        :class:`~gravturn.sweeps.settings.RunSettings`.

    Returns
    -------
    SweepResult
        One row per sample; ``result.summary()`` gives the statistics.
    """
    run = RunSettings(method=method, tol=tol, max_steps=max_steps, workers=workers,
                      chunk_size=chunk_size, invalid=invalid, retries=retries,
                      progress=progress, client=client, resume_dir=resume_dir).checked(case)
    samples = _checks.integer("samples", samples, 1, 2**62, allowed="an integer >= 1")
    check_seed(seed)
    check_memory("samples", int(samples), len(dispersion_pairs(dispersions)))
    base = case_to_dict(case)
    specs = normalised_dispersions(base, dispersions)
    pts = build_points(draw(specs, int(samples), int(seed)), False, base)
    return run_points(case, pts, run, dispersions=specs, seed=int(seed))


def draw(specs: Mapping[str, Mapping[str, Any]], samples: int, seed: int) -> dict[str, np.ndarray]:
    """``samples`` values of each key of ``specs`` (normalised by :func:`parse_dispersion`),
    drawn by :func:`numpy.random.default_rng` of ``seed`` key after key, in their order."""
    rng = np.random.default_rng(seed)
    cols = {}
    for k, s in specs.items():
        if s["dist"] == "normal":
            cols[k] = rng.normal(s["mean"], s["sigma"], samples)
        else:
            cols[k] = rng.uniform(s["low"], s["high"], samples)
    return cols
