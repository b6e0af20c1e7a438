"""A data product on its way and how it is cut into packets (no SimPy).

A message of ``size_bytes`` is split into ``ceil(8 size / packet_bits)`` packets (the last one may
be shorter).
"""

from __future__ import annotations

from collections.abc import Hashable
from dataclasses import dataclass, field

Node = Hashable

__all__ = ["Message", "Node", "split_packets"]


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
        Time spent transmitting the message's packets, per sender, s (elapsed, at the sender's shares of the
        channel).
    on_air_s : dict
        Of that, the time the sender was on the air, per sender, s (:mod:`~spherex_des.comms.radio.tx_power`).
    band_s : dict
        Band-seconds of that airtime (each stretch times the share it was sent at), per sender, s.
    optical_s : dict
        Of ``airtime_s`` and ``on_air_s``, what was sent on the optical link, per sender: ``(elapsed_s, on_air_s)``.
    retransmissions : dict
        Failed attempts per sender.
    next_of : dict
        Next hop each sender last used for the message.
    passed : set
        Nodes the message's last packet has left.  Packets of it that reach such a node later (overtaken
        on another route, or sent back through it by a reroute) make the message present there again
        until the node's last queued packet of it leaves (:mod:`~spherex_des.comms.transport.presence`).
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
    on_air_s: dict[Node, float] = field(default_factory=dict)
    band_s: dict[Node, float] = field(default_factory=dict)
    optical_s: dict[Node, tuple[float, float]] = field(default_factory=dict)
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
