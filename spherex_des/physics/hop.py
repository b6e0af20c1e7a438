"""Ballistic hop between two points at rest on a flat floor (paper §IV-A).

A hop of horizontal distance ``d`` with transfer time ``tau`` needs the launch velocity
``v0 = (dx/tau, dy/tau, g*tau/2)``; a pinpoint soft landing needs a second impulse of the same
size, so the total delta-v is ``2*|v0|``.  Minimising ``|v0|`` over ``tau`` gives the 45-degree
hop ``tau = sqrt(2 d / g)``, ``|v0| = sqrt(g d)`` and apex height ``g tau^2 / 8 = d / 4``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class HopTrajectory:
    """A planned ballistic hop.

    Attributes
    ----------
    distance_m : float
        Horizontal distance, m.
    flight_time_s : float
        Transfer time ``tau``, s.
    launch_speed_mps : float
        Launch impulse ``|v0|``, m/s.
    landing_speed_mps : float
        Landing impulse ``|vf|``, m/s.
    apex_m : float
        Peak height above the launch point, m.
    """

    distance_m: float
    flight_time_s: float
    launch_speed_mps: float
    landing_speed_mps: float
    apex_m: float

    @property
    def delta_v_mps(self) -> float:
        """Total delta-v of both impulses, m/s."""
        return self.launch_speed_mps + self.landing_speed_mps


def launch_velocity(dx_m: float, dy_m: float, tau_s: float, g_mps2: float) -> tuple[float, float, float]:
    """Launch velocity ``(vx, vy, vz)`` for a level hop of ``(dx, dy)`` in time ``tau`` (paper eq. 1), m/s."""
    return dx_m / tau_s, dy_m / tau_s, g_mps2 * tau_s / 2.0


def optimal_level_hop(distance_m: float, g_mps2: float) -> HopTrajectory:
    """The fuel-optimal (45-degree) hop of ``distance_m`` on level ground under gravity ``g_mps2``.

    Parameters
    ----------
    distance_m : float
        Horizontal distance, m (> 0).
    g_mps2 : float
        Gravity, m/s^2 (> 0).
    """
    if distance_m <= 0.0 or g_mps2 <= 0.0:
        raise ValueError("distance and gravity must be positive")
    tau = math.sqrt(2.0 * distance_m / g_mps2)
    speed = math.sqrt(g_mps2 * distance_m)
    return HopTrajectory(distance_m, tau, speed, speed, g_mps2 * tau * tau / 8.0)
