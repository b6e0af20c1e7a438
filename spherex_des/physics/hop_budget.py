"""How far repeated equal hops carry a robot before its propellant is spent (paper Fig. 3)."""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any

from spherex_des.physics.hop import solve_hop
from spherex_des.physics.propulsion import fly_equal_hops, max_equal_hops_closed_form


@dataclass(frozen=True)
class HopBudget:
    """Outcome of hopping a fixed distance over and over on level ground.

    Attributes
    ----------
    hops : int
        Whole hops flown before the next would break the reserve.
    total_distance_m : float
        ``hops * distance``, m.
    delta_v_per_hop_mps : float
        Delta-v of one hop (launch + landing), m/s.
    delta_v_total_mps : float
        ``hops * delta_v_per_hop``, m/s.
    flight_time_s : float
        Flight time of one hop, s.
    apex_m : float
        Peak height of one hop above the floor, m.
    """

    hops: int
    total_distance_m: float
    delta_v_per_hop_mps: float
    delta_v_total_mps: float
    flight_time_s: float
    apex_m: float

    def as_dict(self) -> dict[str, Any]:
        """The budget as a plain dict (the ``--json`` keys)."""
        return asdict(self)


def hop_budget(distance_m: float, g_mps2: float, *, wet_mass_kg: float = 3.0, propellant_kg: float = 1.0,
               isp_s: float = 350.0, reserve_kg: float = 0.0, ceiling_m: float | None = None,
               clearance_m: float = 0.4) -> HopBudget:
    """Hop ``distance_m`` repeatedly on level ground until the propellant is spent.

    Each hop is the fuel-optimal one (45 degrees unless ``ceiling_m`` forces it flatter); every
    impulse burns propellant at the robot's current mass.

    Parameters
    ----------
    distance_m : float
        Distance of each hop, m (> 0).
    g_mps2 : float
        Gravity, m/s^2.
    wet_mass_kg, propellant_kg, reserve_kg : float
        Launch mass, propellant loaded, propellant to keep, kg.
    isp_s : float
        Specific impulse, s.
    ceiling_m : float, optional
        Ceiling height above the floor, m.
    clearance_m : float
        Robot height plus margin kept below the ceiling, m.

    Raises
    ------
    InfeasibleHopError
        When the ceiling allows no hop of this distance.
    """
    traj = solve_hop(distance_m, 0.0, 0.0, g_mps2, ceiling_z_m=ceiling_m, clearance_m=clearance_m)
    hops, _left = fly_equal_hops(wet_mass_kg, propellant_kg, isp_s,
                                 (traj.launch_speed_mps, traj.landing_speed_mps), reserve_kg)
    return HopBudget(hops, hops * float(distance_m), traj.delta_v_mps, hops * traj.delta_v_mps, traj.flight_time_s,
                     traj.apex_m)


def hops_real(distance_m: float, g_mps2: float, *, wet_mass_kg: float = 3.0, propellant_kg: float = 1.0,
              isp_s: float = 350.0, reserve_kg: float = 0.0) -> float:
    """Closed-form (real-valued) hop count of the unconstrained level hop, for comparison with the paper."""
    traj = solve_hop(distance_m, 0.0, 0.0, g_mps2)
    return max_equal_hops_closed_form(wet_mass_kg, propellant_kg, isp_s, traj.delta_v_mps, reserve_kg)
