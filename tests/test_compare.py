"""gravturn compare: every method vs the reference, and the global series honestly."""

import json
import math

import pytest

import gravturn as gt
from gravturn.cli import main
from gravturn.compare import compare

from vehicles import REGULAR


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
