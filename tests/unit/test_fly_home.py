"""MirrorTrail.fly_home on the hand-drawn L corridor: legs mirror to mirror, in equal hops within range."""

from __future__ import annotations

from collections.abc import Generator
from dataclasses import dataclass, field
from typing import Any

import pytest
import simpy

from spherex_des.planning.hop_planner import HopPlan
from tests.unit.test_mirror_trail import FakeRobot, laser_cfg, lay_two, make


@dataclass
class Hopper:
    env: simpy.Environment
    id: int
    xyz: tuple[float, float, float]
    alive: bool = True
    refuse_after: int = 1000
    flown: list[tuple[float, float]] = field(default_factory=list)

    def hop(self, plan: HopPlan) -> Generator[simpy.Event, Any, bool]:
        if len(self.flown) >= self.refuse_after:
            return False
        yield self.env.timeout(5.0)
        self.flown.append(plan.target_xy_m)
        self.xyz = (plan.target_xy_m[0], plan.target_xy_m[1], 0.0)
        return True


def test_fly_home_round_the_corner() -> None:
    env, log, trail = make(laser_cfg())
    lay_two(env, trail, FakeRobot(1, (5.5, 1.5, 0.0)), FakeRobot(2, (8.5, 1.5, 0.0)))
    robot = Hopper(env, 3, (8.5, 5.5, 0.0))
    proc = env.process(trail.fly_home(robot, 2.0))
    env.run(until=proc)
    assert proc.value is True
    # 4 m up the leg to the corner site in two 2 m hops, then 7 m along the run to the entrance in four 1.75 m hops
    expected = [(8.5, 3.5), (8.5, 1.5), (6.75, 1.5), (5.0, 1.5), (3.25, 1.5), (1.5, 1.5)]
    assert len(robot.flown) == len(expected)
    for got, want in zip(robot.flown, expected, strict=True):
        assert got == pytest.approx(want)
    home = [(e.kind, e.get("mirrors"), e.get("reached")) for e in log if e.kind.startswith("trail_home")]
    assert home == [("trail_home", [2, 0], None), ("trail_home_end", None, True)]


def test_fly_home_fails_out_of_sight_or_when_a_hop_is_refused() -> None:
    env, log, trail = make(laser_cfg())
    lay_two(env, trail, FakeRobot(1, (5.5, 1.5, 0.0)), FakeRobot(2, (8.5, 1.5, 0.0)))
    walled = Hopper(env, 3, (3.5, 4.5, 0.0))  # in the rock: sees no mirror
    stopped = Hopper(env, 4, (8.5, 5.5, 0.0), refuse_after=1)
    for robot in (walled, stopped):
        proc = env.process(trail.fly_home(robot, 2.0))
        env.run(until=proc)
        assert proc.value is False
    ends = [(e.robot, e["reached"], e["distance_to_base1_m"]) for e in log if e.kind == "trail_home_end"]
    assert ends == [(3, False, pytest.approx(((3.5 - 1.5) ** 2 + 3.0**2) ** 0.5)),
                    (4, False, pytest.approx(((8.5 - 1.5) ** 2 + 2.0**2) ** 0.5))]
    assert walled.flown == [] and stopped.flown == [(8.5, 3.5)]
