"""One level of ``engine.observers`` for counting instructions with valgrind, the timed region only.

Usage::

    valgrind --tool=callgrind --collect-atstart=no --toggle-collect=functools_reduce \\
        python -m benchmarks.observers_callgrind LEVEL

``LEVEL`` is ``bare`` (the bare SimPy loop of as many events) or one of
:data:`benchmarks.engine.OBSERVER_LEVELS`.  What :func:`benchmarks.engine.observed_cycles` times (``env.run()``,
then the run hasher's digest and the tally's last row) is called inside ``functools.reduce``, which nothing
else in the workload calls, so that ``--toggle-collect`` counts those calls and nothing else: no start-up, no
imports, no building of the scenario.  The ``summary`` line of the callgrind output is the count.  Instruction
counts do not depend on the load of the machine, where wall times move by 10-20 % a round.
"""

from __future__ import annotations

import functools
import sys
from collections.abc import Callable
from typing import Any

import simpy

from benchmarks import engine
from benchmarks.headline import bare_simpy_per_event_s
from spherex_des.counting_env import CountingEnvironment
from spherex_des.events import JsonlHasher
from spherex_des.metrics import MetricsObserver

#: SimPy events of the workload (10 robots, 400 turns), for the bare loop.
EVENTS = 24_031


def counted(cls: type, name: str) -> None:
    """Make ``cls.name`` run inside ``functools.reduce`` (the call callgrind collects in)."""
    method: Callable[..., Any] = getattr(cls, name)

    def inside(self: Any, *args: Any, **kwargs: Any) -> Any:
        return functools.reduce(lambda _a, _b: method(self, *args, **kwargs), (0, 0))

    setattr(cls, name, inside)


def main(level: str) -> None:
    """Run ``level`` once with its timed calls counted; print what it ran."""
    if level == "bare":
        counted(simpy.Environment, "run")
        print(bare_simpy_per_event_s(EVENTS))
        return
    counted(CountingEnvironment, "run")
    counted(JsonlHasher, "hexdigest")
    counted(MetricsObserver, "finish")
    print(engine.observed_cycles(10, 400, level))


if __name__ == "__main__":
    main(sys.argv[1])
