"""Sun elevation over the mission and when it lights the entrance mirror.

The elevation follows a piecewise-linear schedule of ``(t_s, elevation_deg)`` points (held constant
before the first and after the last point, or repeated with a period).  The entrance mirror stands on
the pit floor below the centre of a skylight of radius ``R`` whose rim is ``D`` above the floor; a
mirror mounted ``h`` above the floor sees the Sun over the rim when

    elevation >= atan((D - h) / R)

(the ray from the mirror to the Sun grazes the rim at horizontal distance ``R``).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence

Schedule = Sequence[tuple[float, float]]


def min_elevation_deg(rim_height_m: float, skylight_radius_m: float, mount_height_m: float = 0.0) -> float:
    """Lowest sun elevation that lights a mirror at the centre of the pit floor, degrees."""
    rise = max(0.0, rim_height_m - mount_height_m)
    return math.degrees(math.atan2(rise, skylight_radius_m))


def _fold(schedule: Schedule, t_s: float, period_s: float) -> float:
    if period_s > 0.0:
        return schedule[0][0] + math.fmod(t_s - schedule[0][0], period_s) % period_s
    return t_s


def elevation_deg(schedule: Schedule, t_s: float, period_s: float = 0.0) -> float:
    """Sun elevation at time ``t_s`` (s), degrees; ``period_s > 0`` repeats the schedule."""
    if not schedule:
        raise ValueError("empty sun schedule")
    t = _fold(schedule, t_s, period_s)
    if period_s > 0.0 and t > schedule[-1][0]:
        # between the last point and the first point of the next period: interpolate across the wrap
        t0, e0 = schedule[-1]
        t1, e1 = schedule[0][0] + period_s, schedule[0][1]
        return e0 + (e1 - e0) * (t - t0) / (t1 - t0) if t1 > t0 else e0
    if t <= schedule[0][0]:
        return schedule[0][1]
    for (t0, e0), (t1, e1) in itertools.pairwise(schedule):
        if t <= t1:
            return e0 + (e1 - e0) * (t - t0) / (t1 - t0) if t1 > t0 else e1
    return schedule[-1][1]


def _segments(schedule: Schedule, t_end_s: float, period_s: float) -> list[tuple[float, float, float, float]]:
    """Linear pieces ``(t0, e0, t1, e1)`` covering ``[0, t_end_s]``."""
    pts = list(schedule)
    if period_s > 0.0:
        # one period is the points plus the wrap back to the first point, repeated from the first point's time
        cyc = [*pts, (pts[0][0] + period_s, pts[0][1])]
        piece = [(a[0], a[1], b[0], b[1]) for a, b in itertools.pairwise(cyc)]
        out: list[tuple[float, float, float, float]] = []
        if pts[0][0] > 0.0:
            out.append((0.0, elevation_deg(pts, 0.0, period_s), pts[0][0], pts[0][1]))
        base = 0.0
        while pts[0][0] + base <= t_end_s:
            out.extend((t0 + base, e0, t1 + base, e1) for t0, e0, t1, e1 in piece)
            base += period_s
        return out
    out = [(0.0, pts[0][1], pts[0][0], pts[0][1])] if pts[0][0] > 0.0 else []
    out.extend((a[0], a[1], b[0], b[1]) for a, b in itertools.pairwise(pts))
    last_t = pts[-1][0]
    if last_t < t_end_s:
        out.append((last_t, pts[-1][1], t_end_s, pts[-1][1]))
    return out


def lit_changes(schedule: Schedule, min_elevation: float, t_end_s: float, period_s: float = 0.0,
                ) -> list[tuple[float, bool]]:
    """Times at which the entrance mirror becomes lit or dark, in ``[0, t_end_s]`` (s).

    The first entry is always ``(0.0, lit at t=0)``; then one entry per crossing of ``min_elevation``
    (degrees), found exactly on each linear piece.  Lit means ``elevation >= min_elevation``.
    """
    state = elevation_deg(schedule, 0.0, period_s) >= min_elevation
    out = [(0.0, state)]
    for t0, e0, t1, e1 in _segments(schedule, t_end_s, period_s):
        if t1 <= 0.0 or t0 > t_end_s or t1 <= t0:
            continue
        lit_end = e1 >= min_elevation
        if lit_end == state:
            continue
        # the crossing lies inside this piece (e0 and e1 on different sides)
        tc = t0 + (min_elevation - e0) * (t1 - t0) / (e1 - e0) if e1 != e0 else t0
        tc = max(tc, t0, 0.0)
        if tc > t_end_s:
            break
        state = lit_end
        if tc == out[-1][0]:
            out[-1] = (tc, state)
        else:
            out.append((tc, state))
    return out
