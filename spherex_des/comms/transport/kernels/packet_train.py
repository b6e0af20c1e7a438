"""A packet train: one node's planned packets in FIFO order, and the parts it passes on (pure numpy, no SimPy).

The burst engine (:class:`~spherex_des.comms.transport.engines.burst.BurstEngine`) plans every node
as a train: the packets it holds and those that reach it during the plan, each with its ready time,
service time and departure; the per-message sums along a train come from
:mod:`~spherex_des.comms.transport.kernels.train_sums`.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Hashable
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from spherex_des.comms.transport.kernels.train_sums import FEW_RUNS, Sums, message_sums

Node = Hashable
IntArray = npt.NDArray[np.int64]
FloatArray = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]

__all__ = ["Part", "Tail", "Train", "alive_mask", "arrival_counts", "arrivals_by_message", "arrivals_of", "merge_parts"]

#: Packets as ``(msg, seq, bits, ready)`` arrays, in order of arrival.
Packets = tuple[IntArray, IntArray, FloatArray, FloatArray]


@dataclass(slots=True)
class Train:
    """One node's planned packets, in FIFO order."""

    node: Node
    nxt: Node | None
    rate_bps: float
    msg: IntArray
    seq: IntArray
    bits: FloatArray
    ready: FloatArray
    service: FloatArray
    depart: FloatArray
    #: running sum of ``service`` with a leading zero (airtime of packets ``a..b-1``: ``cum[b] - cum[a]``), s
    cum: FloatArray
    #: packets with failed attempts (increasing), their attempts, and the packets that exhaust the retries
    retry_index: IntArray
    retry_attempts: IntArray
    doom_index: IntArray
    #: runs of one message: starts, ends (exclusive), message
    run_start: IntArray
    run_end: IntArray
    run_msg: IntArray
    #: packets that are their message's last one
    lasts: IntArray
    #: packets at the front of the train that were queued at the node when the plan was made
    n_own: int
    head_in_progress: bool
    head_work0: float
    head_attempts0: int
    #: arrivals beyond the planned train (merged in order of arrival when asked)
    tail: Tail | None = None
    #: first arrival of each message that comes in from upstream (planned or beyond the lookahead), s
    arrive_s: dict[int, float] = dataclasses.field(default_factory=dict)
    #: the message of a train of one run that its node held (nothing from upstream); -1 for any other train
    one_message: int = -1

    @property
    def paused(self) -> bool:
        return self.rate_bps <= 0.0

    def start_s(self, k: int, t0_s: float) -> float:
        """Start of packet ``k``'s transmission (the head in progress started before the plan: ``t0_s``), s."""
        if k == 0 and self.head_in_progress:
            return t0_s
        return float(self.depart[k] - self.service[k])

    def counts(self, lo: int, hi: int) -> dict[int, int] | None:
        """Packets per message among packets ``lo..hi-1``, from the runs (``None``: too many runs to be worth it)."""
        if self.run_start.size > FEW_RUNS:
            return None
        out: dict[int, int] = {}
        for a, b, m in zip(self.run_start.tolist(), self.run_end.tolist(), self.run_msg.tolist(), strict=True):
            k = min(b, hi) - max(a, lo)
            if k > 0:
                out[m] = out.get(m, 0) + k
        return out

    def sums(self, n: int, lasts: IntArray, flagged: IntArray) -> Sums:
        """Per-message sums over the first ``n`` packets (:func:`~.train_sums.message_sums`)."""
        extra = self.retry_attempts - 1 if self.retry_index.size else self.retry_index
        return message_sums(self.msg, self.service, self.run_start, self.run_end, self.run_msg, self.cum, n,
                            self.retry_index, extra, lasts, self.msg[lasts] if lasts.size else lasts,
                            self.msg[flagged] if flagged.size else flagged)


@dataclass(frozen=True)
class Part:
    """Packets a sender passes to the next hop during a plan, in the order they leave (and arrive)."""

    msg: IntArray
    seq: IntArray
    bits: FloatArray
    ready: FloatArray
    #: arrival of the first packet of each message, s
    first_s: dict[int, float]


def arrivals_by_message(tr: Train) -> dict[int, FloatArray]:
    """Departure times of each message's packets that get through (not lost), in train order, s."""
    if tr.run_start.size <= FEW_RUNS and not tr.doom_index.size:
        out: dict[int, list[FloatArray]] = {}
        for a, b, m in zip(tr.run_start.tolist(), tr.run_end.tolist(), tr.run_msg.tolist(), strict=True):
            out.setdefault(m, []).append(tr.depart[a:b])
        return {m: out[m][0] if len(out[m]) == 1 else np.concatenate(out[m]) for m in sorted(out)}
    msg, depart = tr.msg, tr.depart
    if tr.doom_index.size:
        ok = np.ones(msg.size, dtype=bool)
        ok[tr.doom_index] = False
        msg, depart = msg[ok], depart[ok]
    order = np.argsort(msg, kind="stable")   # grouped by message, train order within a message
    ids, starts = np.unique(msg[order], return_index=True)
    ends = np.append(starts[1:], order.size)
    grouped = depart[order]
    return {m: grouped[a:b] for m, a, b in zip(ids.tolist(), starts.tolist(), ends.tolist(), strict=True)}


def arrivals_of(tr: Train, ids: list[int]) -> dict[int, FloatArray]:
    """:func:`arrivals_by_message` of the messages ``ids`` only (each in the train), in the order given, s.

    The same arrays (each message's departures in train order), picked message by message -- a comparison per
    message over the train, or the slices of its runs -- instead of sorting the whole train by message: a plan
    needs the times of the few messages it completes, not of every message the train carries.
    """
    if tr.run_start.size <= FEW_RUNS and not tr.doom_index.size:
        wanted = set(ids)
        got: dict[int, list[FloatArray]] = {}
        for a, b, m in zip(tr.run_start.tolist(), tr.run_end.tolist(), tr.run_msg.tolist(), strict=True):
            if m in wanted:
                got.setdefault(m, []).append(tr.depart[a:b])
        return {m: got[m][0] if len(got[m]) == 1 else np.concatenate(got[m]) for m in ids}
    msg, depart = tr.msg, tr.depart
    if tr.doom_index.size:
        ok = np.ones(msg.size, dtype=bool)
        ok[tr.doom_index] = False
        msg, depart = msg[ok], depart[ok]
    return {m: depart[msg == m] for m in ids}


def arrival_counts(tr: Train) -> dict[int, int]:
    """Packets of each message that get through (not lost), by increasing id: the sizes of
    :func:`arrivals_by_message`'s arrays, without gathering the times."""
    if tr.run_start.size <= FEW_RUNS and not tr.doom_index.size:
        out: dict[int, int] = {}
        for a, b, m in zip(tr.run_start.tolist(), tr.run_end.tolist(), tr.run_msg.tolist(), strict=True):
            out[m] = out.get(m, 0) + (b - a)
        return dict(sorted(out.items()))
    msg = tr.msg
    if tr.doom_index.size:
        ok = np.ones(msg.size, dtype=bool)
        ok[tr.doom_index] = False
        msg = msg[ok]
    if msg.size == 0:
        return {}
    lo = int(msg.min())
    count = np.bincount(msg - lo)
    ids = count.nonzero()[0]
    return dict(zip((ids + lo).tolist(), count[ids].tolist(), strict=True))


def alive_mask(msg: IntArray, alive_ids: BoolArray) -> BoolArray:
    """Which entries belong to messages still in flight (``alive_ids[m]``: message ``m`` is)."""
    out: BoolArray = alive_ids[msg]
    return out


def merge_parts(parts: list[Part]) -> Packets | None:
    """The packets arriving from upstream senders as one sequence in order of arrival (stable)."""
    if not parts:
        return None
    return _merge([(p.msg, p.seq, p.bits, p.ready) for p in parts])


def _merge(parts: list[Packets]) -> Packets:
    """Sequences each in order of arrival as one (stable: at a tie, the earlier sequence first)."""
    if len(parts) == 1:
        return parts[0]
    return _merge_fields([p[0] for p in parts], [p[1] for p in parts], [p[2] for p in parts], [p[3] for p in parts])


def _merge_fields(msg_parts: list[IntArray], seq_parts: list[IntArray], bits_parts: list[FloatArray],
                  ready_parts: list[FloatArray]) -> Packets:
    """:func:`_merge` of sequences given field by field (two or more)."""
    msg = np.concatenate(msg_parts)
    seq = np.concatenate(seq_parts)
    bits = np.concatenate(bits_parts)
    ready = np.concatenate(ready_parts)
    if ready.size > 1 and bool((ready[1:] < ready[:-1]).any()):   # each part is in order: a merge of sorted runs
        order = ready.argsort(kind="stable")
    else:
        return msg, seq, bits, ready
    return msg[order], seq[order], bits[order], ready[order]


class Tail:
    """The arrivals at a node beyond its planned train: the senders' parts, merged only as far as asked.

    A commit at ``t_s`` needs only what has arrived by then (:meth:`upto`), usually a fraction of what the
    senders' trains bring; the merged prefix is the prefix of the merged whole (:func:`merge_parts`), since
    each part is in order of arrival and the merge is stable.

    Parameters
    ----------
    parts : list of (msg, seq, bits, ready)
        What each sender passes on, in the senders' processing order, each in order of arrival (``ready``, s).
    """

    def __init__(self, parts: list[Packets]) -> None:
        self.parts = [p for p in parts if p[0].size]
        self._whole: Packets | None = None

    def arrays(self) -> Packets:
        """All of it in order of arrival (merged once)."""
        if self._whole is None:
            self._whole = _merge(self.parts) if self.parts else (
                np.empty(0, np.int64), np.empty(0, np.int64), np.empty(0, np.float64), np.empty(0, np.float64))
        return self._whole

    def upto(self, t_s: float) -> Packets:
        """What has arrived by ``t_s`` (s), in order of arrival: the prefix of :meth:`arrays` with ``ready <= t_s``."""
        if self._whole is not None or len(self.parts) <= 1:
            whole = self.arrays()
            k = int(np.searchsorted(whole[3], t_s, side="right"))
            return whole[0][:k], whole[1][:k], whole[2][:k], whole[3][:k]
        msg: list[IntArray] = []
        seq: list[IntArray] = []
        bits: list[FloatArray] = []
        ready: list[FloatArray] = []
        for m, q, b, r in self.parts:   # the heads that have arrived, field by field
            at = r.searchsorted(t_s, side="right")
            if at:
                msg.append(m[:at])
                seq.append(q[:at])
                bits.append(b[:at])
                ready.append(r[:at])
        if not ready:
            return (np.empty(0, np.int64), np.empty(0, np.int64), np.empty(0, np.float64), np.empty(0, np.float64))
        if len(ready) == 1:
            return msg[0], seq[0], bits[0], ready[0]
        return _merge_fields(msg, seq, bits, ready)

    def first_s(self) -> float:
        """The first arrival, s (``inf``: none)."""
        return min((float(p[3][0]) for p in self.parts), default=math.inf)

