"""Where a robot hops next (the connectivity-keeping planner) and where it thinks it landed (localization).

Under ``planner.position_source: estimated`` the planner works in the believed frame (every robot where its
estimate puts it); the plan is turned into a flight from the robot's true position (the planned
displacement, turned by the heading error, :mod:`spherex_des.planning.belief_frame`), and the flown track
is checked against the true cave (:func:`~spherex_des.cave.landing.last_safe_landing`): a flight that would
come down on rock, off the map or cross rock on its way is cut short at the last safe point of its track
(``landing_mismatch``), or not started when there is none.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from collections.abc import Set as AbstractSet
from typing import Protocol

import numpy as np

from spherex_des.agents.context import RunContext
from spherex_des.agents.pose_source import PoseSource
from spherex_des.agents.robot import Robot
from spherex_des.cave.landing import last_safe_landing, rock_clearance_m
from spherex_des.planning.belief_frame import PoseError, rotate_by_error, to_true_many
from spherex_des.planning.connectivity import Adjacency, adjacency_rows
from spherex_des.planning.hop_planner import HopPlan, PlannerLimits, plan_hop, track_samples_xy
from spherex_des.planning.localization import RelativeLocalizer
from spherex_des.scenario.schema import Scenario


def planner_limits(scenario: Scenario) -> PlannerLimits:
    """The hop planner's limits from the scenario's ``robots`` and ``planner`` sections."""
    r, p = scenario.robots, scenario.planner
    return PlannerLimits(
        hop_range_m=r.hop_range_m, min_hop_m=p.min_hop_m, step_m=p.distance_step_m,
        footprint_m=r.radius_m + p.clearance_m, separation_m=2.0 * r.radius_m,
        tries=p.direction_tries, robot_radius_m=r.radius_m)


class Roster(Protocol):
    """The robots of the team (alive or not, in id order)."""

    @property
    def robots(self) -> Sequence[Robot]:
        """Every robot, 1..N."""


class Anchor(Protocol):
    """Where the chain is anchored in connected mode (the last relay base laid), or ``None`` for Base 1."""

    def anchor_xyz(self) -> tuple[float, float, float] | None:
        """The anchor's position, m (``None``: Base 1)."""

    def frontier_min_x_m(self) -> float | None:
        """The x below which the frontier is closed, m (``None``: the whole frontier is open)."""

    def benched_ids(self) -> AbstractSet[int]:
        """Robots parked off the radio (not relays the planner may count on)."""


class FirstPlan(Protocol):
    """Told before the first exploration hop is planned (the map snapshot of iteration 0)."""

    def before_first_plan(self) -> None:
        """The first hop is about to be planned."""


class Navigator:
    """Plans a robot's next exploration hop and localizes it after it landed.

    Parameters
    ----------
    ctx : RunContext
        The run's clock, log, scenario, known map and streams (the ``planner`` stream).
    roster : Roster
        The team's robots.
    base1_xyz : tuple of float
        Base 1 position, m.
    adjacency : callable
        Link model the planner keeps the graph connected under: positions (n, 3) in m -> bool
        matrix (n, n).
    localizer : RelativeLocalizer
        Chained range/bearing position estimates (Base 1 is placed in it as ``"base1"``).
    limits : PlannerLimits
        The hop planner's limits.
    first_plan : FirstPlan
        Told once, before the first hop is planned.
    poses : PoseSource
        The positions the planner uses (``planner.position_source``).
    anchor : Anchor, optional
        Where the chain is anchored in connected mode (the relay bases); Base 1 when absent.
    """

    def __init__(self, ctx: RunContext, roster: Roster, base1_xyz: tuple[float, float, float],
                 adjacency: Adjacency, localizer: RelativeLocalizer, limits: PlannerLimits,
                 first_plan: FirstPlan, poses: PoseSource, anchor: Anchor | None = None) -> None:
        self.env = ctx.env
        self.log = ctx.log
        self.known = ctx.known
        self.cave = ctx.cave
        self.robot_radius_m = ctx.scenario.robots.radius_m
        self.poses = poses
        #: per robot, where its last planned flight starts and the displacement it means to fly there, in its
        #: believed frame (its dead reckoning), m
        self._meant: dict[int, tuple[tuple[float, float, float], tuple[float, float]]] = {}
        self.mode = ctx.scenario.planner.mode
        self.rng = ctx.streams["planner"]
        self.roster = roster
        self.base1_xyz = base1_xyz
        self.adjacency = adjacency
        self.localizer = localizer
        self.limits = limits
        self.first_plan: FirstPlan | None = first_plan
        self.anchor = anchor

    def plan_for(self, robot: Robot) -> HopPlan | str:
        """Plan ``robot``'s next hop against the current map and the others' positions."""
        if self.first_plan is not None:
            first, self.first_plan = self.first_plan, None
            first.before_first_plan()
        robots = self.roster.robots
        at = self.poses.planning_xyz
        off = self.anchor.benched_ids() if self.anchor is not None else frozenset()
        others = [at(rb) for rb in robots if rb.alive and rb is not robot and rb.id not in off]
        anchor: int | None = None
        if self.mode == "connected":
            base = self.anchor.anchor_xyz() if self.anchor is not None else None
            others = [self.base1_xyz if base is None else base, *others]
            anchor = 0
        bodies = [at(rb) for rb in robots if rb is not robot]
        mover = at(robot)
        heard = None
        if self.poses.estimated:  # the links of now are what the radios hear: between the true positions
            fixed_true = [rb.xyz for rb in robots if rb.alive and rb is not robot and rb.id not in off]
            if anchor is not None:
                fixed_true = [others[0], *fixed_true]   # the anchor (Base 1 or the last relay base)
            heard = np.asarray([*fixed_true, robot.xyz], dtype=float).reshape(-1, 3)
        plan = plan_hop(self.known, np.asarray(mover, dtype=float), np.asarray(others, dtype=float).reshape(-1, 3),
                        anchor, np.asarray(bodies, dtype=float).reshape(-1, 3), self.limits, self.adjacency, self.rng,
                        heard, self.anchor.frontier_min_x_m() if self.anchor is not None else None)
        if isinstance(plan, str) or not self.poses.estimated:
            return plan
        return self.flight(robot, (mover[0], mover[1]), plan)

    def flight_of(self, robot: Robot, plan: HopPlan) -> HopPlan | str:
        """:meth:`flight` of a plan made on ``robot``'s planning position (a return hop); the plan itself under
        ``position_source: true``."""
        if not self.poses.estimated:
            return plan
        x, y, _ = self.poses.planning_xyz(robot)
        return self.flight(robot, (x, y), plan)

    def flight(self, robot: Robot, believed_xy_m: tuple[float, float], plan: HopPlan) -> HopPlan | str:
        """The hop ``robot`` flies for a plan made in its believed frame: the aim point in the true frame.

        The planned track (the points the planner read) is mapped to the true frame; if the robot would come
        down on rock or cross it, the aim is moved back to the last safe point of the track
        (``landing_mismatch``), and when no point past the start is safe the hop is not flown (a reason is
        returned).  An aim point closer to rock than the planner's footprint is booked too.
        """
        err = self.poses.error(robot)
        track = track_samples_xy(believed_xy_m, plan, self.known.geometry.resolution_m)
        samples = to_true_many(err, believed_xy_m, track)
        aim = (float(samples[-1, 0]), float(samples[-1, 1]))
        margin_m = self.limits.footprint_m
        clearance_m = rock_clearance_m(self.cave, aim[0], aim[1], margin_m)
        cut = last_safe_landing(self.cave, samples, self.robot_radius_m)
        start = robot.xyz
        if cut is not None or clearance_m <= margin_m:
            self._book_mismatch(robot, err, plan, aim, clearance_m, margin_m, samples, cut)
        if cut == 0:
            return "no safe landing on the flown track"
        if cut is not None:
            aim = (float(samples[cut, 0]), float(samples[cut, 1]))
        self._meant[robot.id] = (start, rotate_by_error(err, (aim[0] - start[0], aim[1] - start[1])))
        return HopPlan(aim, math.hypot(aim[0] - start[0], aim[1] - start[1]), plan.frontier_xy_m, plan.tries)

    def _book_mismatch(self, robot: Robot, err: PoseError, plan: HopPlan, aim: tuple[float, float],
                       clearance_m: float, margin_m: float, samples: np.ndarray, cut: int | None) -> None:
        """Log a ``landing_mismatch``: the aim point closer to rock than planned, or the flight cut short."""
        to = aim if cut is None else (float(samples[cut, 0]), float(samples[cut, 1]))
        self.log.emit(
            self.env.now, "landing_mismatch", robot.id, target=list(aim), planned_target=list(plan.target_xy_m),
            to=list(to), margin_m=margin_m, clearance_m=None if math.isinf(clearance_m) else clearance_m,
            shortfall_m=max(0.0, margin_m - clearance_m), cut_short=cut is not None,
            cut_m=math.hypot(aim[0] - to[0], aim[1] - to[1]), aborted=cut == 0, error_m=err.distance_m)

    def scan_error(self, robot: Robot) -> PoseError | None:
        """The pose error a scan of ``robot`` is marked with (``None``: the map takes the true pose)."""
        return self.poses.error(robot) if self.poses.estimated else None

    def localize(self, robot: Robot, start_xyz: tuple[float, float, float]) -> None:
        """After ``robot`` landed: a stationary neighbour in link range measures it (eq. 3-4)."""
        others = [rb for rb in self.roster.robots if rb.alive and rb is not robot]
        nodes: list[object] = ["base1", *(rb.id for rb in others)]
        pts = np.asarray([robot.xyz, self.base1_xyz, *(rb.xyz for rb in others)], dtype=float)
        linked = adjacency_rows(self.adjacency, pts, [0])[0, 1:]
        observers = [node for node, ok in zip(nodes, linked.tolist(), strict=True) if ok]
        # what the robot meant to fly (estimated poses), or what it flew (the truth; hops not planned here)
        meant = self._meant.pop(robot.id, None)
        if meant is not None and meant[0] == start_xyz:
            planned = meant[1]
        else:
            planned = (robot.xyz[0] - start_xyz[0], robot.xyz[1] - start_xyz[1])
        fix = self.localizer.fix(robot.id, robot.xyz[0], robot.xyz[1], observers, planned)
        est = fix.estimate
        self.log.emit(self.env.now, "localized", robot.id, estimate=[est.x_m, est.y_m],
                      truth=[robot.xyz[0], robot.xyz[1]], error_m=fix.error_m, chain=est.chain,
                      observer=None if fix.observer is None else str(fix.observer))
