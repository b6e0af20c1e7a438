"""lunar_pit_mirrors: the robots lay the trail before each hop, with the real planner, team and mesh."""

from __future__ import annotations

import itertools
from typing import Any

import pytest

import spherex_des.simulation as simulation
from spherex_des import load_scenario
from spherex_des.relays.sight import line_of_sight
from spherex_des.relays.trail import trail_home
from spherex_des.simulation import Simulation
from spherex_des.world import World


@pytest.fixture
def wired(monkeypatch: pytest.MonkeyPatch) -> dict[str, World]:
    """Keep the world a run builds, to inspect its trail and cave afterwards."""
    built: dict[str, World] = {}
    build = simulation.build_world

    def build_and_keep(*args: Any, **kwargs: Any) -> World:
        world = build(*args, **kwargs)
        built["world"] = world
        return world

    monkeypatch.setattr(simulation, "build_world", build_and_keep)
    return built


def test_lunar_pit_mirrors_lays_an_unbroken_trail(wired: dict[str, World]) -> None:
    scenario = load_scenario("lunar_pit_mirrors", ["mission.max_iterations=12"])
    result = Simulation(scenario).run()
    trail = wired["world"].mirrors
    assert trail is not None
    placed = [e for e in result.events if e.kind == "mirror_placed"]
    assert placed, "the robots went round a bend without laying a mirror"
    assert result.metrics["mirrors_deployed"] == 2 * len(placed)  # periscope sites
    cave = wired["world"].cave
    for a, b in itertools.pairwise(trail.positions):
        assert line_of_sight(cave, a, b)
    depths = [e["depth_m"] for e in placed]
    assert depths == sorted(depths)
    power = [row["power_w"] for row in result.metrics["beam_power_at_depth_w"]]
    assert len(power) == len(trail.mirrors)
    assert all(p1 <= p0 for p0, p1 in itertools.pairwise(power))
    assert power[-1] > 0.0
    # every robot that still sees the trail can follow it home
    for robot in wired["world"].team.robots:
        if trail.visible_mirrors(robot.xyz):
            visits = trail_home(cave, trail.positions, robot.xyz, scenario.relays.mount_height_m)
            assert visits is not None and visits[-1] == 0


def test_same_seed_same_trail_and_pointing_errors(wired: dict[str, World]) -> None:
    scenario = load_scenario("lunar_pit_mirrors", ["mission.max_iterations=4", "relays.pointing_error_mrad=2.0"])
    runs = []
    for _ in range(2):
        result = Simulation(scenario).run()
        trail = wired["world"].mirrors
        assert trail is not None
        runs.append((result.metrics["event_log_sha256"], [m.pointing_error_rad for m in trail.mirrors]))
    assert runs[0] == runs[1]
    assert all(e > 0.0 for e in runs[0][1])


def test_terrain_does_not_depend_on_relays() -> None:
    from spherex_des.cave.generators import build_cave
    from spherex_des.rng import RandomStreams

    a, b = load_scenario("lunar_pit"), load_scenario("lunar_pit_mirrors")
    ca = build_cave(a.cave, RandomStreams(a.seed)["terrain"])
    cb = build_cave(b.cave, RandomStreams(b.seed)["terrain"])
    assert (ca.occupied == cb.occupied).all()
