"""The link check's fast paths against their references: the memoised disk matrix and the dense component search.

:class:`~spherex_des.planning.adjacency_memo.AdjacencyMemo` must give the disk model's full matrix bit for bit
after any sequence of moves, reorderings, joins, leaves and repeated spots; :func:`_dense_components` the labels
of scipy's ``connected_components`` (and of the plain search) on any graph.
"""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import connected_components

from spherex_des.comms.radio.links import disk_adjacency
from spherex_des.planning.connectivity import DiskModel, LinkCheck, _components, _dense_components


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), n=st.sampled_from([1, 2, 7, 40, 150]), steps=st.integers(1, 12))
def test_the_memo_gives_the_full_disk_matrix(seed: int, n: int, steps: int) -> None:
    rng = np.random.default_rng(seed)
    model = DiskModel(20.0)
    xyz = np.column_stack([rng.uniform(0, 100, n), rng.uniform(-4, 4, n), np.zeros(n)])
    assert np.array_equal(model(xyz), disk_adjacency(xyz, 20.0))
    for _ in range(steps):
        kind = int(rng.integers(0, 6))
        xyz = xyz.copy()
        i = int(rng.integers(0, len(xyz)))
        if kind == 0:   # a hop, and the mover goes last (as the planner lists it)
            xyz[i, :2] += rng.uniform(-7, 7, 2)
            xyz = np.vstack([np.delete(xyz, i, axis=0), xyz[i]])
        elif kind == 1:  # exactly at the range of another node
            j = int(rng.integers(0, len(xyz)))
            xyz[i] = xyz[j] + np.array([20.0, 0.0, 0.0])
        elif kind == 2 and len(xyz) > 1:  # one at the very spot of another
            xyz[i] = xyz[int(rng.integers(0, len(xyz)))]
        elif kind == 3 and len(xyz) > 1:  # one leaves
            xyz = np.delete(xyz, i, axis=0)
        elif kind == 4:  # one joins
            xyz = np.vstack([xyz, [rng.uniform(0, 100), 0.0, 0.0]])
        else:   # the same list shuffled
            xyz = xyz[rng.permutation(len(xyz))]
        got = model(xyz)
        assert np.array_equal(got, disk_adjacency(xyz, 20.0))
        got[...] = True   # the caller's copy: the memo keeps its own
    assert np.array_equal(model(xyz), disk_adjacency(xyz, 20.0))


def test_a_hop_evaluates_one_row() -> None:
    model = DiskModel(20.0)
    xyz = np.column_stack([np.arange(100.0), np.zeros(100), np.zeros(100)])
    model(xyz)
    xyz[37, 0] += 0.5
    model(np.vstack([np.delete(xyz, 37, axis=0), xyz[37]]))
    assert model.memo.evaluated_rows == 1


@settings(max_examples=80, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), n=st.sampled_from([1, 3, 65, 120, 300]), p=st.floats(0.0, 1.0),
       blocks=st.integers(1, 6))
def test_dense_components_label_as_scipy(seed: int, n: int, p: float, blocks: int) -> None:
    """Random graphs of a few dense blocks (one-way links too), sparse to complete."""
    rng = np.random.default_rng(seed)
    block = rng.integers(0, blocks, n)
    adj = (rng.random((n, n)) < p) & (block[:, None] == block[None, :])
    np.fill_diagonal(adj, False)
    want_n, want = connected_components(csr_matrix(adj), directed=False)
    got_n, got = _dense_components(adj)
    assert got_n == want_n and np.array_equal(got, want)
    assert _components(adj)[0] == want_n and np.array_equal(_components(adj)[1], want)


def test_the_link_check_of_a_dense_brigade_is_unchanged() -> None:
    """A 200-node brigade (dense: the fast search) answers as with the reference matrix and scipy's labels."""
    rng = np.random.default_rng(5)
    fixed = np.column_stack([rng.uniform(0, 150, 200), rng.uniform(-4, 4, 200), np.zeros(200)])
    mover = np.array([150.0, 0.0, 0.0])
    cand = np.column_stack([rng.uniform(140, 175, 400), rng.uniform(-4, 4, 400), np.zeros(400)])
    fast = LinkCheck(fixed, mover, DiskModel(20.0), 0)
    slow = LinkCheck(fixed, mover, lambda x: disk_adjacency(x, 20.0), 0)
    assert fast.n_comp == slow.n_comp and np.array_equal(fast.labels, slow.labels)
    assert np.array_equal(fast.allows(cand), slow.allows(cand))
    assert 0 < int(fast.allows(cand).sum()) < 400
