"""``python -m benchmarks.plot_scaling [RESULTS.json]``: log-log plot of the ``scaling`` rows (docs/scaling.png)."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

OUT = Path(__file__).resolve().parents[1] / "docs" / "scaling.png"


def main(argv: list[str]) -> int:
    """Read the rows, draw wall time and peak RSS against robots and tube length, write the PNG."""
    path = Path(argv[0]) if argv else Path(__file__).with_name("results") / "latest.json"
    rows = [r for r in json.loads(path.read_text(encoding="utf-8"))["rows"] if r["case"] == "scaling"]
    fig, axes = plt.subplots(1, 2, figsize=(9, 3.6))
    for ax, axis, key, label in ((axes[0], "robots", "robots", "robots (1 km tube)"),
                                 (axes[1], "length", "length_m", "tube length, m (10 robots)")):
        pts = sorted((r[key], r["wall_s"], r["peak_rss_mib"]) for r in rows if r["axis"] == axis)
        xs = [p[0] for p in pts]
        ax.loglog(xs, [p[1] for p in pts], "o-", label="wall time, s")
        ax.loglog(xs, [p[2] for p in pts], "s--", label="peak RSS, MiB")
        ax.set_xlabel(label)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend()
    fig.suptitle("deep_tube, 2 iterations, no mirrors or faults")
    fig.tight_layout()
    fig.savefig(OUT, dpi=100)
    print(f"wrote {OUT}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
