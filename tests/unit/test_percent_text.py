"""Percentages that do not round a gap away."""

from __future__ import annotations

import pytest

from spherex_des.terminal.percent import percent_text


@pytest.mark.parametrize(("fraction", "text"), [
    (0.589, "58.9"), (1.0, "100.0"), (0.0, "0.0"), (0.99998, "99.998"), (0.9995, "99.95"), (0.99949, "99.9"),
    (0.000004, "0.0004"), (0.5, "50.0"), (1.0 - 1e-12, "100.000000"), (1e-12, "0.000000"),
])
def test_a_gap_is_never_rounded_away(fraction: float, text: str) -> None:
    assert percent_text(fraction) == text


def test_more_decimals_when_asked() -> None:
    assert percent_text(0.12345, 2) == "12.35"
    assert percent_text(0.99999, 2) == "99.999"
    assert percent_text(0.5, 8) == "50.00000000"   # more than the most added: as asked


def test_the_run_summary_does_not_claim_a_whole_floor_it_did_not_map() -> None:
    from rich.console import Console

    from spherex_des.terminal.summary import summary_table

    console = Console(width=200, record=True)
    console.print(summary_table({"scenario": "deep_tube_bases", "seed": 11, "coverage_fraction": 0.99998,
                                 "explored_area_m2": 41_000.0, "stop_reason": "no safe hop left"}, None))
    text = console.export_text()
    assert "99.998 % (41,000.0 m²)" in text and "100.0 %" not in text
