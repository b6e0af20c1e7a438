"""The mission: deploys the team, waits for an end condition, lets the mesh drain."""

from __future__ import annotations

from collections.abc import Generator
from typing import Any

import simpy

from spherex_des.agents.team import Team
from spherex_des.scenario.schema import Scenario


class Mission:
    """Top-level process of a run; :attr:`finished` fires when the run is over.

    Parameters
    ----------
    env : simpy.Environment
        Simulation environment.
    scenario : Scenario
        The scenario.
    team : Team
        The robots and their turn-taking.
    seed : int
        The run's seed (logged).
    """

    def __init__(self, env: simpy.Environment, scenario: Scenario, team: Team, seed: int) -> None:
        self.env = env
        self.scenario = scenario
        self.team = team
        self.seed = seed
        self.finished = env.event()
        self.reason = ""
        self.proc = env.process(self.run())

    def run(self) -> Generator[simpy.Event, Any, None]:
        """Deploy, explore until a stop rule fires or time runs out, then drain the mesh."""
        s, team, log = self.scenario, self.team, self.team.log
        log.emit(self.env.now, "mission_start", None, scenario=s.name, seed=self.seed, robots=s.robots.count,
                 mode=s.planner.mode, body=s.body.name)
        for robot in team.robots:
            log.emit(self.env.now, "robot_deployed", robot.id, at=list(robot.xyz))
            robot.proc = self.env.process(robot.explore())
        if s.mission.max_iterations == 0:
            team.end_exploration("iteration limit")
        deadline = s.mission.duration_s
        yield team.exploration_done | self.env.timeout(deadline)
        if not team.exploration_over:
            team.end_exploration("mission time limit")
        reason = team.stop_reason
        if s.mission.drain_messages and self.env.now < deadline:
            drained = team.mesh.drained()
            yield drained | self.env.timeout(deadline - self.env.now)
            if not drained.triggered:
                reason += "; mission time limit while messages in flight"
        self.reason = reason
        for robot in team.robots:
            robot.settle_energy()  # book the survival draw since the last booking
        log.emit(self.env.now, "mission_end", None, reason=reason, in_flight=len(team.mesh.in_flight))
        self.finished.succeed(reason)
