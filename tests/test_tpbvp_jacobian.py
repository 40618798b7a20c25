"""Issue 18: the two-point problem's shooting takes the exact Jacobian of the sensitivities.

The exact Jacobian of the target residual (:class:`gravturn.tpbvp.jacobian.ExactJacobian`)
against central differences of the end state flown by ``gt.simulate`` on case dicts changed
here (independent of the burn-out map and of its free parameters); the solutions with exact
Jacobians against those with forward differences (``solver.solve(..., exact=False)``); the
flights they cost; the fallbacks to differences (a free kick, a round earth) still solving.
"""

from __future__ import annotations

import copy
import dataclasses
import math
import tomllib
from pathlib import Path

import numpy as np
import pytest

import gravturn as gt
from gravturn.tpbvp import TPBVPStatus
from gravturn.tpbvp import solver as tsolver
from gravturn.tpbvp.burnout_map import BurnoutMap
from gravturn.tpbvp.jacobian import ExactJacobian, cut_case, scope
from gravturn.tpbvp.problem import Target, parse_free, parse_target
from gravturn.tpbvp.shooting import shoot
from vehicles import REGULAR

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def _two_stage(**launch) -> dict:
    """examples/two_stage.toml (two stages, a 5 s coast), its kick replaced by ``launch``."""
    d = tomllib.loads((EXAMPLES / "two_stage.toml").read_text())
    d["launch"] = launch or {"speed": 60.0, "gamma_deg": 88.0}
    return d


def _paper_regular() -> dict:
    return gt.case_to_dict(gt.preset("paper-regular"))


def _end(d: dict, free: dict[str, float]) -> np.ndarray:
    """(x, z, u, w, speed, gamma_deg) at the end of the flight of ``d`` with ``free`` set on
    the case dict, flown by gt.simulate (to the cut-off, or to burn-out)."""
    d = copy.deepcopy(d)
    vehicles = d["stage"] if "stage" in d else [d["vehicle"]]
    for name, v in free.items():
        if name == "launch_angle":
            d["launch"]["gamma_deg"] = v
        elif name in ("alpha_deg", "eps_deg"):
            for veh in vehicles:
                veh[name] = v
    tr = gt.simulate(gt.case_from_dict(d), "III", tol=1e-13, t_end=free.get("cutoff"))
    e = tr.end
    return np.array([e.x, e.z, e.u, e.w, math.hypot(e.u, e.w),
                     math.degrees(math.atan2(e.w, e.u))])


_ROW = {"x1": 0, "z1": 1, "u1": 2, "w1": 3, "v1": 4, "gamma1": 5}

#: (case dict, targets, free, the point): cut-offs in a burn, at a burn-out, in the coast.
JACOBIANS = [
    ("paper launch alpha", _paper_regular, ["u1=2350", "z1=70000"],
     ["launch_angle=76:89", "alpha_deg=-3:3"], [82.0, 1.0]),
    ("table1 launch cutoff", lambda: REGULAR["table1_alpha2"], ["z1=40000", "gamma1=25", "x1=1"],
     ["launch_angle=75:85", "cutoff=60:140", "eps_deg=-2:2"], [80.0, 97.0, 0.5]),
    ("two stages, cut in stage 2", _two_stage, ["z1=1e5", "gamma1=20", "v1=3000"],
     ["launch_angle=80:89", "cutoff=10:355", "alpha_deg=-2:2"], [88.0, 300.0, 0.1]),
    ("two stages, cut in stage 1", _two_stage, ["w1=1e3", "u1=2e3"],
     ["eps_deg=-2:2", "cutoff=10:355"], [0.3, 100.0]),
    ("two stages, cut in the coast", _two_stage, ["z1=1e5", "v1=3000", "gamma1=3"],
     ["launch_angle=80:89", "cutoff=10:355", "alpha_deg=-2:2"], [88.0, 152.5, 0.3]),
]


@pytest.mark.parametrize("name,make,targets,free,p", JACOBIANS, ids=[j[0] for j in JACOBIANS])
def test_exact_jacobian_is_the_central_differences_of_the_flown_end(name, make, targets, free,
                                                                    p):
    d = make()
    case = gt.case_from_dict(copy.deepcopy(d))
    ts = [parse_target(t) for t in targets]
    bmap = BurnoutMap(case, [parse_free(f, case) for f in free])
    jac = ExactJacobian(bmap, ts)
    assert jac.why == ""
    p = np.array(p)
    J = jac(p, bmap.residual(ts, p))
    assert J.shape == (len(ts), len(p))
    names = [f.split("=")[0] for f in free]
    for j, name_j in enumerate(names):
        h = 1e-3 if name_j == "cutoff" else 1e-4
        hi, lo = dict(zip(names, p)), dict(zip(names, p))
        hi[name_j] += h
        lo[name_j] -= h
        dq = (_end(d, hi) - _end(d, lo)) / (2 * h)
        want = np.array([dq[_ROW[t.quantity]] / t.scale for t in ts])
        # (entry by entry: a column's rows differ by five orders of magnitude, so a bound of
        # its largest entry alone would let the small rows be off entirely)
        assert np.all(np.abs(J[:, j] - want) <= 1e-6 * np.abs(want)
                      + 1e-10 * np.max(np.abs(want))), (name_j, J, want)
    assert bmap.sensitivity_flights == 1


def test_the_reference_map_takes_the_numeric_sensitivities():
    d = REGULAR["table1_alpha2"]
    case = gt.case_from_dict(copy.deepcopy(d))
    ts = [parse_target("z1=40000"), parse_target("gamma1=25")]
    fast, ref = (BurnoutMap(case, [parse_free(f, case) for f in
                                   ("launch_angle=75:85", "cutoff=60:140")], method=m, tol=tol)
                 for m, tol in (("III", 1e-12), ("numeric", 1e-13)))
    p = np.array([80.0, 97.0])
    J_ref = ExactJacobian(ref, ts)(p, ref.residual(ts, p))
    J_fast = ExactJacobian(fast, ts)(p, fast.residual(ts, p))
    assert ref.sensitivity_flights == 1
    assert np.max(np.abs(J_ref - J_fast)) <= 1e-8 * np.max(np.abs(J_fast))


def test_cut_case_flies_the_same_flight_to_the_cut():
    case = gt.case_from_dict(_two_stage())
    for t_cut in (100.0, 150.0, 152.5, 300.0, 355.0):
        cut = cut_case(case, t_cut)
        a = gt.simulate(cut, "III").end
        b = gt.simulate(case, "III", t_end=t_cut if t_cut < case.t_final else None).end
        assert a.t == pytest.approx(t_cut, abs=1e-9)
        assert np.allclose(a.as_array(), b.as_array(), rtol=1e-10, atol=1e-6)


#: (case dict, targets, free, pairing): square problems over several free parameters.
SOLVES = {
    "launch angle and cut-off": (lambda: REGULAR["table1_alpha2"], ["z1=40000", "gamma1=25"],
                                 ["launch_angle=75:85", "cutoff=60:140"], "III+II"),
    "launch angle and alpha": (_paper_regular, ["u1=2350", "z1=70000"],
                               ["launch_angle=76:89", "alpha_deg=-3:3"], "III"),
}


def _solve(make, targets, free, pair, exact):
    case = gt.case_from_dict(copy.deepcopy(make()))
    return tsolver.solve(case, [parse_target(t) for t in targets],
                         [parse_free(f, case) for f in free], tsolver.SolveOptions(pair=pair),
                         exact=exact)


@pytest.mark.parametrize("name", sorted(SOLVES))
def test_solutions_with_exact_jacobians_are_those_of_differences(name):
    make, targets, free, pair = SOLVES[name]
    ex, fd = (_solve(make, targets, free, pair, e) for e in (True, False))
    assert ex.status is fd.status is TPBVPStatus.SOLVED
    assert len(ex.solutions) == len(fd.solutions) >= 1
    for a, b in zip(ex.solutions, fd.solutions):
        for k in a.free:
            assert a.free[k] == pytest.approx(b.free[k], rel=1e-8, abs=1e-8)
            assert a.reference_free[k] == pytest.approx(b.reference_free[k], rel=1e-8, abs=1e-8)


@pytest.mark.parametrize("name,make,targets,free,p", JACOBIANS[:3],
                         ids=[j[0] for j in JACOBIANS[:3]])
def test_exact_jacobians_fly_no_more_trajectories(name, make, targets, free, p):
    """From the same start, the same root in no more iterations and no more flights (plain
    flights plus sensitivity flights) than forward differences."""
    case = gt.case_from_dict(copy.deepcopy(make()))
    ts = [parse_target(t) for t in targets]
    start = np.array(p)
    base = [BurnoutMap(case, [parse_free(f, case) for f in free]) for _ in range(2)]
    near = start + 0.01 * np.array([f.width for f in base[0].free])  # the root: targets there
    ts = [Target(t.quantity, base[0].value(near, t.quantity)) for t in ts]
    ex = shoot(base[0], ts, start, exact=True)
    fd = shoot(base[1], ts, start, exact=False)
    assert ex.converged and fd.converged
    assert np.allclose(ex.x, fd.x, rtol=1e-10)
    assert ex.iterations <= fd.iterations
    assert base[0].sensitivity_flights >= 1 and base[1].sensitivity_flights == 0
    assert base[0].flights + base[0].sensitivity_flights <= base[1].flights


def _round() -> gt.Case:
    """paper-regular on a round earth (its g removed: mu / r^2 there)."""
    d = _paper_regular()
    d["environment"] = {k: v for k, v in d["environment"].items() if k != "g"} | {
        "earth": "round"}
    return gt.case_from_dict(d)


def _kick_case() -> gt.Case:
    return gt.load_case(EXAMPLES / "two_stage.toml")


def _recording(monkeypatch) -> list:
    """The burn-out maps the solver makes, recorded."""
    maps = []

    class Recording(BurnoutMap):
        def __init__(self, *a, **k):
            super().__init__(*a, **k)
            maps.append(self)

    monkeypatch.setattr(tsolver, "BurnoutMap", Recording)
    return maps


def test_a_free_kick_takes_the_exact_jacobian_and_solves(monkeypatch):
    """A free pitch-over kick (``launch.kick_deg``, in the sensitivities' scope): the exact
    Jacobian of the kick and the cut-off equals central differences of the map's flights, and
    the solve with it finds the root, flying sensitivity flights."""
    kick = _kick_case()
    kick_free = [parse_free(f, kick) for f in ("kick_deg=1.5:2.5", "cutoff=200:355")]
    targets = [parse_target("z1=1e5"), parse_target("u1=2e3")]
    bmap = BurnoutMap(kick, kick_free)
    assert scope(bmap, targets) == ""
    p = np.array([2.0, 300.0])
    J = ExactJacobian(bmap, targets)(p, np.zeros(2))
    for j, h in enumerate((1e-4, 1e-3)):
        dp = np.zeros(2)
        dp[j] = h
        up, dn = bmap.state(p + dp), bmap.state(p - dp)
        fd = (up[[1, 2]] - dn[[1, 2]]) / (2 * h) / np.array([1e5, 2e3])
        assert J[:, j] == pytest.approx(fd, rel=1e-6), j
    maps = _recording(monkeypatch)
    end = gt.simulate(kick.replace(launch=dataclasses.replace(kick.launch, kick_deg=2.1)), "III",
                      t_end=300.0).end
    res = tsolver.solve(kick, [parse_target(f"z1={end.z!r}"), parse_target(f"u1={end.u!r}")],
                        kick_free, tsolver.SolveOptions(pair="III"))
    assert res.status is TPBVPStatus.SOLVED
    assert res.solutions[0].free["kick_deg"] == pytest.approx(2.1, rel=1e-8)
    assert maps and any(m.sensitivity_flights > 0 for m in maps)


def test_out_of_scope_falls_back_to_differences():
    """A map whose method has no sensitivities (method I): scope() says why and the exact
    Jacobian is None (the Newton iteration's forward differences instead)."""
    case = gt.preset("paper-regular")
    free = [parse_free("launch_angle=78:84", case)]
    bmap = BurnoutMap(case, free, method="I")
    assert "method I has no sensitivities" in scope(bmap, [parse_target("z1=1e5")])
    assert ExactJacobian(bmap, [parse_target("z1=1e5")])(np.array([80.0]), np.zeros(1)) is None


def test_the_standard_atmosphere_takes_the_exact_jacobian(monkeypatch):
    """The standard atmosphere (in the sensitivities' scope since they differentiate it): the
    exact Jacobian of a launch angle and a cut-off equals central differences of the flights
    (the cut-off's column, the right-hand side at the cut, in the layer there), and the
    solve with it finds the root."""
    d = _paper_regular()
    d["environment"] = {"atmosphere": "us76"}
    rnd = gt.case_from_dict(d)
    rnd_free = [parse_free(f, rnd) for f in ("launch_angle=78:84", "cutoff=100:140")]
    targets = [parse_target("z1=1e4"), parse_target("u1=1e3")]
    bmap = BurnoutMap(rnd, rnd_free)
    assert scope(bmap, targets) == ""
    p = np.array([81.0, 120.0])  # (the cut at 120 s, in the fifth layer: 47-51 km)
    J = ExactJacobian(bmap, targets)(p, np.zeros(2))
    for j, h in enumerate((1e-4, 1e-3)):
        dp = np.zeros(2)
        dp[j] = h
        up, dn = bmap.state(p + dp), bmap.state(p - dp)
        fd = (up[[1, 2]] - dn[[1, 2]]) / (2 * h) / np.array([1e4, 1e3])
        assert J[:, j] == pytest.approx(fd, rel=1e-6), j
    maps = _recording(monkeypatch)
    end = gt.simulate(rnd.replace(launch=gt.Launch.from_speed(
        speed=rnd.launch.speed, gamma_deg=81.0)), "III", t_end=120.0).end
    res = tsolver.solve(rnd, [parse_target(f"z1={end.z!r}"), parse_target(f"u1={end.u!r}")],
                        rnd_free, tsolver.SolveOptions(pair="III"))
    assert res.status is TPBVPStatus.SOLVED
    assert res.solutions[0].free["launch_angle"] == pytest.approx(81.0, rel=1e-8)
    assert maps and any(m.sensitivity_flights > 0 for m in maps)


def test_orbit_targets_take_the_exact_jacobian(monkeypatch):
    """The orbit targets of a round earth (inertial speed and path angle, apoapsis,
    periapsis) take the exact Jacobian (the orbit formulas' chain rule from the state's
    derivatives): equal to central differences of the orbit of the map's flights (the
    formulas written here: vis-viva and the angular momentum), and an insertion solve with
    them finds its root, flying sensitivity flights."""
    d = tomllib.loads((EXAMPLES / "two_stage.toml").read_text())  # (its kick launch)
    d["environment"] = {"earth": "round", "rotation_rate": 7.2921159e-5}
    rnd = gt.case_from_dict(d)
    free = [parse_free(f, rnd) for f in ("kick_deg=1.5:2.5", "cutoff=300:355")]
    names = ("vi1", "gammai1", "apoapsis1", "periapsis1")
    targets = [parse_target(f"{n}={v}") for n, v in zip(names, (7e3, 10.0, 2e5, 1e5))]
    scale = np.array([t.scale for t in targets])
    bmap = BurnoutMap(rnd, free)
    assert scope(bmap, targets) == ""
    p = np.array([2.0, 340.0])
    J = ExactJacobian(bmap, targets)(p, np.zeros(4))
    e = rnd.environment

    def orbit(y):
        x, z, u, w = y
        r = e.radius + z
        ui = u + e.rotation_rate * r  # (the surface turns eastward, +x)
        v2 = ui * ui + w * w
        energy = v2 / 2 - e.mu / r
        a = -e.mu / (2 * energy)
        ecc = math.sqrt(max(0.0, 1 - (r * ui) ** 2 / (e.mu * a)))
        return np.array([math.sqrt(v2), math.degrees(math.atan2(w, ui)),
                         a * (1 + ecc) - e.radius, a * (1 - ecc) - e.radius])

    for j, h in enumerate((1e-4, 1e-3)):
        dp = np.zeros(2)
        dp[j] = h
        fd = (orbit(bmap.state(p + dp)) - orbit(bmap.state(p - dp))) / (2 * h) / scale
        assert J[:, j] == pytest.approx(fd, rel=1e-5, abs=1e-9 * np.abs(fd).max()), j
    # an insertion: the apoapsis and the periapsis of the orbit at (2.2 deg, 345 s)
    goal = orbit(bmap.state(np.array([2.2, 345.0])))
    maps = _recording(monkeypatch)
    res = tsolver.solve(rnd, [parse_target(f"apoapsis1={float(goal[2])!r}"),
                              parse_target(f"periapsis1={float(goal[3])!r}")], free,
                        tsolver.SolveOptions(pair="III"))
    assert res.status is TPBVPStatus.SOLVED
    assert res.solutions[0].free["kick_deg"] == pytest.approx(2.2, rel=1e-7)
    assert res.solutions[0].free["cutoff"] == pytest.approx(345.0, rel=1e-7)
    assert maps and any(m.sensitivity_flights > 0 for m in maps)


def test_round_earth_ground_relative_targets_take_the_exact_jacobian():
    """The ground-relative targets of a round earth (method III, one stage) equal a central
    difference of the map."""
    rnd = _round()
    free = [parse_free("launch_angle=78:84", rnd)]
    bmap = BurnoutMap(rnd, free)
    J = ExactJacobian(bmap, [parse_target("z1=1e4")])(np.array([80.0]), np.zeros(1))
    h = 1e-4
    fd = (bmap.state([80.0 + h])[1] - bmap.state([80.0 - h])[1]) / (2 * h) / 1e4
    assert J[0, 0] == pytest.approx(fd, rel=1e-6)
