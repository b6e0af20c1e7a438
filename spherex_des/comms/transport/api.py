"""The ports of the transport: what agents may ask of it, what engines may read of it, what an engine is.

Three protocols, so that no one depends on the :class:`~spherex_des.comms.transport.mesh.Mesh` class:

* :class:`Transport` -- what the agents and the world use: send a message, bring radios on and
  off the mesh, move them, ask who is connected, what is in flight and which nodes are silent;
* :class:`EngineHost` -- what an engine may read of the mesh (configuration, routes, shares,
  messages in flight) and the calls by which it hands back what happened (a message forwarded,
  delivered, dropped);
* :class:`Engine` -- what the mesh calls of an engine (``sync``, ``changed``, ``absorbs``, its queues,
  ``abandon_head``).

The engine contract, in order (see ``docs/design-comms.md``): before every outside change the mesh
calls ``engine.sync(full)`` (bring the state to now: hand back the records due, commit the plan if
``full``); then it applies the change (a node added, moved, removed, a message queued); then it calls
``engine.changed()`` (re-plan or reschedule).  A message queued at the back of a node the engine
``absorbs`` skips the re-plan.  Engines never call ``Mesh`` methods other than those of
:class:`EngineHost`.
"""

from __future__ import annotations

from collections.abc import Callable, Hashable, Mapping, Sequence
from collections.abc import Set as AbstractSet
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np
import numpy.typing as npt

from spherex_des.comms.transport.messages import Message

if TYPE_CHECKING:
    import simpy

    from spherex_des.scenario.comms import Comms

Node = Hashable
FloatArray = npt.NDArray[np.float64]
XYZ = tuple[float, float, float]

__all__ = ["XYZ", "Engine", "EngineFactory", "EngineHost", "Node", "Queue", "Transport"]


class Queue(Protocol):
    """What the mesh needs of a node's queue, whatever the engine keeps in it."""

    @property
    def counts(self) -> Mapping[int, int]: ...

    def __bool__(self) -> bool: ...

    def extend(self, msg: int, bits: FloatArray, ready: float) -> None: ...

    def remove_message(self, msg_id: int) -> int: ...

    def total_bits(self) -> float: ...

    def bits_queued(self, now_s: float) -> float: ...


class Transport(Protocol):
    """What agents and the world use of the transport (the :class:`~spherex_des.comms.transport.mesh.Mesh`)."""

    def send(self, src: Node, dst: Node, size_bytes: int) -> Message:
        """Create a message of ``size_bytes`` (B) at ``src`` and start moving it to ``dst``."""
        ...

    def add_node(self, node: Node, xyz: XYZ) -> None:
        """Bring a radio online at a position (m)."""
        ...

    def add_nodes(self, nodes: Sequence[tuple[Node, XYZ]]) -> None:
        """Bring radios online at their positions (m), in the given order, with one rebuild of the links."""
        ...

    def move_node(self, node: Node, xyz: XYZ) -> None:
        """Update a node's position after it moved (m)."""
        ...

    def remove_node(self, node: Node, reason: str) -> None:
        """Take a node off the mesh; the messages whose packets it stored are dropped."""
        ...

    def set_radio(self, node: Node, tx_ok: bool, rx_ok: bool) -> None:
        """Switch a node's transmitter and receiver on or off."""
        ...

    def refresh_topology(self) -> None:
        """Rebuild the links though no node moved (the mirror trail changed)."""
        ...

    def connected_to(self, node: Node) -> set[Node]:
        """Nodes with a path to ``node``."""
        ...

    def drained(self) -> simpy.Event:
        """An event that fires when no message is actively moving."""
        ...

    def accounting(self) -> dict[str, int]:
        """Bytes generated, delivered, dropped and in flight, and bits queued."""
        ...

    def in_flight_messages(self) -> Mapping[int, Message]:
        """The messages in flight by id (read only)."""
        ...

    def bytes_in_flight(self, holder: Node | None = None) -> int:
        """Bytes of the messages in flight, of those whose last packet ``holder`` holds if given, B."""
        ...

    def silent_nodes(self) -> AbstractSet[Node]:
        """Nodes whose radio cannot both send and receive (read only)."""
        ...

    def node_positions(self) -> Mapping[Node, XYZ]:
        """Positions of the radios on the mesh, m (read only)."""
        ...

    def links(self) -> list[tuple[Node, Node]]:
        """The usable links of the current topology, as node pairs."""
        ...


class EngineHost(Protocol):
    """What an engine may read of the mesh, and the calls by which it hands back records."""

    env: simpy.Environment
    config: Comms
    rng: np.random.Generator
    #: the channel shares of the transmitting nodes (the engine sets them when it reallocates)
    shares: dict[Node, float]

    @property
    def in_flight(self) -> Mapping[int, Message]: ...

    @property
    def messages(self) -> Mapping[int, Message]: ...

    @property
    def positions(self) -> Mapping[Node, XYZ]: ...

    @property
    def rank(self) -> Mapping[Node, int]: ...

    @property
    def next_hop(self) -> Mapping[Node, Node]: ...

    @property
    def sink(self) -> Node | None: ...

    @property
    def last_id(self) -> int: ...

    def link(self, node: Node) -> tuple[Node, dict[str, Any]] | None:
        """``(next hop, edge data)`` of a node's route, or ``None``."""
        ...

    def order_key(self, node: Node) -> tuple[float, int]:
        """Processing order of simultaneous events."""
        ...

    def active_links(self) -> list[tuple[Node, Node]]:
        """Links that hold a share of the channel."""
        ...

    def allocate(self) -> dict[Node, float]:
        """Shares of the channel for the active links."""
        ...

    @property
    def conflicts(self) -> Callable[[Sequence[tuple[Node, Node]]], npt.NDArray[np.bool_]] | None:
        """Which active links conflict (spatial reuse of the band), or ``None`` (one collision domain)."""
        ...

    @property
    def conflicts_version(self) -> int:
        """Changes whenever the conflicts between radios do."""
        ...

    def run_guarded(self, action: Callable[[], None], full_sync: bool = True) -> None:
        """Bring the state to now, apply ``action``, let the engine re-plan (an engine's wake-up)."""
        ...

    def book_on_air(self, msg: Message, node: Node, elapsed_s: float, share: float) -> None:
        """``node`` sent ``msg`` for ``elapsed_s`` (s) at one ``share`` of the channel (its time on the air follows).

        An engine calls it for every stretch of airtime it books or hands back in a record, with the share of
        that stretch.
        """
        ...

    def book_on_air_each(self, node: Node, bookings: Sequence[tuple[Message, float]], share: float) -> None:
        """:meth:`book_on_air` of each ``(msg, elapsed_s)`` of ``bookings`` in turn, sent by ``node`` at ``share``."""
        ...

    def forwarded(self, msg: Message, node: Node, nxt: Node | None, extra_airtime_s: float = 0.0,
                  extra_retx: int = 0, partial: bool = False) -> None:
        """The last packet of ``msg`` has crossed ``node -> nxt``."""
        ...

    def delivered(self, msg: Message, extra: dict[Node, tuple[float, int, Node]] | None = None) -> None:
        """Every packet of ``msg`` reached its destination."""
        ...

    def drop_message(self, msg: Message, node: Node, reason: str) -> None:
        """Drop a message: its packets disappear from every queue and the log says why."""
        ...


class Engine(Protocol):
    """What the mesh calls of a transport engine (one per ``fidelity``)."""

    #: whether a message is present exactly where it is queued (no presence to prune on a topology change)
    presence_is_holder: bool
    #: whether a node at which a message is present always has data to send (the work-conserving
    #: scheduler then deals the band among the nodes where messages are present, not by queue content)
    backlog_is_presence: bool

    def sync(self, full: bool = True) -> None:
        """Bring the state to ``env.now`` before an outside change (commit the plan if ``full``)."""
        ...

    def changed(self) -> None:
        """After an outside change: re-plan or reschedule."""
        ...

    def absorbs(self, node: Node) -> bool:
        """Whether a message queued now at the back of ``node`` leaves the current plan valid."""
        ...

    @property
    def queues(self) -> Mapping[Node, Queue]:
        """Every node's queue (the engine owns them; the mesh reads and appends through :class:`Queue`)."""
        ...

    def open_queue(self, node: Node) -> None:
        """Give ``node`` an empty queue if it has none (a radio comes online)."""
        ...

    def abandon_head(self, node: Node) -> None:
        """``node``'s route changed: the attempt in progress is lost (its airtime booked, the head reset)."""
        ...


#: builds the engine of a mesh: ``factory(host) -> engine``
EngineFactory = Callable[[EngineHost], Engine]
