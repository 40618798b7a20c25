"""The documentation: every Python block of every page runs, and the site's structure holds.

Each page's ```python blocks run in order in one namespace (as a reader would paste them), in a
temporary working directory.  The structure checks (nav entries, images, links and anchors
between pages, the API page's targets) are the ones ``mkdocs build --strict`` makes, so that a
broken page is caught without mkdocs installed.
"""

from __future__ import annotations

import importlib
import re
import runpy
import sys
import unicodedata
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
DOCS = ROOT / "docs"
PAGES = sorted(DOCS.glob("*.md"))
FENCE = re.compile(r"^```python\n(.*?)^```", re.M | re.S)


def python_blocks(page: Path) -> list[str]:
    return FENCE.findall(page.read_text(encoding="utf-8"))


def nav_files() -> list[str]:
    """The files named in mkdocs.yml's nav (``  - Title: file.md`` lines)."""
    text = (ROOT / "mkdocs.yml").read_text(encoding="utf-8")
    nav = text.split("\nnav:\n", 1)[1]
    files = []
    for line in nav.splitlines():
        if line and not line.startswith((" ", "-")):
            break  # the next top-level key
        m = re.match(r"\s*-\s*(?:[^:]+:\s*)?(\S+\.md)\s*$", line)
        if m:
            files.append(m.group(1))
    return files


def slug(heading: str) -> str:
    """Python-Markdown's toc slug of a heading."""
    text = re.sub(r"`([^`]*)`", r"\1", heading)
    text = unicodedata.normalize("NFKD", text).encode("ascii", "ignore").decode("ascii")
    text = re.sub(r"[^\w\s-]", "", text).strip().lower()
    return re.sub(r"[-\s]+", "-", text)


def anchors(page: Path) -> set[str]:
    text = FENCE.sub("", page.read_text(encoding="utf-8"))
    text = re.sub(r"^```.*?^```", "", text, flags=re.M | re.S)
    return {slug(m.group(1)) for m in re.finditer(r"^#{1,6}\s+(.+?)\s*$", text, re.M)}


def test_pages_exist_and_nav_is_complete():
    assert PAGES, "docs/*.md missing"
    nav = nav_files()
    assert nav[0] == "index.md"
    for name in nav:
        assert (DOCS / name).is_file(), f"mkdocs.yml nav names a missing page: {name}"
    assert sorted(nav) == sorted(p.name for p in PAGES), "a page is missing from the nav"
    text = (ROOT / "mkdocs.yml").read_text(encoding="utf-8")
    assert re.search(r"^site_dir:\s*site\s*$", text, re.M)
    for js in re.findall(r"^\s*-\s*(javascripts/\S+)\s*$", text, re.M):
        assert (DOCS / js).is_file(), js


@pytest.mark.parametrize("page", PAGES, ids=[p.name for p in PAGES])
def test_links_images_and_anchors(page):
    text = FENCE.sub("", page.read_text(encoding="utf-8"))
    for target in re.findall(r"\]\(([^)\s]+)\)", text):
        if re.match(r"[a-z]+://", target):
            continue
        path, _, anchor = target.partition("#")
        dest = DOCS / path if path else page
        assert dest.exists(), f"{page.name}: broken link {target}"
        if anchor and dest.suffix == ".md":
            assert anchor in anchors(dest), f"{page.name}: no heading for #{anchor} in {dest.name}"


def test_api_page_targets_exist():
    targets = re.findall(r"^:::\s*(\S+)\s*$", (DOCS / "api.md").read_text(encoding="utf-8"), re.M)
    assert "gravturn" in targets and "gravturn.tpbvp" in targets
    for name in targets:
        parts = name.split(".")
        for k in range(len(parts), 0, -1):  # the longest importable prefix, then attributes
            try:
                obj = importlib.import_module(".".join(parts[:k]))
            except ImportError:
                continue
            for attr in parts[k:]:
                obj = getattr(obj, attr)
            break
        else:
            pytest.fail(f"api.md: cannot import {name}")


PAGES_WITH_CODE = [p for p in PAGES if python_blocks(p)]


def _draws(block: str) -> bool:
    return "matplotlib" in block or "plots." in block


@pytest.mark.parametrize("page", PAGES_WITH_CODE, ids=[p.name for p in PAGES_WITH_CODE])
def test_page_code_runs(page, tmp_path, monkeypatch, capsys):
    """The blocks run in order in one namespace; without matplotlib the figure blocks are left
    out (the others still run) and the test is reported as skipped."""
    blocks = python_blocks(page)
    try:
        import matplotlib
        matplotlib.use("Agg")
        have_mpl = True
    except ImportError:
        have_mpl = False
    monkeypatch.chdir(tmp_path)
    namespace: dict = {"__name__": "__docs__"}
    left_out = 0
    try:
        for k, block in enumerate(blocks):
            if _draws(block) and not have_mpl:
                left_out += 1
                continue
            exec(compile(block, f"{page.name}, python block {k + 1}", "exec"), namespace)
    finally:
        plt = sys.modules.get("matplotlib.pyplot")
        if plt is not None:
            plt.close("all")
    assert capsys.readouterr().out  # the blocks print what the page shows
    if left_out:
        pytest.skip(f"{left_out} figure block(s) not run: matplotlib is not installed")


def test_conventions_figure_is_committed():
    assert (DOCS / "img" / "conventions.png").stat().st_size > 10_000
    assert (DOCS / "img" / "make_conventions.py").is_file()


def test_conventions_figure_script(tmp_path):
    pytest.importorskip("matplotlib")
    ns = runpy.run_path(str(DOCS / "img" / "make_conventions.py"), run_name="make_conventions")
    out = tmp_path / "conventions.png"
    ns["main"](out)
    assert out.stat().st_size > 10_000


def test_cli_page_help_blocks_are_current(monkeypatch, capsys):
    """Every `$ gravturn ... --help` block of docs/cli.md is what the command prints (80 columns)."""
    from gravturn.cli import main
    text = (DOCS / "cli.md").read_text(encoding="utf-8")
    blocks = re.findall(r"```text\n\$ gravturn ?(\w*) ?--help\n(.*?)\n```", text, re.S)
    assert len(blocks) >= 6
    monkeypatch.setenv("COLUMNS", "80")
    for cmd, shown in blocks:
        with pytest.raises(SystemExit):
            main(([cmd] if cmd else []) + ["--help"])
        assert capsys.readouterr().out.rstrip() == shown.rstrip(), f"gravturn {cmd} --help"


def _shell_commands():
    """Every `gravturn ...` line of the docs' and README's bash blocks, with its expected exit
    code (0, or the N of a trailing "# exit code N"); a command shown on several pages (the
    tutorial repeats some of docs/cli.md) runs once, named after every page that shows it."""
    pages: dict[tuple[str, int], list[str]] = {}
    for page in PAGES + [ROOT / "README.md"]:
        text = page.read_text(encoding="utf-8")
        for block in re.findall(r"```bash\n(.*?)```", text, re.S):
            for line in block.replace("\\\n", " ").splitlines():
                line = line.strip()
                if not line.startswith("gravturn "):
                    continue
                m = re.search(r"#\s*exit code (\d+)", line)
                cmd = " ".join(line.split("#", 1)[0].split())
                shown = pages.setdefault((cmd, int(m.group(1)) if m else 0), [])
                if page.name not in shown:
                    shown.append(page.name)
    return [pytest.param(cmd, code, id=f"{', '.join(names)}: {cmd[:60]}")
            for (cmd, code), names in pages.items()]


@pytest.mark.parametrize("cmd,code", _shell_commands())
def test_docs_shell_commands_run(cmd, code, tmp_path, monkeypatch, capsys):
    import shlex
    import shutil
    from gravturn.cli import main
    shutil.copytree(ROOT / "examples", tmp_path / "examples")
    monkeypatch.chdir(tmp_path)
    argv = shlex.split(cmd)[1:]
    assert main(argv) == code, capsys.readouterr().err
