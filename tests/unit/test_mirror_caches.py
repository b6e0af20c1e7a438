"""The trail's cached sight answers against the uncached ray casts they replace."""

from __future__ import annotations

import numpy as np

from spherex_des.agents.mirrors import MirrorTrail
from spherex_des.relays.sight import visible_from
from tests.unit.test_mirror_trail import FakeRobot, laser_cfg, lay_two, make


def reach_reference(trail: MirrorTrail, points: np.ndarray) -> list[bool]:
    """Every mirror within reach ray-cast afresh (the loop before the sight cache)."""
    eyes = np.asarray(points, dtype=float).copy()
    eyes[:, 2] = trail.cfg.mount_height_m
    out = np.zeros(len(eyes), dtype=bool)
    for m in trail.mirrors:
        site = np.asarray(m.xyz, dtype=float)
        near = ~out & (np.linalg.norm(eyes - site[None, :], axis=1) <= trail.cfg.optical_range_m)
        if near.any():
            idx = np.flatnonzero(near)
            out[idx[visible_from(trail.cave, site, eyes[idx])]] = True
    return out.tolist()


def test_cached_reach_and_links_follow_the_trail() -> None:
    env, _log, trail = make(laser_cfg(optical_range_m=3.5))
    rng = np.random.default_rng(6)
    pts = np.column_stack([rng.uniform(0, 12, (60, 2)), np.zeros(60)])
    before = trail.optical_reach(pts).tolist()
    assert before == reach_reference(trail, pts)
    assert trail.optical_reach(pts).tolist() == before  # from the cache
    lay_two(env, trail, FakeRobot(1, (5.5, 1.5, 0.0)), FakeRobot(2, (8.5, 1.5, 0.0)))
    after = trail.optical_reach(pts).tolist()
    assert after == reach_reference(trail, pts)  # new mirrors: the old answers are kept, the new ones cast
    assert sum(after) > sum(before)
    positions = {i: (float(p[0]), float(p[1]), 0.0) for i, p in enumerate(pts)}
    links = trail.optical_links(positions)
    assert [ln.a for ln in links] == [i for i, ok in enumerate(after) if ok]
    assert trail.optical_links(positions) == links  # from the cache
    moved = dict(positions)
    moved[0] = (6.0, 1.5, 0.0)  # next to the first periscope site
    again = trail.optical_links(moved)
    trail._links.clear()
    trail._reach.clear()
    assert trail.optical_links(moved) == again  # a cached and a fresh answer agree after a move
    assert again[0].a == 0
