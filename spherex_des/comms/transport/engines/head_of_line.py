"""The head of a node's queue: the attempt in progress, and what happens to it when the route changes.

Every engine whose queues keep a head transmission (``work_left`` bits left of an attempt started at
``mark_s``) loses that attempt when the node's next hop changes or disappears: the airtime spent on it
so far is booked to the head's message and the head starts afresh.  The mesh asks for this through
:meth:`Engine.abandon_head <spherex_des.comms.transport.api.Engine.abandon_head>`; the engines do it here.
"""

from __future__ import annotations

from collections.abc import Hashable
from typing import Protocol

from spherex_des.comms.transport.api import EngineHost, Queue

Node = Hashable

__all__ = ["HeadQueue", "abandon_head"]


class HeadQueue(Queue, Protocol):
    """A node's queue with the state of its head transmission (what the engines keep)."""

    @property
    def work_left(self) -> float | None: ...

    @property
    def mark_s(self) -> float: ...

    def head(self) -> tuple[int, int, float]: ...

    def reset_head(self) -> None: ...


def abandon_head(host: EngineHost, node: Node, queue: HeadQueue, share: float = 0.0,
                 on_air_since_s: float | None = None) -> None:
    """Abandon the attempt in progress at ``node`` (its route changed): book its airtime so far (s), reset the head.

    The time since ``on_air_since_s`` (s; default ``mark_s``), sent at ``share``, is booked on the air
    (:meth:`~spherex_des.comms.transport.api.EngineHost.book_on_air`).
    """
    if queue.work_left is None:
        return
    if queue:
        msg = host.messages.get(queue.head()[0])
        if msg is not None:   # (its message may have finished at this instant: nothing left to book)
            now = host.env.now
            msg.airtime_s[node] = msg.airtime_s.get(node, 0.0) + max(0.0, now - queue.mark_s)
            since = queue.mark_s if on_air_since_s is None else on_air_since_s
            host.book_on_air(msg, node, now - since, share)
    queue.reset_head()
