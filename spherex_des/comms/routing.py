"""Mesh topology (networkx) and Dijkstra routes with a pluggable edge cost.

The edge cost options follow the paper (a cost matrix from signal strength) with the usual
alternatives:

* ``signal``: the link's path loss in dB -- the sum along a route is the route's total loss, so
  Dijkstra prefers few strong links to many weak ones;
* ``ett``: expected transmission time of one packet, ``L / (R (1 - PER))``, s;
* ``hops``: one per link;
* ``distance``: link length, m.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable, Hashable, Mapping
from typing import Any, Literal

import networkx as nx
import numpy as np

from spherex_des.cave.grid import CaveMap
from spherex_des.comms.links import link_table
from spherex_des.scenario.comms import Comms

Node = Hashable
Weight = Literal["signal", "ett", "hops", "distance"]


def build_topology(positions: Mapping[Node, tuple[float, float, float]], config: Comms,
                   cave: CaveMap | None = None, fixed_links: tuple[tuple[Node, Node], ...] = ()) -> nx.Graph:
    """The mesh graph: one node per live radio, an edge per usable link.

    Each edge carries ``distance_m``, ``path_loss_db``, ``rx_power_dbm``, ``snr_db``, ``rate_bps``
    (full band, bit/s), ``per`` (packet error rate) and ``packet_bits``.  ``fixed_links`` (the
    skylight link between Base 0 and Base 1) are added whatever the link model says; they keep
    the link budget of their length in free space.
    """
    nodes = list(positions)
    graph = nx.Graph()
    graph.add_nodes_from(nodes)
    if not nodes:
        return graph
    xyz = np.array([positions[n] for n in nodes], dtype=float)
    table = link_table(xyz, config, cave)
    index = {n: i for i, n in enumerate(nodes)}

    def attrs(i: int, j: int) -> dict[str, float]:
        return {"distance_m": float(table.distance_m[i, j]), "path_loss_db": float(table.path_loss_db[i, j]),
                "rx_power_dbm": float(table.rx_power_dbm[i, j]), "snr_db": float(table.snr_db[i, j]),
                "rate_bps": float(table.rate_bps[i, j]), "per": float(table.per[i, j]),
                "packet_bits": float(config.packet_bits)}

    ii, jj = np.nonzero(np.triu(table.adjacency, 1))
    graph.add_edges_from((nodes[i], nodes[j], attrs(i, j)) for i, j in zip(ii.tolist(), jj.tolist(), strict=True))
    for a, b in fixed_links:
        if a in index and b in index and not graph.has_edge(a, b):
            fixed_cfg = config.model_copy(update={"link_model": "free_space", "rock_model": "none"})
            pair = link_table(xyz[[index[a], index[b]]], fixed_cfg, None)
            graph.add_edge(a, b, distance_m=float(pair.distance_m[0, 1]),
                           path_loss_db=float(pair.path_loss_db[0, 1]), rx_power_dbm=float(pair.rx_power_dbm[0, 1]),
                           snr_db=float(pair.snr_db[0, 1]), rate_bps=float(pair.rate_bps[0, 1]),
                           per=float(pair.per[0, 1]), packet_bits=float(config.packet_bits))
    return graph


def edge_cost(weight: Weight) -> Callable[[Node, Node, dict[str, Any]], float]:
    """The Dijkstra weight function of a routing policy."""
    if weight == "hops":
        return lambda u, v, d: 1.0
    if weight == "distance":
        return lambda u, v, d: float(d["distance_m"])
    if weight == "ett":
        return lambda u, v, d: float(d["packet_bits"]) / (float(d["rate_bps"]) * max(1e-12, 1.0 - float(d["per"])))
    return lambda u, v, d: max(1e-6, float(d["path_loss_db"]))


def route(graph: nx.Graph, src: Node, dst: Node, weight: Weight) -> list[Node] | None:
    """Cheapest path from ``src`` to ``dst`` (Dijkstra), or ``None`` when unreachable."""
    try:
        return list(nx.dijkstra_path(graph, src, dst, weight=edge_cost(weight)))
    except (nx.NetworkXNoPath, nx.NodeNotFound):
        return None


def route_cost(graph: nx.Graph, path: list[Node], weight: Weight) -> float:
    """Sum of the edge costs along ``path``."""
    cost = edge_cost(weight)
    return sum(cost(u, v, graph.edges[u, v]) for u, v in itertools.pairwise(path))


def next_hops(graph: nx.Graph, dst: Node, weight: Weight) -> tuple[dict[Node, Node], dict[Node, float]]:
    """Every node's next hop towards ``dst`` and its route cost (one Dijkstra run from ``dst``).

    Routes are the reversed shortest paths from ``dst`` (the graph is undirected and costs are
    symmetric), so they are consistent: the next hop's own route is the rest of the route.
    Nodes with no path to ``dst`` are absent.
    """
    if dst not in graph:
        return {}, {}
    dist, paths = nx.single_source_dijkstra(graph, dst, weight=edge_cost(weight))
    nxt = {node: path[-2] for node, path in paths.items() if len(path) >= 2}
    return nxt, {node: float(c) for node, c in dist.items()}
