"""A SimPy environment that counts the events it processes (the figure every run and benchmark reports)."""

from __future__ import annotations

from typing import Any

import simpy
from simpy.core import EmptySchedule, StopSimulation


class CountingEnvironment(simpy.Environment):
    """A ``simpy.Environment`` that counts the events it processes.

    Every call of :meth:`step` counts one, as does every step :meth:`run` takes (the last one too, which
    finds the schedule empty or processes the ``until`` event).  When ``run`` is given an event or nothing,
    it steps in a loop of its own that keeps the count in a local variable (added to
    :attr:`events_processed` when the loop ends, however it ends), so the count costs no extra call per
    event; with a time as ``until`` it is SimPy's own ``run``, counting through :meth:`step`.
    """

    def __init__(self, initial_time: float = 0.0) -> None:
        super().__init__(initial_time)
        self.events_processed = 0

    def step(self) -> None:
        """Process the next event (and count it)."""
        self.events_processed += 1
        super().step()

    def run(self, until: Any = None) -> Any:
        """Step until ``until`` (an event, a time, or ``None``: the end of the schedule), as ``simpy`` does."""
        if until is not None and not isinstance(until, simpy.Event):
            return super().run(until)
        if until is not None:
            if until.callbacks is None:  # processed already
                return until.value
            until.callbacks.append(StopSimulation.callback)
        step = super().step
        steps = 0
        try:
            while True:
                steps += 1
                step()
        except StopSimulation as stop:
            return stop.args[0]
        except EmptySchedule:
            if until is not None:
                raise RuntimeError(f'No scheduled events left but "until" event was not triggered: {until}'
                                   ) from None
        finally:
            self.events_processed += steps
        return None
