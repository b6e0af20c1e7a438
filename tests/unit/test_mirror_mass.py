"""Tiles leave the payload bay: a robot that lays a site or hands one over is lighter by the tiles' mass."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import pytest

from spherex_des import load_scenario
from spherex_des.simulation import Simulation
from tests.unit.test_mirror_trail import FakeRobot, laser_cfg, make


@dataclass
class LadenRobot(FakeRobot):
    mass_kg: float = 3.0


def test_laying_and_handing_over_move_the_tiles_mass() -> None:
    env, log, trail = make(laser_cfg(mirrors_per_robot=2, handover_range_m=5.0, mirror_mass_kg=0.1), robots=2)
    r1, r2 = LadenRobot(1, (5.5, 1.5, 0.0)), LadenRobot(2, (7.5, 1.5, 0.0))
    trail.team_positions = lambda: {1: r1.xyz, 2: r2.xyz}
    laid: list[bool] = []

    def run() -> Any:
        laid.append((yield from trail.before_hop(r2, (6.5, 1.5, 0.0))))  # behind the front: nothing to lay
        laid.append((yield from trail.before_hop(r1, (8.5, 3.5, 0.0))))  # round the corner: lays its only site
        r1.xyz = (8.5, 1.5, 0.0)
        laid.append((yield from trail.before_hop(r1, (8.5, 4.5, 0.0))))  # out of tiles: takes r2's, lays them

    env.process(run())
    env.run()
    assert laid == [False, True, True]
    assert r1.mass_kg == pytest.approx(3.0 - 0.2)  # laid two sites, received one: 3.0 - 0.2 + 0.2 - 0.2
    assert r2.mass_kg == pytest.approx(3.0 - 0.2)  # handed its site over
    assert [e["robot_mass_kg"] for e in log if e.kind == "mirror_placed"] == pytest.approx([2.8, 2.8])
    assert [(e.robot, e["donor"]) for e in log if e.kind == "mirror_handover"] == [(1, 2)]
    assert trail.site_mass_kg == pytest.approx(0.2)


def test_a_robot_without_a_mass_is_left_alone() -> None:
    env, log, trail = make(laser_cfg())
    robot = FakeRobot(1, (5.5, 1.5, 0.0))

    def run() -> Any:
        yield from trail.before_hop(robot, (8.5, 3.5, 0.0))

    env.process(run())
    env.run()
    placed = [e for e in log if e.kind == "mirror_placed"]
    assert len(placed) == 1 and placed[0]["robot_mass_kg"] is None


def test_robot_mass_in_a_run_is_wet_mass_less_propellant_and_tiles() -> None:
    sim = Simulation(load_scenario("lunar_pit_mirrors", ["robots.count=4", "mission.max_iterations=20"]))
    result = sim.run()
    assert sim.world is not None
    cfg = sim.world.scenario
    site_kg = 2 * cfg.relays.mirror_mass_kg  # periscope sites
    laid = [e.robot for e in result.events if e.kind == "mirror_placed"]
    assert laid
    for rb in sim.world.team.robots:
        burnt = cfg.robots.propellant_kg - rb.propellant_kg
        gone = sum(1 for r in laid if r == rb.id)
        gone += sum(1 for e in result.events if e.kind == "mirror_handover" and e["donor"] == rb.id)
        gone -= sum(1 for e in result.events if e.kind == "mirror_handover" and e.robot == rb.id)
        assert rb.mass_kg == pytest.approx(cfg.robots.wet_mass_kg - burnt - gone * site_kg, abs=1e-12)
