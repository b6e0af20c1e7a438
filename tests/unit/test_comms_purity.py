"""The comms maths layer never imports simpy (only the transport does)."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

import spherex_des.comms

PURE = ["budget", "links", "routing", "scheduler", "trains", "pipeline", "packets"]


@pytest.mark.parametrize("module", PURE)
def test_pure_module_does_not_import_simpy(module: str) -> None:
    path = Path(spherex_des.comms.__file__).parent / f"{module}.py"
    tree = ast.parse(path.read_text(encoding="utf-8"))
    names = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names |= {a.name.split(".")[0] for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module:
            names.add(node.module.split(".")[0])
            if node.module.startswith("spherex_des.comms."):
                assert node.module.rsplit(".", 1)[1] in PURE
    assert "simpy" not in names
