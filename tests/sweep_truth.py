"""What a sweep point must equal: its own gt.simulate (shared by the sweep tests)."""

import math

import gravturn as gt
import gravturn.sweeps as sw
from gravturn.sweeps import chain, chunk


def sweep_message(tr):
    """simulate's message of a point as a sweep carries it: the stop message (none at
    burn-out), then the warnings, each as ``warning: ...``."""
    message = "" if tr.status is gt.Status.BURNOUT else tr.message
    if tr.warnings:
        w = "; ".join(f"warning: {x}" for x in tr.warnings)
        message = f"{message}; {w}" if message else w
    return message


def spy_paths(monkeypatch):
    """Counts of the chains flown and of the points run through simulate one by one."""
    seen = {"chains": 0, "general": 0}
    fly, general = chain.fly_chain, chunk._ChunkRun.general

    def flown(*a, **k):
        seen["chains"] += 1
        return fly(*a, **k)

    def one(self, i):
        seen["general"] += 1
        return general(self, i)
    monkeypatch.setattr(chunk, "fly_chain", flown)
    monkeypatch.setattr(chunk._ChunkRun, "general", one)
    return seen


def same_point(res, i, tr):
    """Point ``i`` of the sweep ``res`` is the trajectory ``tr``: end state, steps, error
    estimate (NaN where simulate has none: the numeric method), status and message, to the
    bit."""
    e = tr.end
    want = {"t": e.t, "x": e.x, "z": e.z, "u": e.u, "w": e.w, "mass": e.mass,
            "n_steps": tr.n_steps}
    for k, v in want.items():
        assert getattr(res, k)[i] == v, (i, k, getattr(res, k)[i], v)
    est = tr.error_estimate
    if est is None:
        assert math.isnan(res.error_estimate[i]), i
    else:
        assert res.error_estimate[i] == est, (i, res.error_estimate[i], est)
    assert res.status[i] == tr.status.code, i
    assert res.messages.get(i, "") == sweep_message(tr), i


def equals_simulate(res, case, method, tol, max_steps=100_000):
    """Every point of ``res`` is its own simulate (:func:`same_point`); the points simulate
    refuses are invalid with its words."""
    for i in range(res.inputs.shape[0]):
        try:
            tr = gt.simulate(sw.point_case(case, res.names, res.inputs[i]), method, tol=tol,
                             max_steps=max_steps)
        except gt.InputError as e:
            assert str(res.status[i]) == "invalid_input" and str(e) in res.messages[i], i
            continue
        same_point(res, i, tr)


def count_cases(monkeypatch):
    """A list that grows by one for every case a chunk builds from a dict."""
    calls = []
    real = chunk.case_from_dict

    def counted(d, *a, **k):
        calls.append(1)
        return real(d, *a, **k)
    monkeypatch.setattr(chunk, "case_from_dict", counted)
    return calls
