"""Long run: 2 x 10^6 SimPy events with the log streamed to disk; memory stays flat (slow; ``make test-slow``)."""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import pytest

TOOL = Path(__file__).resolve().parents[2] / "tools" / "soak.py"


@pytest.mark.slow
def test_soak_million_events_flat_memory(tmp_path: Path) -> None:
    spec = importlib.util.spec_from_file_location("soak", TOOL)
    assert spec is not None and spec.loader is not None
    soak = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(soak)
    figures = soak.soak(2_000_000, tmp_path)
    print(json.dumps(figures))
    assert figures["events_processed"] >= 2_000_000
    lines = (tmp_path / "events.jsonl").read_text().splitlines()
    assert len(lines) == figures["event_records"] and json.loads(lines[-1])["kind"] == "mission_end"
    # flat over the second half (10^6 events and more): under 4 MiB per 10^6 events
    assert figures["rss_growth_kib_per_1e6_events"] < 4096
