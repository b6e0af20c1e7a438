"""Metrics that cannot mislead: undelivered messages count, exploration apart from draining, recovery only when
the team reconnected (exact values on hand-built logs)."""

from __future__ import annotations

import pytest

from spherex_des.events import EventLog
from spherex_des.metrics import censored_latency, compute_metrics
from spherex_des.terminal.summary import latency_all_text, latency_text, recovery_text


def _created(log: EventLog, t: float, msg: int) -> None:
    log.emit(t, "msg_created", 1, msg=msg, src="1", dst="base0", size_bytes=10)


def _delivered(log: EventLog, t: float, msg: int, latency_s: float) -> None:
    log.emit(t, "msg_delivered", 1, msg=msg, src="1", size_bytes=10, latency_s=latency_s, hops=1)


def log_with_stranded_message() -> EventLog:
    """Four messages: three delivered (10, 20, 30 s), one created at 50 s still travelling at the end (100 s)."""
    log = EventLog()
    log.emit(0.0, "robot_deployed", 1, at=[0.0, 0.0, 0.0])
    _created(log, 0.0, 1)
    _created(log, 5.0, 2)
    _created(log, 10.0, 3)
    _delivered(log, 10.0, 1, 10.0)
    _delivered(log, 25.0, 2, 20.0)
    _delivered(log, 40.0, 3, 30.0)
    _created(log, 50.0, 4)
    log.emit(60.0, "exploration_end", None, reason="iteration limit")
    log.emit(100.0, "mission_end", None, reason="time limit")
    return log


def test_undelivered_message_is_counted_and_censored() -> None:
    m = compute_metrics(list(log_with_stranded_message()), {})
    assert m["messages_undelivered"] == 1
    assert m["delivered_fraction"] == 0.75
    assert m["latency_s"] == {"p50": 20.0, "p95": 29.0, "max": 30.0}
    # all four: 10, 20, 30 and > 50 (created at 50, not there at 100); the censored one is the longest
    assert m["latency_all_s"]["p50"] == 25.0
    assert m["latency_all_s"]["p95"] is None  # falls between 30 s and the censored message
    assert m["latency_all_s"]["max"] is None
    assert m["latency_censored"] is True
    assert m["latency_all_lower_bound_s"] == {"p50": 25.0, "p95": pytest.approx(50.0 - 0.15 * 20.0), "max": 50.0}


def test_every_message_delivered_gives_the_delivered_latency() -> None:
    log = EventLog()
    _created(log, 0.0, 1)
    _delivered(log, 4.0, 1, 4.0)
    log.emit(10.0, "mission_end", None, reason="done")
    m = compute_metrics(list(log), {})
    assert m["latency_all_s"] == m["latency_s"] == {"p50": 4.0, "p95": 4.0, "max": 4.0}
    assert m["latency_censored"] is False and m["delivered_fraction"] == 1.0 and m["messages_undelivered"] == 0


def test_no_message_has_no_latency_and_no_fraction() -> None:
    m = compute_metrics([], {})
    assert m["delivered_fraction"] is None and m["messages_undelivered"] == 0
    assert m["latency_all_s"] == {"p50": None, "p95": None, "max": None}
    assert m["latency_censored"] is False


def test_few_delivered_fast_ones_cannot_read_as_fast() -> None:
    """The 20 kHz trap: one quick delivery of four messages leaves the median undetermined, never small."""
    exact, lower = censored_latency([5.0], [1000.0, 2000.0], [3000.0])
    assert exact == {"p50": None, "p95": None, "max": None}
    assert lower["p50"] == 1500.0


def test_a_short_censoring_time_hides_later_order_statistics() -> None:
    """A message created 3 s before the end could still arrive in 4 s: only latencies up to 3 s are certain."""
    exact, lower = censored_latency([1.0, 2.0, 4.0, 8.0], [3.0], [])
    assert exact["p50"] is None  # the 3rd of 5 could be the censored one (3 s < x) or the 4 s delivery
    assert lower["p50"] == 3.0
    exact, _ = censored_latency([1.0, 2.0, 4.0, 8.0], [], [3.0])  # a dropped message never arrives
    assert exact["p50"] == 4.0 and exact["max"] is None


def test_dropped_messages_are_undelivered() -> None:
    log = EventLog()
    _created(log, 0.0, 1)
    _created(log, 0.0, 2)
    _delivered(log, 4.0, 1, 4.0)
    log.emit(5.0, "msg_dropped", 1, msg=2, node="1", size_bytes=10, reason="node lost")
    log.emit(10.0, "mission_end", None, reason="done")
    m = compute_metrics(list(log), {})
    assert m["messages_undelivered"] == 1 and m["delivered_fraction"] == 0.5
    assert m["latency_all_s"] == {"p50": None, "p95": None, "max": None}
    assert m["latency_all_lower_bound_s"]["max"] == 10.0


def test_exploration_end_apart_from_drain_end() -> None:
    m = compute_metrics(list(log_with_stranded_message()), {})
    assert m["exploration_end_s"] == 60.0 and m["drain_end_s"] == 100.0 == m["sim_time_s"]
    assert compute_metrics([], {})["exploration_end_s"] is None


def _fault_log(reconnect: bool, end: bool = True) -> EventLog:
    log = EventLog()
    log.emit(0.0, "robot_deployed", 1, at=[0.0, 0.0, 0.0])
    log.emit(100.0, "robot_lost", 2, cause="robot_loss")
    log.emit(100.0, "team_cut_off", None, robots=[1], cause="robot_lost", queued_bytes=10)
    if reconnect:
        log.emit(160.0, "team_reconnected", None, cut_off_s=60.0, queued_bytes=10)
    if end:
        log.emit(300.0, "mission_end", None, reason="time limit")
    return log


def test_recovery_when_the_team_reconnected() -> None:
    m = compute_metrics(list(_fault_log(reconnect=True)), {})
    assert m["recovery_time_s"] == 60.0
    assert m["recovery"] == {"cut_offs": 1, "cut_off_s": 100.0, "reconnected": True, "reconnected_s": 160.0,
                             "time_s": 60.0}
    assert recovery_text(m) == "cut off at 100 s, reconnected after 60 s"


def test_no_recovery_when_the_team_never_reconnected() -> None:
    m = compute_metrics(list(_fault_log(reconnect=False)), {})
    assert m["recovery_time_s"] is None
    assert m["recovery"] == {"cut_offs": 1, "cut_off_s": 100.0, "reconnected": False, "reconnected_s": None,
                             "time_s": None}
    assert m["time_disconnected_s"] == 200.0  # the cut-off still counts as time disconnected
    assert recovery_text(m) == "cut off at 100 s, never reconnected"


def test_several_cut_offs_are_summarised_together() -> None:
    log = _fault_log(reconnect=True, end=False)
    log.emit(200.0, "robot_lost", 3, cause="robot_loss")
    log.emit(200.0, "team_cut_off", None, robots=[1], cause="robot_lost", queued_bytes=10)
    m = compute_metrics(list(log), {})
    assert m["recovery"]["cut_offs"] == 2 and m["recovery"]["reconnected"] is False
    # the first cut-off (100 s) reconnected; the second (200 s) did not: the text must not pair the two
    assert recovery_text(m) == "2 cut-offs, the first at 100 s; not every one reconnected (one was open at the end)"
    log.emit(290.0, "team_reconnected", None, cut_off_s=90.0, queued_bytes=10)
    log.emit(300.0, "mission_end", None, reason="time limit")
    m = compute_metrics(list(log), {})
    assert recovery_text(m) == "2 cut-offs, the first at 100 s; each reconnected, the longest after 90 s"


def test_no_fault_no_recovery() -> None:
    m = compute_metrics([], {})
    assert m["recovery"]["reconnected"] is None and m["recovery_time_s"] is None


def test_summary_shows_the_delivered_fraction_beside_latency() -> None:
    m = compute_metrics(list(log_with_stranded_message()), {})
    assert latency_text(m).endswith("[3/4 delivered (75.0 %)]")
    assert latency_all_text(m) == "25 s / > 47 s / > 50 s"


def test_sweeps_aggregate_the_delivered_fraction_beside_a_latency() -> None:
    from spherex_des.sweep.spec import with_delivered_fraction

    assert with_delivered_fraction(("hops", "latency_s.p50", "sim_time_s")) == (
        "hops", "latency_s.p50", "delivered_fraction", "sim_time_s")
    assert with_delivered_fraction(("hops",)) == ("hops",)
    assert with_delivered_fraction(("delivered_fraction", "latency_s.p50")) == ("delivered_fraction", "latency_s.p50")


def test_sweep_tables_say_censored_for_an_undecided_latency() -> None:
    import io

    from rich.console import Console

    from spherex_des.commands.sweep import aggregate_table
    from spherex_des.report.sweep import Aggregate, render_sweep_html
    from spherex_des.sweep.aggregate import STAT_NAMES
    from spherex_des.sweep.spec import load_spec

    spec = load_spec("bandwidth")
    assert spec.metrics[:3] == ("latency_all_lower_bound_s.p50", "delivered_fraction", "latency_all_s.p50")
    row: dict[str, object] = {"point": 0, "comms.bandwidth_hz": 2e4, "comms.rate_bps": 2e4, "runs": 5, "ok": 5,
                              "failed": 0}
    for metric in spec.metrics:
        row.update({f"{metric}_{stat}": None for stat in STAT_NAMES})
    row["latency_all_lower_bound_s.p50_mean"] = 84000.0
    buf = io.StringIO()
    Console(file=buf, width=200).print(aggregate_table(spec, [row]))
    assert "censored" in buf.getvalue() and "84,000" in buf.getvalue()
    agg = Aggregate(["comms.bandwidth_hz"], ["latency_all_s.p50", "latency_s.p50"],
                    [{"comms.bandwidth_hz": "20000", "ok": "5", "latency_all_s.p50_mean": "",
                      "latency_s.p50_mean": "44943"}])
    html = render_sweep_html(agg, [], "x", "")
    assert "<td class='num'>censored</td>" in html and "<td class='num'>4.494e+04</td>" in html


def test_long_latencies_read_in_hours_short_ones_in_seconds() -> None:
    from spherex_des.terminal.summary import duration_text

    assert [duration_text(s) for s in (None, 25.0, 3599.4, 3600.0, 88_381.0)] == [
        "—", "25 s", "3,599 s", "1.00 h", "24.55 h"]
    m = {"latency_s": {"p50": 88_381.0, "p95": 154_332.0, "max": 170_441.0}, "messages_delivered": 126,
         "messages_sent": 446, "delivered_fraction": 126 / 446}
    assert latency_text(m) == "24.55 h / 42.87 h / 47.34 h  [126/446 delivered (28.3 %)]"
    # a delivered fraction short of all of them never reads 100.0 %
    m.update(messages_delivered=99_999, messages_sent=100_000, delivered_fraction=0.99999)
    assert latency_text(m).endswith("[99,999/100,000 delivered (99.999 %)]")
