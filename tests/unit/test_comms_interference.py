"""Spatial reuse of the band: the conflict model, the shares under conflicts (closed forms, feasibility), the map."""

from __future__ import annotations

import math
import random

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from spherex_des.cave.grid import CaveMap, GridGeometry
from spherex_des.comms.radio.interference import (
    conflict_matrix,
    hearing_matrix,
    hearing_rows,
    interference_range_m,
    link_conflicts,
)
from spherex_des.comms.radio.interference_map import HearingMap
from spherex_des.comms.radio.ofdma import first_fit, largest_remainder, one_domain_shares, reuse_shares
from spherex_des.comms.radio.reuse_matrix import reuse_shares_matrix, reuse_shares_matrix_dense
from spherex_des.comms.radio.scheduler import allocate_shares
from spherex_des.scenario import load_scenario
from spherex_des.scenario.comms import Comms
from spherex_des.scenario.errors import ScenarioError

REUSE = Comms(collision_domain="interference", range_m=20.0, scheduler="equal")


def wall_cave() -> CaveMap:
    """20 x 10 m free floor at 0.1 m with a 1 m thick rock wall from x=9.5 to 10.5, y < 8."""
    geo = GridGeometry(0.1, (0.0, 0.0), (100, 200))
    occ = np.zeros(geo.shape, dtype=bool)
    occ[:80, 95:105] = True
    return CaveMap(geo, occ, np.full(geo.shape, 5.0, dtype=np.float32), (1.0, 5.0))


def conflicts_of(xyz: dict[object, tuple[float, float, float]], config: Comms, cave: CaveMap | None = None):  # type: ignore[no-untyped-def]
    """``conflicts(links)`` from the reference relation of the positions ``xyz``."""
    nodes = list(xyz)
    table = hearing_matrix(np.asarray([xyz[n] for n in nodes], dtype=float), config, cave)
    hears = {n: {nodes[j] for j in np.flatnonzero(table[i])} for i, n in enumerate(nodes)}
    return lambda links: link_conflicts(links, hears)


# -- the conflict model ----------------------------------------------------------------------------------
def test_the_interference_range_is_the_factor_times_the_link_range() -> None:
    assert interference_range_m(REUSE) == pytest.approx(1.78 * 20.0, rel=1e-15)
    assert interference_range_m(Comms(interference_range_factor=3.0, range_m=5.0)) == 15.0
    with pytest.raises(ValueError, match="collision_domain: interference"):
        Comms(collision_domain="interference", link_model="tunnel")


def test_links_conflict_when_a_transmitter_hears_the_other_link() -> None:
    """Range 20 m, interference range 35.6 m: a -> b and c -> d on a line."""
    def conflict(xa: float, xb: float, xc: float, xd: float) -> bool:
        pos = {"a": (xa, 0.0, 0.0), "b": (xb, 0.0, 0.0), "c": (xc, 0.0, 0.0), "d": (xd, 0.0, 0.0)}
        got = conflicts_of(pos, REUSE)([("a", "b"), ("c", "d")])
        assert (got[0] == [1]) == (got[1] == [0])   # symmetric
        return got[0] == [1]
    assert conflict(0, 10, 45, 35)          # c transmits 35 m from b's receiver
    assert not conflict(0, 10, 47, 57)      # 37 m between the nearest transmitter and a radio of the other
    assert conflict(0, -10, 35, 60)         # transmitters 35 m apart (each 45 m or more from the other receiver)
    assert not conflict(0, 30, 66, 36)      # receivers 6 m apart, each transmitter 36 m from the other link
    assert conflict(0, 10, 10, 20)          # b relays: links sharing a radio always conflict


def test_rock_blocks_interference_exactly_as_it_blocks_links() -> None:
    cave = wall_cave()
    pos = {"a": (5.0, 2.0, 0.0), "b": (5.0, 4.0, 0.0), "c": (15.0, 2.0, 0.0), "d": (15.0, 4.0, 0.0)}
    links = [("a", "b"), ("c", "d")]
    blocked = Comms(collision_domain="interference", range_m=20.0, rock_model="block")
    assert conflicts_of(pos, blocked, cave)(links) == [[], []]
    assert conflicts_of(pos, REUSE, cave)(links) == [[1], [0]]               # rock_model none: through rock
    above = {"a": (5.0, 8.5, 0.0), "b": (5.0, 9.5, 0.0), "c": (15.0, 8.5, 0.0), "d": (15.0, 9.5, 0.0)}  # past its end
    assert conflicts_of(above, blocked, cave)(links) == [[1], [0]]
    # attenuate on a budget model: 25 dB/m of rock over a metre of wall puts the interferer out of reach
    free = Comms(collision_domain="interference", link_model="free_space", rock_model="attenuate")
    assert conflicts_of(pos, free, cave)(links) == [[], []]
    assert conflicts_of(pos, free.model_copy(update={"rock_loss_db_per_m": 0.0}), cave)(links) == [[1], [0]]


def test_the_map_is_the_reference_after_every_move() -> None:
    cave = wall_cave()
    cfg = Comms(collision_domain="interference", range_m=4.0, rock_model="block")
    rng = np.random.default_rng(5)
    positions = {i: (float(x), float(y), 0.0) for i, (x, y) in enumerate(rng.uniform(0, [20, 10], size=(15, 2)))}
    hearing = HearingMap(cfg, cave)
    versions = [hearing.update(positions)]
    for step in range(60):
        node = int(rng.integers(0, 17))
        if step % 9 == 8 and node in positions:
            del positions[node]
        else:
            x, y = rng.uniform(0, [20, 10])
            positions[node] = (float(x), float(y), 0.0)
        before = {n: set(s) for n, s in hearing.hears.items()}
        versions.append(hearing.update(positions))
        nodes = list(positions)
        table = hearing_matrix(np.asarray([positions[n] for n in nodes]), cfg, cave)
        want = {n: {nodes[j] for j in np.flatnonzero(table[i])} for i, n in enumerate(nodes)}
        assert hearing.hears == want
        assert (versions[-1] != versions[-2]) == (before != want)
    assert hearing.update(positions) == versions[-1]   # nothing moved: nothing evaluated
    assert hearing.evaluated_rows == 0
    assert np.array_equal(hearing_rows(np.asarray([positions[n] for n in positions]), [0], cfg, cave)[0],
                          hearing_matrix(np.asarray([positions[n] for n in positions]), cfg, cave)[0])


def test_the_conflict_matrix_is_the_reference_conflict_graph() -> None:
    """The map's matrix path (the mesh's) against :func:`link_conflicts` on the sets, radios unknown included."""
    cave = wall_cave()
    cfg = Comms(collision_domain="interference", range_m=3.0, rock_model="block")
    rng = np.random.default_rng(11)
    for _ in range(30):
        n = int(rng.integers(2, 25))
        positions = {i: (float(x), float(y), 0.0) for i, (x, y) in enumerate(rng.uniform(0, [20, 10], size=(n, 2)))}
        hearing = HearingMap(cfg, cave)
        hearing.update({k: v for k, v in positions.items() if k != 0})   # radio 0 has no known position
        links = [(int(u), int(v)) for u, v in zip(rng.permutation(n)[: n // 2 + 1], rng.integers(0, n, n // 2 + 1),
                                                  strict=True)]
        want = link_conflicts(links, hearing.hears)
        got = hearing.conflicts(links)
        assert [np.flatnonzero(row).tolist() for row in got] == want
        assert np.array_equal(got, got.T)
    empty = conflict_matrix([], [], np.zeros((0, 0), dtype=bool))
    assert empty.shape == (0, 0)


@settings(max_examples=100, deadline=None)
@given(st.integers(0, 40), st.sampled_from([0.0, 0.1, 0.5, 1.0]), st.sampled_from([1, 3, 16, 64, 4096]),
       st.booleans(), st.randoms(use_true_random=False))
def test_the_matrix_shares_are_the_reference_bit_for_bit(n: int, p: float, units: int, weighted: bool,
                                                         rnd: random.Random) -> None:
    conflict = np.zeros((n, n), dtype=bool)
    for i in range(n):
        for j in range(i + 1, n):
            conflict[i, j] = conflict[j, i] = rnd.random() < p
    weights = [rnd.choice([1.0, 3.0, 1e6]) if weighted else 2.0 for _ in range(n)]
    want = reuse_shares(weights, [np.flatnonzero(row).tolist() for row in conflict], units)
    assert reuse_shares_matrix(weights, conflict, units) == want
    assert reuse_shares_matrix_dense(weights, conflict, units) == want


@settings(max_examples=60, deadline=None)
@given(st.integers(1, 300), st.integers(1, 120), st.sampled_from([1, 7, 64, 4096]), st.randoms(use_true_random=False))
def test_the_pairwise_matrix_shares_are_the_dense_ones_bit_for_bit(n: int, reach: int, units: int,
                                                                   rnd: random.Random) -> None:
    """Links along a line conflicting within ``reach`` places (neighbourhoods of many sizes, some over ``units``)."""
    at = np.sort(np.asarray([rnd.uniform(0.0, 3.0 * n) for _ in range(n)]))
    conflict = np.abs(at[:, None] - at[None, :]) < reach
    conflict[np.arange(n), np.arange(n)] = False
    conflict[rnd.randrange(n), :] = False   # a link that conflicts with none
    conflict = conflict & conflict.T
    weights = [1.0] * n
    got = reuse_shares_matrix(weights, conflict, units)
    assert got == reuse_shares_matrix_dense(weights, conflict, units)
    if n <= 60:
        assert got == reuse_shares(weights, [np.flatnonzero(row).tolist() for row in conflict], units)


# -- shares: closed forms ----------------------------------------------------------------------------------
def chain_links(n: int) -> tuple[list[tuple[object, object]], dict[object, tuple[float, float, float]]]:
    """``n`` links ``t_i -> r_i`` 10 m long, 40 m apart: only neighbours conflict (t_{i+1} is 30 m from r_i)."""
    pos: dict[object, tuple[float, float, float]] = {}
    for i in range(n):
        pos[f"t{i}"] = (40.0 * i, 0.0, 0.0)
        pos[f"r{i}"] = (40.0 * i + 10.0, 0.0, 0.0)
    return [(f"t{i}", f"r{i}") for i in range(n)], pos


@pytest.mark.parametrize("n", [3, 4, 7, 30])
def test_a_chain_where_only_neighbours_conflict_gets_a_third_of_the_band_each(n: int) -> None:
    links, pos = chain_links(n)
    conflicts = conflicts_of(pos, REUSE)
    assert conflicts(links) == [[j for j in (i - 1, i + 1) if 0 <= j < n] for i in range(n)]
    # 63 units: every link's closed neighbourhood in the middle has 3 links, so 21 units each
    cfg = REUSE.model_copy(update={"resource_units": 63})
    assert allocate_shares(links, {}, cfg, conflicts) == {u: 21 / 63 for u, _ in links}
    # 64 units: the first link is first in its neighbour's neighbourhood (22 = ceil(64/3)); every other 21
    shares = allocate_shares(links, {}, REUSE, conflicts)
    assert shares == {u: (22 if u == "t0" else 21) / 64 for u, _ in links}
    # one collision domain: every link 1/n of the band (whole units while n <= 64)
    one = allocate_shares(links, {}, REUSE.model_copy(update={"collision_domain": "one"}))
    assert sum(one.values()) == pytest.approx(1.0, abs=1e-12) and max(one.values()) <= math.ceil(64 / n) / 64


def test_two_far_apart_clusters_each_get_the_whole_band() -> None:
    pos = {"b": (0.0, 0.0, 0.0), "x": (1005.0, 0.0, 0.0)}
    links: list[tuple[object, object]] = []
    for i in range(3):
        pos[f"a{i}"] = (5.0 + i, 0.0, 0.0)
        pos[f"c{i}"] = (1000.0 + i, 0.0, 0.0)
        links += [(f"a{i}", "b"), (f"c{i}", "x")]
    shares = allocate_shares(links, {}, REUSE, conflicts_of(pos, REUSE))
    assert [shares[f"a{i}"] for i in range(3)] == [22 / 64, 21 / 64, 21 / 64]
    assert [shares[f"c{i}"] for i in range(3)] == [22 / 64, 21 / 64, 21 / 64]
    one = allocate_shares(links, {}, Comms(scheduler="equal"))
    assert sorted(one.values(), reverse=True) == [11 / 64] * 4 + [10 / 64] * 2


@settings(max_examples=150, deadline=None)
@given(st.integers(1, 40), st.integers(1, 70), st.sampled_from(["equal", "backlog", "work_conserving"]),
       st.randoms(use_true_random=False))
def test_where_every_link_conflicts_the_shares_are_the_one_domain_split_exactly(
        n: int, units: int, scheduler: str, rnd: random.Random) -> None:
    """A small cave: every radio within the interference range of every other."""
    links = [(i, "base" if i == 0 else rnd.randrange(i)) for i in range(n)]
    pos = {i: (rnd.uniform(0, 30), rnd.uniform(0, 5), 0.0) for i in range(n)}
    pos["base"] = (0.0, 0.0, 0.0)
    backlog = {i: float(rnd.choice([0, 1, 1024, 5e5, 3e7])) for i in range(n)}
    cfg = Comms(collision_domain="interference", range_m=20.0, resource_units=units, scheduler=scheduler)  # type: ignore[arg-type]
    conflicts = conflicts_of(pos, cfg)
    assert all(len(c) == n - 1 for c in conflicts(links))
    assert allocate_shares(links, backlog, cfg, conflicts) == allocate_shares(links, backlog, cfg)
    weights = [max(backlog[i], 1.0) for i in range(n)]
    assert reuse_shares(weights, [[j for j in range(n) if j != i] for i in range(n)], units) == \
        one_domain_shares(weights, units)


# -- shares: feasibility ------------------------------------------------------------------------------------
@st.composite
def conflict_graphs(draw: st.DrawFn) -> tuple[list[float], list[list[int]], int]:
    n = draw(st.integers(1, 30))
    p = draw(st.sampled_from([0.05, 0.2, 0.5, 0.9]))
    rnd = draw(st.randoms(use_true_random=False))
    edges = {(i, j) for i in range(n) for j in range(i + 1, n) if rnd.random() < p}
    neighbours = [sorted({j for a, b in edges for j in (a, b) if i in (a, b)} - {i}) for i in range(n)]
    weights = draw(st.one_of(st.just([1.0] * n),
                             st.lists(st.sampled_from([1.0, 2.0, 1024.0, 7e6]), min_size=n, max_size=n)))
    units = draw(st.sampled_from([1, 2, 3, 5, 16, 64, 4096]))
    return weights, neighbours, units


@settings(max_examples=200, deadline=None)
@given(conflict_graphs(), st.randoms(use_true_random=False))
def test_no_two_conflicting_links_ever_share_a_unit(graph: tuple[list[float], list[list[int]], int],
                                                     rnd: random.Random) -> None:
    """The first-fit schedule gives every link its whole share, in any order, disjoint from its conflicts."""
    weights, neighbours, units = graph
    n = len(weights)
    shares = reuse_shares(weights, neighbours, units)
    assert all(0.0 < s <= 1.0 for s in shares)
    # never above a link's share in its own neighbourhood; with equal weights never below the one-domain
    # split of the whole mesh (with weights the one-domain split itself is not monotone: at least one unit
    # each below as many links as units, in proportion to the weights above)
    own = [one_domain_shares([weights[j] for j in sorted({i, *neighbours[i]})], units)
           [sorted({i, *neighbours[i]}).index(i)] for i in range(n)]
    assert all(s <= o for s, o in zip(shares, own, strict=True))
    if len(set(weights)) == 1:
        whole = one_domain_shares(weights, units)
        assert all(s >= w - 1e-15 for s, w in zip(shares, whole, strict=True))
    if n <= units:   # whole resource units, as in one domain
        assert all(abs(s * units - round(s * units)) < 1e-9 for s in shares)
    order = list(range(n))
    rnd.shuffle(order)
    where = {old: new for new, old in enumerate(order)}
    pieces = first_fit([shares[i] for i in order], [sorted(where[j] for j in neighbours[i]) for i in order])
    for new, old in enumerate(order):
        got = sum(b - a for a, b in pieces[new])
        assert got == pytest.approx(shares[old], abs=1e-12)
        assert all(0.0 <= a < b <= 1.0 for a, b in pieces[new])
        for j in neighbours[old]:
            for a, b in pieces[new]:
                for c, d in pieces[where[j]]:
                    assert b <= c or d <= a, (old, j)


def test_first_fit_refuses_shares_that_do_not_fit() -> None:
    with pytest.raises(ValueError, match="free"):
        first_fit([0.5, 0.6], [[1], [0]])
    assert first_fit([0.5, 0.5], [[1], [0]]) == [[(0.0, 0.5)], [(0.5, 1.0)]]
    assert first_fit([0.5, 0.5, 0.5], [[1], [0, 2], [1]]) == [[(0.0, 0.5)], [(0.5, 1.0)], [(0.0, 0.5)]]


def test_largest_remainder_is_what_one_domain_deals() -> None:
    assert one_domain_shares([1.0, 1.0, 1.0], 64) == [u / 64 for u in largest_remainder([1.0] * 3, 64)]
    assert one_domain_shares([1.0] * 5, 4) == [0.2] * 5


def test_a_scenario_asking_for_reuse_without_a_range_is_refused_by_key() -> None:
    with pytest.raises(ScenarioError, match=r"comms\.collision_domain: interference"):
        load_scenario("paper_case1", ["comms.link_model=tunnel", "comms.collision_domain=interference"])
    with pytest.raises(ScenarioError, match=r"comms\.interference_range_factor"):
        load_scenario("paper_case1", ["comms.interference_range_factor=0.5"])
    assert load_scenario("paper_case1").comms.collision_domain == "one"
