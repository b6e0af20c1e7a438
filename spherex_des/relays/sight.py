"""Line of sight on the ground-truth cave map, in three dimensions.

A straight segment between two points ``(x, y, z)`` (z: height above the tube floor, m) is clear when
every sample along it lies in a floor cell that is not rock and below that cell's ceiling
(``CaveMap.ceiling_m``), and above the floor.  Samples are spaced a quarter of a cell apart, so a segment
cannot step over a wall one cell thick; points off the map count as rock.

Each segment is sampled on its own: ``ceil(length / step) + 1`` points evenly from one end to the other,
whatever other targets share the call.  The answer for a pair is therefore the same in every batch and
the same both ways (the point set is symmetric), so the planner and the mesh, which ask in different
batches and directions, agree about who sees whom.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import numpy.typing as npt

from spherex_des.cave.grid import CaveMap

#: Sample spacing along a segment, in cells.
SAMPLES_PER_CELL = 4

FloatArray = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]


def visible_from(cave: CaveMap, origin_xyz: Sequence[float] | FloatArray,
                 targets_xyz: Sequence[Sequence[float]] | FloatArray) -> BoolArray:
    """Whether each target sees ``origin_xyz`` (vectorised over the targets).

    Parameters
    ----------
    cave : CaveMap
        Ground truth (``occupied``, ``ceiling_m``, ``geometry``).
    origin_xyz : sequence of float
        One end of every segment, m.
    targets_xyz : array of shape (N, 3)
        The other ends, m.

    Returns
    -------
    ndarray of bool, shape (N,)
    """
    geo = cave.geometry
    a = np.asarray(origin_xyz, dtype=float).reshape(3)
    b = np.asarray(targets_xyz, dtype=float).reshape(-1, 3)
    if b.shape[0] == 0:
        return np.zeros(0, dtype=bool)
    length = np.linalg.norm(b[:, :2] - a[None, :2], axis=1)
    step = geo.resolution_m / SAMPLES_PER_CELL
    each = np.maximum(2, np.ceil(length / step).astype(np.int64) + 1)  # samples of each segment
    n = int(each.max())
    k = np.arange(n, dtype=float)
    t = np.minimum(k[None, :] / (each[:, None] - 1.0), 1.0)  # (N, n): a segment's own even spacing, then its end
    pts = a[None, None, :] + (b - a)[:, None, :] * t[:, :, None]  # (N, n, 3)
    cols = np.floor((pts[..., 0] - geo.origin_xy_m[0]) / geo.resolution_m).astype(np.int64)
    rows = np.floor((pts[..., 1] - geo.origin_xy_m[1]) / geo.resolution_m).astype(np.int64)
    inside = (rows >= 0) & (rows < geo.shape[0]) & (cols >= 0) & (cols < geo.shape[1])
    rr = np.clip(rows, 0, geo.shape[0] - 1)
    cc = np.clip(cols, 0, geo.shape[1] - 1)
    z = pts[..., 2]
    clear = inside & ~cave.occupied[rr, cc] & (z >= 0.0) & (z <= cave.ceiling_m[rr, cc])
    out: BoolArray = clear.all(axis=1)
    return out


def line_of_sight(cave: CaveMap, a_xyz: Sequence[float] | FloatArray, b_xyz: Sequence[float] | FloatArray) -> bool:
    """Whether the straight segment from ``a_xyz`` to ``b_xyz`` (m) is clear of rock, floor and ceiling."""
    return bool(visible_from(cave, a_xyz, np.asarray(b_xyz, dtype=float).reshape(1, 3))[0])
