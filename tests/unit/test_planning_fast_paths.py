"""The planner's fast paths against the plain computations they replace, value for value."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import connected_components

from spherex_des.comms.links import disk_rows
from spherex_des.planning import connectivity
from spherex_des.planning.connectivity import (
    Adjacency,
    BudgetModel,
    LinkCheck,
    OpticalAdjacency,
    adjacency_rows,
    adjacency_to,
    disk_model,
)
from spherex_des.scenario.comms import Comms


def _random_points(rng: np.random.Generator, n: int, span_m: float) -> np.ndarray:
    return np.column_stack([rng.uniform(0.0, span_m, (n, 2)), rng.uniform(0.0, 3.0, n)])


def test_disk_links_to_equal_the_block_of_the_rows_bit_for_bit() -> None:
    rng = np.random.default_rng(11)
    for _ in range(400):
        n, m = int(rng.integers(1, 30)), int(rng.integers(1, 160))
        others, points = _random_points(rng, n, 12.0), _random_points(rng, m, 12.0)
        range_m = float(rng.uniform(0.5, 8.0))
        pos = np.vstack([others, points])
        want = disk_rows(pos, np.arange(n, n + m), range_m)[:, :n]
        assert np.array_equal(disk_model(range_m).links_to(points, others), want)
        # the distances too, not only the comparison
        diff = pos[n:][:, None, :] - pos[None, :, :]
        d_full = np.sqrt(np.einsum("ijk,ijk->ij", diff, diff))[:, :n]
        diff2 = points[:, None, :] - others[None, :, :]
        assert np.array_equal(np.sqrt(np.einsum("ijk,ijk->ij", diff2, diff2)), d_full)


def test_links_to_on_the_boundary_of_the_range() -> None:
    others = np.array([[0.0, 0.0, 0.0], [10.0, 0.0, 0.0]])
    points = np.array([[5.0, 0.0, 0.0], [3.0, 4.0, 0.0], [5.0 + 1e-12, 0.0, 0.0]])
    assert disk_model(5.0).links_to(points, others).tolist() == [[True, True], [True, False], [False, True]]


@pytest.mark.parametrize("kind", ["budget", "plain", "optical"])
def test_adjacency_to_other_models_is_the_block_of_the_full_matrix(kind: str) -> None:
    rng = np.random.default_rng(3)
    budget = BudgetModel(Comms(link_model="log_distance"), None)
    model: Adjacency
    if kind == "budget":
        model = budget
    elif kind == "plain":
        def model(p: np.ndarray) -> np.ndarray:
            return budget(p)
    else:
        model = OpticalAdjacency(disk_model(4.0), lambda p, m: np.zeros(len(p), dtype=bool))
    for _ in range(30):
        n, m = int(rng.integers(1, 12)), int(rng.integers(1, 25))
        others, points = _random_points(rng, n, 15.0), _random_points(rng, m, 15.0)
        full = model(np.vstack([others, points]))
        assert np.array_equal(adjacency_to(model, points, others), full[n:, :n])


def _scipy_components(adj: np.ndarray) -> tuple[int, np.ndarray]:
    n_comp, labels = connected_components(csr_matrix(adj), directed=False)
    return int(n_comp), np.asarray(labels, dtype=np.int64)


def test_small_graph_components_equal_scipys_labels() -> None:
    rng = np.random.default_rng(5)
    for _ in range(600):
        n = int(rng.integers(1, connectivity.SMALL_GRAPH_NODES + 1))
        density = float(rng.uniform(0.0, 0.3))
        adj = rng.random((n, n)) < density
        if rng.random() < 0.5:
            adj = adj | adj.T
        n_comp, labels = connectivity._components(adj)
        want_n, want_labels = _scipy_components(adj)
        assert n_comp == want_n
        assert labels.tolist() == want_labels.tolist()


def test_large_graphs_still_go_to_scipy() -> None:
    rng = np.random.default_rng(6)
    adj = rng.random((200, 200)) < 0.004
    n_comp, labels = connectivity._components(adj)
    want_n, want_labels = _scipy_components(adj)
    assert n_comp == want_n and labels.tolist() == want_labels.tolist()


def test_components_by_hand() -> None:
    adj = np.zeros((5, 5), dtype=bool)
    adj[3, 1] = True  # one direction only still links them
    adj[2, 4] = adj[4, 2] = True
    n_comp, labels = connectivity._components(adj)
    assert n_comp == 3 and labels.tolist() == [0, 1, 2, 1, 2]


def _allows_reference(check: LinkCheck, candidates: np.ndarray) -> np.ndarray:
    """LinkCheck.allows as it was: the candidates' full rows of the stacked positions."""
    n, m = len(check.fixed), len(candidates)
    if m == 0:
        return np.zeros(0, dtype=bool)
    if n == 0 or check.free_to_roam:
        return np.ones(m, dtype=bool)
    rows = adjacency_rows(check.adjacency, np.vstack([check.fixed, candidates]), np.arange(n, n + m))
    touched = (rows[:, :n].astype(np.int64) @ check.onehot) > 0
    if check.optical is not None and check.anchor is not None:
        touched[check.optical(candidates, check.current), check.labels[check.anchor]] = True
    if check.anchor is None:
        result: np.ndarray = check.n_comp - touched.sum(axis=1) + 1 <= check.pieces_now
        return result
    ok: np.ndarray = (touched | ~check.must[None, :]).all(axis=1)
    return ok


def test_link_check_allows_equals_the_row_evaluation() -> None:
    rng = np.random.default_rng(9)
    models: list[Adjacency] = [
        disk_model(5.0),
        OpticalAdjacency(disk_model(5.0), lambda p, m: p[:, 0] < 3.0),
    ]
    for _ in range(150):
        n = int(rng.integers(1, 18))
        fixed = _random_points(rng, n, 20.0)
        cur = fixed[-1] + np.array([0.5, 0.5, 0.0])
        cand = _random_points(rng, int(rng.integers(1, 140)), 20.0)
        for model in models:
            for anchor in (0, None):
                check = LinkCheck(fixed, cur, model, anchor)
                assert np.array_equal(check.allows(cand), _allows_reference(check, cand))
