"""Benchmarks, run with ``python -m benchmarks [NAME ...] [--rounds N]`` (or ``make bench``).

Speed is measured as ratios side by side in one run. ``--rounds N`` sets the rounds of the registered
cases that repeat (:func:`benchmarks.rounds.rounds`). A benchmark is one of:

- a case registered with :func:`case` in a module listed in :data:`MODULES`; it returns result rows
  (dicts) printed as JSON lines;
- a module listed in :data:`TEXT_CASES` with ``run() -> str`` (its report);
- a module ``bench_*.py`` with ``main(argv) -> int`` (exit code 1 when a target is missed).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

Row = dict[str, Any]

#: Modules whose registered cases ``python -m benchmarks`` knows.
MODULES: list[str] = ["benchmarks.transport", "benchmarks.ns_compare", "benchmarks.headline", "benchmarks.engine",
                      "benchmarks.missions", "benchmarks.scaling", "benchmarks.routing",
                      "benchmarks.channel"]

#: Modules with ``run() -> str``, by benchmark name.
TEXT_CASES: dict[str, str] = {"exploration": "benchmarks.exploration"}

#: Registered cases by name.
REGISTRY: dict[str, Callable[[], list[Row]]] = {}


def case(name: str) -> Callable[[Callable[[], list[Row]]], Callable[[], list[Row]]]:
    """Register a benchmark case under ``name``."""
    def register(fn: Callable[[], list[Row]]) -> Callable[[], list[Row]]:
        REGISTRY[name] = fn
        return fn
    return register
