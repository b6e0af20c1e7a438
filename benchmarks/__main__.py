"""Run the registered benchmarks and print one JSON line per result row."""

from __future__ import annotations

import argparse
import importlib
import json
import platform
import sys

from benchmarks import MODULES, REGISTRY


def main(argv: list[str] | None = None) -> int:
    """Run the named cases (all when none are named)."""
    parser = argparse.ArgumentParser(prog="python -m benchmarks")
    parser.add_argument("names", nargs="*", help="cases to run (default: all); a prefix selects a group")
    parser.add_argument("--list", action="store_true", help="list the cases")
    args = parser.parse_args(argv)
    for module in MODULES:
        importlib.import_module(module)
    if args.list:
        print("\n".join(sorted(REGISTRY)))
        return 0
    chosen = [n for n in sorted(REGISTRY) if not args.names or any(n.startswith(p) for p in args.names)]
    if not chosen:
        print(f"no such benchmark: {' '.join(args.names)}", file=sys.stderr)
        return 2
    print(json.dumps({"python": platform.python_version(), "machine": platform.machine()}))
    for name in chosen:
        for row in REGISTRY[name]():
            print(json.dumps({"case": name, **row}), flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
