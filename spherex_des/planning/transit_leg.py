"""A transit leg over mapped floor: the route along the team's flown tracks and what it costs (pure, no simpy).

A robot called forward from the reserve (``relays.bases.strategy: reserve``) goes to the front in one leg.
The way is a chain of landing points each joined to the previous by a track some robot of the team has flown
(the caller finds it in its graph of flown tracks); :func:`transit_route` shortens it: from each point it
goes straight to the farthest point of the way within one hop range whose track is explored free floor
under the ceiling.  :func:`leg_cost` prices
the route step by step: a step whose floor height changes by no more than ``roll_max_step_m`` is rolled (time
``d / v``, energy ``P_roll d / v``); any other is hopped (the attitude manoeuvre, then the flight of the
trajectory the caller solves, its two impulses burned at the mass the previous hops left).  Both are closed
forms the tests check by hand.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from spherex_des.cave.known import KnownMap
from spherex_des.physics.hop import HopTrajectory
from spherex_des.physics.propulsion import propellant_for_impulses
from spherex_des.planning.hop_planner import PlannerLimits, footprint_free, track_clear

__all__ = ["LegCost", "clear_end", "leg_cost", "transit_route"]

XYZ = tuple[float, float, float]


def transit_route(known: KnownMap, path_xyz: Sequence[XYZ], limits: PlannerLimits) -> list[XYZ]:
    """The steps of a transit leg along ``path_xyz`` (m; the start first), shortened where the floor allows.

    Parameters
    ----------
    known : KnownMap
        The team's known map (a shortcut's track must be explored free floor under the ceiling).
    path_xyz : sequence of tuple of float
        The way to go: where the robot stands, then landing points each joined to the previous by a track a
        robot of the team has flown (so always clear), m.
    limits : PlannerLimits
        Hop range (the longest step), footprint and ceiling rules.

    Returns
    -------
    list of tuple of float
        The steps' end points (the start excluded, the path's end last): from each point the farthest point
        of the path within one hop range whose straight track is clear (:func:`track_clear`), else the next.
    """
    pts = [tuple(float(c) for c in p) for p in path_xyz]
    route: list[XYZ] = []
    i = 0
    while i < len(pts) - 1:
        here = np.asarray(pts[i][:2], dtype=float)
        nxt = i + 1
        for j in range(len(pts) - 1, i + 1, -1):   # the farthest first
            if math.hypot(pts[j][0] - pts[i][0], pts[j][1] - pts[i][1]) > limits.hop_range_m:
                continue
            if track_clear(known, here, np.asarray(pts[j][:2], dtype=float), limits):
                nxt = j
                break
        route.append((pts[nxt][0], pts[nxt][1], pts[nxt][2]))
        i = nxt
    return route


def clear_end(known: KnownMap, route: Sequence[XYZ], start_xyz: XYZ, bodies_xyz: npt.NDArray[np.float64],
              limits: PlannerLimits, step_m: float = 0.25) -> list[XYZ]:
    """``route`` ended at the last spot along it clear of the other robots, m (empty: none clear).

    The route is walked back from its end in steps of ``step_m`` (m) along its straight legs (which are
    explored free floor); the first spot ``separation_m`` from every body (``bodies_xyz``, m) with a free
    footprint ends it (the steps before pass the robots standing on the way: a 30 cm sphere rolls past another
    in a tube metres wide).
    """
    bodies = np.asarray(bodies_xyz, dtype=float).reshape(-1, 3)

    def clear(x: float, y: float) -> bool:
        if len(bodies) and bool((np.hypot(bodies[:, 0] - x, bodies[:, 1] - y) < limits.separation_m).any()):
            return False
        return bool(footprint_free(known, np.asarray([[x, y]], dtype=float), limits.footprint_m)[0])

    pts = [start_xyz, *route]
    for k in range(len(pts) - 1, 0, -1):
        a, b = pts[k - 1], pts[k]
        length = math.hypot(b[0] - a[0], b[1] - a[1])
        n = max(1, math.floor(length / step_m))
        for i in range(n):   # from b back towards a (a itself is the previous leg's end)
            f = 1.0 - i * step_m / length if length > 0.0 else 1.0
            x, y = a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1])
            if clear(x, y):
                end = b if i == 0 else (x, y, a[2] + f * (b[2] - a[2]))
                return [*route[:k - 1], end]
    return []


@dataclass(frozen=True)
class LegCost:
    """What a transit leg costs.

    Attributes
    ----------
    duration_s : float
        Time of the whole leg, s (rolls, attitude manoeuvres and flights, back to back).
    roll_m, roll_s : float
        Distance rolled (m) and time rolling (s).
    hops : int
        Steps hopped.
    hop_m, flight_s, attitude_s : float
        Distance hopped (m), time in flight (s), time turning before the hops (s).
    propellant_kg : float
        Propellant burnt by the hops, kg.
    roll_wh, wheels_wh, avionics_wh : float
        Battery energy of the rolls, the reaction wheels and the avionics in flight, Wh.
    """

    duration_s: float
    roll_m: float
    roll_s: float
    hops: int
    hop_m: float
    flight_s: float
    attitude_s: float
    propellant_kg: float
    roll_wh: float
    wheels_wh: float
    avionics_wh: float

    @property
    def energy_wh(self) -> float:
        """Battery energy of the leg, Wh (the survival draw over its duration is the battery's own)."""
        return self.roll_wh + self.wheels_wh + self.avionics_wh


def leg_cost(start_xyz: XYZ, route: Sequence[XYZ], mass_kg: float, *, roll_speed_mps: float, roll_power_w: float,
             roll_max_step_m: float, attitude_time_s: float, reaction_wheel_power_w: float, avionics_power_w: float,
             isp_s: float, hop_of: Callable[[XYZ, XYZ], HopTrajectory]) -> LegCost:
    """The cost of flying ``route`` from ``start_xyz`` (m) at ``mass_kg`` (kg), step by step.

    A step whose floor height changes by at most ``roll_max_step_m`` (m) is rolled at ``roll_speed_mps``
    (m/s) drawing ``roll_power_w`` (W); any other is hopped: ``attitude_time_s`` (s) at
    ``reaction_wheel_power_w`` (W), then the trajectory ``hop_of(from, to)`` (raises
    :class:`~spherex_des.physics.hop.InfeasibleHopError` if none) at ``avionics_power_w`` (W) for its flight,
    its launch and landing impulses burned at the mass left (``isp_s``, s).
    """
    roll_m = roll_s = hop_m = flight_s = attitude_s = burnt = 0.0
    hops = 0
    here = start_xyz
    mass = mass_kg
    for nxt in route:
        d = math.hypot(nxt[0] - here[0], nxt[1] - here[1])
        if abs(nxt[2] - here[2]) <= roll_max_step_m:
            roll_m += d
            roll_s += d / roll_speed_mps
        else:
            traj = hop_of(here, nxt)
            burn = propellant_for_impulses(mass, (traj.launch_speed_mps, traj.landing_speed_mps), isp_s)
            mass -= burn
            burnt += burn
            hops += 1
            hop_m += traj.distance_m
            flight_s += traj.flight_time_s
            attitude_s += attitude_time_s
        here = nxt
    return LegCost(duration_s=roll_s + attitude_s + flight_s, roll_m=roll_m, roll_s=roll_s, hops=hops, hop_m=hop_m,
                   flight_s=flight_s, attitude_s=attitude_s, propellant_kg=burnt,
                   roll_wh=roll_power_w * roll_s / 3600.0, wheels_wh=reaction_wheel_power_w * attitude_s / 3600.0,
                   avionics_wh=avionics_power_w * flight_s / 3600.0)
