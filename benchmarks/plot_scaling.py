"""``python -m benchmarks.plot_scaling [RESULTS.json]``: log-log plot of the ``scaling`` rows (docs/scaling.png).

Left: against the team size, the CPU time per SimPy event (the code before beside it when the rows have it,
and the 2x bound over the 10-robot cost), the wall time and the peak RSS; a point run with overrides of its own
(the 1,000-robot one, cut short) says so under the axis.  Right: against the tube length
(10 robots), the wall time and the peak RSS.  A point whose code before ran only a cut of it
(``cut_overrides``) says so too: its grey point is the cut's.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

OUT = Path(__file__).resolve().parents[1] / "docs" / "scaling.png"


def main(argv: list[str]) -> int:
    """Read the rows, draw the two panels, write the PNG."""
    path = Path(argv[0]) if argv else Path(__file__).with_name("results") / "latest.json"
    rows = [r for r in json.loads(path.read_text(encoding="utf-8"))["rows"] if r["case"] == "scaling"]
    team = sorted((r for r in rows if r["axis"] == "robots"), key=lambda r: r["robots"])
    if not team:
        sys.stderr.write(f"{path}: no scaling rows on the robots axis\n")
        return 2
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    ax = axes[0]
    xs = [r["robots"] for r in team]
    ax.loglog(xs, [r["cpu_us_per_event"] for r in team], "o-", label="CPU per SimPy event, us")
    if all("old_cpu_us_per_event" in r for r in team):
        ax.loglog(xs, [r["old_cpu_us_per_event"] for r in team], "o:", color="grey",
                  label="CPU per event, us (code before)")
    ax.loglog(xs, [2.0 * team[0]["cpu_us_per_event"]] * len(xs), "k--", lw=0.8, label="2x the 10-robot cost")
    ax.loglog(xs, [r["wall_s"] for r in team], "^-", label="wall time, s")
    ax.loglog(xs, [r["peak_rss_mib"] for r in team], "s--", label="peak RSS, MiB")
    cut = [f"{r['robots']:,} robots: {r['iterations']} iteration(s), {', '.join(r['overrides'])}"
           for r in team if r.get("overrides")]
    cut += [f"{r['robots']:,} robots, code before: {', '.join(r['cut_overrides'])}"
            for r in team if r.get("cut_overrides") and "old_cpu_us_per_event" in r]
    ax.set_xlabel("robots (1 km tube)" + "".join(f"\n{c}" for c in cut), fontsize=8)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7)
    ax = axes[1]
    length = sorted((r["length_m"], r["wall_s"], r["peak_rss_mib"]) for r in rows if r["axis"] == "length")
    if length:
        ax.loglog([p[0] for p in length], [p[1] for p in length], "^-", label="wall time, s")
        ax.loglog([p[0] for p in length], [p[2] for p in length], "s--", label="peak RSS, MiB")
    ax.set_xlabel("tube length, m (10 robots)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7)
    its = sorted({r["iterations"] for r in team}, reverse=True)
    fig.suptitle(f"deep_tube, {' or '.join(map(str, its))} iteration(s), no mirrors or faults")
    fig.tight_layout()
    fig.savefig(OUT, dpi=100)
    print(f"wrote {OUT}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
