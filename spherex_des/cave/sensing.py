"""Sensors that reveal the cave around a robot.

Two models:

- :func:`raycast_scan` (default): line-of-sight.  Rays leave the robot's cell every ~1 cell of
  arc at the rim; each ray stops at the first rock cell it meets (that cell is seen).  A cell of
  the vision disk is seen when it lies no farther than the stopping distance of its nearest ray,
  so rock occludes what lies behind it and the seen region has no pin-holes.
- :func:`disk_scan`: the paper's model, every cell within the vision radius is seen.

Both touch only the square window around the vision disk, so a scan costs the same on a 50 m
and a 5 km map.  The sensor origin is the centre of the robot's cell (at most half a cell from
the robot's true position).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import numpy.typing as npt

from spherex_des.cave.known import KnownMap


def _window(known: KnownMap, x_m: float, y_m: float, radius_m: float,
            ) -> tuple[int, int, int, int] | None:
    g = known.geometry
    res = g.resolution_m
    x0, y0 = g.origin_xy_m
    rows, cols = g.shape
    c_lo = max(0, int(np.floor((x_m - radius_m - x0) / res)))
    c_hi = min(cols, int(np.ceil((x_m + radius_m - x0) / res)) + 1)
    r_lo = max(0, int(np.floor((y_m - radius_m - y0) / res)))
    r_hi = min(rows, int(np.ceil((y_m + radius_m - y0) / res)) + 1)
    if c_lo >= c_hi or r_lo >= r_hi:
        return None
    return r_lo, r_hi, c_lo, c_hi


def disk_scan(known: KnownMap, x_m: float, y_m: float, radius_m: float) -> int:
    """Reveal every cell whose centre lies within ``radius_m`` of ``(x, y)`` (the paper's model).

    Parameters
    ----------
    known : KnownMap
        The map to update.
    x_m, y_m : float
        Sensor position, m.
    radius_m : float
        Vision radius, m.

    Returns
    -------
    int
        Cells newly explored.
    """
    win = _window(known, x_m, y_m, radius_m)
    if win is None:
        return 0
    r_lo, r_hi, c_lo, c_hi = win
    g = known.geometry
    xs = g.origin_xy_m[0] + (np.arange(c_lo, c_hi) + 0.5) * g.resolution_m
    ys = g.origin_xy_m[1] + (np.arange(r_lo, r_hi) + 0.5) * g.resolution_m
    mask = (xs[None, :] - x_m) ** 2 + (ys[:, None] - y_m) ** 2 <= radius_m * radius_m
    return known.reveal((slice(r_lo, r_hi), slice(c_lo, c_hi)), mask)


@dataclass(frozen=True)
class RayStencil:
    """Precomputed geometry of a line-of-sight scan of a given radius (in cells).

    Attributes
    ----------
    half : int
        Half width of the square window, cells.
    ray_rows, ray_cols : ndarray of int, shape (n_rays, n_steps)
        Window indices of the samples along each ray (one sample per cell of length).
    steps : ndarray of float, shape (n_steps,)
        Distance of each sample from the origin, cells.
    disk_rows, disk_cols : ndarray of int
        Window indices of the cells inside the vision disk.
    disk_rho : ndarray of float
        Their distance from the origin, cells.
    disk_ray : ndarray of int
        Index of the ray nearest in bearing to each disk cell.
    ray_flat, disk_flat : ndarray of int
        The same window cells as flat indices (row-major, width ``2 * half + 1``).
    """

    half: int
    ray_rows: npt.NDArray[np.int64]
    ray_cols: npt.NDArray[np.int64]
    steps: npt.NDArray[np.float64]
    disk_rows: npt.NDArray[np.int64]
    disk_cols: npt.NDArray[np.int64]
    disk_rho: npt.NDArray[np.float64]
    disk_ray: npt.NDArray[np.int64]
    ray_flat: npt.NDArray[np.intp]
    disk_flat: npt.NDArray[np.intp]


@lru_cache(maxsize=32)
def ray_stencil(radius_cells: float) -> RayStencil:
    """Build (and cache) the stencil of a line-of-sight scan of ``radius_cells``."""
    half = int(np.floor(radius_cells))
    n_rays = max(8, int(np.ceil(2.0 * np.pi * max(radius_cells, 1.0))))
    angles = np.arange(n_rays) * (2.0 * np.pi / n_rays)
    steps = np.arange(1, half + 1, dtype=float)
    ray_cols = np.rint(steps[None, :] * np.cos(angles)[:, None]).astype(np.int64) + half
    ray_rows = np.rint(steps[None, :] * np.sin(angles)[:, None]).astype(np.int64) + half
    dr, dc = np.mgrid[-half : half + 1, -half : half + 1]
    inside = dr * dr + dc * dc <= radius_cells * radius_cells
    drr, dcc = dr[inside].astype(np.int64), dc[inside].astype(np.int64)
    rho = np.hypot(drr, dcc).astype(float)
    bearing = np.mod(np.arctan2(drr, dcc), 2.0 * np.pi)
    ray = np.mod(np.rint(bearing / (2.0 * np.pi / n_rays)).astype(np.int64), n_rays)
    size = 2 * half + 1
    ray_flat = (ray_rows * size + ray_cols).astype(np.intp)
    disk_flat = ((drr + half) * size + dcc + half).astype(np.intp)
    return RayStencil(half, ray_rows, ray_cols, steps, drr + half, dcc + half, rho, ray, ray_flat, disk_flat)


def raycast_scan(known: KnownMap, x_m: float, y_m: float, radius_m: float) -> int:
    """Reveal the cells within ``radius_m`` that are in line of sight of ``(x, y)``.

    Parameters
    ----------
    known : KnownMap
        The map to update (its ground truth says where rock is; off the map counts as rock).
    x_m, y_m : float
        Sensor position, m.
    radius_m : float
        Vision radius, m.

    Returns
    -------
    int
        Cells newly explored.
    """
    g = known.geometry
    rows, cols = g.shape
    row, col = g.cell_of(x_m, y_m)
    if not g.inside(row, col):
        return 0
    st = ray_stencil(round(radius_m / g.resolution_m, 9))
    h = st.half
    size = 2 * h + 1
    # ground truth in the window; cells off the map are rock
    occ = np.ones((size, size), dtype=bool)
    r_lo, r_hi = max(0, row - h), min(rows, row + h + 1)
    c_lo, c_hi = max(0, col - h), min(cols, col + h + 1)
    occ[r_lo - (row - h) : r_hi - (row - h), c_lo - (col - h) : c_hi - (col - h)] = \
        known.truth.occupied[r_lo:r_hi, c_lo:c_hi]
    if st.steps.size:
        along = occ.ravel()[st.ray_flat]
        first = along.argmax(axis=1)
        stop = np.where(along[np.arange(len(first)), first], st.steps[first], np.inf)
    else:
        stop = np.full(1, np.inf)
    seen_disk = st.disk_rho <= stop[st.disk_ray] + 0.5
    mask = np.zeros((size, size), dtype=bool)
    mask.ravel()[st.disk_flat[seen_disk]] = True
    sub = mask[r_lo - (row - h) : r_hi - (row - h), c_lo - (col - h) : c_hi - (col - h)]
    return known.reveal((slice(r_lo, r_hi), slice(c_lo, c_hi)), sub)


def scan(known: KnownMap, x_m: float, y_m: float, radius_m: float, model: str) -> int:
    """Dispatch to the scenario's sensor ``model`` (``ray_cast`` or ``disk``); return new cells."""
    if model == "disk":
        return disk_scan(known, x_m, y_m, radius_m)
    return raycast_scan(known, x_m, y_m, radius_m)
