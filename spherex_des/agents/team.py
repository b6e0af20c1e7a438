"""The team: one robot hops at a time (a FIFO turn token), iterations and the stop rules."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from collections.abc import Set as AbstractSet

import simpy

from spherex_des.agents.brigade import Brigade
from spherex_des.agents.context import RunContext
from spherex_des.agents.pose_source import TRUE_POSES, PoseSource
from spherex_des.agents.robot import Robot
from spherex_des.agents.upload_return import UploadReturn
from spherex_des.planning.hop_planner import PlannerLimits


class Team:
    """Turn-taking and the exploration stop rules of the paper's Table III.

    Robots request :attr:`turn` (a ``simpy.Resource`` of capacity one, FIFO); a robot that
    releases it queues again at the back, so the robots take turns in order, one hop at a time.
    An iteration ends when every working robot has had its turn.

    Parameters
    ----------
    ctx : RunContext
        The run's clock, log, scenario, maps, mesh and streams (the ``hop_scatter`` stream).
    starts : sequence of tuple of float
        Start positions of robots 1..N, m: each is built there and its radio brought onto the mesh.
    base1_xyz : tuple of float
        Base 1 position, m.
    limits : PlannerLimits
        The hop planner's limits (hop range, separation, footprint) the return hops keep to.
    in_transit : set of int, optional
        Robots released by a relay base and flying forward (a live view; the brigade does not count them
        as cut off).
    poses : PoseSource
        The positions the return hops are planned on (``planner.position_source``).
    benched : set of int, optional
        Robots out of the front team (``relays.bases.strategy: reserve``; a live view): they take no turns, so an
        iteration is over when every other working robot has had its turn.
    """

    def __init__(self, ctx: RunContext, starts: Sequence[tuple[float, float, float]],
                 base1_xyz: tuple[float, float, float], limits: PlannerLimits,
                 poses: PoseSource = TRUE_POSES, in_transit: AbstractSet[int] = frozenset(),
                 benched: AbstractSet[int] = frozenset()) -> None:
        self.env = ctx.env
        self.scenario = ctx.scenario
        self.log = ctx.log
        self.known = ctx.known
        self.mesh = ctx.mesh
        self.base1_xyz = base1_xyz
        self.turn = simpy.Resource(ctx.env, capacity=1)
        self.robots: list[Robot] = []
        scatter = ctx.streams["hop_scatter"]
        for rid, xyz in enumerate(starts, start=1):
            self.robots.append(Robot(ctx, rid, xyz, self, scatter_rng=scatter))
        # their radios come online together: one rebuild of the links, not one per robot (quadratic)
        ctx.mesh.add_nodes([(rb.id, rb.xyz) for rb in self.robots])
        self.returns = UploadReturn(ctx, self, base1_xyz, limits, poses)
        self.brigade = Brigade(self, self.returns, in_transit)
        self.iteration = 0
        self.exploration_over = False
        self.exploration_done = ctx.env.event()
        self.stop_reason = ""
        self._turns: set[int] = set()
        self._moved = False
        self.benched = benched
        #: while the front waits for a robot called forward: the event its arrival fires (else ``None``)
        self.hold: simpy.Event | None = None
        #: asked when an iteration ends without a move: an event to wait for instead of stopping, or ``None``
        self.reinforce: Callable[[], simpy.Event | None] | None = None

    def positions(self) -> dict[int, tuple[float, float, float]]:
        """Positions of the working robots by id, m."""
        return {rb.id: rb.xyz for rb in self.robots if rb.alive}

    def working(self) -> list[Robot]:
        """Robots still alive."""
        return [rb for rb in self.robots if rb.alive]

    @property
    def returning(self) -> bool:
        """Whether the swarm is flying back to upload (:class:`UploadReturn`)."""
        return self.returns.returning

    def check_link(self, cause: str) -> None:
        """Recompute which working robots are cut off from the base (after a move, loss or fault)."""
        self.brigade.check(cause)

    def landed(self, robot: Robot, returning: bool) -> None:
        """Book a landing: the link check, then the robot's trail (a return hop walks the trail back instead)."""
        self.check_link("fault" if robot.mishap_this_hop else "moved")
        robot.mishap_this_hop = False
        self.returns.book_landing(robot, returning)

    def check_upload_done(self) -> None:
        """End the return once every robot is linked to the base and holds no data (and a deferred end then)."""
        if self.returns.uploaded() and self.returns.final_reason:
            self.end_exploration(self.returns.final_reason, force=True)

    def end_exploration(self, reason: str, force: bool = False) -> None:
        """Stop exploring (once), logging why.

        In swarm mode with ``planner.final_return``, an end for a reason that leaves the robots able
        to fly (iterations, coverage, no hop or frontier left) is deferred while robots out of reach
        hold data: the group returns and uploads first, then exploration ends with that reason.
        """
        if self.exploration_over:
            return
        if not force and self.returns.defer_end(reason):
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
        self.check_link("robot_lost")
        if not self.working():
            self.end_exploration("no robots left")
        else:
            self._check_iteration()

    def _wait_for_reinforcement(self) -> bool:
        """An iteration without a move: hold the front team while a robot called forward comes (if one does)."""
        if self.reinforce is None:
            return False
        ev = self.reinforce()
        if ev is None:
            return False
        self.hold = ev
        self.log.emit(self.env.now, "front_hold", None, iteration=self.iteration)
        return True

    def _check_iteration(self) -> None:
        if self.exploration_over:
            return
        working = {rb.id for rb in self.working()} - self.benched if self.benched else {rb.id for rb in self.working()}
        if not working <= self._turns:
            return
        self.iteration += 1
        self.log.emit(self.env.now, "iteration", None, k=self.iteration, coverage=self.known.coverage,
                      moved=self._moved)
        moved, self._moved = self._moved, False
        self._turns = set()
        self.check_upload_done()
        if self.returns.blocked(moved) and self.returns.final_reason:
            # a whole iteration without a return hop, and still cut off: the deferred end comes now
            self.end_exploration(self.returns.final_reason, force=True)
            return
        self.returns.start_if_due(self.iteration)
        reforming = self.brigade.iteration_ended(moved)
        if not any(rb.can_hop for rb in self.working()):
            self.end_exploration("propellant exhausted", force=True)
        elif not moved and not self.returning and not reforming and self._wait_for_reinforcement():
            return
        elif not moved and not self.returning and not reforming:
            self.end_exploration("no frontier left" if self.known.frontier_size == 0 else "no safe hop left")
        elif self.iteration >= self.scenario.mission.max_iterations:
            self.end_exploration("iteration limit")
