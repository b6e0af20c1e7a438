"""Following the trail home: from a robot, mirror by mirror, back to Base 1.

Mirrors are landmarks the team knows the positions of.  A robot heads for the mirror nearest the
entrance (lowest index) among those it can see, lands below it, and repeats; the entrance mirror
(index 0) stands over Base 1.  Each leg is a straight line in sight, so it crosses no rock.  On an
unbroken trail (every mirror sees the one before it) the walk always reaches Base 1.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from spherex_des.cave.grid import CaveMap
from spherex_des.relays.sight import visible_from

Point = tuple[float, float, float]


def trail_home(cave: CaveMap, mirrors_xyz: Sequence[Sequence[float]], robot_xyz: Sequence[float],
               eye_height_m: float) -> list[int] | None:
    """Mirror indices a robot visits on its way home, ending with 0 (the entrance mirror over Base 1).

    Parameters
    ----------
    cave : CaveMap
        Ground truth.
    mirrors_xyz : sequence of points
        Trail mirrors, entrance mirror first, m.
    robot_xyz : sequence of float
        The robot's floor position (its z is ignored), m.
    eye_height_m : float
        Height of the robot's sensor above the floor, m.

    Returns
    -------
    list of int, or None
        Indices in visiting order; ``None`` when the robot sees no mirror or the trail is broken.
    """
    mirrors = np.asarray(mirrors_xyz, dtype=float).reshape(-1, 3)
    if mirrors.shape[0] == 0:
        return None
    here = np.array([float(robot_xyz[0]), float(robot_xyz[1]), eye_height_m])
    visits: list[int] = []
    while True:
        seen = np.flatnonzero(visible_from(cave, here, mirrors))
        if visits:
            seen = seen[seen < visits[-1]]
        if seen.size == 0:
            return None
        k = int(seen[0])
        visits.append(k)
        if k == 0:
            return visits
        here = np.array([mirrors[k, 0], mirrors[k, 1], eye_height_m])


def waypoints_home(cave: CaveMap, mirrors_xyz: Sequence[Sequence[float]], robot_xyz: Sequence[float],
                   eye_height_m: float) -> list[Point] | None:
    """Floor points below the mirrors of :func:`trail_home`, in order (the last one is Base 1), m."""
    visits = trail_home(cave, mirrors_xyz, robot_xyz, eye_height_m)
    if visits is None:
        return None
    return [(float(mirrors_xyz[k][0]), float(mirrors_xyz[k][1]), 0.0) for k in visits]
