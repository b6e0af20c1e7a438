"""Per-message train sums (runs and interleaved packets) against a packet-by-packet loop; sparse ARQ draws."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from spherex_des.comms.transport.kernels.attempts import retried_packets
from spherex_des.comms.transport.kernels.train_sums import message_runs, message_sums, one_run


def reference(msg: np.ndarray, service: np.ndarray, n: int, retry: dict[int, int], lasts: list[int],
              flagged: set[int]) -> dict[int, dict[str, Any]]:
    """The sums one packet at a time."""
    out: dict[int, dict[str, Any]] = {}
    last: dict[int, int] = {}
    for i in lasts:
        if i < n and int(msg[i]) not in last:
            last[int(msg[i])] = i
    for i in range(n):
        m = int(msg[i])
        row = out.setdefault(m, dict(air=0.0, retx=0.0, air_upto=0.0, retx_upto=0.0, air_after=0.0,
                                     retx_after=0.0, n_after=0, counted=0, last=last.get(m, -1)))
        extra = retry.get(i, 1) - 1
        row["air"] += float(service[i])
        row["retx"] += extra
        row["counted"] += 0 if i in flagged else 1
        if m in last and i <= last[m]:
            row["air_upto"] += float(service[i])
            row["retx_upto"] += extra
        elif m in last:
            row["air_after"] += float(service[i])
            row["retx_after"] += extra
            row["n_after"] += 1
    return out


def check(msg: np.ndarray, seed: int, n: int, lasts_at: list[int] | None = None) -> None:
    rng = np.random.default_rng(seed)
    size = msg.size
    service = rng.uniform(0.001, 0.01, size)
    cum = np.concatenate([[0.0], np.cumsum(service)])
    retry_index = np.sort(rng.choice(size, size=size // 20, replace=False)).astype(np.int64)
    attempts = rng.integers(2, 6, retry_index.size).astype(np.int64)
    lasts = np.sort(rng.choice(size, size=6, replace=False)).astype(np.int64)
    if lasts_at is not None:
        lasts = np.array(sorted(lasts_at), dtype=np.int64)
    flagged = np.sort(rng.choice(retry_index, size=3, replace=False)) if retry_index.size >= 3 else retry_index
    flagged = flagged[flagged < n]
    run_start, run_end = message_runs(msg)
    got = message_sums(msg, service, run_start, run_end, msg[run_start], cum, n, retry_index, attempts - 1,
                       lasts, msg[lasts], msg[flagged])
    want = reference(msg, service, n, dict(zip(retry_index.tolist(), attempts.tolist(), strict=True)),
                     lasts.tolist(), set(flagged.tolist()))
    assert got.ids == sorted(want)
    for j, m in enumerate(got.ids):
        w = want[m]
        assert got.last[j] == w["last"]
        assert got.n_after[j] == w["n_after"] and got.counted[j] == w["counted"]
        assert got.retx[j] == w["retx"] and got.retx_upto[j] == w["retx_upto"] and got.retx_after[j] == w["retx_after"]
        for name, key in (("airtime_s", "air"), ("airtime_upto_s", "air_upto"), ("airtime_after_s", "air_after")):
            assert getattr(got, name)[j] == pytest.approx(w[key], abs=1e-12)


@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize("cut", [1.0, 0.6])
def test_sums_over_long_runs_equal_the_loop(seed: int, cut: float) -> None:
    msg = np.repeat(np.array([7, 3, 9, 3], dtype=np.int64), [300, 500, 200, 100])
    check(msg, seed, int(cut * msg.size))


@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize("cut", [1.0, 0.45])
def test_sums_over_interleaved_packets_equal_the_loop(seed: int, cut: float) -> None:
    msg = np.tile(np.array([5, 8, 5, 12], dtype=np.int64), 250)   # flows merged packet by packet
    check(msg, seed, int(cut * msg.size))


@pytest.mark.parametrize("lasts_at", [[], [17], [17, 602], [3, 17, 602, 900]])
def test_interleaved_sums_with_few_or_many_finishing_messages(lasts_at: list[int]) -> None:
    msg = np.tile(np.array([5, 8, 5, 12], dtype=np.int64), 250)
    check(msg, 1, msg.size, lasts_at)
    check(msg, 2, 700, lasts_at)


@pytest.mark.parametrize("seed", range(3))
def test_sums_over_many_runs_equal_the_loop(seed: int) -> None:
    msg = np.repeat((np.arange(40) % 7 + 3).astype(np.int64), 30)   # more runs than the plain-Python path takes
    check(msg, seed, msg.size)
    check(msg, seed, 555)


@pytest.mark.parametrize("seed", range(6))
def test_one_message_trains_equal_the_loop_and_the_few_runs_path(seed: int) -> None:
    """The one-run fast path gives the few-runs path's sums exactly (and the loop's)."""
    from spherex_des.comms.transport.kernels.train_sums import _few_runs_sums, _one_run_sums

    rng = np.random.default_rng(seed)
    size = int(rng.integers(1, 400))
    msg = np.full(size, 11, dtype=np.int64)
    for n in {size, int(rng.integers(0, size + 1)), 1}:
        some = sorted(rng.choice(size, min(size, 3), replace=False).tolist())
        for lasts_at in ([], [int(rng.integers(0, size))], some):
            check(msg, seed, n, [int(x) for x in lasts_at])
            service = rng.uniform(0.001, 0.01, size)
            cum = np.concatenate([[0.0], np.cumsum(service)])
            retry_index = np.sort(rng.choice(size, size=size // 5, replace=False)).astype(np.int64)
            extra = rng.integers(1, 5, retry_index.size).astype(np.int64)
            lasts = np.array(lasts_at, dtype=np.int64)
            flagged = msg[retry_index[retry_index < n][:2]]
            args = (cum, n, retry_index, extra)
            few = _few_runs_sums(np.array([0]), np.array([size]), np.array([11]), *args, lasts, msg[lasts], flagged)
            one = _one_run_sums(0, size, 11, *args, lasts, flagged)
            assert one == few


def test_runs() -> None:
    start, end = message_runs(np.array([4, 4, 1, 1, 1, 4], dtype=np.int64))
    assert start.tolist() == [0, 2, 5] and end.tolist() == [2, 5, 6]
    assert message_runs(np.empty(0, np.int64))[0].size == 0
    for n in (1, 2, 977):   # one message: the same runs without comparing packets
        got, want = one_run(n), message_runs(np.full(n, 5, dtype=np.int64))
        assert [a.tolist() for a in got] == [a.tolist() for a in want] and got[0].dtype == want[0].dtype


def test_sparse_attempts_follow_the_geometric_law() -> None:
    rng = np.random.default_rng(5)
    per, n = 0.1, 200_000
    index, attempts = retried_packets(rng, per, n)
    assert np.all(np.diff(index) > 0) and index[0] >= 0 and index[-1] < n
    assert np.all(attempts >= 2)
    assert index.size / n == pytest.approx(per, rel=0.03)   # first attempt fails
    assert np.mean(attempts == 2) == pytest.approx(1 - per, rel=0.02)   # second succeeds
    total = n + int((attempts - 1).sum())
    assert total / n == pytest.approx(1 / (1 - per), rel=0.005)   # mean attempts per packet
    gaps = np.diff(index)
    assert gaps.mean() == pytest.approx(1 / per, rel=0.03)   # a Bernoulli process along the train


def test_sparse_attempts_edge_cases() -> None:
    rng = np.random.default_rng(1)
    assert retried_packets(rng, 0.0, 1000)[0].size == 0
    assert retried_packets(rng, 0.3, 0)[0].size == 0
    index, attempts = retried_packets(rng, 0.999, 50)   # nearly every packet fails its first attempt
    assert index.size >= 45 and index[-1] < 50 and np.all(attempts >= 2)
    a = retried_packets(np.random.default_rng(9), 0.02, 5000)
    b = retried_packets(np.random.default_rng(9), 0.02, 5000)
    assert np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1])


def test_queue_counts_given_by_the_runs_equal_the_counted_ones() -> None:
    from spherex_des.comms.transport.kernels.packet_queue import NodeQueue

    msg = np.repeat(np.array([3, 9, 3], dtype=np.int64), [5, 4, 6])
    seq = np.arange(msg.size, dtype=np.int64)
    bits = np.full(msg.size, 1024.0)
    a, b = NodeQueue(), NodeQueue()
    a.append_arrays(msg, seq, bits)
    b.append_arrays(msg, seq, bits, {3: 11, 9: 4})
    assert a.counts == b.counts == {3: 11, 9: 4}
    a.drop_front(7)
    b.drop_front(7, {3: 5, 9: 2})
    assert a.counts == b.counts == {3: 6, 9: 2}
    assert len(a) == len(b) == 8 and a.head() == b.head() == (9, 7, 1024.0)
    assert a.total_bits() == b.total_bits()
