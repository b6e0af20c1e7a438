"""Occupancy grids: the ground truth of a cave and the team's knowledge of it.

Cells are indexed ``[row, col]`` with ``row`` along y and ``col`` along x; cell ``(r, c)`` covers
``[x0 + c*res, x0 + (c+1)*res) x [y0 + r*res, y0 + (r+1)*res)`` in the map frame (metres).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from typing import Final

import numpy as np
import numpy.typing as npt

#: Cell states of a :class:`KnownMap`.
UNKNOWN: Final[int] = 0
FREE: Final[int] = 1
OCCUPIED: Final[int] = 2

BoolGrid = npt.NDArray[np.bool_]


@dataclass(frozen=True)
class GridGeometry:
    """Metric geometry of a grid.

    Attributes
    ----------
    resolution_m : float
        Cell size, m.
    origin_xy_m : tuple of float
        Map-frame coordinates of the corner of cell ``(0, 0)``, m.
    shape : tuple of int
        ``(rows, cols)``.
    """

    resolution_m: float
    origin_xy_m: tuple[float, float]
    shape: tuple[int, int]

    def cell_of(self, x_m: float, y_m: float) -> tuple[int, int]:
        """The ``(row, col)`` containing a point (may lie outside the grid)."""
        col = int(np.floor((x_m - self.origin_xy_m[0]) / self.resolution_m))
        row = int(np.floor((y_m - self.origin_xy_m[1]) / self.resolution_m))
        return row, col

    def centre_of(self, row: int, col: int) -> tuple[float, float]:
        """Map-frame centre of a cell, m."""
        return (self.origin_xy_m[0] + (col + 0.5) * self.resolution_m,
                self.origin_xy_m[1] + (row + 0.5) * self.resolution_m)

    def inside(self, row: int, col: int) -> bool:
        """Whether a cell index lies in the grid."""
        return 0 <= row < self.shape[0] and 0 <= col < self.shape[1]

    @property
    def cell_area_m2(self) -> float:
        """Area of one cell, m^2."""
        return self.resolution_m * self.resolution_m


@lru_cache(maxsize=64)
def disk_offsets(radius_cells: float) -> tuple[npt.NDArray[np.int64], npt.NDArray[np.int64]]:
    """Row/col offsets of the cells whose centres lie within ``radius_cells`` of a cell centre."""
    r = int(np.floor(radius_cells))
    dr, dc = np.mgrid[-r : r + 1, -r : r + 1]
    mask = dr * dr + dc * dc <= radius_cells * radius_cells
    return dr[mask].astype(np.int64), dc[mask].astype(np.int64)


@dataclass
class CaveMap:
    """Ground truth: where rock is, and how high the ceiling is.

    Attributes
    ----------
    geometry : GridGeometry
        Grid geometry.
    occupied : ndarray of bool
        ``True`` where rock (wall or boulder) fills the cell.
    ceiling_m : ndarray of float
        Ceiling height above the floor per cell, m.
    entrance_xy_m : tuple of float
        Floor point below the skylight (Base 1), m.
    skylight_depth_m : float
        Height of the pit rim (Base 0) above the floor, m.
    """

    geometry: GridGeometry
    occupied: BoolGrid
    ceiling_m: npt.NDArray[np.float32]
    entrance_xy_m: tuple[float, float]
    skylight_depth_m: float = 0.0

    @property
    def free_cells(self) -> int:
        """Number of floor (non-rock) cells."""
        return int(self.occupied.size - np.count_nonzero(self.occupied))

    def depth_m(self, x_m: float, y_m: float) -> float:
        """Distance into the tube from the entrance, measured along the tube axis (x), m."""
        return max(0.0, x_m - self.entrance_xy_m[0])

    def is_rock(self, x_m: float, y_m: float) -> bool:
        """Whether a point lies in rock (points off the map count as rock)."""
        row, col = self.geometry.cell_of(x_m, y_m)
        return not self.geometry.inside(row, col) or bool(self.occupied[row, col])


def paint_circles(occupied: BoolGrid, geometry: GridGeometry,
                  circles: list[tuple[float, float, float]]) -> None:
    """Mark every cell whose centre lies inside one of the ``(x, y, radius)`` circles as rock (in place)."""
    res = geometry.resolution_m
    x0, y0 = geometry.origin_xy_m
    rows, cols = geometry.shape
    for cx, cy, rad in circles:
        c_lo = max(0, int(np.floor((cx - rad - x0) / res)))
        c_hi = min(cols, int(np.ceil((cx + rad - x0) / res)) + 1)
        r_lo = max(0, int(np.floor((cy - rad - y0) / res)))
        r_hi = min(rows, int(np.ceil((cy + rad - y0) / res)) + 1)
        if c_lo >= c_hi or r_lo >= r_hi:
            continue
        xs = x0 + (np.arange(c_lo, c_hi) + 0.5) * res
        ys = y0 + (np.arange(r_lo, r_hi) + 0.5) * res
        inside = (xs[None, :] - cx) ** 2 + (ys[:, None] - cy) ** 2 <= rad * rad
        occupied[r_lo:r_hi, c_lo:c_hi] |= inside
