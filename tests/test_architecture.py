"""The layers of the package hold (import-linter's contracts in pyproject.toml): the kernels
at the bottom, the engine on its own, the configuration below the runs, the CLI on top, and
no import cycle among the modules."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


def test_import_linter_contracts_are_kept():
    pytest.importorskip("importlinter")
    exe = Path(sys.executable).with_name("lint-imports")
    cmd = [str(exe)] if exe.exists() else [sys.executable, "-m", "importlinter.cli"]
    out = subprocess.run(cmd + ["--config", str(ROOT / "pyproject.toml"), "--no-cache"], cwd=ROOT,
                         capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stdout[-3000:] + out.stderr[-2000:]
    assert "0 broken" in out.stdout


def test_no_import_cycles():
    """The modules' gravturn imports (module level and inside functions) form no cycle.

    The package's own ``__init__`` (which imports its parts by design) is left out of the graph;
    a subpackage and its own modules (gravturn.tpbvp and gravturn.tpbvp.solver) are not cycles
    between parts either."""
    grimp = pytest.importorskip("grimp")
    graph = grimp.build_graph("gravturn", cache_dir=None)
    nodes = sorted(m for m in graph.modules if m != "gravturn")
    edges = {m: {o for o in graph.find_modules_directly_imported_by(m)
                 if o != "gravturn" and not (o.startswith(m + ".") or m.startswith(o + "."))}
             for m in nodes}
    assert len(nodes) > 30 and sum(map(len, edges.values())) > 100  # the graph was read
    index, low, stack, on, sccs = {}, {}, [], set(), []

    def visit(v):  # Tarjan's strongly connected components
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in edges[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                sccs.append(sorted(comp))
    for v in nodes:
        if v not in index:
            visit(v)
    assert not sccs, f"import cycles: {sccs}"


def test_the_docs_table_of_methods_is_the_registry():
    """docs/index.md's table of methods lists every method of gravturn.methods.METHODS, in
    order, with where the paper gives it; the CLI's --method choices are the registry's."""
    import re
    from pathlib import Path

    from gravturn.cli import build_parser
    from gravturn.methods import METHODS

    text = (Path(__file__).resolve().parent.parent / "docs" / "index.md").read_text()
    rows = [ln for ln in text.splitlines() if re.match(r"\s*\| `[A-Za-z]+` \|", ln)]
    assert [re.search(r"`([A-Za-z]+)`", r).group(1) for r in rows] == list(METHODS)
    for row, m in zip(rows, METHODS.values()):
        assert m.paper in row, (m.name, row)
    sub = build_parser()._subparsers._group_actions[0].choices["simulate"]
    method = next(a for a in sub._actions if a.dest == "method")
    assert tuple(method.choices) == tuple(METHODS)
