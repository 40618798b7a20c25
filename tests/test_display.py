"""Jupyter forms: _repr_html_ is a compact, escaped, well-formed table without external
resources, and __repr__ fits a screen (<= 6 lines of <= 100 characters)."""

import base64
import html.parser
import re
from types import SimpleNamespace as NS

import numpy as np
import pytest

import gravturn as gt
from gravturn import display

PAPER = gt.preset("paper-regular")
VOID = {"img", "br", "hr", "meta", "input", "link", "col", "area", "base", "source", "wbr"}


class _Tags(html.parser.HTMLParser):
    """Checks that every element is closed in order; collects text, tags and attributes."""

    def __init__(self):
        super().__init__()
        self.stack, self.tags, self.attrs, self.text, self.errors = [], [], [], [], []

    def handle_starttag(self, tag, attrs):
        self.tags.append(tag)
        self.attrs += attrs
        if tag not in VOID:
            self.stack.append(tag)

    def handle_startendtag(self, tag, attrs):
        self.tags.append(tag)
        self.attrs += attrs

    def handle_endtag(self, tag):
        if not self.stack or self.stack.pop() != tag:
            self.errors.append(tag)

    def handle_data(self, data):
        self.text.append(data)


def parse(text, urls_in_text=False):
    p = _Tags()
    p.feed(text)
    p.close()
    assert p.errors == [] and p.stack == [], (p.errors, p.stack)
    assert not {"script", "link", "iframe", "style"} & set(p.tags)
    for name, value in p.attrs:  # no external resources
        if name in ("src", "href"):
            assert value.startswith("data:"), value
    if not urls_in_text:
        assert not re.search(r"https?://", text)
    return p


def screen(text):
    lines = text.splitlines()
    assert 1 <= len(lines) <= 6 and max(len(l) for l in lines) <= 100, text
    return lines


@pytest.fixture(scope="module")
def solved():
    return gt.solve(PAPER, "u1=2000", "launch_angle=78:86", points=15)


@pytest.fixture(scope="module")
def infeasible():
    return gt.solve(PAPER, "u1=5000", "launch_angle=78:86", points=15)


def test_table_html_escapes_everything():
    p = parse(display.table_html("a <b> & c", [("<script>x</script>", '1 "m"'), ("n", "&amp;")],
                                 header=("<q>", "v"), note="</table>"))
    text = "".join(p.text)
    assert "<script>x</script>" in text and "&amp;" in text and "</table>" in text
    assert p.tags.count("td") == 4 and "script" not in p.tags


def test_solve_result_html_and_repr(solved, infeasible):
    for r in (solved, infeasible):
        p = parse(r._repr_html_())
        text = " ".join(p.text)
        assert r.status.code in text and "u1 = 2000 m/s" in text or "u1 = 5000 m/s" in text
        lines = screen(repr(r))
        assert lines[0].startswith("<TPBVPResult " + r.status.code)
    text = " ".join(parse(solved._repr_html_()).text)
    assert f"{solved.solutions[0].free['launch_angle']:.10g}" in text
    assert "launch_angle [deg]" in text and "u1 [m/s]" in text
    assert f"{solved.solutions[0].free['launch_angle']:.10g} deg" in repr(solved)
    # the long infeasible verdict is wrapped at words: every number of it survives whole
    nums = re.findall(r"-?\d+(?:\.\d+)?", infeasible.verdict)
    flat = " ".join(l.strip() for l in repr(infeasible).splitlines())
    assert all(n in re.findall(r"-?\d+(?:\.\d+)?", flat) for n in nums)


def test_envelope_html_and_repr(solved):
    env = solved.envelope
    text = " ".join(parse(env._repr_html_()).text)
    assert f"{env.max:.8g} m/s" in text and f"{env.argmax:.8g} deg" in text
    lines = screen(repr(env))
    assert lines[0].startswith("<Envelope of u1 [m/s] over launch_angle 78..86 deg")


def test_sweep_html_and_repr():
    res = gt.sweep(PAPER, {"launch.gamma_deg": np.linspace(60, 89, 10)}, tol=1e-8,
                   progress=False)
    p = parse(res._repr_html_())
    text = " ".join(p.text)
    assert "launch.gamma_deg" in text and "z [m]" in text
    assert f"{res.summary()['stats']['z']['mean']:.6g}" in text
    lines = screen(repr(res))
    assert lines[0].startswith("<SweepResult 10 points")
    z = next(l for l in lines if l.strip().startswith("z:"))
    m = re.search(r"mean (-?\d+\.?(\d*)) m, std (\d+\.?(\d*)) m", z)
    assert m and len(m.group(2)) == len(m.group(4)) and "e+" not in z  # one format
    mc = gt.monte_carlo(PAPER, {"vehicle.thrust": ("normal", 1e5)}, samples=8, seed=1,
                        tol=1e-8, progress=False)
    assert "Monte Carlo" in repr(mc) and "seed" in " ".join(parse(mc._repr_html_()).text)
    screen(repr(mc))


def test_trajectory_html_with_and_without_figure():
    traj = gt.simulate(PAPER, tol=1e-10)
    p = parse(display.trajectory_html(traj, figure=False))
    assert "img" not in p.tags
    text = " ".join(p.text)
    b = traj.burnout
    assert f"{b.z:.3f} m" in text and f"{b.u:.6f} m/s" in text and "burnout" in text
    if getattr(traj, "max_q", None) is not None:
        assert f"{traj.max_q / 1e3:.6g} kPa" in text
    pytest.importorskip("matplotlib")
    p = parse(display.trajectory_html(traj))
    src = dict(p.attrs)["src"]
    assert src.startswith("data:image/png;base64,")
    assert base64.b64decode(src.split(",", 1)[1])[:8] == b"\x89PNG\r\n\x1a\n"


def test_trajectory_html_escapes_a_hostile_message():
    traj = gt.simulate(PAPER, tol=1e-8)
    fake = NS(status=traj.status, burnout=None, end=traj.end, method="<b>III</b>", tol=1e-8,
              message='<img src="http://x/y.png"> & more', t_start=traj.t_start)
    p = parse(display.trajectory_html(fake, figure=False), urls_in_text=True)  # as text only
    assert '<img src="http://x/y.png"> & more' in "".join(p.text)
    assert "end of flight" in "".join(p.text)
