"""Where to lay the next mirror: placement policies as pure functions.

A policy is asked before a robot hops from ``current`` to ``next``: should a mirror go down at
``current`` (the robot's present landing point) before it leaves?  Mirrors stand ``mount_height_m``
above the floor.  The trail only grows deeper: a robot that is not beyond the last mirror never lays one.

- ``chain`` keeps the trail unbroken with as few mirrors as possible: lay one at ``current`` exactly when
  ``next`` would not see the last mirror (``current`` still does), or would be farther from it than
  ``max_leg_m`` (the reach of a robot's optical terminal, when the trail carries an optical link).
- ``budget`` stretches a fixed stock as deep as a target depth: lay one at ``current`` when ``next`` would
  be more than ``spacing = target depth / stock`` deeper than the last mirror, or would not see it (never a
  gap in sight, so a trail that runs short of stock ends early rather than breaking).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

from spherex_des.cave.grid import CaveMap
from spherex_des.relays.sight import line_of_sight

Point = tuple[float, float, float]
Policy = Literal["chain", "budget"]


@dataclass(frozen=True)
class Decision:
    """A policy's answer.

    Attributes
    ----------
    place : bool
        Lay a mirror at the current point.
    reason : str
        ``out_of_sight`` (next would not see the last mirror), ``out_of_reach`` (next would be farther than
        ``max_leg_m`` from it), ``spacing`` (budget spacing reached),
        ``behind`` (the robot is not beyond the last mirror), ``in_sight`` (no need), ``broken`` (the current
        point does not see the last mirror: the trail cannot be extended from here).
    """

    place: bool
    reason: str


def mount(point: Sequence[float], mount_height_m: float) -> Point:
    """The mirror position for a landing point: same x, y, at the mounting height above the floor (m)."""
    return (float(point[0]), float(point[1]), float(mount_height_m))


def budget_spacing_m(stock: int, target_depth_m: float) -> float:
    """Depth between mirrors that spreads ``stock`` mirrors evenly down to ``target_depth_m`` (m)."""
    if stock <= 0:
        return float("inf")
    return target_depth_m / stock


def decide(cave: CaveMap, policy: Policy, last_mirror_xyz: Sequence[float], current_xy: Sequence[float],
           next_xy: Sequence[float], mount_height_m: float, spacing_m: float = float("inf"),
           max_leg_m: float = float("inf")) -> Decision:
    """Should a mirror be laid at ``current_xy`` before the hop to ``next_xy``?

    Parameters
    ----------
    cave : CaveMap
        Ground truth (for line of sight and depth).
    policy : {"chain", "budget"}
        Placement policy.
    last_mirror_xyz : sequence of float
        Position of the deepest mirror of the trail, m.
    current_xy, next_xy : sequence of float
        The robot's present landing point and the one it is about to hop to, m.
    mount_height_m : float
        Mirror height above the floor, m.
    spacing_m : float
        ``budget``: depth between mirrors, m.
    max_leg_m : float
        Lay a mirror (both policies) before ``next`` gets farther than this from the last mirror, m.
    """
    last = (float(last_mirror_xyz[0]), float(last_mirror_xyz[1]), float(last_mirror_xyz[2]))
    here = mount(current_xy, mount_height_m)
    there = mount(next_xy, mount_height_m)
    depth_last = cave.depth_m(last[0], last[1])
    if cave.depth_m(here[0], here[1]) <= depth_last and cave.depth_m(there[0], there[1]) <= depth_last:
        return Decision(False, "behind")
    here_deeper = cave.depth_m(here[0], here[1]) > depth_last
    if line_of_sight(cave, last, there):
        if math.dist(last, there) > max_leg_m and here_deeper and line_of_sight(cave, last, here):
            return Decision(True, "out_of_reach")
        if policy == "budget" and cave.depth_m(there[0], there[1]) - depth_last > spacing_m \
                and cave.depth_m(here[0], here[1]) > depth_last:
            return Decision(True, "spacing")
        return Decision(False, "in_sight")
    if not line_of_sight(cave, last, here):
        return Decision(False, "broken")
    if cave.depth_m(here[0], here[1]) <= depth_last:
        return Decision(False, "behind")
    return Decision(True, "out_of_sight")


def lay_along(cave: CaveMap, policy: Policy, path_xy: Sequence[Sequence[float]], first_mirror_xyz: Sequence[float],
              mount_height_m: float, stock: int, spacing_m: float = float("inf")) -> list[Point]:
    """Walk one robot along ``path_xy`` (its landing points, m) and return the mirrors laid, entrance first.

    The first entry is ``first_mirror_xyz`` (the entrance mirror); the walk stops laying when the stock runs out.
    """
    mirrors: list[Point] = [(float(first_mirror_xyz[0]), float(first_mirror_xyz[1]), float(first_mirror_xyz[2]))]
    left = stock
    for here, there in itertools.pairwise(path_xy):
        if left <= 0:
            break
        if decide(cave, policy, mirrors[-1], here, there, mount_height_m, spacing_m).place:
            mirrors.append(mount(here, mount_height_m))
            left -= 1
    return mirrors
