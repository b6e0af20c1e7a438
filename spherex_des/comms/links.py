"""Which nodes can talk to each other: link models as pure functions of positions."""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

Positions = npt.NDArray[np.float64]


def pairwise_distance_m(positions: Positions) -> npt.NDArray[np.float64]:
    """Euclidean distance matrix of ``(n, 3)`` positions, m."""
    diff = positions[:, None, :] - positions[None, :, :]
    dist: npt.NDArray[np.float64] = np.sqrt(np.einsum("ijk,ijk->ij", diff, diff))
    return dist


def disk_adjacency(positions: Positions, range_m: float) -> npt.NDArray[np.bool_]:
    """Links of the disk model: nodes closer than ``range_m`` (no self-links).

    Parameters
    ----------
    positions : ndarray, shape (n, 3)
        Node positions, m.
    range_m : float
        Link range, m.
    """
    adj = pairwise_distance_m(positions) <= range_m
    np.fill_diagonal(adj, False)
    return adj


def in_range_of(points: Positions, others: Positions, range_m: float) -> npt.NDArray[np.bool_]:
    """``(m, n)`` mask: candidate point ``i`` is within ``range_m`` of node ``j``."""
    diff = points[:, None, :] - others[None, :, :]
    mask: npt.NDArray[np.bool_] = np.einsum("ijk,ijk->ij", diff, diff) <= range_m * range_m
    return mask
