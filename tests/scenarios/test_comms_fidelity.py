"""A bundled scenario gives the same event log with either transport fidelity, and other link models run."""

from __future__ import annotations

import pytest

from spherex_des import load_scenario, simulate


def test_paper_case1_same_log_with_packet_and_burst() -> None:
    # with the fixed 20 kbit/s rate every packet time is exact in binary, so the logs agree to the byte;
    # with Shannon rates they agree to rounding (the swarm test below)
    common = ["mission.max_iterations=1", "mission.duration_s=900", "robots.count=6", "comms.rate_model=fixed"]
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


def test_paper_case2_swarm_same_trace_with_packet_and_burst() -> None:
    """The swarm loses the base and comes back: holds and reroutes; times agree to rounding."""
    runs = []
    for fidelity in ("packet", "burst"):
        s = load_scenario("paper_case2", ["mission.max_iterations=2", "robots.count=4",
                                          f"comms.fidelity={fidelity}"])
        runs.append(simulate(s).events)
    a, b = runs
    assert len(a) == len(b)
    for x, y in zip(a, b, strict=True):
        assert (x.kind, x.robot) == (y.kind, y.robot)
        assert abs(x.t - y.t) <= 1e-12 * max(1.0, x.t)
        assert {k: v for k, v in x.fields.items() if not isinstance(v, float)} == \
               {k: v for k, v in y.fields.items() if not isinstance(v, float)}
    kinds = {e.kind for e in a}
    assert "msg_delivered" in kinds


@pytest.mark.parametrize("fidelity", ["fluid", "message"])
def test_paper_case1_message_level_explores_the_same_and_delivers_everything(fidelity: str) -> None:
    """Case I's planner does not wait for messages: a message-level transport changes no hop, only message times."""
    common = ["mission.max_iterations=2", "robots.count=6"]
    burst = simulate(load_scenario("paper_case1", [*common, "comms.fidelity=burst"]))
    fluid = simulate(load_scenario("paper_case1", [*common, f"comms.fidelity={fidelity}"]))
    again = simulate(load_scenario("paper_case1", [*common, f"comms.fidelity={fidelity}"]))
    assert fluid.metrics["event_log_sha256"] == again.metrics["event_log_sha256"]

    def hops(events: list) -> list:  # type: ignore[type-arg]
        return [(e.t, e.robot, e.kind) for e in events if e.kind.startswith("hop")]

    assert hops(fluid.events) == hops(burst.events)
    assert fluid.metrics["coverage_fraction"] == burst.metrics["coverage_fraction"]
    m = fluid.metrics
    assert m["messages_delivered"] == burst.metrics["messages_delivered"] == m["messages_sent"]
    assert m["bytes_in_flight"] == 0 and m["bytes_generated"] == m["bytes_delivered"]
