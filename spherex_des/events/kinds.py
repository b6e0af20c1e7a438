"""The registry of event kinds: what each kind of record carries and which timeline filter shows it.

A new kind of record is one entry of :data:`EVENT_KINDS` (its category and required fields); nothing else
needs to change for :meth:`~spherex_des.events.log.EventLog.emit` to accept it.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Final, Literal

#: Which timeline filter a kind belongs to.
Category = Literal["mission", "hops", "sensing", "comms", "faults", "relays"]


@dataclass(frozen=True)
class KindSpec:
    """What an event kind carries.

    Attributes
    ----------
    category : str
        Timeline category (``hops``, ``comms``, ...), used by filters.
    required : tuple of str
        Field names every record of this kind must carry.
    """

    category: Category
    required: tuple[str, ...] = ()

    #: :attr:`required` as a set (for the one subset test per record)
    required_set: frozenset[str] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "required_set", frozenset(self.required))


#: The registry of event kinds.  A kind not listed here cannot be emitted.
EVENT_KINDS: Final[dict[str, KindSpec]] = {
    # mission
    "mission_start": KindSpec("mission", ("scenario", "seed", "robots", "mode")),
    "robot_deployed": KindSpec("mission", ("at",)),
    "iteration": KindSpec("mission", ("k",)),
    "exploration_end": KindSpec("mission", ("reason",)),
    "mission_end": KindSpec("mission", ("reason",)),
    # mobility
    "hop": KindSpec(
        "hops",
        ("from", "to", "distance_m", "flight_time_s", "delta_v_mps", "propellant_kg",
         "propellant_left_kg", "depth_m"),
    ),
    "plan": KindSpec("hops", ("energy_wh",)),
    "no_hop": KindSpec("hops", ("reason",)),
    "hop_refused": KindSpec("hops", ("reason", "target")),
    "roll": KindSpec("hops", ("from", "to", "distance_m", "duration_s", "energy_wh", "depth_m")),
    "hover": KindSpec("hops", ("at", "duration_s", "propellant_kg", "propellant_left_kg")),
    "propellant_exhausted": KindSpec("hops", ("propellant_left_kg",)),
    # power
    "survival_power": KindSpec("mission", ("energy_wh", "energy_left_wh")),
    "return_start": KindSpec("hops", ("reason", "held_bytes")),
    "return_end": KindSpec("hops", ("reason",)),
    "localized": KindSpec("hops", ("estimate", "truth", "error_m", "chain", "observer")),
    "landing_mismatch": KindSpec("hops", ("target", "planned_target", "to", "margin_m", "clearance_m",
                                          "shortfall_m", "cut_short", "cut_m", "aborted", "error_m")),
    # sensing
    "scan": KindSpec("sensing", ("at", "new_cells", "explored_m2", "coverage", "energy_wh")),
    "map_mismatch": KindSpec("sensing", ("at", "error_m", "misplaced_cells", "free_on_rock_cells",
                                         "rock_on_free_cells", "misplaced_m2")),
    "battery_exhausted": KindSpec("faults", ("energy_left_wh",)),
    # comms
    "msg_created": KindSpec("comms", ("msg", "src", "dst", "size_bytes")),
    "msg_forwarded": KindSpec("comms", ("msg", "node", "next", "duration_s")),
    "radio_rx": KindSpec("comms", ("msg", "node", "duration_s", "energy_wh")),
    "msg_held": KindSpec("comms", ("msg", "node", "reason")),
    "msg_rerouted": KindSpec("comms", ("msg", "node", "old_next", "new_next")),
    "msg_delivered": KindSpec("comms", ("msg", "src", "size_bytes", "latency_s", "hops")),
    "msg_dropped": KindSpec("comms", ("msg", "node", "size_bytes", "reason")),
    "link_change": KindSpec("comms", ("edges", "connected_to_base")),
    # faults
    "robot_lost": KindSpec("faults", ("cause",)),
    "radio_failure": KindSpec("faults", ("node", "radio", "duration_s")),
    "radio_restored": KindSpec("faults", ("node",)),
    "robot_stuck": KindSpec("faults", ("at",)),
    "hop_mishap": KindSpec("faults", ("mishap", "target", "to", "propellant_kg")),
    "battery_cell_loss": KindSpec("faults", ("capacity_wh", "energy_lost_wh", "energy_left_wh")),
    "mirror_misaligned": KindSpec("faults", ("mirror", "pointing_error_rad")),
    "base1_outage": KindSpec("faults", ("duration_s",)),
    "team_cut_off": KindSpec("faults", ("robots", "cause", "queued_bytes")),
    "team_reconnected": KindSpec("faults", ("cut_off_s", "queued_bytes")),
    "brigade_reform": KindSpec("faults", ("state", "robots")),
    # relays
    "mirror_placed": KindSpec("relays", ("at", "index", "depth_m", "power_w", "chain_power_w")),
    "beam_change": KindSpec("relays", ("lit", "elevation_deg", "source_w", "chain_power_w")),
    "recharge_start": KindSpec("relays", ("at", "mirror", "power_w", "energy_left_wh")),
    "recharge": KindSpec("relays", ("at", "duration_s", "power_w", "recharged_wh", "energy_left_wh")),
    "trail_end": KindSpec("relays", ("reason", "mirrors")),
    "trail_home": KindSpec("relays", ("at", "mirrors")),
    "trail_home_end": KindSpec("relays", ("at", "reached", "distance_to_base1_m")),
    "mirror_aimed": KindSpec("relays", ("mirror", "at", "miss_rad", "duration_s", "energy_wh")),
    "mirror_unaimed": KindSpec("relays", ("mirror", "at", "miss_rad")),
    "mirror_handover": KindSpec("relays", ("donor", "tiles", "donor_stock_left")),
    "localization_reset": KindSpec("relays", ("mirror", "estimate", "truth", "error_m", "error_before_m", "chain")),
    "base_laid": KindSpec("relays", ("base", "at", "depth_m", "previous", "cable_length_m", "delivery", "released")),
    "base_refused": KindSpec("relays", ("reason", "previous")),
    "transit_end": KindSpec("relays", ("at", "depth_m", "base")),
    "parked": KindSpec("relays", ("at", "held_bytes", "base")),
    "radio_off": KindSpec("relays", ("held_bytes", "on_mesh")),
    "radio_on": KindSpec("relays", ("held_bytes",)),
    "reserve_called": KindSpec("relays", ("at", "reason", "front_x_m", "energy_left_wh", "propellant_left_kg")),
    "reserve_listen": KindSpec("relays", ("wakeups", "duration_s", "energy_wh")),
    "transit": KindSpec("relays", ("from", "to", "steps", "roll_m", "hops", "hop_m", "duration_s", "propellant_kg",
                                   "propellant_left_kg", "energy_wh", "depth_m")),
    "front_hold": KindSpec("relays", ("iteration",)),
    "msg_cabled": KindSpec("comms", ("msg", "base", "to", "size_bytes", "duration_s", "cable_m")),
}
