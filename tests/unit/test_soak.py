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


def test_the_growth_listing_names_the_line_that_allocated_between_snapshots() -> None:
    import tracemalloc

    spec = importlib.util.spec_from_file_location("soak", TOOL)
    assert spec is not None and spec.loader is not None
    soak = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(soak)
    tracemalloc.start(1)
    try:
        before = tracemalloc.take_snapshot()
        kept = [bytearray(4096) for _ in range(256)]   # 1 MiB from this line
        after = tracemalloc.take_snapshot()
    finally:
        tracemalloc.stop()
    top = soak.top_growth(after, before, top=3)
    assert top[0]["site"].endswith(f"test_soak.py:{kept_line()}")
    assert 1024 <= top[0]["grew_kib"] < 1100 and top[0]["count"] >= 256
    assert len(kept) == 256


def kept_line() -> int:
    """The line of the allocation above (found from the source, so the test survives edits above it)."""
    text = Path(__file__).read_text(encoding="utf-8").splitlines()
    return next(i for i, line in enumerate(text, 1) if "kept = [bytearray(4096)" in line)
