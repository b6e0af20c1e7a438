"""Mesh topology (networkx) and Dijkstra routes with a pluggable edge cost."""

from __future__ import annotations

from collections.abc import Hashable, Mapping
from typing import Any, Literal

import networkx as nx
import numpy as np

from spherex_des.comms.links import disk_adjacency

Node = Hashable


def build_topology(positions: Mapping[Node, tuple[float, float, float]], range_m: float,
                   fixed_links: tuple[tuple[Node, Node], ...] = ()) -> nx.Graph:
    """The mesh graph: one node per live radio, an edge per usable link.

    Each edge carries ``distance_m``.  ``fixed_links`` are added whatever their length (the
    skylight link between Base 0 and Base 1).
    """
    nodes = list(positions)
    graph = nx.Graph()
    graph.add_nodes_from(nodes)
    if nodes:
        xyz = np.array([positions[n] for n in nodes], dtype=float)
        adj = disk_adjacency(xyz, range_m)
        diff = xyz[:, None, :] - xyz[None, :, :]
        dist = np.sqrt((diff * diff).sum(axis=2))
        ii, jj = np.nonzero(np.triu(adj, 1))
        graph.add_edges_from((nodes[i], nodes[j], {"distance_m": float(dist[i, j])})
                             for i, j in zip(ii.tolist(), jj.tolist(), strict=True))
    for a, b in fixed_links:
        if a in graph and b in graph:
            pa, pb = np.asarray(positions[a]), np.asarray(positions[b])
            graph.add_edge(a, b, distance_m=float(np.linalg.norm(pa - pb)))
    return graph


def edge_cost(weight: Literal["distance", "hops"]) -> Any:
    """The Dijkstra weight function for a routing policy."""
    if weight == "hops":
        return lambda u, v, d: 1.0
    return lambda u, v, d: d["distance_m"]


def route(graph: nx.Graph, src: Node, dst: Node, weight: Literal["distance", "hops"]) -> list[Node] | None:
    """Cheapest path from ``src`` to ``dst`` (Dijkstra), or ``None`` when unreachable."""
    try:
        return list(nx.dijkstra_path(graph, src, dst, weight=edge_cost(weight)))
    except (nx.NetworkXNoPath, nx.NodeNotFound):
        return None
