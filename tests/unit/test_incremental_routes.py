"""The dynamic shortest-path update against the full Dijkstra it replaces.

After every change of a random sequence (a radio moves, joins or leaves, a link is cut or re-weighted,
ties made on purpose), :class:`IncrementalRoutes` must return exactly what
:func:`~spherex_des.comms.radio.routing.next_hops` returns on the same graph: the same next hops
(ties included), the same route costs bit for bit, both dicts in the same order.
"""

from __future__ import annotations

from collections.abc import Hashable

import networkx as nx
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from spherex_des.comms.radio.incremental_routes import IncrementalRoutes
from spherex_des.comms.radio.radio_graph import RadioGraph
from spherex_des.comms.radio.routing import OpticalHop, Weight, add_optical_edges, next_hops
from spherex_des.scenario.comms import Comms


def same_answer(got: tuple[dict[Hashable, Hashable], dict[Hashable, float]],
                want: tuple[dict[Hashable, Hashable], dict[Hashable, float]]) -> None:
    """The same dicts in the same order, next hops of the same type (optical or not)."""
    assert list(got[0].items()) == list(want[0].items())
    assert [type(h) for h in got[0].values()] == [type(h) for h in want[0].values()]
    assert list(got[1].items()) == list(want[1].items())


def random_geometric(rng: np.random.Generator, n: int, radius: float) -> tuple[nx.Graph, np.ndarray]:
    """A random geometric graph on the unit square (node 0 the sink), edges costed by distance."""
    xy = rng.uniform(0, 1, (n, 2))
    graph = nx.Graph()
    graph.add_nodes_from(range(n))
    for i in range(n):
        reconnect(graph, xy, i, radius)
    return graph, xy


def attrs(d: float) -> dict[str, float | str]:
    loss = 40.0 + 20.0 * np.log10(max(d, 1e-3))
    return {"distance_m": float(d), "path_loss_db": float(loss), "rate_bps": 1e6, "per": 0.01,
            "packet_bits": 1024.0, "medium": "rf"}


def reconnect(graph: nx.Graph, xy: np.ndarray, i: int, radius: float) -> None:
    """Drop node ``i``'s links and add those its position gives (its neighbours in node order)."""
    graph.remove_edges_from(list(graph.edges(i)))
    for j in graph.nodes:
        if j != i:
            d = float(np.hypot(*(xy[i] - xy[j])))
            if d <= radius:
                graph.add_edge(i, j, **attrs(d))


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), n=st.sampled_from([2, 5, 12, 30, 60]),
       radius=st.floats(0.15, 1.5), weight=st.sampled_from(["signal", "distance", "ett", "hops"]),
       steps=st.integers(1, 25))
def test_random_moves_on_random_geometric_graphs(seed: int, n: int, radius: float, weight: Weight,
                                                 steps: int) -> None:
    rng = np.random.default_rng(seed)
    graph, xy = random_geometric(rng, n, radius)
    routes = IncrementalRoutes(min_nodes=0)
    same_answer(routes.next_hops(graph, 0, weight), next_hops(graph, 0, weight))
    for _ in range(steps):
        graph = graph.copy()
        kind = rng.integers(0, 10)
        i = int(rng.integers(0, n))
        if kind < 6:  # a move: a new position, small or large
            xy[i] = xy[i] + rng.normal(0, 0.1, 2) if kind < 4 else rng.uniform(0, 1, 2)
            reconnect(graph, xy, i, radius)
        elif kind == 6:  # a radio falls silent, or leaves
            graph.remove_edges_from(list(graph.edges(i)))
        elif kind == 7 and i != 0 and graph.number_of_nodes() > 2:
            graph.remove_node(i)
            graph.add_node(i)  # back, at the end of the node order, with no links
        elif kind == 8 and n > 2:  # a tie: a node at the very spot of another
            j = int(rng.integers(0, n))
            if j != i and i in graph and j in graph:
                xy[i] = xy[j]
                reconnect(graph, xy, i, radius)
        else:  # two moves at once
            for k in {i, int(rng.integers(0, n))}:
                xy[k] = rng.uniform(0, 1, 2)
                reconnect(graph, xy, k, radius)
        same_answer(routes.next_hops(graph, 0, weight), next_hops(graph, 0, weight))


class Trail:
    """Two optical links standing for a mirror trail (the routing only reads these fields)."""

    def __init__(self, a: Hashable, b: Hashable) -> None:
        self.a, self.b, self.rate_bps, self.path_m, self.loss_db, self.per = a, b, 1e6, 10.0, 3.0, 0.0


@pytest.mark.parametrize("weight", ["signal", "ett", "distance"])
def test_a_brigade_moving_in_a_tube_through_the_radio_graph(weight: Weight) -> None:
    """The mesh's own graphs: a 40-robot brigade hopping one at a time, optical links, losses and joins."""
    cfg = Comms(link_model="log_distance", rate_model="mcs", routing_weight=weight)
    radio = RadioGraph(cfg, None, (("base0", "base1"),))
    rng = np.random.default_rng(3)
    positions: dict[Hashable, tuple[float, float, float]] = {"base0": (0.0, 0.0, 30.0), "base1": (0.0, 0.0, 0.0)}
    for r in range(1, 41):
        positions[f"r{r}"] = (float(r * 4.0), float(rng.uniform(-3, 3)), 0.0)
    routes = IncrementalRoutes(min_nodes=0)
    for step in range(300):
        robot = f"r{int(rng.integers(1, 41))}"
        if robot in positions:
            x, _, z = positions[robot]
            positions[robot] = (x + float(rng.uniform(-2, 8)), float(rng.uniform(-3, 3)), z)
        if step % 50 == 49:
            positions.pop(robot, None)
        if step % 50 == 25:
            positions[f"n{step}"] = (float(rng.uniform(0, 100)), 0.0, 0.0)
        radio.update(positions)
        graph = radio.graph()
        if step % 7 == 0:
            add_optical_edges(graph, [Trail("base1", "r5"), Trail("r5", "r12")], cfg)
        same_answer(routes.next_hops(graph, "base0", weight), next_hops(graph, "base0", weight))
    if weight != "ett":  # ETT costs tie wherever two links run the same modulation: the reference runs
        assert routes.incremental_runs > 4 * routes.full_runs, (routes.incremental_runs, routes.full_runs)


def test_an_optical_next_hop_keeps_its_type() -> None:
    graph = nx.Graph()
    graph.add_edge("a", "b", **attrs(0.5))
    graph.add_edge("b", "c", **attrs(0.5))
    routes = IncrementalRoutes(min_nodes=0)
    same_answer(routes.next_hops(graph, "a", "signal"), next_hops(graph, "a", "signal"))
    graph = graph.copy()
    graph.add_edge("c", "d", **attrs(0.4))
    add_optical_edges(graph, [Trail("a", "c")], Comms())
    got = routes.next_hops(graph, "a", "signal")
    same_answer(got, next_hops(graph, "a", "signal"))
    assert isinstance(got[0]["c"], OpticalHop) and routes.incremental_runs == 1


def test_small_graphs_go_to_the_reference() -> None:
    graph, _ = random_geometric(np.random.default_rng(1), 20, 0.5)
    routes = IncrementalRoutes(min_nodes=21)
    for _ in range(3):
        same_answer(routes.next_hops(graph, 0, "signal"), next_hops(graph, 0, "signal"))
    assert (routes.full_runs, routes.incremental_runs) == (0, 0)


@pytest.mark.parametrize("seed", range(6))
def test_equal_route_costs_keep_dijkstras_order(seed: int) -> None:
    """Hubs at the same cost from the sink, leaves at equal costs from them: the settle order of equal
    costs follows the heap's counter (the predecessor's place, then the neighbour order)."""
    rng = np.random.default_rng(seed)
    graph = nx.Graph()
    hubs, leaves = list(range(1, 9)), list(range(9, 40))
    graph.add_nodes_from(range(40))
    for hub in hubs:
        graph.add_edge(0, hub, **attrs(1.0))

    def relink(leaf: int) -> None:
        graph.remove_edges_from(list(graph.edges(leaf)))
        k = int(rng.integers(1, 4))
        lengths = rng.choice([0.5, 0.75, 1.0, 1.25], size=k, replace=False).tolist()  # no leaf has two ways
        for hub, length in zip(rng.choice(hubs, size=k, replace=False).tolist(), lengths, strict=True):
            graph.add_edge(leaf, hub, **attrs(float(length)))

    for leaf in leaves:
        relink(leaf)
    routes = IncrementalRoutes(min_nodes=0)
    same_answer(routes.next_hops(graph, 0, "distance"), next_hops(graph, 0, "distance"))
    for _ in range(60):
        graph = graph.copy()
        relink(int(rng.choice(leaves)))
        same_answer(routes.next_hops(graph, 0, "distance"), next_hops(graph, 0, "distance"))
    assert routes.incremental_runs > 0


def test_a_graph_silenced_after_it_was_routed() -> None:
    """Edges removed from the graph last routed (as ``silence`` does) send the next call to the reference."""
    graph, xy = random_geometric(np.random.default_rng(4), 40, 0.6)
    routes = IncrementalRoutes(min_nodes=0)
    same_answer(routes.next_hops(graph, 0, "signal"), next_hops(graph, 0, "signal"))
    graph.remove_edges_from(list(graph.edges(7)))
    same_answer(routes.next_hops(graph, 0, "signal"), next_hops(graph, 0, "signal"))
    assert routes.incremental_runs == 0
    graph = graph.copy()
    xy[3] = (0.5, 0.5)
    reconnect(graph, xy, 3, 0.6)
    same_answer(routes.next_hops(graph, 0, "signal"), next_hops(graph, 0, "signal"))
    assert routes.incremental_runs == 1


def edge_values(graph: nx.Graph) -> dict[frozenset[Hashable], dict[str, object]]:
    return {frozenset((u, v)): dict(e) for u, v, e in graph.edges(data=True)}


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), n=st.sampled_from([3, 12, 40]), weight=st.sampled_from(["signal", "distance"]),
       lag=st.integers(1, 3))
def test_the_radio_graphs_patch_gives_the_comparisons_answer(seed: int, n: int, weight: Weight, lag: int) -> None:
    """Routes patched from ``RadioGraph.touched_since`` (several updates apart, moves, joins, leaves, two radios at
    one spot) equal Dijkstra's, and the radios it names cover every edge that changed."""
    cfg = Comms(link_model="log_distance", routing_weight=weight)
    radio = RadioGraph(cfg, None, (("base0", "base1"),))
    rng = np.random.default_rng(seed)
    positions: dict[Hashable, tuple[float, float, float]] = {"base0": (0.0, 0.0, 30.0), "base1": (0.0, 0.0, 0.0)}
    for r in range(n):
        positions[f"r{r}"] = (float(rng.uniform(1, 120)), float(rng.uniform(-3, 3)), 0.0)
    radio.update(positions)
    routes = IncrementalRoutes(min_nodes=0)
    last = radio.graph()
    version = radio.version
    same_answer(routes.next_hops(last, "base0", weight), next_hops(last, "base0", weight))
    for step in range(30):
        for _ in range(lag):
            kind = int(rng.integers(0, 8))
            names = [k for k in positions if str(k).startswith("r")]
            robot = names[int(rng.integers(0, len(names)))] if names else None
            if robot is not None and kind < 5:
                x, _, z = positions[robot]
                positions[robot] = (x + float(rng.uniform(-10, 10)), float(rng.uniform(-3, 3)), z)
            elif robot is not None and kind == 5 and len(names) > 1:
                other = names[int(rng.integers(0, len(names)))]
                positions[robot] = positions[other]
            elif robot is not None and kind == 6:
                positions.pop(robot)
            else:
                positions[f"n{step}"] = (float(rng.uniform(1, 120)), 0.0, 0.0)
            radio.update(positions)
        graph = radio.graph()
        touched = radio.touched_since(version)
        if touched is not None:
            before, now = edge_values(last), edge_values(graph)
            for edge in before.keys() | now.keys():
                if before.get(edge) != now.get(edge):
                    assert edge & touched, (edge, touched)
        same_answer(routes.next_hops(graph, "base0", weight, touched), next_hops(graph, "base0", weight))
        last, version = graph, radio.version


def test_touched_since_forgets_rebuilds_and_old_versions() -> None:
    radio = RadioGraph(Comms(), None, ())
    positions: dict[Hashable, tuple[float, float, float]] = {f"r{r}": (float(r), 0.0, 0.0) for r in range(10)}
    radio.update(positions)
    first = radio.version
    assert radio.touched_since(first) == frozenset()
    positions["r3"] = (3.5, 0.0, 0.0)
    radio.update(positions)
    radio.update(positions)  # nothing moved: no new version
    assert radio.version == first + 1 and radio.touched_since(first) == {"r3"}
    assert radio.touched_since(first - 1) is None  # across the first build
    assert radio.touched_since(radio.version + 1) is None
    for k in range(70):
        positions["r5"] = (5.0 + 0.01 * (k + 1), 0.0, 0.0)
        radio.update(positions)
    assert radio.touched_since(first) is None and radio.touched_since(radio.version - 3) == {"r5"}
