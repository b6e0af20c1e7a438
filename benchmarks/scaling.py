"""Growth of wall time and peak memory with the team size and the tube length (``deep_tube`` shrunk).

Each point runs in a fresh interpreter (its own peak RSS), one round per point: the figures are for the
growth order (slopes on a log-log plot), not for a target.  ``SPHEREX_BENCH_SCALING=quick`` runs the
smaller points only.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

from benchmarks import Row, case

SCENARIO = str(Path(__file__).with_name("scenarios") / "deep_tube.yaml")
COMMON = ["mission.max_iterations=2", "faults=[]", "relays.enabled=false"]

CHILD = """
import json, resource, sys, time
from spherex_des import load_scenario
from spherex_des.simulation import Simulation
s = load_scenario(sys.argv[1], sys.argv[2:])
t0 = time.perf_counter()
m = Simulation(s).run().metrics
print(json.dumps({"wall_s": time.perf_counter() - t0, "events": m["events_processed"], "hops": m["hops"],
                  "peak_rss_mib": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0}))
"""


def point(overrides: list[str]) -> Row:
    """One run in a child interpreter: wall time, events, hops and peak RSS."""
    out = subprocess.run([sys.executable, "-c", CHILD, SCENARIO, *COMMON, *overrides], check=True,
                         capture_output=True, text=True)
    row: Row = json.loads(out.stdout.strip().splitlines()[-1])
    return row


@case("scaling")
def scaling() -> list[Row]:
    """Robots 10 / 50 (/ 200) on a 1 km tube; tube 0.5 / 1 / 5 km with 10 robots."""
    quick = os.environ.get("SPHEREX_BENCH_SCALING") == "quick"
    rows: list[Row] = []
    for robots in (10, 50) if quick else (10, 50, 200):
        rows.append({"axis": "robots", "robots": robots, "length_m": 1000.0,
                     **point([f"robots.count={robots}", "cave.length_m=1000"])})
    for length in (500.0, 1000.0, 5000.0):
        rows.append({"axis": "length", "robots": 10, "length_m": length,
                     **point(["robots.count=10", f"cave.length_m={length}"])})
    return rows
