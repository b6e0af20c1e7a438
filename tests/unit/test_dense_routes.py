"""The routes from the matrix of edge costs against the Dijkstra they replace.

:class:`DenseRoutes` must return exactly what :func:`~spherex_des.comms.radio.routing.next_hops` returns:
the same next hops (ties included: lattices and the ``hops`` weight make many), the same route costs bit for
bit, both dicts in the same order; after each move, its matrix patched from the touched radio only; and its
``unique`` flag must be what :class:`IncrementalRoutes`'s walk over every link says.
"""

from __future__ import annotations

import networkx as nx
import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from spherex_des.comms.radio.dense_routes import DenseRoutes
from spherex_des.comms.radio.incremental_routes import IncrementalRoutes
from spherex_des.comms.radio.routing import OpticalHop, Weight, add_optical_edges, edge_cost, next_hops
from spherex_des.scenario.comms import Comms
from tests.unit.test_incremental_routes import reconnect, same_answer


def points(rng: np.random.Generator, n: int, lattice: bool) -> np.ndarray:
    """``n`` points on the unit square: uniform, or on a square lattice (exact ties of cost)."""
    if not lattice:
        return rng.uniform(0, 1, (n, 2))
    k = int(np.ceil(np.sqrt(n)))
    return np.array([(i % k, i // k) for i in range(n)], dtype=float) / k


def graph_of(xy: np.ndarray, radius: float) -> nx.Graph:
    graph = nx.Graph()
    graph.add_nodes_from(range(len(xy)))
    for i in range(len(xy)):
        reconnect(graph, xy, i, radius)
    return graph


def unique_by_walk(graph: nx.Graph, dst: int, weight: Weight, answer: tuple[dict, dict]) -> bool:
    """:meth:`IncrementalRoutes._unique` over every reached node, on the reference's tree."""
    routes = IncrementalRoutes(min_nodes=0)
    routes._dist = dict(answer[1])
    routes._dist[dst] = 0.0
    routes._pred = {node: str(hop) if isinstance(hop, OpticalHop) else hop for node, hop in answer[0].items()}
    return routes._unique(graph._adj, set(routes._dist), weight)


@settings(max_examples=80, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), n=st.sampled_from([1, 2, 5, 16, 40, 90]), lattice=st.booleans(),
       radius=st.floats(0.1, 1.5), weight=st.sampled_from(["signal", "distance", "ett", "hops"]),
       steps=st.integers(0, 12))
def test_same_routes_as_dijkstra_through_moves(seed: int, n: int, lattice: bool, radius: float, weight: Weight,
                                               steps: int) -> None:
    rng = np.random.default_rng(seed)
    xy = points(rng, n, lattice)
    graph = graph_of(xy, radius)
    dst = int(rng.integers(0, n))
    dense = DenseRoutes()
    for step in range(steps + 1):
        touched = None
        if step:
            graph = graph.copy()
            i = int(rng.integers(0, n))
            # onto another lattice point (ties stay), or anywhere
            xy[i] = xy[int(rng.integers(0, n))] + (0.0 if lattice else rng.normal(0, 0.1, 2))
            reconnect(graph, xy, i, radius)
            touched = {i}
        got = dense.next_hops(graph, dst, weight, touched)
        want = next_hops(graph, dst, weight)
        if got is None:  # refused only for a link of no cost (two radios on one spot, costed by distance)
            assert min(edge_cost(weight)(u, v, e) for u, v, e in graph.edges(data=True)) <= 0.0
            continue
        same_answer(got[:2], want)
        if weight != "hops":
            assert got[2] == unique_by_walk(graph, dst, weight, want)
    assert dense.rebuilds == 1 and dense.patches == steps


def test_optical_hops_come_back_as_optical() -> None:
    """A route over the mirror trail's optical edge names its hop an :class:`OpticalHop`, as the reference."""
    rng = np.random.default_rng(3)
    xy = points(rng, 30, lattice=True)
    graph = nx.relabel_nodes(graph_of(xy, 0.3), {i: f"n{i}" for i in range(30)})

    class Link:
        a, b, rate_bps, path_m, loss_db, per = "n0", "n29", 1e6, 1.3, 3.0, 0.0

    add_optical_edges(graph, [Link()], Comms())
    got = DenseRoutes().next_hops(graph, "n0", "signal")
    want = next_hops(graph, "n0", "signal")
    assert got is not None
    same_answer(got[:2], want)
    assert isinstance(got[0]["n29"], OpticalHop)


def test_a_cost_lost_in_rounding_is_refused() -> None:
    """An edge cost too small to change a route cost: the matrix form does not hold, the caller runs Dijkstra."""
    graph = nx.Graph()
    graph.add_edge(0, 1, distance_m=1e20)
    graph.add_edge(1, 2, distance_m=1e-6)
    assert DenseRoutes().next_hops(graph, 0, "distance") is None


def test_an_unreached_sink_or_node() -> None:
    graph = nx.Graph()
    graph.add_edge(0, 1, distance_m=2.0)
    graph.add_node(2)
    got = DenseRoutes().next_hops(graph, 0, "distance")
    assert got == ({1: 0}, {0: 0.0, 1: 2.0}, True)
    assert DenseRoutes().next_hops(graph, 9, "distance") == ({}, {}, True)
