"""The run's observers fused: the ``events.jsonl`` hasher, the invariant monitor and the metrics tally in one call.

A :class:`~spherex_des.simulation.Simulation` subscribes one :class:`RunObservers` to its event log instead of
the three observers: one call per record instead of three, and the work each of them does for the commonest
records (``hop``, ``scan``, ``plan``: appending to the hasher's batch, the two sign checks, the tally's row and
fold) done in that call.  The three objects keep their state and their API (``Simulation.hasher``,
``.invariants``, ``.tally``); subscribing them one by one, in this order, is the reference, and
``tests/unit/test_run_observers.py`` compares the two (the same hash, metrics, rows, monitor state and errors).
"""

from __future__ import annotations

from typing import Final

from spherex_des.events import JSONL_BATCH, Event, JsonlHasher
from spherex_des.invariants import WATCHED_KINDS, InvariantMonitor
from spherex_des.metrics import END_KINDS, MetricsObserver

#: Kinds the invariant monitor has checks or bookkeeping of its own for, besides ``hop`` and ``roll`` (which
#: it checks only once a robot is stuck): for every other kind, while no robot is lost or stuck, all it does
#: is the two sign checks.
_OWN_CHECKS: Final[frozenset[str]] = WATCHED_KINDS - {"hop", "roll"}


class RunObservers:
    """One observer doing what ``hasher``, ``invariants`` and ``tally`` do for each record, in that order.

    Parameters
    ----------
    hasher : JsonlHasher
        The run's ``events.jsonl`` hasher (its batch and sinks).
    invariants : InvariantMonitor
        The run's invariant monitor.
    tally : MetricsObserver
        The run's metrics tally and time series.

    Raises
    ------
    TypeError
        If one of them is not of exactly that class: the call does their work itself, so a subclass that
        changes it would be passed by.
    """

    def __init__(self, hasher: JsonlHasher, invariants: InvariantMonitor, tally: MetricsObserver) -> None:
        for given, cls in ((hasher, JsonlHasher), (invariants, InvariantMonitor), (tally, MetricsObserver)):
            if type(given) is not cls:
                raise TypeError(f"RunObservers takes a {cls.__name__} itself, not a {type(given).__name__}")
        self.hasher = hasher
        self.invariants = invariants
        self.tally = tally

    def __call__(self, ev: Event) -> None:
        # the hasher: JsonlBatch.__call__
        hasher = self.hasher
        pending = hasher._pending
        if len(pending) >= JSONL_BATCH:
            hasher.flush()
            pending = hasher._pending
        pending.append(ev)
        # the invariant monitor: its whole call only where it does more than the sign checks
        kind = ev.kind
        monitor = self.invariants
        if kind in _OWN_CHECKS or monitor.lost or monitor.stuck:
            monitor(ev)
        else:
            fields = ev.fields
            value = fields.get("propellant_left_kg")
            if value is not None and value < 0.0:
                monitor(ev)   # raises the monitor's own error
            value = fields.get("energy_left_wh")
            if value is not None and value < 0.0:
                monitor(ev)
        # the metrics tally: MetricsObserver.__call__
        observer = self.tally
        tally = observer.tally
        t = ev.t
        open_t = observer._open_t
        if t != open_t and open_t is not None:
            observer._flush()   # the open row is final
        changed = tally.add(ev)
        observer.sim_time_s = t
        if kind in END_KINDS:
            observer.end(ev)
        if changed:
            observer._open_t = t
