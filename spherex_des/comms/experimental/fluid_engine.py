"""``fidelity: fluid`` -- message-level transport: each node a fluid FIFO server (SimPy via the base).

Experimental: no bundled scenario uses it.  It is kept because it is tested against the packet
reference and the closed forms, it is in the golden event logs, and ``budget transfer --fidelity
fluid`` uses it; ``message`` is the faster message-level transport for runs.

The engine plans like :class:`~spherex_des.comms.transport.engines.burst.BurstEngine` (see
:mod:`~spherex_des.comms.transport.engines.planned`), but a node's future is computed on the segments of
:mod:`~spherex_des.comms.experimental.fluid` instead of packet by packet: a plan costs the order of the segments
(a few per message and node), not of the packets.  Records are the same: a message's last bit
crosses a link, a message is complete at the destination.

Packet errors: at the first plan that sees message ``m`` at node ``u``, the attempts of its packets
there are drawn as the packet engines draw them (geometric per packet, truncated at the retry limit,
:func:`~spherex_des.comms.transport.kernels.attempts.retried_packets`); ``m``'s bits at ``u`` then take
``attempts / packets`` times their plain airtime, its record carries the failed attempts, and a packet
that exhausts the retries drops the message when ``u`` has sent the bits before it.

A fluid has no packet boundaries: at a commit each node keeps the bits of each message that have
arrived and not left (floats), and a message counts the whole packets delivered of it, so the mesh's
books balance to within a packet per message in flight.  Amounts below :data:`EPS_BITS` are taken as gone.
"""

from __future__ import annotations

from collections.abc import Callable, Hashable
from dataclasses import dataclass

from spherex_des.comms.experimental.fluid import Comp, Segment, coalesce, receive, serve
from spherex_des.comms.experimental.fluid_queue import FluidQueue
from spherex_des.comms.transport.api import EngineHost
from spherex_des.comms.transport.engines.planned import FIRST_WINDOW_S, Plan, PlannedEngine, Record
from spherex_des.comms.transport.kernels.attempts import retried_packets

Node = Hashable

#: Bits of a message at a node below which they count as gone (float rounding of the slices), bit.
EPS_BITS = 1e-6


@dataclass
class _Flow:
    """One node in a plan: what it holds and receives (in FIFO order) and how fast it sends."""

    node: Node
    nxt: Node | None
    rate_bps: float
    segments: list[Segment]
    #: how many of ``segments`` were queued at the node when the plan was made
    n_own: int
    #: how many of ``segments`` are served in the plan (the others start beyond its window)
    served: int
    #: the queue's version when the plan was made
    version: int


@dataclass
class _Attempts:
    """The attempts of a message's packets at one sender: time per bit factor, failed attempts, loss."""

    factor: float
    retx: int
    #: bits sent before the packet that exhausts its retries (``None``: none does)
    doom_bits: float | None
    doom_packet: int
    #: bits of the message the node has sent so far
    sent_bits: float = 0.0


class FluidEngine(PlannedEngine[FluidQueue, _Flow, list[Segment]]):
    """Advances the mesh as fluid FIFO servers (see the module docstring).

    Parameters
    ----------
    mesh : EngineHost
        The state it advances.
    """

    #: A fluid relay passes a message's bits on for as long as the message is present: the
    #: work-conserving scheduler deals the band among the nodes where messages are present.
    backlog_is_presence = True

    def __init__(self, mesh: EngineHost) -> None:
        self._attempts: dict[Node, dict[int, _Attempts]] = {}   # per sender, per message
        self._delivered: dict[int, float] = {}
        self._doomed: set[Node] = set()   # senders where some message has a packet that exhausts its retries
        self._packet_bits = float(mesh.config.packet_bits)
        super().__init__(mesh, FIRST_WINDOW_S)

    def _new_queue(self) -> FluidQueue:
        """An empty queue for a node."""
        return FluidQueue(self.mesh.config.packet_bits)

    # -- attempts ---------------------------------------------------------------------------------
    def _attempts_of(self, m: int, node: Node, per: float) -> _Attempts:
        """The attempts of message ``m``'s packets at ``node`` (drawn the first time, at packet error rate ``per``).

        Each packet needs a geometric number of attempts; the first packet that needs more than
        ``1 + arq_max_retries`` is where the message is lost, and the attempts of the packets before it
        make the time per bit (``factor``) and the failed attempts (``retx``).
        """
        mine = self._attempts.setdefault(node, {})
        got = mine.get(m)
        if got is None:
            msg = self.mesh.in_flight[m]
            n = msg.packets
            a_max = 1 + self.mesh.config.arq_max_retries
            index, draws = retried_packets(self.mesh.rng, per, n)
            doom_bits: float | None = None
            doom_packet = -1
            if index.size:
                over = draws > a_max
                if bool(over.any()):
                    k = int(over.argmax())
                    doom_packet = int(index[k])
                    doom_bits = min(doom_packet * self._packet_bits, 8.0 * msg.size_bytes)
                    index, draws = index[:k], draws[:k]
                extra = int((draws - 1).sum())
            else:
                extra = 0
            got = mine[m] = _Attempts((n + extra) / n, extra, doom_bits, doom_packet)
            if doom_bits is not None:
                self._doomed.add(node)
        return got

    def _work_of(self, node: Node, per: float, rate_bps: float) -> Callable[[Segment], float]:
        """``work_of(segment)``: the time ``node`` spends sending a segment at ``rate_bps``, s."""
        factors: dict[int, float] = {}
        in_flight = self.mesh.in_flight

        def work_of(seg: Segment) -> float:
            work = 0.0
            for c in seg.comps:
                f = factors.get(c.msg)
                if f is None:
                    f = factors[c.msg] = (self._attempts_of(c.msg, node, per).factor if c.msg in in_flight
                                          else 0.0)
                work += c.bits * f
            return work / rate_bps
        return work_of

    # -- planning ---------------------------------------------------------------------------------
    def _plan_node(self, node: Node, queue: FluidQueue, outs: list[list[Segment]], plan: Plan[list[Segment]]) -> None:
        """``node`` serves its segments, then those its senders' ``outs`` bring, as one fluid FIFO."""
        mesh, t0 = self.mesh, self._t0
        own = queue.segments
        queue.appended = []   # this plan reads them
        if not own and not outs:
            return
        segments = own + receive(outs) if outs else list(own)
        link, rate = self._link_rate(node, plan.shares)
        if link is None or rate <= 0.0:   # paused: nothing leaves; arrivals join the back of the queue
            self._flows.append(_Flow(node, None if link is None else link[0], 0.0, segments, len(own), 0,
                                     queue.version))
            return
        nxt, edge = link
        served = serve(segments, t0, t0 + self._window_s, self._work_of(node, float(edge["per"]), rate))
        if served < len(segments):   # beyond the window this node's future is not planned
            self._window_ends(segments[served - 1].d_s)
        self._flows.append(_Flow(node, nxt, rate, segments, len(own), served, queue.version))
        if not outs and served < len(segments):
            self._behind.add(node)
        if nxt != mesh.sink:
            plan.incoming.setdefault(nxt, []).append(segments[:served])

    def _plan_records(self, plan: Plan[list[Segment]]) -> None:
        """The plan's records, presence changes and losses (the skeleton then finds the horizon).

        Per sender: each message's final bits leaving are a ``msg_forwarded`` record (with the airtime of
        its bits up to them), bits of it that leave later (overtaken on another route) and bits of
        messages whose final bits are elsewhere are partial airtime; into the destination, a message
        is complete when all the bits it still lacks have arrived.
        """
        mesh = self.mesh
        in_flight = mesh.in_flight
        events, records = plan.events, plan.records
        partial: dict[int, dict[Node, tuple[float, int, Node]]] = {}
        into_sink: dict[int, tuple[float, float, tuple[float, int], Node]] = {}   # bits, last arrival, key, sender
        for fl in self._flows:
            seen: set[int] = set()
            for seg in fl.segments[fl.n_own:]:
                for c in seg.comps:
                    m = c.msg
                    if m not in seen:
                        seen.add(m)
                        self._arrival(events, seg.a_s, m, fl.node)
            if fl.rate_bps <= 0.0 or fl.nxt is None:
                continue
            key = mesh.order_key(fl.node)
            per_bit = 1.0 / fl.rate_bps
            sent: dict[int, float] = {}    # bits of each message this node sends in the plan
            last_t: dict[int, float] = {}
            upto: dict[int, float] = {}    # ... up to and with the segment of its final bits
            to_sink = fl.nxt == mesh.sink
            mine = self._attempts.get(fl.node, {})
            doomed = fl.node in self._doomed
            for seg in fl.segments[:fl.served]:
                finals: list[int] = []
                for c in seg.comps:
                    m = c.msg
                    before = sent.get(m)
                    if before is None:
                        if m not in in_flight:
                            continue
                        before = 0.0
                    sent[m] = before + c.bits
                    if doomed:
                        self._doom_in(mine[m], before, c, seg, m, fl.node)
                    if c.final:
                        finals.append(m)
                    if to_sink:
                        got = into_sink.get(m)
                        bits = (got[0] if got is not None else 0.0) + c.bits
                        t_in = seg.d_s if got is None or seg.d_s > got[1] else got[1]
                        into_sink[m] = (bits, t_in, key, fl.node)
                for m in finals:
                    last_t[m] = seg.d_s
                    upto[m] = sent[m]
            for m in sorted(sent):
                at = mine[m]
                air_s = sent[m] * at.factor * per_bit
                if m in last_t:
                    upto_s = upto[m] * at.factor * per_bit
                    events.append((last_t[m], -1, m, fl.node))
                    records.append(Record(last_t[m], key, 0, m, fl.node, fl.nxt, upto_s, at.retx))
                    if air_s > upto_s:
                        partial.setdefault(m, {})[fl.node] = (air_s - upto_s, 0, fl.nxt)
                else:
                    partial.setdefault(m, {})[fl.node] = (air_s, 0, fl.nxt)
        for m in sorted(into_sink):
            msg = in_flight.get(m)
            if msg is None:
                continue
            bits, t_in, key, sender = into_sink[m]
            need = 8.0 * msg.size_bytes - self._delivered.get(m, 0.0)
            if bits < need - EPS_BITS * max(1.0, need):
                continue
            records.append(Record(t_in, key, 1, m, sender, mesh.sink, 0.0, 0, partial.get(m)))
            events.append((t_in, 0, m, sender))

    def _doom_in(self, at: _Attempts, before_bits: float, c: Comp, seg: Segment, m: int, node: Node) -> None:
        """If the packet that exhausts its retries is among ``c``'s bits, the message is lost when it is sent."""
        if at.doom_bits is None:
            return
        start = at.sent_bits + before_bits
        if start <= at.doom_bits < start + c.bits:
            t_doom = seg.s_s + (seg.d_s - seg.s_s) * (at.doom_bits - start) / c.bits
            self._doom(t_doom, m, node, at.doom_packet)

    # -- committing -------------------------------------------------------------------------------
    def _commit_flow(self, fl: _Flow, queue: FluidQueue | None, t_s: float) -> None:
        """Write ``fl``'s state at ``t_s`` into its node's queue and the messages.

        Only what the plan served or received changes: segments queued beyond the window stay as they are.
        """
        mesh = self.mesh
        sink = mesh.sink
        before: dict[int, float] = {}   # bits that left, per message, up to its final ones
        after: dict[int, float] = {}    # and after them
        final_gone: set[int] = set()
        segs, n_own, served = fl.segments, fl.n_own, fl.served
        exact = queue is not None and queue.version == fl.version
        if exact and queue is not None:   # (exact implies a queue)
            queue.forget(segs[:min(served, n_own)])   # (before their components change)
        node = fl.node
        head = self._settle(segs[:served], t_s, before, after, final_gone, node)
        if served < n_own:
            mid, tail = segs[served:n_own], self._settle(segs[n_own:], t_s, before, after, final_gone, node)
        else:
            mid, tail = [], self._settle(segs[served:], t_s, before, after, final_gone, node)
        if queue is not None:
            head = coalesce(head) if len(head) > 1 else head   # (one segment: nothing to join)
            tail = coalesce(tail) if len(tail) > 1 else tail
            front = mid if mid else head
            if tail and front and not any(c.final for c in front[-1].comps):
                # the queue ended in bits that are nobody's last: they join the group that came in
                last = front.pop()
                if front is mid and exact:
                    queue.forget([last])
                tail = coalesce([last, *tail])
            appended, queue.appended = queue.appended, []   # queued since the plan (absorbed)
            if exact:
                queue.forget(appended)
                queue.replace(head, mid, tail + appended)
            else:   # a message ended since the plan (delivered): recount what is left
                queue.set_segments(head + mid + tail + appended, mesh.in_flight)
        if before or after:
            self._book(fl, before, after, final_gone, fl.nxt == sink)

    def _end_commit(self) -> None:
        mesh = self.mesh
        if len(self._delivered) > 2 * len(mesh.in_flight) + 16:
            for m in [m for m in self._delivered if m not in mesh.in_flight]:
                del self._delivered[m]
            for mine in self._attempts.values():
                for m in [m for m in mine if m not in mesh.in_flight]:
                    del mine[m]

    def _settle(self, segments: list[Segment], t_s: float, before: dict[int, float], after: dict[int, float],
                final_gone: set[int], node: Node) -> list[Segment]:
        """What of ``segments`` is at ``node`` at ``t_s`` (arrived, not left).

        The bits that left are added up per message in ``before`` (up to and with the segment of its
        final bits) or ``after`` (later: they overtook it on another route); messages whose final bits
        left go into ``final_gone``.  A message whose bits have started to arrive is present at the node
        (unless its final bits have passed it already).
        """
        in_flight = self.mesh.in_flight
        kept: list[Segment] = []
        for seg in segments:
            if seg.a_s > t_s:
                break   # received later (and so is every segment after it): nothing of it is here yet
            x = seg.departed(t_s)
            if x <= 0.0 and t_s >= seg.e_s and self._arrived_whole(seg):
                # all here, nothing left: the segment stays as it is, queued (its components are their own now)
                for c in seg.comps:
                    c.parent = None
                    c.off = c.dep = 0.0
                    here = in_flight[c.msg]   # (_arrived_whole: every message is in flight)
                    if node not in here.passed:
                        here.present.add(node)
                seg.a_s = seg.e_s = t_s
                kept.append(seg)
                continue
            whole = x >= 1.0
            comps: list[Comp] = []
            gone: list[int] = []
            for c in seg.comps:
                m = c.msg
                msg = in_flight.get(m)
                if msg is None:
                    c.dep = c.bits
                    continue
                if node not in msg.passed:
                    msg.present.add(node)
                bits = c.bits
                p = c.parent
                arr = bits if p is None else min(bits, max(0.0, p.dep - c.off))
                dep = arr if whole else min(x * bits, arr)
                if arr - dep < EPS_BITS and (whole or not c.final):   # a last bit leaves at its record
                    dep = arr
                elif dep < EPS_BITS:
                    dep = 0.0
                c.dep = dep
                if dep > 0.0:
                    tally = after if m in final_gone else before
                    tally[m] = tally.get(m, 0.0) + dep
                if arr >= bits > dep:   # all of it arrived: what is left stays in the same component
                    c.bits, c.parent, c.off = bits - dep, None, 0.0   # (``dep`` stays for the next hop's reading)
                    comps.append(c)
                elif arr > dep:
                    comps.append(Comp(m, arr - dep, False))
                elif c.final and dep >= bits:
                    gone.append(m)
            if gone:
                final_gone.update(gone)
            if comps:
                kept.append(Segment(t_s, t_s, comps))
        return kept

    def _arrived_whole(self, seg: Segment) -> bool:
        """Whether every component of a segment has wholly arrived (its sender has sent all of it)."""
        in_flight = self.mesh.in_flight
        for c in seg.comps:
            p = c.parent
            if c.msg not in in_flight or (p is not None and p.dep - c.off < c.bits):
                return False
        return True

    def _book(self, fl: _Flow, before: dict[int, float], after: dict[int, float], final_gone: set[int],
              to_sink: bool) -> None:
        """Charge the airtime of what left a node and move the messages on (as the burst engine's commit)."""
        mesh = self.mesh
        for m in sorted(before.keys() | after.keys()):
            msg = mesh.in_flight.get(m)
            if msg is None:
                continue
            b, a = before.get(m, 0.0), after.get(m, 0.0)
            at = self._attempts[fl.node][m]
            at.sent_bits += b + a
            if fl.nxt is not None:
                msg.next_of[fl.node] = fl.nxt
            if to_sink:
                got = self._delivered[m] = self._delivered.get(m, 0.0) + b + a
                msg.delivered_packets = min(msg.packets, int(got / self._packet_bits + 1e-9))
            if m in final_gone:   # its record carried the airtime up to the last bit
                msg.present.discard(fl.node)
                msg.passed.add(fl.node)
                add = a
            else:
                add = b + a
            if add > 0.0 and fl.rate_bps > 0.0:
                msg.airtime_s[fl.node] = msg.airtime_s.get(fl.node, 0.0) + add * at.factor / fl.rate_bps
                mesh.book_on_air(msg, fl.node, add * at.factor / fl.rate_bps, self._shares.get(fl.node, 0.0))
