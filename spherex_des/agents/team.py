"""The team: one robot hops at a time (a FIFO turn token), iterations and the stop rules."""

from __future__ import annotations

import numpy as np
import simpy

from spherex_des.agents.robot import Robot
from spherex_des.cave.grid import CaveMap
from spherex_des.cave.known import KnownMap
from spherex_des.comms.links import link_range_m
from spherex_des.comms.transport import Mesh
from spherex_des.events import EventLog
from spherex_des.planning.hop_planner import HopPlan, PlannerLimits, plan_hop
from spherex_des.scenario.schema import Scenario


class Team:
    """Turn-taking and the exploration stop rules of the paper's Table III.

    Robots request :attr:`turn` (a ``simpy.Resource`` of capacity one, FIFO); a robot that
    releases it queues again at the back, so the robots take turns in order, one hop at a time.
    An iteration ends when every working robot has had its turn.

    Parameters
    ----------
    env : simpy.Environment
        Simulation environment.
    scenario : Scenario
        The scenario.
    log : EventLog
        The run's event log.
    cave : CaveMap
        Ground truth.
    known : KnownMap
        The team's shared known map.
    mesh : Mesh
        The radio mesh.
    rng : numpy.random.Generator
        The planner's random stream.
    base1_xyz : tuple of float
        Base 1 position, m.
    """

    def __init__(self, env: simpy.Environment, scenario: Scenario, log: EventLog, cave: CaveMap,
                 known: KnownMap, mesh: Mesh, rng: np.random.Generator,
                 base1_xyz: tuple[float, float, float]) -> None:
        self.env = env
        self.scenario = scenario
        self.log = log
        self.cave = cave
        self.known = known
        self.mesh = mesh
        self.rng = rng
        self.base1_xyz = base1_xyz
        self.turn = simpy.Resource(env, capacity=1)
        self.robots: list[Robot] = []
        self.iteration = 0
        self.exploration_over = False
        self.exploration_done = env.event()
        self.stop_reason = ""
        self._turns: set[int] = set()
        self._moved = False
        r, p, c = scenario.robots, scenario.planner, scenario.comms
        self.limits = PlannerLimits(
            hop_range_m=r.hop_range_m, min_hop_m=p.min_hop_m, step_m=p.distance_step_m,
            footprint_m=r.radius_m + p.clearance_m, separation_m=2.0 * r.radius_m, range_m=link_range_m(c),
            tries=p.direction_tries)

    def working(self) -> list[Robot]:
        """Robots still alive."""
        return [rb for rb in self.robots if rb.alive]

    def plan_for(self, robot: Robot) -> HopPlan | str:
        """Plan ``robot``'s next hop against the current map and the others' positions."""
        others = [rb.xyz for rb in self.robots if rb.alive and rb is not robot]
        if self.scenario.planner.mode == "connected":
            others = [self.base1_xyz, *others]
        bodies = [rb.xyz for rb in self.robots if rb is not robot]
        return plan_hop(self.known, robot.position_array(), np.asarray(others, dtype=float).reshape(-1, 3),
                        np.asarray(bodies, dtype=float).reshape(-1, 3), self.limits, self.rng)

    def end_exploration(self, reason: str) -> None:
        """Stop exploring (once), logging why."""
        if self.exploration_over:
            return
        self.exploration_over = True
        self.stop_reason = reason
        self.log.emit(self.env.now, "exploration_end", None, reason=reason, iterations=self.iteration,
                      coverage=self.known.coverage)
        self.exploration_done.succeed(reason)

    def turn_done(self, robot: Robot, moved: bool) -> None:
        """Book a finished turn and apply the stop rules."""
        self._turns.add(robot.id)
        self._moved |= moved
        if self.known.coverage >= self.scenario.mission.coverage_target:
            self.end_exploration("coverage target reached")
            return
        self._check_iteration()

    def robot_stopped(self, robot: Robot) -> None:
        """A robot died: it no longer counts towards the iteration."""
        self._turns.discard(robot.id)
        if not self.working():
            self.end_exploration("no robots left")
        else:
            self._check_iteration()

    def _check_iteration(self) -> None:
        if self.exploration_over:
            return
        working = {rb.id for rb in self.working()}
        if not working <= self._turns:
            return
        self.iteration += 1
        self.log.emit(self.env.now, "iteration", None, k=self.iteration, coverage=self.known.coverage,
                      moved=self._moved)
        moved, self._moved = self._moved, False
        self._turns = set()
        if not any(rb.can_hop for rb in self.working()):
            self.end_exploration("propellant exhausted")
        elif not moved:
            self.end_exploration("no safe hop left")
        elif self.iteration >= self.scenario.mission.max_iterations:
            self.end_exploration("iteration limit")
