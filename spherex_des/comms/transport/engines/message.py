"""``fidelity: message`` -- store and forward of whole messages, the paper's transfer model (SimPy via the base).

The paper (§V, step vi) times a transfer as the number of hops times the time to send the message
over a hop: every relay receives the whole message before it passes it on.  Here every node is a FIFO
of whole messages served at the rate of its share of the channel: a message joins a node's queue when
its last bit has arrived, and the node sends the messages it holds one after the other.  With
``K`` identical links a lone message takes ``K size / R``
(:func:`~spherex_des.comms.analysis.pipeline.message_pipeline_time_s`), against ``(K - 1) T + size / R``
when the packets are pipelined (``burst``, ``packet``).

The engine plans like the others (:mod:`~spherex_des.comms.transport.engines.planned`): while the allocation
does not change, a node's next departures follow from its queue and its arrivals in closed form,
``s_i = max(a_i, d_{i-1})``, ``d_i = s_i + w_i / r``.  A plan costs the order of the messages that
leave in it.

Packet errors: the first time a message is sent by a node, the attempts of its packets there are
drawn as the packet engines draw them (geometric per packet, truncated at the retry limit,
:func:`~spherex_des.comms.transport.kernels.attempts.retried_packets`); the message's work ``w_i`` is its bits times
their attempts.  A packet that exhausts its retries drops the message when the node has sent the
attempts before it.  A message whose transmission is cut by a reroute starts again from its first
bit on the new link (the receiver never had it whole); the abandoned attempt's airtime is charged.
"""

from __future__ import annotations

import math
from collections.abc import Hashable
from dataclasses import dataclass, field

from spherex_des.comms.transport.api import EngineHost
from spherex_des.comms.transport.engines.planned import FIRST_WINDOW_S, Plan, PlannedEngine, Record
from spherex_des.comms.transport.kernels.attempts import retried_packets
from spherex_des.comms.transport.kernels.message_queue import MessageQueue

Node = Hashable


@dataclass(frozen=True)
class MessageAttempts:
    """What sending one message over one link takes, in attempt-bits (bits times their attempts).

    Attributes
    ----------
    work_bits : float
        Attempt-bits of the whole message, bit.
    retx : int
        Failed attempts.
    doom_bits : float or None
        Attempt-bits sent when the packet that exhausts its retries has failed its last attempt
        (``None``: no packet does).
    doom_packet : int
        That packet's index (-1 when none).
    """

    work_bits: float
    retx: int
    doom_bits: float | None = None
    doom_packet: int = -1


def message_attempts(retried: tuple[list[int], list[int]], packets: int, packet_bits: float, last_bits: float,
                     max_attempts: int) -> MessageAttempts:
    """The attempts of a message's packets over one link (pure).

    Parameters
    ----------
    retried : (list of int, list of int)
        Indices of the packets whose first attempt fails (increasing) and the attempts they need
        (:func:`~spherex_des.comms.transport.kernels.attempts.retried_packets`).
    packets : int
        Packets in the message.
    packet_bits, last_bits : float
        Size of a packet and of the last one, bit.
    max_attempts : int
        Attempts a packet may take (``1 + arq_max_retries``).
    """
    bits = packet_bits * (packets - 1) + last_bits
    extra_bits = 0.0
    retx = 0
    for i, a in zip(*retried, strict=True):
        size = last_bits if i == packets - 1 else packet_bits
        if a > max_attempts:
            doom = packet_bits * i + extra_bits + max_attempts * size
            return MessageAttempts(bits + extra_bits, retx, doom, i)
        extra_bits += (a - 1) * size
        retx += a - 1
    return MessageAttempts(bits + extra_bits, retx)


@dataclass(slots=True)
class _Item:
    """A message a node sends in a plan: when it is at the node, when it starts and ends leaving, s."""

    msg: int
    bits: float
    arrive_s: float
    start_s: float = math.inf
    end_s: float = math.inf
    #: when the transmission that ends at ``end_s`` started (earlier than the plan for a head in progress), s
    mark_s: float = math.inf
    #: attempt-bits still to send at ``start_s``, bit
    work_bits: float = 0.0
    #: when a packet of it exhausts its retries and it is lost (``inf``: never), s
    doom_s: float = math.inf


@dataclass
class _Flow:
    """One node in a plan: what it sends, and what arrives there."""

    node: Node
    nxt: Node | None
    rate_bps: float
    #: the queue's content when the plan was made (``own[:n_own_served]`` are among ``items``)
    own: list[int]
    n_own_served: int
    #: messages that arrive from upstream in the plan, in order of arrival
    #: (``arrivals[:n_arr_served]`` are among ``items``)
    arrivals: list[_Item]
    n_arr_served: int
    items: list[_Item] = field(default_factory=list)
    version: int = 0


class MessageEngine(PlannedEngine[MessageQueue, _Flow, _Item]):
    """Advances the mesh as FIFO servers of whole messages (see the module docstring).

    Parameters
    ----------
    mesh : EngineHost
        The state it advances.
    """

    #: A message is present exactly where it is queued (whole).
    presence_is_holder = True
    #: A node where a message is present holds all of it: it has data to send.
    backlog_is_presence = True

    def __init__(self, mesh: EngineHost) -> None:
        self._attempts: dict[Node, dict[int, MessageAttempts]] = {}   # per sender, per message
        super().__init__(mesh, FIRST_WINDOW_S)

    def _new_queue(self) -> MessageQueue:
        """An empty queue for a node."""
        return MessageQueue()

    def _attempts_of(self, m: int, node: Node, per: float) -> MessageAttempts:
        """The attempts of message ``m``'s packets at ``node`` (drawn the first time, at packet error rate ``per``)."""
        mine = self._attempts.setdefault(node, {})
        got = mine.get(m)
        if got is None:
            msg = self.mesh.in_flight[m]
            index, draws = retried_packets(self.mesh.rng, per, msg.packets)
            got = mine[m] = message_attempts((index.tolist(), draws.tolist()), msg.packets,
                                             float(self.mesh.config.packet_bits), float(msg.last_bits),
                                             1 + self.mesh.config.arq_max_retries)
        return got

    def _present_sets(self) -> dict[Node, set[int]]:
        """The messages present per node: those queued there (whole), in the queue's order."""
        positions = self.mesh.positions
        return {n: set(q.entries) for n, q in self.queues.items()
                if q and n in positions}

    # -- planning ---------------------------------------------------------------------------------
    def _plan_node(self, node: Node, queue: MessageQueue, arrivals: list[_Item], plan: Plan[_Item]) -> None:
        """``node`` sends what it holds, then what ``arrivals`` bring, one whole message after the other."""
        mesh, t0 = self.mesh, self._t0
        until = t0 + self._window_s
        sink = mesh.sink
        events, records = plan.events, plan.records
        own = queue.entries
        queue.appended = []   # this plan reads them
        if not own and not arrivals:
            return
        if len(arrivals) > 1:
            arrivals.sort(key=lambda it: it.arrive_s)   # (stable: senders in processing order at a tie)
        for it in arrivals:
            events.append((it.arrive_s, 1, it.msg, node))
        link, rate = self._link_rate(node, plan.shares)
        fl = _Flow(node, None if link is None else link[0], rate, own, 0, arrivals, 0, [], queue.version)
        self._flows.append(fl)
        if link is None or rate <= 0.0:   # paused: nothing leaves; arrivals join the back of the queue
            return
        nxt, edge = link
        per = float(edge["per"])
        key = mesh.order_key(node)
        to_sink = nxt == sink
        out = None if to_sink else plan.incoming.setdefault(nxt, [])
        free = t0
        n_own, n_total = len(own), len(own) + len(arrivals)
        k = 0
        while k < n_total:
            if k < n_own:
                m = own[k]
                it = _Item(m, queue.bits[m], t0)
            else:
                it = arrivals[k - n_own]
                m = it.msg
            s = it.arrive_s if it.arrive_s > free else free
            if k and s >= until:
                break
            k += 1
            at = self._attempts_of(m, node, per)
            if k == 1 and queue.work_left is not None:   # the head's transmission started before the plan
                work, mark = queue.work_left, queue.mark_s
            else:
                work, mark = at.work_bits, s
            it.start_s, it.mark_s, it.work_bits = s, mark, work
            fl.items.append(it)
            if at.doom_bits is not None:
                left = at.doom_bits - (at.work_bits - work)   # attempt-bits up to the lost packet
                it.doom_s = free = s + max(0.0, left) / rate
                self._doom(free, m, node, at.doom_packet)
                continue
            d = it.end_s = free = s + work / rate
            events.append((d, -1, m, node))
            records.append(Record(d, key, 0, m, node, nxt, d - mark, at.retx, None, d - max(mark, t0)))
            if out is None:
                records.append(Record(d, key, 1, m, node, nxt, 0.0, 0, None))
                events.append((d, 0, m, node))
            else:
                out.append(_Item(m, it.bits, d))
        fl.n_own_served = min(k, n_own)
        fl.n_arr_served = k - fl.n_own_served
        if k < n_total:   # beyond the window this node's future is not planned
            self._window_ends(free)
            if not arrivals:
                self._behind.add(node)

    def _end_plan(self) -> None:
        """Nodes are behind, too, when they are still sending their own messages at the horizon."""
        for fl in self._flows:   # ... and those that are still sending their own messages at the horizon
            if fl.items and not fl.arrivals and fl.node not in self._behind:
                last = fl.items[-1]
                if min(last.end_s, last.doom_s) >= self._horizon:
                    self._behind.add(fl.node)

    # -- committing -------------------------------------------------------------------------------
    def _commit_flow(self, fl: _Flow, queue: MessageQueue | None, t_s: float) -> None:
        """Write ``fl``'s state at ``t_s`` into its node's queue and the messages."""
        if queue is None:
            return
        in_flight = self.mesh.in_flight
        node = fl.node
        if (not queue.appended and queue.version == fl.version and queue.work_left is None
                and not any(it.start_s < t_s for it in fl.items)
                and not (fl.arrivals and fl.arrivals[0].arrive_s <= t_s)):
            return   # nothing left, started or arrived: the queue is as the plan found it
        entries: list[int] = []
        bits: dict[int, float] = {}
        work_left: float | None = None
        mark_s = 0.0
        for it in fl.items:
            if it.arrive_s > t_s:
                break   # not here yet (nor is anything after it)
            m = it.msg
            msg = in_flight.get(m)
            if msg is None:
                continue   # delivered or dropped
            if it.end_s <= t_s:   # it has left (its record is out)
                if fl.nxt is not None:
                    msg.next_of[node] = fl.nxt
                msg.present.discard(node)
                msg.passed.add(node)
                continue
            if it.doom_s <= t_s:
                continue   # lost now (the sync that committed drops it)
            msg.present.add(node)
            msg.passed.discard(node)
            if it.start_s < t_s:   # on the air: the rest of it is left to send
                work_left = it.work_bits - (t_s - it.start_s) * fl.rate_bps
                mark_s = it.mark_s
                # its airtime is booked when it has left (from mark_s); its time on the air, plan by plan
                self.mesh.book_on_air(msg, node, t_s - max(it.mark_s, self._t0), self._shares.get(node, 0.0))
            entries.append(m)
            bits[m] = it.bits
        own_rest = fl.own[fl.n_own_served:]
        if queue.version != fl.version:
            own_rest = [m for m in own_rest if m in queue.counts]
        for m in own_rest:
            entries.append(m)
            bits[m] = queue.bits[m]
        if not fl.items and entries[:1] == fl.own[:1]:   # paused: the head keeps what it had sent
            work_left, mark_s = queue.work_left, queue.mark_s
        for it in fl.arrivals[fl.n_arr_served:]:
            if it.arrive_s > t_s:
                break
            msg = in_flight.get(it.msg)
            if msg is None:
                continue
            msg.present.add(node)
            msg.passed.discard(node)
            entries.append(it.msg)
            bits[it.msg] = it.bits
        for m in queue.appended:   # queued since the plan (absorbed)
            entries.append(m)
            bits[m] = queue.bits[m]
        queue.appended = []
        queue.set_content(entries, bits)
        queue.work_left = work_left if entries else None
        queue.mark_s = mark_s

    def _end_commit(self) -> None:
        in_flight = self.mesh.in_flight
        for mine in self._attempts.values():
            if len(mine) > 2 * len(in_flight) + 16:
                for m in [m for m in mine if m not in in_flight]:
                    del mine[m]
