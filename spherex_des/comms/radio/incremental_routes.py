"""Routes to the sink kept up to date across topology changes (a dynamic shortest-path update).

:func:`~spherex_des.comms.radio.routing.next_hops` runs Dijkstra over the whole graph, O(E) edge
relaxations in Python; on the dense graph of a large team that is most of a move's cost, although a hop
changes only the mover's links.  :class:`IncrementalRoutes` keeps the last shortest-path tree and, for
the next graph, repairs only what the change can reach (Ramalingam and Reps' dynamic update):

1. the nodes whose links changed are those the caller names (``touched``: the radios that moved, joined or
   left since the last graph, :meth:`~spherex_des.comms.radio.radio_graph.RadioGraph.touched_since`), or
   else are found by comparing each node's neighbour dict with the last graph's (the reference,
   :meth:`IncrementalRoutes._cover`: a C-level comparison, an edge whose attribute dict is the same object or
   equal in value is unchanged, then a small set of nodes that covers every changed edge is picked);
2. the nodes whose tree path runs through that cover lose their routes, and take as first estimate
   their best link to a node that kept its route;
3. a Dijkstra over the heap of those estimates settles them again, and also lowers any other node that
   a settled node now reaches more cheaply (and so on downstream of it).

The answer is exactly :func:`~spherex_des.comms.radio.routing.next_hops`'s whenever no node has two ways
of one cost: each node's route cost is reached through one neighbour only (its predecessor, which costs
strictly less), strictly more through any other.  Then the route costs are the unique fixed point of
``cost[u] = min over v of cost[v] + w(v, u)`` in floating point and each node's predecessor is that
minimum's neighbour, whatever the neighbour order or the heap's counter; Dijkstra settles the nodes by
cost, and equal costs (two robots at the same spot of a mirror trail) in the order of their
predecessors, then of the predecessor's neighbours (:meth:`IncrementalRoutes._order`).  That condition is
checked after every update, on every node whose cost or links changed and on every neighbour of theirs
(the other nodes' relaxations are those of the last, checked, tree); where it fails (two ways of one
cost, as the ``hops`` weight nearly always has), the reference runs instead, and so does it on the
first call, for another sink or weight, on graphs of fewer than :data:`MIN_NODES` nodes, or when the
change covers more than half the nodes.

On graphs of :data:`MIN_NODES` nodes or more that full run is
:class:`~spherex_des.comms.radio.dense_routes.DenseRoutes` (the same answer from a matrix of edge costs,
patched from the touched radios when the last answer was its own), which also tells whether the tree may be
updated next time without the walk over every link of :meth:`IncrementalRoutes._unique`: on the start
lattice of a large team, where ties are everywhere, every move is such a full run.
"""

from __future__ import annotations

import heapq
from collections.abc import Hashable, Mapping
from collections.abc import Set as AbstractSet
from typing import Any

import networkx as nx

from spherex_des.comms.radio.dense_routes import DenseRoutes
from spherex_des.comms.radio.routing import OpticalHop, Weight, edge_cost, next_hops

Node = Hashable
Adj = Mapping[Node, Mapping[Node, dict[str, Any]]]

__all__ = ["MIN_NODES", "IncrementalRoutes"]

#: graphs of fewer nodes go to the reference (at 50 robots the update costs about what Dijkstra does)
MIN_NODES = 100


class IncrementalRoutes:
    """Every node's next hop to one sink and its route cost, updated from one graph to the next.

    :meth:`next_hops` answers exactly as :func:`~spherex_des.comms.radio.routing.next_hops` (the same
    dicts, in the same order); a graph may be any graph, the last one's edges having changed in any way.

    Parameters
    ----------
    min_nodes : int
        Graphs of fewer nodes go straight to the reference (:data:`MIN_NODES` by default).

    Attributes
    ----------
    full_runs, incremental_runs : int
        How many answers came from the reference Dijkstra, and how many from an update.
    """

    def __init__(self, min_nodes: int = MIN_NODES) -> None:
        self.min_nodes = min_nodes
        self._key: tuple[Node, Weight] | None = None
        self._adj: dict[Node, Mapping[Node, dict[str, Any]]] = {}
        self._edges = 0
        self._dist: dict[Node, float] = {}
        self._pred: dict[Node, Node] = {}
        self._children: dict[Node, set[Node]] = {}
        self._valid = False
        self.full_runs = 0
        self.incremental_runs = 0
        #: the full runs on graphs of at least ``min_nodes`` nodes, from the matrix of edge costs
        self.dense = DenseRoutes()
        #: whether the last answer came from :attr:`dense` (its matrix is that graph's)
        self._dense_last = False

    # -- the answer ---------------------------------------------------------------------------------
    def next_hops(self, graph: nx.Graph, dst: Node, weight: Weight,
                  touched: AbstractSet[Node] | None = None) -> tuple[dict[Node, Node], dict[Node, float]]:
        """Next hops and route costs towards ``dst``, as :func:`~spherex_des.comms.radio.routing.next_hops`.

        ``touched``, when given, covers every edge that differs between ``graph`` and the graph this router
        answered for last (each such edge has an end in it; nodes that joined or left are in it): the
        update starts from those nodes instead of comparing every neighbour dict (:meth:`_cover`).  A set
        that is too small gives wrong routes; ``None`` compares.
        """
        if dst not in graph:
            self._valid = False
            return {}, {}
        adj: Adj = graph._adj
        if len(adj) < self.min_nodes:  # Dijkstra costs less than the bookkeeping
            self._valid = False
            return next_hops(graph, dst, weight)
        edges = graph.number_of_edges()
        same = self._key == (dst, weight) and self._edges_now() == self._edges
        if self._valid and same and weight != "hops" and self._update(adj, dst, weight, touched):
            self.incremental_runs += 1
            self._dense_last = False
            self._keep(adj, edges)
            return self._answer(adj)
        self.full_runs += 1
        # the matrix of the last graph is patched when that graph is the last answered and is as it was then
        patch = touched if self._dense_last and same else None
        dense = self.dense.next_hops(graph, dst, weight, patch)
        self._dense_last = dense is not None
        unique: bool | None = None
        if dense is None:
            nxt, cost = next_hops(graph, dst, weight)
        else:
            nxt, cost, unique = dense
        self._key = (dst, weight)
        self._adopt(adj, dst, nxt, cost, weight, unique)
        self._keep(adj, edges)
        return nxt, cost

    def _keep(self, adj: Adj, edges: int) -> None:
        """Hold the neighbour dicts of the graph just routed, and its edge count.

        The dicts are held, not copied: a graph is not changed after it was routed, except by removing edges
        (:func:`~spherex_des.comms.transport.topology.silence`), which the edge count shows
        (:meth:`_edges_now`: the reference runs next time).
        """
        self._adj = dict(adj)
        self._edges = edges

    def _edges_now(self) -> int:
        """The edge count of the graph last routed, as it is now."""
        adj = self._adj
        loops = sum(1 for u, nbrs in adj.items() if u in nbrs)
        return (sum(map(len, adj.values())) + loops) // 2

    def _answer(self, adj: Adj) -> tuple[dict[Node, Node], dict[Node, float]]:
        """The kept tree as :func:`~spherex_des.comms.radio.routing.next_hops` returns it."""
        dist, pred = self._dist, self._pred
        order = self._order(adj)
        nxt: dict[Node, Node] = {}
        for node in order:
            hop = pred.get(node)
            if hop is None:
                continue
            if isinstance(hop, str) and adj[node][hop].get("medium") == "optical":
                hop = OpticalHop(hop)
            nxt[node] = hop
        return nxt, {node: float(dist[node]) for node in order}

    # -- the state after a full run -----------------------------------------------------------------
    def _adopt(self, adj: Adj, dst: Node, nxt: Mapping[Node, Node], cost: Mapping[Node, float],
               weight: Weight, unique: bool | None = None) -> None:
        """Keep a reference answer as the tree to update next time, if no node has two ways of one cost.

        ``unique``, when known (:class:`~spherex_des.comms.radio.dense_routes.DenseRoutes` tells it from its
        matrix), is what :meth:`_unique` over every reached node would say.
        """
        if unique is False or weight == "hops":   # the tree cannot be updated next time: nothing to keep
            self._valid = False
            return
        self._dist = {node: c for node, c in cost.items()}
        self._dist[dst] = 0.0
        self._pred = {node: str(hop) if isinstance(hop, OpticalHop) else hop for node, hop in nxt.items()}
        self._children = {node: set() for node in self._dist}
        for node, hop in self._pred.items():
            self._children[hop].add(node)
        if unique is None:
            unique = self._unique(adj, set(self._dist), weight)
        self._valid = unique and self._order(adj) == list(cost)

    # -- the update ---------------------------------------------------------------------------------
    def _update(self, adj: Adj, dst: Node, weight: Weight, touched: AbstractSet[Node] | None = None) -> bool:
        """Repair the tree for ``adj``; ``False`` (state invalid) when the reference must run instead."""
        self._valid = False
        cover = self._cover(adj) if touched is None else self._cover_of(adj, touched)
        if cover is None or dst in cover:
            return False
        if not cover:
            self._valid = True
            return True
        step = _step(weight)
        dist, pred, children = self._dist, self._pred, self._children
        # the nodes whose route ran through a changed link lose it
        lost: set[Node] = set()
        stack = [node for node in cover if node in dist]
        while stack:
            node = stack.pop()
            if node in lost:
                continue
            lost.add(node)
            stack.extend(children.get(node, ()))
        for node in lost:
            del dist[node]
            hop = pred.pop(node, None)
            if hop is not None and hop in children:
                children[hop].discard(node)
            children.pop(node, None)
        for node in cover:
            if node not in adj:  # a node that left
                continue
            children.setdefault(node, set())
        # first estimates: the best link to a node that kept its route (for the lost and the unreached cover)
        best: dict[Node, float] = {}
        via: dict[Node, Node] = {}
        lost.update(node for node in cover if node in adj and node not in dist)
        for node in lost:
            if node not in adj:
                continue
            for other, e in adj[node].items():
                d = dist.get(other)
                if d is None:
                    continue
                c = step(d, e)
                old = best.get(node)
                if old is None or c < old:
                    best[node], via[node] = c, other
        # the cover's links to the nodes that kept their routes may now be cheaper the other way
        for node in cover:
            d = dist.get(node)
            if d is None or node not in adj:
                continue
            for other, e in adj[node].items():
                if other in lost:
                    continue
                c = step(d, e)
                od = dist.get(other)
                if (od is None or c < od) and (other not in best or c < best[other]):
                    best[other], via[other] = c, node
        fringe: list[tuple[float, int, Node]] = [(c, i, node) for i, (node, c) in enumerate(best.items())]
        heapq.heapify(fringe)
        done: set[Node] = set()
        changed: set[Node] = set(lost)
        tie = len(fringe)
        while fringe:
            d, _, v = heapq.heappop(fringe)
            if v in done or best.get(v) != d:
                continue
            done.add(v)
            old = dist.get(v)
            if old is not None:  # a node that kept its route finds a cheaper one
                hop = pred.get(v)
                if hop is not None:
                    children[hop].discard(v)
            dist[v] = d
            hop = via[v]
            pred[v] = hop
            children.setdefault(hop, set()).add(v)
            children.setdefault(v, set())
            changed.add(v)
            for u, e in adj[v].items():
                if u in done:
                    continue
                c = step(d, e)
                if u in lost or u in best:
                    if u not in best or c < best[u]:
                        best[u], via[u] = c, v
                        tie += 1
                        heapq.heappush(fringe, (c, tie, u))
                else:
                    od = dist.get(u)
                    if od is None or c < od:
                        best[u], via[u] = c, v
                        tie += 1
                        heapq.heappush(fringe, (c, tie, u))
        changed |= {node for node in cover if node in adj}
        if not self._unique(adj, changed, weight):
            return False
        self._valid = True
        return True

    def _order(self, adj: Adj) -> list[Node]:
        """The reached nodes in the order Dijkstra settles them.

        By cost; among equal costs, by heap counter: a node's last entry is pushed while its predecessor's
        links are scanned (and its predecessor costs strictly less, see :meth:`_unique`), so by the
        predecessor's place in this order, then by the node's place among the predecessor's neighbours.
        """
        dist, pred = self._dist, self._pred
        order = sorted(dist, key=dist.__getitem__)
        place: dict[Node, int] = {}
        out: list[Node] = []
        i, n = 0, len(order)
        while i < n:
            j = i + 1
            d = dist[order[i]]
            while j < n and dist[order[j]] == d:
                j += 1
            group = order[i:j]
            if len(group) > 1:
                at = {node: (place[pred[node]], list(adj[pred[node]]).index(node)) for node in group}
                group.sort(key=at.__getitem__)
            for node in group:
                place[node] = len(out)
                out.append(node)
            i = j
        return out

    def _cover_of(self, adj: Adj, touched: AbstractSet[Node]) -> set[Node] | None:
        """:meth:`_cover` from the nodes the caller says were touched (those in either graph)."""
        old = self._adj
        cover = {u for u in touched if u in adj or u in old}
        return None if 2 * len(cover) > len(adj) else cover

    def _cover(self, adj: Adj) -> set[Node] | None:
        """Nodes that touch every edge changed since the last graph (``None``: too many to repair)."""
        old = self._adj
        differ = [u for u, nbrs in adj.items() if old.get(u) != nbrs]
        cover: set[Node] = {u for u in old if u not in adj}
        cover.update(u for u in differ if u not in old)
        for u in differ:
            if u in cover:
                continue
            mine, before = adj[u], dict(old[u])
            for node in cover:  # the old dict with the cover's links as they are now
                if node in mine:
                    before[node] = mine[node]
                else:
                    before.pop(node, None)
            if mine == before:
                continue
            keys = [v for v in mine.keys() | before.keys() if mine.get(v) != before.get(v)]
            cover.update(keys if len(keys) == 1 else (u,))
            if 2 * len(cover) > len(adj):
                return None
        return cover

    def _unique(self, adj: Adj, nodes: set[Node], weight: Weight) -> bool:
        """Whether every reached node among ``nodes`` and their neighbours has one cheapest neighbour.

        For each of ``nodes``: its predecessor gives exactly its cost, which is more than the predecessor's, and
        every other neighbour gives more; for a neighbour of one of them, the same for the link between them.
        The unreached (no route) must stay out of reach of every reached node.
        """
        step = _step(weight)
        dist, pred = self._dist, self._pred
        for v in nodes:
            d = dist.get(v)
            if v not in adj:
                continue
            hop = pred.get(v)
            for u, e in adj[v].items():
                du = dist.get(u)
                if d is not None:
                    c = step(d, e)
                    if du is None or ((c != du or du <= d) if pred.get(u) == v else c <= du):
                        return False
                if du is not None and u not in nodes:
                    c = step(du, e)
                    if d is None or ((c != d or d <= du) if hop == u else c <= d):
                        return False
        return True


def _step(weight: Weight) -> Any:
    """``cost + w(edge)``, computed exactly as :func:`~spherex_des.comms.radio.routing.next_hops` does."""
    if weight == "signal":
        def signal(d: float, e: dict[str, Any]) -> float:
            w = e["path_loss_db"]
            return d + (w if w > 1e-6 else 1e-6)
        return signal
    cost = edge_cost(weight)

    def other(d: float, e: dict[str, Any]) -> float:
        return d + cost(None, None, e)
    return other
