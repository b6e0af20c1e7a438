"""Every node's route to one sink on a dense graph, from a weight matrix (the answer of Dijkstra's, exactly).

:func:`~spherex_des.comms.radio.routing.next_hops` relaxes every edge in Python: O(E) steps, about 0.3 s
on the radio graph of 1,000 robots on the start lattice (some 250,000 links).  The same answer follows from
the route costs alone, which a Dijkstra over a dense matrix of edge costs gives in n vector steps
(:func:`_costs`: settle the least tentative cost, relax its whole row at once):

1. **Costs.**  With every edge cost positive and never lost in rounding (``d + w > d``: the least cost
   exceeds a step of the largest route cost), the route costs are the one solution of
   ``cost[u] = min over v of fl(cost[v] + w(v, u))``, ``cost[sink] = 0``: any Dijkstra that adds the same two
   floats finds the same costs, bit for bit.
2. **Predecessors.**  The reference keeps, for each node, the first neighbour *settled* that gives its cost
   (it replaces a node's entry only for a strictly smaller cost).  The nodes are settled by cost; those of
   one cost by their heap counter, i.e. by the order their predecessors were settled in, then by their place
   among the predecessor's neighbours (a node's last entry is pushed while its predecessor's links are
   scanned).  So among the neighbours that give a node's cost, the first settled is one of the least cost;
   only when several of them tie does the order within that cost decide.

:class:`DenseRoutes` keeps the weight matrix of the last graph and patches the rows and columns of the
radios the caller says were touched; :meth:`DenseRoutes.next_hops` returns the reference's two dicts, in its
order, or ``None`` when an edge cost is not positive or is lost in rounding (the caller then runs the
reference).  It also tells whether every reached node has a single cheapest neighbour (the condition under
which :class:`~spherex_des.comms.radio.incremental_routes.IncrementalRoutes` may update the tree later), as a
matrix test instead of a walk over every link.
"""

from __future__ import annotations

from collections.abc import Hashable, Mapping, Sequence
from collections.abc import Set as AbstractSet
from typing import Any

import networkx as nx
import numpy as np
import numpy.typing as npt

from spherex_des.comms.radio.routing import OpticalHop, Weight, edge_cost

Node = Hashable
Adj = Mapping[Node, Mapping[Node, dict[str, Any]]]

__all__ = ["DenseAnswer", "DenseRoutes"]

#: next hops, route costs (both in the reference's order) and whether every reached node has one cheapest
#: neighbour
DenseAnswer = tuple[dict[Node, Node], dict[Node, float], bool]


class DenseRoutes:
    """Routes to a sink over a graph held as a dense matrix of edge costs, patched from one graph to the next.

    Attributes
    ----------
    rebuilds, patches : int
        How many matrices were filled from the whole graph, and how many patched from the touched rows.
    """

    def __init__(self) -> None:
        self._nodes: list[Node] = []
        self._index: dict[Node, int] = {}
        self._weight: Weight | None = None
        #: edge costs, ``inf`` where there is no edge (the diagonal too)
        self._w: npt.NDArray[np.float64] = np.zeros((0, 0))
        self.rebuilds = 0
        self.patches = 0

    # -- the matrix ---------------------------------------------------------------------------------
    def _row(self, nbrs: Mapping[Node, dict[str, Any]], weight: Weight
             ) -> tuple[list[int], list[float]]:
        index = self._index
        cols = [index[v] for v in nbrs]
        if weight == "signal":   # max(1e-6, loss), as routing.next_hops inlines it
            vals = [w if (w := e["path_loss_db"]) > 1e-6 else 1e-6 for e in nbrs.values()]
        elif weight == "hops":
            vals = [1.0] * len(cols)
        else:
            cost = edge_cost(weight)
            vals = [float(cost(None, None, e)) for e in nbrs.values()]
        return cols, vals

    def _fill(self, adj: Adj, weight: Weight, touched: AbstractSet[Node] | None) -> None:
        nodes = list(adj)
        if touched is None or weight != self._weight or nodes != self._nodes:
            self.rebuilds += 1
            self._nodes, self._weight = nodes, weight
            self._index = {n: i for i, n in enumerate(nodes)}
            n = len(nodes)
            w = np.full((n, n), np.inf)
            for i, u in enumerate(nodes):
                cols, vals = self._row(adj[u], weight)
                w[i, cols] = vals
            self._w = w
            return
        self.patches += 1
        w = self._w
        for u in touched:
            if u not in self._index:
                continue
            i = self._index[u]
            w[i, :] = np.inf
            w[:, i] = np.inf
            cols, vals = self._row(adj[u], weight)
            w[i, cols] = vals
            w[cols, i] = vals

    # -- the answer ---------------------------------------------------------------------------------
    def next_hops(self, graph: nx.Graph, dst: Node, weight: Weight,
                  touched: AbstractSet[Node] | None = None) -> DenseAnswer | None:
        """As :func:`~spherex_des.comms.radio.routing.next_hops`, plus whether each node has one cheapest neighbour.

        ``touched`` covers every edge that changed since the graph of the last call (each such edge has an end
        in it), on the same nodes in the same order; ``None`` fills the matrix anew.  Returns ``None`` when the
        costs do not allow the matrix form (a cost that is not positive, or lost in rounding).
        """
        adj: Adj = graph._adj
        if dst not in adj:
            return {}, {}, True
        self._fill(adj, weight, touched)
        w = self._w
        src = self._index[dst]
        dist = _costs(w, src)
        reached = np.isfinite(dist)
        # every cost positive and larger than a step of the largest route cost: no relaxation is lost
        if w.size > 1 and not float(w.min()) > float(np.spacing(dist[reached].max())):
            return None
        return _answer(self._nodes, adj, w, dist, src)


def _costs(w: npt.NDArray[np.float64], src: int) -> npt.NDArray[np.float64]:
    """Route costs from ``src`` over the cost matrix ``w`` (Dijkstra's on the dense matrix, one row per step).

    Each step settles the least tentative cost and relaxes its row by ``cost + w``, the very sum the
    reference forms, so the costs are the reference's floats.
    """
    n = len(w)
    dist = np.full(n, np.inf)
    tent = np.full(n, np.inf)
    tent[src] = 0.0
    block = np.zeros(n)   # inf once settled: a settled node is never relaxed again
    for _ in range(n):
        v = int(tent.argmin())
        d = float(tent[v])
        if d == np.inf:
            break
        dist[v] = d
        tent[v] = np.inf
        block[v] = np.inf
        np.minimum(tent, (d + w[v]) + block, out=tent)
    return dist


def _answer(nodes: Sequence[Node], adj: Adj, w: npt.NDArray[np.float64], dist: npt.NDArray[np.float64],
            src: int) -> DenseAnswer:
    """The reference's predecessors and settling order from the exact costs (see the module docstring)."""
    reached = np.flatnonzero(np.isfinite(dist))
    dr = dist[reached]
    m = len(reached)
    sub = w if m == len(w) else w[np.ix_(reached, reached)]
    at_src = int(np.flatnonzero(reached == src)[0])
    # cand[a, b]: reached node a gives reached node b its cost (a link a-b with cost[a] + w == cost[b])
    cand = (dr[:, None] + sub) == dr[None, :]
    cand[:, at_src] = False
    count = cand.sum(axis=0)
    unique = bool(count.sum() == m - 1 and (count[np.arange(m) != at_src] == 1).all())
    pick = cand.argmax(axis=0)   # the candidate of a node that has one
    pred = np.where(count == 1, pick, -1)
    order = np.argsort(dr, kind="stable")
    several = np.flatnonzero(count > 1)
    ties = m > 1 and bool((dr[order][1:] == dr[order][:-1]).any())
    if not ties and not len(several):
        settled = order.tolist()
    else:
        settled = _settle(nodes, adj, reached, dr, cand, order, pred, several)
    nxt: dict[Node, Node] = {}
    cost: dict[Node, float] = {}
    names = [nodes[k] for k in reached.tolist()]
    costs = dr.tolist()
    preds = pred.tolist()
    for b in settled:
        node = names[b]
        cost[node] = costs[b]
        p = preds[b]
        if p < 0:
            continue
        hop = names[p]
        if isinstance(hop, str) and adj[node][hop].get("medium") == "optical":
            hop = OpticalHop(hop)
        nxt[node] = hop
    return nxt, cost, unique


def _settle(nodes: Sequence[Node], adj: Adj, reached: npt.NDArray[np.int64], dr: npt.NDArray[np.float64],
            cand: npt.NDArray[np.bool_], order: npt.NDArray[np.int64], pred: npt.NDArray[np.int64],
            several: npt.NDArray[np.int64]) -> list[int]:
    """The settling order where costs tie; fills ``pred`` of the nodes with several candidates (in place).

    By cost; within one cost by the place of the predecessor, then by the node's place among the
    predecessor's neighbours.  A node with several candidates takes the first settled: they cost less than
    the node, so they are placed before it is reached here.
    """
    m = len(order)
    place = [0] * m
    settled: list[int] = []
    lowest = {int(b): np.flatnonzero(cand[:, b]).tolist() for b in several}
    costs = dr.tolist()
    order_l = order.tolist()
    preds = pred.tolist()
    i = 0
    while i < m:
        j = i + 1
        while j < m and costs[order_l[j]] == costs[order_l[i]]:
            j += 1
        group = order_l[i:j]
        for b in group:
            if b in lowest:
                p = min(lowest[b], key=lambda a: (costs[a], place[a]))
                preds[b] = p
                pred[b] = p
        if len(group) > 1:
            shared: dict[int, list[int]] = {}
            for b in group:
                shared.setdefault(preds[b], []).append(b)
            index: dict[int, int] = {}
            for p, members in shared.items():
                if p >= 0 and len(members) > 1:   # one predecessor: the order of its neighbours decides
                    names = {nodes[reached[b]]: b for b in members}
                    for k, other in enumerate(adj[nodes[reached[p]]]):
                        if other in names:
                            index[names[other]] = k
            group.sort(key=lambda b: (place[preds[b]] if preds[b] >= 0 else -1, index.get(b, 0)))
        for b in group:
            place[b] = len(settled)
            settled.append(b)
        i = j
    return settled
