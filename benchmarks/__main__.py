"""``python -m benchmarks [NAME ...] [--rounds N] [-- ARGS]``: run all benchmarks, or those whose name starts with NAME.

``--rounds N`` sets the rounds of the registered cases that repeat; ``ARGS`` after ``--`` go to the
``bench_*`` scripts.
"""

from __future__ import annotations

import importlib
import json
import pkgutil
import platform
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

from benchmarks import MODULES, REGISTRY, TEXT_CASES
from benchmarks.rounds import take_rounds_option

RESULTS = Path(__file__).parent / "results" / "latest.json"

#: Rows of the registered cases run so far (written to :data:`RESULTS` and tabulated at the end).
ROWS: list[dict[str, Any]] = []


def discover() -> dict[str, Callable[[list[str]], int]]:
    """Every benchmark by name, as a callable taking the extra arguments and returning an exit code."""
    for module in MODULES:
        importlib.import_module(module)
    found: dict[str, Callable[[list[str]], int]] = {}

    def registered(name: str) -> Callable[[list[str]], int]:
        def run(_: list[str]) -> int:
            for row in REGISTRY[name]():
                ROWS.append({"case": name, **row})
                print(json.dumps(ROWS[-1]), flush=True)
            return 0
        return run

    def text(module: str) -> Callable[[list[str]], int]:
        def run(_: list[str]) -> int:
            print(importlib.import_module(module).run(), flush=True)
            return 0
        return run

    def bench(module: str) -> Callable[[list[str]], int]:
        def run(argv: list[str]) -> int:
            code = importlib.import_module(module).main(argv)
            return int(code or 0)
        return run

    for name in REGISTRY:
        found[name] = registered(name)
    for name, module in TEXT_CASES.items():
        found[name] = text(module)
    for info in pkgutil.iter_modules([str(Path(__file__).parent)]):
        if info.name.startswith("bench_"):
            found[info.name.removeprefix("bench_")] = bench(f"benchmarks.{info.name}")
    return dict(sorted(found.items()))


def main(argv: list[str]) -> int:
    """Run the named benchmarks (all when none are named); arguments after ``--`` go to each."""
    names, extra = (argv[: argv.index("--")], argv[argv.index("--") + 1:]) if "--" in argv else (argv, [])
    try:
        names = take_rounds_option(names)
    except ValueError as exc:
        sys.stderr.write(f"{exc}\n")
        return 2
    found = discover()
    if names == ["--list"]:
        print("\n".join(found))
        return 0
    chosen = [n for n in found if not names or any(n.startswith(p) for p in names)]
    if not chosen:
        sys.stderr.write(f"no such benchmark: {' '.join(names)}; known: {', '.join(found)}\n")
        return 2
    print(json.dumps({"python": platform.python_version(), "machine": platform.machine()}))
    code = 0
    for name in chosen:
        print(f"== {name}", flush=True)
        code = max(code, found[name](extra))
    if ROWS:
        print(table(ROWS))
        RESULTS.parent.mkdir(exist_ok=True)
        RESULTS.write_text(json.dumps({"python": platform.python_version(), "rows": ROWS}, indent=1) + "\n",
                           encoding="utf-8")
        print(f"rows written to {RESULTS.relative_to(Path.cwd()) if RESULTS.is_relative_to(Path.cwd()) else RESULTS}")
    return code


def _short(value: Any) -> str:
    if isinstance(value, float):
        return f"{value:.4g}"
    return str(value)


def table(rows: list[dict[str, Any]]) -> str:
    """The rows as text: one line per row, the case name first, then ``key=value`` pairs."""
    lines = ["", "case".ljust(26) + "figures"]
    for row in rows:
        pairs = "  ".join(f"{k}={_short(v)}" for k, v in row.items() if k != "case" and not isinstance(v, list))
        lines.append(str(row["case"]).ljust(26) + pairs)
    return "\n".join(lines)


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
