"""``robots``: the exploring SphereX robots (Base 0 and Base 1 are not counted)."""

from __future__ import annotations

from spherex_des.scenario.base import StrictModel, field


class Robots(StrictModel):
    """The team of hopping robots and what each carries."""

    count: int = field(15, "Number of exploring robots (the two bases are extra)", ge=1, le=5000)
    wet_mass_kg: float = field(3.0, "Robot mass at launch, propellant included", "kg", gt=0.0, le=100.0)
    propellant_kg: float = field(1.0, "Propellant loaded at launch", "kg", ge=0.0)
    propellant_reserve_kg: float = field(0.0, "A hop that would leave less than this is not started", "kg",
                                         ge=0.0)
    isp_s: float = field(350.0, "Specific impulse of the thrusters", "s", gt=0.0, le=10_000.0)
    radius_m: float = field(0.15, "Robot radius (30 cm sphere)", "m", gt=0.0, le=10.0)
    hop_range_m: float = field(7.0, "Longest hop the planner may command", "m", gt=0.0)
    vision_radius_m: float = field(2.0, "Sensing radius of the lidar/stereo scan", "m", gt=0.0)
    scan_duration_s: float = field(20.0, "Time one scan takes", "s", ge=0.0)
    plan_duration_s: float = field(1.0, "Computation time to plan one hop", "s", ge=0.0)
    battery_wh: float = field(100.0, "Battery energy at launch (0.2 kg of Li-SOCl2 at 500 Wh/kg)", "Wh",
                              gt=0.0)
    avionics_power_w: float = field(4.0, "Electrical power drawn while hopping (GNC, wheels, valves)", "W",
                                    ge=0.0)
    scan_power_w: float = field(6.0, "Electrical power drawn while scanning (lidar, camera, strobes)", "W",
                                ge=0.0)
    radio_tx_power_w: float = field(1.5, "Electrical power drawn while transmitting", "W", ge=0.0)
    start_spacing_m: float = field(0.4, "Spacing of the robots' start grid around Base 1", "m", gt=0.0)
