"""Event records and the append-only event log.

Components never print and never keep statistics: they *emit* events into the run's
:class:`EventLog`.  The terminal timeline, ``events.jsonl``, the metrics and the time series are
all rendered from these records afterwards (or, for the timeline, by an observer as they arrive).

Every record has ``t`` (simulation time, s), ``kind`` and ``robot`` (the robot id, or ``None``
for team-level events) plus the fields its kind declares in :data:`EVENT_KINDS`.  Positions are
``[x, y, z]`` lists in metres in the map frame.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, Final, Literal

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
    # sensing
    "scan": KindSpec("sensing", ("at", "new_cells", "explored_m2", "coverage", "energy_wh")),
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
    "mirror_handover": KindSpec("relays", ("donor", "tiles", "donor_stock_left")),
    "localization_reset": KindSpec("relays", ("mirror", "estimate", "truth", "error_m", "error_before_m", "chain")),
}


def _jsonable(value: Any) -> Any:
    """Convert numpy scalars/arrays and tuples into plain JSON types.

    The exact built-in types come first (one type test each, no ABC checks): most fields are plain
    floats, ints, strings and short lists of floats.  Everything else takes :func:`_jsonable_other`.
    """
    cls = value.__class__
    if cls is float:
        if value - value != 0.0:   # inf or nan
            raise ValueError(f"non-finite number {value!r} in an event")
        return value
    if cls is str or cls is int or cls is bool or value is None:
        return value
    if cls is list or cls is tuple:
        return [v if v.__class__ is float and v - v == 0.0 else _jsonable(v) for v in value]
    if cls is dict:
        return {str(k): _jsonable(v) for k, v in value.items()}
    return _jsonable_other(value)


def _jsonable_other(value: Any) -> Any:
    """:func:`_jsonable` for subclasses of the built-in types, other mappings and sequences, numpy values."""
    if isinstance(value, bool | str) or value is None:
        return value
    if isinstance(value, int):
        return int(value)
    if isinstance(value, float):
        if not math.isfinite(value):
            raise ValueError(f"non-finite number {value!r} in an event")
        return value
    if isinstance(value, Mapping):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, Sequence):
        return [_jsonable(v) for v in value]
    # numpy scalars and arrays
    item = getattr(value, "tolist", None)
    if item is not None:
        return _jsonable(item())
    raise TypeError(f"cannot put {type(value).__name__} into an event record")


@dataclass(frozen=True)
class Event:
    """One record of the event log.

    Attributes
    ----------
    t : float
        Simulation time, s.
    kind : str
        Event kind (a key of :data:`EVENT_KINDS`).
    robot : int or None
        Robot id, or ``None`` for team/base events.
    fields : dict
        Kind-specific fields (JSON-compatible values only).
    """

    t: float
    kind: str
    robot: int | None
    fields: dict[str, Any] = field(default_factory=dict)

    def __getitem__(self, key: str) -> Any:
        return self.fields[key]

    def get(self, key: str, default: Any = None) -> Any:
        """Return a field, or ``default`` when absent."""
        return self.fields.get(key, default)

    @property
    def category(self) -> Category:
        """The timeline category of this event's kind."""
        return EVENT_KINDS[self.kind].category

    def to_dict(self) -> dict[str, Any]:
        """The record as a JSON object: ``t``, ``kind``, ``robot``, then the fields."""
        out: dict[str, Any] = {"t": self.t, "kind": self.kind, "robot": self.robot}
        out.update(self.fields)
        return out

    def to_json(self) -> str:
        """One line of ``events.jsonl`` (deterministic bytes for equal records).

        The line of the latest record encoded is kept: the run's hasher and its ``events.jsonl``
        writer both ask for it, one after the other, and the record is encoded once.
        """
        last = _LAST_LINE[0]
        if last[0] is self:
            return last[1]
        line = _ENCODE(self.to_dict())
        _LAST_LINE[0] = (self, line)   # one assignment: the pair stays consistent between threads
        return line

    @classmethod
    def from_dict(cls, record: Mapping[str, Any]) -> Event:
        """Rebuild an event from a parsed ``events.jsonl`` line."""
        data = dict(record)
        t = float(data.pop("t"))
        kind = str(data.pop("kind"))
        robot = data.pop("robot")
        return cls(t, kind, None if robot is None else int(robot), data)


#: ``json.dumps(..., separators=(",", ":"), ensure_ascii=False, allow_nan=False)`` with the encoder built once.
#: Records are trees of fresh lists and dicts (:func:`_jsonable`), so the circular-reference check is off.
_ENCODE: Final[Callable[[Any], str]] = json.JSONEncoder(separators=(",", ":"), ensure_ascii=False,
                                                        allow_nan=False, check_circular=False).encode

#: ``[(record, its line)]`` of the latest :meth:`Event.to_json` (records are frozen: the line cannot go stale).
_LAST_LINE: list[tuple[object, str]] = [(None, "")]

Observer = Callable[[Event], None]


class EventLog:
    """Append-only, typed event log; the only thing components write to.

    Observers registered with :meth:`subscribe` see every record as it is appended (the
    terminal timeline and the streaming ``events.jsonl`` writer are observers).  With
    ``keep=False`` records are passed to observers but not kept in memory (long runs).

    Parameters
    ----------
    keep : bool
        Keep records in memory (default ``True``).
    """

    def __init__(self, keep: bool = True) -> None:
        self._records: list[Event] = []
        self._observers: list[Observer] = []
        self._keep = keep
        self._count = 0
        self._last_t = 0.0

    def subscribe(self, observer: Observer) -> None:
        """Call ``observer(event)`` for every record appended from now on."""
        self._observers.append(observer)

    def emit(self, t: float, kind: str, robot: int | None = None, **fields: Any) -> Event:
        """Append one record and return it.

        Raises
        ------
        KeyError
            If ``kind`` is not registered.
        ValueError
            If a required field is missing or time runs backwards.
        """
        spec = EVENT_KINDS.get(kind)
        if spec is None:
            raise KeyError(f"unknown event kind {kind!r}")
        if not fields.keys() >= spec.required_set:
            missing = [name for name in spec.required if name not in fields]
            raise ValueError(f"event {kind!r} lacks fields {missing}")
        t = float(t)
        if t < self._last_t:
            raise ValueError(f"event {kind!r} at t={t} is earlier than the last record t={self._last_t}")
        self._last_t = t
        event = Event(t, kind, None if robot is None else int(robot),
                      {k: v if v.__class__ is float and v - v == 0.0 else _jsonable(v) for k, v in fields.items()})
        if self._keep:
            self._records.append(event)
        self._count += 1
        for observer in self._observers:
            observer(event)
        return event

    def __len__(self) -> int:
        return self._count

    def __iter__(self) -> Iterator[Event]:
        return iter(self._records)

    @property
    def keeps_records(self) -> bool:
        """Whether records are kept in memory."""
        return self._keep

    @property
    def records(self) -> list[Event]:
        """A copy of the kept records."""
        return list(self._records)


def read_jsonl(lines: Iterable[str]) -> list[Event]:
    """Parse ``events.jsonl`` lines back into events (a round trip of :meth:`Event.to_json`)."""
    return [Event.from_dict(json.loads(line)) for line in lines if line.strip()]


class JsonlHasher:
    """Observer that keeps the SHA-256 of the ``events.jsonl`` bytes the log would produce."""

    def __init__(self) -> None:
        import hashlib

        self._hash = hashlib.sha256()

    def __call__(self, event: Event) -> None:
        self._hash.update((event.to_json() + "\n").encode("utf-8"))

    def hexdigest(self) -> str:
        """Hex digest of everything seen so far."""
        return self._hash.hexdigest()
