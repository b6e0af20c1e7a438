"""The append-only event log: the only thing components write to."""

from __future__ import annotations

from collections.abc import Callable, Iterator
from typing import Any

from spherex_des.events.kinds import EVENT_KINDS
from spherex_des.events.record import _NEW, _SET_FIELDS, _SET_KIND, _SET_ROBOT, _SET_T, Event
from spherex_des.events.values import _jsonable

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

    def emit(self, t: float, kind: str, robot: int | None = None, /, **fields: Any) -> Event:
        """Append one record and return it.

        ``t``, ``kind`` and ``robot`` are positional only: a call's keywords are then matched against no
        parameter name (Python compares each keyword with every name it could bind, one record's fields
        against three names), and are all fields.  None of them may be named ``t``, ``kind`` or ``robot``
        (the record's own keys).

        Raises
        ------
        KeyError
            If ``kind`` is not registered.
        ValueError
            If a required field is missing or time runs backwards.
        TypeError
            If a field is named ``t``, ``kind`` or ``robot``.
        """
        spec = EVENT_KINDS.get(kind)
        if spec is None:
            raise KeyError(f"unknown event kind {kind!r}")
        if not fields.keys() >= spec.required_set:
            missing = [name for name in spec.required if name not in fields]
            raise ValueError(f"event {kind!r} lacks fields {missing}")
        if "t" in fields or "kind" in fields or "robot" in fields:
            taken = [name for name in ("t", "kind", "robot") if name in fields]
            raise TypeError(f"event {kind!r}: a field cannot be named {taken[0]!r} (a key of every record)")
        if t.__class__ is not float:
            t = float(t)
        if not (t >= self._last_t and t - t == 0.0):
            if t - t != 0.0:
                raise ValueError(f"event {kind!r} at non-finite time t={t}")
            raise ValueError(f"event {kind!r} at t={t} is earlier than the last record t={self._last_t}")
        self._last_t = t
        # ``fields`` is this call's own dict: plain finite floats, ints and strings stay, the rest is converted.
        # ``x - x`` is 0.0 (false) for a finite float and nan (true) for inf and nan.
        for name, value in fields.items():
            cls = value.__class__
            if cls is float:
                if value - value:
                    _jsonable(value)   # raises the non-finite error
            elif cls is list or cls is tuple:   # the list branch of ``_jsonable``: a copy, in this frame
                for v in value:
                    if v.__class__ is not float or v - v:
                        fields[name] = _jsonable(value)
                        break
                else:
                    fields[name] = list(value)
            elif cls is not int and cls is not str and value is not None:
                fields[name] = _jsonable(value)
        event = _NEW(Event)   # :func:`new_event`, in this frame
        _SET_T(event, t)
        _SET_KIND(event, kind)
        _SET_ROBOT(event, robot if robot is None or robot.__class__ is int else int(robot))
        _SET_FIELDS(event, fields)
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
