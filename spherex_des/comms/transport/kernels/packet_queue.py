"""The packet engines' node queue: a FIFO of packets kept as numpy chunks (no SimPy).

Every node keeps its packets in one FIFO queue; the head of the queue is the packet being
transmitted, with the bits left of its current attempt.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Mapping

import numpy as np
import numpy.typing as npt

IntArray = npt.NDArray[np.int64]
FloatArray = npt.NDArray[np.float64]


class NodeQueue:
    """One node's FIFO of packets, kept as numpy chunks, and the state of its head transmission.

    The queue is a sequence of chunks of ``(msg, seq, bits)`` arrays with a read offset into the
    first one, plus a small buffer of single appends.  Every queued packet has arrived (the engines
    queue a packet when it is received), so only the order is kept, not the arrival times.  The
    packet engine pops and appends one packet at a time; the burst engine reads the first packets
    (:meth:`expand`), and after a train drops what left (:meth:`drop_front`) and appends what came
    (:meth:`append_arrays`).  None of these touches more of the queue than it reads or writes, so
    a backlog of a million packets costs nothing while it waits.

    Attributes
    ----------
    work_left : float or None
        Bits left in the head's current attempt; ``None`` when the head is not being sent.
    attempts : int
        Attempt number of the head (1 for the first transmission).
    mark_s : float
        Time at which ``work_left`` was last brought up to date, s.
    rate_bps : float
        Rate the head is being sent at, bit/s.
    token : int
        Increases whenever a scheduled completion becomes stale (packet fidelity).
    finish_s : float
        Scheduled end of the head's current attempt, s (packet fidelity).
    counts : dict
        Packets queued per message id.
    """

    __slots__ = (
        "_bits_total",
        "_buf",
        "_chunks",
        "_h",
        "_n",
        "attempts",
        "counts",
        "finish_s",
        "mark_s",
        "rate_bps",
        "token",
        "work_left",
    )

    def __init__(self) -> None:
        self._chunks: deque[tuple[IntArray, IntArray, FloatArray]] = deque()
        self._h = 0                      # read offset into the first chunk
        self._buf: deque[tuple[int, int, float]] = deque()
        self._n = 0
        self._bits_total = 0.0           # whole packets; integer-valued, so sums are exact
        self.work_left: float | None = None
        self.attempts = 0
        self.mark_s = 0.0
        self.rate_bps = 0.0
        self.token = 0
        self.finish_s = 0.0
        self.counts: dict[int, int] = {}

    def __len__(self) -> int:
        return self._n

    def __bool__(self) -> bool:
        return self._n > 0

    def _flush(self) -> None:
        """Move the single appends into a chunk at the back."""
        if self._buf:
            m, q, b = zip(*self._buf, strict=True)
            self._chunks.append((np.asarray(m, np.int64), np.asarray(q, np.int64), np.asarray(b, np.float64)))
            self._buf = deque()

    def _add_counts(self, counts: Mapping[int, int], sign: int) -> None:
        for m, c in counts.items():
            left = self.counts.get(m, 0) + sign * c
            if left:
                self.counts[m] = left
            else:
                del self.counts[m]

    def _count(self, msg: IntArray, sign: int) -> None:
        if msg.size == 0:
            return
        lo = int(msg.min())
        n = np.bincount(msg - lo)
        ids = np.flatnonzero(n)
        for m, c in zip((ids + lo).tolist(), n[ids].tolist(), strict=True):
            left = self.counts.get(m, 0) + sign * c
            if left:
                self.counts[m] = left
            else:
                del self.counts[m]

    def head(self) -> tuple[int, int, float]:
        """``(msg, seq, bits)`` of the head packet."""
        if self._chunks:
            m, q, b = self._chunks[0]
            h = self._h
            return int(m[h]), int(q[h]), float(b[h])
        return self._buf[0]

    def append(self, msg: int, seq: int, bits: float, ready: float) -> None:
        """Queue one packet at the back (``ready``, its arrival time in s, is not kept: it has arrived)."""
        self._buf.append((msg, seq, float(bits)))
        self._n += 1
        self._bits_total += float(bits)
        self.counts[msg] = self.counts.get(msg, 0) + 1

    def extend(self, msg: int, bits: FloatArray, ready: float) -> None:
        """Queue all packets ``0..len(bits)-1`` of a message at the back."""
        self.append_arrays(np.full(bits.size, msg, np.int64), np.arange(bits.size, dtype=np.int64),
                           bits.astype(np.float64))

    def append_arrays(self, msg: IntArray, seq: IntArray, bits: FloatArray,
                      counts: Mapping[int, int] | None = None) -> None:
        """Queue a sequence of packets at the back, in order (``counts``: packets per message, if known)."""
        if msg.size == 0:
            return
        self._flush()
        self._chunks.append((msg, seq, bits))
        self._n += int(msg.size)
        self._bits_total += float(bits.sum())
        if counts is None:
            self._count(msg, +1)
        else:
            self._add_counts(counts, +1)

    def expand(self, limit: int) -> tuple[IntArray, IntArray, FloatArray]:
        """The first ``min(limit, len(self))`` packets as ``(msg, seq, bits)`` arrays, head first."""
        self._flush()
        if self._chunks:   # the usual case: the first chunk holds them all (views, as below)
            m, q, b = self._chunks[0]
            h = self._h
            if m.size - h >= limit > 0:
                return m[h:h + limit], q[h:h + limit], b[h:h + limit]
        parts: list[tuple[IntArray, IntArray, FloatArray]] = []
        left, h = limit, self._h
        for m, q, b in self._chunks:
            if left <= 0:
                break
            k = min(m.size - h, left)
            parts.append((m[h:h + k], q[h:h + k], b[h:h + k]))
            left -= k
            h = 0
        if not parts:
            return np.empty(0, np.int64), np.empty(0, np.int64), np.empty(0, np.float64)
        if len(parts) == 1:
            return parts[0]
        return (np.concatenate([p[0] for p in parts]), np.concatenate([p[1] for p in parts]),
                np.concatenate([p[2] for p in parts]))

    def drop_front(self, n: int, counts: Mapping[int, int] | None = None) -> None:
        """Remove the first ``n`` packets (the head state is left to the caller; ``counts``: per message, if known)."""
        self._flush()
        if counts is not None:
            self._add_counts(counts, -1)
        while n > 0:
            m, _, b = self._chunks[0]
            h = self._h
            k = min(n, m.size - h)
            if counts is None:
                self._count(m[h:h + k], -1)
            self._bits_total -= float(b[h:h + k].sum())
            self._n -= k
            n -= k
            if h + k == m.size:
                self._chunks.popleft()
                self._h = 0
            else:
                self._h = h + k

    def popleft(self) -> tuple[int, int, float]:
        """Remove the head packet, reset the head state, and return its ``(msg, seq, bits)``."""
        out = self.head()
        if self._chunks:
            self._h += 1
            if self._h == self._chunks[0][0].size:
                self._chunks.popleft()
                self._h = 0
        else:
            self._buf.popleft()
        self._n -= 1
        self._bits_total -= out[2]
        left = self.counts[out[0]] - 1
        if left:
            self.counts[out[0]] = left
        else:
            del self.counts[out[0]]
        self.reset_head()
        return out

    def reset_head(self) -> None:
        """Forget the head transmission (it will start afresh)."""
        self.work_left = None
        self.attempts = 0
        self.rate_bps = 0.0
        self.token += 1

    def remove_message(self, msg_id: int) -> int:
        """Drop every packet of a message; return how many were removed."""
        removed = self.counts.pop(msg_id, 0)
        if not removed:
            return 0
        head_gone = self.head()[0] == msg_id
        self._flush()
        chunks: deque[tuple[IntArray, IntArray, FloatArray]] = deque()
        left = removed   # packets of it still to find: the chunks after the last one are kept as they are
        h = self._h      # (the read offset applies to the first chunk only)
        while left and self._chunks:
            m, q, b = self._chunks.popleft()
            if h:
                m, q, b, h = m[h:], q[h:], b[h:], 0
            k = min(left, int(m.size))
            if bool((m[:k] == msg_id).all()):   # the usual case: its packets are at the front (views, no copies)
                self._bits_total -= float(b[:k].sum())
                m, q, b = m[k:], q[k:], b[k:]
                left -= k
                if m.size:
                    chunks.append((m, q, b))
                continue
            keep = m != msg_id
            found = int(m.size - np.count_nonzero(keep))
            if found:
                self._bits_total -= float(b[~keep].sum())
                m, q, b = m[keep], q[keep], b[keep]
                left -= found
            if m.size:
                chunks.append((m, q, b))
        chunks.extend(self._chunks)
        self._chunks, self._h = chunks, 0
        self._n -= removed
        if head_gone:
            self.reset_head()
        return removed

    def total_bits(self) -> float:
        """Bits of all queued packets (whole packets), bit."""
        return self._bits_total

    def bits_queued(self, now_s: float) -> float:
        """Bits waiting at this node at ``now_s`` (the head counts with its bits left), bit."""
        total = self._bits_total
        if self.work_left is not None and self._n:
            left = max(0.0, self.work_left - (now_s - self.mark_s) * self.rate_bps)
            total += left - self.head()[2]
        return total
