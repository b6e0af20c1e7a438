"""Soak run: millions of SimPy events with the event log streamed to disk; memory and clock checks.

Steps the run's environment itself (as ``env.run`` would), reading the resident set size from
``/proc/self/status`` every ``--sample`` events, and prints the RSS growth per 10^6 events over the
second half of the run (the first half fills the caches and the allocator's pools)::

    python tools/soak.py --events 1000000 --out runs/soak
    python tools/soak.py --workload hopping --events 10000000 --trace 1000000 --out runs/soak-hopping

Workloads (:data:`WORKLOADS`):

- ``explore`` (the default): ``paper_case1`` at packet fidelity with 5 robots, as many iterations as the
  events asked for; the team maps the 50 m cave and stops hopping when no safe hop is left, so most of a
  long run is the transport draining the scans.
- ``hopping``: ``paper_case2`` (the swarm) at packet fidelity with 5 robots and an upload return after
  every iteration (``planner.swarm_return=schedule``): the group flies out over the map it knows, scans,
  flies back within reach of the base and uploads, iteration after iteration, over a bounded map, until the
  iteration limit; the hops never stop.

``--trace N`` also traces the Python allocations (:mod:`tracemalloc`, one frame per allocation: numpy's
arrays are traced too) and takes a snapshot every ``N`` events; each interval's line of
``trace`` gives the traced total and the allocation sites that grew most since the snapshot before, and
``trace_second_half`` those that grew from the first snapshot at or past half the events asked for to the
last.  Tracing slows the
run by about 2x and its own bookkeeping is in the RSS (not in the traced figures).

Every event is written to ``OUT/events.jsonl`` as it happens (nothing is kept in memory) and the run
invariants are checked on every event.  The last line is a JSON summary.
"""

from __future__ import annotations

import argparse
import json
import time
import tracemalloc
from pathlib import Path
from typing import Any

from spherex_des import load_scenario
from spherex_des.events import Event, EventLog
from spherex_des.invariants import InvariantMonitor
from spherex_des.metrics import MetricsObserver
from spherex_des.world import build_world

#: Overrides that make a paper_case1 run of about 10^6 events (packet-level transport).
SOAK_SET = ("cave.resolution_m=0.05", "robots.count=5", "comms.fidelity=packet")

#: ``paper_case2`` (swarm) overrides of the ``hopping`` workload: the upload return after every iteration.
HOPPING_SET = ("cave.resolution_m=0.05", "robots.count=5", "comms.fidelity=packet",
               "planner.swarm_return=schedule", "planner.upload_every_iterations=1",
               "mission.duration_s=1000000000")

#: Iterations per 10^6 SimPy events of each workload, measured (the iteration limit is set from it).
ITERATIONS_PER_1E6_EVENTS = {"explore": 7, "hopping": 14}

#: Workload name -> (scenario, overrides).
WORKLOADS: dict[str, tuple[str, tuple[str, ...]]] = {"explore": ("paper_case1", SOAK_SET),
                                                     "hopping": ("paper_case2", HOPPING_SET)}

#: Allocation sites listed per snapshot.
TOP_SITES = 8


def rss_kib() -> int:
    """Resident set size of this process, KiB (``VmRSS`` in ``/proc/self/status``)."""
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1])
    return 0


def top_growth(new: tracemalloc.Snapshot, old: tracemalloc.Snapshot, top: int = TOP_SITES) -> list[dict[str, Any]]:
    """The ``top`` allocation sites (file:line) whose traced size grew most from ``old`` to ``new``.

    Returns
    -------
    list of dict
        ``site``, ``grew_kib`` (KiB, negative when it shrank), ``size_kib`` (KiB in ``new``) and ``count``
        (blocks in ``new``), largest growth first.
    """
    stats = new.compare_to(old, "lineno")
    stats.sort(key=lambda s: s.size_diff, reverse=True)
    return [{"site": f"{s.traceback[0].filename.rsplit('site-packages/', 1)[-1]}:{s.traceback[0].lineno}",
             "grew_kib": round(s.size_diff / 1024, 1), "size_kib": round(s.size / 1024, 1), "count": s.count}
            for s in stats[:top]]


def soak(events: int, out: Path, sample: int = 50_000, seed: int = 1, workload: str = "explore",
         trace_every: int = 0) -> dict[str, Any]:
    """Run until the mission ends with enough iterations for ``events`` SimPy events; return the figures.

    Parameters
    ----------
    events : int
        SimPy events to aim for (the iteration limit is set from :data:`ITERATIONS_PER_1E6_EVENTS`).
    out : Path
        Folder for ``events.jsonl``.
    sample : int
        RSS sampling interval, events.
    seed : int
        Run seed.
    workload : str
        A key of :data:`WORKLOADS`.
    trace_every : int
        Events between :mod:`tracemalloc` snapshots; 0: no tracing.
    """
    if workload not in WORKLOADS:
        raise ValueError(f"unknown workload {workload!r}; one of {sorted(WORKLOADS)}")
    name, overrides = WORKLOADS[workload]
    iterations = max(2, int(ITERATIONS_PER_1E6_EVENTS[workload] * events / 1_000_000) + 1)
    scenario = load_scenario(name, [*overrides, f"mission.max_iterations={iterations}"])
    out.mkdir(parents=True, exist_ok=True)
    log = EventLog(keep=False)
    monitor = InvariantMonitor()
    tally = MetricsObserver(row_sink=lambda row: None)
    log.subscribe(monitor)
    log.subscribe(tally)
    hops = [0]

    def count_hops(ev: Event) -> None:
        if ev.kind == "hop":
            hops[0] += 1

    log.subscribe(count_hops)
    if trace_every:
        tracemalloc.start(1)
    last: tuple[int, tracemalloc.Snapshot] | None = None
    half: tuple[int, tracemalloc.Snapshot] | None = None
    trace: list[dict[str, Any]] = []
    t0 = time.perf_counter()
    with (out / "events.jsonl").open("w", encoding="utf-8") as fh:
        def write(ev: Event) -> None:
            fh.write(ev.to_json() + "\n")
        log.subscribe(write)
        world = build_world(scenario, seed, log)
        env = world.env
        samples: list[tuple[int, int, int]] = [(0, rss_kib(), 0)]
        while not world.mission.finished.triggered:
            env.step()
            n = env.events_processed
            if n % sample == 0:
                samples.append((n, rss_kib(), hops[0]))
            if trace_every and n % trace_every == 0:
                snap = tracemalloc.take_snapshot()
                traced, _ = tracemalloc.get_traced_memory()
                entry: dict[str, Any] = {"events": n, "hops": hops[0], "traced_kib": traced // 1024,
                                         "rss_kib": rss_kib()}
                if last is not None:
                    entry["grew"] = top_growth(snap, last[1])
                trace.append(entry)
                last = (n, snap)   # only this one and the half-way one are kept (a snapshot holds every trace)
                if half is None and n >= events // 2:
                    half = last
        samples.append((env.events_processed, rss_kib(), hops[0]))
    n = env.events_processed
    warm = next((s for s in samples if s[0] >= n // 2), samples[0])
    growth = (samples[-1][1] - warm[1]) / max(1, n - warm[0]) * 1e6
    metrics = tally.metrics({"events_processed": n})
    monitor.check_end(metrics)
    figures: dict[str, Any] = {
        "workload": workload, "scenario": name, "overrides": [*overrides, f"mission.max_iterations={iterations}"],
        "events_processed": n, "event_records": sum(1 for _ in (out / "events.jsonl").open()),
        "events_file_bytes": (out / "events.jsonl").stat().st_size, "sim_time_s": env.now,
        "rss_start_kib": warm[1], "rss_end_kib": samples[-1][1], "rss_peak_kib": max(s[1] for s in samples),
        "rss_growth_kib_per_1e6_events": growth,
        "hops_second_half": samples[-1][2] - warm[2], "wall_time_s": time.perf_counter() - t0,
        "stop_reason": metrics["stop_reason"], "hops": metrics["hops"],
        "rss_curve_kib": [s for s in samples if s[0] % (10 * sample) == 0 or s is samples[-1]]}
    if last is not None:
        start = half or last
        traced_start = sum(st.size for st in start[1].statistics("filename"))
        traced_last = sum(st.size for st in last[1].statistics("filename"))
        figures["trace"] = trace
        figures["trace_second_half"] = {
            "from_events": start[0], "to_events": last[0],
            "traced_growth_kib_per_1e6_events": (traced_last - traced_start) / 1024 / max(1, last[0] - start[0]) * 1e6,
            "grew": top_growth(last[1], start[1])}
    if trace_every:
        tracemalloc.stop()
    return figures


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--events", type=int, default=1_000_000, help="SimPy events to aim for")
    parser.add_argument("--out", type=Path, required=True, help="folder for events.jsonl")
    parser.add_argument("--sample", type=int, default=50_000, help="RSS sampling interval, events")
    parser.add_argument("--workload", choices=sorted(WORKLOADS), default="explore",
                        help="explore: paper_case1 until no safe hop is left; hopping: the swarm's upload returns")
    parser.add_argument("--trace", type=int, default=0, metavar="N",
                        help="tracemalloc snapshot every N events (0: no tracing)")
    args = parser.parse_args()
    if args.events < 1 or args.sample < 1 or args.trace < 0:
        parser.error("--events and --sample must be positive, --trace at least 0")
    print(json.dumps(soak(args.events, args.out, args.sample, workload=args.workload, trace_every=args.trace)))


if __name__ == "__main__":
    main()
