"""The team: one robot hops at a time (a FIFO turn token), iterations and the stop rules."""

from __future__ import annotations

import numpy as np
import simpy

from spherex_des.agents.robot import Robot
from spherex_des.cave.grid import CaveMap
from spherex_des.cave.known import KnownMap
from spherex_des.comms.transport import Mesh
from spherex_des.events import EventLog
from spherex_des.planning.connectivity import Adjacency
from spherex_des.planning.hop_planner import HopPlan, PlannerLimits, plan_hop
from spherex_des.planning.localization import RelativeLocalizer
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
    adjacency : callable
        Link model the planner keeps the graph connected under: positions (n, 3) in m -> bool
        matrix (n, n).
    localizer : RelativeLocalizer
        Chained range/bearing position estimates (Base 1 is placed in it as ``"base1"``).
    """

    def __init__(self, env: simpy.Environment, scenario: Scenario, log: EventLog, cave: CaveMap,
                 known: KnownMap, mesh: Mesh, rng: np.random.Generator,
                 base1_xyz: tuple[float, float, float], adjacency: Adjacency,
                 localizer: RelativeLocalizer) -> None:
        self.env = env
        self.scenario = scenario
        self.log = log
        self.cave = cave
        self.known = known
        self.mesh = mesh
        self.rng = rng
        self.base1_xyz = base1_xyz
        self.adjacency = adjacency
        self.localizer = localizer
        self.turn = simpy.Resource(env, capacity=1)
        self.robots: list[Robot] = []
        self.iteration = 0
        self.exploration_over = False
        self.exploration_done = env.event()
        self.stop_reason = ""
        self.snapshots: list[dict[str, np.ndarray]] = []
        self._snapshot_at = set(scenario.mission.snapshot_iterations)
        self._turns: set[int] = set()
        self._moved = False
        r, p = scenario.robots, scenario.planner
        self.limits = PlannerLimits(
            hop_range_m=r.hop_range_m, min_hop_m=p.min_hop_m, step_m=p.distance_step_m,
            footprint_m=r.radius_m + p.clearance_m, separation_m=2.0 * r.radius_m,
            tries=p.direction_tries, robot_radius_m=r.radius_m)

    def working(self) -> list[Robot]:
        """Robots still alive."""
        return [rb for rb in self.robots if rb.alive]

    def snapshot(self, k: int) -> None:
        """Keep a copy of the known map, the robots (true and estimated) and the links at iteration ``k``."""
        g = self.known.geometry
        robots = self.robots
        est = [self.localizer.estimate.get(rb.id) for rb in robots]
        nodes = sorted(self.mesh.positions, key=str)
        index = {node: i for i, node in enumerate(nodes)}
        edges = sorted((min(index[a], index[b]), max(index[a], index[b])) for a, b in self.mesh.graph.edges
                       if a in index and b in index)
        self.snapshots.append({
            "k": np.asarray(k, dtype=np.int64),
            "t_s": np.asarray(self.env.now, dtype=np.float64),
            "state": self.known.state.copy(),
            "resolution_m": np.asarray(g.resolution_m, dtype=np.float64),
            "origin_xy_m": np.asarray(g.origin_xy_m, dtype=np.float64),
            "coverage": np.asarray(self.known.coverage, dtype=np.float64),
            "robot_ids": np.asarray([rb.id for rb in robots], dtype=np.int64),
            "robot_xyz": np.asarray([rb.xyz for rb in robots], dtype=np.float64).reshape(-1, 3),
            "robot_est_xy": np.asarray([(e.x_m, e.y_m) if e else (np.nan, np.nan) for e in est],
                                       dtype=np.float64).reshape(-1, 2),
            "robot_alive": np.asarray([rb.alive for rb in robots], dtype=bool),
            "node_names": np.asarray([str(n) for n in nodes]),
            "node_xyz": np.asarray([self.mesh.positions[n] for n in nodes], dtype=np.float64).reshape(-1, 3),
            "edges": np.asarray(edges, dtype=np.int64).reshape(-1, 2),
        })

    def plan_for(self, robot: Robot) -> HopPlan | str:
        """Plan ``robot``'s next hop against the current map and the others' positions."""
        if self.iteration == 0 and 0 in self._snapshot_at:
            self._snapshot_at.discard(0)
            self.snapshot(0)
        others = [rb.xyz for rb in self.robots if rb.alive and rb is not robot]
        anchor: int | None = None
        if self.scenario.planner.mode == "connected":
            others = [self.base1_xyz, *others]
            anchor = 0
        bodies = [rb.xyz for rb in self.robots if rb is not robot]
        return plan_hop(self.known, robot.position_array(), np.asarray(others, dtype=float).reshape(-1, 3), anchor,
                        np.asarray(bodies, dtype=float).reshape(-1, 3), self.limits, self.adjacency, self.rng)

    def localize(self, robot: Robot, start_xyz: tuple[float, float, float]) -> None:
        """After ``robot`` landed: a stationary neighbour in link range measures it (eq. 3-4)."""
        others = [rb for rb in self.robots if rb.alive and rb is not robot]
        nodes: list[object] = ["base1", *(rb.id for rb in others)]
        pts = np.asarray([robot.xyz, self.base1_xyz, *(rb.xyz for rb in others)], dtype=float)
        linked = self.adjacency(pts)[0, 1:]
        observers = [node for node, ok in zip(nodes, linked.tolist(), strict=True) if ok]
        planned = (robot.xyz[0] - start_xyz[0], robot.xyz[1] - start_xyz[1])
        fix = self.localizer.fix(robot.id, robot.xyz[0], robot.xyz[1], observers, planned)
        est = fix.estimate
        self.log.emit(self.env.now, "localized", robot.id, estimate=[est.x_m, est.y_m],
                      truth=[robot.xyz[0], robot.xyz[1]], error_m=fix.error_m, chain=est.chain,
                      observer=None if fix.observer is None else str(fix.observer))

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
        if self.iteration in self._snapshot_at:
            self.snapshot(self.iteration)
        moved, self._moved = self._moved, False
        self._turns = set()
        if not any(rb.can_hop for rb in self.working()):
            self.end_exploration("propellant exhausted")
        elif not moved:
            self.end_exploration("no safe hop left")
        elif self.iteration >= self.scenario.mission.max_iterations:
            self.end_exploration("iteration limit")
