"""What every figure of ``metrics.json`` and every column of ``timeseries.csv`` means, with its unit.

One table per file: :mod:`spherex_des.metrics` takes the time-series columns (and their order) from
:data:`TIMESERIES_REFERENCE`, and a test checks that every key a run's metrics carry is in
:data:`METRIC_REFERENCE`; ``docs/metrics.md`` is rendered from both (:mod:`spherex_des.metrics_docs`).
Nested figures are named by their dotted path (``latency_s.p50``); a part that varies is written in angle
brackets (``energy_by_activity_wh.<activity>``).
"""

from __future__ import annotations

from typing import Final

#: Dotted ``metrics.json`` key -> (unit, definition).  Unit ``""`` for counts, names and flags.
METRIC_REFERENCE: Final[dict[str, tuple[str, str]]] = {
    # the run
    "scenario": ("", "Scenario name."),
    "seed": ("", "Random seed of the run."),
    "sim_time_s": ("s", "Simulation time of the last record (the mission end, or the interruption)."),
    "wall_time_s": ("s", "Wall-clock time the run took (machine-dependent; never part of a comparison)."),
    "events_processed": ("", "SimPy events processed by the kernel."),
    "event_records": ("", "Records written to `events.jsonl`."),
    "event_log_sha256": ("", "SHA-256 of the bytes of `events.jsonl`."),
    "version": ("", "Version of spherex-des that ran the scenario."),
    "partial": ("", "Whether the run was interrupted before its end (the figures cover the run so far)."),
    "stop_reason": ("", "Why the mission ended (the `mission_end` record's `reason`)."),
    "exploration_end": ("", "Why exploration ended (the `exploration_end` record's `reason`; empty without one)."),
    "exploration_end_s": ("s", "When exploration ended: the `exploration_end` record's time (`null` without one). "
                               "After it the team only drains the messages still travelling."),
    "drain_end_s": ("s", "When the mission ended: the `mission_end` record's time, once the last message arrived "
                         "or the time limit struck (`null` for an interrupted run)."),
    # exploration
    "coverage_fraction": ("", "Fraction of the reachable floor scanned (0..1), from the last `scan`."),
    "explored_area_m2": ("m²", "Floor area scanned, from the last `scan`."),
    "max_depth_m": ("m", "Deepest point: the greatest distance into the tube from the entrance, measured along "
                         "the tube axis (x of the map frame), at which a robot landed from a hop or stopped a "
                         "roll. A distance along the tube, not a vertical depth."),
    "hops": ("", "Hops flown."),
    "hop_distance_m": ("m", "Total horizontal distance of the hops."),
    "iterations": ("", "Exploration iterations completed (the last `iteration` record's `k`)."),
    "hops_refused": ("", "Hops the planner asked for and the flight check refused."),
    "rolls": ("", "Rolls on the floor."),
    "roll_distance_m": ("m", "Total distance rolled."),
    # consumables
    "propellant_used_kg": ("kg", "Propellant burnt by hops, hovers, transit legs and mishap recoveries, all robots."),
    "energy_used_wh": ("Wh", "Battery energy drawn by every robot event carrying `energy_wh`."),
    "energy_by_activity_wh.<activity>": ("Wh", "`energy_used_wh` split by activity (`hop`, `roll`, `hover`, "
                                               "`scan`, `camera`, `compute`, `radio_tx`, `radio_rx`, `survival`)."),
    "energy_recharged_wh": ("Wh", "Energy put back into batteries by beamed light or at a powered relay base "
                                  "(`recharge`)."),
    "recharge_time_s": ("s", "Time spent recharging, all sessions."),
    "recharge_sessions": ("", "Recharge sessions."),
    # messages
    "messages_sent": ("", "Messages created (scans and their images) to be relayed to Base 0."),
    "messages_delivered": ("", "Messages that reached Base 0."),
    "messages_dropped": ("", "Messages lost on the way (a node lost, a buffer overflow, ...)."),
    "messages_in_flight": ("", "Messages still travelling at the end of the run."),
    "messages_undelivered": ("", "Messages that never reached Base 0: `messages_sent - messages_delivered` "
                                 "(dropped and still in flight)."),
    "delivered_fraction": ("", "`messages_delivered / messages_sent` (`null` without a message). Read every "
                               "`latency_s` beside it: a latency over few delivered messages reads small."),
    "messages_rerouted": ("", "Times a message was sent along a new route after the topology changed."),
    "messages_held": ("", "Times a message waited at a node for a link."),
    "packet_retransmissions": ("", "Packet retransmissions over all forwards."),
    "radio_airtime_s": ("s", "Total time the messages took at their senders' shares of the channel (the "
                             "`msg_forwarded` `duration_s`), all nodes; with `comms.tx_energy_model: on_air` a sender "
                             "is on the air for part of it (the records' `on_air_s`)."),
    "bytes_generated": ("bytes", "Bytes of every message created."),
    "bytes_delivered": ("bytes", "Bytes that reached Base 0."),
    "bytes_dropped": ("bytes", "Bytes of the dropped messages."),
    "bytes_in_flight": ("bytes", "Bytes still travelling at the end."),
    "bytes_lost": ("bytes", "Bytes generated that never reached Base 0 (dropped and in flight)."),
    "optical_bytes": ("bytes", "Bytes carried over optical (mirror-trail) hops, whole forwards only."),
    "optical_hops": ("", "Whole forwards over an optical link."),
    "latency_s.p50": ("s", "Median creation-to-delivery time of the **delivered** messages only (kept for "
                           "compatibility; see `delivered_fraction` and `latency_all_s`)."),
    "latency_s.p95": ("s", "95th percentile of the delivered messages' latency (linear interpolation)."),
    "latency_s.max": ("s", "Longest latency of a delivered message."),
    "latency_all_s.p50": ("s", "Median latency over **every** message sent, an undelivered one counted as censored "
                               "at the end of the run (its latency is longer than the time from its creation to "
                               "the end; a dropped one never arrives). `null` when the run does not decide it: "
                               "the order statistics it needs are not all delivered latencies no longer than the "
                               "shortest censoring time."),
    "latency_all_s.p95": ("s", "95th percentile over every message sent, as `latency_all_s.p50`."),
    "latency_all_s.max": ("s", "Longest latency over every message sent: `null` as soon as one is undelivered."),
    "latency_all_lower_bound_s.p50": ("s", "Lower bound of `latency_all_s.p50`: every undelivered message counted "
                                           "at its censoring time (equal to `latency_all_s.p50` when that is a "
                                           "number). The figure to rank runs by when some censored."),
    "latency_all_lower_bound_s.p95": ("s", "Lower bound of `latency_all_s.p95`, as the p50 one."),
    "latency_all_lower_bound_s.max": ("s", "Lower bound of `latency_all_s.max`: the longest delivered latency or "
                                           "censoring time."),
    "latency_censored": ("", "Whether some `latency_all_s` figure is `null` because messages were undelivered."),
    # localization and relays
    "localization_error_m.p50": ("m", "Median position error of the robots' fixes (`localized`)."),
    "localization_error_m.p95": ("m", "95th percentile of the fixes' position error."),
    "localization_error_m.max": ("m", "Largest position error of a fix."),
    "localization_max_chain": ("", "Longest chain of relative fixes back to a base."),
    "localization_error_by_chain_m.<chain>.fixes": ("", "Fixes made through a chain of `<chain>` links."),
    "localization_error_by_chain_m.<chain>.mean": ("m", "Mean position error of those fixes."),
    "localization_error_by_chain_m.<chain>.max": ("m", "Largest position error of those fixes."),
    "localization_resets": ("", "Position resets at a mirror of known position (`localization_reset`)."),
    "localization_reset_error_m.p50": ("m", "Median position error left after a reset."),
    "localization_reset_error_m.max": ("m", "Largest position error left after a reset."),
    "localization_reset_gain_m.p50": ("m", "Median error removed by a reset (error before minus after)."),
    "localization_reset_gain_m.max": ("m", "Largest error removed by a reset."),
    # planning on the robots' estimates (planner.position_source)
    "planning_pose_error_m.mean": ("m", "Mean position error of the planning robot's estimate at each `plan` "
                                        "record (its last fix, `localized` or `localization_reset`; 0 before the "
                                        "first). Under `position_source: estimated` the planner plans from it; "
                                        "under `true` it is carried but not used. `null` without a plan."),
    "planning_pose_error_m.max": ("m", "Largest such error."),
    "landing_mismatches": ("", "`landing_mismatch` records: flights planned on estimated poses whose true aim "
                               "point lies closer to rock than the planner's footprint margin, or that were cut "
                               "short or not flown (0 under `position_source: true`)."),
    "landings_inside_margin": ("", "Of those, true aim points with rock within the planner's footprint radius "
                                   "(robot radius + `planner.clearance_m`), which the plan kept free."),
    "landing_margin_shortfall_m.mean": ("m", "Mean of footprint radius minus the true clearance from rock of "
                                             "those aim points (`null` without one)."),
    "landing_margin_shortfall_m.max": ("m", "Largest such shortfall."),
    "hops_cut_short": ("", "Flights that would have come down on rock, off the map or crossed rock on their "
                           "track, and landed at the last safe point of the track instead."),
    "hop_cut_short_m.total": ("m", "Distance those flights lost, summed."),
    "hop_cut_short_m.max": ("m", "Largest distance one lost (`null` without one)."),
    "hops_aborted_no_landing": ("", "Planned flights not started: no point of the flown track past the start "
                                    "was safe to land on (the robot passes its turn)."),
    "map_cells_misplaced": ("", "Map cells marked (from an estimated pose) otherwise than their truth: "
                                "`map_free_on_rock_cells + map_rock_on_free_cells` (`map_mismatch` records)."),
    "map_free_on_rock_cells": ("", "Cells marked free floor whose truth is rock."),
    "map_rock_on_free_cells": ("", "Cells marked rock whose truth is free floor."),
    "map_misplaced_m2": ("m²", "Area of the misplaced cells."),
    "mirrors_deployed": ("", "Mirror tiles placed along the trail."),
    "bases_laid": ("", "Relay base stations laid (`base_laid`; 0 without `relays.bases`)."),
    "cable_length_m": ("m", "Cable laid between the relay bases and Base 1, all segments (slack included)."),
    "messages_cabled": ("", "Messages that came down the relay bases' cable to Base 1 (`msg_cabled`)."),
    "transit_legs": ("", "Transit legs to the front of robots called from the reserve (`transit`; "
                     "`relays.bases.strategy: reserve`)."),
    "transit_distance_m": ("m", "Distance of those legs, rolled and hopped."),
    "reserve_calls": ("", "Parked robots called forward (`reserve_called`)."),
    "beam_power_at_depth_w": ("W", "List of `{mirror, depth_m, power_w}`: the peak beamed power reaching each "
                                   "mirror (entrance first) and the mirror's depth, m."),
    "trail_depth_m": ("m", "Depth of the deepest mirror placed (0 without a trail)."),
    # robots and faults
    "robots": ("", "Robots deployed."),
    "robots_lost": ("", "Robots lost (faults and flat batteries)."),
    "faults_injected": ("", "Faults that struck (a battery running flat is a consequence and is not counted)."),
    "time_disconnected_s": ("s", "Total time with at least one working robot cut off from Base 0 (an episode "
                                 "still open at the end counts up to the end)."),
    "recovery_time_s": ("s", "Longest time from a fault cutting working robots off to the team linked again "
                             "(`recovery.time_s`); `null` without such a cut-off and `null` when the team never "
                             "reconnected."),
    "recovery.cut_offs": ("", "Cut-offs opened by a fault (loss, radio failure, Base 1 outage, mishap landing)."),
    "recovery.cut_off_s": ("s", "Time of the first such cut-off (`null` without one)."),
    "recovery.reconnected": ("", "`true` when every such cut-off ended with the team linked to Base 0 again, "
                                 "`false` when one was still open at the end, `null` without one."),
    "recovery.reconnected_s": ("s", "Time of the last reconnection (`null` unless `reconnected`)."),
    "recovery.time_s": ("s", "Longest cut-off-to-reconnection time (`null` unless `reconnected`)."),
}

#: ``timeseries.csv`` column -> (unit, definition), in column order: one row per simulation time at which a
#: headline figure changed (the state after the last record at that time).
TIMESERIES_REFERENCE: Final[dict[str, tuple[str, str]]] = {
    "t_s": ("s", "Simulation time of the row."),
    "coverage_fraction": ("", "Fraction of the reachable floor scanned so far (0..1)."),
    "explored_area_m2": ("m²", "Floor area scanned so far."),
    "max_depth_m": ("m", "Deepest point reached so far (distance into the tube along its axis, as the metric)."),
    "hops": ("", "Hops flown so far."),
    "propellant_used_kg": ("kg", "Propellant burnt so far, all robots."),
    "energy_used_wh": ("Wh", "Battery energy drawn so far, all robots."),
    "messages_sent": ("", "Messages created so far."),
    "messages_delivered": ("", "Messages delivered to Base 0 so far."),
    "bytes_delivered": ("bytes", "Bytes delivered to Base 0 so far."),
    "messages_in_flight": ("", "Messages created and neither delivered nor dropped."),
    "robots_alive": ("", "Robots deployed and not lost."),
}

#: Unit of an event field, by the end of its name (the convention every record follows).
FIELD_UNITS: Final[tuple[tuple[str, str], ...]] = (
    ("_s", "s"), ("_m", "m"), ("_m2", "m²"), ("_kg", "kg"), ("_wh", "Wh"), ("_w", "W"), ("_bytes", "bytes"),
    ("_mps", "m/s"), ("_rad", "rad"), ("_mrad", "mrad"), ("_deg", "deg"), ("_hz", "Hz"), ("_bps", "bit/s"),
)


def reference_key(key: str) -> str:
    """The :data:`METRIC_REFERENCE` entry of a flattened metrics key (its varying part in angle brackets)."""
    head, _, rest = key.partition(".")
    if head == "energy_by_activity_wh" and rest:
        return f"{head}.<activity>"
    if head == "localization_error_by_chain_m" and rest:
        return f"{head}.<chain>.{rest.rpartition('.')[2]}"
    return key


def field_unit(name: str) -> str:
    """Unit of an event field named ``name`` (``""`` for counts, names and positions)."""
    for suffix, unit in sorted(FIELD_UNITS, key=lambda p: -len(p[0])):
        if name.endswith(suffix):
            return unit
    return ""
