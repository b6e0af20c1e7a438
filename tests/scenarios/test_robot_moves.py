"""Robot moves driven directly: hovering, and hops between floors of different height."""

from __future__ import annotations

import math

import numpy as np
import pytest

from spherex_des import load_scenario
from spherex_des.events import EventLog
from spherex_des.physics.hop import optimal_delta_v_mps
from spherex_des.physics.propulsion import hover_propellant_kg, propellant_for_impulses
from spherex_des.planning.hop_planner import HopPlan
from spherex_des.world import World, build_world

SMALL = ["cave.resolution_m=0.05", "robots.count=2", "mission.max_iterations=0"]


def world(*extra: str) -> World:
    return build_world(load_scenario("paper_case2", [*SMALL, *extra]), 1, EventLog())


def test_hover_burns_the_closed_form_propellant() -> None:
    w = world()
    robot = w.team.robots[0]
    w.env.process(robot.hover(30.0))
    w.env.run(until=31.0)
    ev = [e for e in w.log if e.kind == "hover"]
    assert len(ev) == 1
    expected = hover_propellant_kg(3.0, 1.62, 350.0, 30.0)
    assert ev[0]["propellant_kg"] == pytest.approx(expected, rel=1e-12)
    assert robot.propellant_kg == pytest.approx(1.0 - expected)
    assert robot.mass_kg == pytest.approx(3.0 - expected)


def test_hop_down_onto_a_lower_floor_uses_the_height_change() -> None:
    w = world("robots.attitude_time_s=0.0")
    floor = np.zeros(w.cave.ceiling_m.shape)
    cols = np.arange(floor.shape[1])
    floor[:, cols * w.cave.geometry.resolution_m > 3.0] = -2.0
    w.cave.floor_z_m = floor  # type: ignore[attr-defined]
    robot = w.team.robots[0]
    start = robot.xyz
    target = (start[0] + 4.0, start[1])
    w.env.process(robot.hop(HopPlan(target, 4.0, target, 1)))
    w.env.run(until=60.0)
    hop = next(e for e in w.log if e.kind == "hop")
    assert hop["to"][2] == -2.0
    assert hop["delta_v_mps"] == pytest.approx(optimal_delta_v_mps(4.0, -2.0, 1.62), rel=1e-9)
    assert hop["flight_time_s"] == pytest.approx(math.sqrt(2 * math.hypot(4.0, 2.0) / 1.62), rel=1e-9)
    burn = propellant_for_impulses(3.0, (hop["delta_v_mps"],), 350.0)
    assert hop["propellant_kg"] == pytest.approx(burn, rel=1e-9)
    assert hop.t == pytest.approx(hop["flight_time_s"])


def test_hop_beyond_range_is_refused_and_the_robot_stays() -> None:
    w = world()
    robot = w.team.robots[0]
    start = robot.xyz
    target = (start[0] + 9.0, start[1])
    w.env.process(robot.hop(HopPlan(target, 9.0, target, 1)))
    w.env.run(until=60.0)
    refused = [e for e in w.log if e.kind == "hop_refused"]
    assert len(refused) == 1 and "hop range" in refused[0]["reason"]
    assert refused[0]["target"][:2] == list(target)
    assert robot.xyz == start and robot.propellant_kg == 1.0
