"""The work-conserving scheduler: pipelined packets against whole messages on one shared band.

On one OFDMA band with ``scheduler: work_conserving`` the units go only to links whose sender has
packets queued, so the band is busy while any bit is queued anywhere: the work left (the airtime every
queued bit still needs to reach the base) falls at the same rate under ``burst`` and under ``message``,
and a busy period ends at the same moment with either.  Packet pipelining therefore never delivers the
last message later than whole-message store-and-forward.  A single message is not always earlier, though:
where two flows merge the relay interleaves their packets (FIFO by arrival) while a whole-message relay
sends one message after the other (:func:`test_where_flows_merge_a_message_can_arrive_later_pipelined`).
"""

from __future__ import annotations

from collections.abc import Generator
from typing import Any

import pytest
import simpy
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from spherex_des.comms.analysis.chain import chain_config, simulate_chain
from spherex_des.comms.analysis.pipeline import message_pipeline_time_s, pipeline_time_s, shared_band_time_s
from spherex_des.comms.transport import Mesh
from spherex_des.events import EventLog
from spherex_des.scenario.comms import Comms

RATE = 229_745.0
M_BITS = 8 * 12_800
WC = "work_conserving"


def run_tree(parents: list[int], sends: list[tuple[float, int, int]], fidelity: str,
             **extra: Any) -> dict[int, float]:
    """Deliveries (message id -> time, s) on a tree of fixed links: node ``i`` sends to ``parents[i]`` (0 is the base).

    ``sends``: ``(time s, source node, size B)``.  Nodes are 10 m apart, beyond the 1 m disk range, so the
    fixed links are the only ones; every link carries ``RATE``, lossless.
    """
    env = simpy.Environment()
    log = EventLog()

    def name(i: int) -> int | str:
        return "base" if i == 0 else i

    links = tuple((name(i), name(p)) for i, p in enumerate(parents) if i > 0)
    cfg = Comms.model_validate({"link_model": "disk", "range_m": 1.0, "rate_model": "fixed", "rate_bps": RATE,
                                "packet_error_rate": 0.0, "fidelity": fidelity, "channel": "ofdma",
                                "routing_weight": "hops", "scheduler": "work_conserving", **extra})
    mesh = Mesh(env, log, cfg, links, lambda n, d: 0.0)
    for i in range(len(parents)):
        mesh.add_node(name(i), (10.0 * i, 0.0, 0.0))

    def sender(t_s: float, src: int, size: int) -> Generator[simpy.Event, Any, None]:
        yield env.timeout(t_s)
        mesh.send(src, "base", size)

    for t_s, src, size in sends:
        env.process(sender(t_s, src, size))
    env.run()
    assert mesh.accounting()["in_flight_bytes"] == 0
    return {int(e["msg"]): e.t for e in log if e.kind == "msg_delivered"}


# 20 hops (about 10 s: the packet fidelity moves every packet) checks what 5 hops does: with the slow tests
@pytest.mark.parametrize("hops", [1, 2, 5, pytest.param(20, marks=pytest.mark.slow)])
def test_lone_message_on_a_shared_band_takes_its_total_airtime(hops: int) -> None:
    """One message over ``K`` links of one band: ``K size / R`` pipelined or whole (the band is never idle)."""
    size = 30_000
    want = shared_band_time_s([hops], [size], RATE)
    assert want == pytest.approx(message_pipeline_time_s(hops, size, RATE), rel=1e-15)
    for fidelity in ("packet", "burst", "message"):
        res = simulate_chain(hops, size, chain_config(RATE, fidelity=fidelity, channel="ofdma", scheduler=WC))
        assert res.time_s == pytest.approx(want, rel=1e-12)
    # on channels of their own the pipeline wins: (K - 1) T + size / R
    res = simulate_chain(hops, size, chain_config(RATE, fidelity="burst", channel="per_link", scheduler=WC))
    assert res.time_s == pytest.approx(pipeline_time_s(hops, size, 1024, RATE), abs=1e-9)


@pytest.mark.parametrize("hops", [1, 3, 6])
def test_every_robot_sends_on_a_shared_band_closed_form(hops: int) -> None:
    """Robot ``k`` of the chain sends ``size`` over ``k`` links: the last bit after ``K (K + 1) / 2 size / R``."""
    size = 20_000
    want = shared_band_time_s(list(range(1, hops + 1)), [size] * hops, RATE)
    for fidelity in ("packet", "burst", "message"):
        cfg = chain_config(RATE, fidelity=fidelity, channel="ofdma", scheduler=WC)
        res = simulate_chain(hops, size, cfg, all_send=True)
        assert res.time_s == pytest.approx(want, rel=1e-12)
        assert len(res.delivered_s) == hops


def test_equal_shares_leave_units_idle_that_work_conserving_uses() -> None:
    """With ``equal``, a relay between two packets holds units it cannot fill: the pipeline ends later."""
    size, hops = 30_000, 5
    wc = simulate_chain(hops, size, chain_config(RATE, fidelity="burst", channel="ofdma", scheduler=WC))
    eq = simulate_chain(hops, size, chain_config(RATE, fidelity="burst", channel="ofdma", scheduler="equal"))
    assert wc.time_s == pytest.approx(shared_band_time_s([hops], [size], RATE), rel=1e-12)
    assert eq.time_s > 1.05 * wc.time_s


def test_where_flows_merge_a_message_can_arrive_later_pipelined() -> None:
    """Two sources behind one relay, one message each at 0 (closed forms, ``M = size / R``).

    Whole messages: both reach the relay at ``2M``, which sends one then the other: ``3M`` and ``4M``.
    Pipelined, the relay interleaves the two flows' packets and the first message is complete one packet
    before the band's work is done: ``4M - T``; the last delivery is ``4M`` with both.
    """
    m, t = M_BITS / RATE, 1024 / RATE
    parents = [0, 0, 1, 1]
    sends = [(0.0, 2, 12_800), (0.0, 3, 12_800)]
    whole = run_tree(parents, sends, "message")
    piped = run_tree(parents, sends, "burst")
    assert whole[1] == pytest.approx(3 * m, rel=1e-12)
    assert whole[2] == pytest.approx(4 * m, rel=1e-12)
    assert piped[1] == pytest.approx(4 * m - t, rel=1e-12)
    assert max(piped.values()) == pytest.approx(max(whole.values()), rel=1e-12)
    assert run_tree(parents, sends, "packet") == pytest.approx(piped, rel=1e-12)


@st.composite
def trees_and_sends(draw: st.DrawFn) -> tuple[list[int], list[tuple[float, int, int]]]:
    """A chain or a random tree of 1..5 robots, and 1..4 messages sent at random times from random robots."""
    k = draw(st.integers(1, 5))
    chain = draw(st.booleans())
    parents = [0] + [i - 1 if chain else draw(st.integers(0, i - 1)) for i in range(1, k + 1)]
    n = draw(st.integers(1, 4))
    sends = []
    for _ in range(n):
        # times in whole tenths of a millisecond plus an odd offset: no send falls on a packet boundary
        t_s = draw(st.integers(0, 5000)) * 1e-4 + 3.7e-7
        sends.append((t_s, draw(st.integers(1, k)), draw(st.sampled_from([700, 5_000, 12_800]))))
    return parents, sends


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(trees_and_sends())
def test_pipelining_never_delivers_the_last_message_later(case: tuple[list[int], list[tuple[float, int, int]]]) -> None:
    """Lossless, one band, work-conserving: ``burst`` is ``packet`` message by message, and its last delivery
    is never later than with whole messages (they coincide: the band's work left is the same at every moment).
    """
    parents, sends = case
    packet = run_tree(parents, sends, "packet")
    burst = run_tree(parents, sends, "burst")
    whole = run_tree(parents, sends, "message")
    assert set(burst) == set(packet) == set(whole) == set(range(1, len(sends) + 1))
    for m, t_s in packet.items():
        assert burst[m] == pytest.approx(t_s, rel=1e-12, abs=1e-12)
    assert max(burst.values()) <= max(whole.values()) + 1e-9
    assert max(burst.values()) == pytest.approx(max(whole.values()), rel=1e-12)


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.integers(1, 6), st.integers(1, 40_000), st.floats(0.0, 1.0))
def test_a_lone_message_is_never_later_pipelined(hops: int, size: int, start_s: float) -> None:
    """One message at a time (chain, one band): pipelined and whole end together, never later pipelined."""
    parents = list(range(-1, hops))
    parents[0] = 0
    piped = run_tree(parents, [(start_s, hops, size)], "burst")
    whole = run_tree(parents, [(start_s, hops, size)], "message")
    assert piped[1] <= whole[1] + 1e-9
    assert piped[1] - start_s == pytest.approx(shared_band_time_s([hops], [size], RATE), rel=1e-9)
