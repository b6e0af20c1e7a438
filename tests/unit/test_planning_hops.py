"""The Table III hop planner: safety of every landing, the link rule, the ceiling rule."""

from __future__ import annotations

import itertools

import networkx as nx
import numpy as np

from spherex_des.cave.grid import FREE, CaveMap, GridGeometry, paint_circles
from spherex_des.cave.known import KnownMap
from spherex_des.cave.sensing import raycast_scan
from spherex_des.planning.connectivity import LinkCheck, disk_model
from spherex_des.planning.hop_planner import PlannerLimits, footprint_free, plan_hop

LIMITS = PlannerLimits(hop_range_m=3.0, min_hop_m=0.2, step_m=0.05, footprint_m=0.2, separation_m=0.3, tries=40,
                       robot_radius_m=0.15)


def _cave(ceiling_m: float = 5.0) -> CaveMap:
    g = GridGeometry(0.05, (0.0, 0.0), (120, 400))
    occ = np.zeros(g.shape, dtype=bool)
    occ[:3, :] = occ[-3:, :] = True
    paint_circles(occ, g, [(5.0, 3.0, 0.8), (9.0, 2.0, 0.5), (14.0, 4.0, 0.7)])
    return CaveMap(g, occ, np.where(occ, 0.0, ceiling_m).astype(np.float32), (0.5, 3.0))


def test_landings_are_in_explored_free_space_and_clear_of_rock() -> None:
    cave = _cave()
    for seed in range(12):
        rng = np.random.default_rng(seed)
        known = KnownMap(cave)
        pos = np.array([1.0, 3.0, 0.0])
        raycast_scan(known, pos[0], pos[1], 2.0)
        for _ in range(15):
            plan = plan_hop(known, pos, np.zeros((0, 3)), None, np.zeros((0, 3)), LIMITS, disk_model(5.0), rng)
            if isinstance(plan, str):
                break
            target = np.array(plan.target_xy_m)
            assert plan.distance_m <= LIMITS.hop_range_m + 1e-9
            assert abs(np.hypot(*(target - pos[:2])) - plan.distance_m) < 1e-9
            assert footprint_free(known, target[None, :], LIMITS.footprint_m)[0]
            assert not cave.is_rock(*target)
            # the straight track flown lies on explored free floor
            for f in np.linspace(0, 1, 200):
                r, c = cave.geometry.cell_of(*(pos[:2] + f * (target - pos[:2])))
                assert known.state[r, c] == FREE
            pos = np.array([target[0], target[1], 0.0])
            raycast_scan(known, pos[0], pos[1], 2.0)


def _brute_connected_ok(fixed: np.ndarray, cur: np.ndarray, cand: np.ndarray, rng_m: float,
                        anchor: int | None) -> bool:
    def graph(mover: np.ndarray) -> nx.Graph:
        pts = np.vstack([fixed, mover[None, :]])
        g = nx.Graph()
        g.add_nodes_from(range(len(pts)))
        for i, j in itertools.combinations(range(len(pts)), 2):
            if np.linalg.norm(pts[i] - pts[j]) <= rng_m:
                g.add_edge(i, j)
        return g

    before, after = graph(cur), graph(cand)
    if anchor is None:
        return nx.number_connected_components(after) <= nx.number_connected_components(before)
    mover = len(fixed)
    reach_before = nx.node_connected_component(before, anchor)
    if mover not in reach_before:
        others = set(reach_before)
        return others <= nx.node_connected_component(after, anchor)
    return reach_before <= nx.node_connected_component(after, anchor)


def test_link_check_agrees_with_networkx() -> None:
    rng = np.random.default_rng(5)
    for trial in range(150):
        n = int(rng.integers(1, 7))
        fixed = np.column_stack([rng.uniform(0, 12, n), rng.uniform(0, 4, n), np.zeros(n)])
        cur = np.array([rng.uniform(0, 12), rng.uniform(0, 4), 0.0])
        cand = np.column_stack([rng.uniform(0, 12, 20), rng.uniform(0, 4, 20), np.zeros(20)])
        for anchor in (None, 0):
            got = LinkCheck(fixed, cur, disk_model(4.0), anchor).allows(cand)
            want = [_brute_connected_ok(fixed, cur, c, 4.0, anchor) for c in cand]
            assert got.tolist() == want, (trial, anchor)


def test_connected_mode_never_cuts_the_base() -> None:
    cave = _cave()
    known = KnownMap(cave)
    for x in np.arange(0.5, 20.0, 1.0):
        raycast_scan(known, x, 3.0, 3.0)
    base = np.array([0.5, 3.0, 0.0])
    relay = np.array([4.0, 3.5, 0.0])
    for seed in range(20):
        mover = np.array([7.5, 3.5, 0.0])
        plan = plan_hop(known, mover, np.vstack([base, relay]), 0, relay[None, :], LIMITS, disk_model(5.0),
                        np.random.default_rng(seed))
        if isinstance(plan, str):
            continue
        t = np.array(plan.target_xy_m)
        assert np.hypot(*(t - relay[:2])) <= 5.0 + 1e-9


def test_low_ceiling_shortens_the_hop() -> None:
    # apex of a 45-degree hop is d/4: with a 0.65 m ceiling and a 0.15 m radius, d <= 2 m
    cave = _cave(ceiling_m=0.65)
    known = KnownMap(cave)
    for x in np.arange(0.5, 20.0, 1.0):
        raycast_scan(known, x, 3.0, 3.0)
    limits = PlannerLimits(hop_range_m=6.0, min_hop_m=0.2, step_m=0.05, footprint_m=0.2, separation_m=0.3,
                           tries=40, robot_radius_m=0.15)
    longest = 0.0
    for seed in range(20):
        plan = plan_hop(known, np.array([1.0, 3.0, 0.0]), np.zeros((0, 3)), None, np.zeros((0, 3)), limits,
                        disk_model(5.0), np.random.default_rng(seed))
        if not isinstance(plan, str):
            longest = max(longest, plan.distance_m)
    assert 1.5 < longest <= 2.0 + 1e-9
