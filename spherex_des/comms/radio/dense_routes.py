"""Every node's route to one sink on a dense graph, from a weight matrix (the answer of Dijkstra's, exactly).

:func:`~spherex_des.comms.radio.routing.next_hops` relaxes every edge in Python: O(E) steps, about 0.3 s
on the radio graph of 1,000 robots on the start lattice (some 250,000 links).  The same answer follows from
the route costs alone, which a compiled Dijkstra gives (``scipy.sparse.csgraph.dijkstra``):

1. **Costs.**  With every edge cost positive and never lost in rounding (``d + w > d``), the route costs are
   the one solution of ``cost[u] = min over v of fl(cost[v] + w(v, u))``, ``cost[sink] = 0``: any Dijkstra
   that adds the same two floats finds the same costs, bit for bit.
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
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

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
        if w.size and not (w > 0.0).all():
            return None
        src = self._index[dst]
        # costs: any Dijkstra adding the same floats finds the same ones (the fixed point is unique)
        dist = dijkstra(csr_matrix(np.where(np.isinf(w), 0.0, w)), directed=True, indices=src)
        dist[src] = 0.0
        return _answer(self._nodes, adj, w, dist, src)


def _answer(nodes: Sequence[Node], adj: Adj, w: npt.NDArray[np.float64], dist: npt.NDArray[np.float64],
            src: int) -> DenseAnswer | None:
    """The reference's predecessors and settling order from the exact costs (see the module docstring)."""
    reached = np.flatnonzero(np.isfinite(dist))
    dr = dist[reached]
    sub = w[np.ix_(reached, reached)]
    # cand[a, b]: reached node a gives reached node b its cost (a link a-b with cost[a] + w == cost[b])
    via = dr[:, None] + sub
    cand = via == dr[None, :]
    cand[:, reached == src] = False
    if (cand & (dr[:, None] >= dr[None, :])).any():
        return None   # an edge cost lost in rounding: the settling order is not the costs' order
    unique = bool((cand.sum(axis=0)[reached != src] == 1).all())
    # the least-cost candidates of each node; a node with more than one needs the order within that cost
    masked = np.where(cand, dr[:, None], np.inf)
    low = masked.min(axis=0)
    first = cand & (masked == low[None, :])
    count = first.sum(axis=0)
    pick = first.argmax(axis=0)
    order = np.argsort(dr, kind="stable")
    m = len(reached)
    place = np.empty(m, dtype=np.int64)
    pred = np.full(m, -1, dtype=np.int64)
    ties = bool((dr[order][1:] == dr[order][:-1]).any()) if m > 1 else False
    if not ties and not (count > 1).any():
        place[order] = np.arange(m)
        pred[:] = pick
        pred[reached == src] = -1
        settled = order.tolist()
    else:
        settled = []
        dro = dr[order].tolist()
        order_l = order.tolist()
        i = 0
        while i < m:
            j = i + 1
            while j < m and dro[j] == dro[i]:
                j += 1
            group = order_l[i:j]
            for b in group:
                if reached[b] == src:
                    continue
                if count[b] > 1:
                    pred[b] = min(np.flatnonzero(first[:, b]).tolist(), key=place.__getitem__)
                else:
                    pred[b] = pick[b]
            if len(group) > 1:
                def key(b: int) -> tuple[int, int]:
                    p = int(pred[b])
                    if p < 0:
                        return (-1, 0)
                    return (int(place[p]), list(adj[nodes[reached[p]]]).index(nodes[reached[b]]))
                group.sort(key=key)
            for b in group:
                place[b] = len(settled)
                settled.append(b)
            i = j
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
