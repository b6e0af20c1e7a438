"""The event log: registered kinds only, required fields, monotone time, JSON round trip."""

from __future__ import annotations

import numpy as np
import pytest

from spherex_des.events import Event, EventLog, JsonlHasher, read_jsonl


def test_emit_and_observe() -> None:
    log = EventLog()
    seen: list[Event] = []
    log.subscribe(seen.append)
    ev = log.emit(1.5, "robot_lost", 3, cause="robot_loss")
    assert seen == [ev]
    assert [(e.t, e.kind, e.robot) for e in log] == [(1.5, "robot_lost", 3)]
    assert ev.category == "faults"


def test_unknown_kind_missing_field_and_time_reversal_are_bugs() -> None:
    log = EventLog()
    with pytest.raises(KeyError):
        log.emit(0.0, "teleport", 1)
    with pytest.raises(ValueError, match="lacks fields"):
        log.emit(0.0, "robot_lost", 1)
    log.emit(5.0, "robot_lost", 1, cause="x")
    with pytest.raises(ValueError, match="earlier"):
        log.emit(4.0, "robot_lost", 2, cause="x")


def test_every_keyword_is_a_field_and_the_record_keys_are_not_fields() -> None:
    log = EventLog()
    # t, kind and robot are positional only: the keywords are the fields, in the order given
    ev = log.emit(2.0, "hop_refused", 4, reason="rock", target=[1.0, 2.0])
    assert (ev.t, ev.kind, ev.robot, list(ev.fields)) == (2.0, "hop_refused", 4, ["reason", "target"])
    assert log.emit(3.0, "iteration", None, k=1) == Event(3.0, "iteration", None, {"k": 1})
    for name in ("t", "kind", "robot"):
        with pytest.raises(TypeError, match=f"named '{name}'"):
            log.emit(4.0, "robot_lost", 1, cause="x", **{name: 1})
    assert len(log) == 2   # nothing of a refused record was kept


def test_json_line_is_deterministic_and_round_trips() -> None:
    log = EventLog()
    ev = log.emit(2.25, "robot_deployed", 4, at=np.array([1.0, 2.5, 0.0]))
    line = ev.to_json()
    assert line == '{"t":2.25,"kind":"robot_deployed","robot":4,"at":[1.0,2.5,0.0]}'
    (back,) = read_jsonl([line])
    assert back == ev
    team = log.emit(3.0, "iteration", None, k=np.int64(1))
    assert team.to_json() == '{"t":3.0,"kind":"iteration","robot":null,"k":1}'


def test_non_finite_values_are_refused() -> None:
    with pytest.raises(ValueError, match="non-finite"):
        EventLog().emit(0.0, "robot_deployed", 1, at=[float("nan"), 0.0, 0.0])


def test_keep_false_streams_without_storing() -> None:
    log = EventLog(keep=False)
    hasher = JsonlHasher()
    log.subscribe(hasher)
    log.emit(0.0, "robot_lost", 1, cause="x")
    assert len(log) == 1 and log.records == []
    import hashlib

    expected = hashlib.sha256(b'{"t":0.0,"kind":"robot_lost","robot":1,"cause":"x"}\n').hexdigest()
    assert hasher.hexdigest() == expected
