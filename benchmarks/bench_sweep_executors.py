"""Sweep executors side by side: serial vs process pool vs Dask LocalCluster on paper_case1.

The full ``paper_case1`` (20 iterations) takes several seconds per run, so the sweep uses the
paper's grid and 15 robots with ``mission.max_iterations`` reduced (default 4, about a second per
run here) and 40 replications. Times include starting the pool or the cluster, as a user sees them.
The three stored results are checked to be identical (same seeds, same event-log hashes).
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import yaml

from spherex_des.sweep.dask_cluster import DaskExecutor
from spherex_des.sweep.executor import Executor
from spherex_des.sweep.process_pool import ProcessExecutor
from spherex_des.sweep.runner import run_sweep
from spherex_des.sweep.serial import SerialExecutor
from spherex_des.sweep.spec import SweepSpec, spec_from_data
from spherex_des.sweep.store import ResultStore


def bench_spec(runs: int, max_iterations: int, extra: dict[str, Any] | None = None) -> SweepSpec:
    """``runs`` replications of paper_case1 with ``max_iterations`` planner iterations (and ``extra`` keys)."""
    fixed = {"mission.max_iterations": max_iterations, **(extra or {})}
    return spec_from_data({"name": "bench", "scenario": "paper_case1", "parameters": {"robots.count": [15]},
                           "fixed": fixed, "replications": runs, "seed": 2026}, "bench_sweep_executors")


_ONE_RUN = ("import sys, time\nfrom spherex_des.scenario import load_scenario\n"
            "from spherex_des.simulation import Simulation\nsc = load_scenario('paper_case1', sys.argv[1:])\n"
            "t = time.perf_counter()\nSimulation(sc, 1).run()\nprint(time.perf_counter() - t)")


def workload_parallelism(overrides: list[str], workers: int) -> float:
    """Like :func:`available_parallelism`, with one run of the benchmarked scenario as the workload.

    Large grids are limited by memory bandwidth as much as by CPU: this is the speed-up any
    executor can reach for these runs on this machine at this moment.
    """
    cmd = [sys.executable, "-c", _ONE_RUN, *overrides]
    alone = float(subprocess.run(cmd, capture_output=True, text=True, check=True).stdout)
    procs = [subprocess.Popen(cmd, stdout=subprocess.PIPE, text=True) for _ in range(workers)]
    together = max(float(p.communicate()[0]) for p in procs)
    return workers * alone / together


def overhead_spec() -> SweepSpec:
    """8 runs of a few hundredths of a second: a sweep's time is then the executor's fixed cost."""
    return spec_from_data({"name": "overhead", "scenario": "paper_case1", "parameters": {"robots.count": [2, 3]},
                           "fixed": {"mission.max_iterations": 2, "cave.resolution_m": 0.1}, "replications": 4,
                           "seed": 1}, "bench_sweep_executors")


def _timed(spec: SweepSpec, executor: Executor, out: Path) -> tuple[float, list[tuple[Any, ...]], float]:
    t0 = time.perf_counter()
    report = run_sweep(spec, out, executor)
    elapsed = time.perf_counter() - t0
    assert report.all_ok, f"{executor.name}: {report.failed} runs failed"
    with ResultStore(out / "results.sqlite") as store:
        rows = store.rows()
    results = [(r.index, r.seed, (r.metrics or {}).get("event_log_sha256")) for r in rows]
    mean_run = sum(r.wall_time_s for r in rows) / len(rows)
    return elapsed, results, mean_run


_SPIN = ("import time\nt = time.perf_counter()\nx = 0\nfor i in range(8_000_000):\n    x += i\n"
         "print(time.perf_counter() - t)")


def available_parallelism(workers: int) -> float:
    """How many CPU-bound processes this machine runs at full speed right now (shared machines: < cores).

    ``workers`` copies of a pure-Python loop run at once; the result is ``workers * t_alone / t_together``.
    """
    alone = float(subprocess.run([sys.executable, "-c", _SPIN], capture_output=True, text=True, check=True).stdout)
    procs = [subprocess.Popen([sys.executable, "-c", _SPIN], stdout=subprocess.PIPE, text=True)
             for _ in range(workers)]
    together = max(float(p.communicate()[0]) for p in procs)
    return workers * alone / together


def main(argv: list[str]) -> int:
    """Run the benchmark and print wall times and ratios."""
    parser = argparse.ArgumentParser(prog="python -m benchmarks sweep_executors --")
    parser.add_argument("--runs", type=int, default=40)
    parser.add_argument("--max-iterations", type=int, default=4)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                        help="extra scenario override for every run, e.g. cave.resolution_m=0.05")
    parser.add_argument("--rounds", type=int, default=1,
                        help="repeat serial/process/dask in turn; the best time of each is compared")
    args = parser.parse_args(argv)
    extra = {}
    for text in args.overrides:
        key, _, value = text.partition("=")
        extra[key] = yaml.safe_load(value)
    spec = bench_spec(args.runs, args.max_iterations, extra)
    probe_overrides = list(spec.overrides_for({"robots.count": 15}))
    executors: list[Executor] = [SerialExecutor(), ProcessExecutor(args.workers),
                                 DaskExecutor(args.workers, label="bench")]
    times: dict[str, float] = {}
    reference = None
    print(f"{args.runs} runs of paper_case1 with {', '.join(probe_overrides)}, {args.workers} workers")
    print(f"before: load average {os.getloadavg()[0]:.2f}; pure-Python processes at full speed "
          f"{available_parallelism(args.workers):.2f} of {args.workers}; these runs at full speed "
          f"{workload_parallelism(probe_overrides, args.workers):.2f} of {args.workers}")
    with tempfile.TemporaryDirectory() as tmp:
        for round_ in range(args.rounds):
            for executor in executors:
                elapsed, results, mean_run = _timed(spec, executor, Path(tmp) / f"{executor.name}-{round_}")
                times[executor.name] = min(elapsed, times.get(executor.name, elapsed))
                if reference is None:
                    reference = results
                identical = results == reference
                print(f"round {round_ + 1} {executor.name:8s} {elapsed:7.1f} s  ({len(results)} runs, mean run "
                      f"{mean_run:.2f} s, results identical to serial: {identical})")
                if not identical:
                    return 1
        fixed = {e.name: _timed(overhead_spec(), e, Path(tmp) / f"{e.name}-overhead")[0] for e in executors}
    print("fixed cost (8 runs of ~0.02 s): " + ", ".join(f"{name} {t:.2f} s" for name, t in fixed.items()))
    print("best of " + ", ".join(f"{name} {t:.1f} s" for name, t in times.items()))
    print(f"after: load average {os.getloadavg()[0]:.2f}; pure-Python processes at full speed "
          f"{available_parallelism(args.workers):.2f} of {args.workers}; these runs at full speed "
          f"{workload_parallelism(probe_overrides, args.workers):.2f} of {args.workers}")
    speedup = times["serial"] / times["process"]
    dask_ratio = times["dask"] / times["process"]
    print(f"process speed-up over serial: {speedup:.2f}x (target >= 1.7x)")
    print(f"dask / process wall time:     {dask_ratio:.2f}x (target <= 1.3x)")
    return 0 if speedup >= 1.7 and dask_ratio <= 1.3 else 1
