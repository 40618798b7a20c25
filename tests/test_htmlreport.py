"""The HTML report: one self-contained page (no external resources), well-formed, with the
case, burn-out, ascent figures, the figures, the segment table and the notes; opened in a real
headless Chromium (skipped without /usr/bin/chromium): a screenshot that shows the figures, no
console errors, no network requests."""

import base64
import re
import subprocess
from pathlib import Path

import numpy as np
import pytest

import gravturn as gt
from gravturn.htmlreport import report_html, write_report

from test_display import parse

CHROMIUM = Path("/usr/bin/chromium")
FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync"]


@pytest.fixture(scope="module")
def page(tmp_path_factory):
    pytest.importorskip("matplotlib")
    path = tmp_path_factory.mktemp("report") / "report.html"
    assert write_report(gt.preset("paper"), path, tol=1e-12) == path
    return path


def test_the_page_is_self_contained_and_complete(page):
    text = page.read_text(encoding="utf-8")
    assert text.startswith("<!DOCTYPE html>")
    p = parse(text.split("\n", 1)[1].replace("<style>", "").replace("</style>", ""))
    assert all(v.startswith("data:") for k, v in p.attrs if k in ("src", "href"))  # data: only
    assert "@import" not in text and "url(" not in text and "<script" not in text
    words = " ".join(p.text)
    traj = gt.simulate(gt.preset("paper"), tol=1e-12)
    assert f"{traj.burnout.z:.3f} m" in words and f"{traj.max_q / 1e3:.6g} kPa" in words
    assert f"Segments ({len(traj.segments)})" in words
    for s in traj.segments:
        assert f"{s.t_end:.6f}" in words
    for n in traj.notes:
        assert n in words
    imgs = [v for k, v in p.attrs if k == "src"]
    assert len(imgs) == 2
    for src in imgs:
        assert base64.b64decode(src.split(",", 1)[1])[:8] == b"\x89PNG\r\n\x1a\n"


def test_report_html_escapes_the_case_name():
    case = gt.preset("paper-regular")
    import dataclasses
    case = dataclasses.replace(case, name='<script>alert("x")</script>')
    traj = gt.simulate(case, tol=1e-8)
    text = report_html(traj)
    assert "<script>" not in text and "&lt;script&gt;" in text


def _chromium(args, tmp_path):
    prof = tmp_path / "profile"
    prof.mkdir(exist_ok=True)
    return subprocess.run([str(CHROMIUM), *FLAGS, f"--user-data-dir={prof}", *args],
                          capture_output=True, text=True, timeout=180, cwd=tmp_path)


@pytest.mark.skipif(not CHROMIUM.exists(), reason="needs /usr/bin/chromium")
def test_chromium_shows_the_figures(page, tmp_path):
    from matplotlib.image import imread
    shot = tmp_path / "shot.png"
    r = _chromium([f"--screenshot={shot}", "--window-size=1200,2000", page.as_uri()], tmp_path)
    assert shot.exists(), r.stderr
    print(f"screenshot: {shot}")
    img = imread(shot)
    assert img.shape[:2] == (2000, 1200)
    rgb = (img[..., :3] * 255).astype(np.uint8).reshape(-1, 3)
    assert _colours(rgb) > 500  # not blank
    fig_area = (img[300:1400, :, :3] * 255).astype(np.uint8).reshape(-1, 3)  # the figures
    assert _colours(fig_area) > 200
    assert (fig_area < 128).any()  # dark lines and text, not an empty page


def _colours(rgb):
    """How many distinct colours the (n, 3) uint8 rows hold (``len(np.unique(rgb, axis=0))``,
    each row packed into one integer: a second less per call)."""
    return len(np.unique(rgb.astype(np.uint32) @ np.array([1 << 16, 1 << 8, 1], np.uint32)))


@pytest.mark.skipif(not CHROMIUM.exists(), reason="needs /usr/bin/chromium")
def test_chromium_logs_no_console_error_and_no_request(page, tmp_path):
    r = _chromium(["--enable-logging=stderr", "--v=0", "--dump-dom", page.as_uri()], tmp_path)
    assert r.returncode == 0, r.stderr
    dom = r.stdout
    assert "gravturn report" in dom and "Segments" in dom
    assert not re.findall(r"""(?:src|href)\s*=\s*["']?https?://""", dom)
    console = [l for l in r.stderr.splitlines() if "CONSOLE" in l or "Uncaught" in l]
    assert console == []
    net = [l for l in r.stderr.splitlines()
           if re.search(r"https?://", l) and "dbus" not in l.lower()]
    assert net == [], net


def test_cli_report_writes_the_page_and_refuses_other_extensions(tmp_path, capsys):
    from gravturn.cli import main
    out = tmp_path / "r.html"
    assert main(["report", "--preset", "paper-regular", "-o", str(out)]) == 0
    assert capsys.readouterr().err.strip() == f"gravturn: wrote {out}"
    page = out.read_text(encoding="utf-8")
    assert page.lstrip().lower().startswith("<!doctype html")
    assert "burn-out" in page and "max dynamic pressure" in page
    assert main(["report", "--preset", "paper-regular", "-o", str(tmp_path / "r.png")]) == 2
    assert not (tmp_path / "r.png").exists()
    assert main(["report", "--preset", "paper-regular", "-o", str(out), "--no-clobber"]) == 2
