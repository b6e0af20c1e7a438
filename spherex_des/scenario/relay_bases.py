"""``relays.bases``: relay base stations laid at the end of a mapped segment, wired back to the entrance."""

from __future__ import annotations

from typing import Literal

from spherex_des.scenario.base import StrictModel, field


class RelayBases(StrictModel):
    """Relay bases: when the chain's end is far enough from the last base, a base is laid there and wired back.

    The paper (§V, after Fig. 4) says a chain of a few score robots spans a few hundred metres to a few km, and
    that longer tubes need "exploring and fully mapping segments ... followed by setting up a base station at
    periodic distances ... connected by wire".  Off by default: the paper's simulations lay none.
    """

    enabled: bool = field(False, "Lay relay base stations at the chain's end (connected mode only)",
                          source="paper §VI.C: the simulations lay no relay bases")
    trigger: Literal["distance", "hops"] = field(
        "distance", "distance: lay a base when the foremost robot is spacing_m deeper (along the tube axis) than "
        "the last base; hops: when the foremost robot is spacing_hops radio hops from the last base",
        source="paper §V: a base station at periodic distances")
    spacing_m: float = field(
        300.0, "distance: depth of the foremost robot beyond the last base that lays the next base", "m", gt=0.0,
        le=1e6, bounds="up to 1,000 km: beyond any known lava tube",
        source="assumed: a few hundred metres, a chain's span in the paper (Fig. 4)")
    spacing_hops: int = field(
        12, "hops: radio hops between the foremost robot and the last base that lay the next base", ge=1, le=10_000,
        bounds="at least one hop; 10,000 hops is beyond any team",
        source="assumed: mid-way along the 2-20 hops of Table II and Fig. 4")
    lay_when_stalled: bool = field(
        False, "When an iteration ends without a move (the chain's end cannot advance: the front would hold or "
        "stop with no safe hop left) and the foremost robot stands min_spacing_m or more deeper than the last "
        "base, lay the next base there (before any robot is called forward), whatever the trigger says",
        source="assumed: off, the bases as first modelled (design-relays.md)")
    min_spacing_m: float = field(
        100.0, "lay_when_stalled: the least depth of the stalled foremost robot beyond the last base that lays a "
        "base", "m", gt=0.0, le=1e6, bounds="up to 1,000 km: beyond any known lava tube",
        source="assumed: a third of spacing_m, five radio ranges of 20 m")
    max_bases: int = field(20, "Most relay bases laid in a run", ge=1, le=10_000,
                           bounds="at least one; 10,000 bases outnumber any payload",
                           source="assumed: enough for 5 km at the default spacing, a lander's payload")
    delivery: Literal["carried", "delivered"] = field(
        "carried", "carried: every robot starts with one base kit (base_mass_kg plus cable_reel_m of cable) in its "
        "payload bay, its mass in every hop it flies, and the foremost robot still carrying one lays it; "
        "delivered: kits come by other means (a rover or crew, not modelled): no robot carries their mass",
        source="assumed: SphereX carries its payload (paper §III: 1 kg payload)")
    base_mass_kg: float = field(
        0.25, "carried: mass of one base kit without its cable (radio, battery, cable terminal, anchor)", "kg",
        gt=0.0, le=100.0, bounds="up to 100 kg: more than a lander delivers",
        source="assumed: a smartphone-class radio, a 0.1 kg battery, a terminal")
    cable_reel_m: float = field(
        400.0, "carried: length of cable on each kit's reel; a base farther than this from the last one (along the "
        "cable) is not laid", "m", gt=0.0, le=1e6, bounds="up to 1,000 km of cable",
        source="assumed: spacing_m with a third to spare for bends")
    cable_mass_kg_per_m: float = field(
        0.0006, "carried: mass of the cable per metre", "kg/m", ge=0.0, le=1.0,
        bounds="up to 1 kg/m: a heavy power cable",
        source="assumed: a 0.9 mm tight-buffered single-mode fibre, about 0.6 g/m")
    cable_slack_fraction: float = field(
        0.05, "Cable laid beyond the length of the chain's path between the two bases (slack over rubble)", ge=0.0,
        le=1.0, bounds="none to twice the path", source="assumed: 5 % slack over a rough floor")
    cable_rate_bps: float = field(
        100e6, "Data rate of each cable segment (each base stores and forwards whole messages)", "bit/s", gt=0.0,
        le=1e12, bounds="up to 1 Tbit/s: beyond any single fibre link",
        source="IEEE 802.3: 100BASE-FX, 100 Mbit/s Ethernet over fibre")
    cable_latency_s_per_m: float = field(
        4.9e-9, "Propagation delay of the cable per metre", "s/m", ge=0.0, le=1e-3,
        bounds="up to 1 ms/m: far slower than any cable",
        source="Corning SMF-28: group index 1.4676, so 4.9 ns/m")
    cable_base_latency_s: float = field(
        0.0, "Fixed delay each cable segment adds (a base's switching and framing)", "s", ge=0.0, le=60.0,
        bounds="up to a minute a segment",
        source="assumed: negligible beside the radio hops")
    explore_behind: bool = field(
        False, "false: once a base is laid the planner draws frontier points only beyond it (the segment behind is "
        "closed: its pockets stay unexplored and count so in coverage); true: the whole frontier stays open",
        source="paper §V: map a segment, then set up a base at its end")
    lay_duration_s: float = field(600.0, "Time the layer spends setting up a base (anchor, connect, self-test)", "s",
                                  ge=0.0, le=1e6, bounds="up to about 11 days",
                                  source="assumed: ten minutes to anchor, connect and test")
    lay_power_w: float = field(5.0, "Power the layer draws while it sets up a base", "W", ge=0.0, le=1e3,
                               bounds="up to 1 kW",
                               source="assumed: its radio and computer at a few W")
    strategy: Literal["fly_forward", "reserve"] = field(
        "fly_forward", "What the team does with the robots a new base frees. fly_forward: every robot explores; the "
        "robots behind a new base fly forward to the front by transit hops and explore again. reserve: only a front "
        "team (front_robots) explores and relays; the others wait parked (radio off, a wake-up timer) and the robots "
        "behind a new base hand their data on and join them; parked robots are called forward, nearest first, to "
        "keep the front team at strength, and one more when the front stalls, and roll (hopping where the floor "
        "steps) over the mapped floor to the front in one transit leg",
        source="assumed: fly_forward, this model's first (design-relays.md)")
    front_robots: int = field(
        0, "reserve: robots in the front team (explorers and the chain from the last base); 0: spacing_m / "
           "comms.range_m rounded up, plus 2 (trigger hops: spacing_hops plus 2)", ge=0, le=5000,
        bounds="none (derived) to the largest team",
        source="assumed: a chain across one spacing, an explorer, a spare")
    front_robots_max: int = field(
        0, "reserve: most robots in the front team when stalls call more forward; 0: twice front_robots", ge=0,
        le=5000, bounds="none (derived) to the largest team",
        source="assumed: a bend may need a longer chain, not the whole reserve")
    reserve_wake_interval_s: float = field(
        600.0, "reserve: a parked robot's radio is off; it wakes this often to listen for a call", "s", gt=0.0,
        le=86400.0, bounds="up to once a day",
        source="assumed: a call answered within ten minutes, beside hours of transit")
    reserve_listen_s: float = field(
        1.0, "reserve: how long a parked robot's receiver listens at each wake-up (drawn at radio_rx_power_w)", "s",
        ge=0.0, le=600.0, bounds="none to ten minutes",
        source="assumed: a beacon slot of about a second")
    handoff_timeout_s: float = field(
        3600.0, "reserve: a robot leaving the front team keeps its radio on until the messages it holds have left "
        "it, at most this long; what it still holds then stays held (in flight) until it is back on the mesh", "s",
        ge=0.0, le=1e6, bounds="none to about 11 days",
        source="assumed: an hour, many times the airtime of a few 1 MiB messages")
    handoff_poll_s: float = field(
        60.0, "reserve: how often a robot handing its data on looks whether it has left", "s", gt=0.0, le=3600.0,
        bounds="up to an hour", source="assumed: a minute, a few 1 MiB messages' airtime")
    retire_energy_wh: float = field(
        0.0, "reserve: a front-team robot with less battery energy than this no longer counts towards the front "
        "team's strength, so a fresh robot is called forward before it runs empty", "Wh", ge=0.0, le=1e5,
        bounds="none to far beyond any robot's battery",
        source="assumed: off; 20 Wh cut the 1 km, 40-robot run (design-relays.md)")
    power: Literal["none", "cable"] = field(
        "none", "none: the bases carry no power (their own batteries, not modelled); cable: a copper pair beside "
        "the fibre carries power from Base 1 (surface power at the skylight) to the newest base, whose charger "
        "carries the loads of the robots parked next to it and charges rechargeable packs "
        "(relays/cable_power.py: P = V I - I^2 R_loop, at most V^2 / 4 R_loop)",
        source="paper §V: bases connected by wire; power down it assumed")
    power_feed_v: float = field(
        400.0, "cable: feed voltage of the pair at Base 1", "V", gt=0.0, le=100_000.0,
        bounds="up to 100 kV: submarine-cable feeding",
        source="IEC 60950-21: remote power feeding (RFT-V) up to 400 V DC")
    power_ohm_per_m: float = field(
        0.3386, "cable: resistance of one conductor of the pair per metre (the loop is twice the cable)", "ohm/m",
        gt=0.0, le=100.0, bounds="up to 100 ohm/m: a resistance wire",
        source="ASTM B258: AWG 30 copper (0.0509 mm2), 0.3386 ohm/m at 20 C")
    power_mass_kg_per_m: float = field(
        0.001, "cable: mass of the copper pair per metre, added to cable_mass_kg_per_m (the fibre)", "kg/m",
        ge=0.0, le=1.0, bounds="up to 1 kg/m: a heavy power cable",
        source="assumed: AWG 30 pair, 2 x 0.454 g/m of copper plus enamel")
    power_max_current_a: float = field(
        0.5, "cable: current rating of the pair (caps the current the line is worked at)", "A", gt=0.0, le=1000.0,
        bounds="up to 1 kA", source="assumed: 0.5 A heats AWG 30 by 0.085 W/m, shed by conduction")
    base_load_w: float = field(
        0.0, "cable: power each relay base's own electronics take from the line", "W", ge=0.0, le=1000.0,
        bounds="none to 1 kW",
        source="assumed: 0, their own batteries carry them as with power: none")
    charge_power_w: float = field(
        10.0, "cable: most power a robot on a base's charger takes (its loads and its pack)", "W", gt=0.0,
        le=10_000.0, bounds="up to 10 kW", source="assumed: 0.2 C for a 50 Wh lithium-ion pack")
    charge_slots: int = field(
        200, "cable: most robots on the relay bases' chargers at once (all of them together); the power the line "
        "delivers is split evenly between the robots on them", ge=1, le=10_000,
        bounds="at least one; 10,000 is beyond any team", source="assumed: a charging lead for every robot")
    depot_robots: int = field(
        20, "reserve_follow: most parked robots moved up from farther back to the newest base (the robots a base "
        "frees and those that retire go to it besides)", ge=0, le=10_000,
        bounds="none to beyond any team", source="assumed: about a front team's worth of spares")
    charge_reach_m: float = field(
        25.0, "cable: a robot parked within this of a powered base (in the plane) is on its charger", "m", gt=0.0,
        le=1000.0, bounds="up to 1 km of charging lead",
        source="assumed: charging leads strung along the floor beside the base")
    retire_keeps_chain: bool = field(
        False, "reserve_follow: a front-team robot at or below retire_energy_wh goes back to charge only when the "
        "chain can do without it (it is no articulation point of the links of the front team and the last base, "
        "so its leaving cuts nobody off) and it stands no deeper than the deepest fresh robot of the front team "
        "(the chain's end does not recede behind a bend it had rounded); false: low robots retire wherever they "
        "stand", source="assumed: off, retiring as first modelled (design-relays.md)")
    reserve_follow: bool = field(
        False, "reserve: the robots a new base frees park next to it (one transit leg each), and up to depot_robots "
        "parked robots farther back move up to it; a front-team robot below retire_energy_wh, once a fresh one has "
        "taken its place, goes back to the newest base to charge; false: the reserve stays where it parked",
        source="assumed: off, the reserve as first modelled (design-relays.md)")

    @property
    def cable_kg_per_m(self) -> float:
        """Mass of the cable per metre: the fibre, and the copper pair with ``power: cable``, kg/m."""
        return self.cable_mass_kg_per_m + (self.power_mass_kg_per_m if self.power == "cable" else 0.0)

    @property
    def kit_kg(self) -> float:
        """Mass of one base kit: ``base_mass_kg`` plus ``cable_reel_m`` of cable, kg."""
        return self.base_mass_kg + self.cable_reel_m * self.cable_kg_per_m
