"""The layout rules of docs/architecture.md, checked on the source (ast; nothing is imported).

* one-way dependencies: ``frequency`` <- ``railmbs`` <- ``validation`` <- ``railmbs_cli``;
* Exudyn only in ``railmbs/``; matplotlib only in the plotting modules;
* no private name (``_x``) of a project module used from another module.

Each rule is also run on a snippet that breaks it, so a rule that cannot fail is caught.
"""
from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("frequency", "railmbs", "validation", "railmbs_cli")
#: package -> project packages it must not import
FORBIDDEN = {
    "frequency": {"railmbs", "validation", "railmbs_cli"},
    "railmbs": {"validation", "railmbs_cli"},
    "validation": {"railmbs_cli"},
    "railmbs_cli": set(),
}
#: modules allowed to import matplotlib (figures only; compute apart from plotting)
PLOTTING = {"frequency/plotting.py", "frequency/ground/plotting.py", "railmbs/plotting.py",
            "validation/plots.py", "validation/report.py"}


def _modules() -> dict[str, ast.Module]:
    return {str(p.relative_to(ROOT)): ast.parse(p.read_text())
            for pkg in PACKAGES for p in sorted((ROOT / pkg).rglob("*.py"))}


def _imported(tree: ast.Module) -> list[tuple[str, list[str]]]:
    """(module, names) of every import statement, also those inside functions."""
    out = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out += [(a.name, []) for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            out.append((node.module, [a.name for a in node.names]))
    return out


def layering_violations(path: str, tree: ast.Module) -> list[str]:
    """Imports breaking the one-way dependencies, Exudyn or matplotlib placement."""
    pkg = path.split("/")[0]
    bad = []
    for mod, _ in _imported(tree):
        top = mod.split(".")[0]
        if top in FORBIDDEN[pkg]:
            bad.append(f"{path} imports {mod}")
        if top == "exudyn" and pkg != "railmbs":
            bad.append(f"{path} imports Exudyn")
        if top == "matplotlib" and path not in PLOTTING:
            bad.append(f"{path} imports matplotlib")
    return bad


def private_violations(path: str, tree: ast.Module) -> list[str]:
    """Private names of project modules imported or reached through a module alias."""
    bad = []
    aliases = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            if node.module.split(".")[0] not in PACKAGES:
                continue
            for a in node.names:
                if a.name.startswith("_") and not a.name.startswith("__"):
                    bad.append(f"{path} imports {node.module}.{a.name}")
                else:
                    aliases.add(a.asname or a.name)
        elif isinstance(node, ast.Import):
            aliases |= {(a.asname or a.name).split(".")[0] for a in node.names
                        if a.name.split(".")[0] in PACKAGES}
    for node in ast.walk(tree):
        if (isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name)
                and node.value.id in aliases and node.attr.startswith("_")
                and not node.attr.startswith("__")):
            bad.append(f"{path} uses {node.value.id}.{node.attr}")
    return bad


def test_the_rules_catch_what_they_forbid():
    bad = ast.parse("import matplotlib\nfrom validation import pipeline\nimport exudyn\n"
                    "from frequency.ground.halfspace import _gauss\n"
                    "from frequency import coupling as c\nc._private(1)\n")
    assert len(layering_violations("frequency/x.py", bad)) == 3
    assert len(private_violations("frequency/x.py", bad)) == 2
    ok = ast.parse("import numpy as np\nfrom frequency import coupling as c\nc.apply_frf(1, 2)\n"
                   "from frequency.coupling import output_psd\n")
    assert layering_violations("railmbs/x.py", ok) == []
    assert private_violations("railmbs/x.py", ok) == []


@pytest.mark.parametrize("rule", [layering_violations, private_violations])
def test_the_packages_follow_the_rules(rule):
    found = [v for path, tree in _modules().items() for v in rule(path, tree)]
    assert found == []
