"""A bundled scenario gives the same event log with either transport fidelity, and other link models run."""

from __future__ import annotations

from spherex_des import load_scenario, simulate


def test_paper_case1_same_log_with_packet_and_burst() -> None:
    common = ["mission.max_iterations=1", "mission.duration_s=900", "robots.count=6"]
    hashes = []
    for fidelity in ("packet", "burst"):
        result = simulate(load_scenario("paper_case1", [*common, f"comms.fidelity={fidelity}"]))
        m = result.metrics
        assert m["bytes_generated"] == m["bytes_delivered"] + m["bytes_dropped"] + m["bytes_in_flight"]
        hashes.append(m["event_log_sha256"])
    assert hashes[0] == hashes[1]


def test_free_space_with_rock_blocking_runs() -> None:
    s = load_scenario("paper_case1", ["mission.max_iterations=1", "robots.count=4", "comms.link_model=free_space",
                                      "comms.rock_model=block", "comms.rate_model=shannon"])
    m = simulate(s).metrics
    assert m["messages_sent"] >= 4 and m["messages_delivered"] >= 1
