"""``python -m benchmarks [NAME ...]``: run the registered benchmark cases and print their figures.

A case is a module in this package with a ``NAME`` string and a ``run() -> str`` function that
returns its report; list it in :data:`CASES`.
"""

from __future__ import annotations

import importlib
import sys

#: Benchmark modules, by case name.
CASES: dict[str, str] = {
    "exploration": "benchmarks.exploration",
}


def main(argv: list[str]) -> int:
    """Run the named cases (all when none are named)."""
    names = argv or list(CASES)
    unknown = [n for n in names if n not in CASES]
    if unknown:
        print(f"unknown benchmark(s): {', '.join(unknown)}; known: {', '.join(CASES)}", file=sys.stderr)
        return 2
    for name in names:
        module = importlib.import_module(CASES[name])
        print(f"== {name}")
        print(module.run())
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
