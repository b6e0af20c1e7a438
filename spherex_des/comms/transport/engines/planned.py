"""What the planning transports share: plan ahead, sleep to the next record, commit, re-plan (SimPy).

Over 400 lines: the one skeleton of three engines (process, records, shares, horizon), kept in one place.

While the channel allocation does not change, every node is a constant-rate FIFO server, so the
future of the queues follows in closed form.  A planning engine computes that future for all nodes
at once (:meth:`PlannedEngine._plan`), finds the *horizon* -- the first moment the allocation of a
transmitting node would change (a message appears at or leaves a node and the scheduler's shares
change), or a packet exhausts its retries -- and its process sleeps until the next message-level
record (a message has crossed a link) or the horizon.  At the horizon, or when the topology changes
or a message is created, the state is *committed* at the current time (:meth:`PlannedEngine._commit`)
and re-planned.  Three engines plan this way: per packet
(:class:`~spherex_des.comms.transport.engines.burst.BurstEngine`), per whole message
(:class:`~spherex_des.comms.transport.engines.message.MessageEngine`) and as a fluid
(:class:`~spherex_des.comms.experimental.fluid_engine.FluidEngine`).

The skeleton is here: :meth:`PlannedEngine._plan` takes the nodes farthest from the destination
first and hands each to the engine's :meth:`~PlannedEngine._plan_node` (what it holds, what reaches
it from upstream in this plan), then asks for the plan's records (:meth:`~PlannedEngine._plan_records`)
and cuts the plan at its horizon; :meth:`PlannedEngine._commit` hands each node's part of the plan to
:meth:`~PlannedEngine._commit_flow` and starts the next plan at the commit time.
"""

from __future__ import annotations

import math
from collections.abc import Hashable, Iterable
from dataclasses import dataclass, field
from typing import Any, Generic, Protocol, TypeVar

from spherex_des.comms.radio.scheduler import allocate_shares
from spherex_des.comms.transport.api import EngineHost
from spherex_des.comms.transport.engines.head_of_line import HeadQueue, abandon_head

Node = Hashable



class Flow(Protocol):
    """A node's part of a plan (each engine has its own kind)."""

    @property
    def node(self) -> Node: ...


#: the kind of queue a planning engine keeps at each node
Q = TypeVar("Q", bound=HeadQueue)
#: the kind of a node's part of a plan
F = TypeVar("F", bound=Flow)
#: what a node receives from upstream during a plan
A = TypeVar("A")

#: Planned time span of the first plan, s (then adapted to the time plans actually last).
FIRST_WINDOW_S = 600.0


@dataclass(frozen=True)
class Record:
    """A message whose last packet crosses a link (``kind`` 0) or that is complete (``kind`` 1) at ``t_s``."""

    t_s: float
    key: tuple[float, int]
    kind: int
    msg_id: int
    node: Node
    nxt: Node
    airtime_s: float
    retx: int
    extra: dict[Node, tuple[float, int, Node]] | None = None
    #: the part of ``airtime_s`` spent in the plan that made the record, at its share (``None``: all of it), s
    plan_airtime_s: float | None = None


#: A change of presence in a plan: ``(t_s, +1 arrives / -1 leaves / 0 delivered, msg, node)``.
PresenceEvent = tuple[float, int, int, Node]
#: A change of a node's backlog in a plan: ``(t_s, +1 its queue fills / -1 it empties, node)``.
BacklogEvent = tuple[float, int, Node]


@dataclass
class Plan(Generic[A]):
    """What a plan builds while it goes through the nodes."""

    #: the channel shares it plans with
    shares: dict[Node, float]
    #: what each node not planned yet receives from upstream, in processing order of the senders
    incoming: dict[Node, list[A]] = field(default_factory=dict)
    #: changes of presence and message-level records
    events: list[PresenceEvent] = field(default_factory=list)
    records: list[Record] = field(default_factory=list)
    #: changes of the nodes' backlogs (the engines that are not ``backlog_is_presence`` add them)
    backlog: list[BacklogEvent] = field(default_factory=list)


class PlannedEngine(Generic[Q, F, A]):
    """The process, the records and the horizon of a planning engine (see the module docstring).

    Subclasses implement :meth:`_new_queue`, :meth:`_plan_node` and :meth:`_commit_flow`, and where they
    need them the other hooks (:meth:`_begin_plan`, :meth:`_plan_records`, :meth:`_end_plan`,
    :meth:`_begin_commit`, :meth:`_end_commit`).

    Parameters
    ----------
    mesh : EngineHost
        The state it advances.
    first_window_s : float
        How far ahead the first plan looks, s; then twice as far after a plan that ran to its end,
        and twice as far as the last plan lasted after one that was cut short.
    """

    #: Whether a message is present exactly where it is queued (then a topology change has no presence to
    #: prune, :func:`~spherex_des.comms.transport.presence.prune_presence`).
    presence_is_holder = False
    #: Whether a node where a message is present always has data to send; when not, the engine adds the
    #: plan's changes of backlog (:attr:`Plan.backlog`) and the work-conserving scheduler's horizon comes
    #: from them.
    backlog_is_presence = False

    def __init__(self, mesh: EngineHost, first_window_s: float = FIRST_WINDOW_S) -> None:
        self.mesh = mesh
        self.env = mesh.env
        #: every node's queue (this engine's own)
        self.queues: dict[Node, Q] = {}
        #: every planned node's part of the current plan, in processing order
        self._flows: list[F] = []
        self.plans = 0
        self._t0 = 0.0
        self._records: list[Record] = []
        self._next_record = 0
        self._dooms: list[tuple[float, int, Node, str]] = []
        self._horizon = math.inf
        self._lookahead_end = math.inf
        self._window_s = first_window_s
        self._dirty = True
        self._force = True
        self._plan_links: list[tuple[Node, Node]] | None = None
        self._wake = self.env.event()
        #: nodes a message may be queued at without a re-plan (:meth:`absorbs`), set by each plan
        self._behind: set[Node] = set()
        self._equal_memo: dict[tuple[int, tuple[tuple[Node, Node], ...]], dict[Node, float]] = {}
        #: the shares the current plan was made with (its records' and commit's airtime is sent at them)
        self._shares: dict[Node, float] = {}
        self.proc = self.env.process(self.transmit())

    # -- the process ------------------------------------------------------------------------------
    def transmit(self) -> Any:
        """Sleep until the next record or the horizon, then let the mesh catch up (the engine's process)."""
        while True:
            wake = self._wake
            t_next = self._horizon
            if self._next_record < len(self._records):
                t_next = min(t_next, self._records[self._next_record].t_s)
            if math.isinf(t_next):
                yield wake
            else:
                yield self.env.timeout(max(0.0, t_next - self.env.now)) | wake
            self.mesh.run_guarded(lambda: None, full_sync=False)

    # -- engine interface -------------------------------------------------------------------------
    def sync(self, full: bool = True) -> None:
        """Emit the records due by now; commit the state at now if asked or at the horizon."""
        self._force = self._force or full
        if self._dirty:
            return
        now = self.env.now
        self._emit_due(now)
        if now >= self._horizon or (full and now > self._t0):
            self._before_commit(now)
            self._commit(now)
            for t_s, msg_id, node, reason in self._dooms:
                msg = self.mesh.in_flight.get(msg_id)
                if t_s <= now and msg is not None:
                    self.mesh.drop_message(msg, node, reason)
            self._dirty = True
        elif full:
            self._dirty = True

    def absorbs(self, node: Node) -> bool:
        """Whether a message queued now at the back of ``node`` leaves the current plan valid.

        True when a plan is live, before its horizon, and the plan put ``node`` in ``_behind``: it
        receives nothing in the plan (nothing queues ahead of the new message) and is still sending what
        it holds when the plan ends, so the new message is past the plan and the node holds a share
        already.  Each engine says which of its nodes are behind when it plans.
        """
        return not self._dirty and self.env.now < self._horizon and node in self._behind

    def changed(self) -> None:
        """Re-plan if the state was committed (or changed) since the last plan."""
        if not self._dirty:
            return
        self._plan()
        self._dirty = False
        wake, self._wake = self._wake, self.env.event()
        if not wake.triggered:
            wake.succeed()

    def open_queue(self, node: Node) -> None:
        """Give ``node`` an empty queue if it has none."""
        self.queues.setdefault(node, self._new_queue())

    def abandon_head(self, node: Node) -> None:
        """The route of ``node`` changed: book the attempt in progress and reset the head.

        Its time on the air before the plan was booked when the last plan was committed.
        """
        queue = self.queues[node]
        abandon_head(self.mesh, node, queue, self._shares.get(node, 0.0), max(queue.mark_s, self._t0))

    # -- the skeleton -----------------------------------------------------------------------------
    def _plan(self) -> None:
        """Plan every node, farthest from the destination first, then cut the plan at its horizon."""
        self._flows = []
        self._behind = set()
        planned = self._plan_shares()
        if planned is None:
            return
        shares, present = planned
        self._shares = shares
        mesh = self.mesh
        self._begin_plan()
        plan: Plan[A] = Plan(shares)
        for node in sorted(self._may_send(), key=mesh.order_key):
            self._plan_node(node, self.queues[node], plan.incoming.pop(node, []), plan)
        self._plan_records(plan)
        if self._horizon_by_backlog():
            self._cut_at_backlog(plan.backlog, plan.records, shares)
        else:
            self._cut_at_horizon(plan.events, plan.records, shares, present)
        self._end_plan()

    def _may_send(self) -> Iterable[Node]:
        """The nodes a plan goes through (in any order: :meth:`_plan` sorts them): every node on the mesh but the sink.

        An engine whose :meth:`_plan_node` does nothing for a node with nothing queued that receives nothing
        may leave such nodes out (:meth:`~spherex_des.comms.transport.engines.burst.BurstEngine._may_send`).
        """
        mesh = self.mesh
        return [n for n in self.queues if n in mesh.positions and n != mesh.sink]

    def _commit(self, t_s: float) -> None:
        """Write the planned state at ``t_s`` back into the queues and the messages; the next plan starts at ``t_s``."""
        self._begin_commit(t_s)
        for flow in self._flows:
            self._commit_flow(flow, self.queues.get(flow.node), t_s)
        self._flows, self._records, self._next_record = [], [], 0
        self._behind = set()
        self._horizon = math.inf
        self._t0 = t_s
        self._end_commit()

    # -- what subclasses provide ------------------------------------------------------------------
    def _new_queue(self) -> Q:
        """An empty queue for a node."""
        raise NotImplementedError

    def _plan_node(self, node: Node, queue: Q, arrivals: list[A], plan: Plan[A]) -> None:
        """Plan ``node``: what it holds and what ``arrivals`` bring (append its flow; pass on to the next hop)."""
        raise NotImplementedError

    def _commit_flow(self, flow: F, queue: Q | None, t_s: float) -> None:
        """Write ``flow``'s state at ``t_s`` into its node's ``queue`` and the messages."""
        raise NotImplementedError

    def _begin_plan(self) -> None:
        """Before the first node of a plan."""

    def _plan_records(self, plan: Plan[A]) -> None:
        """After the last node: the plan's records and presence changes, where the nodes did not add them."""

    def _end_plan(self) -> None:
        """After the plan was cut at its horizon."""

    def _begin_commit(self, t_s: float) -> None:
        """Before the first flow of a commit at ``t_s``."""

    def _end_commit(self) -> None:
        """After a commit (forget what belongs to messages no longer in flight)."""

    # -- helpers for the hooks --------------------------------------------------------------------
    def _link_rate(self, node: Node, shares: dict[Node, float]) -> tuple[tuple[Node, dict[str, Any]] | None, float]:
        """``node``'s link (``None``: no route) and the rate its share gives it on that link, bit/s."""
        link = self.mesh.link(node)
        rate = shares.get(node, 0.0) * float(link[1]["rate_bps"]) if link is not None else 0.0
        return link, rate

    def _window_ends(self, t_s: float) -> None:
        """A node's future is planned only up to ``t_s``: the plan ends there at the latest."""
        self._lookahead_end = min(self._lookahead_end, t_s)
        self._horizon = min(self._horizon, self._lookahead_end)

    def _doom(self, t_s: float, msg_id: int, node: Node, packet: int) -> None:
        """Packet ``packet`` of ``msg_id`` exhausts its retries at ``node`` at ``t_s`` (s): the message is lost then."""
        self._dooms.append((t_s, msg_id, node,
                            f"packet {packet} lost after {1 + self.mesh.config.arq_max_retries} attempts (ARQ)"))
        self._horizon = min(self._horizon, t_s)

    def _arrival(self, events: list[PresenceEvent], t_s: float, msg_id: int, node: Node) -> None:
        """``msg_id`` starts arriving at ``node`` at ``t_s`` (s): present there, unless it is already.

        The fluid engine also leaves out a node the message has passed (its final bits have left it); the
        burst engine plans such nodes on their packets instead
        (:func:`~spherex_des.comms.transport.presence.presence_changes`) and never calls this for them.
        """
        msg = self.mesh.in_flight.get(msg_id)
        if msg is not None and node not in msg.present and node not in msg.passed:
            events.append((t_s, 1, msg_id, node))

    def _before_commit(self, now: float) -> None:
        """A plan ends at ``now``: plan further ahead when plans ran out, less far when changes cut them short."""
        if now >= self._lookahead_end:
            self._window_s = min(self._window_s * 2.0, 1e9)
        else:
            self._window_s = max(2.0 * (now - self._t0), 0.5 * self._window_s, 1e-6)

    # -- records ----------------------------------------------------------------------------------
    def _emit_due(self, now: float) -> None:
        while self._next_record < len(self._records) and self._records[self._next_record].t_s <= now:
            rec = self._records[self._next_record]
            self._next_record += 1
            msg = self.mesh.in_flight.get(rec.msg_id)
            if msg is None:
                continue
            shares = self._shares
            if rec.kind == 0:
                in_plan_s = rec.airtime_s if rec.plan_airtime_s is None else rec.plan_airtime_s
                self.mesh.book_on_air(msg, rec.node, in_plan_s, shares.get(rec.node, 0.0))
                self.mesh.forwarded(msg, rec.node, rec.nxt, rec.airtime_s, rec.retx)
            else:
                for node, (air_s, _, _) in (rec.extra or {}).items():
                    self.mesh.book_on_air(msg, node, air_s, shares.get(node, 0.0))
                self.mesh.delivered(msg, rec.extra)

    # -- shares -----------------------------------------------------------------------------------
    def _plan_shares(self) -> tuple[dict[Node, float], dict[Node, set[int]]] | None:
        """Start a plan at now: the shares to plan with and the messages present per node.

        The channel is reallocated (as the packet engine does) only when the set of active links
        changed or after an outside change.  ``None`` when no message is in flight.
        """
        mesh = self.mesh
        self.plans += 1
        self._t0 = self.env.now
        self._records, self._next_record, self._dooms = [], 0, []
        self._horizon = self._lookahead_end = math.inf
        links = mesh.active_links()
        if self._force or links != self._plan_links:
            mesh.shares = mesh.allocate()
        self._force = False
        self._plan_links = links
        if not mesh.in_flight:
            return None
        present = {} if self._horizon_by_backlog() else self._present_sets()   # (presence decides no horizon)
        guess = self._guess_backlog_shares(links) if self._horizon_by_backlog() else self._guess_shares(present)
        return (guess if guess is not None else mesh.shares), present

    def _present_sets(self) -> dict[Node, set[int]]:
        present: dict[Node, set[int]] = {}
        for msg in self.mesh.in_flight.values():
            for node in msg.present:
                present.setdefault(node, set()).add(msg.msg_id)
        return present

    def _links_of(self, present: dict[Node, set[int]]) -> list[tuple[Node, Node]]:
        mesh = self.mesh
        links = [(n, mesh.next_hop[n]) for n, ms in present.items()
                 if ms and n in mesh.next_hop and n in mesh.positions]
        return sorted(links, key=lambda link: mesh.rank[link[0]])

    def _guess_shares(self, present: dict[Node, set[int]]) -> dict[Node, float] | None:
        """Shares for the set of nodes the traffic will reach, if they hold for the nodes active now."""
        mesh = self.mesh
        if not self._presence_shares():
            return None
        reach: set[Node] = set()
        for node, ms in present.items():
            hop: Node | None = node
            while ms and hop is not None and hop not in reach and hop != mesh.sink and hop in mesh.next_hop:
                reach.add(hop)
                hop = mesh.next_hop.get(hop)
        links = sorted(((n, mesh.next_hop[n]) for n in reach), key=lambda link: mesh.rank[link[0]])
        guess = self._equal_shares(links)
        now = self._equal_shares(self._links_of(present))
        if any(guess.get(u) != share for u, share in now.items()):
            return None
        return guess

    def _guess_backlog_shares(self, links: list[tuple[Node, Node]]) -> dict[Node, float] | None:
        """Work-conserving shares for the links with data now and those downstream, if they hold for the former.

        The nodes the traffic of ``links`` (the links with data) reaches are planned with the share they would
        have with data, so that a plan need not end when a packet first reaches one of them if that changes no
        share (channels of their own along a chain); ``None`` when the shares of the links with data would
        differ (one band: every new sender changes every share).
        """
        mesh = self.mesh
        reach: set[Node] = set()
        for node, _ in links:
            hop: Node | None = node
            while hop is not None and hop not in reach and hop != mesh.sink and hop in mesh.next_hop:
                reach.add(hop)
                hop = mesh.next_hop.get(hop)
        if len(reach) == len(links):
            return None   # no node downstream without data: the shares are the allocation's
        wide = sorted(((n, mesh.next_hop[n]) for n in reach if n in mesh.positions),
                      key=lambda link: mesh.rank[link[0]])
        guess = self._equal_shares(wide)
        if any(guess.get(u) != share for u, share in mesh.shares.items()):
            return None
        return guess

    def _horizon_by_backlog(self) -> bool:
        """Whether a plan ends at a change of the backlogs (``work_conserving``, where presence is not backlog).

        Then the plan's changes of presence decide nothing, and the engines need not list them.
        """
        return self.mesh.config.scheduler == "work_conserving" and not self.backlog_is_presence

    def _presence_shares(self) -> bool:
        """Whether the shares are equal shares of the links where messages are present.

        So with ``equal``, and with ``work_conserving`` where a present message is always data to send
        (``backlog_is_presence``).
        """
        scheduler = self.mesh.config.scheduler
        return scheduler == "equal" or (scheduler == "work_conserving" and self.backlog_is_presence)

    def _equal_shares(self, links: list[tuple[Node, Node]]) -> dict[Node, float]:
        """Equal shares of ``links`` (:func:`~spherex_des.comms.radio.scheduler.allocate_shares`, kept).

        The shares of the ``equal`` scheduler, and of ``work_conserving`` when every one of ``links`` has
        data.  They depend on the links, the (fixed) channel settings and, with spatial reuse, on who hears
        whom (kept per :attr:`~spherex_des.comms.transport.api.EngineHost.conflicts_version`); the dict
        returned is shared and must not be changed.
        """
        key = (self.mesh.conflicts_version, tuple(links))
        got = self._equal_memo.get(key)
        if got is None:
            if len(self._equal_memo) >= 4096:
                self._equal_memo.clear()
            got = self._equal_memo[key] = allocate_shares(links, dict.fromkeys((u for u, _ in links), 1.0),
                                                          self.mesh.config, self.mesh.conflicts)
        return got

    # -- the horizon ------------------------------------------------------------------------------
    def _cut_at_horizon(self, events: list[PresenceEvent], records: list[Record], shares: dict[Node, float],
                        present: dict[Node, set[int]]) -> None:
        """Move the horizon to the first change of presence that changes a share; keep the records before it.

        ``events`` are the plan's changes of presence; the allocation is recomputed only when the set
        of transmitting nodes changes, and the plan holds while every share it was made with stays.
        """
        events.sort(key=lambda e: e[0])
        live = {node: set(ms) for node, ms in present.items()}
        current = self._links_of(live)
        active = {n for n, ms in live.items() if ms}
        i = 0
        while i < len(events) and events[i][0] < self._horizon:
            t_s = events[i][0]
            touched: set[Node] = set()
            while i < len(events) and events[i][0] == t_s:
                _, kind, m, node = events[i]
                if kind > 0:
                    live.setdefault(node, set()).add(m)
                    touched.add(node)
                elif kind < 0:
                    live.get(node, set()).discard(m)
                    touched.add(node)
                else:
                    for n, ms in live.items():
                        if m in ms:
                            ms.discard(m)
                            touched.add(n)
                i += 1
            now_active = set(active)
            for n in touched:
                if live.get(n):
                    now_active.add(n)
                else:
                    now_active.discard(n)
            if now_active == active:   # no node started or stopped transmitting
                continue
            active = now_active
            links = self._links_of(live)
            if links == current:
                continue
            current = links
            if not self._presence_shares():
                self._horizon = t_s
                break
            true = self._equal_shares(links)
            if any(shares.get(u) != s for u, s in true.items()):
                self._horizon = t_s
                break
        records.sort(key=lambda r: (r.t_s, r.key, r.kind))
        self._records = [r for r in records if r.t_s <= self._horizon]

    def _cut_at_backlog(self, events: list[BacklogEvent], records: list[Record], shares: dict[Node, float]) -> None:
        """The work-conserving horizon: the first change of backlog that changes a share; keep the records before it.

        The shares are dealt among the links whose senders have data
        (:meth:`~spherex_des.comms.transport.mesh.Mesh.active_links` when the plan was made, then as
        ``events`` say queues empty and fill); the plan holds while every node with data has the share it was
        planned with (``shares``).  A change that leaves every share as it was -- an optical sender alone on
        the mirror trail, which takes no radio units, running out of packets between two -- does not end it.
        Changes at one instant are taken together (a relay whose next packet arrives as its last one leaves
        stays busy), as the packet engine settles the completions of an instant at once.
        """
        mesh = self.mesh
        events.sort(key=lambda e: e[0])
        # the links with data when the plan started (:meth:`_plan_shares`): planning fills or empties no queue
        active = {u for u, _ in (self._plan_links if self._plan_links is not None else mesh.active_links())}
        i = 0
        while i < len(events) and events[i][0] < self._horizon:
            t_s = events[i][0]
            now_active = set(active)
            while i < len(events) and events[i][0] == t_s:
                _, kind, node = events[i]
                if kind > 0:
                    now_active.add(node)
                else:
                    now_active.discard(node)
                i += 1
            if now_active == active:
                continue
            active = now_active
            links = sorted(((n, mesh.next_hop[n]) for n in active if n in mesh.next_hop and n in mesh.positions),
                           key=lambda link: mesh.rank[link[0]])
            true = self._equal_shares(links)
            if any(shares.get(u) != share for u, share in true.items()):
                self._horizon = t_s
                break
        records.sort(key=lambda r: (r.t_s, r.key, r.kind))
        self._records = [r for r in records if r.t_s <= self._horizon]
