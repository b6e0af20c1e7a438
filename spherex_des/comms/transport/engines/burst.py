"""``fidelity: burst`` -- exact event-saving transport: whole packet trains per allocation.

While the channel allocation does not change, every node is a constant-rate FIFO server, so the
departure time of each of its packets follows from the arrivals in closed form
(:func:`~spherex_des.comms.transport.kernels.trains.fifo_departures`).  The engine therefore *plans*: it computes the
trains of all nodes at once, farthest from the destination first (a node's departures are the next
hop's arrivals), finds the *horizon* -- the first moment the allocation of a transmitting node would
change (a message appears at or leaves a node, or with the work-conserving scheduler a queue empties or
fills, and the scheduler's shares change), or a packet exhausts its retries -- and sleeps until the next
message-level record (a message has crossed a link) or the horizon. At the horizon, or when the topology
changes or a message is created, the state is *committed* at the current time (which packet is where,
how many bits of the packet in progress are left) and re-planned.

Lossless, this reproduces the packet engine's per-packet times up to rounding; with loss the
number of attempts of each packet is drawn at once (geometric, truncated at the retry limit; only
the packets whose first attempt fails are drawn, :mod:`~spherex_des.comms.transport.kernels.attempts`), so the two
agree in distribution.  The per-message sums a plan and a commit need (airtime, failed attempts,
where a message's last packet is) are taken over runs of one message, or packet by packet where
merged flows interleave (:mod:`~spherex_des.comms.transport.kernels.train_sums`).
"""

from __future__ import annotations

import math
from collections.abc import Hashable

import numpy as np
import numpy.typing as npt

from spherex_des.comms.transport.api import EngineHost
from spherex_des.comms.transport.engines.planned import FIRST_WINDOW_S, Plan, PlannedEngine, Record
from spherex_des.comms.transport.kernels.attempts import head_progress, retried_packets
from spherex_des.comms.transport.kernels.packet_queue import NodeQueue
from spherex_des.comms.transport.kernels.packet_train import (
    Part,
    Tail,
    Train,
    alive_mask,
    arrival_counts,
    arrivals_by_message,
    arrivals_of,
    merge_parts,
)
from spherex_des.comms.transport.kernels.train_sums import message_runs, one_run
from spherex_des.comms.transport.kernels.trains import (
    fifo_departures_and_work,
    fifo_departures_held,
    first_index_by_id,
)
from spherex_des.comms.transport.messages import Message
from spherex_des.comms.transport.presence import packet_arrives, presence_changes

Node = Hashable

#: Bounds of the packets planned per node and plan; beyond them the plan ends and is renewed.
MIN_LOOKAHEAD_PACKETS = 1024
MAX_LOOKAHEAD_PACKETS = 1 << 18
#: The lower bound with the ``work_conserving`` scheduler on one band: its plans end whenever a queue
#: empties or fills (a relay that keeps up empties after every packet, and every share changes), so a long
#: lookahead is mostly thrown away.  On channels of their own such a change rarely changes a share.
MIN_LOOKAHEAD_PACKETS_WORK_CONSERVING = 4

IntArray = npt.NDArray[np.int64]
FloatArray = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]
_NONE: IntArray = np.empty(0, np.int64)
_ALL: BoolArray = np.ones(0, bool)   # stands for "every entry alive" (never indexed)


class BurstEngine(PlannedEngine[NodeQueue, Train, Part]):
    """Advances the mesh train by train (see the module docstring).

    Parameters
    ----------
    mesh : EngineHost
        The state it advances.
    """

    #: Whether a train of only what its node holds (every packet ready when the plan starts) takes the short
    #: forms: departures without the slack scan (:func:`~.kernels.trains.fifo_departures_held`), one run
    #: without comparing packets when the node holds one message (:func:`~.kernels.train_sums.one_run`), no
    #: search for gaps or arrivals.  The same floats as the general forms (``False``, the reference
    #: ``tests/validation/test_burst_fast_paths.py`` compares whole event logs against).
    held_short_forms = True
    #: Whether a held train (above) of one run -- packets of one message, whatever the node queues behind its
    #: lookahead -- is committed in scalar form (:meth:`_commit_one_message`): the sums of
    #: :func:`~.kernels.train_sums.message_sums` over a prefix of one run and the bookings of :meth:`_book_departed`
    #: as Python floats, without the per-message arrays, the run bookkeeping and the search for arrivals.  The same
    #: floats as the general commit
    #: (``False``, the reference ``tests/validation/test_burst_fast_paths.py`` compares whole event logs against).
    one_message_forms = True
    #: Whether a plan counts the packets of each message that reach the destination
    #: (:func:`~.kernels.packet_train.arrival_counts`) and takes the arrival times only of the messages complete
    #: in it; ``False``: every message's arrival times (:func:`~.kernels.packet_train.arrivals_by_message`), the
    #: reference.  The same deliveries at the same times.
    counts_first = True
    #: Whether those arrival times are picked for the complete messages only
    #: (:func:`~.kernels.packet_train.arrivals_of`); ``False``: the whole train grouped by message
    #: (:func:`~.kernels.packet_train.arrivals_by_message`), the reference.  The same arrays.
    picked_arrivals = True
    #: Whether, under ``work_conserving``, a plan takes its horizon from the backlog changes and losses before its
    #: records, and sums each train's records and partial airtimes over the packets it sends by the horizon, not
    #: over the whole train: a record after the horizon is dropped, and a message delivered by the horizon has
    #: sent every packet of it by then, so its per-message sums are the same floats (each message's sum runs over
    #: its own packets in order).  ``False``: the records first, over whole trains, the reference.
    horizon_sums = True

    def __init__(self, mesh: EngineHost) -> None:
        cfg = mesh.config
        self._max_attempts = 1 + cfg.arq_max_retries
        self._packet_bits = float(cfg.packet_bits)
        #: the least lookahead, packets (:meth:`_lookahead`)
        self._least_lookahead = (MIN_LOOKAHEAD_PACKETS_WORK_CONSERVING
                                 if cfg.scheduler == "work_conserving" and cfg.channel == "ofdma"
                                 else MIN_LOOKAHEAD_PACKETS)
        self._last_seq_now: IntArray = np.empty(0, np.int64)
        #: the messages in flight that have passed each node, when the plan started
        self._passed_at: dict[Node, set[int]] = {}
        self._alive_ids: BoolArray = np.empty(0, bool)
        self._last_seq_version = (-1, -1)
        self._alive_of: IntArray | None = None
        self._last_seq_kept: IntArray = self._last_seq_now
        super().__init__(mesh, FIRST_WINDOW_S)

    def _new_queue(self) -> NodeQueue:
        """An empty queue for a node."""
        return NodeQueue()

    def _lookahead(self, rate_bps: float, bits: float) -> int:
        """Packets to plan at a node sending ``bits``-bit packets at ``rate_bps``."""
        want = self._window_s * rate_bps / max(bits, 1.0)
        return int(min(MAX_LOOKAHEAD_PACKETS, max(self._least_lookahead, math.ceil(want))))

    # -- planning ---------------------------------------------------------------------------------
    def _begin_plan(self) -> None:
        self._last_seq_now = self._last_seq()
        passed_at: dict[Node, set[int]] = {}
        if not self._horizon_by_backlog():   # only the changes of presence need them (:meth:`_returning`)
            for m, msg in self.mesh.in_flight.items():
                for node in msg.passed:
                    passed_at.setdefault(node, set()).add(m)
        self._passed_at = passed_at

    def _may_send(self) -> set[Node]:
        """The nodes with packets queued and every node downstream of them (on the mesh, not the sink).

        :meth:`_plan_node` does nothing for a node with an empty queue that receives nothing, and only the
        next hops of nodes with a train receive; leaving the others out before the sort keeps the order of
        the rest.
        """
        mesh = self.mesh
        positions, sink, next_hop, queues = mesh.positions, mesh.sink, mesh.next_hop, self.queues
        out: set[Node] = set()
        for node, queue in queues.items():
            if not queue:
                continue
            hop: Node | None = node
            while hop is not None and hop not in out and hop != sink and hop in positions and hop in queues:
                out.add(hop)
                hop = next_hop.get(hop)
        return out

    def _plan_node(self, node: Node, queue: NodeQueue, parts: list[Part], plan: Plan[Part]) -> None:
        """The train of ``node``: its queued packets, then those ``parts`` bring, up to the lookahead."""
        n_queued = len(queue)
        if n_queued == 0 and not parts:
            return
        mesh, t0 = self.mesh, self._t0
        arrive_s: dict[int, float] = {}
        for part in parts:
            for m, t_in in part.first_s.items():
                if t_in < arrive_s.get(m, math.inf):
                    arrive_s[m] = t_in
        link = mesh.link(node)   # :meth:`_link_rate`
        rate = plan.shares.get(node, 0.0) * float(link[1]["rate_bps"]) if link is not None else 0.0
        work_left = queue.work_left
        head_ip = work_left is not None and n_queued > 0
        work0 = float(work_left) if head_ip and work_left is not None else 0.0
        if link is None or rate <= 0.0:   # paused: nothing leaves; arrivals join the back of the queue
            came_tail = Tail([(p.msg, p.seq, p.bits, p.ready) for p in parts]) if parts else None
            empty_i, empty_f = np.empty(0, np.int64), np.empty(0, np.float64)
            self._flows.append(Train(node, None if link is None else link[0], 0.0, empty_i, empty_i,
                                      empty_f, empty_f, empty_f, empty_f, np.zeros(1), empty_i, empty_i,
                                      empty_i, empty_i, empty_i, empty_i, empty_i, 0,
                                      head_ip, work0, queue.attempts, came_tail, arrive_s))
            return
        limit = self._lookahead(rate, self._packet_bits)
        n_own = min(n_queued, limit)
        msg, seq, bits = queue.expand(n_own)
        ready = np.empty(n_own)
        ready.fill(t0)
        tail = None
        truncated = n_own < n_queued
        came = None
        if truncated:   # the queue reaches beyond the lookahead: arrivals wait behind it (merged when committed)
            tail = Tail([(p.msg, p.seq, p.bits, p.ready) for p in parts]) if parts else None
        else:
            came = merge_parts(parts)
        if came is not None:
            msg, seq = np.concatenate([msg, came[0]]), np.concatenate([seq, came[1]])
            bits, ready = np.concatenate([bits, came[2]]), np.concatenate([ready, came[3]])
            if msg.size > limit:
                truncated = True
                cut = limit
                tail = Tail([(msg[cut:], seq[cut:], bits[cut:], ready[cut:])])
                msg, seq, bits, ready = msg[:cut], seq[:cut], bits[:cut], ready[:cut]
        n = msg.size
        nxt, edge = link
        retry_index, draws = retried_packets(mesh.rng, float(edge["per"]), n)
        if retry_index.size:
            allowed = np.full(retry_index.size, self._max_attempts, dtype=np.int64)
            if head_ip and retry_index[0] == 0:
                allowed[0] = max(1, self._max_attempts - queue.attempts + 1)
            doom_index = retry_index[draws > allowed]
            retry_attempts = np.minimum(draws, allowed)
        else:   # no packet fails its first attempt
            doom_index = retry_attempts = retry_index
        if retry_index.size:
            work = bits.astype(np.float64, copy=True)
            work[retry_index] = retry_attempts * bits[retry_index]
            if head_ip:
                first = int(retry_attempts[0]) if retry_index[0] == 0 else 1
                work[0] = work0 + (first - 1) * bits[0]
            service = work / rate
        else:
            service = bits / rate
            if head_ip:   # only the head's work differs from its bits: ``work0 + 0 * bits[0]`` (a -0.0 left is +0.0)
                service[0] = (work0 + 0.0) / rate
        held = not parts and self.held_short_forms
        if not held:
            depart, cum = fifo_departures_and_work(ready, service, t0)
            run_start, run_end = message_runs(msg)
        else:   # only what the node holds, every packet ready at t0
            depart, cum = fifo_departures_held(service, t0)
            run_start, run_end = one_run(n) if len(queue.counts) == 1 else message_runs(msg)
        if run_start.size == 1:   # one message: its last packet's number is one scalar
            m0 = msg.item(0)
            run_msg = msg[:1]
            lasts = (seq == self._last_seq_now[m0]).nonzero()[0]
        else:
            run_msg = msg[run_start]
            lasts = (seq == self._last_seq_now[msg]).nonzero()[0]
        self._flows.append(Train(node, nxt, rate, msg, seq, bits, ready, service, depart, cum, retry_index,
                                  retry_attempts, doom_index, run_start, run_end, run_msg, lasts,
                                  n_own, head_ip, work0, queue.attempts, tail, arrive_s,
                                  m0 if held and run_start.size == 1 and self.one_message_forms else -1))
        if truncated:   # beyond the lookahead this node's future is not planned
            if not parts:
                self._behind.add(node)
            self._window_ends(depart.item(-1))
        if nxt != mesh.sink:
            k = int(doom_index[0]) if doom_index.size else n
            if run_start.size == 1:   # one message, its first packet first (none if the first is lost)
                first_s = {m0: depart.item(0)} if k > 0 else {}
            else:
                n_runs = int(run_start.searchsorted(k))
                first_s = {m: float(depart[run_start[i]]) for m, i in first_index_by_id(run_msg[:n_runs]).items()}
            if k == n:
                got = Part(msg, seq, bits, depart, first_s)
            else:
                got = Part(msg[:k], seq[:k], bits[:k], depart[:k], first_s)
            incoming = plan.incoming
            if nxt in incoming:
                incoming[nxt].append(got)
            else:
                incoming[nxt] = [got]

    def _plan_records(self, plan: Plan[Part]) -> None:
        """Per train: messages arriving, last packets leaving, losses; into the destination, messages complete.

        The changes of presence are listed only where the horizon comes from them (not with the
        work-conserving scheduler, whose horizon comes from the backlogs).  The airtime a train spends on a
        message whose last packet it does not send is needed only if the message is complete in the plan
        (its delivery record books it): those sums wait until the deliveries are known.
        """
        mesh = self.mesh
        sink = mesh.sink
        events, records = plan.events, plan.records
        arrivals: dict[int, list[tuple[FloatArray, tuple[float, int], Node]]] = {}
        into_sink: list[tuple[Train, tuple[float, int]]] = []   # with ``counts_first``: the trains into the sink
        partial: dict[int, dict[Node, tuple[float, int, Node]]] = {}
        by_backlog = self._horizon_by_backlog()
        no_last: list[Train] = []   # trains that send no message's last packet
        backlog = plan.backlog
        returning: dict[int, list[tuple[float, int]]] = {}   # (read only where presence decides the horizon)
        early = by_backlog and self.horizon_sums
        if early:   # the backlog changes and losses first: the horizon before the records (``horizon_sums``)
            for tr in self._flows:
                if tr.one_message >= 0:   # as below
                    backlog.append((float(tr.depart[-1]), -1, tr.node))
                elif tr.nxt is not None:
                    self._backlog_changes(tr, plan)
                if not (tr.paused or tr.nxt is None) and tr.doom_index.size:
                    k = int(tr.doom_index[0])
                    self._doom(float(tr.depart[k]), int(tr.msg[k]), tr.node, int(tr.seq[k]))
            self._cut_at_backlog(backlog, [], plan.shares)
        for tr in self._flows:
            if early:
                if tr.one_message >= 0 and not (tr.lasts.size or tr.doom_index.size) and tr.nxt != sink:
                    no_last.append(tr)
                    continue
            elif not by_backlog:
                returning = self._returning(tr)
                for m in sorted(tr.arrive_s):
                    if m not in returning:
                        self._arrival(events, tr.arrive_s[m], m, tr.node)
                for m in sorted(returning):
                    events.extend((t_s, kind, m, tr.node) for t_s, kind in returning[m])
            elif tr.one_message >= 0:   # :meth:`_backlog_changes` of a held train: busy, no gaps, empty at its end
                backlog.append((float(tr.depart[-1]), -1, tr.node))
                if not (tr.lasts.size or tr.doom_index.size) and tr.nxt != sink:   # no record, nothing lost: below
                    no_last.append(tr)
                    continue
            elif tr.nxt is not None:
                self._backlog_changes(tr, plan)
            if tr.paused or tr.nxt is None:
                continue
            n_tr = tr.msg.size
            if tr.doom_index.size:
                if not early:
                    k = int(tr.doom_index[0])
                    self._doom(float(tr.depart[k]), int(tr.msg[k]), tr.node, int(tr.seq[k]))
                lasts = tr.lasts[~np.isin(tr.lasts, tr.doom_index)]   # a lost packet is nobody's last
            else:
                lasts = tr.lasts
            if tr.nxt == sink and tr.doom_index.size < n_tr:
                key = mesh.order_key(tr.node)
                if self.counts_first:
                    into_sink.append((tr, key))
                else:
                    for m, times in arrivals_by_message(tr).items():
                        arrivals.setdefault(m, []).append((times, key, tr.node))
            if not lasts.size:
                no_last.append(tr)
                continue
            key = mesh.order_key(tr.node)
            n_sum = n_tr   # the packets that leave by the plan's horizon (``horizon_sums``)
            if early and self._horizon < math.inf:
                n_sum = int(tr.depart.searchsorted(self._horizon, side="right"))
            sums = tr.sums(n_sum, lasts, _NONE)
            for j, m in enumerate(sums.ids):
                if m not in mesh.in_flight:
                    continue
                i = sums.last[j]
                if i < 0:
                    partial.setdefault(m, {})[tr.node] = (sums.airtime_s[j], int(round(sums.retx[j])), tr.nxt)
                    continue
                air_rec = sums.airtime_upto_s[j]
                retx_rec = int(round(sums.retx_upto[j]))
                t_s = float(tr.depart[i])
                if not by_backlog and m not in returning:
                    events.append((t_s, -1, m, tr.node))
                records.append(Record(t_s, key, 0, m, tr.node, tr.nxt, air_rec, retx_rec))
                if sums.n_after[j] > 0:   # overtaken packets of the message leave after its last one
                    partial.setdefault(m, {})[tr.node] = (sums.airtime_after_s[j],
                                                          int(round(sums.retx_after[j])), tr.nxt)
        if into_sink:
            arrivals = self._complete_arrivals(into_sink)
        complete: list[tuple[int, float, tuple[float, int], Node]] = []
        for m, parts in arrivals.items():
            msg = mesh.in_flight.get(m)
            if msg is None:
                continue
            needed = msg.packets - msg.delivered_packets
            if needed <= 0 or sum(p[0].size for p in parts) < needed:   # not complete in this plan
                continue
            times = np.concatenate([p[0] for p in parts])
            owner = np.concatenate([np.full(p[0].size, i) for i, p in enumerate(parts)])
            order = np.argsort(times, kind="stable")
            at = int(order[needed - 1])
            part = parts[int(owner[at])]
            complete.append((m, float(times[at]), part[1], part[2]))
        if complete and no_last:
            done = {m for m, _, _, _ in complete}
            for tr in no_last:
                if done.isdisjoint(tr.run_msg.tolist()):
                    continue
                sums = tr.sums(tr.msg.size, _NONE, _NONE)
                for j, m in enumerate(sums.ids):
                    if m in done:
                        partial.setdefault(m, {})[tr.node] = (sums.airtime_s[j], int(round(sums.retx[j])), tr.nxt)
        for m, t_s, key, node in complete:
            records.append(Record(t_s, key, 1, m, node, mesh.sink, 0.0, 0, partial.get(m)))
            events.append((t_s, 0, m, node))   # delivered: present nowhere any more

    def _complete_arrivals(self, into_sink: list[tuple[Train, tuple[float, int]]]
                           ) -> dict[int, list[tuple[FloatArray, tuple[float, int], Node]]]:
        """The arrival times (:func:`~.kernels.packet_train.arrivals_by_message`) of the messages complete in the plan.

        ``into_sink`` are the trains into the destination, each with its node's order key.  A message is
        complete when the packets the trains bring of it (:func:`~.kernels.packet_train.arrival_counts`) are as
        many as it still needs; the others are left out (:meth:`_plan_records` would skip them), and the times of
        each train are taken only if it brings a complete message.  The messages are in the order the reference
        lists them: by train, then by id.
        """
        in_flight = self.mesh.in_flight
        out: dict[int, list[tuple[FloatArray, tuple[float, int], Node]]] = {}
        picked = self.picked_arrivals
        if len(into_sink) == 1:   # the usual case: one relay next to the destination (no container per message)
            tr, key = into_sink[0]
            done: list[int] = []
            for m, c in arrival_counts(tr).items():
                msg = in_flight.get(m)
                if msg is None:
                    continue
                needed = msg.packets - msg.delivered_packets
                if needed <= 0 or c < needed:
                    continue
                done.append(m)
            if done:
                times_of = arrivals_of(tr, done) if picked else arrivals_by_message(tr)
                for m in done:
                    out[m] = [(times_of[m], key, tr.node)]
            return out
        counted: dict[int, list[tuple[int, Train, tuple[float, int]]]] = {}
        for tr, key in into_sink:
            for m, c in arrival_counts(tr).items():
                got = counted.get(m)
                if got is None:
                    counted[m] = [(c, tr, key)]
                else:
                    got.append((c, tr, key))
        complete: list[tuple[int, list[tuple[int, Train, tuple[float, int]]]]] = []
        wanted: dict[int, tuple[Train, list[int]]] = {}   # per train (by id): the complete messages it brings
        for m, got in counted.items():
            msg = in_flight.get(m)
            if msg is None:
                continue
            needed = msg.packets - msg.delivered_packets
            if needed <= 0 or (got[0][0] if len(got) == 1 else sum(g[0] for g in got)) < needed:
                continue
            complete.append((m, got))
            for _, tr, _ in got:
                wanted.setdefault(id(tr), (tr, []))[1].append(m)
        by_train = {i: arrivals_of(tr, ms) if picked else arrivals_by_message(tr) for i, (tr, ms) in wanted.items()}
        for m, got in complete:
            out[m] = [(by_train[id(tr)][m], key, tr.node) for _, tr, key in got]
        return out

    def _returning(self, tr: Train) -> dict[int, list[tuple[float, int]]]:
        """The changes of presence at ``tr``'s node of the messages that pass it more than once.

        A message has passed the node when the plan starts, or its last packet leaves in the train ahead of
        others of it (overtaken on another route or sent back by a reroute): then its presence follows the
        packets the node holds of it (:func:`~spherex_des.comms.transport.presence.presence_changes`).  Every
        other message is present from its first arrival until its last packet leaves.
        """
        node = tr.node
        in_flight = self.mesh.in_flight
        queue = self.queues[node]
        tail = tr.tail.arrays() if tr.tail is not None else None
        tail_msg = tail[0] if tail is not None else _NONE
        passed = self._passed_at.get(node)   # the messages of the train, queued here or arriving, that passed it
        odd = {m for m in passed if m in queue.counts or m in tr.arrive_s} if passed else set()
        if tr.lasts.size:
            run_of_last = np.searchsorted(tr.run_start, tr.lasts, side="right") - 1
            for i, r in zip(tr.lasts.tolist(), run_of_last.tolist(), strict=True):
                m = int(tr.run_msg[r])
                if m in odd or m not in in_flight:
                    continue
                if (i + 1 < int(tr.run_end[r]) or bool(np.any(tr.run_msg[r + 1:] == m))
                        or bool(np.any(tail_msg == m))):   # packets of it behind its last one
                    odd.add(m)
        if not odd:
            return {}
        out: dict[int, list[tuple[float, int]]] = {}
        for m in sorted(odd):
            msg = in_flight[m]
            own = tr.msg[:tr.n_own] == m
            idx = np.flatnonzero(tr.msg == m)
            ready, depart = tr.ready[idx], tr.depart[idx]
            parts_r, parts_d = [ready], [depart]
            if queue.counts.get(m, 0) > int(np.count_nonzero(own)):   # queued beyond the planned train
                parts_r.append(np.array([self._t0]))
                parts_d.append(np.array([math.inf]))
            if tail_msg.size and tail is not None:
                t_ready = tail[3][tail_msg == m]
                parts_r.append(t_ready)
                parts_d.append(np.full(t_ready.size, math.inf))
            seq = tr.seq[idx]
            hit = np.flatnonzero(seq == msg.packets - 1)
            last_k = int(hit[0]) if hit.size else -1
            out[m] = presence_changes(np.concatenate(parts_r), np.concatenate(parts_d), last_k,
                                      node in msg.present, node in msg.passed)
        return out

    def _backlog_changes(self, tr: Train, plan: Plan[Part]) -> None:
        """When ``tr``'s node runs out of packets and when, idle, it receives one (into ``plan.backlog``).

        A node's queue empties when a packet leaves before the next has arrived (a packet that arrives
        as the last one leaves keeps it busy).  Every change is listed: a change that leaves every share
        as it was (an optical sender alone on the trail, whose radio units are none) does not end the plan
        (:meth:`~spherex_des.comms.transport.engines.planned.PlannedEngine._cut_at_backlog`), so the node's
        later changes count.
        """
        busy = bool(self.queues[tr.node])
        node, out = tr.node, plan.backlog
        if tr.paused:
            if not busy and tr.tail is not None and tr.tail.parts:
                out.append((tr.tail.first_s(), 1, node))
            return
        ready, depart = tr.ready, tr.depart
        if ready.size == 0:
            return
        if not busy:
            out.append((float(ready[0]), 1, node))
        # a train of what the node held (all ready at the plan's start) has no gaps
        held = tr.n_own == ready.size and self.held_short_forms
        gaps = _NONE if held else np.flatnonzero(ready[1:] > depart[:-1])
        if gaps.size:
            for t_empty, t_fill in zip(depart[gaps].tolist(), ready[gaps + 1].tolist(), strict=True):
                out.append((t_empty, -1, node))
                out.append((t_fill, 1, node))
        out.append((float(depart[-1]), -1, node))

    def _last_seq(self) -> IntArray:
        """``out[m]``: sequence number of message ``m``'s last packet (-1 for messages not in flight); read only.

        Kept while no message was created (the last id is the same) and none ended (as many in flight): then
        the messages in flight are the same ones, and a message's packets never change.
        """
        in_flight = self.mesh.in_flight
        version = (self.mesh.last_id, len(in_flight))
        if version == self._last_seq_version:
            return self._last_seq_kept
        out = np.full(self.mesh.last_id + 1, -1, dtype=np.int64)
        n = len(in_flight)
        if n:   # one assignment, not one numpy item write per message
            ids = np.fromiter(in_flight, dtype=np.int64, count=n)
            out[ids] = np.fromiter((msg.packets for msg in in_flight.values()), dtype=np.int64, count=n) - 1
        out.flags.writeable = False
        self._last_seq_version, self._last_seq_kept = version, out
        return out

    # -- committing -------------------------------------------------------------------------------
    def _begin_commit(self, t_s: float) -> None:
        last = self._last_seq()
        if last is not self._alive_of:   # the same messages in flight as at the last commit: the same mask
            self._alive_ids, self._alive_of = last >= 0, last

    def _commit_flow(self, tr: Train, queue: NodeQueue | None, t_s: float) -> None:
        """Write ``tr``'s state at ``t_s`` into its node's queue and the messages."""
        if queue is None:
            return
        alive_ids = self._alive_ids
        if tr.one_message >= 0 and alive_ids[tr.one_message]:
            self._commit_one_message(tr, queue, t_s)
            return
        mesh = self.mesh
        n_gone = int(np.searchsorted(tr.depart, t_s, side="right"))   # FIFO: departures never decrease
        left = self._book_departed(tr, n_gone) if n_gone else []
        arrived = [m for m, t_in in tr.arrive_s.items() if t_in <= t_s]
        # the queue: what was queued minus what left, then what came in the train, then from the tail;
        # messages that ended since the plan (delivered, dropped) are already gone from the queue
        all_alive = bool(alive_ids[tr.run_msg].all())
        alive = _ALL if all_alive else alive_mask(tr.msg, alive_ids)
        n_drop = min(n_gone, tr.n_own)
        if all_alive:
            queue.drop_front(n_drop, tr.counts(0, n_drop))
        else:
            queue.drop_front(int(np.count_nonzero(alive[:n_drop])))
        # arrived (own entries are ready at t0 <= t_s)
        held = tr.n_own == tr.ready.size and self.held_short_forms
        hi = tr.n_own if held else int(np.searchsorted(tr.ready, t_s, side="right"))
        lo = max(n_gone, tr.n_own)
        if hi > lo:
            if all_alive:
                # copies: a queue chunk must not keep the whole train's arrays alive
                queue.append_arrays(tr.msg[lo:hi].copy(), tr.seq[lo:hi].copy(), tr.bits[lo:hi].copy(),
                                    tr.counts(lo, hi))
            else:
                ok = alive[lo:hi]
                queue.append_arrays(tr.msg[lo:hi][ok], tr.seq[lo:hi][ok], tr.bits[lo:hi][ok])
        if tr.tail is not None:
            t_msg, t_seq, t_bits, _ = tr.tail.upto(t_s)
            ok = alive_mask(t_msg, alive_ids)
            if bool(ok.all()):
                queue.append_arrays(t_msg.copy(), t_seq.copy(), t_bits.copy())
            else:
                queue.append_arrays(t_msg[ok], t_seq[ok], t_bits[ok])
        self._settle_presence(tr.node, queue, arrived, left)
        if tr.paused:
            if not (tr.head_in_progress and len(queue)):
                queue.reset_head()
            return
        k = n_gone
        start_k = tr.start_s(k, self._t0) if k < hi else math.inf
        if k < hi and start_k < t_s and (all_alive or bool(alive[k])):
            first = k == 0 and tr.head_in_progress
            bits = float(tr.bits[k])
            w0 = tr.head_work0 if first else bits
            a0 = tr.head_attempts0 if first else 1
            attempts, work_left = head_progress((t_s - start_k) * tr.rate_bps, w0, a0, bits, self._max_attempts)
            msg = mesh.in_flight.get(int(tr.msg[k]))
            if msg is not None:
                msg.airtime_s[tr.node] = msg.airtime_s.get(tr.node, 0.0) + (t_s - start_k)
                mesh.book_on_air(msg, tr.node, t_s - start_k, self._shares.get(tr.node, 0.0))
                msg.retransmissions[tr.node] = msg.retransmissions.get(tr.node, 0) + (attempts - a0)
            queue.work_left = work_left
            queue.attempts = attempts
            queue.mark_s = t_s
            queue.rate_bps = tr.rate_bps
            queue.token += 1
        elif k == 0 and tr.head_in_progress and t_s <= self._t0 and (all_alive or bool(alive[0])):
            pass   # the plan ends where it began: the head keeps the bits it has left
        else:
            queue.reset_head()

    def _commit_one_message(self, tr: Train, queue: NodeQueue, t_s: float) -> None:
        """:meth:`_commit_flow` for a held train of one message (one run), the message still in flight.

        The same steps and floats as the general commit with one run, no parts and every packet ready at the
        plan's start: the airtime of the packets gone is ``cum[n_gone] - cum[0]`` split at the message's last
        packet (:func:`~.kernels.train_sums.message_sums`), booked as :meth:`_book_departed` books it; the
        queue drops what left; the message stays present while the node holds packets of it; the head in
        progress keeps its bits left.
        """
        mesh, node, m, t0 = self.mesh, tr.node, tr.one_message, self._t0
        depart, n = tr.depart, tr.depart.size
        n_gone = int(depart.searchsorted(t_s, side="right"))   # FIFO: departures never decrease
        msg = mesh.in_flight.get(m)
        share = self._shares.get(node, 0.0)
        booked: list[tuple[Message, float]] = []
        if n_gone:
            lasts = tr.lasts
            cut = int(lasts[0]) if lasts.size and lasts[0] < n_gone else -1   # its last packet, if it left
            split = cut + 1 if cut >= 0 else n_gone
            cum = tr.cum
            c0, c1, cs = float(cum[0]), float(cum[n_gone]), float(cum[split])
            retx = retx_after = 0.0
            retry_index = tr.retry_index
            sel = int(retry_index.searchsorted(n_gone)) if retry_index.size else 0
            if sel:
                extra = tr.retry_attempts[:sel] - 1
                retx = float(extra.sum())
                if cut >= 0:
                    retx_after = float(extra[retry_index[:sel] > cut].sum())
            if msg is not None:
                nxt = tr.nxt
                if nxt is not None:
                    msg.next_of[node] = nxt
                if nxt == mesh.sink:
                    doom = tr.doom_index
                    msg.delivered_packets += n_gone - (int(doom.searchsorted(n_gone)) if doom.size else 0)
                if cut >= 0:   # its record carried the airtime up to the last packet
                    msg.passed.add(node)
                    add_air, add_retx = c1 - cs, retx_after
                else:
                    add_air, add_retx = (cs - c0) + (c1 - cs), retx
                if add_air > 0.0 or add_retx > 0.0:
                    msg.airtime_s[node] = msg.airtime_s.get(node, 0.0) + add_air
                    booked.append((msg, add_air))
                    retx_of = msg.retransmissions
                    if add_retx:
                        retx_of[node] = retx_of.get(node, 0) + int(round(add_retx))
                    elif node not in retx_of:   # adding none leaves a count as it is, and starts one at 0
                        retx_of[node] = 0
            queue.drop_front(n_gone, {m: n_gone})
            if msg is not None:   # presence (:meth:`_settle_presence`: nothing arrived)
                if m in queue.counts:
                    packet_arrives(msg, node)
                elif node in msg.passed:
                    msg.present.discard(node)
        else:
            queue.drop_front(0, {})
        k = n_gone
        head_ip = tr.head_in_progress
        start_k = (t0 if k == 0 and head_ip else float(depart[k] - tr.service[k])) if k < n else math.inf
        if k < n and start_k < t_s:
            first = k == 0 and head_ip
            bits = float(tr.bits[k])
            w0 = tr.head_work0 if first else bits
            a0 = tr.head_attempts0 if first else 1
            attempts, work_left = head_progress((t_s - start_k) * tr.rate_bps, w0, a0, bits, self._max_attempts)
            if msg is not None:
                msg.airtime_s[node] = msg.airtime_s.get(node, 0.0) + (t_s - start_k)
                booked.append((msg, t_s - start_k))
                retx_of = msg.retransmissions
                if attempts != a0:
                    retx_of[node] = retx_of.get(node, 0) + (attempts - a0)
                elif node not in retx_of:
                    retx_of[node] = 0
            queue.work_left = work_left
            queue.attempts = attempts
            queue.mark_s = t_s
            queue.rate_bps = tr.rate_bps
            queue.token += 1
        elif not (k == 0 and head_ip and t_s <= t0):   # else the plan ends where it began: the head keeps its bits
            queue.reset_head()
        if booked:   # what left, then the head's piece: the sums of two calls of ``book_on_air``, in that order
            mesh.book_on_air_each(node, booked, share)

    def _settle_presence(self, node: Node, queue: NodeQueue, arrived: list[int], left: list[int]) -> None:
        """Presence at ``node`` after a commit: where packets of a message ``arrived`` or ``left`` in the plan.

        A message whose packets reached the node is present there; one that has passed the node stays
        present only while the node holds packets of it (:mod:`~spherex_des.comms.transport.presence`).
        """
        in_flight, counts = self.mesh.in_flight, queue.counts
        came = set(arrived)
        # ``left`` (what :meth:`_book_departed` returns) is in increasing order, without repeats
        for m in sorted(came.union(left)) if came else left:
            msg = in_flight.get(m)
            if msg is None:
                continue
            if m in counts or (m in came and node not in msg.passed):
                packet_arrives(msg, node)
            elif node in msg.passed:
                msg.present.discard(node)

    def _book_departed(self, tr: Train, n_gone: int) -> list[int]:
        """Charge the airtime of the first ``n_gone`` packets of a train and move their messages on.

        Returns the messages of the packets that left (their presence is settled once the queue is).
        """
        mesh = self.mesh
        lasts = tr.lasts[:int(tr.lasts.searchsorted(n_gone))]
        lost = tr.doom_index[:int(tr.doom_index.searchsorted(n_gone))] if tr.doom_index.size else _NONE
        sums = tr.sums(n_gone, lasts, lost)
        in_flight, node, nxt = mesh.in_flight, tr.node, tr.nxt
        to_sink = nxt == mesh.sink
        booked: list[tuple[Message, float]] = []   # booked at once: the same sums, message by message
        for m, last, counted, air_all, retx_all, air_after, retx_after in zip(
                sums.ids, sums.last, sums.counted, sums.airtime_s, sums.retx, sums.airtime_after_s, sums.retx_after,
                strict=True):
            msg = in_flight.get(m)
            if msg is None:
                continue
            if nxt is not None:
                msg.next_of[node] = nxt
            if to_sink:
                msg.delivered_packets += counted
            if last >= 0:   # its record carried the airtime up to the last packet
                msg.passed.add(node)
                add_air, add_retx = air_after, retx_after
            else:
                add_air, add_retx = air_all, retx_all
            if add_air > 0.0 or add_retx > 0.0:
                airtime = msg.airtime_s
                airtime[node] = airtime.get(node, 0.0) + add_air
                booked.append((msg, add_air))
                retx_of = msg.retransmissions
                if add_retx:
                    retx_of[node] = retx_of.get(node, 0) + int(round(add_retx))
                elif node not in retx_of:   # adding none leaves a count as it is, and starts one at 0
                    retx_of[node] = 0
        mesh.book_on_air_each(node, booked, self._shares.get(node, 0.0))
        return sums.ids
