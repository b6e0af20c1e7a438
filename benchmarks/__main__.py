"""``python -m benchmarks [NAME ...] [-- ARGS]``: run all benchmarks, or the named ones."""

from __future__ import annotations

import sys

from benchmarks import discover, entry


def main(argv: list[str]) -> int:
    """Run the named benchmarks (all when none are named); arguments after ``--`` go to each."""
    names, extra = (argv[: argv.index("--")], argv[argv.index("--") + 1:]) if "--" in argv else (argv, [])
    found = discover()
    unknown = [n for n in names if n not in found]
    if unknown:
        sys.stderr.write(f"unknown benchmark(s): {', '.join(unknown)}; known: {', '.join(found)}\n")
        return 2
    code = 0
    for name in names or list(found):
        print(f"== {name}")
        code = max(code, entry(found[name])(extra))
    return code


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
