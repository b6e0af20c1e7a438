"""Run invariants, checked as events arrive (an event-log observer) and again at the end.

- every message is in exactly one state: in flight, delivered or dropped; nothing happens to a message
  after it was delivered or dropped, and no message is delivered or dropped that was never created;
- bytes generated = bytes delivered + bytes dropped + bytes in flight, at every moment;
- propellant and battery energy never go negative;
- a lost robot does nothing any more (no hop, roll, hover, plan, scan, new message, nor a transmission from
  or to it);
- a stuck robot never hops or rolls again;
- no transmission completes over a link one of whose radios is down (a side is down while any of its
  outages lasts: outages are a union of intervals per side, :mod:`spherex_des.outages`; a link needs
  both sides of both radios, data one way and ARQ acknowledgements the other; a Base 1 outage silences
  Base 1 both ways); ``radio_restored`` is logged only when no outage of the node lasts any more.

A violation raises :class:`InvariantError` at the event that breaks it: the run fails loudly.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Final

from spherex_des.events import Event
from spherex_des.fault_kinds import event_of
from spherex_des.outages import RadioOutages

#: Kinds a robot emits only by acting; a lost robot must not emit them (nor complete a transmission, from or
#: to it: :meth:`InvariantMonitor._check_link`).
ACTIVE_KINDS: Final[frozenset[str]] = frozenset({"hop", "roll", "hover", "plan", "scan", "msg_created", "no_hop"})


#: The events of the fault kinds the monitor follows (the registry's names for them).
_LOST: Final = event_of("robot_loss")
_STUCK: Final = event_of("stuck")
_RADIO_FAILURE: Final = event_of("radio_failure")
_BASE1_OUTAGE: Final = event_of("base1_outage")

#: Kinds with a check or bookkeeping of their own (every other kind only has the sign checks).
WATCHED_KINDS: Final[frozenset[str]] = frozenset({
    _LOST, _STUCK, "hop", "roll", _RADIO_FAILURE, _BASE1_OUTAGE, "radio_restored", "msg_created",
    "msg_delivered", "msg_dropped", "msg_forwarded", "msg_held"})

#: Kinds that change the byte counters.
_BYTE_KINDS: Final[frozenset[str]] = frozenset({"msg_created", "msg_delivered", "msg_dropped"})


class InvariantError(AssertionError):
    """A run broke one of its invariants (a bug in the simulator, not bad input)."""


@dataclass
class InvariantMonitor:
    """Observer that checks the invariants on every event.

    Attributes
    ----------
    state : dict
        ``message id -> "in_flight" | "delivered" | "dropped"``.
    """

    state: dict[int, str] = field(default_factory=dict)
    size: dict[int, int] = field(default_factory=dict)
    lost: dict[int, float] = field(default_factory=dict)
    stuck: dict[int, float] = field(default_factory=dict)
    #: node name -> its radio outages (from the ``radio_failure`` and ``base1_outage`` records)
    outages: dict[str, RadioOutages] = field(default_factory=dict)
    bytes_generated: int = 0
    bytes_delivered: int = 0
    bytes_dropped: int = 0

    def _fail(self, event: Event, what: str) -> None:
        raise InvariantError(f"t={event.t}: {event.kind} (robot {event.robot}): {what}")

    def __call__(self, event: Event) -> None:
        kind = event.kind
        fields = event.fields
        robot = event.robot
        if self.lost and robot is not None and kind in ACTIVE_KINDS:
            lost_at = self.lost.get(robot)
            if lost_at is not None and event.t > lost_at:
                self._fail(event, "a lost robot acted")
        if kind in WATCHED_KINDS:
            self._watch(event, kind)
        if kind == "msg_forwarded" and (self.lost or self.outages) and not fields.get("partial"):
            # a partial hop is booked when its message completes or is dropped: a record of airtime spent
            # before, not a transmission that completes now
            self._check_link(event)
        value = fields.get("propellant_left_kg")
        if value is not None and value < 0.0:
            self._fail(event, f"propellant_left_kg = {value} < 0")
        value = fields.get("energy_left_wh")
        if value is not None and value < 0.0:
            self._fail(event, f"energy_left_wh = {value} < 0")
        if kind in _BYTE_KINDS and self.bytes_delivered + self.bytes_dropped > self.bytes_generated:
            # the byte counters change only at these kinds
            self._fail(event, "more bytes delivered or dropped than generated")

    def _watch(self, event: Event, kind: str) -> None:
        """The checks and bookkeeping of the kinds in :data:`WATCHED_KINDS`."""
        if kind == _LOST and event.robot is not None:
            self.lost.setdefault(event.robot, event.t)
        elif kind == _STUCK and event.robot is not None:
            self.stuck.setdefault(event.robot, event.t)
        elif kind in ("hop", "roll") and event.robot in self.stuck:
            self._fail(event, "a stuck robot moved")
        elif kind == _RADIO_FAILURE:
            self.outages.setdefault(str(event["node"]), RadioOutages()).add(
                str(event["radio"]), event.t, event["duration_s"])
        elif kind == _BASE1_OUTAGE:
            self.outages.setdefault("base1", RadioOutages()).add("both", event.t, event["duration_s"])
        elif kind == "radio_restored":
            node = str(event["node"])
            out = self.outages.get(node)
            if out is None or out.working(event.t) != (True, True):
                self._fail(event, f"node {node} restored while an outage of its radio lasts")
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

    def _check_link(self, event: Event) -> None:
        """A completed transmission needs both ends alive and both radios of its link working up to its end.

        What completes at the very instant of a loss or a failure was sent while the robot was alive and
        its radio still worked (the transmission whose energy emptied a battery).  A radio works when
        both its sides do (data one way, ARQ acknowledgements the other).
        """
        for role, node in (("sender", str(event["node"])), ("receiver", str(event["next"]))):
            lost_at = self.lost.get(int(node)) if node.isdigit() else None
            if lost_at is not None and event.t > lost_at:
                self._fail(event, f"the {role}, robot {node}, was lost at t={lost_at}")
            out = self.outages.get(node)
            down = out.down_before(event.t) if out is not None else ()
            if down:
                self._fail(event, f"the {role}, node {node}, had its radio down ({' and '.join(down)})")

    @property
    def bytes_in_flight(self) -> int:
        """Bytes of messages neither delivered nor dropped."""
        return sum(self.size[m] for m, s in self.state.items() if s == "in_flight")

    def summary(self) -> dict[str, int]:
        """Message and byte counts by state (for the final check and the metrics)."""
        counts = {"in_flight": 0, "delivered": 0, "dropped": 0}
        for s in self.state.values():
            counts[s] += 1
        return {
            "messages_in_flight": counts["in_flight"],
            "messages_delivered": counts["delivered"],
            "messages_dropped": counts["dropped"],
            "bytes_generated": self.bytes_generated,
            "bytes_delivered": self.bytes_delivered,
            "bytes_dropped": self.bytes_dropped,
            "bytes_in_flight": self.bytes_in_flight,
        }

    def check_end(self, metrics: dict[str, object]) -> None:
        """At the end of a run: the metrics must agree with the monitor's own bookkeeping."""
        summary = self.summary()
        if summary["bytes_generated"] != summary["bytes_delivered"] + summary["bytes_dropped"] + \
                summary["bytes_in_flight"]:
            raise InvariantError("bytes generated != delivered + dropped + in flight")
        for key, value in summary.items():
            if key in metrics and metrics[key] != value:
                raise InvariantError(f"metrics {key} = {metrics[key]} but the log says {value}")
