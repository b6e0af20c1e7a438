"""How many rounds a case runs, and the median and spread of what it measured (pure helpers)."""

from __future__ import annotations

import os
import statistics
from collections.abc import Sequence

#: Environment variable holding the rounds (``python -m benchmarks --rounds N`` sets it).
ROUNDS_ENV = "SPHEREX_BENCH_REPEATS"


def rounds(default: int) -> int:
    """The rounds asked for with ``--rounds`` (or :data:`ROUNDS_ENV`), else ``default``; at least 1."""
    value = os.environ.get(ROUNDS_ENV, "")
    return max(1, int(value)) if value.strip() else max(1, default)


def summarize(name: str, values: Sequence[float]) -> dict[str, float]:
    """``{name}_median`` and ``{name}_spread`` (max / min) of ``values``.

    Raises
    ------
    ValueError
        If ``values`` is empty or holds a value that is not positive (a spread needs a positive minimum).
    """
    if not values:
        raise ValueError(f"no values for {name}")
    low, high = min(values), max(values)
    if low <= 0.0:
        raise ValueError(f"{name}: the spread max/min needs positive values, got {low}")
    return {f"{name}_median": statistics.median(values), f"{name}_spread": high / low}


def take_rounds_option(argv: list[str]) -> list[str]:
    """Remove ``--rounds N`` (or ``--rounds=N``) from ``argv``, setting :data:`ROUNDS_ENV`; return the rest.

    Raises
    ------
    ValueError
        If the value is missing or not a positive integer.
    """
    rest: list[str] = []
    it = iter(argv)
    for arg in it:
        if arg == "--rounds" or arg.startswith("--rounds="):
            value = arg.partition("=")[2] if "=" in arg else next(it, "")
            if not value.isdigit() or int(value) < 1:
                raise ValueError(f"--rounds needs a positive integer, got {value!r}")
            os.environ[ROUNDS_ENV] = value
        else:
            rest.append(arg)
    return rest
