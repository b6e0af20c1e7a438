"""Soak run: at least 10^6 SimPy events with the event log streamed to disk; memory and clock checks.

Steps the run's environment itself (as ``env.run`` would), reading the resident set size from
``/proc/self/status`` every ``--sample`` events, and prints the RSS growth per 10^6 events over the
second half of the run (the first half fills the caches and the allocator's pools)::

    python tools/soak.py --events 1000000 --out runs/soak

Every event is written to ``OUT/events.jsonl`` as it happens (nothing is kept in memory) and the run
invariants are checked on every event.  The last line is a JSON summary.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path
from typing import Any

from spherex_des import load_scenario
from spherex_des.events import Event, EventLog
from spherex_des.invariants import InvariantMonitor
from spherex_des.metrics import MetricsObserver
from spherex_des.world import build_world

#: Overrides that make a paper_case1 run of about 10^6 events (packet-level transport).
SOAK_SET = ("cave.resolution_m=0.05", "robots.count=5", "comms.fidelity=packet")


def rss_kib() -> int:
    """Resident set size of this process, KiB (``VmRSS`` in ``/proc/self/status``)."""
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1])
    return 0


def soak(events: int, out: Path, sample: int = 50_000, seed: int = 1) -> dict[str, Any]:
    """Run until the mission ends with enough iterations for ``events`` SimPy events; return the figures."""
    iterations = max(2, int(7 * events / 1_000_000) + 1)   # about 165,000 events an iteration
    scenario = load_scenario("paper_case1", [*SOAK_SET, f"mission.max_iterations={iterations}"])
    out.mkdir(parents=True, exist_ok=True)
    log = EventLog(keep=False)
    monitor = InvariantMonitor()
    tally = MetricsObserver(row_sink=lambda row: None)
    log.subscribe(monitor)
    log.subscribe(tally)
    t0 = time.perf_counter()
    with (out / "events.jsonl").open("w", encoding="utf-8") as fh:
        def write(ev: Event) -> None:
            fh.write(ev.to_json() + "\n")
        log.subscribe(write)
        world = build_world(scenario, seed, log)
        env = world.env
        samples: list[tuple[int, int]] = [(0, rss_kib())]
        while not world.mission.finished.triggered:
            env.step()
            if env.events_processed % sample == 0:
                samples.append((env.events_processed, rss_kib()))
        samples.append((env.events_processed, rss_kib()))
    n = env.events_processed
    warm = next((s for s in samples if s[0] >= n // 2), samples[0])
    growth = (samples[-1][1] - warm[1]) / max(1, n - warm[0]) * 1e6
    metrics = tally.metrics({"events_processed": n})
    monitor.check_end(metrics)
    return {"events_processed": n, "event_records": sum(1 for _ in (out / "events.jsonl").open()),
            "events_file_bytes": (out / "events.jsonl").stat().st_size, "sim_time_s": env.now,
            "rss_start_kib": warm[1], "rss_end_kib": samples[-1][1], "rss_peak_kib": max(s[1] for s in samples),
            "rss_growth_kib_per_1e6_events": growth, "wall_time_s": time.perf_counter() - t0,
            "stop_reason": metrics["stop_reason"], "hops": metrics["hops"],
            "rss_curve_kib": [s for s in samples if s[0] % (10 * sample) == 0 or s is samples[-1]]}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--events", type=int, default=1_000_000, help="SimPy events to aim for")
    parser.add_argument("--out", type=Path, required=True, help="folder for events.jsonl")
    parser.add_argument("--sample", type=int, default=50_000, help="RSS sampling interval, events")
    args = parser.parse_args()
    print(json.dumps(soak(args.events, args.out, args.sample)))


if __name__ == "__main__":
    main()
