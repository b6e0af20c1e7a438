"""Report generation cost, step by step, on one short paper_case1 run (``python -m benchmarks.report_timing``).

Prints the wall time of the simulation itself next to the map replay and the figure rendering,
so the cost of ``run --plots`` can be read as a ratio of the run it reports on.
"""

from __future__ import annotations

import contextlib
import io
import tempfile
import time
from pathlib import Path

from spherex_des.cli import main


def bench() -> dict[str, float]:
    """Wall times, s: the run, reading + replaying the map, and the whole report."""
    from spherex_des.report.build import write_report
    from spherex_des.report.explored import ground_truth, replay_snapshots
    from spherex_des.report.rundata import load_run

    with tempfile.TemporaryDirectory() as tmp:
        run_dir = Path(tmp) / "run"
        t0 = time.perf_counter()
        with contextlib.redirect_stdout(io.StringIO()):
            main(["run", "paper_case1", "--set", "mission.max_iterations=5", "--out", str(run_dir), "--quiet"])
        t1 = time.perf_counter()
        run = load_run(run_dir)
        replay_snapshots(ground_truth(run.scenario), run.scenario, run.events, [run.events[-1].t])
        t2 = time.perf_counter()
        write_report(run_dir)
        t3 = time.perf_counter()
    return {"run_s": t1 - t0, "replay_s": t2 - t1, "report_s": t3 - t2}


if __name__ == "__main__":
    times = bench()
    for name, value in times.items():
        print(f"{name:10s} {value:8.3f} s   {value / times['run_s']:6.2f} x run")
