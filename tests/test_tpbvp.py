"""The two-point boundary-value problem: feasibility, solutions, envelope, the paper's recipe."""

import copy
import json
import math

import numpy as np
import pytest

import gravturn as gt
from gravturn import tpbvp
from gravturn.cli import main
from gravturn.tpbvp import TPBVPStatus
from gravturn.tpbvp import solver as tsolver
from gravturn.tpbvp.burnout_map import BurnoutMap
from gravturn.tpbvp.matching import Match, match
from gravturn.tpbvp.problem import Target

import truth
from vehicles import REGULAR, SOUNDING

# docs/theory.md (the two-point problem): |v1| <= 4859.6 m/s for the paper's vehicle (rocket equation + gravity)
PAPER_BOUND = 4859.6
# with alpha or eps free over a range containing alpha + eps = 0, cos(alpha+eps) -> 1:
# ideal delta-v 3488.09 m/s (vectors.json dv_ideal) + g t1 = 9.81 * 140.0197 m/s
PAPER_BOUND_FREE_ATTITUDE = 3488.0898324325794 + 9.81 * 140.01971414489896


def _rail_case(release=30.0, gamma=80.0):
    d = truth.case_dict(alpha_deg=2.0, speed=0.0, gamma_deg=gamma)
    d["launch"]["rail_release_speed"] = release
    return d


def _truth_burnout(d):
    """Independent integration (tests/truth.py) of a regular or rail launch to burn-out."""
    la = d["launch"]
    if "rail_release_speed" not in la:
        return truth.integrate(d)[1]
    env, veh = d["environment"], d["vehicle"]
    g = la["gamma_deg"]
    f_rail = truth.arc_rhs(env, veh, 0.0, veh["m0"], 0.0, rail_gamma_deg=g)

    def rel(t, y):
        return math.hypot(y[2], y[3]) - la["rail_release_speed"]
    rel.terminal = True
    rel.direction = 1
    s1 = truth.solve(f_rail, 0.0, [0.0, 0.0, 0.0, 0.0], truth.burn_time(d), events=[rel])
    s2 = truth.solve(truth.arc_rhs(env, veh, 0.0, veh["m0"], 0.0), s1.t_events[0][0],
                     s1.y_events[0][0], truth.burn_time(d))
    return s2.y[:, -1]


# ---------------------------------------------------------------- the paper's headline case

@pytest.mark.parametrize("free", ["cutoff", "launch_angle=76:89", "kick_deg=0:30",
                                  "alpha_deg=-5:5", "eps_deg=-5:5"])
def test_paper_target_is_infeasible_for_every_free_parameter(free, capsys):
    res = tpbvp.solve(gt.preset("paper"), "u1=5350", free)
    assert res.status is TPBVPStatus.INFEASIBLE and not res.solutions
    bound = PAPER_BOUND_FREE_ATTITUDE if free.startswith(("alpha", "eps")) else PAPER_BOUND
    assert res.bound["max_abs"] == pytest.approx(bound, abs=0.05)
    assert res.verdict.startswith("infeasible: u1 = 5350 m/s exceeds")
    code = main(["solve", "--preset", "paper", "--target", "u1=5350", "--free", free, "--json"])
    d = json.loads(capsys.readouterr().out)
    assert code == 4
    assert d["status"] == "infeasible" and d["solutions"] == []
    assert d["bound"]["max_abs"] == pytest.approx(bound, abs=0.05)
    assert "envelope" in d


def test_paper_target_infeasible_with_rail_too():
    res = tpbvp.solve(gt.case_from_dict(_rail_case()), "u1=5350", "launch_angle=76:89")
    assert res.status is TPBVPStatus.INFEASIBLE
    # (shared design notes): the best above-ground forward burn-out velocity is ~2.39 km/s near 80.4 deg
    assert res.envelope.max == pytest.approx(2390.0, abs=10.0)
    assert res.envelope.argmax == pytest.approx(80.4, abs=0.1)


def test_paper_cutoff_envelope_from_rest():
    env = tpbvp.envelope(gt.preset("paper"), "cutoff", "u1", points=100)
    # from rest at gamma* with alpha = 2 deg the paper's vehicle turns past the vertical
    assert env.max < 10.0 and env.min < -1000.0


# ---------------------------------------------------------------- feasible cases

FEASIBLE = [
    ("rail u1", _rail_case(), "u1=2000", "launch_angle=76:89"),
    ("regular z1 cutoff", REGULAR["table1_alpha2"], "z1=30000", "cutoff"),
    ("alpha gamma1", REGULAR["no_lift_85deg"] | {"vehicle": dict(REGULAR["no_lift_85deg"]["vehicle"], cl=0.1)},
     "gamma1=25", "alpha_deg=-3:3"),
    ("eps w1", REGULAR["thrust_vector_eps"], "w1=900", "eps_deg=-1:4"),
    ("sounding v1 cutoff", SOUNDING, "v1=1200", "cutoff"),
]


@pytest.mark.parametrize("name,d,target,free", FEASIBLE, ids=[f[0] for f in FEASIBLE])
def test_feasible_solutions_meet_the_target_on_independent_integration(name, d, target, free):
    case = gt.case_from_dict(copy.deepcopy(d))
    res = tpbvp.solve(case, target, free, pair="III+II")
    assert res.status is TPBVPStatus.SOLVED and res.solutions
    tg = tpbvp.problem.parse_target(target)
    fp = res.free[0]
    for s in res.solutions:
        p = s.free[fp.name]
        # shooting with DOP853 agrees
        assert s.reference_free is not None
        assert s.reference_free[fp.name] == pytest.approx(p, rel=1e-8, abs=1e-8 * fp.width)
        # independent re-integration with the solved parameter
        dd = copy.deepcopy(d)
        if fp.name == "cutoff":
            y = truth.integrate(dd, t_end=p)[1]
        elif fp.name == "launch_angle":
            dd["launch"]["gamma_deg"] = p
            y = _truth_burnout(dd)
        else:
            dd["vehicle"][fp.name] = p
            y = _truth_burnout(dd)
        q = tpbvp.problem.quantity(tg.quantity, y)
        assert abs(q - tg.value) <= 1e-8 * max(abs(tg.value), 1.0), (q, tg.value)
        # the returned trajectory ends at the burn-out state it reports, and meets the target
        assert truth.rel_err(s.trajectory(s.burnout.t).as_array(), y) <= 1e-8


@pytest.fixture(scope="module")
def checked_rail_solve():
    """The rail launch's u1 = 2000 solved by III+II and checked by the numeric reference (once
    for the six pairings)."""
    case = gt.case_from_dict(_rail_case())
    return tpbvp.solve(case, "u1=2000", "launch_angle=76:89", pair="III+II", check=True)


@pytest.mark.parametrize("pair", tpbvp.PAIRINGS)
def test_six_pairings_agree(pair, checked_rail_solve):
    case = gt.case_from_dict(_rail_case())
    res = tpbvp.solve(case, "u1=2000", "launch_angle=76:89", pair=pair, check=False)
    ref = checked_rail_solve
    got = sorted(s.free["launch_angle"] for s in res.solutions)
    want = sorted(s.reference_free["launch_angle"] for s in ref.solutions)
    assert len(got) == len(want) == 2
    assert got == pytest.approx(want, rel=1e-8)
    for s in res.solutions:
        assert s.pairing == pair and s.burnout.u == pytest.approx(2000.0, rel=1e-9)


@pytest.mark.parametrize("frac", [0.15, 0.5, 0.85])
def test_answer_does_not_depend_on_t2(frac):
    case = gt.case_from_dict(copy.deepcopy(REGULAR["thrust_vector_eps"]))
    res = tpbvp.solve(case, "w1=900", "eps_deg=-1:4", pair="I+II", t2_frac=frac, check=False)
    base = tpbvp.solve(case, "w1=900", "eps_deg=-1:4", pair="I+II", t2_frac=0.5, check=False)
    assert [s.free["eps_deg"] for s in res.solutions] == \
        pytest.approx([s.free["eps_deg"] for s in base.solutions], rel=1e-10)
    assert len({round(s.t2, 6) for s in res.solutions + base.solutions}) >= 2 or frac == 0.5


def test_matching_newton_converges_from_a_perturbed_start():
    case = gt.case_from_dict(_rail_case())
    fp = tpbvp.problem.parse_free("launch_angle=76:89", case)
    bmap = BurnoutMap(case, [fp])
    res = tpbvp.solve(case, "u1=2000", fp, check=False)
    root = res.solutions[1].free["launch_angle"]
    m = match(bmap, "II", [Target("u1", 2000.0)], [root + 0.4])
    assert m.converged and m.iterations >= 2
    assert m.p[0] == pytest.approx(root, rel=1e-10)
    bad = match(bmap, "II", [Target("u1", 2000.0)], [root + 0.4], max_iter=1)
    assert not bad.converged


def test_two_targets_two_free_parameters():
    d = copy.deepcopy(REGULAR["table1_alpha2"])
    case = gt.case_from_dict(d)
    res = tpbvp.solve(case, ["z1=40000", "gamma1=25"], ["launch_angle=75:85", "cutoff=60:140"])
    assert res.status is TPBVPStatus.SOLVED and res.solutions
    for s in res.solutions:
        assert s.burnout.z == pytest.approx(40000.0, rel=1e-9)
        assert s.burnout.gamma_deg == pytest.approx(25.0, abs=1e-8)
        dd = copy.deepcopy(d)
        dd["launch"]["gamma_deg"] = s.free["launch_angle"]
        y = truth.integrate(dd, t_end=s.free["cutoff"])[1]
        assert y[1] == pytest.approx(40000.0, rel=1e-8)
        assert math.degrees(math.atan2(y[3], y[2])) == pytest.approx(25.0, abs=1e-7)
        assert s.reference_free["launch_angle"] == pytest.approx(s.free["launch_angle"], rel=1e-8)


def test_unconverged_iterate_is_never_a_solution(monkeypatch, capsys):
    def fail(*a, **k):
        return Match(False, "forced for the test", np.array([80.0]), residual=1e-3)
    monkeypatch.setattr(tsolver, "match", fail)
    res = tpbvp.solve(gt.case_from_dict(_rail_case()), "u1=2000", "launch_angle=76:89")
    assert res.status is TPBVPStatus.NOT_CONVERGED and res.solutions == []
    assert len(res.failures) == 2 and "forced for the test" in res.message
    code = main(["solve", "--preset", "paper", "--set", "launch.gamma_deg=80", "--set",
                 "launch.rail_release_speed=30", "--target", "u1=2000", "--free",
                 "launch_angle=76:89", "--json"])
    d = json.loads(capsys.readouterr().out)
    assert code == 5 and d["status"] == "not_converged" and d["solutions"] == []


# ---------------------------------------------------------------- envelope

@pytest.mark.slow  # 2,401 reference flights, ~50 s: the fast twin below runs by default
def test_envelope_extremes_match_a_dense_numeric_scan():
    case = gt.case_from_dict(_rail_case())
    env = tpbvp.envelope(case, "launch_angle=78:84", "u1", points=60)
    fp = tpbvp.problem.parse_free("launch_angle=78:84", case)
    bm = BurnoutMap(case, [fp], method="numeric", tol=1e-13)
    ps = np.linspace(78.0, 84.0, 2401)
    qs = np.array([bm.value([p], "u1") for p in ps])
    assert env.max == pytest.approx(qs.max(), rel=1e-6)
    assert env.max >= qs.max() - 1e-6 * abs(qs.max())
    assert env.min == pytest.approx(qs.min(), rel=1e-6)
    assert env.argmax == pytest.approx(ps[np.argmax(qs)], abs=6.0 / 2400)


@pytest.mark.parametrize("scan", [41, pytest.param(121, marks=pytest.mark.slow)])
def test_envelope_extremes_match_refined_numeric_extremes(scan):
    """The dense scan's check with ~150 reference flights: a 121-point numeric scan, each
    extremum refined by scipy's bounded Brent search between its neighbours (the default set
    scans 41 points, ~70 flights: the extrema are smooth and lie well inside their brackets)."""
    from scipy.optimize import minimize_scalar
    case = gt.case_from_dict(_rail_case())
    env = tpbvp.envelope(case, "launch_angle=78:84", "u1", points=60)
    fp = tpbvp.problem.parse_free("launch_angle=78:84", case)
    bm = BurnoutMap(case, [fp], method="numeric", tol=1e-13)
    ps = np.linspace(78.0, 84.0, scan)
    qs = np.array([bm.value([p], "u1") for p in ps])
    found = {}
    for sign, name in ((-1.0, "max"), (1.0, "min")):
        k = int(np.argmax(-sign * qs))
        lo, hi = ps[max(k - 1, 0)], ps[min(k + 1, ps.size - 1)]
        r = minimize_scalar(lambda p: sign * bm.value([p], "u1"), bounds=(lo, hi),
                            method="bounded", options={"xatol": 1e-7})
        refined = sign * r.fun
        better = refined > qs[k] if name == "max" else refined < qs[k]
        found[name] = (refined, r.x) if better else (qs[k], ps[k])
    assert env.max == pytest.approx(found["max"][0], rel=1e-6)
    assert env.max >= found["max"][0] - 1e-6 * abs(found["max"][0])
    assert env.min == pytest.approx(found["min"][0], rel=1e-6)
    assert env.argmax == pytest.approx(found["max"][1], abs=6.0 / 2400)


def test_envelope_cli(capsys, tmp_path):
    png = tmp_path / "env.png"
    code = main(["envelope", "--preset", "paper", "--set", "launch.gamma_deg=80", "--set",
                 "launch.rail_release_speed=30", "--free", "launch_angle=76:89", "--quantity", "u1",
                 "--points", "40", "--json", "--plot", str(png)])
    d = json.loads(capsys.readouterr().out)
    assert code == 0 and {"min", "max", "argmin", "argmax"} <= set(d)
    assert d["bound"]["max_abs"] == pytest.approx(PAPER_BOUND, abs=0.05)
    assert png.stat().st_size > 10_000


# ---------------------------------------------------------------- the paper's recipe

def test_recipe_with_the_papers_choices_reproduces_tables_2_and_3():
    case = gt.preset("paper")
    from gravturn.tpbvp.recipe import recipe
    t = Target("u1", 5350.0)
    r12 = recipe(case, t, pair="I+II")
    r34 = recipe(case, t, pair="III+II")
    r56 = recipe(case, t, pair="I+III")
    # Table 2 (printed): u11 = u13 = -1.88e4, u12 = u14 = -7.98e3; Table 3: u15 = u16 = 5.35e3
    assert float(f"{r12.extremes['u11']:.2e}") == -1.88e4
    assert float(f"{r12.extremes['u12']:.2e}") == -7.98e3
    assert float(f"{r34.extremes['u13']:.2e}") == -1.88e4
    assert float(f"{r34.extremes['u14']:.2e}") == -7.98e3
    assert r56.extremes["u15"] == pytest.approx(5350.0) and r56.extremes["u16"] == pytest.approx(5350.0)
    assert not r12.feasible_roots and r12.roots[0]["class"] == "beyond burn-out"
    # the circular J3: I + III "solves" any u1 at an indeterminate matching time
    assert recipe(case, Target("u1", 1234.0), pair="I+III").roots[0]["class"] == "indeterminate"


def test_recipe_series_choices_and_cli(capsys):
    case = gt.preset("paper")
    from gravturn.tpbvp.recipe import recipe
    r = recipe(case, Target("u1", 2000.0), pair="I+III", order=1, choices="series")
    assert r.extremes["u15"] == pytest.approx(r.inputs["J3"] * case.v_star)
    code = main(["solve", "--preset", "paper", "--target", "u1=5350", "--free", "cutoff",
                 "--recipe", "paper"])
    out = capsys.readouterr().out
    assert code == 4 and "recipe" in out and "u13" in out


@pytest.mark.parametrize("argv,needle", [
    (["--target", "u9=1"], "u9"), (["--target", "u1=abc"], "u1"), (["--free", "mass=1:2"], "mass"),
    (["--free", "cutoff=5:1"], "lo < hi"), (["--pair", "IV+II"], "pair"),
    (["--target", "u1=1", "--target", "z1=2"], "as many free parameters"),
])
def test_solve_bad_input(argv, needle, capsys):
    base = ["solve", "--preset", "paper-regular"]
    if "--target" not in argv:
        base += ["--target", "u1=1000"]
    if "--free" not in argv:
        base += ["--free", "cutoff"]
    code = main(base + argv)
    err = capsys.readouterr().err
    assert code == 2 and needle in err and "Traceback" not in err


# ---------------------------------------------------------------- regressions from review

def test_cutoff_in_the_first_stage_of_two():
    import test_stages
    d = copy.deepcopy(test_stages.TWO_STAGE)
    case = gt.case_from_dict(d)
    res = tpbvp.solve(case, "z1=30000", "cutoff=1:139")
    assert res.status is TPBVPStatus.SOLVED
    (s,) = res.solutions
    assert s.reference_free["cutoff"] == pytest.approx(s.free["cutoff"], rel=1e-9)
    y = truth.integrate(_first_stage_dict(d), t_end=s.free["cutoff"])[1]
    assert y[1] == pytest.approx(30000.0, rel=1e-8)


def _first_stage_dict(d):
    st = d["stage"][0]
    veh = {k: st[k] for k in ("m0", "thrust", "mass_flow", "propellant_mass", "area", "cd", "cl",
                              "alpha_deg", "eps_deg")}
    return {"environment": d["environment"], "vehicle": veh, "launch": d["launch"]}


@pytest.mark.parametrize("launch,target,free,t_truth", [
    ({"speed": 0.0, "gamma_deg": 80.0, "rail_length": 500.0}, "z1=100", "cutoff=0.5:30", None),
    ({"speed": 0.0, "kick_time": 8.0, "kick_deg": 4.0}, "z1=50", "cutoff=0.5:30", None),
])
def test_cutoff_during_a_constrained_lift_off(launch, target, free, t_truth):
    d = truth.case_dict(alpha_deg=2.0)
    d["launch"] = dict(t0=0.0, x0=0.0, z0=0.0, **launch)
    case = gt.case_from_dict(d)
    res = tpbvp.solve(case, target, free)
    assert res.status is TPBVPStatus.SOLVED
    (s,) = res.solutions
    # on the rail (or the vertical rise) the altitude obeys the constrained equation
    g = launch.get("gamma_deg", 90.0)
    f_rail = truth.arc_rhs(d["environment"], d["vehicle"], 0.0, d["vehicle"]["m0"], 0.0,
                           rail_gamma_deg=g)
    y = truth.solve(f_rail, 0.0, [0, 0, 0, 0], s.free["cutoff"]).y[:, -1]
    assert y[1] == pytest.approx(float(target.split("=")[1]), rel=1e-9)


@pytest.fixture(scope="module")
def rail_u1_envelope():
    """The rail launch's u1 envelope over launch_angle=76:89 (once for the three targets)."""
    return tpbvp.envelope(gt.case_from_dict(_rail_case()), "launch_angle=76:89", "u1")


@pytest.mark.parametrize("below", [1e-6, 1e-3, 0.1])
def test_targets_just_inside_the_maximum_have_two_roots(below, rail_u1_envelope):
    case = gt.case_from_dict(_rail_case())
    env = rail_u1_envelope
    res = tpbvp.solve(case, f"u1={env.max - below!r}", "launch_angle=76:89")
    assert res.status is TPBVPStatus.SOLVED and len(res.solutions) == 2
    a, b = sorted(s.free["launch_angle"] for s in res.solutions)
    assert a < env.argmax < b


def test_envelope_reaches_the_edge_of_admissibility():
    d = copy.deepcopy(SOUNDING)
    case = gt.case_from_dict(d)
    env = tpbvp.envelope(case, "launch_angle=5:89", "z1", points=41)
    # below some launch angle the rocket hits the ground before burn-out: the minimum burn-out
    # altitude is approached at that edge (grazing), found by bisection, not at a scan point
    assert env.min < 1.0
    res = tpbvp.solve(case, "z1=100", "launch_angle=5:89", points=41)
    assert res.status is TPBVPStatus.SOLVED
    dd = copy.deepcopy(d)
    dd["launch"]["gamma_deg"] = res.solutions[0].free["launch_angle"]
    assert truth.integrate(dd)[1][1] == pytest.approx(100.0, rel=1e-8)


def test_bound_uses_every_free_attitude_parameter():
    case = gt.case_from_dict(truth.case_dict(alpha_deg=40.0, cd=0.0, cl=0.0, rho0=0.0))
    one = tpbvp.physical_bound(case, "v1", [tpbvp.problem.parse_free("alpha_deg=-5:5", case)])
    two = tpbvp.physical_bound(case, "v1", [tpbvp.problem.parse_free("cutoff", case),
                                            tpbvp.problem.parse_free("alpha_deg=-5:5", case)])
    # v0 + (T/c) ln(m0/m1) + g t1 with cos(alpha + eps) = 1 inside the range
    assert one["max_abs"] == pytest.approx(two["max_abs"]) == pytest.approx(
        50.0 + (1.555e7 / 2029.0) * math.log(777000.0 / (777000.0 - 284100.0))
        + 9.81 * 284100.0 / 2029.0)


@pytest.mark.parametrize("argv,needle", [
    (["--tol", "0"], "tol"), (["--tol", "nan"], "tol"),
    (["--free", "kick_deg=0:10"], "kick_deg"),
    (["--free", "alpha_deg=-100:100"], "-90 < lo"),
    (["--free", "cutoff=0:1000"], "within the powered flight"),
    (["--recipe", "paper", "--order", "2"], "recipe order"),
])
def test_solve_refuses_bad_setups_with_exit_2(argv, needle, capsys):
    base = ["solve", "--preset", "paper-regular", "--target", "u1=1000"]
    if "--free" not in argv:
        base += ["--free", "cutoff"]
    code = main(base + argv)
    err = capsys.readouterr().err
    assert code == 2 and needle in err


def test_unflyable_launch_is_bad_input_not_infeasible(capsys):
    code = main(["solve", "--preset", "paper", "--set", "launch.gamma_deg=45", "--target",
                 "u1=100", "--free", "cutoff"])
    assert code == 2 and "gamma*" in capsys.readouterr().err


def test_gamma1_minus_180_is_180():
    assert Target("gamma1", -180.0).value == 180.0


def test_launch_angle_from_rest_envelope_is_gamma_star():
    env = tpbvp.envelope(gt.preset("paper"), "launch_angle=76:89", "u1")
    assert env.argmax == pytest.approx(85.91727854491666, abs=1e-9)
    assert env.min == env.max == pytest.approx(-1191.244622, rel=1e-6)


def test_envelope_json_has_nested_envelope(capsys):
    main(["envelope", "--preset", "paper-regular", "--free", "cutoff", "--quantity", "z1",
          "--points", "20", "--json"])
    d = json.loads(capsys.readouterr().out)
    assert d["status"] == "ok" and set(d["envelope"]) == {"min", "max", "argmin", "argmax"}


# --- issue 13: "not found" is not "infeasible"; bad arguments are InputErrors -----------------

def test_step_budget_is_not_found_not_infeasible():
    """--max-steps 1 stops every flight of the scan: nothing is proven, so the verdict is
    NOT_FOUND naming the step budget (it was INFEASIBLE: 'no trajectory reaches the end')."""
    case = gt.preset("paper-regular")
    res = tpbvp.solve(case, "u1=2000", "launch_angle=76:89", max_steps=1, points=5)
    assert res.status is TPBVPStatus.NOT_FOUND and not res.solutions
    assert "max_steps" in res.message and "--max-steps" in res.message
    assert res.verdict.startswith("not found: ") and res.to_dict()["status"] == "not_found"
    two = tpbvp.solve(case, ["u1=2000", "z1=60000"], ["launch_angle=76:89", "alpha_deg=-3:3"],
                      max_steps=1)
    assert two.status is TPBVPStatus.NOT_FOUND and "max_steps = 1" in two.message


def test_cli_step_budget_exits_not_found(capsys):
    """The CLI's verdict for a spent step budget is exit 6 (not found), not 4 (infeasible)."""
    from gravturn.cli import EXIT_NOT_FOUND
    code = main(["solve", "--preset", "paper-regular", "--target", "u1=2000", "--free",
                 "launch_angle=76:89", "--points", "5", "--max-steps", "1"])
    assert code == EXIT_NOT_FOUND == 6
    assert "max-steps" in capsys.readouterr().out


def test_k_parameter_search_that_finds_nothing_is_not_found_with_what_was_searched():
    """Within the physical bound (z1 <= 328906 m), a grid and Newton find no solution: that
    proves nothing (it was INFEASIBLE)."""
    case = gt.preset("paper-regular")
    res = tpbvp.solve(case, ["u1=2000", "z1=300000"], ["launch_angle=76:89", "alpha_deg=-3:3"])
    assert res.status is TPBVPStatus.NOT_FOUND and not res.solutions
    for needle in ("9^2 grid", "launch_angle 76..89", "alpha_deg -3..3", "Newton",
                   "not proven unreachable"):
        assert needle in res.message, needle


def test_a_proven_bound_is_still_infeasible_with_two_free_parameters():
    case = gt.preset("paper-regular")
    res = tpbvp.solve(case, ["u1=2000", "z1=1e6"], ["launch_angle=76:89", "alpha_deg=-3:3"])
    assert res.status is TPBVPStatus.INFEASIBLE and "bound" in res.message


@pytest.mark.parametrize("targets", [["u1=2000", "u1=2000"], ["u1=2000", "u1=2100"],
                                     [Target("z1", 5e4), "z1=5e4"]])
def test_a_target_quantity_given_twice_is_bad_input(targets):
    with pytest.raises(gt.InputError) as ei:
        tpbvp.solve(gt.preset("paper-regular"), targets, ["launch_angle=76:89", "alpha_deg=-3:3"])
    assert str(ei.value).startswith("targets = ") and "distinct" in str(ei.value)


_CASE = gt.preset("paper-regular")


@pytest.mark.parametrize("call,field", [
    (lambda: tpbvp.solve(_CASE, None, "launch_angle=76:89"), "target"),
    (lambda: tpbvp.solve(_CASE, 2000, "launch_angle=76:89"), "target"),
    (lambda: tpbvp.solve(_CASE, ["u1=2000", None], ["launch_angle", "alpha_deg"]), "target"),
    (lambda: tpbvp.solve(_CASE, "u1=2000", None), "free"),
    (lambda: tpbvp.solve(_CASE, "u1=2000", 3.0), "free"),
    (lambda: tpbvp.solve(_CASE, "u1=2000", "launch_angle=76:89", pair=["III+II"]), "pair"),
    (lambda: tpbvp.solve(_CASE, "u1=2000", "launch_angle=76:89", t2_frac="0.5"), "t2_frac"),
    (lambda: tpbvp.solve(_CASE, "u1=2000", "launch_angle=76:89", check="yes"), "check"),
    (lambda: tpbvp.solve(_CASE, "u1=2000", "launch_angle=76:89", recipe=1), "recipe"),
    (lambda: tpbvp.envelope(_CASE, "launch_angle=76:89", ["z1"]), "quantity"),
    (lambda: tpbvp.envelope(_CASE, "launch_angle=76:89", None), "quantity"),
    (lambda: tpbvp.envelope(_CASE, ["launch_angle=76:80", "alpha_deg=0:1", "eps_deg=0:1"],
                            "z1"), "free"),
    (lambda: tpbvp.envelope(_CASE, None, "z1"), "free"),
    (lambda: tpbvp.envelope(_CASE, "launch_angle=76:89", "z1", method=["III"]), "method"),
])
def test_tpbvp_entry_points_refuse_bad_argument_types_by_name(call, field):
    with pytest.raises(gt.InputError) as ei:
        call()
    assert str(ei.value).startswith(f"{field} = ")


# --- issue 16: free parameters a case cannot vary are refused up front ---------------------

def test_launch_angle_of_a_start_from_rest_is_refused_in_one_line(capsys):
    """The from-rest paper preset leaves along gamma*: a scan over launch_angle ran 202 points
    to find 1 and printed three 600-character notes."""
    case = gt.preset("paper")
    with pytest.raises(gt.InputError, match="from rest") as ei:
        tpbvp.solve(case, "u1=2000", "launch_angle=76:89")
    assert "\n" not in str(ei.value)
    # (its envelope stays: one value, gamma*'s; test_launch_angle_from_rest_envelope_is_gamma_star)
    code = main(["solve", "--preset", "paper", "--target", "u1=2000", "--free", "launch_angle"])
    err = capsys.readouterr().err.strip()
    assert code == 2 and len(err.splitlines()) == 1 and "launch_angle" in err


def test_default_launch_angle_range_is_above_the_horizon():
    from gravturn.tpbvp.problem import parse_free
    fp = parse_free("launch_angle", gt.preset("paper-regular"))
    assert (fp.lo, fp.hi) == (1.0, 179.0)


def test_free_parameters_keep_the_cases_events_and_coasts():
    """apply_free rebuilt the Case and Stage field by field and dropped the case's events."""
    from gravturn.tpbvp.problem import apply_free
    case = gt.preset("paper-regular").replace(events=(gt.Event(kind="altitude", value=2e4),))
    for name, value in (("launch_angle", 81.0), ("alpha_deg", 1.0), ("thrust", 1.5e7)):
        assert apply_free(case, name, value).events == case.events, name


def test_an_envelope_the_step_budget_emptied_says_so_and_exits_non_zero(capsys):
    """envelope --max-steps 1 said 'no admissible trajectory' and exited 0."""
    env = tpbvp.envelope(gt.preset("paper-regular"), "launch_angle=76:89", "z1", points=5,
                         max_steps=1)
    assert env.min is None and env.unfinished.get("max_steps") == 5
    assert "max_steps = 1" in env.notes[0] and "--max-steps" in env.notes[0]
    code = main(["envelope", "--preset", "paper-regular", "--free", "launch_angle=76:89",
                 "--quantity", "z1", "--points", "5", "--max-steps", "1"])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 3 and len(err) == 1 and "max_steps = 1" in err[0]
    main(["envelope", "--preset", "paper-regular", "--free", "launch_angle=76:89",
          "--quantity", "z1", "--points", "5", "--max-steps", "1", "--json"])
    assert json.loads(capsys.readouterr().out)["status"] == "not_found"


def test_an_envelope_the_step_budget_cut_in_part_is_incomplete_not_ok(capsys):
    """--max-steps 14 stopped 5 of 11 flights: the envelope printed a wrong range (max z1
    106427 m, against 129840 m with the flights complete) as 'ok', exit 0."""
    case = gt.preset("paper-regular")
    full = tpbvp.envelope(case, "launch_angle=78:86", "z1", points=9)
    cut = tpbvp.envelope(case, "launch_angle=78:86", "z1", points=9, max_steps=14)
    assert not full.unfinished and cut.unfinished.get("max_steps", 0) > 0
    assert cut.min is not None and cut.max < full.max  # the wrong range it would have given
    assert cut.notes[0].startswith("incomplete: the computation ended") and \
        "--max-steps" in cut.notes[0]
    argv = ["envelope", "--preset", "paper-regular", "--free", "launch_angle=78:86",
            "--quantity", "z1", "--points", "9", "--max-steps", "14"]
    assert main(argv) == 3
    assert "incomplete" in capsys.readouterr().err
    main(argv + ["--json"])
    assert json.loads(capsys.readouterr().out)["status"] == "incomplete"
    assert main(argv[:-2]) == 0  # the same scan with the flights complete


# --- issue 15: the typed results and the one damped Newton ------------------------------------

def test_the_one_newton_solves_within_bounds_and_says_why_it_stops():
    from gravturn.tpbvp.newton import Newton

    def F(x):  # a root at (sqrt 2, 1); the second unknown is free (unbounded)
        return np.array([x[0] ** 2 - 2.0, x[1] - 1.0]), "extra"
    lo, hi = np.array([0.0, -np.inf]), np.array([3.0, np.inf])
    r = Newton(goal=1e-13, max_iter=50).solve(F, [2.9, 5.0], lo, hi)
    assert r.converged and not r.failure and r.extra == "extra" and r.iterations >= 2
    assert r.x[0] == pytest.approx(math.sqrt(2.0), rel=1e-13) and r.residual <= 1e-13
    start = Newton(goal=1e-13, max_iter=50).solve(lambda x: (None, None), [1.0, 1.0], lo, hi)
    assert start.failure == "start" and not start.converged and start.residual is None
    # x**2 + 1 has no root: the line search stalls; strictly a failure, else judged by |r|
    no_root = (lambda x: (np.array([x[0] ** 2 + 1.0]), None))
    one = (np.array([-3.0]), np.array([3.0]))
    assert Newton(goal=1e-13, max_iter=50).solve(no_root, [0.0], *one).failure == "stalled"
    loose = Newton(goal=1e-13, max_iter=50, strict_stall=False).solve(no_root, [0.0], *one)
    assert not loose.failure and not loose.converged and loose.residual == pytest.approx(1.0)


def test_bound_and_failure_keep_their_json_form():
    from gravturn.tpbvp import Bound, Failure
    case = gt.preset("paper-regular")
    speed, height = tpbvp.physical_bound(case, "u1"), tpbvp.physical_bound(case, "z1")
    assert isinstance(speed, Bound) and speed.reference is None and speed.unit == "m/s"
    assert list(speed.to_dict()) == ["quantity", "max_abs", "unit", "formula"]
    assert list(height.to_dict()) == ["quantity", "max_abs_change", "reference", "unit", "formula"]
    assert speed["max_abs"] == speed.limit and dict(height) == height.to_dict()
    assert speed.excludes(speed.limit * 1.01) and not speed.excludes(-0.99 * speed.limit)
    assert tpbvp.physical_bound(case, "gamma1") is None
    f = Failure("shooting", "why", (1.0, 2.0), 1.5, matching=1.6, shooting=None)
    assert f.to_dict() == {"bracket": [1.0, 2.0], "start": 1.5, "matching": 1.6,
                           "shooting": None, "reason": "why"}
    assert str(f) == str(f.to_dict())
    assert list(Failure("matching", "r", (1.0, 2.0), 1.5, 0.1).to_dict()) == \
        ["bracket", "start", "reason", "residual"]
    assert Failure("matching", "r", start=(1.0, 2.0)).to_dict() == {"start": [1.0, 2.0],
                                                                      "reason": "r"}
    assert Failure("brent", "b", (1.0, 2.0)).to_dict() == {"bracket": [1.0, 2.0], "reason": "b"}


#: A refused value of every SolveOptions field, with the range its message names.
SOLVE_OPTIONS_REFUSED = {
    "pair": ("X+Y", "one of I+II, II+I, III+II, II+III, I+III, III+I"),
    "tol": (0.1, "1e-15 <= tol <= 0.001"),
    "points": (2, "3 <= points <= 100000"),
    "t2_frac": (1.0, "0 < t2_frac < 1"),
    "check": ("yes", "true or false"),
    "grid": (1, "2 <= grid <= 101"),
    "max_steps": (0, "1 <= max_steps <= 1e9"),
}


@pytest.mark.parametrize("field", sorted(SOLVE_OPTIONS_REFUSED))
def test_every_solve_option_is_refused_by_name_and_range(field):
    """gt.solve's keyword options are checked in one place, the frozen SolveOptions: each
    field's refusal names the field and its allowed range (a field added without an entry here
    fails); the public call refuses the same (grid is no keyword of it)."""
    import dataclasses

    from gravturn.errors import InputError
    assert set(SOLVE_OPTIONS_REFUSED) == {f.name for f in dataclasses.fields(tsolver.SolveOptions)}
    value, allowed = SOLVE_OPTIONS_REFUSED[field]
    with pytest.raises(InputError) as ei:
        tsolver.SolveOptions(**{field: value})
    assert str(ei.value).startswith(f"{field} = ") and allowed in str(ei.value)
    if field != "grid":
        with pytest.raises(InputError, match=f"^{field} = "):
            gt.solve(gt.preset("paper-regular"), "u1=2000", "launch_angle=78:86",
                     **{field: value})
