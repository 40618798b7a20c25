"""gravturn compare: every method vs the reference, and the global series honestly."""

import json
import math
from pathlib import Path

import pytest

import gravturn as gt
from gravturn.cli import main
from gravturn.comparison import compare

from vehicles import REGULAR

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


def test_compare_paper_regular():
    res = compare(gt.preset("paper-regular"), tol=1e-12, orders=(5, 10, 20), n_times=6, repeat=1)
    by = {m.method: m for m in res.methods}
    assert set(by) == {"III", "I", "II", "numeric"}
    for m in ("III", "I", "II"):
        assert by[m].status == "burnout" and by[m].end_error <= 1e-10 and by[m].steps > 5
    for g in res.global_series:
        assert g.radius_s == pytest.approx(4.9317, rel=2e-3)
        k_in = max(i for i, t in enumerate(g.times) if t <= 0.5 * g.radius_s)
        col = [row[k_in] for row in g.errors]
        assert col[0] > col[1] > col[2]              # converges with N inside
        last = [row[-1] for row in g.errors]         # diverges at burn-out for every N
        assert all((not math.isfinite(e)) or e > 1.0 for e in last)


def test_compare_other_vehicle_from_rest_skips_tau_mu_global_series():
    res = compare(gt.preset("paper"), orders=(5, 10), n_times=4, repeat=1)
    assert [g.method for g in res.global_series] == ["III"]
    assert any("from rest" in w for w in res.warnings)


def test_compare_cli_json_and_plot(capsys, tmp_path):
    p = tmp_path / "case.toml"
    p.write_text(gt.dumps_toml(gt.case_from_dict(REGULAR["thrust_vector_eps"])))
    png = tmp_path / "conv.png"
    code = main(["compare", str(p), "--orders", "4,8", "--times", "5", "--json", "--plot", str(png)])
    assert code == 0
    d = json.loads(capsys.readouterr().out)
    assert {m["method"] for m in d["methods"]} == {"III", "I", "II", "numeric"}
    assert all(m["end_error"] <= 1e-10 for m in d["methods"] if m["method"] != "numeric")
    assert png.exists() and png.stat().st_size > 10_000


def test_compare_bad_orders(capsys):
    assert main(["compare", "--preset", "paper-regular", "--orders", "a,b"]) == 2
    assert "--orders" in capsys.readouterr().err


# --- issue 13: the global-series claims say what the numbers show; a flight that does not fly --

def test_short_flight_is_not_said_to_be_evaluated_beyond_the_radius():
    """The flight hits the ground at ~0.19 s, well inside the radius (~1.7 s): no warning that
    the series was evaluated beyond it (it said "up to t = 0.1942 s, beyond its radius")."""
    case = gt.preset("paper-regular", ["launch.z0=10", "launch.gamma_deg=-80"])
    res = compare(case, orders=(5, 10), n_times=4, repeat=1)
    assert res.reference.status is gt.Status.GROUND_IMPACT and res.reference.t_end < 0.3
    for g in res.global_series:
        assert max(g.times) - case.launch.t0 <= g.radius_s
    text = res.report() + " ".join(res.warnings)
    assert "beyond" not in text


def test_two_stage_global_series_claim_follows_the_numbers():
    """From rest with a kick the global series about launch is the vertical rise (x = 0): after
    the kick its x error is exactly 1 at every N, which is not "falls with N"."""
    case = gt.load_case(str(EXAMPLES / "two_stage.toml"))
    res = compare(case, orders=(5, 10, 20), n_times=6, repeat=1)
    (g,) = res.global_series
    t_kick = res.reference.info["pitch_over_kick_time"]
    inside = [k for k, t in enumerate(g.times) if t - g.t0 <= g.radius_s]
    after = [k for k in inside if g.times[k] > t_kick]
    assert after and all(row[k] == 1.0 for row in g.errors for k in after)
    claim = g.claim()
    assert "the error falls with N;" not in claim and not claim.endswith("falls with N")
    assert "1 of them only" in claim or "does not fall" in claim
    assert "vertical rise" in claim
    assert "beyond its radius" not in " ".join(res.warnings)


def test_flight_that_ends_at_its_start_is_a_clean_refusal(capsys):
    case = gt.preset("paper-regular", ["launch.gamma_deg=-10"])  # into the ground at t0
    with pytest.raises(gt.InputError, match="ends at its start"):
        compare(case, orders=(5,), n_times=2, repeat=1)
    code = main(["compare", "--preset", "paper-regular", "--set", "launch.gamma_deg=-10"])
    err = capsys.readouterr().err
    assert code == 2 and "ends at its start" in err and len(err.strip().splitlines()) == 1
