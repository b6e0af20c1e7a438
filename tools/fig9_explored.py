"""Fig. 9 analogue: explored fraction (mean and standard deviation over seeds) against team size.

Runs the bundled ``paper_case1`` scenario (Case I, 20 iterations) for 1..N robots and several
seeds and prints a Markdown table::

    python tools/fig9_explored.py --seeds 10 --max-robots 20

Only ``robots.count`` is changed; every other key is the scenario's.
"""

from __future__ import annotations

import argparse
import statistics
import time

from spherex_des import load_scenario, simulate


def table(seeds: int, max_robots: int) -> str:
    """Run the grid of runs and return the Markdown table."""
    lines = ["| robots | explored mean (%) | std (%) | min (%) | max (%) | deepest mean (m) |",
             "|---:|---:|---:|---:|---:|---:|"]
    for n in range(1, max_robots + 1):
        s = load_scenario("paper_case1", [f"robots.count={n}"])
        cov, depth = [], []
        for seed in range(seeds):
            m = simulate(s, seed).metrics
            cov.append(100.0 * m["coverage_fraction"])
            depth.append(m["max_depth_m"])
        sd = statistics.stdev(cov) if len(cov) > 1 else 0.0
        lines.append(f"| {n} | {statistics.fmean(cov):.1f} | {sd:.1f} | {min(cov):.1f} | {max(cov):.1f} "
                     f"| {statistics.fmean(depth):.1f} |")
    return "\n".join(lines)


def main() -> None:
    """Command-line entry point."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=10, help="seeds per team size (0..seeds-1)")
    ap.add_argument("--max-robots", type=int, default=20, help="largest team")
    args = ap.parse_args()
    t0 = time.perf_counter()
    print(table(args.seeds, args.max_robots))
    print(f"\n({args.seeds} seeds x {args.max_robots} team sizes in {time.perf_counter() - t0:.0f} s)")


if __name__ == "__main__":
    main()
