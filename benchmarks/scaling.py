"""Growth of the time per SimPy event, wall time and peak memory with the team size (``deep_tube`` shrunk).

Each point is ``deep_tube`` on a 1 km tube with ``mission.max_iterations=2`` (1,000 robots: 1 iteration, cut at
``THOUSAND_DURATION_S`` of mission time, just after the iteration's end: every robot's turn, but not the upload of
the data still queued, whose drain takes far more CPU than the iteration), no faults, no mirrors, one run in a
fresh interpreter (its own peak RSS).  The cost per
event is the run's CPU time over its SimPy events (CPU, not wall: the machine is shared); the ratio is that
cost over the 10-robot point's.  The tube length axis (10 robots, 0.5 / 1 / 5 km) follows.

Environment:

- ``SPHEREX_BENCH_SCALING=quick``: 10 and 50 robots only (and the length axis).
- ``SPHEREX_BENCH_SCALING_OLD=DIR``: a checkout of the code before (``git worktree add DIR main``); every
  robots point then runs both, old and new alternating (the order swapped each round), and the row gives the
  old figures beside the new and the old CPU time over the new.  A point with a cut for the code before (the
  1,000-robot one: ``THOUSAND_OLD_DURATION_S``, the mission time the code before could run) runs both sides at
  that cut as well, compares their event logs there, and gives the before/after figures of the cut (``cut_*``
  and ``old_*``), besides the new code's whole run.
- ``SPHEREX_BENCH_SCALING_ROBOTS=10,50,200``: those points only.
- ``--rounds N`` (``python -m benchmarks scaling --rounds N``): rounds per point (default 1; the 1,000-robot
  point runs once); the row gives medians.
"""

from __future__ import annotations

import json
import os
import statistics
import subprocess
import sys
from pathlib import Path

from benchmarks import Row, case
from benchmarks.rounds import rounds

SCENARIO = str(Path(__file__).with_name("scenarios") / "deep_tube.yaml")
COMMON = ["faults=[]", "relays.enabled=false"]
NEW = Path(__file__).resolve().parents[1]
#: Mission time the 1,000-robot point is cut at, s (``None``: run to the mission's end).  Its one iteration (every
#: robot's turn: 325 hops and 672 turns without one) ends between 12,000 and 12,600 s; then the mission waits for
#: the data still queued, and from about 29,400 s that drain costs more CPU per 600 s than the whole iteration did.
THOUSAND_DURATION_S: float | None = 12600.0
#: Mission time the code before ran the 1,000-robot point to, s: robots hop one at a time (a hop and a 30 s scan
#: each), so that is the start of the iteration (every robot's first scan queued at once, all 1,000 radios on the
#: mesh, no hop yet); its whole iteration did not end in 16 min of CPU.
THOUSAND_OLD_DURATION_S = 600.0
#: robots, the mission iterations, the most rounds of each point (1,000 robots: minutes per run), its own
#: overrides and those of the cut both sides run when the code before is compared (empty: the point itself)
SIZES: tuple[tuple[int, int, int, tuple[str, ...], tuple[str, ...]], ...] = (
    (10, 2, 99, (), ()), (50, 2, 99, (), ()), (200, 2, 99, (), ()),
    (1000, 1, 1, () if THOUSAND_DURATION_S is None else (f"mission.duration_s={THOUSAND_DURATION_S}",),
     (f"mission.duration_s={THOUSAND_OLD_DURATION_S}",)))
QUICK_SIZES = SIZES[:2]

CHILD = """
import json, resource, sys, time
import spherex_des
from spherex_des import load_scenario
from spherex_des.simulation import Simulation
s = load_scenario(sys.argv[1], sys.argv[2:])
t0, c0 = time.perf_counter(), time.process_time()
m = Simulation(s).run().metrics
wall, cpu = time.perf_counter() - t0, time.process_time() - c0
print(json.dumps({"wall_s": wall, "cpu_s": cpu, "events": m["events_processed"], "hops": m["hops"],
                  "peak_rss_mib": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0,
                  "source": spherex_des.__file__, "sha": m["event_log_sha256"]}))
"""


def point(overrides: list[str], tree: Path = NEW) -> Row:
    """One run in a child interpreter on the code of ``tree``: wall and CPU time, events, hops, peak RSS."""
    env = {**os.environ, "PYTHONPATH": str(tree)}
    out = subprocess.run([sys.executable, "-c", CHILD, SCENARIO, *COMMON, *overrides], check=True,
                         capture_output=True, text=True, cwd=tree, env=env)
    row: Row = json.loads(out.stdout.strip().splitlines()[-1])
    if not Path(str(row.pop("source"))).resolve().is_relative_to(tree.resolve()):
        raise RuntimeError(f"the child did not run the code of {tree}")
    return row


def _median(runs: list[Row], key: str) -> float:
    return float(statistics.median(float(r[key]) for r in runs))


def robots_point(robots: int, iterations: int, old: Path | None, most_rounds: int = 99,
                 extra: tuple[str, ...] = (), cut: tuple[str, ...] = ()) -> Row:
    """The point of ``robots`` robots: medians over the rounds, old and new alternating when ``old`` is given.

    With ``cut`` and ``old``, the comparison is made at the cut (both sides run it, alternating), and the new
    code's own run of the point is made once more beside it.
    """
    overrides = [f"robots.count={robots}", "cave.length_m=1000", f"mission.max_iterations={iterations}", *extra]
    compared = [*overrides, *cut] if cut and old is not None else overrides
    sides: dict[str, list[Row]] = {"new": [], "old": []}
    for r in range(min(rounds(1), most_rounds)):
        order = ["new"] if old is None else (["old", "new"] if r % 2 == 0 else ["new", "old"])
        for side in order:
            sides[side].append(point(compared, NEW if side == "new" else old or NEW))
    cut_runs: list[Row] = []
    if compared is not overrides:
        cut_runs, sides["new"] = sides["new"], [point(overrides, NEW)]
    new = sides["new"]
    row: Row = {"axis": "robots", "robots": robots, "length_m": 1000.0, "iterations": iterations,
                "overrides": list(extra), "rounds": len(new), "wall_s": _median(new, "wall_s"),
                "cpu_s": _median(new, "cpu_s"),
                "events": new[0]["events"], "hops": new[0]["hops"], "peak_rss_mib": _median(new, "peak_rss_mib")}
    row["cpu_us_per_event"] = 1e6 * row["cpu_s"] / row["events"]
    if sides["old"]:
        was = sides["old"]
        same = cut_runs or new
        if was[0]["sha"] != same[0]["sha"]:
            raise AssertionError(f"{robots} robots: the old and the new code wrote different event logs")
        if cut_runs:
            row.update({"cut_overrides": list(cut), "cut_wall_s": _median(cut_runs, "wall_s"),
                        "cut_cpu_s": _median(cut_runs, "cpu_s"), "cut_events": cut_runs[0]["events"],
                        "cut_hops": cut_runs[0]["hops"], "cut_peak_rss_mib": _median(cut_runs, "peak_rss_mib"),
                        "old_events": was[0]["events"]})
        row.update({"old_wall_s": _median(was, "wall_s"), "old_cpu_s": _median(was, "cpu_s"),
                    "old_peak_rss_mib": _median(was, "peak_rss_mib"),
                    "old_cpu_us_per_event": 1e6 * _median(was, "cpu_s") / was[0]["events"],
                    "old_over_new_cpu": statistics.median(o["cpu_s"] / n["cpu_s"] for o, n in zip(was, same,
                                                                                                   strict=True))})
    return row


@case("scaling")
def scaling() -> list[Row]:
    """Robots 10 / 50 / 200 / 1,000 on a 1 km tube (cost per event and its ratio to 10 robots); tube 0.5 / 1 / 5 km."""
    quick = os.environ.get("SPHEREX_BENCH_SCALING") == "quick"
    old_dir = os.environ.get("SPHEREX_BENCH_SCALING_OLD", "").strip()
    old = Path(old_dir) if old_dir else None
    only = os.environ.get("SPHEREX_BENCH_SCALING_ROBOTS", "").strip()
    sizes = [size for size in (QUICK_SIZES if quick else SIZES) if not only or str(size[0]) in only.split(",")]
    rows = []
    for n, it, most, extra, cut in sizes:
        rows.append(robots_point(n, it, old, most, extra, cut))
        print(json.dumps({"point": rows[-1]}), file=sys.stderr, flush=True)   # a long run shows its progress
    base = rows[0]["cpu_us_per_event"]
    for row in rows:
        row["cost_ratio_to_10"] = row["cpu_us_per_event"] / base
        if "old_cpu_us_per_event" in row:
            row["old_cost_ratio_to_10"] = row["old_cpu_us_per_event"] / rows[0]["old_cpu_us_per_event"]
    for length in (500.0, 1000.0, 5000.0):
        rows.append({"axis": "length", "robots": 10, "length_m": length,
                     **point(["robots.count=10", f"cave.length_m={length}", "mission.max_iterations=2"])})
        rows[-1].pop("sha")
    return rows
