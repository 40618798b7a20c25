"""Ascent figures (max dynamic pressure, max sensed accelerations) and the notes on surprising
flights, against an independent computation: scipy's DOP853 at rtol 1e-12 of eq (1) written
here again from the case's inputs, maximised on a fine grid of its dense output and refined."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import minimize_scalar

import gravturn as gt
from gravturn.trajectory import G0

PAPER = gt.preset("paper-regular")
TWO_STAGE = gt.load_case("examples/two_stage.toml")


def _free_rhs(env, veh, t_ign, m_ign, thrust, flow):
    """Eq (1) for one arc: thrust along R(alpha + eps) vhat, drag A and lift B of (3b)."""
    al, ae = math.radians(veh.alpha_deg), math.radians(veh.alpha_deg + veh.eps_deg)
    A = veh.cd * math.cos(al) + veh.cl * math.sin(al)
    B = veh.cl * math.cos(al) - veh.cd * math.sin(al)

    def sensed(t, y):
        u, w = y[2], y[3]
        v = math.hypot(u, w)
        m = m_ign - flow * (t - t_ign)
        k = 0.5 * env.rho0 * math.exp(-y[1] / env.scale_height) * veh.area * v
        au = (thrust * (math.cos(ae) * u - math.sin(ae) * w) / v - k * (A * u + B * w)) / m
        aw = (thrust * (math.sin(ae) * u + math.cos(ae) * w) / v - k * (-B * u + A * w)) / m
        return au, aw

    def f(t, y):
        au, aw = sensed(t, y)
        return [y[2], y[3], au, aw - env.g]
    return f, sensed, al


def _figures(env, arcs):
    """Max q, |a| and axial a (with times) over arcs ``(sol, t_a, t_b, sensed, alpha)``."""
    best = {"q": (-1.0, 0.0), "a": (-1.0, 0.0), "ax": (-1.0, 0.0)}

    def values(arc, t):
        sol, _, _, sensed, al = arc
        y = sol(t)
        v = math.hypot(y[2], y[3])
        au, aw = sensed(t, y)
        eu, ew = y[2] / v, y[3] / v
        axis = (math.cos(al) * eu - math.sin(al) * ew, math.sin(al) * eu + math.cos(al) * ew)
        return {"q": 0.5 * env.rho0 * math.exp(-y[1] / env.scale_height) * v * v,
                "a": math.hypot(au, aw), "ax": au * axis[0] + aw * axis[1]}

    for arc in arcs:
        ts = np.linspace(arc[1], arc[2], 4001)
        vals = [values(arc, t) for t in ts]
        for key in best:
            row = np.array([v[key] for v in vals])
            i = int(np.argmax(row))
            if row[i] > best[key][0]:
                best[key] = (row[i], ts[i])
            if 0 < i < ts.size - 1:
                r = minimize_scalar(lambda t: -values(arc, t)[key], bounds=(ts[i - 1], ts[i + 1]),
                                    method="bounded", options={"xatol": 1e-10})
                if -r.fun > best[key][0]:
                    best[key] = (-r.fun, r.x)
    return best


def _ivp(f, t_a, t_b, y0, **kw):
    return solve_ivp(f, (t_a, t_b), y0, method="DOP853", rtol=1e-12, atol=1e-9,
                     dense_output=True, **kw)


def _paper_regular_reference():
    c = PAPER
    v, la, env = c.vehicle, c.launch, c.environment
    f, sensed, al = _free_rhs(env, v, la.t0, v.m0, v.thrust, v.mass_flow)
    t1 = la.t0 + v.propellant_mass / v.mass_flow
    sol = _ivp(f, la.t0, t1, [la.x0, la.z0, la.u0, la.w0])
    return _figures(env, [(sol.sol, la.t0, t1, sensed, al)]), sol.sol


def _two_stage_reference():
    c = TWO_STAGE
    env, la = c.environment, c.launch
    s1, s2 = c.stages[0].vehicle, c.stages[1].vehicle
    assert s1.alpha_deg == 0.0 and s1.eps_deg == 0.0 and s1.cl == 0.0  # the rise below assumes it

    def rise(t, y):  # vertical, from rest
        m = s1.m0 - s1.mass_flow * t
        q_s = 0.5 * env.rho0 * math.exp(-y[1] / env.scale_height) * s1.area * y[3] ** 2
        return [0.0, y[3], 0.0, (s1.thrust - q_s * s1.cd) / m - env.g]

    kick = lambda t, y: y[3] - la.kick_speed  # noqa: E731
    kick.terminal = True
    r = _ivp(rise, 0.0, 100.0, [0.0, 0.0, 0.0, 0.0], events=kick)
    tk, yk = r.t_events[0][0], r.y_events[0][0]
    k = math.radians(la.kick_deg)
    y = [yk[0], yk[1], yk[3] * math.sin(k), yk[3] * math.cos(k)]
    t1 = s1.propellant_mass / s1.mass_flow
    f1, sen1, _ = _free_rhs(env, s1, 0.0, s1.m0, s1.thrust, s1.mass_flow)
    a1 = _ivp(f1, tk, t1, y)
    m_coast = s1.m0 - s1.propellant_mass - c.stages[0].jettison_mass
    tc = t1 + c.stages[0].coast_time
    fc, senc, _ = _free_rhs(env, s1, t1, m_coast, 0.0, 0.0)
    ac = _ivp(fc, t1, tc, a1.y[:, -1])
    t2 = tc + s2.propellant_mass / s2.mass_flow
    f2, sen2, _ = _free_rhs(env, s2, tc, m_coast, s2.thrust, s2.mass_flow)
    a2 = _ivp(f2, tc, t2, ac.y[:, -1])
    assert a2.y[1, -1] > 2.9e5  # the flight of the example (stage 2 burns out near 301 km)
    # the sensed acceleration on the vertical rise (from rest) is w' + g
    rise_sensed = lambda t, y: (0.0, rise(t, y)[3] + env.g)  # noqa: E731
    arcs = [(a1.sol, tk, t1, sen1, 0.0), (ac.sol, t1, tc, senc, 0.0), (a2.sol, tc, t2, sen2, 0.0)]
    best = _figures(env, arcs)
    # the rise: q and a grow with the speed, so their maxima there are at its end (the kick)
    return best, (r.sol, rise_sensed, tk)


def _check(traj, ref):
    assert traj.max_q == pytest.approx(ref["q"][0], rel=1e-8)
    assert abs(traj.t_max_q - ref["q"][1]) < 1e-4
    assert traj.z_max_q == pytest.approx(float(traj(ref["q"][1]).z), rel=1e-7)
    assert traj.max_accel_g == pytest.approx(ref["a"][0] / G0, rel=1e-8)
    assert abs(traj.t_max_accel_g - ref["a"][1]) < 1e-4
    assert traj.max_axial_accel_g == pytest.approx(ref["ax"][0] / G0, rel=1e-8)
    assert abs(traj.t_max_axial_accel_g - ref["ax"][1]) < 1e-4
    assert traj.max_mach is None


@pytest.mark.parametrize("method", ["III", "I", "II", "numeric"])
def test_paper_regular_against_dop853(method):
    ref, _ = _paper_regular_reference()
    traj = gt.simulate(PAPER, method, tol=1e-12)
    _check(traj, ref)
    # the figures: near 285 kPa at t = 100 s, about 7x a launcher's (the 26 km scale height)
    assert 280e3 < traj.max_q < 290e3 and 98.0 < traj.t_max_q < 101.0
    # the acceleration peaks at burn-out, where the mass is least
    assert traj.t_max_accel_g == pytest.approx(traj.burnout.t, abs=1e-9)


def test_two_stage_against_dop853():
    ref, (rise, rise_sensed, tk) = _two_stage_reference()
    traj = gt.simulate(TWO_STAGE, tol=1e-12)
    _check(traj, ref)
    # the max acceleration is at the first staging (150 s), from the burning side of the jump
    assert traj.t_max_accel_g == pytest.approx(150.0, abs=1e-9)
    assert traj.max_accel_g > 5.0
    # and nothing on the vertical rise exceeds it
    assert rise_sensed(tk, rise(tk))[1] / G0 < traj.max_accel_g


def test_figures_are_lazy_and_cached(monkeypatch):
    import gravturn.trajectory.result as result
    calls = []
    for name in ("ascent_of", "notes_of"):
        real = getattr(result, name)
        monkeypatch.setattr(result, name, lambda traj, real=real, name=name:
                            calls.append(name) or real(traj))
    traj = gt.simulate(PAPER, tol=1e-10)
    assert calls == []  # neither the figures nor the notes made by simulate
    a = traj.ascent
    assert traj.ascent is a and traj.max_q == a.max_q
    assert calls == ["ascent_of"]  # made once, on first use


def test_to_dict_has_the_figures_and_notes():
    d = gt.simulate(PAPER, tol=1e-10).to_dict()
    for k in ("max_q", "t_max_q", "z_max_q", "max_accel_g", "t_max_accel_g",
              "max_axial_accel_g", "t_max_axial_accel_g", "max_mach", "notes",
              "gravturn_version"):
        assert k in d
    assert d["max_mach"] is None and d["gravturn_version"] == gt.__version__
    assert any("kPa" in n for n in d["notes"])


def test_notes_flying_backwards():
    traj = gt.simulate(gt.preset("paper"))
    note = [n for n in traj.notes if "passed 90 deg" in n]
    assert len(note) == 1 and "backwards" in note[0]
    t = float(note[0].split("t = ")[1].split(" s")[0])
    assert traj(t - 0.01).gamma_deg < 90.0 < traj(t + 0.01).gamma_deg
    assert traj.end.x < 0.0


def test_notes_low_burnout_and_none_for_a_normal_flight():
    # the paper-regular vehicle launched at 71.03 deg (the low u1 = 2000 m/s root of
    # 'gravturn solve --preset paper-regular --target u1=2000 --free launch_angle') burns out low
    low = gt.simulate(gt.preset("paper-regular", ["launch.gamma_deg=71.0325"]))
    assert low.burnout is not None and 0.0 < low.burnout.z < 2000.0
    assert f"burn-out below 2 km (z1 = {low.burnout.z:.6g} m)" in low.notes
    assert not any("90 deg" in n for n in low.notes)
    assert gt.simulate(TWO_STAGE).notes == ()


# --- the figures and notes in every report ----------------------------------------------------

def test_text_report_and_csv_show_the_figures():
    from gravturn.report import simulate_report, trajectory_csv
    traj = gt.simulate(gt.preset("paper"))
    text = simulate_report(traj)
    assert f"{traj.max_q / 1e3:.6g} kPa at t = {traj.t_max_q:.6f} s" in text
    assert f"{traj.max_accel_g:.4f} g" in text and "max Mach number" in text
    for n in traj.notes:
        assert f"note: {n}" in text
    csv_text = trajectory_csv(traj, 11, comments=True)
    head = [ln for ln in csv_text.splitlines() if ln.startswith("#")]
    assert head[0] == f"# max_q [Pa] = {traj.max_q!r}" and "# max_mach = none" in head
    assert sum(ln.startswith("# note: ") for ln in head) == len(traj.notes) == 2
    header = csv_text.splitlines()[len(head)].split(",")
    assert header[6] == "gamma_deg [deg]"  # the sweep CSV's (and the API's) name
    # without comments the CSV starts with its header, as before
    assert trajectory_csv(traj, 11).splitlines()[0].split(",")[0] == "t [s]"


def test_repr_fits_a_screen_and_html_is_self_contained():
    import html.parser

    class Check(html.parser.HTMLParser):
        def __init__(self):
            super().__init__()
            self.stack, self.srcs, self.text = [], [], []

        def handle_starttag(self, tag, attrs):
            if tag not in ("img", "br"):
                self.stack.append(tag)
            a = dict(attrs)
            for k in ("src", "href"):
                if k in a:
                    self.srcs.append(a[k])

        def handle_endtag(self, tag):
            if tag in ("img", "br"):  # void elements (<img/> reports an end tag too)
                return
            assert self.stack and self.stack.pop() == tag, tag

        def handle_data(self, data):
            self.text.append(data)

    for case in (gt.preset("paper"), TWO_STAGE):
        traj = gt.simulate(case)
        lines = repr(traj).splitlines()
        assert len(lines) <= 5 and max(map(len, lines)) <= 100
        assert lines[0].startswith("<Trajectory") and lines[-1].endswith(">")
        p = Check()
        p.feed(traj._repr_html_())
        p.close()
        assert p.stack == []
        assert all(s.startswith("data:image/png;base64,") for s in p.srcs)
        text = " ".join(p.text)
        assert f"{traj.max_q / 1e3:.6g} kPa" in text and f"{traj.burnout.z:.3f} m" in text
        for n in traj.notes:
            assert n in text
