"""Mission control: starts the run's processes, deploys the team, waits for an end condition, lets the mesh drain.

(The scenario's ``mission`` section, the end conditions it applies, is :class:`spherex_des.scenario.mission.Mission`.)
"""

from __future__ import annotations

from collections.abc import Generator, Sequence
from typing import Any, Protocol

import simpy

from spherex_des.agents.context import RunContext
from spherex_des.agents.team import Team
from spherex_des.agents.trail_hooks import TrailHooks
from spherex_des.agents.turn_cycle import TurnCycle


class Startable(Protocol):
    """A part whose processes start with the run (the beam schedule, the fault processes)."""

    def start(self) -> None:
        """Start its processes."""


class Settles(Protocol):
    """A part with draws to book at the end (the relay bases' reserve: its listening windows)."""

    def settle(self) -> None:
        """Book them."""

    def hand_in(self) -> simpy.Event | None:
        """Exploration is over: an event that fires once the data held off the air is back on it, or ``None``."""


class NothingToStart:
    """A part that has no process (a run without a mirror trail)."""

    def start(self) -> None:
        """Nothing to start."""

    def settle(self) -> None:
        """Nothing to book."""

    def hand_in(self) -> simpy.Event | None:
        """Nothing held off the air."""
        return None


#: The beam schedule of a run without a mirror trail.
NOTHING_TO_START = NothingToStart()


class MissionControl:
    """Top-level process of a run (:meth:`run`); :attr:`finished` fires when the run is over.

    Parameters
    ----------
    ctx : RunContext
        The run's clock, log, scenario and mesh.
    team : Team
        The robots, their turn-taking and the stop rules.
    cycles : sequence of TurnCycle
        The robots' turn cycles, in robot order (started at deployment).
    trail : TrailHooks
        The mirror trail (its open charging sessions are closed at the end).
    beam : Startable
        The mirror trail's beam schedule, started first.
    faults : Startable
        The fault injector, started next.
    seed : int
        The run's seed (logged).
    settles : Settles
        What books its own draws at the end, before the robots' survival draw (the relay bases).
    """

    def __init__(self, ctx: RunContext, team: Team, cycles: Sequence[TurnCycle], trail: TrailHooks, beam: Startable,
                 faults: Startable, seed: int, settles: Settles = NOTHING_TO_START) -> None:
        self.env = ctx.env
        self.log = ctx.log
        self.mesh = ctx.mesh
        self.scenario = ctx.scenario
        self.team = team
        self.cycles = list(cycles)
        self.trail = trail
        self.beam = beam
        self.faults = faults
        self.seed = seed
        self.settles = settles
        self.finished = ctx.env.event()
        self.reason = ""
        self.proc = ctx.env.process(self.run())

    def run(self) -> Generator[simpy.Event, Any, None]:
        """Start the beam and the faults, deploy, explore until a stop rule fires or time runs out, drain the mesh."""
        s, team, log = self.scenario, self.team, self.log
        self.beam.start()
        self.faults.start()
        log.emit(self.env.now, "mission_start", None, scenario=s.name, seed=self.seed, robots=s.robots.count,
                 mode=s.planner.mode, body=s.body.name)
        for cycle in self.cycles:
            log.emit(self.env.now, "robot_deployed", cycle.robot.id, at=list(cycle.robot.xyz))
            cycle.start()
        if s.mission.max_iterations == 0:
            team.end_exploration("iteration limit")
        deadline = s.mission.duration_s
        yield team.exploration_done | self.env.timeout(deadline)
        if not team.exploration_over:
            team.end_exploration("mission time limit")
        reason = team.stop_reason
        if s.mission.drain_messages and self.env.now < deadline:
            back_on_air = self.settles.hand_in()   # parked robots holding data come back on the air
            if back_on_air is not None:
                yield back_on_air | self.env.timeout(deadline - self.env.now)
            drained = self.mesh.drained()
            yield drained | self.env.timeout(deadline - self.env.now)
            if not drained.triggered:
                reason += "; mission time limit while messages in flight"
        self.book_end(reason)

    def book_end(self, reason: str) -> None:
        """Book what the end of a run books, in this order, then fire :attr:`finished`.

        Every open charging session is closed (``recharge``), every robot's survival draw since its last
        booking is settled (``survival_power``), and ``mission_end`` records why the run ended and the
        messages still in flight.  Called as the last step of :meth:`run`, at the end time, so that these
        records come before any other record of that time.
        """
        self.reason = reason
        self.settles.settle()
        for robot in self.team.robots:
            self.trail.end_session(robot, "mission end")  # no charge goes unbooked
            robot.settle_energy()  # book the survival draw since the last booking
        self.log.emit(self.env.now, "mission_end", None, reason=reason, in_flight=len(self.mesh.in_flight_messages()))
        self.finished.succeed(reason)
