"""The exact rock traversal against closed forms, an independent exact oracle and the sampled reference."""

from __future__ import annotations

import math

import numpy as np
import pytest

from spherex_des.cave.grid import CaveMap, GridGeometry
from spherex_des.comms.radio.links import rock_length_m
from spherex_des.comms.radio.rock_traversal import BLOCKS, MIN_ROCK_M, ReferenceRockIndex, RockIndex, rock_index


def block_cave() -> CaveMap:
    """10 x 10 m at 0.5 m with one rock block covering x in [4, 6), y in [3, 5)."""
    geo = GridGeometry(0.5, (0.0, 0.0), (20, 20))
    occ = np.zeros(geo.shape, dtype=bool)
    occ[6:10, 8:12] = True
    return CaveMap(geo, occ, np.full(geo.shape, 5.0, dtype=np.float32), (0.5, 5.0))


def random_cave(rng: np.random.Generator) -> CaveMap:
    rows, cols = (int(v) for v in rng.integers(3, 14, size=2))
    res = float(rng.choice([0.1, 0.25, 1.0]))
    origin = (float(rng.uniform(-3, 3)), float(rng.uniform(-3, 3)))
    occ = rng.random((rows, cols)) < rng.uniform(0.02, 0.4)
    return CaveMap(GridGeometry(res, origin, (rows, cols)), occ, np.zeros((rows, cols), dtype=np.float32), origin)


def random_segments(cave: CaveMap, rng: np.random.Generator, k: int) -> tuple[np.ndarray, np.ndarray]:
    """Segments with ends up to a cell beyond the map (so some run off it)."""
    geo = cave.geometry
    lo = np.asarray(geo.origin_xy_m) - geo.resolution_m
    hi = np.asarray(geo.origin_xy_m) + geo.resolution_m * (np.asarray(geo.shape[::-1]) + 1)
    return rng.uniform(lo, hi, size=(k, 2)), rng.uniform(lo, hi, size=(k, 2))


def clipped_length_m(a: np.ndarray, b: np.ndarray, box: tuple[float, float, float, float]) -> float:
    """Length of segment ``a -> b`` inside the box ``(x0, y0, x1, y1)`` (Liang--Barsky), m."""
    d = b - a
    t0, t1 = 0.0, 1.0
    for p, q, lo, hi in ((d[0], a[0], box[0], box[2]), (d[1], a[1], box[1], box[3])):
        if p == 0.0:
            if q < lo or q > hi:
                return 0.0
            continue
        ta, tb = (lo - q) / p, (hi - q) / p
        t0, t1 = max(t0, min(ta, tb)), min(t1, max(ta, tb))
    return max(0.0, t1 - t0) * math.hypot(d[0], d[1])


def oracle(cave: CaveMap, a: np.ndarray, b: np.ndarray) -> tuple[float, int]:
    """Exact rock length (m) by clipping the segment to every rock cell and to the map; rock cells touched."""
    geo = cave.geometry
    res, (x0, y0), (rows, cols) = geo.resolution_m, geo.origin_xy_m, geo.shape
    total = math.hypot(*(b - a)) - clipped_length_m(a, b, (x0, y0, x0 + cols * res, y0 + rows * res))
    touched = 0
    for r, c in zip(*np.nonzero(cave.occupied), strict=True):
        piece = clipped_length_m(a, b, (x0 + c * res, y0 + r * res, x0 + (c + 1) * res, y0 + (r + 1) * res))
        total += piece
        touched += piece > 0.0
    return total, touched


@pytest.mark.parametrize(("a", "b", "rock_m"), [
    ((1.0, 4.0), (9.0, 4.0), 2.0),     # along x through the middle of the block
    ((5.0, 0.5), (5.0, 9.5), 2.0),     # along y
    ((9.0, 4.0), (1.0, 4.0), 2.0),     # the same, reversed
    ((3.0, 2.0), (7.0, 6.0), 2.0 * math.sqrt(2.0)),  # the diagonal enters at (4, 3), leaves at (6, 5)
    ((4.5, 2.0), (4.5, 3.5), 0.5),     # ends inside the block
    ((1.0, 8.0), (9.0, 8.0), 0.0),     # above the block
    ((1.0, 5.0), (9.0, 5.0), 0.0),     # along the block's top edge (y = 5 belongs to the free row above)
    ((2.0, 1.0), (4.0, 3.0), 0.0),     # ends at the block's corner
])
def test_closed_forms_through_a_block(a: tuple[float, float], b: tuple[float, float], rock_m: float) -> None:
    cave = block_cave()
    for blocks in ((), (3,), (16,), (8, 2)):
        got = RockIndex(cave, blocks).lengths_m(np.asarray([a]), np.asarray([b]))
        assert got[0] == pytest.approx(rock_m, abs=1e-12)


def test_off_the_map_counts_as_rock() -> None:
    cave = block_cave()
    for blocks in ((), (3,), (16,), (8, 2)):
        got = RockIndex(cave, blocks).lengths_m(np.asarray([[-2.0, 8.0], [1.0, 8.0], [-1.0, -1.0]]),
                                                     np.asarray([[1.0, 8.0], [1.0, 13.0], [-1.0, 12.0]]))
        assert got == pytest.approx([2.0, 3.0, 13.0], abs=1e-12)


def test_zero_length_and_empty_batches() -> None:
    index = RockIndex(block_cave())
    assert index.lengths_m(np.asarray([[5.0, 4.0]]), np.asarray([[5.0, 4.0]]))[0] == 0.0
    assert index.lengths_m(np.zeros((0, 2)), np.zeros((0, 2))).shape == (0,)


@pytest.mark.parametrize("blocks", [(), (2,), (3,), (16,), (8, 4), (64, 8)])
def test_matches_the_exact_oracle_on_random_grids(blocks: tuple[int, ...]) -> None:
    rng = np.random.default_rng(18)
    for _ in range(25):
        cave = random_cave(rng)
        a, b = random_segments(cave, rng, 60)
        index = RockIndex(cave, blocks)
        fast = index.lengths_m(a, b)
        assert np.array_equal(index.blocked(a, b), fast > 0.0)
        for i in range(len(a)):
            exact, _ = oracle(cave, a[i], b[i])
            assert fast[i] == pytest.approx(exact, abs=1e-9)
            assert (fast[i] > 0.0) == (exact >= MIN_ROCK_M)


def test_agrees_with_the_sampled_reference_on_random_grids() -> None:
    """Blocked by the reference implies blocked; lengths differ by at most a sample step per rock transition.

    The reference samples every half cell, so it can miss a run of rock shorter than its step (a
    segment that clips a cell's corner): the traversal then reports it blocked, by less than the
    bound.  Each rock cell crossed gives at most two transitions, leaving or entering the map two more.
    """
    rng = np.random.default_rng(7)
    missed = checked = 0
    for _ in range(40):
        cave = random_cave(rng)
        a, b = random_segments(cave, rng, 100)
        fast = RockIndex(cave).lengths_m(a, b)
        res = cave.geometry.resolution_m
        for i in range(len(a)):
            ref = rock_length_m(cave, a[i], b[i])
            length = math.hypot(*(b[i] - a[i]))
            step = length / max(2, math.ceil(2.0 * length / res) + 1)
            _, touched = oracle(cave, a[i], b[i])
            bound = (2 * touched + 2) * step + 1e-12
            assert abs(fast[i] - ref) <= bound
            if ref > 0.0:
                assert fast[i] > 0.0
            elif fast[i] > 0.0:
                missed += 1
                assert fast[i] <= bound
            checked += 1
    assert missed < checked // 10


def test_blocked_equals_the_reference_on_a_fine_cave() -> None:
    """On a cave like the bundled ones (round boulders, links of a few metres) blocked/not-blocked agree."""
    geo = GridGeometry(0.05, (0.0, 0.0), (160, 400))
    occ = np.zeros(geo.shape, dtype=bool)
    yy, xx = np.mgrid[0:160, 0:400]
    for cx, cy, rad in ((5.0, 3.0, 0.8), (12.0, 5.5, 1.1), (17.0, 2.0, 0.6)):
        occ |= ((xx + 0.5) * 0.05 - cx) ** 2 + ((yy + 0.5) * 0.05 - cy) ** 2 <= rad * rad
    cave = CaveMap(geo, occ, np.zeros(geo.shape, dtype=np.float32), (0.5, 4.0))
    rng = np.random.default_rng(2)
    a = rng.uniform((0.2, 0.2), (19.8, 7.8), size=(400, 2))
    b = a + rng.uniform(-5.0, 5.0, size=(400, 2))
    b = np.clip(b, (0.2, 0.2), (19.8, 7.8))
    fast = RockIndex(cave).lengths_m(a, b)
    ref = np.asarray([rock_length_m(cave, a[i], b[i]) for i in range(len(a))])
    assert np.array_equal(fast > 0.0, ref > 0.0)
    assert np.count_nonzero(ref > 0.0) > 50
    assert np.abs(fast - ref).max() <= 0.05


def test_each_segment_is_answered_alone() -> None:
    """A segment's length does not depend on the batch it comes in (the mesh's rows equal its full table)."""
    rng = np.random.default_rng(5)
    cave = random_cave(rng)
    a, b = random_segments(cave, rng, 50)
    index = RockIndex(cave)
    batch = index.lengths_m(a, b)
    alone = np.asarray([index.lengths_m(a[i:i + 1], b[i:i + 1])[0] for i in range(len(a))])
    assert np.array_equal(batch, alone)
    assert np.array_equal(index.blocked(a, b), batch > 0.0)


def test_a_segment_and_its_reverse_give_the_same_bits() -> None:
    """Ends on grid lines, corners and cell centres too: the answer does not depend on the end measured from."""
    rng = np.random.default_rng(21)
    for _ in range(30):
        cave = random_cave(rng)
        res = cave.geometry.resolution_m
        a, b = random_segments(cave, rng, 80)
        snap = rng.random((80, 2)) < 0.4
        a[snap] = np.round(a[snap] / res) * res + rng.choice([0.0, 0.5 * res], size=int(snap.sum()))
        b[:10] = a[:10] + rng.choice([0.0, res], size=(10, 2))  # axis-parallel and diagonal through corners
        index = RockIndex(cave, (2,))
        assert np.array_equal(index.lengths_m(a, b), index.lengths_m(b, a))
        assert np.array_equal(index.blocked(a, b), index.blocked(b, a))


def test_block_sides_must_nest() -> None:
    with pytest.raises(ValueError, match="multiple"):
        RockIndex(block_cave(), (8, 3))


def test_index_is_cached_per_cave_and_mask() -> None:
    cave = block_cave()
    assert rock_index(cave) is rock_index(cave)
    first = rock_index(cave)
    cave.occupied = np.zeros_like(cave.occupied)
    assert rock_index(cave) is not first
    assert rock_index(cave).lengths_m(np.asarray([[1.0, 4.0]]), np.asarray([[9.0, 4.0]]))[0] == 0.0


def boulder_cave(rng: np.random.Generator) -> CaveMap:
    """A fine cave (5 cm cells) with round boulders, like the bundled ones, at a random origin."""
    geo = GridGeometry(0.05, (float(rng.uniform(-2, 2)), float(rng.uniform(-2, 2))), (160, 400))
    yy, xx = np.mgrid[0:160, 0:400]
    occ = np.zeros(geo.shape, dtype=bool)
    for _ in range(int(rng.integers(1, 6))):
        cx, cy, rad = rng.uniform(0, 20), rng.uniform(0, 8), rng.uniform(0.2, 1.5)
        occ |= ((xx + 0.5) * 0.05 - cx) ** 2 + ((yy + 0.5) * 0.05 - cy) ** 2 <= rad * rad
    return CaveMap(geo, occ, np.zeros(geo.shape, dtype=np.float32), geo.origin_xy_m)


@pytest.mark.parametrize("blocks", [BLOCKS, (), (3,), (8, 2)])
def test_pre_filters_equal_the_reference(blocks: tuple[int, ...]) -> None:
    """Each pre-filter, axis by axis on flat tables, answers every segment as the reference's (k, n, 2) form."""
    rng = np.random.default_rng(17)
    names = ("_clear_box", "_clear_by_parts", "_clear_by_cells", "_hit_by_samples")
    yes, no = dict.fromkeys(names, 0), dict.fromkeys(names, 0)
    for trial in range(40):
        cave = random_cave(rng) if trial % 2 else boulder_cave(rng)
        fast, ref = RockIndex(cave, blocks), ReferenceRockIndex(cave, blocks)
        a, b = random_segments(cave, rng, int(rng.integers(0, 60)))
        b[: len(b) // 4] = a[: len(b) // 4] + rng.normal(0.0, 3 * cave.geometry.resolution_m, (len(b) // 4, 2))
        ua = (a - fast.origin) / fast.resolution_m
        ub = (b - fast.origin) / fast.resolution_m
        for name in names:
            got, want = getattr(fast, name)(ua, ub), getattr(ref, name)(ua, ub)
            assert got.dtype == want.dtype and np.array_equal(got, want), name
            yes[name] += int(np.count_nonzero(want))
            no[name] += int(np.count_nonzero(~want))
        assert np.array_equal(fast.lengths_m(a, b), ref.lengths_m(a, b))
        assert np.array_equal(fast.blocked(a, b), ref.blocked(a, b))
    assert min(yes.values()) > 20 and min(no.values()) > 20  # every filter answered both ways
