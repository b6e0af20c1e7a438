"""The radio graph of the mesh, kept up to date one moved radio at a time.

:func:`~spherex_des.comms.radio.routing.build_topology` evaluates every pair of radios and builds a new
networkx graph, O(n^2) link evaluations and O(E) Python objects per call.  A robot's hop changes
only its own links, so :class:`RadioGraph` keeps every radio link's attribute dict and, when
positions change, re-evaluates the rows of the radios that moved (:func:`~spherex_des.comms.radio.links.link_rows`),
then hands out a fresh graph that shares the unchanged attribute dicts.

The graph it hands out equals ``build_topology``'s for the same positions: the same edges with
the same attribute values, and the same neighbour order (radio neighbours in the order of the
positions mapping, then the fixed links) -- Dijkstra breaks ties by neighbour order, so the
routes, and therefore the event log, are the same too.  Attribute dicts are shared between the
graphs handed out and must never be changed in place: :func:`~spherex_des.comms.radio.routing.replace_edge_data`
gives an edge a new dict instead.

Each graph handed out carries no more than its links; what changed between two of them is kept beside
(:meth:`RadioGraph.touched_since`): the radios whose links may differ (those that moved, joined or left),
a set that covers every changed edge.  A consumer that held the older graph (the routes,
:class:`~spherex_des.comms.radio.incremental_routes.IncrementalRoutes`) patches those radios' edges instead of
comparing every node's neighbour dict.
"""

from __future__ import annotations

from collections.abc import Hashable, Mapping
from typing import Any

import networkx as nx
import numpy as np

from spherex_des.cave.grid import CaveMap
from spherex_des.comms.radio.links import LinkTable, link_rows, link_table
from spherex_des.scenario.comms import Comms

Node = Hashable
XYZ = tuple[float, float, float]
Point = tuple[float, ...]

__all__ = ["CHANGE_LOG", "RadioGraph"]

#: How many updates back :meth:`RadioGraph.touched_since` can answer (older versions: ``None``).
CHANGE_LOG = 64


class RadioGraph:
    """Radio links of the live radios, updated incrementally as they move.

    Parameters
    ----------
    config : Comms
        The scenario's ``comms`` section.
    cave : CaveMap, optional
        Ground truth for the rock models.
    fixed_links : tuple of (Node, Node)
        Links that exist whatever the link model says (the skylight link), with the free-space
        budget of their length.
    """

    def __init__(self, config: Comms, cave: CaveMap | None = None,
                 fixed_links: tuple[tuple[Node, Node], ...] = ()) -> None:
        self.config = config
        self.cave = cave
        self.fixed_links = fixed_links
        self._nodes: list[Node] = []
        self._xyz: dict[Node, Point] = {}
        self._adj: dict[Node, dict[Node, dict[str, Any]]] = {}
        self._fixed: dict[tuple[Node, Node], tuple[Point, Point, dict[str, Any]]] = {}
        self._fixed_cfg = config.model_copy(update={"link_model": "free_space", "rock_model": "none"})
        #: radios whose rows were evaluated by the last :meth:`update` (all of them after a rebuild)
        self.evaluated_rows = 0
        #: counts the updates that changed a link (or may have): the version of the links now
        self.version = 0
        #: per version after the first kept one, the radios it touched (``None``: rebuilt)
        self._log: list[frozenset[Node] | None] = []

    # -- what changed -------------------------------------------------------------------------------
    def touched_since(self, version: int) -> frozenset[Node] | None:
        """Radios whose links may differ between the links of ``version`` and those of now.

        Every edge (and every fixed link) that was added, removed or given new values since ``version``
        has an end among them (those that moved, joined or left); ``None`` when that is not known (a
        rebuild in between, or ``version`` older than :data:`CHANGE_LOG` updates).
        """
        back = self.version - version
        if back < 0 or back > len(self._log):
            return None
        touched: set[Node] = set()
        for step in self._log[len(self._log) - back:]:
            if step is None:
                return None
            touched |= step
        return frozenset(touched)

    def _bump(self, touched: frozenset[Node] | None) -> None:
        self.version += 1
        self._log.append(touched)
        if len(self._log) > CHANGE_LOG:
            del self._log[0]

    # -- keeping the links up to date ---------------------------------------------------------------
    def update(self, positions: Mapping[Node, XYZ]) -> None:
        """Bring the links to ``positions`` (only the rows of radios added or moved are evaluated)."""
        nodes = list(positions)
        kept = [n for n in self._nodes if n in positions]
        if not self._nodes or nodes[: len(kept)] != kept:
            self._rebuild(positions)
            return
        gone_nodes = [n for n in self._nodes if n not in positions]
        for gone in gone_nodes:
            for other in self._adj.pop(gone):
                self._adj[other].pop(gone, None)
            del self._xyz[gone]
        changed = [i for i, n in enumerate(nodes) if self._xyz.get(n) != tuple(positions[n])]
        self._nodes = nodes
        self.evaluated_rows = len(changed)
        if not changed:
            if gone_nodes:
                self._bump(frozenset(gone_nodes))
            return
        if 2 * len(changed) > len(nodes):
            self._rebuild(positions)
            return
        self._bump(frozenset([*gone_nodes, *(nodes[i] for i in changed)]))
        for i in changed:
            self._xyz[nodes[i]] = tuple(positions[nodes[i]])
            self._adj.setdefault(nodes[i], {})
        xyz = np.asarray([positions[n] for n in nodes], dtype=float).reshape(-1, 3)
        table = link_rows(xyz, changed, self.config, self.cave)
        index = {n: i for i, n in enumerate(nodes)}
        done: set[Node] = set()
        reorder: set[Node] = set()
        for r, i in enumerate(changed):
            node = nodes[i]
            cols = np.flatnonzero(table.adjacency[r]).tolist()
            rows = _rows_of(table, r)
            fresh: dict[Node, dict[str, Any]] = {}
            for j in cols:
                other = nodes[j]
                if other in done:  # this pair's dict was made from the other end's row
                    fresh[other] = self._adj[other][node]
                    continue
                attrs = self._attrs(rows, j)
                fresh[other] = attrs
                theirs = self._adj[other]
                if node not in theirs and theirs and index[next(reversed(theirs))] > i:
                    reorder.add(other)  # appending would put it out of node order
                theirs[node] = attrs
            for other in self._adj[node]:
                if other not in fresh:
                    self._adj[other].pop(node, None)
            self._adj[node] = fresh
            done.add(node)
        for other in reorder - done:
            nbrs = self._adj[other]
            self._adj[other] = {m: nbrs[m] for m in sorted(nbrs, key=index.__getitem__)}

    def _rebuild(self, positions: Mapping[Node, XYZ]) -> None:
        self._bump(None)
        nodes = list(positions)
        self._nodes = nodes
        self._xyz = {n: tuple(xyz) for n, xyz in positions.items()}
        self._adj = {n: {} for n in nodes}
        self.evaluated_rows = len(nodes)
        if not nodes:
            return
        table = link_table(np.asarray([positions[n] for n in nodes], dtype=float), self.config, self.cave)
        for i, node in enumerate(nodes):
            rows = _rows_of(table, i)
            mine = self._adj[node]
            for j in np.flatnonzero(table.adjacency[i]).tolist():
                if j > i:
                    attrs = self._attrs(rows, j)
                    mine[nodes[j]] = attrs
                    self._adj[nodes[j]][node] = attrs

    def _attrs(self, rows: tuple[list[float], ...], j: int) -> dict[str, Any]:
        dist, loss, rx, snr, rate, per = rows
        return {"distance_m": dist[j], "path_loss_db": loss[j], "rx_power_dbm": rx[j], "snr_db": snr[j],
                "rate_bps": rate[j], "per": per[j], "packet_bits": float(self.config.packet_bits),
                "medium": "rf"}

    # -- the graph ----------------------------------------------------------------------------------
    def graph(self) -> nx.Graph:
        """A new graph of the current links (radio edges, then the fixed links); safe to change."""
        graph = nx.Graph()
        # what add_nodes_from and add_edges_from would store, filled in directly (the per-edge calls cost
        # more than the whole Dijkstra run on a dense brigade)
        graph._node.update({node: {} for node in self._nodes})
        graph._adj.update({node: dict(self._adj[node]) for node in self._nodes})
        for a, b in self.fixed_links:
            if a in self._xyz and b in self._xyz and not graph.has_edge(a, b):
                graph.add_edge(a, b, **self._fixed_attrs(a, b))
        return graph

    def _fixed_attrs(self, a: Node, b: Node) -> dict[str, Any]:
        xa, xb = self._xyz[a], self._xyz[b]
        cached = self._fixed.get((a, b))
        if cached is not None and cached[0] == xa and cached[1] == xb:
            return cached[2]
        pair = link_table(np.asarray([xa, xb], dtype=float), self._fixed_cfg, None)
        attrs: dict[str, Any] = {
            "distance_m": float(pair.distance_m[0, 1]), "path_loss_db": float(pair.path_loss_db[0, 1]),
            "rx_power_dbm": float(pair.rx_power_dbm[0, 1]), "snr_db": float(pair.snr_db[0, 1]),
            "rate_bps": float(pair.rate_bps[0, 1]), "per": float(pair.per[0, 1]),
            "packet_bits": float(self.config.packet_bits), "medium": "rf"}
        self._fixed[(a, b)] = (xa, xb, attrs)
        return attrs


def _rows_of(table: LinkTable, r: int) -> tuple[list[float], ...]:
    """Row ``r`` of the table's value matrices as Python floats (distance, loss, rx, SNR, rate, PER)."""
    return (table.distance_m[r].tolist(), table.path_loss_db[r].tolist(), table.rx_power_dbm[r].tolist(),
            table.snr_db[r].tolist(), table.rate_bps[r].tolist(), table.per[r].tolist())
