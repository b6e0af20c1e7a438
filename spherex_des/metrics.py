"""Metrics and time series: pure functions of the event log (never of live objects)."""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from typing import Any

from spherex_des.events import Event

#: Columns of ``timeseries.csv``, in order.
TIMESERIES_COLUMNS: tuple[str, ...] = (
    "t_s", "coverage_fraction", "explored_area_m2", "max_depth_m", "hops", "propellant_used_kg",
    "energy_used_wh", "messages_sent", "messages_delivered", "bytes_delivered", "messages_in_flight",
    "robots_alive",
)


def percentile(values: Sequence[float], q: float) -> float | None:
    """Linear-interpolated percentile ``q`` (0..100) of ``values``; ``None`` when empty."""
    if not values:
        return None
    data = sorted(values)
    pos = (len(data) - 1) * q / 100.0
    lo = math.floor(pos)
    hi = math.ceil(pos)
    return data[lo] + (data[hi] - data[lo]) * (pos - lo)


class _Tally:
    """Running totals updated event by event (shared by metrics and the time series)."""

    def __init__(self) -> None:
        self.coverage = 0.0
        self.explored_m2 = 0.0
        self.max_depth = 0.0
        self.hops = 0
        self.hop_distance = 0.0
        self.propellant = 0.0
        self.energy = 0.0
        self.sent = 0
        self.delivered = 0
        self.dropped = 0
        self.bytes_generated = 0
        self.bytes_delivered = 0
        self.bytes_dropped = 0
        self.robots = 0
        self.lost = 0
        self.mirrors = 0
        self.latencies: list[float] = []
        self.iterations = 0
        self.no_hops = 0
        self.rerouted = 0
        self.held = 0
        self.retransmissions = 0
        self.airtime = 0.0

    def add(self, ev: Event) -> bool:
        """Fold one event in; return whether a time-series figure changed."""
        kind = ev.kind
        if ev.robot is not None and "energy_wh" in ev.fields:
            self.energy += float(ev.fields["energy_wh"])
        if kind == "hop":
            self.hops += 1
            self.hop_distance += ev["distance_m"]
            self.propellant += ev["propellant_kg"]
            self.max_depth = max(self.max_depth, ev["depth_m"])
        elif kind == "scan":
            self.coverage = ev["coverage"]
            self.explored_m2 = ev["explored_m2"]
        elif kind == "msg_created":
            self.sent += 1
            self.bytes_generated += ev["size_bytes"]
        elif kind == "msg_delivered":
            self.delivered += 1
            self.bytes_delivered += ev["size_bytes"]
            self.latencies.append(ev["latency_s"])
        elif kind == "msg_dropped":
            self.dropped += 1
            self.bytes_dropped += ev["size_bytes"]
        elif kind == "robot_deployed":
            self.robots += 1
        elif kind == "robot_lost":
            self.lost += 1
        elif kind == "mirror_placed":
            self.mirrors += 1
        elif kind == "iteration":
            self.iterations = ev["k"]
        elif kind == "no_hop":
            self.no_hops += 1
        elif kind == "msg_rerouted":
            self.rerouted += 1
            return False
        elif kind == "msg_held":
            self.held += 1
            return False
        else:
            if kind == "msg_forwarded":
                self.retransmissions += int(ev.fields.get("retransmissions", 0))
                self.airtime += float(ev["duration_s"])
            return kind == "msg_forwarded" and "energy_wh" in ev.fields
        return True

    @property
    def in_flight(self) -> int:
        return self.sent - self.delivered - self.dropped


def compute_metrics(events: Iterable[Event], run_info: dict[str, Any]) -> dict[str, Any]:
    """The headline figures of a run.

    Parameters
    ----------
    events : iterable of Event
        The run's event log.
    run_info : dict
        Facts about the run that are not events: ``scenario``, ``seed``, ``wall_time_s``,
        ``events_processed``, ``event_log_sha256``, ``version`` (copied into the result).
    """
    tally = _Tally()
    sim_time = 0.0
    stop_reason = ""
    exploration_end = ""
    for ev in events:
        tally.add(ev)
        sim_time = ev.t
        if ev.kind == "mission_end":
            stop_reason = ev["reason"]
        elif ev.kind == "exploration_end":
            exploration_end = ev["reason"]
    lat = tally.latencies
    out: dict[str, Any] = {
        "scenario": run_info.get("scenario"),
        "seed": run_info.get("seed"),
        "sim_time_s": sim_time,
        "wall_time_s": run_info.get("wall_time_s"),
        "events_processed": run_info.get("events_processed"),
        "event_records": run_info.get("event_records"),
        "event_log_sha256": run_info.get("event_log_sha256"),
        "coverage_fraction": tally.coverage,
        "explored_area_m2": tally.explored_m2,
        "max_depth_m": tally.max_depth,
        "hops": tally.hops,
        "hop_distance_m": tally.hop_distance,
        "iterations": tally.iterations,
        "propellant_used_kg": tally.propellant,
        "energy_used_wh": tally.energy,
        "messages_sent": tally.sent,
        "messages_delivered": tally.delivered,
        "messages_dropped": tally.dropped,
        "messages_in_flight": tally.in_flight,
        "bytes_generated": tally.bytes_generated,
        "bytes_delivered": tally.bytes_delivered,
        "bytes_dropped": tally.bytes_dropped,
        "bytes_in_flight": tally.bytes_generated - tally.bytes_delivered - tally.bytes_dropped,
        "messages_rerouted": tally.rerouted,
        "messages_held": tally.held,
        "packet_retransmissions": tally.retransmissions,
        "radio_airtime_s": tally.airtime,
        "latency_s": {"p50": percentile(lat, 50), "p95": percentile(lat, 95), "max": max(lat) if lat else None},
        "mirrors_deployed": tally.mirrors,
        "robots": tally.robots,
        "robots_lost": tally.lost,
        "exploration_end": exploration_end,
        "stop_reason": stop_reason,
        "partial": bool(run_info.get("partial", False)),
        "version": run_info.get("version"),
    }
    return out


def timeseries(events: Iterable[Event]) -> list[dict[str, float]]:
    """One row per simulation time at which a headline figure changed (last state at that time)."""
    tally = _Tally()
    rows: list[dict[str, float]] = []
    for ev in events:
        if not tally.add(ev):
            continue
        row = {
            "t_s": ev.t,
            "coverage_fraction": tally.coverage,
            "explored_area_m2": tally.explored_m2,
            "max_depth_m": tally.max_depth,
            "hops": tally.hops,
            "propellant_used_kg": tally.propellant,
            "energy_used_wh": tally.energy,
            "messages_sent": tally.sent,
            "messages_delivered": tally.delivered,
            "bytes_delivered": tally.bytes_delivered,
            "messages_in_flight": tally.in_flight,
            "robots_alive": tally.robots - tally.lost,
        }
        if rows and rows[-1]["t_s"] == ev.t:
            rows[-1] = row
        else:
            rows.append(row)
    return rows
