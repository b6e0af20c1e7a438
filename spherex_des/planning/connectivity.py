"""How a candidate hop changes the communication graph (vectorised over candidates)."""

from __future__ import annotations

import numpy as np
import numpy.typing as npt
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import connected_components

from spherex_des.comms.links import disk_adjacency, in_range_of


def components_after_move(others_xyz: npt.NDArray[np.float64], candidates_xyz: npt.NDArray[np.float64],
                          range_m: float) -> npt.NDArray[np.int64]:
    """Number of connected components once the mover stands at each candidate point.

    The graph has the ``others`` (fixed) plus the mover; links follow the disk model.

    Parameters
    ----------
    others_xyz : ndarray, shape (n, 3)
        Positions of the nodes that do not move, m.
    candidates_xyz : ndarray, shape (m, 3)
        Candidate positions of the mover, m.
    range_m : float
        Link range, m.

    Returns
    -------
    ndarray of int, shape (m,)
        Component count of the whole graph for each candidate.
    """
    n = len(others_xyz)
    if n == 0:
        return np.ones(len(candidates_xyz), dtype=np.int64)
    n_comp, labels = connected_components(csr_matrix(disk_adjacency(others_xyz, range_m)), directed=False)
    onehot = np.zeros((n, n_comp), dtype=np.int64)
    onehot[np.arange(n), labels] = 1
    touched = (in_range_of(candidates_xyz, others_xyz, range_m).astype(np.int64) @ onehot) > 0
    n_touched = touched.sum(axis=1)
    counts: npt.NDArray[np.int64] = np.where(n_touched == 0, n_comp + 1, n_comp - n_touched + 1).astype(np.int64)
    return counts
