"""A run books its radio energy as ``comms.tx_energy_model`` says, at the robots' draws; the metrics sum it."""

from __future__ import annotations

from typing import Any

import pytest

from spherex_des import load_scenario, simulate
from spherex_des.events import Event

SHORT = ["mission.max_iterations=2", "mission.duration_s=1800", "robots.count=6"]


def radio_records(overrides: list[str]) -> tuple[list[Event], dict[str, Any]]:
    result = simulate(load_scenario("paper_case1", [*SHORT, *overrides]))
    return [e for e in result.events if e.kind in ("msg_forwarded", "radio_rx")], result.metrics


def test_on_air_books_the_draw_of_the_band_held_for_the_time_on_the_air() -> None:
    # with the fixed part the whole draw, every second on the air costs radio_tx_power_w, whatever the band held
    records, metrics = radio_records(["comms.tx_energy_model=on_air", "robots.radio_tx_power_w=2.0",
                                      "robots.radio_tx_fixed_power_w=2.0"])
    sent = [e for e in records if e.kind == "msg_forwarded" and e.robot is not None]
    assert sent and any(e["on_air_s"] > 0.0 for e in sent)
    for e in sent:
        assert e["energy_wh"] == pytest.approx(2.0 * e["on_air_s"] / 3600.0, rel=1e-12)
    heard = [e for e in records if e.kind == "radio_rx"]
    assert heard
    for e in heard:
        assert e["energy_wh"] == pytest.approx(0.5 * e["duration_s"] / 3600.0, rel=1e-12)
    assert metrics["energy_by_activity_wh"]["radio_tx"] == pytest.approx(sum(e["energy_wh"] for e in sent))


def test_elapsed_books_the_full_band_draw_for_the_elapsed_time() -> None:
    records, metrics = radio_records(["comms.tx_energy_model=elapsed"])
    sent = [e for e in records if e.kind == "msg_forwarded" and e.robot is not None]
    assert sent and all("on_air_s" not in e.fields for e in sent)
    for e in sent:
        assert e["energy_wh"] == pytest.approx(1.5 * e["duration_s"] / 3600.0, rel=1e-12)
    assert metrics["energy_by_activity_wh"]["radio_tx"] == pytest.approx(sum(e["energy_wh"] for e in sent))


def test_a_fixed_part_above_the_full_draw_is_bad_input() -> None:
    from spherex_des.scenario.errors import ScenarioError

    with pytest.raises(ScenarioError, match="radio_tx_fixed_power_w"):
        load_scenario("paper_case1", ["robots.radio_tx_fixed_power_w=1.6"])
