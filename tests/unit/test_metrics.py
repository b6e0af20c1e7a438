"""Metrics are pure functions of the event log: checked on a hand-built log."""

from __future__ import annotations

from spherex_des.events import EventLog
from spherex_des.metrics import compute_metrics, percentile, timeseries


def hand_log() -> EventLog:
    log = EventLog()
    log.emit(0.0, "robot_deployed", 1, at=[0.0, 0.0, 0.0])
    log.emit(0.0, "robot_deployed", 2, at=[0.0, 1.0, 0.0])
    log.emit(10.0, "scan", 1, at=[0, 0, 0], new_cells=10, explored_m2=1.0, coverage=0.1, energy_wh=0.5)
    log.emit(10.0, "msg_created", 1, msg=1, src="1", dst="base0", size_bytes=100)
    log.emit(12.0, "hop", 2, **{"from": [0, 1, 0], "to": [3, 1, 0]}, distance_m=3.0, flight_time_s=2.0,
             delta_v_mps=4.0, propellant_kg=0.01, propellant_left_kg=0.99, depth_m=3.0, energy_wh=0.25)
    log.emit(20.0, "msg_delivered", 1, msg=1, src="1", size_bytes=100, latency_s=10.0, hops=2)
    log.emit(20.0, "msg_created", 2, msg=2, src="2", dst="base0", size_bytes=50)
    log.emit(25.0, "msg_dropped", 2, msg=2, node="2", size_bytes=50, reason="node lost")
    log.emit(25.0, "robot_lost", 2, cause="robot_loss")
    log.emit(30.0, "mission_end", None, reason="iteration limit")
    return log


def test_metrics_of_hand_log() -> None:
    m = compute_metrics(list(hand_log()), {"scenario": "x", "seed": 3})
    assert m["sim_time_s"] == 30.0
    assert m["hops"] == 1 and m["max_depth_m"] == 3.0 and m["propellant_used_kg"] == 0.01
    assert m["energy_used_wh"] == 0.75
    assert m["coverage_fraction"] == 0.1 and m["explored_area_m2"] == 1.0
    assert (m["messages_sent"], m["messages_delivered"], m["messages_dropped"], m["messages_in_flight"]) == (2, 1, 1, 0)
    assert m["bytes_generated"] == m["bytes_delivered"] + m["bytes_dropped"] + m["bytes_in_flight"] == 150
    assert m["latency_s"] == {"p50": 10.0, "p95": 10.0, "max": 10.0}
    assert m["robots"] == 2 and m["robots_lost"] == 1
    assert m["stop_reason"] == "iteration limit"


def test_timeseries_rows_collapse_same_time() -> None:
    rows = timeseries(list(hand_log()))
    assert [r["t_s"] for r in rows] == [0.0, 10.0, 12.0, 20.0, 25.0]
    assert rows[1]["messages_sent"] == 1 and rows[1]["coverage_fraction"] == 0.1
    assert rows[-1]["robots_alive"] == 1 and rows[-1]["messages_in_flight"] == 0


def test_percentile_interpolates() -> None:
    assert percentile([], 50) is None
    assert percentile([1.0, 2.0, 3.0, 4.0], 50) == 2.5
    assert percentile([5.0], 95) == 5.0
    assert percentile([0.0, 10.0], 95) == 9.5
