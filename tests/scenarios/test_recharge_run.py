"""Robots with rechargeable batteries charge from the laser beam while they wait for their turn."""

from __future__ import annotations

import pytest

from spherex_des import load_scenario
from spherex_des.simulation import RunResult, Simulation

SMALL = ["robots.count=4", "mission.max_iterations=6"]
RECHARGEABLE = [*SMALL, "robots.battery_kind=rechargeable"]


def run(overrides: list[str]) -> tuple[Simulation, RunResult]:
    sim = Simulation(load_scenario("lunar_pit_mirrors", overrides))
    return sim, sim.run()


def moves(result: RunResult) -> list[tuple[float, int | None, list[float]]]:
    return [(e.t, e.robot, e["to"]) for e in result.events if e.kind in ("hop", "roll")]


@pytest.fixture(scope="module")
def runs() -> dict[str, tuple[Simulation, RunResult]]:
    return {"primary": run(SMALL), "rechargeable": run(RECHARGEABLE)}


def test_recharged_energy_is_booked_in_the_batteries_and_the_metric(
        runs: dict[str, tuple[Simulation, RunResult]]) -> None:
    sim, result = runs["rechargeable"]
    assert sim.world is not None
    m = result.metrics
    charged = sum(rb.battery.charged_wh for rb in sim.world.team.robots)
    assert m["energy_recharged_wh"] > 0.0
    assert m["energy_recharged_wh"] == pytest.approx(charged, rel=1e-12)
    sessions = [e for e in result.events if e.kind == "recharge"]
    assert m["recharge_sessions"] == len(sessions) > 0
    assert m["recharge_time_s"] == pytest.approx(sum(e["duration_s"] for e in sessions))
    for rb in sim.world.team.robots:
        b = rb.battery
        # exact bookkeeping: launch charge + charged - everything drawn = what is left, never above capacity
        assert b.initial_wh + b.charged_wh - sum(b.drawn_wh.values()) == pytest.approx(b.level_wh, abs=1e-9)
        assert b.level_wh <= b.capacity_wh + 1e-9
    # the laser beam never shines for a robot's cells without a mirror in its sight, and never beyond the source
    assert all(0.0 < e["power_w"] <= 0.28 * 50.0 for e in sessions if e["duration_s"] > 0.0)


def test_one_robot_in_the_beam_at_a_time(runs: dict[str, tuple[Simulation, RunResult]]) -> None:
    _sim, result = runs["rechargeable"]
    open_by: int | None = None
    for e in result.events:
        if e.kind == "recharge_start":
            assert open_by is None
            open_by = e.robot
        elif e.kind == "recharge":
            assert open_by == e.robot
            open_by = None


def test_charging_while_waiting_does_not_change_the_exploration(
        runs: dict[str, tuple[Simulation, RunResult]]) -> None:
    _s, primary = runs["primary"]
    _r, rechargeable = runs["rechargeable"]
    assert primary.metrics["energy_recharged_wh"] == 0.0
    assert not [e for e in primary.events if e.kind.startswith("recharge")]
    assert moves(primary) == moves(rechargeable)
    # the rechargeable team ends with more energy: what it drew is the same, what came back is extra
    assert rechargeable.metrics["energy_used_wh"] == pytest.approx(primary.metrics["energy_used_wh"])


def test_no_recharge_before_the_sun_clears_the_rim() -> None:
    # sunlight instead of the laser: the default schedule keeps the Sun under the 52.9 degree rim for 9.8 h,
    # longer than this short mission
    _sim, result = run([*RECHARGEABLE, "relays.source=sun"])
    changes = [(e.t, e["lit"]) for e in result.events if e.kind == "beam_change"]
    assert changes == [(0.0, False)]
    assert result.metrics["sim_time_s"] < 9.8 * 3600.0
    assert result.metrics["energy_recharged_wh"] == 0.0
    assert not [e for e in result.events if e.kind.startswith("recharge")]
