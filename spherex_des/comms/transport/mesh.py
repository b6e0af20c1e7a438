"""Store-and-forward transport of data products over the mesh (SimPy): the :class:`Mesh`.

Over 400 lines: one owner of the state every change touches (topology, routes, messages, records).

:class:`Mesh` owns the topology (a networkx graph rebuilt whenever a radio is added, moves or is
removed), the Dijkstra next hops towards the destination and the messages in flight; it is the
:class:`~spherex_des.comms.transport.api.Transport` agents use and the
:class:`~spherex_des.comms.transport.api.EngineHost` of its engine.  Time is advanced by the engine of
the scenario's ``fidelity`` (:data:`~spherex_des.comms.transport.registry.ENGINES`), which owns the
node queues: ``packet`` (every packet attempt its own SimPy event, the reference), ``burst`` (trains of
packets planned at once while the channel allocation stays unchanged), ``message`` (whole messages)
and ``fluid`` (experimental).

A node holds a share of the channel while it has packets queued (the ``work_conserving`` scheduler) or
while some message is *present* at it (its first packet has arrived and its last has not left; ``equal``
and ``backlog``); shares come from :mod:`spherex_des.comms.radio.scheduler`, in one collision domain or,
with ``collision_domain: interference``, from the conflicts of the active links (who hears whom is kept by
a :class:`~spherex_des.comms.radio.interference_map.HearingMap`).  When the
topology changes, a packet whose next hop changed is rerouted (the attempt in progress is lost);
packets at a node with no route are held (store-carry-forward) or their messages dropped, as
``unreachable_policy`` says, and the log says which.  A packet that fails ``1 + arq_max_retries``
attempts drops its message.  Every byte is accounted for: generated = delivered + dropped + in
flight, at every moment.
"""

from __future__ import annotations

from collections.abc import Callable, Hashable, Mapping, Sequence
from collections.abc import Set as AbstractSet
from types import MappingProxyType
from typing import TYPE_CHECKING, Any

import networkx as nx
import numpy as np
import numpy.typing as npt
import simpy

from spherex_des.cave.grid import CaveMap
from spherex_des.comms.radio.incremental_routes import IncrementalRoutes
from spherex_des.comms.radio.interference_map import HearingMap
from spherex_des.comms.radio.radio_graph import RadioGraph
from spherex_des.comms.radio.routing import OpticalEdge, add_optical_edges, is_optical
from spherex_des.comms.radio.scheduler import allocate_shares
from spherex_des.comms.radio.tx_power import RadioDraw, RadioPower, air_units, on_air_fraction
from spherex_des.comms.transport.api import Engine, EngineHost, Queue, Transport
from spherex_des.comms.transport.cable import Backbone
from spherex_des.comms.transport.delivery_points import merge_delivery_points, via_of
from spherex_des.comms.transport.messages import Message, split_packets
from spherex_des.comms.transport.presence import prune_presence
from spherex_des.comms.transport.registry import ENGINES
from spherex_des.comms.transport.topology import relevant_nodes, silence, transport_signature
from spherex_des.events import EventLog
from spherex_des.scenario.comms import Comms
from spherex_des.scenario.robots import Robots

Node = Hashable

__all__ = ["Mesh", "Message", "robot_of"]


def radio_power_for(comms: Comms, robots: Robots | None = None, optical_tx_w: float | None = None) -> RadioPower:
    """The robots' radio draws (``robots.radio_*``; the schema's defaults when ``robots`` is not given) under
    ``comms.tx_energy_model``, and a laser terminal's draw, W (``None``: optical senders draw the radio's)."""
    r = robots if robots is not None else Robots()
    return RadioPower(comms.tx_energy_model, r.radio_tx_power_w, r.radio_tx_fixed_power_w, r.radio_rx_power_w,
                      optical_tx_w)


def robot_of(node: Node) -> int | None:
    """The robot id of a mesh node (robots are ints; bases are named strings)."""
    return node if isinstance(node, int) and not isinstance(node, bool) else None


class Mesh:
    """The radio network: topology, queues and the messages in flight.

    Parameters
    ----------
    env : simpy.Environment
        Simulation environment.
    log : EventLog
        Where transport events go.
    config : Comms
        The scenario's ``comms`` section.
    fixed_links : tuple of (Node, Node)
        Links that exist whatever the link model says (the skylight link).
    draw_energy : callable
        ``draw_energy(node, draw) -> energy_wh`` charges a transmitter's battery with a
        :class:`~spherex_des.comms.radio.tx_power.RadioDraw` (power for a duration, from ``radio_power``) and
        returns the energy used (0 for bases).
    cave : CaveMap, optional
        Ground truth for the rock models of the link budget.
    rng : numpy.random.Generator, optional
        The ``comms`` random stream (packet errors); required when links can lose packets.
    optical : callable, optional
        ``optical(positions) -> optical links``: the links of the mirror trail for the current node
        positions (edges with ``medium: "optical"``, see :func:`~spherex_des.comms.radio.routing.add_optical_edges`).
        Call :meth:`refresh_topology` when they change without a node moving (a mirror laid).
    backbone : Backbone, optional
        The relay bases' cables: each relay base is a delivery point merged into the destination
        (:func:`~spherex_des.comms.transport.delivery_points.merge_delivery_points`); a message whose last
        hop reached one goes down the cable and is taken up again at the backbone's exit (Base 1).
    draw_rx_energy : callable, optional
        ``draw_rx_energy(node, draw) -> energy_wh`` charges a receiver's battery, as ``draw_energy``.
    radio_power : RadioPower, optional
        The radios' power draws and ``comms.tx_energy_model``
        (:mod:`~spherex_des.comms.radio.tx_power`); default the ``robots`` defaults under ``config``'s model.
    """

    def __init__(self, env: simpy.Environment, log: EventLog, config: Comms,
                 fixed_links: tuple[tuple[Node, Node], ...],
                 draw_energy: Callable[[Node, RadioDraw], float], cave: CaveMap | None = None,
                 rng: np.random.Generator | None = None,
                 draw_rx_energy: Callable[[Node, RadioDraw], float] | None = None,
                 optical: Callable[[Mapping[Node, tuple[float, float, float]]], Sequence[OpticalEdge]] | None = None,
                 backbone: Backbone | None = None, radio_power: RadioPower | None = None) -> None:
        self.env = env
        self.log = log
        self.config = config
        self.fixed_links = fixed_links
        self.draw_energy = draw_energy
        self.draw_rx_energy = draw_rx_energy
        self.radio_power = radio_power if radio_power is not None else radio_power_for(config)
        self.optical = optical
        self.backbone = backbone
        #: the relay base each message's last packet reached (the cable takes it from there)
        self._via: dict[int, Node] = {}
        self.cave = cave
        self.rng = rng if rng is not None else np.random.default_rng(0)
        self.positions: dict[Node, tuple[float, float, float]] = {}
        self.radio = RadioGraph(config, cave, fixed_links)
        self.graph: nx.Graph = nx.Graph()
        self.in_flight: dict[int, Message] = {}
        self.messages: dict[int, Message] = {}
        self.rank: dict[Node, int] = {}
        self.sink: Node | None = None
        self.next_hop: dict[Node, Node] = {}
        self.route_cost: dict[Node, float] = {}
        self.shares: dict[Node, float] = {}
        self._routes_memo: tuple[nx.Graph, tuple[Node, int], dict[Node, Node], dict[Node, float]] | None = None
        #: the routes of the last graph, repaired for the next one (Dijkstra's answer, see its module)
        self._router = IncrementalRoutes()
        #: the last graph built that is the radio links alone (no optical links, delivery points or silenced
        #: radios), with the version of :attr:`radio` it shows
        self._plain: tuple[nx.Graph, int] | None = None
        #: the version of :attr:`radio` the router answered for last, if that graph was plain
        self._routed_version: int | None = None
        #: the last :meth:`connected_to` answer: the graph, (node, edge count) and the component
        self._component: tuple[nx.Graph, tuple[Node, int], frozenset[Node]] | None = None
        self.generated_bytes = 0
        self.delivered_bytes = 0
        self.dropped_bytes = 0
        self._next_id = 0
        self._busy = False
        self._deferred: list[Callable[[], None]] = []
        self._drained = env.event()
        self.silent: set[Node] = set()
        self.radio_state: dict[Node, tuple[bool, bool]] = {}
        #: who hears whom (``collision_domain: interference`` on the ``ofdma`` channel; else one domain)
        self._hearing = (HearingMap(config, cave) if config.channel == "ofdma"
                         and config.collision_domain == "interference" else None)
        self.engine: Engine = ENGINES[config.fidelity](self)

    # -- the guarded entry point ------------------------------------------------------------------
    def run_guarded(self, action: Callable[[], None], full_sync: bool = True) -> None:
        """Bring the state to ``env.now``, apply ``action``, then let the engine re-plan.

        Actions requested while one is running (a robot whose battery dies while its packet is
        being logged) are queued and applied right after, at the same time.
        """
        if self._busy:
            self._deferred.append(action)
            return
        self._busy = True
        try:
            self.engine.sync(full_sync)
            action()
            if self._deferred:   # e.g. a battery emptied by a record just logged: commit, so the engine re-plans
                self.engine.sync(True)
            while self._deferred:
                self._deferred.pop(0)()
            self.engine.changed()
            self._check_drained()
        finally:
            self._busy = False

    def _append_unplanned(self, action: Callable[[], None], node: Node) -> bool:
        """Apply ``action`` -- a message queued at the back of ``node`` -- without a re-plan, if it may be.

        It may when the engine's plan stays valid
        (:meth:`~spherex_des.comms.transport.engines.planned.PlannedEngine.absorbs`): the node only sends what it
        has queued and is still sending when the plan ends, so what is added at the back is past the
        plan, and the node is transmitting already, so the allocation is unchanged.  Returns whether the
        action was applied.
        """
        if self._busy or not self.engine.absorbs(node):
            return False
        self._busy = True
        try:
            self.engine.sync(False)   # records due by now first, as a full sync would
            action()
            if self._deferred:   # something else happened meanwhile: bring everything up to date
                self.engine.sync(True)
                while self._deferred:
                    self._deferred.pop(0)()
            self.engine.changed()
            self._check_drained()
        finally:
            self._busy = False
        return True

    # -- topology ---------------------------------------------------------------------------------
    def _build(self, positions: Mapping[Node, tuple[float, float, float]]) -> nx.Graph:
        """The radio graph of ``positions`` plus the optical links of the mirror trail.

        The radio links come from :attr:`radio`, which re-evaluates only the rows of the radios that
        moved since the last call (the same graph as ``build_topology(positions, ...)``).
        """
        self.radio.update(positions)
        graph = self.radio.graph()
        plain = not self.silent
        if self.optical is not None:
            add_optical_edges(graph, self.optical(positions), self.config)
            plain = False
        if self.backbone is not None and self.backbone.bases:
            merge_delivery_points(graph, self.backbone.sink, self.backbone.bases, self.config.routing_weight)
            plain = False
        self._plain = (graph, self.radio.version) if plain else None
        return graph

    def refresh_topology(self) -> None:
        """Rebuild the links though no node moved (the mirror trail grew or a mirror was knocked)."""
        self.run_guarded(lambda: self._topology_changed())

    def add_node(self, node: Node, xyz: tuple[float, float, float]) -> None:
        """Bring a radio online at a position (m)."""
        self.add_nodes([(node, xyz)])

    def add_nodes(self, nodes: Sequence[tuple[Node, tuple[float, float, float]]]) -> None:
        """Bring radios online at their positions (m), in the given order, with one rebuild of the links.

        The same state as :meth:`add_node` of each in turn when nothing is in flight (a team deployed at the
        start): the ranks and queues in that order, the graph and routes of all the positions at once.  Each
        :meth:`add_node` builds its graph and plans anew, which is quadratic in the team.
        """
        if not nodes:
            return

        def action() -> None:
            for node, xyz in nodes:
                self.positions[node] = xyz
                self.engine.open_queue(node)
                self.rank.setdefault(node, len(self.rank))
            self._topology_changed()
        self.run_guarded(action)

    def move_node(self, node: Node, xyz: tuple[float, float, float]) -> None:
        """Update a node's position after it moved (m)."""
        if node not in self.positions:
            return
        moved = dict(self.positions)
        moved[node] = xyz
        graph = self._build(moved)
        if self.silent:
            graph = silence(graph, self.silent)
        nxt, cost = self._routes_of(graph)
        relevant = relevant_nodes(self.queues, self.next_hop, self.rank)
        if not self._busy and not self._moves_conflicts(node, relevant) and (
                transport_signature(graph, nxt, relevant) == transport_signature(self.graph, self.next_hop, relevant)):
            # the nodes that hold packets, and those downstream of them, keep their next hops, rates and
            # error rates: the transport is unaffected (links elsewhere carry nothing)
            self.positions[node] = xyz
            self.graph, self.next_hop, self.route_cost = graph, nxt, cost
            return

        def action() -> None:
            self.positions[node] = xyz
            self._topology_changed(graph)
        self.run_guarded(action)

    def _moves_conflicts(self, node: Node, relevant: Sequence[Node]) -> bool:
        """Whether a move of ``node`` may change which active links conflict (it is an end of one)."""
        if self._hearing is None:
            return False
        return node in relevant or any(node in (u, v) for u, v in self.active_links())

    def remove_node(self, node: Node, reason: str) -> None:
        """Take a node off the mesh; the messages whose packets it stored are dropped."""
        if node not in self.positions:
            return

        def action() -> None:
            if node not in self.positions:
                return
            del self.positions[node]
            self.silent.discard(node)
            queue = self.queues.get(node)
            if queue is not None:
                for msg_id in sorted(queue.counts):
                    msg = self.messages.get(msg_id)
                    if msg is not None:  # a message that completed at this very instant is not lost
                        self.drop_message(msg, node, reason)
            for msg in self.in_flight.values():
                msg.present.discard(node)
            self._topology_changed()
        self.run_guarded(action)

    def connected_to(self, node: Node) -> set[Node]:
        """Nodes with a path to ``node``.

        For the sink, the nodes the routes of the current graph reach (every node with a path has a route
        cost; the routes are those of this very graph object with its edge count); else the reference
        (:meth:`connected_to_reference`), kept for the graph it was found on (the same object with the same
        edge count: a graph is only changed after it is built by removing edges).
        """
        graph = self.graph
        if node not in graph:
            return set()
        key = (node, graph.number_of_edges())
        routes = self._routes_memo
        if (node == self.sink and routes is not None and routes[0] is graph and routes[1] == key
                and routes[3] is self.route_cost):
            return set(self.route_cost)
        memo = self._component
        if memo is None or memo[0] is not graph or memo[1] != key:
            memo = self._component = (graph, key, frozenset(self.connected_to_reference(node)))
        return set(memo[2])

    def connected_to_reference(self, node: Node) -> set[Node]:
        """Nodes with a path to ``node`` (a breadth-first search of the current graph)."""
        if node not in self.graph:
            return set()
        return set(nx.node_connected_component(self.graph, node))

    def _routes_of(self, graph: nx.Graph) -> tuple[dict[Node, Node], dict[Node, float]]:
        """Next hops and route costs on ``graph`` (Dijkstra's, updated from the last graph's; kept for the same graph).

        A move that changes the transport computes the routes of its new graph, then applies it through
        :meth:`run_guarded`, which asks again: the same graph object, sink and edge count (only
        :func:`~spherex_des.comms.transport.topology.silence` changes a graph after it is built, by removing
        edges) give the same routes.
        """
        if self.sink is None or self.sink not in graph:
            return {}, {}
        key = (self.sink, graph.number_of_edges())
        memo = self._routes_memo
        if memo is not None and memo[0] is graph and memo[1] == key:
            return memo[2], memo[3]
        # from one plain graph to the next, the radios that moved, joined or left cover every changed link
        plain = self._plain
        version = plain[1] if plain is not None and plain[0] is graph and plain[1] == self.radio.version else None
        touched = (self.radio.touched_since(self._routed_version)
                   if version is not None and self._routed_version is not None else None)
        nxt, cost = self._router.next_hops(graph, self.sink, self.config.routing_weight, touched)
        self._routed_version = version
        self._routes_memo = (graph, key, nxt, cost)
        return nxt, cost

    def _topology_changed(self, graph: nx.Graph | None = None) -> None:
        """Rebuild the graph and next hops; reroute, hold or drop the packets they affect."""
        old_next = dict(self.next_hop)
        if graph is None or graph.number_of_nodes() != len(self.positions):
            graph = self._build(self.positions)
        self.graph = silence(graph, self.silent) if self.silent else graph
        self._update_routes()
        cfg = self.config
        for node in sorted(self.queues, key=self.rank.__getitem__):
            queue = self.queues[node]
            if not queue or node == self.sink:
                continue
            new = self.next_hop.get(node)
            old = old_next.get(node)
            if new is not None:
                if new != old:
                    self.engine.abandon_head(node)
                    for msg_id in sorted(queue.counts):
                        if msg_id not in self.messages:
                            continue  # completed at this instant (its last bookkeeping is under way)
                        msg = self.messages[msg_id]
                        msg.held = False
                        self.log.emit(self.env.now, "msg_rerouted", robot_of(node), msg=msg_id, node=str(node),
                                      old_next=None if old is None else str(old), new_next=str(new))
                continue
            self.engine.abandon_head(node)
            for msg_id in sorted(queue.counts):
                if msg_id not in self.messages:
                    continue  # completed at this instant
                msg = self.messages[msg_id]
                if cfg.unreachable_policy == "drop":
                    self.drop_message(msg, node, "no route to destination")
                elif not msg.held and all(self.next_hop.get(n) is None for n in self._locations(msg)):
                    msg.held = True
                    self.log.emit(self.env.now, "msg_held", robot_of(node), msg=msg_id, node=str(node),
                                  reason="no route to destination")
        if not self.engine.presence_is_holder:
            prune_presence(self.in_flight, self.queues, self.positions, self.next_hop)

    def _update_routes(self) -> None:
        self.next_hop, self.route_cost = self._routes_of(self.graph)

    def _locations(self, msg: Message) -> list[Node]:
        return [n for n, q in self.queues.items() if n in self.positions and msg.msg_id in q.counts]

    # -- channel access ---------------------------------------------------------------------------
    def active_links(self) -> list[tuple[Node, Node]]:
        """Links that may hold a share of the channel, in rank order.

        ``(node, next hop)`` where a message is present; with the ``work_conserving`` scheduler where the
        node has packets queued (a relay between two packets of a message has none), unless the engine
        queues whole messages (``backlog_is_presence``: a node where a message is present holds it).
        """
        nodes: set[Node] | dict[Node, Queue]
        if self.config.scheduler == "work_conserving" and not self.engine.backlog_is_presence:
            nodes = {n: q for n, q in self.queues.items() if q}
        else:
            nodes = set()
            for msg in self.in_flight.values():
                nodes |= msg.present
        out = [(n, self.next_hop[n]) for n in nodes if n in self.next_hop and n in self.positions]
        return sorted(out, key=lambda link: self.rank[link[0]])

    def allocate(self) -> dict[Node, float]:
        """Shares of the channel for the active links (see :mod:`spherex_des.comms.radio.scheduler`).

        The scheduler is given the bits queued at each sender; with ``work_conserving`` a sender counts
        as having data when it holds a whole packet (or, ``backlog_is_presence``, a message).
        """
        links = self.active_links()
        if self.config.scheduler == "work_conserving":
            if self.engine.backlog_is_presence:
                backlog = {u: 1.0 for u, _ in links}
            else:
                backlog = {u: self.queues[u].total_bits() for u, _ in links}
        else:
            backlog = {u: self.queues[u].bits_queued(self.env.now) for u, _ in links}
        return allocate_shares(links, backlog, self.config, self.conflicts)

    @property
    def conflicts(self) -> Callable[[Sequence[tuple[Node, Node]]], npt.NDArray[np.bool_]] | None:
        """Which active links conflict (``collision_domain: interference``), or ``None`` (one collision domain)."""
        return None if self._hearing is None else self._link_conflicts

    @property
    def conflicts_version(self) -> int:
        """Changes whenever which radios hear each other does (0 with one collision domain)."""
        return 0 if self._hearing is None else self._hearing.update(self.positions)

    def _link_conflicts(self, links: Sequence[tuple[Node, Node]]) -> npt.NDArray[np.bool_]:
        """The conflict matrix of ``links`` at the current positions (a link to a relay base is received there)."""
        assert self._hearing is not None
        self._hearing.update(self.positions)
        receivers = [v for _, v in links]
        if self.backbone is not None:
            receivers = [via if (via := via_of(self.graph, u, v)) is not None else v for u, v in links]
        return self._hearing.conflicts(links, receivers)

    def link(self, node: Node) -> tuple[Node, dict[str, Any]] | None:
        """``(next hop, edge data)`` of a node's route, or ``None``."""
        nxt = self.next_hop.get(node)
        if nxt is None or node not in self.positions:
            return None
        return nxt, self.graph.edges[node, nxt]

    def order_key(self, node: Node) -> tuple[float, int]:
        """Processing order of simultaneous events: farthest from the destination first, then by rank."""
        return (-self.route_cost.get(node, 0.0), self.rank[node])

    @property
    def last_id(self) -> int:
        """The largest message id handed out so far (0 before the first message)."""
        return self._next_id

    @property
    def queues(self) -> Mapping[Node, Queue]:
        """Every node's queue (the engine's own, read through :class:`~spherex_des.comms.transport.api.Queue`)."""
        return self.engine.queues

    # -- read-only views for agents (the Transport port) -------------------------------------------
    def in_flight_messages(self) -> Mapping[int, Message]:
        """The messages in flight by id (read only: a view of :attr:`in_flight`)."""
        return MappingProxyType(self.in_flight)

    def bytes_in_flight(self, holder: Node | None = None) -> int:
        """Bytes of the messages in flight, or of those whose last packet ``holder`` holds, B."""
        if holder is None:
            return sum(m.size_bytes for m in self.in_flight.values())
        return sum(m.size_bytes for m in self.in_flight.values() if m.holder == holder)

    def silent_nodes(self) -> AbstractSet[Node]:
        """Nodes whose radio cannot both send and receive (read only)."""
        return frozenset(self.silent)

    def node_positions(self) -> Mapping[Node, tuple[float, float, float]]:
        """Positions of the radios on the mesh, m (read only: a view of :attr:`positions`)."""
        return MappingProxyType(self.positions)

    def links(self) -> list[tuple[Node, Node]]:
        """The usable links of the current topology, as node pairs."""
        return list(self.graph.edges)

    # -- traffic ----------------------------------------------------------------------------------
    @property
    def active(self) -> int:
        """Messages in flight that are not waiting for a route."""
        return sum(1 for m in self.in_flight.values() if not m.held)

    def _moving(self) -> bool:
        """Whether some message in flight is not waiting for a route (``active > 0``, stopping at the first)."""
        return any(not m.held for m in self.in_flight.values())

    def drained(self) -> simpy.Event:
        """An event that fires when no message is actively moving (held ones may remain)."""
        if not self._moving():
            ev = self.env.event()
            ev.succeed()
            return ev
        return self._drained

    def _check_drained(self) -> None:
        if not self._moving() and not self._drained.triggered:
            drained, self._drained = self._drained, self.env.event()
            drained.succeed()

    def send(self, src: Node, dst: Node, size_bytes: int) -> Message:
        """Create a message at ``src`` and start moving it to ``dst``.

        All messages in flight share one destination (the base); a second destination is refused
        until the first one's messages are gone.
        """
        if self.in_flight and dst != self.sink:
            raise ValueError(f"messages to {self.sink!r} are in flight; one destination at a time (got {dst!r})")
        count, last_bits = split_packets(size_bytes, self.config.packet_bits)
        self._next_id += 1
        msg = Message(self._next_id, src, dst, size_bytes, self.env.now, count, last_bits, src)

        def action() -> None:
            if dst != self.sink:
                self.sink = dst
                self._update_routes()
            self.messages[msg.msg_id] = msg
            self.in_flight[msg.msg_id] = msg
            self.generated_bytes += size_bytes
            self.log.emit(self.env.now, "msg_created", robot_of(src), msg=msg.msg_id, src=str(src), dst=str(dst),
                          size_bytes=size_bytes, packets=count)
            if src == dst:
                msg.delivered_packets = count
                self.delivered(msg)
                return
            if src not in self.positions:
                self.drop_message(msg, src, "source is not on the mesh")
                return
            queue = self.queues[src]
            now = self.env.now
            bits = np.full(count, float(self.config.packet_bits))
            bits[-1] = float(last_bits)
            queue.extend(msg.msg_id, bits, now)
            msg.present.add(src)
            if self.next_hop.get(src) is None:
                if self.config.unreachable_policy == "drop":
                    self.drop_message(msg, src, "no route to destination")
                else:
                    msg.held = True
                    self.log.emit(now, "msg_held", robot_of(src), msg=msg.msg_id, node=str(src),
                                  reason="no route to destination")
        if not (dst == self.sink and src != dst and src in self.positions and self.next_hop.get(src) is not None
                and self._append_unplanned(action, src)):
            self.run_guarded(action)
        return msg

    # -- what the engines report ------------------------------------------------------------------
    def book_on_air(self, msg: Message, node: Node, elapsed_s: float, share: float) -> None:
        """``node`` sent ``msg`` for ``elapsed_s`` (s) at one ``share`` of the channel: book its time on the air.

        The engines report every stretch of airtime they book, each at the share it was sent at; the time on the
        air and the band-seconds follow (:mod:`~spherex_des.comms.radio.tx_power`) on the medium of the node's
        route (the units of the OFDMA band, or a channel time-shared whole: ``per_link``, optical).
        """
        if elapsed_s <= 0.0 or share <= 0.0:
            return
        cfg = self.config
        nxt = self.next_hop.get(node)
        optical = nxt is not None and is_optical(nxt)
        on_air_s = elapsed_s * on_air_fraction(share, air_units(cfg.channel, cfg.resource_units, optical))
        msg.on_air_s[node] = msg.on_air_s.get(node, 0.0) + on_air_s
        msg.band_s[node] = msg.band_s.get(node, 0.0) + elapsed_s * share
        if optical:   # the stretches sent on the optical link (a route can change medium mid-message)
            el0, on0 = msg.optical_s.get(node, (0.0, 0.0))
            msg.optical_s[node] = (el0 + elapsed_s, on0 + on_air_s)

    def book_on_air_each(self, node: Node, bookings: Sequence[tuple[Message, float]], share: float) -> None:
        """:meth:`book_on_air` of each ``(msg, elapsed_s)`` of ``bookings`` in turn, sent by ``node`` at ``share``.

        The same sums, with the medium of the node's route looked up once (a train of many messages, or the
        pieces a commit books of one message).
        """
        if share <= 0.0:
            return
        cfg = self.config
        nxt = self.next_hop.get(node)
        optical = nxt is not None and is_optical(nxt)
        fraction = on_air_fraction(share, air_units(cfg.channel, cfg.resource_units, optical))
        for msg, elapsed_s in bookings:
            if elapsed_s <= 0.0:
                continue
            on_air, band = msg.on_air_s, msg.band_s
            on_air_s = elapsed_s * fraction
            on_air[node] = on_air.get(node, 0.0) + on_air_s
            band[node] = band.get(node, 0.0) + elapsed_s * share
            if optical:   # as book_on_air: the stretches sent on the optical link
                el0, on0 = msg.optical_s.get(node, (0.0, 0.0))
                msg.optical_s[node] = (el0 + elapsed_s, on0 + on_air_s)

    def forwarded(self, msg: Message, node: Node, nxt: Node | None, extra_airtime_s: float = 0.0,
                  extra_retx: int = 0, partial: bool = False) -> None:
        """The last packet of ``msg`` has crossed ``node -> nxt``: log it and charge the sender (and the receiver).

        ``partial`` records a node that sent part of the message only (its route changed before the
        last packet came); it does not count as a hop.  ``duration_s`` is the airtime the message took at the
        node's shares of the channel; the energy is charged as ``comms.tx_energy_model`` says
        (:class:`~spherex_des.comms.radio.tx_power.RadioPower`), from the time on the air and band-seconds the
        engine booked (:meth:`book_on_air`); under ``on_air`` the record has the time on the air (``on_air_s``).
        """
        if msg.msg_id not in self.in_flight:
            return
        duration_s = msg.airtime_s.pop(node, 0.0) + extra_airtime_s
        retx = msg.retransmissions.pop(node, 0) + extra_retx
        on_air_s = msg.on_air_s.pop(node, 0.0)
        power = self.radio_power
        optical = is_optical(nxt)
        energy_wh = self._charge_sender(node, duration_s, on_air_s, msg.band_s.pop(node, 0.0),
                                        msg.optical_s.pop(node, None))
        if not partial:
            msg.holder = nxt if nxt is not None else msg.holder
            msg.hops += 1
        fields: dict[str, Any] = {"partial": True} if partial else {}
        if power.model == "on_air":
            fields["on_air_s"] = on_air_s
        via = via_of(self.graph, node, nxt) if self.backbone is not None and nxt is not None else None
        if via is not None and not partial:
            self._via[msg.msg_id] = via
        self.log.emit(self.env.now, "msg_forwarded", robot_of(node), msg=msg.msg_id, node=str(node),
                      next=None if nxt is None else str(via if via is not None else nxt), duration_s=duration_s,
                      energy_wh=energy_wh,
                      retransmissions=retx, medium="optical" if optical else "rf", **fields)
        receiver = robot_of(nxt) if nxt is not None else None
        if receiver is not None and self.draw_rx_energy is not None:
            rx = power.rx_draw(duration_s, on_air_s)
            if rx.duration_s > 0.0:   # the receiver listened while the sender was on the air
                rx_wh = self.draw_rx_energy(nxt, rx)
                if rx_wh > 0.0:
                    self.log.emit(self.env.now, "radio_rx", receiver, msg=msg.msg_id, node=str(nxt),
                                  duration_s=rx.duration_s, energy_wh=rx_wh)

    def _charge_sender(self, node: Node, elapsed_s: float, on_air_s: float, band_s: float,
                       optical: tuple[float, float] | None) -> float:
        """Charge ``node`` for sending a message: ``elapsed_s``, ``on_air_s`` and ``band_s`` as booked, Wh.

        ``optical`` is the part of the elapsed time and of the time on the air sent on the optical link
        (:attr:`~spherex_des.comms.transport.messages.Message.optical_s`); with a laser terminal's draw
        (:attr:`~spherex_des.comms.radio.tx_power.RadioPower.optical_tx_w`) that part is charged at it and the
        rest at the radio's draws, otherwise all of it at the radio's.  On the optical path the band-seconds
        equal the time on the air (the path is time-shared whole).
        """
        power = self.radio_power
        if optical is None or power.optical_tx_w is None:
            return self.draw_energy(node, power.tx_draw(elapsed_s, on_air_s, band_s))
        opt_elapsed_s, opt_on_air_s = optical
        radio = power.tx_draw(max(0.0, elapsed_s - opt_elapsed_s), max(0.0, on_air_s - opt_on_air_s),
                              max(0.0, band_s - opt_on_air_s))
        energy_wh = self.draw_energy(node, radio) if radio.duration_s > 0.0 else 0.0
        laser = power.optical_draw(opt_elapsed_s, opt_on_air_s)
        return energy_wh + (self.draw_energy(node, laser) if laser.duration_s > 0.0 else 0.0)

    def _flush_partial(self, msg: Message, extra: dict[Node, tuple[float, int, Node]] | None = None) -> None:
        """Log (and charge) the airtime of nodes that sent part of ``msg`` and no longer will."""
        extra = extra or {}
        nodes = (set(msg.airtime_s) | set(extra)) & set(self.positions)
        for node in sorted(nodes, key=self.order_key):
            air, retx, nxt = extra.get(node, (0.0, 0, msg.next_of.get(node, self.next_hop.get(node))))
            self.forwarded(msg, node, nxt, air, retx, partial=True)

    def delivered(self, msg: Message, extra: dict[Node, tuple[float, int, Node]] | None = None) -> None:
        """Every packet of ``msg`` reached its destination (``extra``: airtime not yet booked, per node)."""
        if msg.msg_id not in self.in_flight:
            return
        self._flush_partial(msg, extra)
        via = self._via.pop(msg.msg_id, None)
        if via is not None and self.backbone is not None:
            msg.present.clear()
            self.backbone.carry(msg, via, self._off_cable)  # in flight until it reaches Base 0
            return
        self.delivered_bytes += msg.size_bytes
        self.log.emit(self.env.now, "msg_delivered", robot_of(msg.src), msg=msg.msg_id, src=str(msg.src),
                      size_bytes=msg.size_bytes, latency_s=self.env.now - msg.created_s, hops=msg.hops)
        self._finish(msg)

    def _off_cable(self, msg: Message, node: Node) -> None:
        """``msg`` has come down the backbone to ``node`` (Base 1): the radio mesh takes it on from there."""
        if msg.msg_id not in self.in_flight:
            return

        def action() -> None:
            if node not in self.positions:
                self.drop_message(msg, node, "the backbone's end is not on the mesh")
                return
            count, last_bits = msg.packets, msg.last_bits
            bits = np.full(count, float(self.config.packet_bits))
            bits[-1] = float(last_bits)
            msg.delivered_packets = 0
            msg.holder = node
            msg.passed.discard(node)
            self.queues[node].extend(msg.msg_id, bits, self.env.now)
            msg.present.add(node)
            if self.next_hop.get(node) is None:
                if self.config.unreachable_policy == "drop":
                    self.drop_message(msg, node, "no route to destination")
                else:
                    msg.held = True
                    self.log.emit(self.env.now, "msg_held", robot_of(node), msg=msg.msg_id, node=str(node),
                                  reason="no route to destination")
        self.run_guarded(action)

    def drop_message(self, msg: Message, node: Node, reason: str) -> None:
        """Drop a message: its packets disappear from every queue and the log says why."""
        if msg.msg_id not in self.in_flight:
            return
        for queue in self.queues.values():
            queue.remove_message(msg.msg_id)
        msg.present.clear()
        self._flush_partial(msg)
        self.dropped_bytes += msg.size_bytes
        self.log.emit(self.env.now, "msg_dropped", robot_of(node), msg=msg.msg_id, node=str(node),
                      size_bytes=msg.size_bytes, reason=reason)
        self._finish(msg)

    def _finish(self, msg: Message) -> None:
        self._via.pop(msg.msg_id, None)
        for queue in self.queues.values():
            queue.remove_message(msg.msg_id)  # nothing of a finished message stays queued
        self.in_flight.pop(msg.msg_id, None)
        self.messages.pop(msg.msg_id, None)
        self._check_drained()

    # -- bookkeeping ------------------------------------------------------------------------------
    def sync(self) -> None:
        """Bring the packet state up to ``env.now`` (the burst engine updates it lazily)."""
        self.run_guarded(lambda: None)

    def accounting(self) -> dict[str, int]:
        """Bytes generated, delivered, dropped and in flight, and bits queued per message.

        ``queued_bits + delivered_bits`` must equal the size of every message in flight.
        """
        self.sync()
        in_flight_bytes = sum(m.size_bytes for m in self.in_flight.values())
        queued = 0
        for queue in self.queues.values():
            queued += int(queue.total_bits())
        delivered_bits = 0
        for msg in self.in_flight.values():
            delivered_bits += sum(msg.bits_of(s, self.config.packet_bits) for s in range(msg.delivered_packets))
        return {"generated_bytes": self.generated_bytes, "delivered_bytes": self.delivered_bytes,
                "dropped_bytes": self.dropped_bytes, "in_flight_bytes": in_flight_bytes,
                "queued_bits": queued, "delivered_bits_in_flight": delivered_bits}

    # -- radio faults -------------------------------------------------------------------------------
    def set_radio(self, node: Node, tx_ok: bool, rx_ok: bool) -> None:
        """Switch a node's transmitter and receiver on or off (a radio fault, a base outage).

        Every link carries data one way and acknowledgements the other, so a node whose transmitter
        or receiver is off has no usable link: it leaves the routing graph but keeps its position and
        the packets it stores, which wait (held) until the radio works again.
        """
        if node not in self.positions:
            return
        silent = not (tx_ok and rx_ok)
        if silent == (node in self.silent):
            self.radio_state[node] = (tx_ok, rx_ok)
            return

        def action() -> None:
            self.radio_state[node] = (tx_ok, rx_ok)
            if silent:
                self.silent.add(node)
            else:
                self.silent.discard(node)
            self._topology_changed(silence(self._build(self.positions), self.silent))
        self.run_guarded(action)

    def radio_ok(self, node: Node) -> tuple[bool, bool]:
        """``(transmitter works, receiver works)`` of a node."""
        return self.radio_state.get(node, (True, True))



if TYPE_CHECKING:
    def _ports(mesh: Mesh) -> tuple[Transport, EngineHost]:
        """The mesh is both ports: mypy checks it against them here."""
        return mesh, mesh
