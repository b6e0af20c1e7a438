"""``faults``: scheduled failures injected into a run."""

from __future__ import annotations

from typing import Literal

from spherex_des.scenario.base import StrictModel, field


class Fault(StrictModel):
    """One scheduled fault."""

    kind: Literal["robot_loss"] = field(..., "robot_loss: the robot stops working and relays nothing")
    robot: int = field(..., "Id of the robot affected (1..robots.count)", ge=1)
    t_s: float = field(..., "Mission time at which the fault strikes", "s", ge=0.0)
