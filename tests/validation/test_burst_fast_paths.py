"""The burst engine's shortcuts against the code they replace, on whole runs (the same event log, byte for byte).

A plan goes through the nodes with packets and those downstream of them only
(:meth:`~spherex_des.comms.transport.engines.burst.BurstEngine._may_send`), where the skeleton goes through
every node (:meth:`~spherex_des.comms.transport.engines.planned.PlannedEngine._may_send`); the table of last
packets is filled in one assignment (checked against the loop over the messages at every plan and commit); a
train of only what its node holds takes the short forms (``BurstEngine.held_short_forms``); such a train of one
message is committed in scalar form (``BurstEngine.one_message_forms``); a plan finds its deliveries from the
packets each message brings into the destination (``BurstEngine.counts_first``), and picks the arrival times of the
messages it completes only (``BurstEngine.picked_arrivals``) and sums its records over the packets sent by the
horizon (``BurstEngine.horizon_sums``).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from spherex_des import load_scenario
from spherex_des.comms.transport.engines import burst
from spherex_des.comms.transport.engines.burst import BurstEngine
from spherex_des.comms.transport.engines.planned import PlannedEngine
from spherex_des.simulation import Simulation

#: a brigade of 30 sending one band's worth of scans: many trains in flight at once, relays emptying and filling
OVERRIDES = ["comms.fidelity=burst", "robots.count=30", "cave.length_m=400", "mission.max_iterations=2",
             "faults=[]", "relays.enabled=false"]


def digest() -> str:
    scenario = load_scenario("benchmarks/scenarios/deep_tube.yaml", OVERRIDES)
    return str(Simulation(scenario).run().metrics["event_log_sha256"])


def test_plans_of_the_nodes_with_packets_give_the_same_log(monkeypatch: pytest.MonkeyPatch) -> None:
    kept, every = [], []
    fast_nodes = BurstEngine._may_send

    def counted(self: BurstEngine) -> Any:
        out = fast_nodes(self)
        kept.append(len(out))
        every.append(len(list(PlannedEngine._may_send(self))))
        return out

    monkeypatch.setattr(BurstEngine, "_may_send", counted)
    fast = digest()
    assert sum(kept) < sum(every) and max(kept) > 3   # nodes were left out, and plans had several trains
    monkeypatch.setattr(BurstEngine, "_may_send", PlannedEngine._may_send)
    assert digest() == fast


def test_the_last_packet_table_equals_the_loop(monkeypatch: pytest.MonkeyPatch) -> None:
    fast = BurstEngine._last_seq
    calls = []

    def checked(self: BurstEngine) -> Any:
        got = fast(self)
        want = np.full(self.mesh.last_id + 1, -1, dtype=np.int64)
        for m, msg in self.mesh.in_flight.items():
            want[m] = msg.packets - 1
        assert np.array_equal(got, want)
        calls.append(int(np.count_nonzero(want >= 0)))
        return got

    monkeypatch.setattr(BurstEngine, "_last_seq", checked)
    digest()
    assert len(calls) > 50 and max(calls) > 5   # many plans, several messages in flight at once


def test_the_short_forms_of_held_trains_give_the_same_log(monkeypatch: pytest.MonkeyPatch) -> None:
    held = []
    plan_node = BurstEngine._plan_node

    def counted(self: BurstEngine, node: Any, queue: Any, parts: Any, plan: Any) -> None:
        n = len(self._flows)
        plan_node(self, node, queue, parts, plan)
        if len(self._flows) > n:
            held.append(self._flows[-1].n_own == self._flows[-1].msg.size)

    monkeypatch.setattr(BurstEngine, "_plan_node", counted)
    fast = digest()
    assert sum(held) > 100 and not all(held)   # many trains of held packets, and some that received
    monkeypatch.setattr(BurstEngine, "held_short_forms", False)
    assert digest() == fast


def test_the_short_forms_give_the_same_log_with_retries(monkeypatch: pytest.MonkeyPatch) -> None:
    """Every attempt fails with probability 0.05: heads in progress carry retries across plans; the bytes agree."""
    draws = burst.retried_packets
    retried = []

    def lossy(rng: np.random.Generator, _per: float, n: int) -> Any:
        out = draws(rng, 0.05, n)
        retried.append(out[0].size)
        return out

    monkeypatch.setattr(burst, "retried_packets", lossy)
    fast = digest()
    assert sum(retried) > 100
    monkeypatch.setattr(BurstEngine, "held_short_forms", False)
    assert digest() == fast


def lossy_draws(monkeypatch: pytest.MonkeyPatch, retried: list[int]) -> None:
    """Every attempt fails with probability 0.05 (the draws counted into ``retried``)."""
    draws = burst.retried_packets

    def lossy(rng: np.random.Generator, _per: float, n: int) -> Any:
        out = draws(rng, 0.05, n)
        retried.append(out[0].size)
        return out

    monkeypatch.setattr(burst, "retried_packets", lossy)


@pytest.mark.parametrize("lossy", [False, True], ids=["lossless", "retries"])
def test_the_scalar_commit_of_one_message_gives_the_same_log(monkeypatch: pytest.MonkeyPatch, lossy: bool) -> None:
    """Trains of one held message committed in scalar form against the general commit, byte for byte."""
    retried: list[int] = []
    if lossy:
        lossy_draws(monkeypatch, retried)
    scalar, general = [], []
    one, flow = BurstEngine._commit_one_message, BurstEngine._commit_flow

    def counted_one(self: BurstEngine, tr: Any, queue: Any, t_s: float) -> None:
        scalar.append(tr.one_message)
        one(self, tr, queue, t_s)

    def counted_flow(self: BurstEngine, tr: Any, queue: Any, t_s: float) -> None:
        general.append(tr.one_message)
        flow(self, tr, queue, t_s)

    monkeypatch.setattr(BurstEngine, "_commit_one_message", counted_one)
    monkeypatch.setattr(BurstEngine, "_commit_flow", counted_flow)
    fast = digest()
    assert len(scalar) > 100 and len(general) > len(scalar)   # many in scalar form, and others in the general one
    assert not lossy or sum(retried) > 100
    scalar.clear()
    general.clear()
    monkeypatch.setattr(BurstEngine, "one_message_forms", False)
    assert digest() == fast
    assert not scalar and all(m == -1 for m in general)   # the reference took the general commit only


def completions_counted(monkeypatch: pytest.MonkeyPatch) -> list[int]:
    """The number of messages each plan finds complete in the destination, appended as the plans make them."""
    found: list[int] = []
    complete = BurstEngine._complete_arrivals

    def counted(self: BurstEngine, into_sink: Any) -> Any:
        out = complete(self, into_sink)
        found.append(len(out))
        return out

    monkeypatch.setattr(BurstEngine, "_complete_arrivals", counted)
    return found


@pytest.mark.parametrize("lossy", [False, True], ids=["lossless", "retries"])
def test_deliveries_found_from_counts_give_the_same_log(monkeypatch: pytest.MonkeyPatch, lossy: bool) -> None:
    """Deliveries found from the packets counted into the destination, against every message's arrival times."""
    if lossy:
        lossy_draws(monkeypatch, [])
    found = completions_counted(monkeypatch)
    fast = digest()
    assert len(found) > 50 and sum(found) > 20   # many plans into the destination, messages delivered in them
    n_fast = len(found)
    monkeypatch.setattr(BurstEngine, "counts_first", False)
    assert digest() == fast
    assert len(found) == n_fast


@pytest.mark.parametrize("lossy", [False, True], ids=["lossless", "retries"])
def test_arrival_times_picked_for_the_complete_messages_give_the_same_log(monkeypatch: pytest.MonkeyPatch,
                                                                          lossy: bool) -> None:
    """The arrival times of the complete messages picked one by one, against the whole train grouped by message."""
    if lossy:
        lossy_draws(monkeypatch, [])
    found = completions_counted(monkeypatch)
    fast = digest()
    assert len(found) > 50 and sum(found) > 20   # many plans into the destination, messages delivered in them
    monkeypatch.setattr(BurstEngine, "picked_arrivals", False)
    assert digest() == fast


@pytest.mark.parametrize("lossy", [False, True], ids=["lossless", "retries"])
def test_records_summed_up_to_the_horizon_give_the_same_log(monkeypatch: pytest.MonkeyPatch, lossy: bool) -> None:
    """A plan's records and partial airtimes summed over the packets sent by the horizon, against whole trains."""
    if lossy:
        lossy_draws(monkeypatch, [])
    summed: list[tuple[int, int]] = []
    sums = burst.Train.sums

    def counted(self: Any, n: int, lasts: Any, flagged: Any) -> Any:
        summed.append((n, self.msg.size))
        return sums(self, n, lasts, flagged)

    monkeypatch.setattr(burst.Train, "sums", counted)
    fast = digest()
    fast_packets = sum(n for n, _ in summed)
    summed.clear()
    monkeypatch.setattr(BurstEngine, "horizon_sums", False)
    assert digest() == fast
    assert fast_packets < 0.9 * sum(n for n, _ in summed)   # the records were summed over fewer packets
