"""A transit leg over mapped floor: its route along flown tracks, where it ends, its cost in closed form."""

from __future__ import annotations

import math

import numpy as np
import pytest

from spherex_des.agents.relay_bases import front_team_size
from spherex_des.agents.reserve import wake_time_s
from spherex_des.cave.grid import CaveMap, GridGeometry
from spherex_des.cave.known import KnownMap
from spherex_des.cave.sensing import raycast_scan
from spherex_des.physics.hop import HopTrajectory, solve_hop
from spherex_des.planning.hop_planner import PlannerLimits
from spherex_des.planning.transit_leg import clear_end, leg_cost, transit_route

LIMITS = PlannerLimits(hop_range_m=3.0, min_hop_m=0.2, step_m=0.05, footprint_m=0.2, separation_m=0.3, tries=40,
                       robot_radius_m=0.15)
G0 = 9.80665
MOON_G = 1.62


def _known(wall_at_x: float | None = None) -> KnownMap:
    """A straight 20 m corridor 6 m wide (walls 0.15 m thick), scanned end to end; a rock spur if asked."""
    g = GridGeometry(0.05, (0.0, 0.0), (120, 400))
    occ = np.zeros(g.shape, dtype=bool)
    occ[:3, :] = occ[-3:, :] = True
    if wall_at_x is not None:   # a spur from the lower wall up to y = 3.5 m at x = wall_at_x
        col = int(wall_at_x / 0.05)
        occ[:70, col:col + 4] = True
    known = KnownMap(CaveMap(g, occ, np.where(occ, 0.0, 5.0).astype(np.float32), (0.5, 3.0)))
    for x in np.arange(1.0, 19.0, 1.0):
        raycast_scan(known, float(x), 3.0, 2.5)
        raycast_scan(known, float(x), 4.5, 2.5)
    return known


def test_the_route_goes_straight_to_the_farthest_point_of_the_way_in_hop_range() -> None:
    known = _known()
    way = [(1.0 + k, 3.0, 0.0) for k in range(12)]   # a trail of 1 m hops from x = 1 to 12
    route = transit_route(known, way, LIMITS)
    assert route == [(4.0, 3.0, 0.0), (7.0, 3.0, 0.0), (10.0, 3.0, 0.0), (12.0, 3.0, 0.0)]


def test_the_route_keeps_to_the_flown_track_round_rock() -> None:
    known = _known(wall_at_x=6.0)
    # the flown way goes round the spur's tip (y > 3.5 m); straight lines at y = 3 would cross it
    way = [(4.0, 3.0, 0.0), (5.0, 4.5, 0.0), (6.1, 4.6, 0.0), (7.5, 4.5, 0.0), (8.5, 3.0, 0.0)]
    route = transit_route(known, way, LIMITS)
    assert route[-1] == way[-1]
    here = way[0]
    for nxt in route:   # every step in hop range, none through the spur
        assert math.hypot(nxt[0] - here[0], nxt[1] - here[1]) <= LIMITS.hop_range_m
        here = nxt
    assert (8.5, 3.0, 0.0) in route and (5.0, 4.5, 0.0) not in route[1:]
    assert not any(p[1] == 3.0 and 5.5 < p[0] < 7.0 for p in route)


def test_a_leg_ends_at_the_last_spot_clear_of_the_robots_standing_at_its_end() -> None:
    known = _known()
    route = [(4.0, 3.0, 0.0), (7.0, 3.0, 0.0)]
    assert clear_end(known, route, (1.0, 3.0, 0.0), np.zeros((0, 3)), LIMITS) == route
    bodies = np.array([[7.0, 3.0, 0.0], [6.85, 3.0, 0.0]])
    end = clear_end(known, route, (1.0, 3.0, 0.0), bodies, LIMITS)
    assert end[0] == route[0] and len(end) == 2
    assert end[1][0] == pytest.approx(6.5) and end[1][1] == 3.0   # 0.25 m steps back: 6.75 is 0.1 m from 6.85
    every = np.array([[x, 3.0, 0.0] for x in np.arange(0.0, 8.0, 0.1)])
    assert clear_end(known, route, (1.0, 3.0, 0.0), every, LIMITS) == []


def _no_hop(a: tuple[float, float, float], b: tuple[float, float, float]) -> HopTrajectory:
    raise AssertionError("a level step is rolled")


def test_a_rolled_leg_costs_distance_over_speed_at_the_roll_power() -> None:
    route = [(4.0, 3.0, 0.0), (7.0, 7.0, 0.0), (10.0, 7.0, 0.01)]
    cost = leg_cost((1.0, 3.0, 0.0), route, 3.0, roll_speed_mps=0.05, roll_power_w=3.0, roll_max_step_m=0.02,
                    attitude_time_s=2.0, reaction_wheel_power_w=3.0, avionics_power_w=4.0, isp_s=350.0,
                    hop_of=_no_hop)
    length = 3.0 + 5.0 + 3.0
    assert cost.roll_m == pytest.approx(length, rel=1e-12)
    assert cost.duration_s == pytest.approx(length / 0.05, rel=1e-12) == cost.roll_s
    assert cost.roll_wh == pytest.approx(3.0 * length / 0.05 / 3600.0, rel=1e-12)
    assert cost.energy_wh == cost.roll_wh
    assert cost.hops == 0 and cost.propellant_kg == 0.0 and cost.flight_s == 0.0 and cost.attitude_s == 0.0


def test_a_step_over_a_floor_step_is_hopped_its_propellant_by_the_rocket_equation() -> None:
    route = [(4.0, 3.0, 0.0), (7.0, 3.0, 0.5), (10.0, 3.0, 0.5)]   # a 0.5 m step up, then level

    def hop_of(a: tuple[float, float, float], b: tuple[float, float, float]) -> HopTrajectory:
        return solve_hop(math.hypot(b[0] - a[0], b[1] - a[1]), a[2], b[2], MOON_G)

    cost = leg_cost((1.0, 3.0, 0.0), route, 3.2, roll_speed_mps=0.05, roll_power_w=3.0, roll_max_step_m=0.02,
                    attitude_time_s=2.0, reaction_wheel_power_w=3.0, avionics_power_w=4.0, isp_s=350.0,
                    hop_of=hop_of)
    traj = solve_hop(3.0, 0.0, 0.5, MOON_G)
    m1 = 3.2 * math.exp(-traj.launch_speed_mps / (350.0 * G0))
    m2 = m1 * math.exp(-traj.landing_speed_mps / (350.0 * G0))
    assert cost.hops == 1 and cost.hop_m == pytest.approx(3.0)
    assert cost.propellant_kg == pytest.approx(3.2 - m2, rel=1e-9)
    assert cost.roll_m == pytest.approx(6.0) and cost.roll_s == pytest.approx(120.0)
    assert cost.duration_s == pytest.approx(120.0 + 2.0 + traj.flight_time_s, rel=1e-12)
    assert cost.wheels_wh == pytest.approx(3.0 * 2.0 / 3600.0)
    assert cost.avionics_wh == pytest.approx(4.0 * traj.flight_time_s / 3600.0)


@pytest.mark.parametrize(("parked", "called", "interval", "expected"), [
    (0.0, 1.0, 600.0, (600.0, 1)),
    (100.0, 100.0, 600.0, (700.0, 1)),     # a call at the parking instant waits a whole period
    (100.0, 1300.0, 600.0, (1300.0, 2)),   # a call at a wake-up is heard at once
    (100.0, 1300.5, 600.0, (1900.0, 3)),
])
def test_a_parked_robot_hears_a_call_at_its_next_wake_up(parked: float, called: float, interval: float,
                                                         expected: tuple[float, int]) -> None:
    assert wake_time_s(parked, called, interval) == expected


def test_the_front_team_spans_one_spacing_plus_an_explorer_and_a_spare() -> None:
    assert front_team_size(0, "distance", 300.0, 12, 20.0) == 17
    assert front_team_size(0, "distance", 150.0, 12, 20.0) == 10
    assert front_team_size(0, "hops", 300.0, 12, 20.0) == 14
    assert front_team_size(5, "distance", 300.0, 12, 20.0) == 5
