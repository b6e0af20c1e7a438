"""Fault injection: scheduled failures strike robots at their time."""

from __future__ import annotations

from collections.abc import Generator
from typing import Any

import simpy

from spherex_des.agents.team import Team
from spherex_des.scenario.faults import Fault


class FaultInjector:
    """Starts one process per scheduled fault.

    Parameters
    ----------
    env : simpy.Environment
        Simulation environment.
    team : Team
        The robots faults strike.
    faults : list of Fault
        The scenario's ``faults`` section.
    """

    def __init__(self, env: simpy.Environment, team: Team, faults: list[Fault]) -> None:
        self.env = env
        self.team = team
        self.procs = [env.process(self.strike(fault)) for fault in faults]

    def strike(self, fault: Fault) -> Generator[simpy.Event, Any, None]:
        """Wait for the fault's time, then apply it."""
        yield self.env.timeout(fault.t_s)
        robot = next((rb for rb in self.team.robots if rb.id == fault.robot), None)
        if robot is not None and robot.alive:
            robot.fail(fault.kind)
