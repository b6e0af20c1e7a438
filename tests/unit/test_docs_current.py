"""docs/scenarios.md is generated from the schema and must be current."""

from __future__ import annotations

from pathlib import Path

from spherex_des.scenario.docs import render

DOC = Path(__file__).resolve().parents[2] / "docs" / "scenarios.md"


def test_scenario_reference_is_current() -> None:
    assert DOC.read_text() == render(), "docs/scenarios.md is stale: run `make docs`"


def test_every_key_has_a_description() -> None:
    text = render()
    rows = [line for line in text.splitlines() if line.startswith("| `")]
    assert rows
    assert all(not line.rstrip().endswith("|  |") for line in rows)
