"""Where and when a relay base is laid, and how much cable joins it to the last one (pure, no simpy).

The trigger looks at the chain's end: the foremost working robot (the deepest along the tube axis x).
``distance`` lays a base once that robot is ``spacing_m`` deeper than the last base; ``hops`` once it is
``spacing_hops`` radio hops from the last base (the fewest hops over the link model's graph).  With
``lay_when_stalled`` a front that cannot advance (an iteration without a move) lays the next base where it
stands once it is ``min_spacing_m`` deeper than the last base (:func:`stall_base_due`).  The cable
is strung along the chain: its length is the shortest path from the last base to the new one over the
chain's links, each leg a straight line between two nodes, plus the slack.
"""

from __future__ import annotations

import itertools

import numpy as np
import numpy.typing as npt

__all__ = ["base_due", "chain_hops", "chain_path", "stall_base_due"]


def chain_hops(adjacency: npt.NDArray[np.bool_], src: int, dst: int) -> int | None:
    """The fewest links between nodes ``src`` and ``dst`` of a link graph, or ``None`` when apart.

    Parameters
    ----------
    adjacency : ndarray of bool, shape (n, n)
        Links (symmetric).
    src, dst : int
        Node indices.
    """
    if src == dst:
        return 0
    from scipy.sparse import csr_matrix  # only when a base is due: a run without bases never imports scipy
    from scipy.sparse.csgraph import breadth_first_order

    graph = csr_matrix(np.asarray(adjacency, dtype=bool))
    order, pred = breadth_first_order(graph, src, directed=False, return_predecessors=True)
    if dst not in set(order.tolist()):
        return None
    hops, node = 0, dst
    while node != src:
        node = int(pred[node])
        hops += 1
    return hops


def chain_path(positions_xyz: npt.NDArray[np.float64], adjacency: npt.NDArray[np.bool_], src: int,
               dst: int) -> tuple[float, list[int]] | None:
    """The shortest path from ``src`` to ``dst`` over the links, each leg a straight line: its length (m) and nodes.

    Parameters
    ----------
    positions_xyz : ndarray, shape (n, 3)
        Node positions, m.
    adjacency : ndarray of bool, shape (n, n)
        Links (symmetric).
    src, dst : int
        Node indices.

    Returns
    -------
    tuple of (float, list of int) or None
        Length in m and the node indices from ``src`` to ``dst``; ``None`` when they are apart.
    """
    from scipy.sparse import csr_matrix  # only when a base is laid
    from scipy.sparse.csgraph import dijkstra

    xyz = np.asarray(positions_xyz, dtype=float).reshape(-1, 3)
    if src == dst:
        return 0.0, [src]
    diff = xyz[:, None, :] - xyz[None, :, :]
    dist = np.sqrt(np.einsum("ijk,ijk->ij", diff, diff))
    adj = np.asarray(adjacency, dtype=bool) & ~np.eye(len(xyz), dtype=bool)
    # a leg of length 0 (two nodes on one spot) must stay an edge: csgraph drops explicit zeros
    weights = np.where(adj, np.maximum(dist, 1e-12), 0.0)
    length, pred = dijkstra(csr_matrix(weights), directed=False, indices=src, return_predecessors=True)
    if not np.isfinite(length[dst]):
        return None
    path = [dst]
    while path[-1] != src:
        path.append(int(pred[path[-1]]))
    path.reverse()
    total = 0.0
    for a, b in itertools.pairwise(path):
        total += float(dist[a, b])
    return total, path


def base_due(trigger: str, front_depth_m: float, last_base_depth_m: float, hops: int | None,
             spacing_m: float, spacing_hops: int) -> bool:
    """Whether the chain's end is far enough from the last base for the next one.

    Parameters
    ----------
    trigger : {"distance", "hops"}
        The rule of ``relays.bases.trigger``.
    front_depth_m : float
        Depth (x) of the foremost working robot, m.
    last_base_depth_m : float
        Depth (x) of the last base laid (Base 1 before the first), m.
    hops : int or None
        Radio hops from the foremost robot to the last base (``None``: no path).
    spacing_m : float
        ``distance``: the depth beyond the last base that lays the next, m.
    spacing_hops : int
        ``hops``: the hops that lay the next.
    """
    if trigger == "distance":
        return front_depth_m - last_base_depth_m >= spacing_m
    return hops is not None and hops >= spacing_hops


def stall_base_due(front_depth_m: float, last_base_depth_m: float, min_spacing_m: float) -> bool:
    """Whether a front that cannot advance stands far enough beyond the last base to lay the next one there.

    Parameters
    ----------
    front_depth_m : float
        Depth (x) of the foremost working robot, m.
    last_base_depth_m : float
        Depth (x) of the last base laid (Base 1 before the first), m.
    min_spacing_m : float
        The least depth beyond the last base at which a stalled front lays a base, m.
    """
    return front_depth_m - last_base_depth_m >= min_spacing_m
