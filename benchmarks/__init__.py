"""Benchmarks: every module here named ``bench_*.py`` is one benchmark with ``main(argv) -> int``.

Run them all with ``python -m benchmarks`` (``make bench``) or some with
``python -m benchmarks sweep_executors``. Each prints ratios measured side by side in one run.
"""

from __future__ import annotations

import importlib
import pkgutil
from collections.abc import Callable
from types import ModuleType

PREFIX = "bench_"


def discover() -> dict[str, ModuleType]:
    """Benchmark name (module name without ``bench_``) -> module, sorted by name."""
    found = {}
    for info in sorted(pkgutil.iter_modules(__path__), key=lambda m: m.name):
        if info.name.startswith(PREFIX):
            found[info.name[len(PREFIX):]] = importlib.import_module(f"{__name__}.{info.name}")
    return found


def entry(module: ModuleType) -> Callable[[list[str]], int]:
    """The ``main`` function of a benchmark module."""
    main: Callable[[list[str]], int] = module.main
    return main
