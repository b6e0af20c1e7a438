"""The multi-robot frontier hop planner of the paper (Table III).

For the robot whose turn it is: pick a random frontier point; the direction ``u`` from the robot
to it must not cross a known obstacle; then the hop distance is the largest, within the hop
range and not beyond the frontier point, such that

- the flight path and the landing footprint (robot radius + clearance) lie in explored free space,
- the landing point keeps clear of the other robots, and
- the communication graph does not fall into more pieces than before the hop (``connected``:
  all robots and Base 1; ``swarm``: the robots among themselves).

If a direction yields no such distance, another frontier point is tried, up to
``direction_tries``; then the robot passes its turn.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from spherex_des.cave.grid import FREE, OCCUPIED, disk_offsets
from spherex_des.cave.known import KnownMap
from spherex_des.planning.connectivity import components_after_move


@dataclass(frozen=True)
class HopPlan:
    """A planned hop.

    Attributes
    ----------
    target_xy_m : tuple of float
        Landing point, m.
    distance_m : float
        Hop distance, m.
    frontier_xy_m : tuple of float
        The frontier point that set the direction, m.
    tries : int
        Frontier points drawn before this one succeeded.
    """

    target_xy_m: tuple[float, float]
    distance_m: float
    frontier_xy_m: tuple[float, float]
    tries: int


@dataclass(frozen=True)
class PlannerLimits:
    """Parameters of one planning call (metres unless stated)."""

    hop_range_m: float
    min_hop_m: float
    step_m: float
    footprint_m: float
    separation_m: float
    range_m: float
    tries: int


def _ray_cells(known: KnownMap, start: npt.NDArray[np.float64], direction: npt.NDArray[np.float64],
               length_m: float) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.uint8]]:
    """Sample the known-map state along a ray every half cell: distances (m) and states."""
    g = known.geometry
    n = max(2, int(np.ceil(length_m / (0.5 * g.resolution_m))) + 1)
    s = np.linspace(0.0, length_m, n)
    pts = start[None, :] + s[:, None] * direction[None, :]
    cols = np.floor((pts[:, 0] - g.origin_xy_m[0]) / g.resolution_m).astype(np.int64)
    rows = np.floor((pts[:, 1] - g.origin_xy_m[1]) / g.resolution_m).astype(np.int64)
    inside = (rows >= 0) & (rows < g.shape[0]) & (cols >= 0) & (cols < g.shape[1])
    states = np.full(n, OCCUPIED, dtype=np.uint8)
    states[inside] = known.state[rows[inside], cols[inside]]
    return s, states


def footprint_free(known: KnownMap, points_xy: npt.NDArray[np.float64], radius_m: float) -> npt.NDArray[np.bool_]:
    """For each point, whether every cell within ``radius_m`` is explored free space."""
    g = known.geometry
    dr, dc = disk_offsets(radius_m / g.resolution_m)
    cols = np.floor((points_xy[:, 0] - g.origin_xy_m[0]) / g.resolution_m).astype(np.int64)
    rows = np.floor((points_xy[:, 1] - g.origin_xy_m[1]) / g.resolution_m).astype(np.int64)
    rr = rows[:, None] + dr[None, :]
    cc = cols[:, None] + dc[None, :]
    inside = (rr >= 0) & (rr < g.shape[0]) & (cc >= 0) & (cc < g.shape[1])
    ok = inside.all(axis=1)
    rr_c = np.clip(rr, 0, g.shape[0] - 1)
    cc_c = np.clip(cc, 0, g.shape[1] - 1)
    result: npt.NDArray[np.bool_] = ok & (known.state[rr_c, cc_c] == FREE).all(axis=1)
    return result


def plan_hop(known: KnownMap, mover_xyz: npt.NDArray[np.float64], others_xyz: npt.NDArray[np.float64],
             robots_xyz: npt.NDArray[np.float64], limits: PlannerLimits,
             rng: np.random.Generator) -> HopPlan | str:
    """Plan the next hop of one robot.

    Parameters
    ----------
    known : KnownMap
        The team's known map.
    mover_xyz : ndarray, shape (3,)
        Position of the robot to move, m.
    others_xyz : ndarray, shape (n, 3)
        Nodes whose connectivity must be kept (other robots, plus Base 1 in connected mode), m.
    robots_xyz : ndarray, shape (k, 3)
        Other robots (for the landing separation), m.
    limits : PlannerLimits
        Hop range, steps, footprint, link range and tries.
    rng : numpy.random.Generator
        The planner's stream.

    Returns
    -------
    HopPlan or str
        The plan, or the reason no hop was found.
    """
    frontier = known.frontier_cells()
    if frontier.size == 0:
        return "no frontier left"
    g = known.geometry
    start = mover_xyz[:2].astype(float)
    z = float(mover_xyz[2])
    before = int(components_after_move(others_xyz, mover_xyz[None, :], limits.range_m)[0])
    picks = rng.choice(frontier, size=min(limits.tries, frontier.size), replace=frontier.size < limits.tries)
    for attempt, flat in enumerate(picks.tolist(), start=1):
        row, col = divmod(int(flat), g.shape[1])
        point = np.array(g.centre_of(row, col))
        delta = point - start
        dist = float(np.hypot(*delta))
        if dist < limits.min_hop_m:
            continue
        u = delta / dist
        s, states = _ray_cells(known, start, u, dist)
        if np.any(states == OCCUPIED):
            continue  # the direction crosses a known obstacle
        blocked = np.flatnonzero(states != FREE)
        path_max = float(s[blocked[0]]) - 0.5 * g.resolution_m if blocked.size else dist
        d_max = min(limits.hop_range_m, dist, path_max)
        if d_max < limits.min_hop_m:
            continue
        n = int(np.floor((d_max - limits.min_hop_m) / limits.step_m)) + 1
        dists = d_max - limits.step_m * np.arange(n)
        pts = start[None, :] + dists[:, None] * u[None, :]
        ok = footprint_free(known, pts, limits.footprint_m)
        if len(robots_xyz):
            sep = np.hypot(pts[:, None, 0] - robots_xyz[None, :, 0], pts[:, None, 1] - robots_xyz[None, :, 1])
            ok &= (sep >= limits.separation_m).all(axis=1)
        if not ok.any():
            continue
        idx = np.flatnonzero(ok)
        cand = np.column_stack([pts[idx], np.full(len(idx), z)])
        comps = components_after_move(others_xyz, cand, limits.range_m)
        good = idx[comps <= before]
        if good.size:
            best = int(good[0])  # candidates run longest first
            return HopPlan((float(pts[best, 0]), float(pts[best, 1])), float(dists[best]),
                           (float(point[0]), float(point[1])), attempt)
    return "no safe hop"
