"""Store-and-forward transport of data products over the mesh (SimPy processes).

Each message is a SimPy process that moves it hop by hop along the current Dijkstra route
to its destination.  A node's radio is a ``simpy.Resource`` of capacity one, so a relay that
carries everybody's traffic serialises it and becomes the bottleneck.  The route is recomputed
at every hop, so a message follows the topology as robots move; when no route exists the
message is held at its current node (store-carry-forward) until the topology changes, or
dropped, as the scenario's ``unreachable_policy`` says.  Every byte is accounted for:
generated = delivered + dropped + in flight.
"""

from __future__ import annotations

from collections.abc import Callable, Generator, Hashable
from dataclasses import dataclass
from typing import Any

import networkx as nx
import simpy

from spherex_des.comms.routing import build_topology, route
from spherex_des.events import EventLog
from spherex_des.scenario.comms import Comms

Node = Hashable


@dataclass
class Message:
    """A data product on its way to the base.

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
    holder : Node
        Node that currently stores the message.
    hops : int
        Links crossed so far.
    held : bool
        Whether it is waiting for a route.
    """

    msg_id: int
    src: Node
    dst: Node
    size_bytes: int
    created_s: float
    holder: Node
    hops: int = 0
    held: bool = False


def robot_of(node: Node) -> int | None:
    """The robot id of a mesh node (robots are ints; bases are named strings)."""
    return node if isinstance(node, int) else None


class Mesh:
    """The radio network: topology, radios and the messages in flight.

    Parameters
    ----------
    env : simpy.Environment
        Simulation environment.
    log : EventLog
        Where transport events go.
    config : Comms
        The scenario's ``comms`` section.
    fixed_links : tuple of (Node, Node)
        Links that exist whatever the distance (the skylight link).
    draw_energy : callable
        ``draw_energy(node, duration_s) -> energy_wh`` charges a transmitter's battery and returns
        the energy used (0 for bases).
    """

    def __init__(self, env: simpy.Environment, log: EventLog, config: Comms,
                 fixed_links: tuple[tuple[Node, Node], ...],
                 draw_energy: Callable[[Node, float], float]) -> None:
        self.env = env
        self.log = log
        self.config = config
        self.fixed_links = fixed_links
        self.draw_energy = draw_energy
        self.positions: dict[Node, tuple[float, float, float]] = {}
        self.radios: dict[Node, simpy.Resource] = {}
        self.graph: nx.Graph = nx.Graph()
        self.in_flight: dict[int, Message] = {}
        self._procs: dict[int, simpy.Process] = {}
        self._next_id = 0
        self._changed = env.event()
        self._drained = env.event()

    # -- topology -----------------------------------------------------------------------------
    def add_node(self, node: Node, xyz: tuple[float, float, float]) -> None:
        """Bring a radio online at a position (m)."""
        self.positions[node] = xyz
        self.radios[node] = simpy.Resource(self.env, capacity=1)
        self._rebuild()

    def move_node(self, node: Node, xyz: tuple[float, float, float]) -> None:
        """Update a node's position after it moved (m)."""
        if node in self.positions:
            self.positions[node] = xyz
            self._rebuild()

    def remove_node(self, node: Node, reason: str) -> None:
        """Take a node off the mesh; the messages it stored are dropped."""
        if node not in self.positions:
            return
        del self.positions[node]
        self._rebuild()
        for msg in [m for m in self.in_flight.values() if m.holder == node]:
            proc = self._procs.get(msg.msg_id)
            if proc is not None and proc.is_alive:
                proc.interrupt(reason)

    def _rebuild(self) -> None:
        self.graph = build_topology(self.positions, self.config.range_m, self.fixed_links)
        changed, self._changed = self._changed, self.env.event()
        changed.succeed()

    def connected_to(self, node: Node) -> set[Node]:
        """Nodes with a path to ``node``."""
        if node not in self.graph:
            return set()
        return set(nx.node_connected_component(self.graph, node))

    # -- traffic ------------------------------------------------------------------------------
    @property
    def active(self) -> int:
        """Messages in flight that are not waiting for a route."""
        return sum(1 for m in self.in_flight.values() if not m.held)

    def drained(self) -> simpy.Event:
        """An event that fires when no message is actively moving (held ones may remain)."""
        if self.active == 0:
            ev = self.env.event()
            ev.succeed()
            return ev
        return self._drained

    def send(self, src: Node, dst: Node, size_bytes: int) -> Message:
        """Create a message at ``src`` and start moving it to ``dst``."""
        self._next_id += 1
        msg = Message(self._next_id, src, dst, size_bytes, self.env.now, src)
        self.in_flight[msg.msg_id] = msg
        self.log.emit(self.env.now, "msg_created", robot_of(src), msg=msg.msg_id, src=str(src), dst=str(dst),
                      size_bytes=size_bytes)
        self._procs[msg.msg_id] = self.env.process(self.deliver(msg))
        return msg

    def _finish(self, msg: Message) -> None:
        self.in_flight.pop(msg.msg_id, None)
        self._procs.pop(msg.msg_id, None)
        self._check_drained()

    def _check_drained(self) -> None:
        if self.active == 0 and not self._drained.triggered:
            drained, self._drained = self._drained, self.env.event()
            drained.succeed()

    def deliver(self, msg: Message) -> Generator[simpy.Event, Any, None]:
        """Move one message hop by hop to its destination (the message's process)."""
        cfg = self.config
        try:
            while msg.holder != msg.dst:
                path = route(self.graph, msg.holder, msg.dst, cfg.routing_weight)
                if path is None:
                    if cfg.unreachable_policy == "drop":
                        self.log.emit(self.env.now, "msg_dropped", robot_of(msg.holder), msg=msg.msg_id,
                                      node=str(msg.holder), size_bytes=msg.size_bytes, reason="no route")
                        self._finish(msg)
                        return
                    if not msg.held:
                        msg.held = True
                        self.log.emit(self.env.now, "msg_held", robot_of(msg.holder), msg=msg.msg_id,
                                      node=str(msg.holder), reason="no route to destination")
                        self._check_drained()
                    yield self._changed
                    continue
                msg.held = False
                nxt = path[1]
                with self.radios[msg.holder].request() as req:
                    yield req
                    duration_s = msg.size_bytes * 8 / cfg.rate_bps
                    yield self.env.timeout(duration_s)
                energy_wh = self.draw_energy(msg.holder, duration_s)
                if nxt not in self.positions or not self.graph.has_edge(msg.holder, nxt):
                    # the receiver moved away or died: the energy is spent, try again on the new route
                    self.log.emit(self.env.now, "tx_failed", robot_of(msg.holder), msg=msg.msg_id,
                                  node=str(msg.holder), next=str(nxt), energy_wh=energy_wh)
                    continue
                sender = msg.holder
                msg.holder = nxt
                msg.hops += 1
                self.log.emit(self.env.now, "msg_forwarded", robot_of(sender), msg=msg.msg_id, node=str(sender),
                              next=str(nxt), duration_s=duration_s, energy_wh=energy_wh)
            self.log.emit(self.env.now, "msg_delivered", robot_of(msg.src), msg=msg.msg_id, src=str(msg.src),
                          size_bytes=msg.size_bytes, latency_s=self.env.now - msg.created_s, hops=msg.hops)
            self._finish(msg)
        except simpy.Interrupt as interrupt:
            self.log.emit(self.env.now, "msg_dropped", robot_of(msg.holder), msg=msg.msg_id, node=str(msg.holder),
                          size_bytes=msg.size_bytes, reason=str(interrupt.cause))
            self._finish(msg)
