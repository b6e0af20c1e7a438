"""``relays``: mirror relays laid by the robots (a trail that beams light and power and guides robots home)."""

from __future__ import annotations

from typing import Literal

from spherex_des.scenario.base import StrictModel, field
from spherex_des.scenario.relay_bases import RelayBases


class SunPoint(StrictModel):
    """One point of the piecewise-linear sun elevation schedule."""

    t_s: float = field(..., "Mission time of this point", "s", ge=0.0, source="n/a: required, given per schedule point",
                       le=1e9, bounds="30 years: beyond any mission")
    elevation_deg: float = field(..., "Sun elevation above the horizon at that time", "deg", ge=-90.0, le=90.0,
                                 source="n/a: required, given per schedule point",
                                 bounds="the horizon to the zenith, and below")


class Relays(StrictModel):
    """Mirror trail: placement, optics, the beam source, the Sun, recharging and the optical link."""

    enabled: bool = field(False, "Lay mirrors along the tube", source="paper §VI.C: the simulations lay no mirrors")
    mirrors_per_robot: int = field(0, "Mirrors each robot carries in its payload bay", ge=0, le=1000,
                                   source="paper §VI.C: the simulations lay no mirrors",
                                   bounds="1000 tiles: far beyond a 1 kg payload bay")
    payload_bay_kg: float = field(1.0, "Mass the payload bay can carry (the paper's 1 kg)", "kg", gt=0.0,
                                  source="paper §III, §VII: 1 kg payload",
                                  le=100.0, bounds="the robots.wet_mass_kg limit")
    policy: Literal["chain", "budget"] = field(
        "chain", "chain: lay a mirror where the next landing point would lose sight of the last one; "
        "budget: spread the whole stock evenly down to target_depth_m, never leaving a gap in sight",
        source="paper §VII: line of sight from relay to relay")
    target_depth_m: float | None = field(
        None, "budget: depth the stock should reach; defaults to the tube length beyond the entrance", "m", gt=0.0,
        source="assumed: spread the stock over the whole tube", le=1e5, bounds="the cave.length_m limit")
    mirror_mass_kg: float = field(0.1, "Mass of one relay mirror", "kg", gt=0.0,
                                  source="assumed: a 15 cm tile of 2 mm glass (0.11 kg)",
                                  le=100.0, bounds="the robots.wet_mass_kg limit")
    mirror_area_m2: float = field(0.0225, "Reflecting area of one relay mirror (a 15 cm tile)", "m^2", gt=0.0,
                                  source="assumed: a 15 cm tile, the paper's bathroom tile (§VII)",
                                  le=100.0, bounds="a 10 x 10 m mirror is no tile a robot carries")
    mirror_shape: Literal["flat", "focusing"] = field(
        "flat", "flat: a mirror keeps the beam's spread (sunlight: 4.65 mrad at 1 AU) and cuts it to its own "
        "aperture; focusing: an ideal concave tile that images the beam onto the next mirror (etendue kept)",
        source="assumed: plain flat tiles; focusing is the upper bound")
    site: Literal["single", "periscope"] = field(
        "single", "single: one mirror per relay site, met at the incidence its turn needs (grazing on a straight "
        "run); periscope: two mirrors per site, up then on, each at 45 degrees whatever the turn",
        source="assumed: one tile per site, the paper's trail")
    reflectivity: float = field(0.9, "Fraction of the caught light each mirror reflects", gt=0.0, le=1.0,
                                source="assumed: an aluminised mirror in visible light",
                                bounds="a mirror reflects at most what it catches")
    dust_loss_fraction: float = field(0.02, "Fraction of the light lost to dust on each mirror", ge=0.0, lt=1.0,
                                      source="assumed: a light film of dust per mirror",
                                      bounds="a fraction of the light; all of it lost is no mirror")
    pointing_error_mrad: float = field(
        0.5, "Pointing error of each mirror (Rayleigh scale: per-axis standard deviation)", "mrad", ge=0.0,
        source="assumed: a tile aligned to about 0.03 degree",
        le=1e3, bounds="1 rad: a mirror pointing anywhere")
    mount_height_m: float = field(0.3, "Height of a mirror above the floor (also the robots' sight line)", "m",
                                  ge=0.0, source="assumed: about a robot's height above the floor",
                                  le=1e4, bounds="the cave.ceiling_height_m limit")
    entrance_mirror_area_m2: float = field(
        1.0, "Area of the entrance mirror (heliostat) on the pit floor below the skylight", "m^2", gt=0.0,
        source="assumed: a heliostat a lander can carry", le=1e4, bounds="a 100 x 100 m heliostat")
    source: Literal["sun", "laser"] = field(
        "sun", "sun: the entrance heliostat sends sunlight down the tube while the Sun lights it; "
        "laser: a laser at Base 0 on the rim shines down onto the entrance mirror, all the time",
        source="paper §VII: beam sunlight down the tube")
    laser_power_w: float = field(50.0, "laser: optical output power", "W", gt=0.0,
                                 source="assumed: a lander-class laser; the paper gives none",
                                 le=1e6, bounds="1 MW: beyond any lander's power")
    laser_divergence_mrad: float = field(0.1, "laser: divergence half-angle", "mrad", ge=0.0,
                                         source="assumed: ~3x diffraction-limited for a 1 cm, 1 um beam",
                                         le=1e3, bounds="1 rad: a lamp, not a laser")
    laser_aperture_radius_m: float = field(0.01, "laser: beam radius at the exit aperture", "m", gt=0.0,
                                           source="assumed: a 2 cm collimator",
                                           le=10.0, bounds="a 20 m beam is no collimator")
    sun_schedule: list[SunPoint] = field(
        [{"t_s": 0.0, "elevation_deg": 45.0}],
        "Sun elevation vs time, piecewise linear (first point at t = 0, times increasing)",
        source="assumed: a constant Sun at mid elevation")
    sun_period_s: float = field(
        0.0, "Repeat the schedule with this period (0: hold the last value); a lunar day is 2551443 s", "s", ge=0.0,
        source="assumed: runs are shorter than a lunar day", le=1e9, bounds="30 years: beyond any mission")
    sun_azimuth_deg: float = field(90.0, "Direction of the Sun in the map frame, from +x (down the tube) towards +y",
                                   "deg", ge=-360.0, le=360.0, source="assumed: the Sun to the side of the tube",
                                   bounds="one turn either way")
    skylight_radius_m: float = field(
        20.0, "Radius of the skylight opening; with cave.skylight_depth_m it sets the lowest sun that lights the "
        "entrance mirror", "m", gt=0.0, source="assumed: a 40 m wide skylight, a modest pit",
        le=1e4, bounds="10 km: beyond any known pit (about 100 m)")
    min_elevation_deg: float | None = field(
        None, "Lowest sun elevation that lights the entrance mirror; defaults to the pit geometry", "deg",
        ge=-90.0, le=90.0, source="assumed: derived from the pit geometry",
        bounds="the horizon to the zenith, and below")
    handover_range_m: float = field(
        0.0, "A robot that must lay a site but has no mirrors left takes one site's tiles from the team-mate with the "
        "most left within this distance (0: no handover)", "m", ge=0.0, source="assumed: no handover unless asked",
        le=1e4, bounds="the robots.hop_range_m limit")
    handover_duration_s: float = field(30.0, "Time a handover of tiles takes", "s", ge=0.0,
                                       source="assumed: a short hop-and-transfer of tiles",
                                       le=86400.0, bounds="an Earth day")
    placement_duration_s: float = field(60.0, "Time a robot takes to set down and align one mirror", "s", ge=0.0,
                                        source="assumed: a minute to set down and align a tile",
                                        le=86400.0, bounds="an Earth day")
    placement_power_w: float = field(5.0, "Electrical power drawn while placing a mirror", "W", ge=0.0,
                                     source="assumed: the turret and arm at a few W",
                                     le=1e4, bounds="10 kW: beyond the bus of any 100 kg robot")
    cell_area_m2: float = field(0.02, "Area of a robot's solar cells facing the beam", "m^2", ge=0.0,
                                source="assumed: a patch of cells on a 30 cm sphere",
                                le=100.0, bounds="100 m^2: far beyond a 30 cm sphere's 0.28 m^2")
    cell_efficiency: float = field(0.28, "Conversion efficiency of the robots' solar cells", ge=0.0, le=1.0,
                                   source="assumed: space triple-junction cells are 28-30 %",
                                   bounds="a fraction of the light")
    recharge_below_fraction: float = field(
        1.0, "A robot with a rechargeable battery that waits for its turn in sight of a mirror asks for the beam "
        "while its battery holds less than this fraction of its capacity (0: never recharge)", ge=0.0, le=1.0,
        source="assumed: top up whenever the beam is free", bounds="a fraction of the capacity")
    recharge_range_m: float = field(
        30.0, "Farthest a mirror may be from a robot's cells to aim the beam at them for recharging", "m", gt=0.0,
        source="assumed: as far as the optical link reaches", le=1e4, bounds="the optical_range_m limit")
    recharge_step_s: float = field(60.0, "Integration step of recharging under a changing Sun", "s", ge=0.1,
                                   source="assumed: a minute, short against the Sun's motion",
                                 le=86400.0,
                                 bounds="0.1 s: finer only adds events to a slow charge; an Earth day")
    optical_rate_bps: float = field(
        1_000_000.0, "Data rate of the optical link along the trail (0: no optical link); budget: the terminal's "
        "top rate, the link runs at the lower of it and what the budget allows", "bit/s", ge=0.0,
        source="assumed: a modest free-space optical link",
        le=1e11, bounds="100 Gbit/s: faster than any optical terminal a robot carries")
    optical_link_model: Literal["budget", "fixed"] = field(
        "budget", "budget: each optical link gets the rate and packet error rate of its link budget (transmitter, "
        "every mirror on the path with its aim, receiver, noise) and none where it does not close; fixed: any node "
        "within optical_range_m of a mirror it sees gets optical_rate_bps at optical_packet_error_rate",
        source="assumed: passive mirrors pass light only along their aim")
    optical_tx_power_w: float = field(0.1, "budget: optical power of the data terminal's on level", "W", gt=0.0,
                                      le=100.0, source="assumed: a 100 mW laser diode, a common free-space link class",
                                      bounds="100 W: beyond any robot's terminal")
    optical_energy: Literal["terminal", "radio"] = field(
        "terminal", "How a robot sending on the optical link is charged: terminal: its laser terminal's draw, "
        "optical_tx_power_w / optical_tx_efficiency, for its time on the air; radio: the radio's draws "
        "(robots.radio_tx_*), the earlier model", source="assumed: a laser terminal draws for its laser, not a PA")
    optical_tx_efficiency: float = field(
        0.2, "Wall-plug efficiency of the optical data terminal: optical power out over the electrical power in, "
        "its driver included", gt=0.0, le=1.0, bounds="above 0, at most all of it",
        source="assumed: 850 nm VCSELs reach 30-50 %, about halved by a driver")
    optical_wavelength_nm: float = field(850.0, "budget: wavelength of the data link", "nm", ge=300.0, le=2000.0,
                                         source="assumed: the near-infrared band of silicon detectors",
                                         bounds="silicon and InGaAs detectors")
    optical_tx_divergence_mrad: float = field(
        1.0, "budget: divergence half-angle of the data beam", "mrad", ge=0.0, le=100.0,
        source="assumed: a diode behind a small collimator, easy to point",
        bounds="100 mrad: a lamp, not a beam")
    optical_tx_aperture_radius_m: float = field(0.01, "budget: beam radius at the data terminal's exit aperture",
                                                "m", gt=0.0, le=1.0, source="assumed: a 2 cm collimator",
                                                bounds="a 2 m collimator is no robot's")
    optical_rx_aperture_radius_m: float = field(
        0.025, "budget: radius of the receiver's collecting lens (the robots' and the base's)", "m", gt=0.0,
        le=0.15, source="assumed: a 5 cm lens on a 30 cm sphere",
        bounds="a lens no wider than the 30 cm sphere")
    optical_quantum_efficiency: float = field(
        0.8, "budget: detected electrons per incident photon (responsivity eta q lambda / h c)", gt=0.0, le=1.0,
        source="assumed: a silicon photodiode near 850 nm", bounds="at most one electron per photon")
    optical_nep_w_per_rthz: float = field(
        1e-11, "budget: noise-equivalent power of the detector and its amplifier (ook)", "W/sqrt(Hz)", ge=0.0,
        le=1e-6, source="assumed: a large-area silicon photodiode and its amplifier",
        bounds="1 uW/sqrt(Hz): a detector that sees nothing")
    optical_modulation: Literal["ook", "ppm"] = field(
        "ook", "budget: ook: on-off keying on a photodiode (Q factor with shot and detector noise); ppm: M-ary "
        "pulse-position modulation on a photon counter with no background", source="assumed: the simplest modem")
    optical_ppm_order: int = field(16, "budget: M of M-PPM", ge=2, le=4096,
                                   source="assumed: a customary PPM order", bounds="2 to 4096 slots")
    optical_target_ber: float = field(1e-9, "budget: bit error rate the rate is chosen for", gt=0.0, lt=0.5,
                                      source="assumed: the customary 1e-9 of optical receiver sensitivity (Q = 6)",
                                      bounds="a bit error rate of 0.5 carries nothing")
    optical_min_rate_bps: float = field(1000.0, "budget: lowest rate worth a link (below it the link does not "
                                        "close)", "bit/s", gt=0.0, source="assumed: 1 kbit/s, a telemetry trickle",
                                        le=1e11, bounds="the optical_rate_bps limit")
    aim_mirrors: bool = field(
        True, "budget: a mirror laid before its next site exists points where its layer heads; when the next site "
        "is laid, the layer aims it there (aim_duration_s at aim_power_w, event mirror_aimed); false: it keeps its "
        "first aim and the miss counts as pointing error (event mirror_unaimed)",
        source="assumed: tiles on a small motorised mount the laying robot commands")
    aim_duration_s: float = field(30.0, "Time the layer of a site spends aiming the previous mirror at it", "s",
                                  ge=0.0, source="assumed: half a minute of closed-loop alignment",
                                  le=86400.0, bounds="an Earth day")
    aim_power_w: float = field(2.0, "Power the layer draws while it aims the previous mirror", "W", ge=0.0,
                               source="assumed: its optical terminal and radio at a few W",
                               le=1e4, bounds="10 kW: beyond the bus of any 100 kg robot")
    optical_range_m: float = field(
        30.0, "Longest leg between a robot's optical terminal and the mirror its link goes through (the chain "
        "policy also lays a mirror before a hop would take the robot farther than this from the last one)", "m",
        gt=0.0, source="assumed: a short free-space leg; the paper gives none",
        le=1e4, bounds="10 km: beyond any line of sight in a tube")
    optical_packet_error_rate: float = field(
        0.0, "fixed: packet error rate of one transmission over the optical link", ge=0.0, lt=1.0,
        source="assumed: a clear line of sight loses nothing",
        bounds="a link that loses every packet carries nothing")
    landmark_range_m: float = field(
        20.0, "Farthest mirror a robot can recognise and range as a landmark (localization reset)", "m", ge=0.0,
        source="assumed: a tile is recognisable within 20 m",
        le=1e4, bounds="10 km: beyond any line of sight in a tube")
    bases: RelayBases = field(RelayBases(), "Relay base stations at the ends of mapped segments, wired back to the "
                              "entrance (independent of the mirror trail: relays.enabled is not needed)",
                              source="n/a: section, its keys cite their sources")
