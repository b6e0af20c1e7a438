"""Frontier bookkeeping: the index set and the incremental frontier against full recomputation."""

from __future__ import annotations

import numpy as np

from spherex_des.cave.frontier_set import IndexSet
from spherex_des.cave.grid import FREE, OCCUPIED, UNKNOWN, CaveMap, GridGeometry
from spherex_des.cave.known import KnownMap, frontier_of
from spherex_des.cave.sensing import disk_scan, raycast_scan


def _cave(occupied: np.ndarray, res: float = 1.0) -> CaveMap:
    g = GridGeometry(res, (0.0, 0.0), occupied.shape)
    return CaveMap(g, occupied, np.full(occupied.shape, 5.0, dtype=np.float32), (0.5, 0.5))


def test_index_set_matches_a_python_set() -> None:
    rng = np.random.default_rng(3)
    s, ref = IndexSet(), set()
    for _ in range(300):
        items = rng.integers(0, 50, size=rng.integers(0, 8)).tolist()
        if rng.random() < 0.5:
            s.add_many(items)
            ref.update(items)
        else:
            s.discard_many(items)
            ref.difference_update(items)
        assert len(s) == len(ref)
        assert s.sorted().tolist() == sorted(ref)
    assert sorted(s.at(np.arange(len(s))).tolist()) == sorted(ref)


def test_frontier_of_hand_drawn_grid() -> None:
    U, F, R = UNKNOWN, FREE, OCCUPIED
    state = np.array([
        [F, F, F, U],
        [F, F, R, U],
        [F, F, F, F],
        [U, U, F, F],
    ], dtype=np.uint8)
    expected = np.array([
        [0, 0, 1, 0],
        [0, 0, 0, 0],
        [1, 1, 0, 1],
        [0, 0, 1, 0],
    ], dtype=bool)
    assert (frontier_of(state) == expected).all()


def test_disk_scan_reveals_hand_computed_cells() -> None:
    known = KnownMap(_cave(np.zeros((7, 7), dtype=bool)))
    new = disk_scan(known, 3.5, 3.5, 1.0)
    assert new == 5  # the centre cell and its four neighbours
    assert sorted(map(tuple, np.argwhere(known.state == FREE).tolist())) == [(2, 3), (3, 2), (3, 3), (3, 4), (4, 3)]
    assert known.frontier_cells().tolist() == [2 * 7 + 3, 3 * 7 + 2, 3 * 7 + 4, 4 * 7 + 3]


def test_incremental_frontier_equals_full_recomputation() -> None:
    rng = np.random.default_rng(11)
    occupied = np.zeros((60, 90), dtype=bool)
    yy, xx = np.mgrid[0:60, 0:90]
    for cx, cy, r in ((20, 30, 6), (55, 15, 8), (70, 45, 5)):
        occupied |= (xx - cx) ** 2 + (yy - cy) ** 2 <= r * r
    known = KnownMap(_cave(occupied))
    for i in range(40):
        x, y = rng.uniform(0, 90), rng.uniform(0, 60)
        (raycast_scan if i % 2 else disk_scan)(known, x, y, float(rng.uniform(2, 12)))
        assert (known.frontier == frontier_of(known.state)).all()
        assert known.frontier_cells().tolist() == np.flatnonzero(known.frontier).tolist()
    assert known.explored_free == int(((known.state == FREE)).sum())
    assert known.explored_cells == int((known.state != UNKNOWN).sum())


def test_index_set_fast_paths_equal_the_checked_ones_in_order() -> None:
    """extend_new / discard_present leave the same dense order (the planner's draws) as add_many / discard_many."""
    rng = np.random.default_rng(8)
    fast, checked = IndexSet(), IndexSet()
    for _ in range(400):
        present = list(fast._items)
        if present and rng.random() < 0.5:
            k = int(rng.integers(1, len(present) + 1))
            items = [present[i] for i in rng.permutation(len(present))[:k].tolist()]
            fast.discard_present(items)
            checked.discard_many(items)
        else:
            pool = np.setdiff1d(np.arange(200), np.asarray(present, dtype=np.int64))
            items = rng.permutation(pool)[: int(rng.integers(0, 12))].tolist()
            fast.extend_new(items)
            checked.add_many(items)
        assert fast._items == checked._items
        assert fast._pos == checked._pos
        assert all(fast._pos[item] == i for i, item in enumerate(fast._items))


def test_frontier_inside_equals_a_slice_of_the_whole_window() -> None:
    from spherex_des.cave.known import _frontier_inside

    rng = np.random.default_rng(9)
    for _ in range(300):
        shape = (int(rng.integers(1, 30)), int(rng.integers(1, 30)))
        state = rng.choice(np.array([UNKNOWN, FREE, OCCUPIED], dtype=np.uint8), size=shape, p=[0.3, 0.6, 0.1])
        r0, c0 = int(rng.integers(0, shape[0])), int(rng.integers(0, shape[1]))
        r1, c1 = int(rng.integers(r0, shape[0] + 1)), int(rng.integers(c0, shape[1] + 1))
        view = np.zeros((shape[0] + 4, shape[1] + 6), dtype=np.uint8)[2:-2, 3:-3]  # a strided window, as in a map
        view[...] = state
        got = _frontier_inside(view, r0, r1, c0, c1)
        assert got.flags.c_contiguous
        assert np.array_equal(got, frontier_of(state)[r0:r1, c0:c1])
