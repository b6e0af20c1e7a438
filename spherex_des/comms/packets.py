"""The state of the packet transport: messages, their packets and each node's queue (no SimPy).

A message of ``size_bytes`` is split into ``ceil(8 size / packet_bits)`` packets (the last one may
be shorter).  Every node keeps its packets in one FIFO queue; the head of the queue is the packet
being transmitted, with the bits left of its current attempt.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Hashable
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

Node = Hashable
IntArray = npt.NDArray[np.int64]
FloatArray = npt.NDArray[np.float64]


@dataclass
class Message:
    """A data product on its way to its destination.

    Attributes
    ----------
    msg_id : int
        Sequence number, unique in the run.
    src, dst : Node
        Origin and destination nodes.
    size_bytes : int
        Payload size, B.
    created_s : float
        Creation time, s.
    packets : int
        Number of packets.
    last_bits : int
        Size of the last packet, bit.
    holder : Node
        Node that holds the message's last packet.
    hops : int
        Links the whole message has crossed.
    held : bool
        Whether it is waiting for a route.
    delivered_packets : int
        Packets that reached ``dst``.
    present : set
        Nodes where the message is *present* (its first packet has arrived, its last has not left);
        a node transmits (holds a share of the channel) while some message is present there.
    airtime_s : dict
        Time spent transmitting the message's packets, per sender, s.
    retransmissions : dict
        Failed attempts per sender.
    next_of : dict
        Next hop each sender last used for the message.
    passed : set
        Nodes the message's last packet has left; packets overtaken on another route that reach
        them later do not make the message present there again.
    """

    msg_id: int
    src: Node
    dst: Node
    size_bytes: int
    created_s: float
    packets: int
    last_bits: int
    holder: Node
    hops: int = 0
    held: bool = False
    delivered_packets: int = 0
    present: set[Node] = field(default_factory=set)
    airtime_s: dict[Node, float] = field(default_factory=dict)
    retransmissions: dict[Node, int] = field(default_factory=dict)
    next_of: dict[Node, Node] = field(default_factory=dict)
    passed: set[Node] = field(default_factory=set)

    def bits_of(self, seq: int, packet_bits: int) -> int:
        """Size of packet ``seq``, bit."""
        return self.last_bits if seq == self.packets - 1 else packet_bits


def split_packets(size_bytes: int, packet_bits: int) -> tuple[int, int]:
    """Number of packets of a message and the size of its last one (bit)."""
    bits = 8 * size_bytes
    count = -(-bits // packet_bits)
    return count, bits - (count - 1) * packet_bits


class NodeQueue:
    """One node's FIFO of packets and the state of its head transmission.

    The queue is kept as numpy arrays (message id, packet index, size in bit, arrival time in s)
    with a read offset, plus a small buffer of single appends, so that the burst engine reads and
    writes whole trains without conversions and the packet engine pops and appends one at a time.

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

    def __init__(self) -> None:
        self._msg: IntArray = np.empty(0, np.int64)
        self._seq: IntArray = np.empty(0, np.int64)
        self._bits: FloatArray = np.empty(0, np.float64)
        self._ready: FloatArray = np.empty(0, np.float64)
        self._h = 0
        self._buf: deque[tuple[int, int, float, float]] = deque()
        self.work_left: float | None = None
        self.attempts = 0
        self.mark_s = 0.0
        self.rate_bps = 0.0
        self.token = 0
        self.finish_s = 0.0
        self.counts: dict[int, int] = {}

    def __len__(self) -> int:
        return self._msg.size - self._h + len(self._buf)

    def __bool__(self) -> bool:
        return len(self) > 0

    def _flush(self) -> None:
        if self._h or self._buf:
            if self._buf:
                m, s, b, r = zip(*self._buf, strict=True)
                self._msg = np.concatenate([self._msg[self._h:], np.asarray(m, np.int64)])
                self._seq = np.concatenate([self._seq[self._h:], np.asarray(s, np.int64)])
                self._bits = np.concatenate([self._bits[self._h:], np.asarray(b, np.float64)])
                self._ready = np.concatenate([self._ready[self._h:], np.asarray(r, np.float64)])
            else:
                self._msg, self._seq = self._msg[self._h:], self._seq[self._h:]
                self._bits, self._ready = self._bits[self._h:], self._ready[self._h:]
            self._h = 0
            self._buf = deque()

    def arrays(self) -> tuple[IntArray, IntArray, FloatArray, FloatArray]:
        """The whole queue as ``(msg, seq, bits, ready)`` arrays, head first."""
        self._flush()
        return self._msg, self._seq, self._bits, self._ready

    def head(self) -> tuple[int, int, float]:
        """``(msg, seq, bits)`` of the head packet."""
        if self._h < self._msg.size:
            h = self._h
            return int(self._msg[h]), int(self._seq[h]), float(self._bits[h])
        m, s, b, _ = self._buf[0]
        return m, s, b

    def append(self, msg: int, seq: int, bits: float, ready: float) -> None:
        """Queue one packet at the back."""
        self._buf.append((msg, seq, bits, ready))
        self.counts[msg] = self.counts.get(msg, 0) + 1

    def extend(self, msg: int, bits: FloatArray, ready: float) -> None:
        """Queue all packets ``0..len(bits)-1`` of a message at the back."""
        self._flush()
        n = bits.size
        self._msg = np.concatenate([self._msg, np.full(n, msg, np.int64)])
        self._seq = np.concatenate([self._seq, np.arange(n, dtype=np.int64)])
        self._bits = np.concatenate([self._bits, bits.astype(np.float64)])
        self._ready = np.concatenate([self._ready, np.full(n, ready)])
        self.counts[msg] = self.counts.get(msg, 0) + n

    def popleft(self) -> tuple[int, int, float]:
        """Remove the head packet, reset the head state, and return its ``(msg, seq, bits)``."""
        out = self.head()
        if self._h < self._msg.size:
            self._h += 1
        else:
            self._buf.popleft()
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

    def replace(self, msg: IntArray, seq: IntArray, bits: FloatArray, ready: FloatArray,
                counts: dict[int, int]) -> None:
        """Set the whole queue (the head state is left to the caller)."""
        self._msg, self._seq, self._bits, self._ready = msg, seq, bits, ready
        self._h = 0
        self._buf = deque()
        self.counts = counts

    def remove_message(self, msg_id: int) -> int:
        """Drop every packet of a message; return how many were removed."""
        if msg_id not in self.counts:
            return 0
        msg, seq, bits, ready = self.arrays()
        head_gone = bool(msg.size) and int(msg[0]) == msg_id
        keep = msg != msg_id
        removed = int(msg.size - np.count_nonzero(keep))
        self.replace(msg[keep], seq[keep], bits[keep], ready[keep],
                     {m: c for m, c in self.counts.items() if m != msg_id})
        if head_gone:
            self.reset_head()
        return removed

    def bits_queued(self, now_s: float) -> float:
        """Bits waiting at this node at ``now_s`` (the head counts with its bits left), bit."""
        total = float(self._bits[self._h:].sum()) + float(sum(b for _, _, b, _ in self._buf))
        if self.work_left is not None and len(self):
            left = max(0.0, self.work_left - (now_s - self.mark_s) * self.rate_bps)
            total += left - self.head()[2]
        return total
