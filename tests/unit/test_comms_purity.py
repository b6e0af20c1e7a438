"""The comms maths layer never imports simpy (only the transport does)."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

import spherex_des.comms

PURE = ["radio.budget", "radio.interference", "radio.interference_map", "radio.kinds", "radio.ofdma",
        "radio.reuse_matrix",
        "radio.links", "radio.mcs", "radio.rock_memo", "radio.rock_traversal",
        "radio.routing", "radio.scheduler", "radio.tunnel", "radio.tunnel_path", "radio.weights",
        "transport.kernels.trains", "analysis.pipeline", "transport.messages", "transport.kernels.packet_queue"]


@pytest.mark.parametrize("module", PURE)
def test_pure_module_does_not_import_simpy(module: str) -> None:
    path = Path(spherex_des.comms.__file__).parent.joinpath(*module.split(".")).with_suffix(".py")
    tree = ast.parse(path.read_text(encoding="utf-8"))
    names = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names |= {a.name.split(".")[0] for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module:
            names.add(node.module.split(".")[0])
            if node.module.startswith("spherex_des.comms."):
                inside = node.module.removeprefix("spherex_des.comms.")
                assert inside in PURE or all(f"{inside}.{a.name}" in PURE for a in node.names)
    assert "simpy" not in names
