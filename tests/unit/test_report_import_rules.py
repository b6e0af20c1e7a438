"""matplotlib and Pillow are imported only under ``spherex_des/report``; the simulation never imports report."""

from __future__ import annotations

import ast
from pathlib import Path

PKG = Path(__file__).resolve().parents[2] / "spherex_des"


def _imports(path: Path) -> set[str]:
    names: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            names.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module:
            names.add(node.module)
    return names


def test_plotting_libraries_only_in_report() -> None:
    offenders = []
    for path in PKG.rglob("*.py"):
        rel = path.relative_to(PKG)
        if rel.parts[0] == "report":
            continue
        if any(n.split(".")[0] in {"matplotlib", "PIL"} for n in _imports(path)):
            offenders.append(str(rel))
    assert offenders == []


def test_only_the_cli_layers_import_report() -> None:
    allowed = {"report", "commands", "terminal"}
    offenders = [str(p.relative_to(PKG)) for p in PKG.rglob("*.py")
                 if p.relative_to(PKG).parts[0] not in allowed
                 and any(n.startswith("spherex_des.report") for n in _imports(p))]
    assert offenders == []
