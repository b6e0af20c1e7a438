"""The link check's nearest-first component test against evaluating every link (exact equality)."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from spherex_des.cave.grid import CaveMap, GridGeometry
from spherex_des.planning.connectivity import DiskRockModel, LinkCheck, OpticalAdjacency, touched_by
from spherex_des.planning.touched_components import touched_components


def boulder_cave(rng: np.random.Generator) -> CaveMap:
    """20 x 8 m at 0.05 m with a few round boulders and, sometimes, speckle."""
    geo = GridGeometry(0.05, (0.0, 0.0), (160, 400))
    yy, xx = np.mgrid[0:160, 0:400]
    occ = rng.random(geo.shape) < rng.choice([0.0, 0.002])
    for _ in range(int(rng.integers(1, 7))):
        cx, cy, rad = rng.uniform(0, 20), rng.uniform(0, 8), rng.uniform(0.2, 1.5)
        occ |= ((xx + 0.5) * 0.05 - cx) ** 2 + ((yy + 0.5) * 0.05 - cy) ** 2 <= rad * rad
    return CaveMap(geo, occ, np.full(geo.shape, 5.0, dtype=np.float32), (0.5, 4.0))


class EveryLink:
    """The same link model without ``touches``: the reference path of :func:`touched_by` (every link)."""

    def __init__(self, model: DiskRockModel) -> None:
        self.model = model

    def __call__(self, positions: np.ndarray) -> np.ndarray:
        return self.model(positions)

    def rows(self, positions: np.ndarray, rows: np.ndarray) -> np.ndarray:
        return self.model.rows(positions, rows)

    def links_to(self, points: np.ndarray, others: np.ndarray) -> np.ndarray:
        return self.model.links_to(points, others)


def team(rng: np.random.Generator, n: int, m: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    fixed = np.column_stack([rng.uniform(0, 20, (n, 2)), rng.uniform(0, 0.5, n)])
    current = np.append(rng.uniform(0, 20, 2), 0.2)
    cand = np.column_stack([rng.uniform(-0.5, 20.5, (m, 2)), np.full(m, 0.2)])
    return fixed, current, cand


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(1, 14), st.integers(0, 60), st.sampled_from([2.0, 5.0, 9.0]))
def test_touched_components_equal_every_link(seed: int, n: int, m: int, range_m: float) -> None:
    rng = np.random.default_rng(seed)
    model = DiskRockModel(range_m, boulder_cave(rng))
    fixed, _, cand = team(rng, n, m)
    n_comp = int(rng.integers(1, n + 1))
    labels = np.sort(rng.integers(0, n_comp, size=n)).astype(np.int64)
    wanted = rng.random(n_comp) < 0.7
    reference = touched_by(EveryLink(model), cand, fixed, labels, n_comp, wanted, False)
    fast = touched_by(model, cand, fixed, labels, n_comp, wanted, False)
    assert np.array_equal(fast[:, wanted], reference[:, wanted])
    every = touched_by(model, cand, fixed, labels, n_comp, wanted, True)
    assert np.array_equal(every[:, wanted].all(axis=1), reference[:, wanted].all(axis=1))
    full = every[:, wanted].all(axis=1)
    assert np.array_equal(every[full][:, wanted], reference[full][:, wanted])


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(1, 14), st.integers(0, 60))
def test_link_check_equals_every_link(seed: int, n: int, m: int) -> None:
    """Connected and swarm mode, with and without an optical path, on the nearest-first path and on every link."""
    rng = np.random.default_rng(seed)
    model = DiskRockModel(5.0, boulder_cave(rng))
    fixed, current, cand = team(rng, n, m)
    lit = rng.random(m + n + 1) < 0.2

    def reach(points: np.ndarray, mover: np.ndarray | None) -> np.ndarray:
        return lit[: len(points)]

    for anchor in (0, None):
        for fast, slow in ((model, EveryLink(model)), (OpticalAdjacency(model, reach),
                                                       OpticalAdjacency(EveryLink(model), reach))):
            got = LinkCheck(fixed, current, fast, anchor).allows(cand)
            assert np.array_equal(got, LinkCheck(fixed, current, slow, anchor).allows(cand))


def test_nearest_node_first_and_candidates_that_cannot_pass_untested() -> None:
    """A closed form: the pairs the link test is asked about, in the order the docstring gives."""
    near = np.array([[True, True, True, False],     # candidate 0: component 0 by nodes 0, 1; component 1 by 2
                     [True, False, False, False],   # candidate 1: no node of component 1 in range
                     [False, True, False, True]])   # candidate 2: node 1 (component 0), node 3 (component 1)
    dist2 = np.array([[4.0, 1.0, 2.0, 0.0], [1.0, 0.0, 0.0, 0.0], [0.0, 3.0, 0.0, 2.0]])
    labels = np.array([0, 0, 1, 1])
    asked: list[list[tuple[int, int]]] = []
    blocked = {(0, 1), (2, 3)}

    def linked(r: np.ndarray, j: np.ndarray) -> np.ndarray:
        pairs = list(zip(r.tolist(), j.tolist(), strict=True))
        asked.append(pairs)
        return np.asarray([p not in blocked for p in pairs], dtype=bool)

    wanted = np.array([True, True])
    got = touched_components(near, dist2, labels, 2, wanted, True, linked)
    # round 1: each (candidate, component)'s nearest node, component by component; round 2: node 0 for
    # candidate 0's component 0; candidate 1 cannot touch component 1, candidate 2's only node of it is blocked
    assert asked == [[(0, 1), (2, 1), (0, 2), (2, 3)], [(0, 0)]]
    assert got[0].tolist() == [True, True] and not got[1].all() and not got[2].all()
    asked.clear()
    got = touched_components(near, dist2, labels, 2, wanted, False, linked)
    assert asked == [[(0, 1), (1, 0), (2, 1), (0, 2), (2, 3)], [(0, 0)]]
    assert got.tolist() == [[True, True], [True, False], [True, False]]
