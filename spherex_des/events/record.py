"""One record of the event log and its ``events.jsonl`` line."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from json.encoder import encode_basestring
from typing import Any, Final

import msgspec

from spherex_des.events.float_text import float_text
from spherex_des.events.kinds import EVENT_KINDS, Category

#: The compiled encoder of single lines (the batches of ``events.jsonl`` have their own).
_LINE_ENCODER: Final = msgspec.json.Encoder()


@dataclass(frozen=True, slots=True)
class Event:
    """One record of the event log (slotted: no instance dictionary per record).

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
        """One line of ``events.jsonl`` (deterministic bytes for equal records): :func:`encode_record`'s text.

        Written by the compiled encoder; a line it cannot write, or one holding ``null`` (where it writes a
        non-finite number that :func:`encode_record` refuses), is written by :func:`encode_record` itself.
        """
        record = {"t": self.t, "kind": self.kind, "robot": self.robot, **self.fields}
        try:
            line = _LINE_ENCODER.encode(record)
        except TypeError:
            return encode_record(record)
        return encode_record(record) if b"null" in line else line.decode("utf-8")

    @classmethod
    def from_dict(cls, record: Mapping[str, Any]) -> Event:
        """Rebuild an event from a parsed ``events.jsonl`` line."""
        data = dict(record)
        t = float(data.pop("t"))
        kind = str(data.pop("kind"))
        robot = data.pop("robot")
        return cls(t, kind, None if robot is None else int(robot), data)


#: The slots of :class:`Event` set directly (the frozen dataclass's ``__init__`` goes through
#: ``object.__setattr__`` once per field, which costs more than the rest of a record's making).
_NEW = object.__new__
_SET_T, _SET_KIND, _SET_ROBOT, _SET_FIELDS = (Event.__dict__[name].__set__ for name in ("t", "kind", "robot", "fields"))


def new_event(t: float, kind: str, robot: int | None, fields: dict[str, Any]) -> Event:
    """``Event(t, kind, robot, fields)``, made by setting its four slots (the same record, still frozen).

    The way :meth:`EventLog.emit <spherex_des.events.log.EventLog.emit>` makes its record once it has checked
    the values (in its own frame, without this call); tests compare the ways of making a record.
    """
    event = _NEW(Event)
    _SET_T(event, t)
    _SET_KIND(event, kind)
    _SET_ROBOT(event, robot)
    _SET_FIELDS(event, fields)
    return event


def encode_record(record: Any) -> str:
    """One record (a JSON object) to its ``events.jsonl`` line, without the newline: the reference writer.

    Compact JSON written in Python: objects in their key order, text as it is (only ``"``, ``\\`` and control
    characters escaped, as ``json.dumps(..., ensure_ascii=False)`` does), floats as :func:`float_text`.  The
    compiled encoder of :mod:`spherex_des.events.jsonl` writes the same bytes.

    Raises
    ------
    ValueError
        For a non-finite number.
    TypeError
        For a value that is not a JSON type (``dict`` with ``str`` keys, ``list``, ``tuple``, ``str``, ``int``,
        ``float``, ``bool``, ``None``).
    """
    return "".join(_parts(record, []))


def _parts(value: Any, out: list[str]) -> list[str]:
    """Append the JSON text of ``value`` to ``out`` piece by piece; return ``out``."""
    if value is None:
        out.append("null")
    elif value is True:
        out.append("true")
    elif value is False:
        out.append("false")
    elif isinstance(value, str):
        out.append(encode_basestring(value))
    elif isinstance(value, int):
        out.append(int.__repr__(value))
    elif isinstance(value, float):
        out.append(float_text(value))
    elif isinstance(value, dict):
        out.append("{")
        for n, (key, item) in enumerate(value.items()):
            if not isinstance(key, str):
                raise TypeError(f"an event record's keys are text, not {type(key).__name__}")
            out.append("," if n else "")
            out.append(encode_basestring(key))
            out.append(":")
            _parts(item, out)
        out.append("}")
    elif isinstance(value, list | tuple):
        out.append("[")
        for n, item in enumerate(value):
            out.append("," if n else "")
            _parts(item, out)
        out.append("]")
    else:
        raise TypeError(f"cannot put {type(value).__name__} into an event record")
    return out
