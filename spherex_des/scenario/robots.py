"""``robots``: the exploring SphereX robots (Base 0 and Base 1 are not counted)."""

from __future__ import annotations

from typing import Literal

from pydantic import model_validator

from spherex_des.physics.energy import LI_ION_WH_PER_KG, LI_SOCL2_WH_PER_KG, battery_capacity_wh
from spherex_des.scenario.base import StrictModel, field


class Robots(StrictModel):
    """The team of hopping robots and what each carries."""

    count: int = field(15, "Number of exploring robots (the two bases are extra)", ge=1, le=5000,
                       source="paper §VI.C, Fig. 8: 15 robots",
                       bounds="5000: far beyond any team a lander carries")
    wet_mass_kg: float = field(3.0, "Robot mass at launch, propellant included", "kg", gt=0.0, le=100.0,
                               source="paper abstract: a 3 kg robot",
                               bounds="100 kg: a SphereX is 3 kg (paper abstract)")
    propellant_kg: float = field(1.0, "Propellant loaded at launch", "kg", ge=0.0,
                                 source="paper §IV.B: 1 kg of propellant",
                                 le=100.0, bounds="the wet_mass_kg limit")
    propellant_reserve_kg: float = field(0.0, "A hop that would leave less than this is not started", "kg",
                                         ge=0.0, source="assumed: none, as the hop counts of paper §IV.B, Fig. 3",
                                         le=100.0, bounds="the wet_mass_kg limit")
    isp_s: float = field(350.0, "Specific impulse of the thrusters", "s", gt=0.0, le=10_000.0,
                         source="paper §IV.B: Isp 350 s",
                         bounds="10000 s: ion engines; chemical thrusters reach about 450 s")
    radius_m: float = field(0.15, "Robot radius (30 cm sphere)", "m", gt=0.0, le=10.0,
                            source="paper abstract: 30 cm diameter", bounds="a 20 m sphere is no SphereX")
    hop_range_m: float = field(7.0, "Longest hop the planner may command", "m", gt=0.0, le=1e4,
                               source="paper §VI.C: hopping range of 7 units",
                               bounds="10 km: a lunar hop that long needs 127 m/s at launch")
    vision_radius_m: float = field(2.0, "Sensing radius of the lidar/stereo scan", "m", gt=0.0, le=1e3,
                                   source="paper §VI.C: vision radius of 2 units",
                                   bounds="1 km: beyond any lidar a 3 kg robot carries")
    scan_duration_s: float = field(20.0, "Time one scan takes", "s", ge=0.0,
                                   source="assumed: a servo sweeps the 2-D lidar (paper §VI.A) round",
                                   le=86400.0, bounds="a scan longer than an Earth day is no scan")
    plan_duration_s: float = field(1.0, "Computation time to plan one hop", "s", ge=0.0,
                                   source="assumed: a smartphone-class SoC plans a hop in ~1 s",
                                   le=86400.0, bounds="a plan longer than an Earth day is no plan")
    battery_kind: Literal["primary", "rechargeable"] = field(
        "primary", "primary: Li-SOCl2 cells, never recharged; rechargeable: a pack that beamed power can refill",
        source="paper §III: lithium thionyl chloride cells")
    battery_mass_kg: float = field(0.2, "Mass of the battery cells", "kg", gt=0.0, le=100.0,
                                   source="assumed: 100 Wh (at 500 Wh/kg) runs a few W for a day",
                                   bounds="the wet_mass_kg limit")
    battery_specific_energy_wh_per_kg: float | None = field(
        None, "Specific energy of the cells; default by battery_kind: 500 for primary Li-SOCl2 cells, 250 for "
        "rechargeable Li-ion", "Wh/kg", gt=0.0, le=10_000.0,
        source="paper §III: Li-SOCl2 500 Wh/kg (Li-ion 250 assumed)",
        bounds="10 kWh/kg: 20 times the best cells")
    battery_wh: float | None = field(None, "Battery energy at launch; default battery_mass_kg times the specific "
                                     "energy (0.2 kg x 500 Wh/kg = 100 Wh)", "Wh", gt=0.0,
                                     source="assumed: derived, mass x specific energy",
                                     le=1e6, bounds="1 MWh: the battery mass and specific energy limits")
    avionics_power_w: float = field(4.0, "Electrical power drawn while hopping (GNC, wheels, valves)", "W",
                                    ge=0.0, source="assumed: IMU, GNC board and valve drivers",
                                    le=1e4, bounds="10 kW: beyond the bus of any 100 kg robot")
    scan_power_w: float = field(6.0, "Electrical power of the lidar and turret for the whole scan", "W",
                                ge=0.0, source="assumed: a small 2-D lidar and its turret servo",
                                le=1e4, bounds="10 kW: beyond the bus of any 100 kg robot")
    camera_power_w: float = field(15.0, "Electrical power of the stereo cameras with their strobe lights", "W",
                                  ge=0.0, source="assumed: high-power strobes (paper abstract) dominate",
                                  le=1e4, bounds="10 kW: beyond the bus of any 100 kg robot")
    camera_exposure_s: float = field(2.0, "Time the strobes are on during each scan (panorama exposures)", "s",
                                     ge=0.0, source="assumed: a few panorama exposures per scan",
                                     le=86400.0, bounds="an Earth day")
    radio_tx_power_w: float = field(1.5, "Electrical power drawn while transmitting over the whole band at full "
                                    "output (comms.tx_power_dbm); comms.tx_energy_model: elapsed charges it for "
                                    "all the time a message takes", "W", ge=0.0,
                                    source="assumed: 25 dBm (0.32 W) out at ~20 % PA efficiency",
                                    le=1e4, bounds="10 kW: beyond the bus of any 100 kg robot")
    radio_tx_fixed_power_w: float = field(
        0.3, "The part of radio_tx_power_w drawn while on the air whatever the bandwidth held (transceiver, "
        "synthesizer, baseband, amplifier bias); the rest scales with the band held (comms.tx_energy_model: "
        "on_air)", "W", ge=0.0,
        source="assumed: a fifth of the full-band draw (transceiver, PA bias)",
        le=1e4, bounds="10 kW: beyond the bus of any 100 kg robot; at most radio_tx_power_w")
    radio_rx_power_w: float = field(0.5, "Electrical power drawn while receiving", "W", ge=0.0,
                                    source="assumed: a 2.4 GHz receiver and baseband",
                                    le=1e4, bounds="10 kW: beyond the bus of any 100 kg robot")
    survival_power_w: float = field(0.5, "Idle/survival draw (heaters, clock, housekeeping), always on", "W",
                                    ge=0.0, source="assumed: heaters, clock and housekeeping",
                                    le=1e4, bounds="10 kW: beyond the bus of any 100 kg robot")
    compute_power_w: float = field(2.0, "Electrical power drawn while computing (planning)", "W", ge=0.0,
                                   source="assumed: a smartphone-class SoC (paper §I) draws 1-3 W",
                                   le=1e4, bounds="10 kW: beyond the bus of any 100 kg robot")
    reaction_wheel_power_w: float = field(3.0, "Electrical power of the reaction wheels during an attitude "
                                          "manoeuvre", "W", ge=0.0, source="assumed: three small wheels during a slew",
                                          le=1e4, bounds="10 kW: beyond the bus of any 100 kg robot")
    attitude_time_s: float = field(2.0, "Attitude manoeuvre before each hop (points the thruster)", "s", ge=0.0,
                                   source="assumed: a slew of tens of degrees",
                                   le=86400.0, bounds="an Earth day")
    survival_log_interval_s: float = field(3600.0, "How often the survival draw is booked in the event log", "s",
                                           ge=1.0, source="assumed: bookkeeping only; hourly keeps logs small",
                                           le=1e7, bounds="1 s: a booking is a record; 1e7 s is four months")
    hop_ceiling_check: bool = field(True, "Keep every hop below the ceiling (the paper ignores the ceiling)",
                                    source="assumed: a hop into the ceiling is lost (the paper ignores it)")
    hop_ceiling_margin_m: float = field(0.1, "Gap kept between the top of the robot and the ceiling", "m", ge=0.0,
                                        source="assumed: 10 cm against trajectory error",
                                        le=1e3, bounds="the ceiling_height_m scale")
    hop_scatter_fraction: float = field(0.0, "Landing error: standard deviation per axis per metre of hop "
                                        "(0.02 = 2 cm per metre)", "", ge=0.0, le=1.0,
                                        source="paper §IV.A: pinpoint landing",
                                        bounds="1: a landing error as long as the hop")
    roll_max_m: float = field(0.0, "Moves up to this long over level floor are rolled, not hopped (0: always hop)",
                              "m", ge=0.0, source="paper §VI: the robots move by hopping",
                              le=1e4, bounds="the hop_range_m limit")
    roll_max_step_m: float = field(0.02, "Largest floor height change a roll can take", "m", ge=0.0,
                                   source="assumed: a 30 cm sphere rolls over 2 cm steps",
                                   le=10.0, bounds="the radius_m limit")
    roll_speed_mps: float = field(0.05, "Rolling speed", "m/s", gt=0.0, le=10.0, source="assumed: a slow, safe roll",
                                  bounds="10 m/s is no safe roll in a tube")
    roll_power_w: float = field(3.0, "Electrical power drawn while rolling (drive, wheels)", "W", ge=0.0,
                                source="assumed: as the reaction wheels",
                                le=1e4, bounds="10 kW: beyond the bus of any 100 kg robot")
    start_spacing_m: float = field(0.4, "Spacing of the robots' start grid around Base 1", "m", gt=0.0,
                                   source="assumed: a 30 cm robot plus a 10 cm gap",
                                   le=100.0, bounds="a start grid wider than 100 m stands around no entrance")

    @model_validator(mode="after")
    def _fixed_part_of_transmit_power(self) -> Robots:
        if self.radio_tx_fixed_power_w > self.radio_tx_power_w:
            raise ValueError(f"robots.radio_tx_fixed_power_w ({self.radio_tx_fixed_power_w} W) is part of "
                             f"robots.radio_tx_power_w ({self.radio_tx_power_w} W) and cannot exceed it")
        return self

    @model_validator(mode="after")
    def _resolve_battery(self) -> Robots:
        if self.battery_specific_energy_wh_per_kg is None:
            object.__setattr__(self, "battery_specific_energy_wh_per_kg",
                               LI_ION_WH_PER_KG if self.battery_kind == "rechargeable" else LI_SOCL2_WH_PER_KG)
        if self.battery_wh is None:
            assert self.battery_specific_energy_wh_per_kg is not None
            object.__setattr__(self, "battery_wh",
                               battery_capacity_wh(self.battery_mass_kg, self.battery_specific_energy_wh_per_kg))
        return self

    @property
    def battery_capacity_wh(self) -> float:
        """Resolved battery energy at launch, Wh."""
        assert self.battery_wh is not None
        return self.battery_wh
