"""Exploration speed: paper_case1 wall time, and time per hop against tube length.

Run with ``python -m benchmarks exploration``.  Two figures:

1. ``paper_case1`` (800 x 5000 grid, 15 robots, 20 iterations): wall time of ``simulate()``,
   best of three runs.
2. Time per hop in a 50 m and a 500 m procedural tube at the same resolution (0.05 m), same
   team and iterations, measured side by side; the map is built before the clock starts.  Their
   ratio shows whether a hop (plan + flight + line-of-sight scan + frontier update) costs more
   on a longer map.
"""

from __future__ import annotations

import time

from spherex_des import load_scenario, simulate
from spherex_des.events import EventLog
from spherex_des.world import build_world

NAME = "exploration"

TUBE = ["cave.generator=lava_tube", "cave.width_m=40", "cave.resolution_m=0.05", "cave.entrance_xy_m=[8.0, 20.0]",
        "robots.count=10", "mission.max_iterations=12", "cave.bend_amplitude_m=6", "robots.vision_radius_m=4"]


def paper_case1_wall_s(repeats: int = 3) -> tuple[float, int]:
    """Best wall time of a full paper_case1 run, s, and its hop count."""
    s = load_scenario("paper_case1")
    best, hops = float("inf"), 0
    for _ in range(repeats):
        t0 = time.perf_counter()
        result = simulate(s)
        best = min(best, time.perf_counter() - t0)
        hops = result.metrics["hops"]
    return best, hops


def time_per_hop_s(length_m: float, seed: int = 1) -> tuple[float, int, int]:
    """Wall time per hop in a tube of ``length_m`` (map building excluded), s; hops; grid cells."""
    s = load_scenario("lunar_pit", [*TUBE, f"cave.length_m={length_m}"])
    log = EventLog()
    world = build_world(s, seed, log)
    t0 = time.perf_counter()
    world.env.run(until=world.mission.finished)
    wall = time.perf_counter() - t0
    hops = sum(1 for ev in log if ev.kind == "hop")
    rows, cols = world.cave.geometry.shape
    return wall / max(hops, 1), hops, rows * cols


def run() -> str:
    """Measure and return the report lines."""
    wall, hops = paper_case1_wall_s()
    lines = [f"paper_case1: {wall:.2f} s wall (best of 3), {hops} hops"]
    results = {}
    for length in (50.0, 500.0, 50.0, 500.0):  # interleaved, best of two each
        per, n, cells = time_per_hop_s(length)
        old = results.get(length)
        results[length] = (min(per, old[0]) if old else per, n, cells)
    for length, (per, n, cells) in results.items():
        lines.append(f"tube {length:5.0f} m: {cells:>9,d} cells, {n} hops, {per * 1e3:.2f} ms per hop")
    ratio = results[500.0][0] / results[50.0][0]
    lines.append(f"time per hop 500 m / 50 m: {ratio:.2f}")
    return "\n".join(lines)
