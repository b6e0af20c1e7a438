"""The observers' fast paths (kind dispatch in the metrics tally, fewer tests in the invariant monitor)
against the code they replace, on random streams of every event kind and on real runs."""

from __future__ import annotations

import random
from typing import Any

import pytest

from spherex_des import load_scenario
from spherex_des.events import EVENT_KINDS, Event, EventLog
from spherex_des.invariants import ACTIVE_KINDS, InvariantError, InvariantMonitor
from spherex_des.metrics import ENERGY_ACTIVITY, FAULT_KINDS, RECOVERY_CAUSES, MetricsObserver, _Tally
from spherex_des.outages import RadioOutages
from spherex_des.simulation import Simulation


class ReferenceTally(_Tally):
    """:class:`_Tally` with ``add`` as first written (energy booked being a change of a figure)."""

    def add(self, ev: Event) -> bool:
        """The fold as first written, and whether it booked energy (a change of ``energy_used_wh``)."""
        booked = ev.robot is not None and "energy_wh" in ev.fields
        return self.first_written(ev) or booked

    def first_written(self, ev: Event) -> bool:
        """The fold as first written: one chain of tests on the kind."""
        kind = ev.kind
        if ev.robot is not None and "energy_wh" in ev.fields:
            energy = float(ev.fields["energy_wh"])
            self.energy += energy
            split = ev.fields.get("energy_split_wh")
            parts = split.items() if isinstance(split, dict) else [(ENERGY_ACTIVITY.get(kind, kind), energy)]
            for activity, wh in parts:
                self.energy_by_activity[activity] = self.energy_by_activity.get(activity, 0.0) + float(wh)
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
            self._sizes[int(ev["msg"])] = int(ev["size_bytes"])
            self.created_at[int(ev["msg"])] = ev.t
        elif kind == "msg_delivered":
            self.delivered += 1
            self.bytes_delivered += ev["size_bytes"]
            self.latencies.append(ev["latency_s"])
            self._sizes.pop(int(ev["msg"]), None)
            self.created_at.pop(int(ev["msg"]), None)
        elif kind == "msg_dropped":
            self.dropped += 1
            self.bytes_dropped += ev["size_bytes"]
            self._sizes.pop(int(ev["msg"]), None)
            created = self.created_at.pop(int(ev["msg"]), None)
            if created is not None:
                self.dropped_created.append(created)
        elif kind == "robot_deployed":
            self.robots += 1
        elif kind == "robot_lost":
            self.lost += 1
            self.faults += ev["cause"] != "battery exhausted"
        elif kind in FAULT_KINDS:
            self.faults += 1
            if kind == "hop_mishap":
                self.propellant += ev["propellant_kg"]
        elif kind == "team_cut_off":
            self.cut_since = ev.t
            self.cut_cause = ev["cause"]
            if self.cut_cause in RECOVERY_CAUSES:
                self.recovery_cut_offs += 1
                if self.first_cut_off_s is None:
                    self.first_cut_off_s = ev.t
            return False
        elif kind == "team_reconnected":
            if self.cut_since is not None:
                self.disconnected_s += ev.t - self.cut_since
                if self.cut_cause in RECOVERY_CAUSES:
                    self.recoveries_s.append(ev.t - self.cut_since)
                    self.last_reconnected_s = ev.t
            self.cut_since = None
            return False
        elif kind == "mirror_placed":
            self.mirrors += int(ev.get("tiles", 1))
            self.mirror_depth_m[int(ev["index"])] = float(ev["depth_m"])
            self._beam(ev["chain_power_w"])
        elif kind == "beam_change":
            self._beam(ev["chain_power_w"])
            return False
        elif kind == "localization_reset":
            if ev.robot is not None:
                self.pose_error_m[int(ev.robot)] = float(ev["error_m"])
            self.resets.append(float(ev["error_m"]))
            self.reset_gain_m.append(float(ev["error_before_m"]) - float(ev["error_m"]))
            return False
        elif kind == "recharge":
            self.recharged_wh += float(ev["recharged_wh"])
            self.recharge_s += float(ev["duration_s"])
            self.recharges += 1
        elif kind == "iteration":
            self.iterations = ev["k"]
        elif kind == "no_hop":
            self.no_hops += 1
        elif kind == "roll":
            self.rolls += 1
            self.roll_distance += ev["distance_m"]
            self.max_depth = max(self.max_depth, ev["depth_m"])
        elif kind == "hover":
            self.propellant += ev["propellant_kg"]
        elif kind == "hop_refused":
            self.refused += 1
            return False
        elif kind == "msg_forwarded":
            if ev.get("medium") == "optical" and not ev.get("partial", False):
                self.optical_bytes += int(ev.get("size_bytes", self._sizes.get(int(ev["msg"]), 0)))
                self.optical_hops += 1
            self.retransmissions += int(ev.fields.get("retransmissions", 0))
            self.airtime += float(ev["duration_s"])
            return "energy_wh" in ev.fields
        elif kind == "msg_rerouted":
            self.rerouted += 1
            return False
        elif kind == "msg_held":
            self.held += 1
            return False
        elif kind == "plan":
            if ev.robot is not None:
                self.planning_errors_m.append(self.pose_error_m.get(int(ev.robot), 0.0))
            return "energy_wh" in ev.fields
        elif kind == "landing_mismatch":
            self.landing_mismatches += 1
            if ev["clearance_m"] is not None:
                self.margin_shortfalls_m.append(float(ev["shortfall_m"]))
            if ev["aborted"]:
                self.aborted_landings += 1
            elif ev["cut_short"]:
                self.cut_short_m.append(float(ev["cut_m"]))
            return False
        elif kind == "base_laid":
            self.bases += 1
            self.cable_m += float(ev["cable_length_m"])
            return "energy_wh" in ev.fields
        elif kind == "msg_cabled":
            self.cabled += 1
            return False
        elif kind == "transit":
            self.transits += 1
            self.transit_m += float(ev["roll_m"]) + float(ev["hop_m"])
            self.propellant += float(ev["propellant_kg"])
            return True
        elif kind == "reserve_called":
            self.calls += 1
            return False
        elif kind == "map_mismatch":
            self.free_on_rock += int(ev["free_on_rock_cells"])
            self.rock_on_free += int(ev["rock_on_free_cells"])
            self.misplaced_m2 += float(ev["misplaced_m2"])
            return False
        elif kind == "localized":
            if ev.robot is not None:
                self.pose_error_m[int(ev.robot)] = float(ev["error_m"])
            self.loc_errors.append(float(ev["error_m"]))
            self.loc_chain = max(self.loc_chain, int(ev["chain"]))
            self.loc_by_chain.setdefault(int(ev["chain"]), []).append(float(ev["error_m"]))
            return False
        else:
            return kind in ("survival_power", "radio_rx") and "energy_wh" in ev.fields
        return True


class ReferenceObserver(MetricsObserver):
    """:class:`MetricsObserver` with the reference tally and ``__call__`` as first written: a row built at
    every record that changes a figure, written when one at a later time changes a figure again."""

    def __init__(self) -> None:
        super().__init__()
        self.tally = ReferenceTally()
        self._pending: dict[str, float] | None = None

    def __call__(self, ev: Event) -> None:
        tally = self.tally
        changed = tally.add(ev)
        t = ev.t
        self.sim_time_s = t
        if ev.kind == "mission_end":
            self.stop_reason = ev["reason"]
            self.drain_end_s = t
        elif ev.kind == "exploration_end":
            self.exploration_end = ev["reason"]
            self.exploration_end_s = t
        if not changed:
            return
        if self._pending is not None and self._pending["t_s"] != t:
            self.rows.append(self._pending)
        self._pending = {
            "t_s": t, "coverage_fraction": tally.coverage, "explored_area_m2": tally.explored_m2,
            "max_depth_m": tally.max_depth, "hops": tally.hops, "propellant_used_kg": tally.propellant,
            "energy_used_wh": tally.energy, "messages_sent": tally.sent, "messages_delivered": tally.delivered,
            "bytes_delivered": tally.bytes_delivered,
            "messages_in_flight": tally.sent - tally.delivered - tally.dropped,
            "robots_alive": tally.robots - tally.lost,
        }

    def finish(self) -> list[dict[str, float]]:
        if self._pending is not None:
            self.rows.append(self._pending)
            self._pending = None
        return self.rows


class ReferenceMonitor(InvariantMonitor):
    """:class:`InvariantMonitor` with ``__call__`` written plainly: every check on every record."""

    def __call__(self, event: Event) -> None:
        kind = event.kind
        lost_at = self.lost.get(event.robot) if event.robot is not None else None
        if lost_at is not None and event.t > lost_at and kind in ACTIVE_KINDS:
            self._fail(event, "a lost robot acted")
        if kind == "robot_lost" and event.robot is not None:
            self.lost.setdefault(event.robot, event.t)
        elif kind == "robot_stuck" and event.robot is not None:
            self.stuck.setdefault(event.robot, event.t)
        elif kind in ("hop", "roll") and event.robot in self.stuck:
            self._fail(event, "a stuck robot moved")
        elif kind == "radio_failure":
            self.outages.setdefault(str(event["node"]), RadioOutages()).add(
                str(event["radio"]), event.t, event["duration_s"])
        elif kind == "base1_outage":
            self.outages.setdefault("base1", RadioOutages()).add("both", event.t, event["duration_s"])
        elif kind == "radio_restored":
            out = self.outages.get(str(event["node"]))
            if out is None or out.working(event.t) != (True, True):
                self._fail(event, f"node {event['node']} restored while an outage of its radio lasts")
        elif kind == "msg_created":
            msg = int(event["msg"])
            if msg in self.state:
                self._fail(event, f"message {msg} created twice")
            self.state[msg] = "in_flight"
            self.size[msg] = int(event["size_bytes"])
            self.bytes_generated += self.size[msg]
        elif kind in ("msg_delivered", "msg_dropped"):
            msg = int(event["msg"])
            if self.state.get(msg) != "in_flight":
                self._fail(event, f"message {msg} is {self.state.get(msg, 'unknown')}, not in flight")
            if int(event["size_bytes"]) != self.size[msg]:
                self._fail(event, f"message {msg} changed size")
            if kind == "msg_delivered":
                self.state[msg] = "delivered"
                self.bytes_delivered += self.size[msg]
            else:
                self.state[msg] = "dropped"
                self.bytes_dropped += self.size[msg]
        elif kind in ("msg_forwarded", "msg_held") and self.state.get(int(event["msg"])) != "in_flight":
            self._fail(event, f"message {event['msg']} moved while not in flight")
        if kind == "msg_forwarded" and not event.get("partial"):
            # a completed transmission: both ends alive and both radios up until it ended
            for role, node in (("sender", str(event["node"])), ("receiver", str(event["next"]))):
                robot_lost_at = self.lost.get(int(node)) if node.isdigit() else None
                if robot_lost_at is not None and event.t > robot_lost_at:
                    self._fail(event, f"the {role}, robot {node}, was lost at t={robot_lost_at}")
                out = self.outages.get(node)
                down = [side for side in ("tx", "rx") if out is not None
                        and any(start < event.t <= end for start, end in out.spans[side])]
                if down:
                    self._fail(event, f"the {role}, node {node}, had its radio down ({' and '.join(down)})")
        for name in ("propellant_left_kg", "energy_left_wh"):
            value = event.get(name)
            if value is not None and value < 0.0:
                self._fail(event, f"{name} = {value} < 0")
        if self.bytes_delivered + self.bytes_dropped > self.bytes_generated:
            self._fail(event, "more bytes delivered or dropped than generated")


INTS = {"msg", "size_bytes", "k", "index", "chain", "hops", "tiles", "retransmissions", "new_cells", "mirrors",
        "held_bytes", "queued_bytes", "robots", "seed", "donor", "donor_stock_left"}
STRINGS = {"cause", "reason", "node", "next", "old_next", "new_next", "radio", "medium", "src", "dst", "state",
           "mode", "scenario", "mirror", "mishap", "observer", "target"}
LISTS = {"at", "from", "to", "estimate", "truth", "chain_power_w", "edges", "lit"}


def field_value(name: str, rng: random.Random) -> Any:
    """A value of the type a field of this name carries, from a small range (so that states collide)."""
    if name in INTS:
        return rng.randint(0, 5) * (1000 if name.endswith("bytes") else 1)
    if name in STRINGS:
        return rng.choice({"radio": ["tx", "rx", "both"], "medium": ["optical", "radio"],
                           "cause": ["battery exhausted", "robot_loss", "fault", "moved"]}.get(
                               name, ["base1", "1", "2", "3", "x"]))
    if name in LISTS:
        return [rng.uniform(0.0, 10.0) for _ in range(rng.randint(0, 3))]
    return rng.choice([rng.uniform(-0.1, 5.0), 0.0, 1.0])


def random_stream(n: int, seed: int) -> list[Event]:
    """``n`` records of random kinds with their required fields and, at times, the optional ones."""
    rng = random.Random(seed)
    kinds = sorted(EVENT_KINDS)
    events, t = [], 0.0
    for _ in range(n):
        kind = rng.choice(kinds)
        fields = {name: field_value(name, rng) for name in EVENT_KINDS[kind].required}
        for name, value in (("energy_wh", rng.uniform(0.0, 1.0)), ("partial", rng.random() < 0.5),
                            ("energy_split_wh", {"radio_tx": 0.25, "compute": 0.5}), ("tiles", 2),
                            ("retransmissions", 3), ("size_bytes", 2000), ("medium", "optical"),
                            ("energy_left_wh", rng.uniform(-0.1, 1.0)), ("propellant_left_kg", 0.5)):
            if rng.random() < 0.15:
                fields[name] = value
        t += rng.choice([0.0, 0.0, 0.5, 1.0])
        events.append(Event(t, kind, rng.choice([None, 1, 2, 3]), fields))
    return events


def monitor_stream(n: int, seed: int) -> list[Event]:
    """A mostly consistent stream (messages created before they move, robots lost, stuck, radios failing)
    with a rare broken record, so that each check is reached before the first violation."""
    rng = random.Random(seed)
    events: list[Event] = []
    sizes: dict[int, int] = {}
    t, next_msg = 0.0, 0
    for _ in range(n):
        t += rng.choice([0.0, 0.5, 1.0])
        robot = rng.choice([None, 1, 2, 3])
        node, nxt = rng.choice(["1", "2", "3", "base1"]), rng.choice(["1", "2", "3", "base1", "base0"])
        broken = rng.random() < 0.01
        roll = rng.random()
        if roll < 0.15 or not sizes:
            sizes[next_msg] = rng.randint(1, 9) * 100
            kind, fields = "msg_created", {"msg": next_msg, "src": node, "dst": "base0", "size_bytes": sizes[next_msg]}
            next_msg += 1
        elif roll < 0.55:
            msg = rng.choice(sorted(sizes)) if not broken else next_msg + 7
            kind = rng.choice(["msg_forwarded", "msg_forwarded", "msg_held"])
            fields = {"msg": msg, "node": str(robot) if rng.random() < 0.7 else node, "next": nxt,
                      "duration_s": 1.0, "reason": "queue"}
            if rng.random() < 0.3:
                fields["partial"] = rng.random() < 0.5
        elif roll < 0.65:
            msg = rng.choice(sorted(sizes))
            kind = rng.choice(["msg_delivered", "msg_dropped"])
            fields = {"msg": msg, "src": node, "node": node, "size_bytes": sizes.pop(msg) + (1 if broken else 0),
                      "latency_s": 1.0, "hops": 1, "reason": "x"}
        elif roll < 0.72:
            kind = rng.choice(["robot_lost", "robot_stuck"])
            fields = {"cause": "fault", "at": [0.0, 0.0, 0.0]}
        elif roll < 0.8:
            kind = rng.choice(["radio_failure", "radio_restored", "base1_outage"])
            fields = {"node": node, "radio": rng.choice(["tx", "rx", "both"]), "duration_s": 5.0}
        else:
            kind = rng.choice(["hop", "roll", "scan", "no_hop", "plan", "recharge", "hover"])
            fields = {name: field_value(name, rng) for name in EVENT_KINDS[kind].required}
            fields["energy_left_wh" if rng.random() < 0.5 else "propellant_left_kg"] = -0.1 if broken else 0.5
        events.append(Event(t, kind, robot, fields))
    return events


def outcome(monitor: InvariantMonitor, event: Event) -> str:
    try:
        monitor(event)
    except InvariantError as exc:
        return str(exc)
    return ""


@pytest.mark.parametrize("seed", range(6))
def test_the_tally_gives_the_reference_metrics_and_rows(seed: int) -> None:
    events = random_stream(3000, seed)
    fast, reference = MetricsObserver(), ReferenceObserver()
    for event in events:
        fast(event)
        reference(event)
    assert fast.metrics({}) == reference.metrics({})
    assert fast.finish() == reference.finish()
    assert vars(fast.tally) == vars(reference.tally)
    streamed: list[dict[str, float]] = []
    sinking = MetricsObserver(streamed.append)
    for event in events:
        sinking(event)
    assert sinking.finish() == [] and streamed == reference.rows


@pytest.mark.parametrize("seed", range(60))
def test_the_monitor_raises_the_reference_errors(seed: int) -> None:
    fast, reference = InvariantMonitor(), ReferenceMonitor()
    stream = random_stream(400, seed) if seed % 4 == 0 else monitor_stream(600, seed)
    for event in stream:
        expected = outcome(reference, event)
        assert outcome(fast, event) == expected
        if expected:
            return   # after a violation the run is over
        assert vars(fast) == vars(reference)


def test_real_runs_give_the_reference_tally_and_keep_the_invariants() -> None:
    scenario = load_scenario("lunar_pit_mirrors", ["mission.max_iterations=3", "robots.count=5",
                                                   "faults=[{kind: robot_loss, robot: 2, t_s: 200}]"])
    events = Simulation(scenario).run().events
    assert len({e.kind for e in events}) >= 12
    fast, reference = MetricsObserver(), ReferenceObserver()
    monitor, reference_monitor = InvariantMonitor(), ReferenceMonitor()
    log = EventLog()
    for observer in (fast, reference, monitor, reference_monitor):
        log.subscribe(observer)
    for e in events:
        log.emit(e.t, e.kind, e.robot, **e.fields)
    assert fast.metrics({}) == reference.metrics({}) and fast.finish() == reference.finish()
    assert vars(monitor) == vars(reference_monitor)
