"""``fidelity: packet`` -- the reference transport: every packet attempt is its own SimPy event.

Each transmitting node has one scheduled completion event for the attempt it is sending.  All
completions at one instant are settled together, farthest from the destination first, so that
packets reaching a relay at the same moment queue in a defined order.  When the allocation
changes, every transmission in progress is brought up to date (bits left at the old rate) and its
completion rescheduled at the new rate.
"""

from __future__ import annotations

from collections.abc import Hashable
from functools import partial
from typing import Any

import simpy

from spherex_des.comms.transport.api import EngineHost
from spherex_des.comms.transport.engines.head_of_line import abandon_head
from spherex_des.comms.transport.kernels.packet_queue import NodeQueue
from spherex_des.comms.transport.presence import packet_arrives, packet_leaves

Node = Hashable


class PacketEngine:
    """Advances the mesh one packet attempt at a time.

    Parameters
    ----------
    mesh : EngineHost
        The state it advances.
    """

    def __init__(self, mesh: EngineHost) -> None:
        self.mesh = mesh
        self.env = mesh.env
        #: every node's packet queue (this engine's own)
        self.queues: dict[Node, NodeQueue] = {}
        self._batch: list[tuple[Node, int]] = []
        self._settle_scheduled = False
        self._links: list[tuple[Node, Node]] | None = None
        self._force = True
        self.attempts = 0
        #: per node, the share its head is sent at and since when that share's time on the air is unbooked, s
        self._air: dict[Node, tuple[float, float]] = {}

    # -- engine interface -------------------------------------------------------------------------
    def open_queue(self, node: Node) -> None:
        """Give ``node`` an empty queue if it has none."""
        self.queues.setdefault(node, NodeQueue())

    def abandon_head(self, node: Node) -> None:
        """The route of ``node`` changed: book the attempt in progress and reset the head."""
        share, since = self._air.get(node, (0.0, self.env.now))
        abandon_head(self.mesh, node, self.queues[node], share, since)

    def sync(self, full: bool = True) -> None:
        """Settle the completions of the current instant (if any are pending).

        ``full`` marks an outside change (topology, new message): the channel is then reallocated
        even if the set of active links stays the same.
        """
        self._force = self._force or full
        if self._batch:
            self._settle()

    #: Presence follows packets, not whole messages (a topology change prunes it).
    presence_is_holder = False
    #: A relay between two packets has nothing to send (the work-conserving scheduler looks at the queues).
    backlog_is_presence = False

    def absorbs(self, node: Node) -> bool:
        """Never: every new packet is scheduled through :meth:`changed`."""
        return False

    def changed(self) -> None:
        """Reallocate the channel and (re)schedule every transmission whose rate changed.

        The scheduler runs when the set of active links changes or after an outside change; with the
        ``work_conserving`` scheduler that set changes whenever a node's queue empties or its first
        packet arrives.
        """
        mesh, now = self.mesh, self.env.now
        links = mesh.active_links()
        if self._force or links != self._links:
            mesh.shares = mesh.allocate()
        self._force = False
        self._links = links
        shares = mesh.shares
        for node in sorted(self.queues, key=mesh.rank.__getitem__):
            queue = self.queues[node]
            link = mesh.link(node)
            rate = share = 0.0
            if link is not None and len(queue) and node in shares:
                share = shares[node]
                rate = share * float(link[1]["rate_bps"])
            if queue.work_left is not None:
                if rate == queue.rate_bps:
                    if share != self._air.get(node, (share, now))[0]:   # the same rate at another share
                        self._book_on_air(node)
                        self._air[node] = (share, now)
                    continue
                if queue.rate_bps > 0.0:
                    elapsed = now - queue.mark_s
                    queue.work_left = max(0.0, queue.work_left - elapsed * queue.rate_bps)
                    self._add_airtime(node, elapsed)
                queue.mark_s = now
                queue.token += 1
                queue.rate_bps = rate
                self._air[node] = (share, now)
                if rate > 0.0:
                    self._schedule(node)
            elif len(queue) and rate > 0.0:
                queue.work_left = queue.head()[2]
                queue.attempts = 1
                queue.mark_s = now
                queue.rate_bps = rate
                self._air[node] = (share, now)
                queue.token += 1
                self._schedule(node)

    # -- events -----------------------------------------------------------------------------------
    def _schedule(self, node: Node) -> None:
        queue = self.queues[node]
        assert queue.work_left is not None
        delay = queue.work_left / queue.rate_bps
        queue.finish_s = self.env.now + delay
        self.attempts += 1
        ev = self.env.timeout(delay)
        ev.callbacks.append(partial(self._complete, node, queue.token))

    def _complete(self, node: Node, token: int, _event: Any) -> None:
        queue = self.queues.get(node)
        if queue is None or queue.token != token:
            return
        self._batch.append((node, token))
        if not self._settle_scheduled:
            self._settle_scheduled = True
            ev: simpy.Event = self.env.timeout(0.0)
            ev.callbacks.append(self._settle_event)

    def _settle_event(self, _event: Any) -> None:
        self._settle_scheduled = False
        self.mesh.run_guarded(lambda: None, full_sync=False)

    def _add_airtime(self, node: Node, elapsed_s: float) -> None:
        queue = self.queues[node]
        msg = self.mesh.messages.get(queue.head()[0]) if queue else None
        if msg is not None:
            msg.airtime_s[node] = msg.airtime_s.get(node, 0.0) + elapsed_s
        self._book_on_air(node)

    def _book_on_air(self, node: Node) -> None:
        """Book the head's time on the air since the last booking, at its share (:attr:`_air`)."""
        now = self.env.now
        share, since = self._air.get(node, (0.0, now))
        queue = self.queues[node]
        msg = self.mesh.messages.get(queue.head()[0]) if queue else None
        if msg is not None:
            self.mesh.book_on_air(msg, node, now - since, share)
        self._air[node] = (share, now)

    def _settle(self) -> None:
        """End every attempt completing now: success moves the packet on, failure retries or drops."""
        mesh, now, cfg = self.mesh, self.env.now, self.mesh.config
        batch = sorted(set(self._batch), key=lambda item: mesh.order_key(item[0]))
        self._batch.clear()
        for node, token in batch:
            queue = self.queues.get(node)
            link = mesh.link(node)
            if queue is None or queue.token != token or queue.work_left is None or link is None:
                continue
            nxt, edge = link
            msg = mesh.messages[queue.head()[0]]
            self._add_airtime(node, now - queue.mark_s)
            per = float(edge["per"])
            if per > 0.0 and mesh.rng.random() < per:
                if queue.attempts < 1 + cfg.arq_max_retries:
                    msg.retransmissions[node] = msg.retransmissions.get(node, 0) + 1
                    queue.attempts += 1
                    queue.work_left = queue.head()[2]
                    queue.mark_s = now
                    queue.token += 1
                    self._schedule(node)
                else:
                    seq = queue.head()[1]
                    mesh.drop_message(msg, node, f"packet {seq} lost after {queue.attempts} attempts (ARQ)")
                continue
            msg_id, seq, bits = queue.popleft()
            msg.next_of[node] = nxt
            if nxt == msg.dst:
                msg.delivered_packets += 1
            else:
                self.queues[nxt].append(msg_id, seq, bits, now)
                packet_arrives(msg, nxt)
            last = seq == msg.packets - 1
            packet_leaves(msg, node, last, msg_id in queue.counts)
            if last:
                mesh.forwarded(msg, node, nxt)
            if msg.delivered_packets == msg.packets:
                mesh.delivered(msg)


