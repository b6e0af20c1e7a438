"""How a candidate hop changes the communication graph (vectorised over candidates).

The link model is a parameter: an *adjacency function* maps ``(n, 3)`` node positions (m) to an
``(n, n)`` boolean matrix of links (symmetric, no self-links).  The disk model of
:func:`spherex_des.comms.links.disk_adjacency` is one such function; a path-loss model with rock
occlusion is another.  All candidates are evaluated with a single call of the function.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import numpy.typing as npt
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import connected_components

from spherex_des.comms.links import disk_adjacency

Adjacency = Callable[[npt.NDArray[np.float64]], npt.NDArray[np.bool_]]


def disk_model(range_m: float) -> Adjacency:
    """The disk link model as an adjacency function (links up to ``range_m``, m)."""

    def adjacency(positions: npt.NDArray[np.float64]) -> npt.NDArray[np.bool_]:
        return disk_adjacency(positions, range_m)

    return adjacency


def _components(adj: npt.NDArray[np.bool_]) -> tuple[int, npt.NDArray[np.int64]]:
    if len(adj) == 0:
        return 0, np.zeros(0, dtype=np.int64)
    n_comp, labels = connected_components(csr_matrix(adj), directed=False)
    return int(n_comp), np.asarray(labels, dtype=np.int64)


class LinkCheck:
    """Which candidate positions of a moving node keep the communication graph together.

    The graph of the fixed nodes is analysed once; :meth:`allows` then tests candidates in
    batches with one call of the link model per batch.

    Parameters
    ----------
    fixed_xyz : ndarray, shape (n, 3)
        Nodes that stay where they are, m.
    current_xyz : ndarray, shape (3,)
        Where the mover stands now, m.
    adjacency : callable
        Link model (positions -> bool matrix).
    anchor : int or None
        Index in ``fixed_xyz`` of the base node (connected mode), or ``None`` (swarm mode).

    Notes
    -----
    Connected mode: every node that has a path to the anchor now (the mover included) must still
    have one with the mover at the candidate; a mover already cut off from the base may go
    anywhere that cuts nobody else off.  Swarm mode: the graph of all nodes must not fall into
    more pieces than it has now.
    """

    def __init__(self, fixed_xyz: npt.NDArray[np.float64], current_xyz: npt.NDArray[np.float64],
                 adjacency: Adjacency, anchor: int | None) -> None:
        self.fixed = np.asarray(fixed_xyz, dtype=float).reshape(-1, 3)
        self.adjacency = adjacency
        self.anchor = anchor
        n = len(self.fixed)
        adj = adjacency(np.vstack([self.fixed, np.asarray(current_xyz, dtype=float)[None, :]]))
        self.n_comp, labels = _components(adj[:n, :n])
        self.onehot = np.zeros((n, self.n_comp), dtype=np.int64)
        self.onehot[np.arange(n), labels] = 1
        now = (adj[n:, :n].astype(np.int64) @ self.onehot)[0] > 0
        self.pieces_now = self.n_comp - int(now.sum()) + 1
        self.free_to_roam = anchor is not None and not bool(now[labels[anchor]])
        self.must = now

    def allows(self, candidates_xyz: npt.NDArray[np.float64]) -> npt.NDArray[np.bool_]:
        """For each candidate ``(m, 3)`` position, whether the move keeps the graph together."""
        n, m = len(self.fixed), len(candidates_xyz)
        if m == 0:
            return np.zeros(0, dtype=bool)
        if n == 0 or self.free_to_roam:
            return np.ones(m, dtype=bool)
        adj = self.adjacency(np.vstack([self.fixed, candidates_xyz]))
        touched = (adj[n:, :n].astype(np.int64) @ self.onehot) > 0  # (m, n_comp)
        if self.anchor is None:
            result: npt.NDArray[np.bool_] = self.n_comp - touched.sum(axis=1) + 1 <= self.pieces_now
            return result
        ok: npt.NDArray[np.bool_] = (touched | ~self.must[None, :]).all(axis=1)
        return ok


def keeps_links(fixed_xyz: npt.NDArray[np.float64], current_xyz: npt.NDArray[np.float64],
                candidates_xyz: npt.NDArray[np.float64], adjacency: Adjacency,
                anchor: int | None) -> npt.NDArray[np.bool_]:
    """One-shot form of :class:`LinkCheck`: which candidates keep the graph together."""
    return LinkCheck(fixed_xyz, current_xyz, adjacency, anchor).allows(candidates_xyz)


def connected_to_anchor(positions_xyz: npt.NDArray[np.float64], adjacency: Adjacency,
                        anchor: int) -> npt.NDArray[np.bool_]:
    """For each node, whether it has a multi-hop path to node ``anchor``."""
    _, labels = _components(adjacency(positions_xyz))
    result: npt.NDArray[np.bool_] = labels == labels[anchor]
    return result


def component_count(positions_xyz: npt.NDArray[np.float64], adjacency: Adjacency) -> int:
    """Number of connected components of the link graph."""
    return _components(adjacency(positions_xyz))[0]
