"""The invariant monitor catches each kind of broken bookkeeping, and real runs keep them all."""

from __future__ import annotations

import pytest

from spherex_des import load_scenario, simulate
from spherex_des.events import EventLog
from spherex_des.invariants import InvariantError, InvariantMonitor


def monitored() -> tuple[EventLog, InvariantMonitor]:
    log = EventLog()
    mon = InvariantMonitor()
    log.subscribe(mon)
    return log, mon


def test_message_states_and_byte_conservation() -> None:
    log, mon = monitored()
    log.emit(0, "msg_created", 1, msg=1, src="1", dst="base0", size_bytes=10)
    log.emit(0, "msg_created", 2, msg=2, src="2", dst="base0", size_bytes=5)
    assert mon.bytes_in_flight == 15
    log.emit(1, "msg_delivered", 1, msg=1, src="1", size_bytes=10, latency_s=1.0, hops=1)
    assert mon.summary() == {"messages_in_flight": 1, "messages_delivered": 1, "messages_dropped": 0,
                             "bytes_generated": 15, "bytes_delivered": 10, "bytes_dropped": 0, "bytes_in_flight": 5}
    with pytest.raises(InvariantError, match="not in flight"):
        log.emit(2, "msg_dropped", 1, msg=1, node="1", size_bytes=10, reason="x")


def test_unknown_and_duplicate_messages() -> None:
    log, _ = monitored()
    with pytest.raises(InvariantError, match="unknown"):
        log.emit(0, "msg_delivered", 1, msg=9, src="1", size_bytes=1, latency_s=0.0, hops=0)
    log, _ = monitored()
    log.emit(0, "msg_created", 1, msg=1, src="1", dst="base0", size_bytes=10)
    with pytest.raises(InvariantError, match="created twice"):
        log.emit(0, "msg_created", 1, msg=1, src="1", dst="base0", size_bytes=10)


def test_negative_propellant_and_lost_robot_acting() -> None:
    log, _ = monitored()
    with pytest.raises(InvariantError, match="propellant_left_kg"):
        log.emit(0, "propellant_exhausted", 1, propellant_left_kg=-0.1)
    log, _ = monitored()
    log.emit(0, "robot_lost", 3, cause="robot_loss")
    with pytest.raises(InvariantError, match="lost robot acted"):
        log.emit(1, "scan", 3, at=[0, 0, 0], new_cells=0, explored_m2=0.0, coverage=0.0, energy_wh=0.0)


def test_real_runs_keep_the_invariants_with_losses() -> None:
    scenario = load_scenario("paper_case1", [
        "cave.resolution_m=0.05", "robots.count=6", "mission.max_iterations=5",
        "faults=[{kind: robot_loss, robot: 2, t_s: 100}, {kind: robot_loss, robot: 5, t_s: 400}]"])
    for seed in range(4):
        m = simulate(scenario, seed=seed).metrics  # the run itself raises on any violation
        assert m["robots_lost"] == 2
        assert m["bytes_generated"] == m["bytes_delivered"] + m["bytes_dropped"] + m["bytes_in_flight"]
