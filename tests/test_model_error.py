"""gt.compare_models and `gravturn compare --model`: one case flown flat, round, and round and
rotating; the burn-out differences, the JSON document and its re-run."""

from __future__ import annotations

import dataclasses
import json

import pytest

import gravturn as gt
from gravturn.cli import main
from gravturn.errors import InputError
from gravturn.model_error import MODELS, OMEGA_EARTH


def test_compare_models_flies_each_model():
    case = gt.preset("paper-regular")
    res = gt.compare_models(case)
    assert [r.model for r in res.runs] == list(MODELS)
    flat, still, rot = res.runs[:3]
    assert flat.state == gt.simulate(case).burnout  # the case itself, unchanged
    assert still.case.environment.round and still.case.environment.rotation_rate == 0.0
    assert rot.case.environment.rotation_rate == OMEGA_EARTH
    for r in (still, rot):
        assert r.state == gt.simulate(r.case).burnout and r.status == "burnout"
    d = res.differences()
    assert d["round"]["z"] == pytest.approx(still.state.z - flat.state.z, rel=1e-15)
    assert d["round, rotating"]["w"] > d["round"]["w"] > 0.0  # both lift the burn-out
    text = res.report()
    assert "Difference from the flat earth" in text and "round, rotating" in text


def test_compare_models_names_what_it_cannot_fly():
    paper = gt.preset("paper")  # from rest: every model flown
    res = gt.compare_models(paper)
    assert all(r.state is not None for r in res.runs) and set(res.differences()) == \
        set(MODELS[1:])
    res = gt.compare_models(dataclasses.replace(paper, environment=gt.Environment(
        atmosphere="us76")))  # no exponential atmosphere to fly
    assert [r.state for r in res.runs[:3]] == [None] * 3
    assert "standard atmosphere" in res.runs[0].note and all(r.state for r in res.runs[3:])
    with pytest.raises(InputError, match="method"):
        gt.compare_models(gt.preset("paper-regular"), method="I")


def test_compare_model_cli_json_reruns(capsys):
    assert main(["compare", "--preset", "paper-regular", "--model", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["kind"] == "gravturn.compare_models"
    again = gt.rerun(doc)
    assert again.to_dict()["differences"] == doc["differences"]
    assert main(["compare", "--preset", "paper-regular", "--model"]) == 0
    assert "round, rotating" in capsys.readouterr().out
    assert main(["compare", "--preset", "paper-regular", "--model", "--plot", "x.png"]) == 2


def test_the_two_point_problem_refuses_a_round_earth():
    import dataclasses
    case = gt.compare_models(gt.preset("paper-regular")).runs[1].case
    assert dataclasses.replace(case).environment.round
    with pytest.raises(InputError) as ei:  # its matching pairings: the shooting one is "III"
        gt.solve(case, "z1=80000", "launch_angle=70:89", pair="III+II")
    assert ei.value.field == "pair"


def test_compare_models_flies_the_standard_atmosphere_too():
    """The three earths again in the standard atmosphere; a case that gives the standard
    atmosphere has no exponential one to fly, and is compared with its own flat flight."""
    import dataclasses
    case = gt.preset("paper-regular")
    res = gt.compare_models(case)
    us = {r.model: r for r in res.runs[3:]}
    assert list(us) == ["flat, us76", "round, us76", "round, rotating, us76"]
    for r in us.values():
        assert r.case.environment.us76 and r.state == gt.simulate(r.case).burnout
    assert not us["flat, us76"].case.environment.round
    assert us["round, rotating, us76"].case.environment.rotation_rate == OMEGA_EARTH
    own = dataclasses.replace(case, environment=gt.Environment(atmosphere="us76"))
    res2 = gt.compare_models(own)
    assert [r.state is None for r in res2.runs] == [True] * 3 + [False] * 3
    assert "standard atmosphere" in res2.runs[0].note
    assert res2.baseline.model == "flat, us76"
    d = res2.differences()
    assert set(d) == {"round, us76", "round, rotating, us76"}
    assert d["round, us76"]["z"] == pytest.approx(
        res2.runs[4].state.z - res2.runs[3].state.z, rel=1e-15)
    assert "Difference from the flat, us76 model" in res2.report()
