"""A released robot's way forward: the deepest free waypoint in reach, else a hop between taken ones."""

from __future__ import annotations

import numpy as np
import pytest

from spherex_des.planning.transit import transit_hop
from tests.unit.test_trail_return import LIMITS, NOBODY, _known  # the same scanned 20 x 6 m corridor

WAYPOINTS = np.asarray([(2.0, 3.0, 0.0), (4.0, 3.2, 0.0), (5.5, 2.8, 0.0), (6.9, 3.0, 0.0), (7.5, 3.0, 0.0)])


def test_the_deepest_free_waypoint_in_reach_is_taken() -> None:
    plan = transit_hop(_known(), (4.0, 3.0, 0.0), WAYPOINTS, NOBODY, LIMITS)
    assert not isinstance(plan, str)
    assert plan.target_xy_m == (6.9, 3.0) and plan.distance_m == pytest.approx(2.9, rel=1e-12)  # 7.5: beyond 3 m


def test_a_taken_waypoint_is_passed_over_for_the_next_deepest() -> None:
    plan = transit_hop(_known(), (4.0, 3.0, 0.0), WAYPOINTS, np.asarray([[6.95, 3.05, 0.0]]), LIMITS)
    assert not isinstance(plan, str) and plan.target_xy_m == (5.5, 2.8)


def test_with_every_waypoint_taken_it_lands_between_them_and_never_goes_back() -> None:
    bodies = np.asarray([[p[0], p[1], 0.0] for p in WAYPOINTS if p[0] > 4.0])
    plan = transit_hop(_known(), (4.0, 3.0, 0.0), WAYPOINTS, bodies, LIMITS)
    assert not isinstance(plan, str)
    x, y = plan.target_xy_m
    assert 4.0 < x <= 7.0 and (np.hypot(bodies[:, 0] - x, bodies[:, 1] - y) >= LIMITS.separation_m).all()
    # nothing ahead: no hop (waypoints behind are never taken)
    assert transit_hop(_known(), (8.0, 3.0, 0.0), WAYPOINTS, NOBODY, LIMITS) == "no transit hop"
