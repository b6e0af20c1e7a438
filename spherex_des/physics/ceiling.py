"""The ceiling along a hop's ground track, read from a per-cell ceiling-height grid (pure numpy)."""

from __future__ import annotations

import functools
import math

import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.float64]


def ceiling_profile(ceiling_m: npt.NDArray[np.floating], resolution_m: float, origin_xy_m: tuple[float, float],
                    start_xy_m: tuple[float, float], end_xy_m: tuple[float, float],
                    ) -> tuple[FloatArray, FloatArray]:
    """Sample the ceiling grid along the straight segment from start to end.

    Parameters
    ----------
    ceiling_m : 2-D array
        Ceiling height per cell ``[row, col]`` (row along y), m.
    resolution_m : float
        Cell size, m.
    origin_xy_m : tuple of float
        Map coordinates of the corner of cell ``(0, 0)``, m.
    start_xy_m, end_xy_m : tuple of float
        Ends of the ground track, m.

    Returns
    -------
    fractions : ndarray
        Fractions ``0..1`` of the way, one sample per cell length (both ends included).
    heights_m : ndarray
        Ceiling height of the cell under each sample, m (points off the grid take the nearest cell).
    """
    (x0, y0), (x1, y1) = start_xy_m, end_xy_m
    n = max(2, math.ceil(math.hypot(x1 - x0, y1 - y0) / resolution_m) + 1)
    frac = sample_fractions(n)
    # the cell of each sample: floor((x0 + f (x1 - x0) - origin) / resolution), the same operations in the
    # same order, worked in place (a hop samples a few hundred points: numpy's per-call cost dominates)
    cols_m = frac * (x1 - x0)
    cols_m += x0
    cols_m -= origin_xy_m[0]
    cols_m /= resolution_m
    rows_m = frac * (y1 - y0)
    rows_m += y0
    rows_m -= origin_xy_m[1]
    rows_m /= resolution_m
    cols = np.floor(cols_m, out=cols_m).astype(np.int64)
    rows = np.floor(rows_m, out=rows_m).astype(np.int64)
    # off the grid: the nearest cell (``np.clip`` without its argument checks)
    np.minimum(np.maximum(rows, 0, out=rows), ceiling_m.shape[0] - 1, out=rows)
    np.minimum(np.maximum(cols, 0, out=cols), ceiling_m.shape[1] - 1, out=cols)
    return frac, np.asarray(ceiling_m[rows, cols], dtype=np.float64)


@functools.lru_cache(maxsize=4096)
def sample_fractions(n: int) -> FloatArray:
    """``np.linspace(0, 1, n)``, made once per ``n`` and read-only (every hop of a length shares it)."""
    frac = np.linspace(0.0, 1.0, n)
    frac.flags.writeable = False
    return frac


def scatter_offset_m(distance_m: float, fraction: float, rng: np.random.Generator) -> tuple[float, float]:
    """Landing error ``(dx, dy)``: Gaussian, standard deviation ``fraction * distance`` per axis, m."""
    dx, dy = rng.normal(0.0, fraction * distance_m, size=2)
    return float(dx), float(dy)
