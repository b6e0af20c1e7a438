"""Benchmarks, run with ``python -m benchmarks [NAME ...]`` (or ``make bench``).

Each benchmark module registers its cases with :func:`case`; list the module in :data:`MODULES`.
A case returns a list of result rows (dicts); ratios are measured side by side in one run.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

Row = dict[str, Any]

#: Modules whose cases ``python -m benchmarks`` knows.
MODULES: list[str] = ["benchmarks.transport"]

#: Registered cases by name.
REGISTRY: dict[str, Callable[[], list[Row]]] = {}


def case(name: str) -> Callable[[Callable[[], list[Row]]], Callable[[], list[Row]]]:
    """Register a benchmark case under ``name``."""
    def register(fn: Callable[[], list[Row]]) -> Callable[[], list[Row]]:
        REGISTRY[name] = fn
        return fn
    return register
