"""The closed-form FIFO train against the packet-by-packet recursion."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from spherex_des.comms.transport.kernels.trains import (
    fifo_departures,
    fifo_departures_and_work,
    fifo_departures_held,
    fifo_departures_loop,
    first_index_by_id,
)


@pytest.mark.parametrize("seed", range(5))
def test_closed_form_equals_recursion(seed: int) -> None:
    rng = np.random.default_rng(seed)
    n = 500
    ready = np.sort(rng.uniform(0, 50, n))
    service = rng.uniform(0.01, 0.3, n)
    got = fifo_departures(ready, service, 3.0)
    want = fifo_departures_loop(ready.tolist(), service.tolist(), 3.0)
    assert np.allclose(got, want, rtol=0, atol=1e-9)


def test_first_index_by_id() -> None:
    ids = np.array([4, 4, 7, 7, 7, 4, 9], dtype=np.int64)
    assert first_index_by_id(ids) == {4: 0, 7: 2, 9: 6}
    small = np.array([9, 4, 9, 7], dtype=np.int64)   # the plain-Python path, ordered by id as the numpy one
    assert list(first_index_by_id(small).items()) == [(4, 1), (7, 3), (9, 0)]
    large = np.tile(small, 10)
    assert list(first_index_by_id(large).items()) == [(4, 1), (7, 3), (9, 0)]


def test_running_work_is_the_cumulative_service() -> None:
    rng = np.random.default_rng(2)
    ready = np.sort(rng.uniform(0, 10, 300))
    service = rng.uniform(0.01, 0.2, 300)
    depart, cum = fifo_departures_and_work(ready, service, 1.0)
    assert cum[0] == 0.0 and cum.size == 301
    assert np.allclose(cum[1:], np.cumsum(service), rtol=0, atol=1e-12)
    assert np.array_equal(depart, fifo_departures(ready, service, 1.0))
    assert np.all(depart - (cum[1:] - cum[:-1]) >= ready - 1e-12)   # nothing starts before it arrives


def test_first_index_by_id_on_interleaved_blocks_matches_unique() -> None:
    rng = np.random.default_rng(3)
    for n_ids in (2, 5, 40):
        ids = rng.integers(10, 10 + n_ids, 400)
        uniq, first = np.unique(ids, return_index=True)
        assert first_index_by_id(ids) == dict(zip(uniq.tolist(), first.tolist(), strict=True))


def _full_scan(ready: np.ndarray, service: np.ndarray, free_at: float) -> np.ndarray:
    """The closed form with the running maximum over the whole train (what the skipped prefix replaces)."""
    cum = np.concatenate([[0.0], np.cumsum(service)])
    out: np.ndarray = cum[1:] + np.maximum.accumulate(np.maximum(ready - cum[:-1], free_at))
    return out


@pytest.mark.parametrize("seed", range(6))
def test_skipping_the_scan_before_the_first_wait_changes_no_bit(seed: int) -> None:
    """Queued packets (ready at the start), then arrivals: departures equal the full scan's bit for bit."""
    rng = np.random.default_rng(seed)
    held, came = int(rng.integers(0, 50)), int(rng.integers(0, 50))
    service = rng.uniform(0.01, 0.3, held + came)
    t0 = 7.0
    arrivals = np.sort(rng.uniform(t0, t0 + 0.2 * (held + came) + 1.0, came))
    ready = np.concatenate([np.full(held, t0), arrivals])
    if ready.size == 0:
        return
    for free_at in (t0, t0 + 0.5):
        got, _ = fifo_departures_and_work(ready, service, free_at)
        assert np.array_equal(got, _full_scan(ready, service, free_at))
        assert np.allclose(got, fifo_departures_loop(ready.tolist(), service.tolist(), free_at), rtol=0, atol=1e-9)
    only_held = np.full(held + came, t0)   # nobody waits: the bound is the start
    got, cum = fifo_departures_and_work(only_held, service, t0)
    assert np.array_equal(got, _full_scan(only_held, service, t0)) and np.array_equal(got, cum[1:] + t0)


@pytest.mark.parametrize("seed", range(5))
def test_a_tail_merged_up_to_a_time_is_the_prefix_of_the_whole_merge(seed: int) -> None:
    """``Tail.upto`` merges only what has arrived; it equals the prefix of ``merge_parts`` (ties included)."""
    from spherex_des.comms.transport.kernels.packet_train import Part, Tail, merge_parts

    rng = np.random.default_rng(seed)
    parts = []
    for k in range(int(rng.integers(1, 4))):
        n = int(rng.integers(0, 30))
        ready = np.sort(rng.integers(0, 20, n).astype(np.float64))   # whole seconds: ties across parts
        parts.append(Part(np.full(n, k, np.int64), np.arange(n, dtype=np.int64), np.full(n, 1024.0), ready, {}))
    whole = merge_parts(parts)
    assert whole is not None
    for t_s in (-1.0, 0.0, 5.0, 9.5, 19.0, 30.0):
        tail = Tail([(p.msg, p.seq, p.bits, p.ready) for p in parts])
        got = tail.upto(t_s)
        k = int(np.searchsorted(whole[3], t_s, side="right"))
        for a, b in zip(got, whole, strict=True):
            assert np.array_equal(a, b[:k])
        assert tail.first_s() == (float(whole[3][0]) if whole[3].size else np.inf)
        assert all(np.array_equal(a, b) for a, b in zip(tail.arrays(), whole, strict=True))


@given(st.lists(st.floats(0.0, 10.0), min_size=0, max_size=60), st.floats(0.0, 1e6))
def test_a_train_of_held_packets_has_the_bits_of_the_general_form(service: list[float], t0: float) -> None:
    """Every packet ready at the start: the short form gives the very floats of the general one."""
    s = np.asarray(service, dtype=np.float64)
    want = fifo_departures_and_work(np.full(s.size, t0), s, t0)
    got = fifo_departures_held(s, t0)
    assert got[0].tobytes() == want[0].tobytes() and got[1].tobytes() == want[1].tobytes()


def _random_train_into_the_sink(rng: np.random.Generator, most: int, lossy: bool, runs: bool) -> Any:
    """A train of 1 to ``most`` packets of messages 3-8 to the sink: runs of one message or packets interleaved,
    up to two packets lost when ``lossy``."""
    from spherex_des.comms.transport.kernels.packet_train import Train
    from spherex_des.comms.transport.kernels.train_sums import message_runs

    n = int(rng.integers(1, most))
    msg = (np.sort(rng.integers(3, 9, n)) if runs else rng.integers(3, 9, n)).astype(np.int64)
    doom = np.sort(rng.choice(n, int(rng.integers(0, 3)) if lossy else 0, replace=False)).astype(np.int64)
    run_start, run_end = message_runs(msg)
    depart = np.cumsum(rng.uniform(0.1, 1.0, n))
    empty = np.empty(0, np.int64)
    return Train(1, 0, 1.0, msg, np.arange(n, dtype=np.int64), np.full(n, 1024.0), np.zeros(n), np.ones(n), depart,
                 np.zeros(n + 1), empty, empty, doom, run_start, run_end, msg[run_start], empty, n, False, 0.0, 0)


@pytest.mark.parametrize("seed", range(6))
def test_arrival_counts_are_the_sizes_of_the_arrival_times(seed: int) -> None:
    """``arrival_counts`` counts what ``arrivals_by_message`` gathers: runs of one message or packets interleaved,
    lost packets left out, the messages by increasing id."""
    from spherex_des.comms.transport.kernels.packet_train import arrival_counts, arrivals_by_message

    rng = np.random.default_rng(seed)
    tr = _random_train_into_the_sink(rng, 80, lossy=seed > 1, runs=seed % 2 == 1)
    n, doom = tr.msg.size, tr.doom_index
    want = {m: times.size for m, times in arrivals_by_message(tr).items()}
    got = arrival_counts(tr)
    assert list(got.items()) == list(want.items())
    assert sum(got.values()) == n - doom.size


@pytest.mark.parametrize("seed", range(8))
def test_arrivals_picked_by_message_are_the_arrays_of_the_grouped_train(seed: int) -> None:
    """``arrivals_of`` gives, for the messages asked, the very arrays ``arrivals_by_message`` groups: runs of one
    message (few or many) or packets interleaved, lost packets left out, in the order asked."""
    from spherex_des.comms.transport.kernels.packet_train import arrivals_by_message, arrivals_of

    rng = np.random.default_rng(seed)
    tr = _random_train_into_the_sink(rng, 120, lossy=seed > 3, runs=seed % 2 == 1)
    want = arrivals_by_message(tr)
    ids = [int(m) for m in rng.permutation(list(want))[: int(rng.integers(1, len(want) + 1))]]
    got = arrivals_of(tr, ids)
    assert list(got) == ids
    for m in ids:
        assert got[m].tobytes() == want[m].tobytes()


def test_head_progress_counts_whole_attempts_and_the_bits_left() -> None:
    """A 1,000-bit packet resumed with 300 bits left of attempt 2, at most 4 attempts."""
    from spherex_des.comms.transport.kernels.attempts import head_progress

    assert head_progress(100.0, 300.0, 2, 1000.0, 4) == (2, 200.0)    # still in the resumed attempt
    assert head_progress(300.0, 300.0, 2, 1000.0, 4) == (3, 1000.0)   # it failed just now: a whole new attempt
    assert head_progress(1550.0, 300.0, 2, 1000.0, 4) == (4, 750.0)   # attempt 3 sent whole, 250 of attempt 4
    assert head_progress(5000.0, 300.0, 2, 1000.0, 4) == (4, 300.0)   # past the last attempt: the count stays
