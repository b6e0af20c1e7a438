"""Mobility and consumables inside full runs: ceiling, scatter, rolling, exhaustion, energy bookkeeping."""

from __future__ import annotations

import math

import pytest

from spherex_des import load_scenario, simulate
from spherex_des.events import Event
from spherex_des.simulation import RunResult

SMALL = ["cave.resolution_m=0.05", "robots.count=4", "mission.max_iterations=3", "comms.rate_bps=1000000.0"]


def run(*extra: str, seed: int = 2) -> RunResult:
    return simulate(load_scenario("paper_case2", [*SMALL, *extra]), seed=seed)


def kinds(events: list[Event], kind: str) -> list[Event]:
    return [e for e in events if e.kind == kind]


def test_low_ceiling_flattens_hops_and_keeps_them_below_it() -> None:
    free = run()
    low = run("cave.ceiling_height_m=1.2")
    limit = 1.2 - (2 * 0.15 + 0.1)
    hops = kinds(low.events, "hop")
    assert hops and any(e["ceiling_limited"] for e in hops)
    assert all(e["apex_m"] <= limit + 1e-3 for e in hops)
    assert not any(e["ceiling_limited"] for e in kinds(free.events, "hop"))
    assert max(e["apex_m"] for e in kinds(free.events, "hop")) > limit


def test_ceiling_lower_than_the_robot_refuses_every_hop() -> None:
    res = run("cave.ceiling_height_m=0.35")
    assert not kinds(res.events, "hop")
    refused = kinds(res.events, "hop_refused")
    assert refused and all("ceiling too low" in e["reason"] for e in refused)
    assert res.metrics["hops_refused"] == len(refused)


def test_paper_variant_ignores_the_ceiling() -> None:
    res = run("cave.ceiling_height_m=0.35", "robots.hop_ceiling_check=false")
    assert kinds(res.events, "hop")


def test_landing_scatter_records_target_and_actual_and_is_deterministic() -> None:
    a = run("robots.hop_scatter_fraction=0.05")
    b = run("robots.hop_scatter_fraction=0.05")
    assert a.metrics["event_log_sha256"] == b.metrics["event_log_sha256"]
    hops = kinds(a.events, "hop")
    assert all(math.dist(e["to"][:2], e["target"][:2]) == pytest.approx(e["scatter_m"]) for e in hops)
    assert any(e["scatter_m"] > 0 for e in hops)
    exact = kinds(run().events, "hop")
    assert all(e["to"] == e["target"] and e["scatter_m"] == 0.0 for e in exact)


def test_short_level_moves_roll_on_battery_only() -> None:
    res = run("robots.roll_max_m=3.0")
    rolls = kinds(res.events, "roll")
    assert rolls and all(e["distance_m"] <= 3.0 for e in rolls)
    for e in rolls:
        assert e["duration_s"] == pytest.approx(e["distance_m"] / 0.05)
        assert e["energy_wh"] == pytest.approx(3.0 * e["duration_s"] / 3600.0)
    assert res.metrics["rolls"] == len(rolls)
    assert all(e["distance_m"] > 3.0 for e in kinds(res.events, "hop"))


def test_flat_battery_stops_the_robot_where_it_is() -> None:
    res = run("robots.battery_wh=0.1")
    ev = res.events
    lost = kinds(ev, "robot_lost")
    assert {e.robot for e in lost} == {1, 2, 3, 4}
    assert all(e["cause"] == "battery exhausted" for e in lost)
    for e in lost:
        before = [x for x in ev if x.robot == e.robot and x.kind == "battery_exhausted"]
        assert before and before[0].t == e.t
        later = [x for x in ev if x.robot == e.robot and x.t > e.t and x.kind in ("hop", "scan", "msg_forwarded")]
        assert not later
    assert res.metrics["exploration_end"] == "no robots left"


def test_propellant_reserve_is_never_broken() -> None:
    res = run("robots.propellant_kg=0.01", "robots.propellant_reserve_kg=0.002")
    hops = kinds(res.events, "hop")
    assert all(e["propellant_left_kg"] >= 0.002 for e in hops)
    assert kinds(res.events, "propellant_exhausted")
    assert res.metrics["exploration_end"] == "propellant exhausted"
    assert res.metrics["propellant_used_kg"] == pytest.approx(sum(e["propellant_kg"] for e in hops))


def test_energy_bookkeeping_adds_up_per_robot() -> None:
    scenario = load_scenario("paper_case2", SMALL)
    res = simulate(scenario, seed=3)
    by_activity = res.metrics["energy_by_activity_wh"]
    assert set(by_activity) >= {"hop", "scan", "radio_tx", "survival"}
    assert sum(by_activity.values()) == pytest.approx(res.metrics["energy_used_wh"])
    # survival: every robot drew 0.5 W for the whole run
    t_end = res.metrics["sim_time_s"]
    assert by_activity["survival"] == pytest.approx(4 * 0.5 * t_end / 3600.0)
    # hop energy: reaction wheels for the attitude manoeuvre plus avionics in flight
    for e in kinds(res.events, "hop"):
        assert e["energy_wh"] == pytest.approx((3.0 * 2.0 + 4.0 * e["flight_time_s"]) / 3600.0)


def test_live_batteries_balance_and_match_the_log() -> None:
    from spherex_des.simulation import Simulation

    sim = Simulation(load_scenario("paper_case2", SMALL), seed=4)
    res = sim.run()
    assert sim.world is not None
    total_drawn = 0.0
    for robot in sim.world.team.robots:
        bat = robot.battery
        assert bat.initial_wh == pytest.approx(bat.level_wh + sum(bat.drawn_wh.values()) - bat.charged_wh, abs=1e-12)
        total_drawn += sum(bat.drawn_wh.values())
    assert res.metrics["energy_used_wh"] == pytest.approx(total_drawn, rel=1e-12)
