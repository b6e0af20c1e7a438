"""Metrics and time series: pure functions of the event log (never of live objects).

Every key :meth:`MetricsObserver.metrics` returns has its unit and definition in
:data:`spherex_des.metrics_reference.METRIC_REFERENCE` (a test fails on a key it lacks; ``docs/metrics.md`` is
rendered from it): a new figure is added in both places.

Over 400 lines: one fold of the log per record kind, kept together so that every metric reads one pass.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Sequence
from typing import Any

from spherex_des.events import Event
from spherex_des.fault_kinds import FAULT_EVENTS, RECOVERY_CAUSES, event_of
from spherex_des.metrics_reference import TIMESERIES_REFERENCE

#: The activity an event's ``energy_wh`` is booked under in ``energy_by_activity_wh``.
ENERGY_ACTIVITY: dict[str, str] = {
    "hop": "hop", "roll": "roll", "hover": "hover", "scan": "scan", "plan": "compute",
    "msg_forwarded": "radio_tx", "radio_rx": "radio_rx",
    "survival_power": "survival", "reserve_listen": "radio_rx",
}

#: Columns of ``timeseries.csv``, in order (their units and definitions: :data:`TIMESERIES_REFERENCE`).
TIMESERIES_COLUMNS: tuple[str, ...] = tuple(TIMESERIES_REFERENCE)


def percentile(values: Sequence[float], q: float) -> float | None:
    """Linear-interpolated percentile ``q`` (0..100) of ``values``; ``None`` when empty."""
    if not values:
        return None
    data = sorted(values)
    pos = (len(data) - 1) * q / 100.0
    lo = math.floor(pos)
    hi = math.ceil(pos)
    return data[lo] + (data[hi] - data[lo]) * (pos - lo)


def censored_latency(delivered_s: Sequence[float], in_flight_lower_s: Sequence[float],
                     dropped_lower_s: Sequence[float]) -> tuple[dict[str, float | None], dict[str, float | None]]:
    """Latency percentiles over every message sent, the undelivered ones censored at the end of the run.

    Parameters
    ----------
    delivered_s : sequence of float
        Latency of each delivered message, s.
    in_flight_lower_s : sequence of float
        For each message still travelling when the run ended, the time from its creation to the end, s: its
        latency is longer than that (right-censored).
    dropped_lower_s : sequence of float
        The same for each dropped message, s (it never arrives: its latency is unbounded).

    Returns
    -------
    exact : dict
        ``p50``, ``p95`` and ``max`` (linear interpolation between order statistics, as :func:`percentile`),
        s, each ``None`` unless the run decides it: every order statistic it uses is a delivered latency no
        longer than the shortest censoring time (any undelivered message therefore makes ``max`` ``None``).
    lower : dict
        The same figures with every undelivered message counted at its censoring time, s: a lower bound,
        equal to ``exact`` wherever ``exact`` is a number; ``None`` only when no message was sent.
    """
    lat = sorted(delivered_s)
    bounds = sorted([*lat, *in_flight_lower_s, *dropped_lower_s])
    n = len(bounds)
    shortest = min(in_flight_lower_s) if in_flight_lower_s else math.inf
    known = [x for x in lat if x <= shortest]  # the first order statistics, exactly

    def exact(q: float) -> float | None:
        if n == 0:
            return None
        pos = (n - 1) * q / 100.0
        lo, hi = math.floor(pos), math.ceil(pos)
        if hi >= len(known):
            return None
        return known[lo] + (known[hi] - known[lo]) * (pos - lo)

    exact_figures = {"p50": exact(50), "p95": exact(95), "max": exact(100)}
    lower = {"p50": percentile(bounds, 50), "p95": percentile(bounds, 95), "max": bounds[-1] if bounds else None}
    return exact_figures, lower


#: The event a robot loss logs; it is counted in ``faults_injected`` by its own fold, since a battery running
#: out logs it too (a consequence, not an injection).
_LOSS_EVENT = event_of("robot_loss")

#: Fault events (besides ``robot_lost``) counted in ``faults_injected``: the events of the fault kinds.
FAULT_KINDS = frozenset(FAULT_EVENTS.values()) - {_LOSS_EVENT}


#: What :meth:`_Tally.add` reads for a field a record does not have.
_ABSENT: Any = object()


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
        self.bases = 0
        self.cable_m = 0.0
        self.transits = 0
        self.transit_m = 0.0
        self.calls = 0
        self.cabled = 0
        self.recharged_wh = 0.0
        self.recharge_s = 0.0
        self.recharges = 0
        self.optical_bytes = 0
        self.optical_hops = 0
        self.resets: list[float] = []
        self.reset_gain_m: list[float] = []
        self.beam_peak_w: dict[int, float] = {}
        self.mirror_depth_m: dict[int, float] = {0: 0.0}
        self._sizes: dict[int, int] = {}
        self.latencies: list[float] = []
        self.created_at: dict[int, float] = {}
        self.dropped_created: list[float] = []
        self.iterations = 0
        self.no_hops = 0
        self.refused = 0
        self.rolls = 0
        self.roll_distance = 0.0
        self.energy_by_activity: dict[str, float] = {}
        self.loc_errors: list[float] = []
        self.loc_chain = 0
        self.loc_by_chain: dict[int, list[float]] = {}
        self.pose_error_m: dict[int, float] = {}
        self.planning_errors_m: list[float] = []
        self.margin_shortfalls_m: list[float] = []
        self.cut_short_m: list[float] = []
        self.landing_mismatches = 0
        self.aborted_landings = 0
        self.free_on_rock = 0
        self.rock_on_free = 0
        self.misplaced_m2 = 0.0
        self.rerouted = 0
        self.held = 0
        self.retransmissions = 0
        self.airtime = 0.0
        self.faults = 0
        self.cut_since: float | None = None
        self.cut_cause = ""
        self.disconnected_s = 0.0
        self.recoveries_s: list[float] = []
        self.recovery_cut_offs = 0
        self.first_cut_off_s: float | None = None
        self.last_reconnected_s: float | None = None

    def add(self, ev: Event) -> bool:
        """Fold one event in; return whether a time-series figure changed (energy booked counts as a change).

        ``hop`` and ``scan`` (the commonest records of a turn) are folded here; every other kind has its
        own method, looked up in :data:`_FOLDS` (one dictionary look-up instead of a chain of tests).
        """
        kind = ev.kind
        fields = ev.fields
        energy = fields.get("energy_wh", _ABSENT)
        booked = energy is not _ABSENT and ev.robot is not None
        if booked:
            if energy.__class__ is not float:
                energy = float(energy)
            self.energy += energy
            split = fields.get("energy_split_wh")
            by_activity = self.energy_by_activity
            if split is not None and isinstance(split, dict):
                for activity, wh in split.items():
                    by_activity[activity] = by_activity.get(activity, 0.0) + float(wh)
            else:
                activity = ENERGY_ACTIVITY.get(kind, kind)
                by_activity[activity] = by_activity.get(activity, 0.0) + energy
        if kind == "hop":
            self.hops += 1
            self.hop_distance += fields["distance_m"]
            self.propellant += fields["propellant_kg"]
            self.max_depth = max(self.max_depth, fields["depth_m"])
            return True
        if kind == "scan":
            self.coverage = fields["coverage"]
            self.explored_m2 = fields["explored_m2"]
            return True
        fold = _FOLDS.get(kind)
        if fold is None:
            return booked or (kind in _ENERGY_ONLY_KINDS and "energy_wh" in fields)
        return fold(self, ev) or booked

    def _msg_created(self, ev: Event) -> bool:
        self.sent += 1
        self.bytes_generated += ev["size_bytes"]
        self._sizes[int(ev["msg"])] = int(ev["size_bytes"])
        self.created_at[int(ev["msg"])] = ev.t
        return True

    def _msg_delivered(self, ev: Event) -> bool:
        self.delivered += 1
        self.bytes_delivered += ev["size_bytes"]
        self.latencies.append(ev["latency_s"])
        self._sizes.pop(int(ev["msg"]), None)
        self.created_at.pop(int(ev["msg"]), None)
        return True

    def _msg_dropped(self, ev: Event) -> bool:
        self.dropped += 1
        self.bytes_dropped += ev["size_bytes"]
        self._sizes.pop(int(ev["msg"]), None)
        created = self.created_at.pop(int(ev["msg"]), None)
        if created is not None:
            self.dropped_created.append(created)
        return True

    def _robot_deployed(self, ev: Event) -> bool:
        self.robots += 1
        return True

    def _robot_lost(self, ev: Event) -> bool:
        self.lost += 1
        self.faults += ev["cause"] != "battery exhausted"
        return True

    def _fault(self, ev: Event) -> bool:
        self.faults += 1
        if ev.kind == "hop_mishap":
            self.propellant += ev["propellant_kg"]
        return True

    def _team_cut_off(self, ev: Event) -> bool:
        self.cut_since = ev.t
        self.cut_cause = ev["cause"]
        if self.cut_cause in RECOVERY_CAUSES:
            self.recovery_cut_offs += 1
            if self.first_cut_off_s is None:
                self.first_cut_off_s = ev.t
        return False

    def _team_reconnected(self, ev: Event) -> bool:
        if self.cut_since is not None:
            self.disconnected_s += ev.t - self.cut_since
            if self.cut_cause in RECOVERY_CAUSES:
                self.recoveries_s.append(ev.t - self.cut_since)
                self.last_reconnected_s = ev.t
        self.cut_since = None
        return False

    def _transit(self, ev: Event) -> bool:
        self.transits += 1
        self.transit_m += float(ev["roll_m"]) + float(ev["hop_m"])
        self.propellant += float(ev["propellant_kg"])
        return True

    def _reserve_called(self, ev: Event) -> bool:
        self.calls += 1
        return False

    def _base_laid(self, ev: Event) -> bool:
        self.bases += 1
        self.cable_m += float(ev["cable_length_m"])
        return "energy_wh" in ev.fields

    def _msg_cabled(self, ev: Event) -> bool:
        self.cabled += 1
        return False

    def _mirror_placed(self, ev: Event) -> bool:
        self.mirrors += int(ev.get("tiles", 1))
        self.mirror_depth_m[int(ev["index"])] = float(ev["depth_m"])
        self._beam(ev["chain_power_w"])
        return True

    def _beam_change(self, ev: Event) -> bool:
        self._beam(ev["chain_power_w"])
        return False

    def _localization_reset(self, ev: Event) -> bool:
        if ev.robot is not None:
            self.pose_error_m[int(ev.robot)] = float(ev["error_m"])
        self.resets.append(float(ev["error_m"]))
        self.reset_gain_m.append(float(ev["error_before_m"]) - float(ev["error_m"]))
        return False

    def _recharge(self, ev: Event) -> bool:
        self.recharged_wh += float(ev["recharged_wh"])
        self.recharge_s += float(ev["duration_s"])
        self.recharges += 1
        return True

    def _iteration(self, ev: Event) -> bool:
        self.iterations = ev["k"]
        return True

    def _no_hop(self, ev: Event) -> bool:
        self.no_hops += 1
        return True

    def _roll(self, ev: Event) -> bool:
        self.rolls += 1
        self.roll_distance += ev["distance_m"]
        self.max_depth = max(self.max_depth, ev["depth_m"])
        return True

    def _hover(self, ev: Event) -> bool:
        self.propellant += ev["propellant_kg"]
        return True

    def _hop_refused(self, ev: Event) -> bool:
        self.refused += 1
        return False

    def _msg_forwarded(self, ev: Event) -> bool:
        fields = ev.fields
        if fields.get("medium") == "optical" and not fields.get("partial", False):
            self.optical_bytes += int(fields.get("size_bytes", self._sizes.get(int(fields["msg"]), 0)))
            self.optical_hops += 1
        self.retransmissions += int(fields.get("retransmissions", 0))
        self.airtime += float(fields["duration_s"])
        return "energy_wh" in fields

    def _msg_rerouted(self, ev: Event) -> bool:
        self.rerouted += 1
        return False

    def _msg_held(self, ev: Event) -> bool:
        self.held += 1
        return False

    def _plan(self, ev: Event) -> bool:
        if ev.robot is not None:  # robots start surveyed: no error before their first fix
            self.planning_errors_m.append(self.pose_error_m.get(int(ev.robot), 0.0))
        return "energy_wh" in ev.fields

    def _landing_mismatch(self, ev: Event) -> bool:
        self.landing_mismatches += 1
        if ev["clearance_m"] is not None:
            self.margin_shortfalls_m.append(float(ev["shortfall_m"]))
        if ev["aborted"]:
            self.aborted_landings += 1
        elif ev["cut_short"]:
            self.cut_short_m.append(float(ev["cut_m"]))
        return False

    def _map_mismatch(self, ev: Event) -> bool:
        self.free_on_rock += int(ev["free_on_rock_cells"])
        self.rock_on_free += int(ev["rock_on_free_cells"])
        self.misplaced_m2 += float(ev["misplaced_m2"])
        return False

    def _localized(self, ev: Event) -> bool:
        if ev.robot is not None:
            self.pose_error_m[int(ev.robot)] = float(ev["error_m"])
        self.loc_errors.append(float(ev["error_m"]))
        self.loc_chain = max(self.loc_chain, int(ev["chain"]))
        self.loc_by_chain.setdefault(int(ev["chain"]), []).append(float(ev["error_m"]))
        return False

    def _beam(self, chain_power_w: list[float]) -> None:
        """Keep the peak power seen at each mirror."""
        for k, p in enumerate(chain_power_w):
            if p > self.beam_peak_w.get(k, -1.0):
                self.beam_peak_w[k] = float(p)

    @property
    def beam_power_at_depth(self) -> list[dict[str, float]]:
        """Peak beam power at each mirror with its depth (entrance mirror first)."""
        return [{"mirror": k, "depth_m": self.mirror_depth_m.get(k, 0.0), "power_w": p}
                for k, p in sorted(self.beam_peak_w.items())]

    @property
    def in_flight(self) -> int:
        return self.sent - self.delivered - self.dropped


#: Kind -> the :class:`_Tally` method that folds it in (``hop`` and ``scan`` are folded in ``add`` itself).
_FOLDS: dict[str, Callable[[_Tally, Event], bool]] = {
    "msg_created": _Tally._msg_created, "msg_delivered": _Tally._msg_delivered, "msg_dropped": _Tally._msg_dropped,
    "robot_deployed": _Tally._robot_deployed, _LOSS_EVENT: _Tally._robot_lost,
    **{kind: _Tally._fault for kind in sorted(FAULT_KINDS)},
    "team_cut_off": _Tally._team_cut_off, "team_reconnected": _Tally._team_reconnected,
    "mirror_placed": _Tally._mirror_placed, "beam_change": _Tally._beam_change,
    "localization_reset": _Tally._localization_reset, "recharge": _Tally._recharge, "iteration": _Tally._iteration,
    "no_hop": _Tally._no_hop, "roll": _Tally._roll, "hover": _Tally._hover, "hop_refused": _Tally._hop_refused,
    "msg_forwarded": _Tally._msg_forwarded, "msg_rerouted": _Tally._msg_rerouted, "msg_held": _Tally._msg_held,
    "localized": _Tally._localized, "plan": _Tally._plan, "landing_mismatch": _Tally._landing_mismatch,
    "map_mismatch": _Tally._map_mismatch, "base_laid": _Tally._base_laid,
    "transit": _Tally._transit, "reserve_called": _Tally._reserve_called, "msg_cabled": _Tally._msg_cabled,
}

#: The kinds that end the mission or its exploration (their ``reason`` goes into the metrics).
END_KINDS: frozenset[str] = frozenset({"mission_end", "exploration_end"})

#: Kinds without a fold of their own whose energy (when they carry one) is a time-series change.
_ENERGY_ONLY_KINDS: frozenset[str] = frozenset({"survival_power", "radio_rx"})


class MetricsObserver:
    """Event-log observer that folds events into the metrics and the time series as they arrive.

    Gives the same figures as :func:`compute_metrics` and :func:`timeseries` over the whole log, without
    keeping the log in memory (long runs stream their events to disk).  A time-series row is built once, when
    the first record of a later time arrives (or at :meth:`finish`): the figures cannot have changed since
    the last change at its time, since every change of a figure is a change at the time of its record.
    """

    def __init__(self, row_sink: Callable[[dict[str, float]], None] | None = None) -> None:
        self.tally = _Tally()
        self.sim_time_s = 0.0
        self.stop_reason = ""
        self.exploration_end = ""
        self.exploration_end_s: float | None = None
        self.drain_end_s: float | None = None
        self.rows: list[dict[str, float]] = []
        self._sink = row_sink
        #: the time of the row still open (a figure changed at it), or ``None``
        self._open_t: float | None = None

    def __call__(self, ev: Event) -> None:
        t = ev.t
        if t != self._open_t and self._open_t is not None:
            # a record at a later time: the open row is final, and the figures are still those of its time
            self._flush()
        tally = self.tally
        changed = tally.add(ev)
        self.sim_time_s = t
        kind = ev.kind
        if kind in END_KINDS:
            self.end(ev)
        if changed:
            self._open_t = t

    def end(self, ev: Event) -> None:
        """Book a record of :data:`END_KINDS`: the reason and time the mission or its exploration ended."""
        if ev.kind == "mission_end":
            self.stop_reason = ev["reason"]
            self.drain_end_s = ev.t
        else:
            self.exploration_end = ev["reason"]
            self.exploration_end_s = ev.t

    def _row(self, t: float) -> dict[str, float]:
        """The time-series row of the figures now, at time ``t``."""
        tally = self.tally
        return {
            "t_s": t,
            "coverage_fraction": tally.coverage,
            "explored_area_m2": tally.explored_m2,
            "max_depth_m": tally.max_depth,
            "hops": tally.hops,
            "propellant_used_kg": tally.propellant,
            "energy_used_wh": tally.energy,
            "messages_sent": tally.sent,
            "messages_delivered": tally.delivered,
            "bytes_delivered": tally.bytes_delivered,
            "messages_in_flight": tally.sent - tally.delivered - tally.dropped,
            "robots_alive": tally.robots - tally.lost,
        }

    def _flush(self) -> None:
        """Write the open row (built now: no figure changed since its time) and close it."""
        if self._open_t is None:
            return
        row = self._row(self._open_t)
        self._open_t = None
        if self._sink is None:
            self.rows.append(row)
        else:
            self._sink(row)

    def finish(self) -> list[dict[str, float]]:
        """Flush the last row; return the kept rows (empty when rows go to a sink)."""
        self._flush()
        return self.rows

    def _recovery(self) -> dict[str, Any]:
        """The team's recovery from the faults that cut working robots off the base.

        ``cut_offs``: how many such cut-offs; ``cut_off_s``: time of the first, s (``None`` without one);
        ``reconnected``: whether every one ended with the team linked to the base again (``None`` without a
        cut-off, ``False`` when one was still open at the end of the run); ``reconnected_s``: time of the last
        reconnection, s, and ``time_s``: the longest cut-off-to-reconnection time, s, both ``None`` unless
        ``reconnected``.
        """
        tally = self.tally
        if tally.recovery_cut_offs == 0:
            return {"cut_offs": 0, "cut_off_s": None, "reconnected": None, "reconnected_s": None, "time_s": None}
        still_cut = tally.cut_since is not None and tally.cut_cause in RECOVERY_CAUSES
        reconnected = not still_cut and bool(tally.recoveries_s)
        return {"cut_offs": tally.recovery_cut_offs, "cut_off_s": tally.first_cut_off_s,
                "reconnected": reconnected,
                "reconnected_s": tally.last_reconnected_s if reconnected else None,
                "time_s": max(tally.recoveries_s) if reconnected else None}

    def _latency_all(self) -> dict[str, Any]:
        """``latency_all_s``, its lower bounds and whether censoring hid a figure (see :func:`censored_latency`)."""
        tally = self.tally
        end = self.sim_time_s
        exact, lower = censored_latency(tally.latencies, [end - t for t in tally.created_at.values()],
                                        [end - t for t in tally.dropped_created])
        return {"latency_all_s": exact, "latency_all_lower_bound_s": lower,
                "latency_censored": any(v is None for v in exact.values()) and tally.sent > 0}

    def _mismatch(self) -> dict[str, Any]:
        """What planning on the robots' estimates changed: pose errors, landings and map cells off the plan."""
        tally = self.tally
        errors, short, cut = tally.planning_errors_m, tally.margin_shortfalls_m, tally.cut_short_m
        return {
            "planning_pose_error_m": {"mean": sum(errors) / len(errors) if errors else None,
                                      "max": max(errors) if errors else None},
            "landing_mismatches": tally.landing_mismatches,
            "landings_inside_margin": len(short),
            "landing_margin_shortfall_m": {"mean": sum(short) / len(short) if short else None,
                                           "max": max(short) if short else None},
            "hops_cut_short": len(cut),
            "hop_cut_short_m": {"total": float(sum(cut)), "max": max(cut) if cut else None},
            "hops_aborted_no_landing": tally.aborted_landings,
            "map_cells_misplaced": tally.free_on_rock + tally.rock_on_free,
            "map_free_on_rock_cells": tally.free_on_rock,
            "map_rock_on_free_cells": tally.rock_on_free,
            "map_misplaced_m2": tally.misplaced_m2,
        }

    def metrics(self, run_info: dict[str, Any]) -> dict[str, Any]:
        """The headline figures; ``run_info`` supplies the facts that are not events (see
        :func:`compute_metrics`)."""
        tally = self.tally
        lat = tally.latencies
        recovery = self._recovery()
        return {
            "scenario": run_info.get("scenario"),
            "seed": run_info.get("seed"),
            "sim_time_s": self.sim_time_s,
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
            "energy_by_activity_wh": dict(sorted(tally.energy_by_activity.items())),
            "hops_refused": tally.refused,
            "rolls": tally.rolls,
            "roll_distance_m": tally.roll_distance,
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
            "latency_s": {"p50": percentile(lat, 50), "p95": percentile(lat, 95),
                          "max": max(lat) if lat else None},
            "messages_undelivered": tally.sent - tally.delivered,
            "delivered_fraction": tally.delivered / tally.sent if tally.sent else None,
            **self._latency_all(),
            "localization_error_m": {"p50": percentile(tally.loc_errors, 50),
                                     "p95": percentile(tally.loc_errors, 95),
                                     "max": max(tally.loc_errors) if tally.loc_errors else None},
            "localization_max_chain": tally.loc_chain,
            "localization_error_by_chain_m": {
                str(n): {"fixes": len(errs), "mean": sum(errs) / len(errs), "max": max(errs)}
                for n, errs in sorted(tally.loc_by_chain.items())},
            **self._mismatch(),
            "mirrors_deployed": tally.mirrors,
            "bases_laid": tally.bases,
            "cable_length_m": tally.cable_m,
            "messages_cabled": tally.cabled,
            "transit_legs": tally.transits,
            "transit_distance_m": tally.transit_m,
            "reserve_calls": tally.calls,
            "beam_power_at_depth_w": tally.beam_power_at_depth,
            "trail_depth_m": max(tally.mirror_depth_m.values()),
            "energy_recharged_wh": tally.recharged_wh,
            "recharge_time_s": tally.recharge_s,
            "recharge_sessions": tally.recharges,
            "optical_bytes": tally.optical_bytes,
            "optical_hops": tally.optical_hops,
            "localization_resets": len(tally.resets),
            "localization_reset_error_m": {"p50": percentile(tally.resets, 50),
                                           "max": max(tally.resets) if tally.resets else None},
            "localization_reset_gain_m": {"p50": percentile(tally.reset_gain_m, 50),
                                          "max": max(tally.reset_gain_m) if tally.reset_gain_m else None},
            "robots": tally.robots,
            "robots_lost": tally.lost,
            "faults_injected": tally.faults,
            "time_disconnected_s": tally.disconnected_s + (
                self.sim_time_s - tally.cut_since if tally.cut_since is not None else 0.0),
            "recovery_time_s": recovery["time_s"],
            "recovery": recovery,
            "bytes_lost": tally.bytes_generated - tally.bytes_delivered,
            "exploration_end": self.exploration_end,
            "exploration_end_s": self.exploration_end_s,
            "drain_end_s": self.drain_end_s,
            "stop_reason": self.stop_reason,
            "partial": bool(run_info.get("partial", False)),
            "version": run_info.get("version"),
        }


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
    observer = MetricsObserver()
    for ev in events:
        observer(ev)
    return observer.metrics(run_info)


def timeseries(events: Iterable[Event]) -> list[dict[str, float]]:
    """One row per simulation time at which a headline figure changed (last state at that time)."""
    observer = MetricsObserver()
    for ev in events:
        observer(ev)
    return observer.finish()
