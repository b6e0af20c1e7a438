"""A robot's turn cycle: scan where it landed, then take hop turns (plan, hop, scan, send) until exploration ends."""

from __future__ import annotations

from collections.abc import Generator
from typing import Any

import simpy

from spherex_des.agents.context import RunContext
from spherex_des.agents.navigator import Navigator
from spherex_des.agents.relay_bases import NO_BASES, NoBases, RelayBases
from spherex_des.agents.robot import HopHazards, Robot
from spherex_des.agents.team import Team
from spherex_des.agents.trail_hooks import TrailHooks
from spherex_des.planning.hop_planner import HopPlan


class TurnCycle:
    """The life of one robot as a SimPy process (:meth:`explore`), started by :meth:`start`.

    Parameters
    ----------
    ctx : RunContext
        The run's clock, log, scenario and mesh.
    robot : Robot
        The body it drives.
    team : Team
        The turn token, the stop rules, the brigade and the return to upload.
    navigator : Navigator
        Plans exploration hops and localizes landings.
    trail : TrailHooks
        The mirror trail (recharging while waiting, landmarks, laying before a hop).
    hazards : HopHazards
        What can go wrong with a hop (the fault injector).
    bases : RelayBases or NoBases
        The relay bases (a transit hop for a released robot; a base laid after a landing).
    """

    def __init__(self, ctx: RunContext, robot: Robot, team: Team, navigator: Navigator, trail: TrailHooks,
                 hazards: HopHazards, bases: RelayBases | NoBases = NO_BASES) -> None:
        self.env = ctx.env
        self.log = ctx.log
        self.mesh = ctx.mesh
        self.scenario = ctx.scenario
        self.robot = robot
        self.team = team
        self.navigator = navigator
        self.trail = trail
        self.hazards = hazards
        self.bases = bases
        self.proc: simpy.Process | None = None

    def start(self) -> simpy.Process:
        """Start :meth:`explore` as the robot's life."""
        self.proc = self.robot.start(self.explore())
        return self.proc

    def explore(self) -> Generator[simpy.Event, Any, None]:
        """The robot's life: scan where it landed, then take hop turns until exploration ends."""
        robot, team = self.robot, self.team
        try:
            if robot.id not in self.bases.benched_ids():   # a robot benched at deployment scans nothing
                yield from robot.scan(self.navigator.scan_error(robot))
            while robot.alive and not team.exploration_over:
                if robot.id in self.bases.benched_ids():   # out of the front team: park until called forward
                    yield from self.bases.sit_out(robot)
                    continue
                if team.hold is not None:   # the front waits for a robot called forward
                    hold = team.hold
                    yield hold
                    if team.hold is hold:
                        team.hold = None
                    continue
                with team.turn.request() as turn:
                    if robot.battery.rechargeable and not turn.triggered:
                        yield from self.trail.charge_while(robot, turn)  # idle in the beam: recharge
                    yield turn
                    if team.exploration_over or not robot.alive:
                        break
                    moved = False
                    if robot.id not in self.bases.benched_ids():   # benched while it queued: no turn
                        moved = yield from self.take_turn()
                team.turn_done(robot, moved)
        except simpy.Interrupt:
            return

    def take_turn(self) -> Generator[simpy.Event, Any, bool]:
        """Plan one hop and, if one is found, fly it and scan; return whether the robot moved."""
        robot, team = self.robot, self.team
        cfg = self.scenario.robots
        yield self.env.timeout(cfg.plan_duration_s)
        compute_wh = robot.draw_state("compute", cfg.plan_duration_s)
        if not robot.alive:
            return False
        self.log.emit(self.env.now, "plan", robot.id, energy_wh=compute_wh)
        if not robot.can_hop:
            return False
        returning = team.returning
        if returning:
            back = team.returns.plan_return(robot)
            if back is None:  # linked to the base already: wait for the group's upload
                if team.returns.all_linked_to_base():
                    yield self.mesh.drained()
                    team.check_upload_done()
                return False
            plan: HopPlan | str = back
        else:
            team.check_link("turn")
            heal = self.bases.plan_transit(robot)  # released by a relay base: fly forward to the front
            if heal is None:
                heal = team.brigade.plan(robot)
            plan = heal if heal is not None else self.navigator.plan_for(robot)
            returning = heal is not None  # re-forming and transit cross known ground: no new scan
        if returning and not isinstance(plan, str):  # planned where the robot believes it is: fly it from the truth
            plan = self.navigator.flight_of(robot, plan)
        if isinstance(plan, str):
            self.log.emit(self.env.now, "no_hop", robot.id, reason=plan)
            return False
        start = robot.xyz
        flown = yield from robot.hop(plan, self.hazards, self.trail)
        if not flown:
            return False
        self.navigator.localize(robot, start)
        self.trail.landmark_fix(robot)  # a mirror in sight resets the position estimate
        team.landed(robot, returning)
        if not returning:  # the trail back is known ground: no new scan
            yield from robot.scan(self.navigator.scan_error(robot))
        yield from self.bases.after_landing(robot, explored=not returning)
        return True
