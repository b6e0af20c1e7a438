"""Sensors that reveal the cave around a robot."""

from __future__ import annotations

import numpy as np

from spherex_des.cave.known import KnownMap


def disk_scan(known: KnownMap, x_m: float, y_m: float, radius_m: float) -> int:
    """Reveal every cell whose centre lies within ``radius_m`` of ``(x, y)`` (the paper's model).

    Only the square window around the disk is touched, so the cost does not grow with the map.

    Returns
    -------
    int
        Cells newly explored.
    """
    g = known.geometry
    res = g.resolution_m
    x0, y0 = g.origin_xy_m
    rows, cols = g.shape
    c_lo = max(0, int(np.floor((x_m - radius_m - x0) / res)))
    c_hi = min(cols, int(np.ceil((x_m + radius_m - x0) / res)) + 1)
    r_lo = max(0, int(np.floor((y_m - radius_m - y0) / res)))
    r_hi = min(rows, int(np.ceil((y_m + radius_m - y0) / res)) + 1)
    if c_lo >= c_hi or r_lo >= r_hi:
        return 0
    xs = x0 + (np.arange(c_lo, c_hi) + 0.5) * res
    ys = y0 + (np.arange(r_lo, r_hi) + 0.5) * res
    mask = (xs[None, :] - x_m) ** 2 + (ys[:, None] - y_m) ** 2 <= radius_m * radius_m
    return known.reveal((slice(r_lo, r_hi), slice(c_lo, c_hi)), mask)
