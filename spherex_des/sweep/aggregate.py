"""Aggregation per parameter point: mean, standard deviation, 95 % interval, min and max.

The 95 % interval is Student's t interval of the mean, ``mean ± t(0.975, n-1) · s / sqrt(n)``
with ``s`` the sample standard deviation (``ddof=1``); it is left empty for a single run.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Any

from scipy import stats as scipy_stats

from spherex_des.sweep.flatten import flatten_metrics, numeric
from spherex_des.sweep.store import RunRow

STAT_NAMES = ("mean", "std", "ci95_lo", "ci95_hi", "min", "max")


@dataclass(frozen=True)
class Summary:
    """Statistics of one metric at one parameter point (None where undefined)."""

    n: int
    mean: float | None
    std: float | None
    ci95_lo: float | None
    ci95_hi: float | None
    min: float | None
    max: float | None

    @property
    def ci95_half_width(self) -> float | None:
        """Half the width of the 95 % interval."""
        if self.ci95_hi is None or self.mean is None:
            return None
        return self.ci95_hi - self.mean


def summarize(values: Iterable[float]) -> Summary:
    """Mean, sample standard deviation, Student-t 95 % interval, min and max of ``values``."""
    xs = [float(v) for v in values]
    n = len(xs)
    if n == 0:
        return Summary(0, None, None, None, None, None, None)
    mean = math.fsum(xs) / n
    if n == 1:
        return Summary(1, mean, None, None, None, xs[0], xs[0])
    std = math.sqrt(math.fsum((x - mean) ** 2 for x in xs) / (n - 1))
    half = float(scipy_stats.t.ppf(0.975, n - 1)) * std / math.sqrt(n)
    return Summary(n, mean, std, mean - half, mean + half, min(xs), max(xs))


def aggregate(rows: Sequence[RunRow], points: Sequence[dict[str, Any]], metrics: Sequence[str]) -> list[dict[str, Any]]:
    """One dict per parameter point: its parameters, run counts and the statistics of each metric.

    Columns: the parameter keys, ``point``, ``runs`` (stored), ``ok``, ``failed``, then for each
    metric ``<metric>_mean``, ``_std``, ``_ci95_lo``, ``_ci95_hi``, ``_min``, ``_max`` over its
    successful runs (a metric a run did not report, e.g. a latency with no messages, is skipped).
    """
    by_point: dict[int, list[RunRow]] = {}
    for row in rows:
        by_point.setdefault(row.point, []).append(row)
    table = []
    for p, point in enumerate(points):
        runs = by_point.get(p, [])
        ok = [flatten_metrics(r.metrics or {}) for r in runs if r.status == "ok"]
        entry: dict[str, Any] = {"point": p, **point, "runs": len(runs), "ok": len(ok), "failed": len(runs) - len(ok)}
        for metric in metrics:
            values = [v for v in (numeric(m.get(metric)) for m in ok) if v is not None]
            summary = summarize(values)
            for stat in STAT_NAMES:
                entry[f"{metric}_{stat}"] = getattr(summary, stat)
        table.append(entry)
    return table


def aggregate_columns(parameter_keys: Sequence[str], metrics: Sequence[str]) -> list[str]:
    """Column order of ``aggregate.csv``."""
    return ["point", *parameter_keys, "runs", "ok", "failed", *(f"{m}_{s}" for m in metrics for s in STAT_NAMES)]


def run_table(rows: Sequence[RunRow], metrics: Sequence[str]) -> list[dict[str, Any]]:
    """One dict per stored run: index, point, replication, seed, status, parameters, metrics, error."""
    out = []
    for row in rows:
        flat = flatten_metrics(row.metrics or {})
        entry: dict[str, Any] = {"run": row.index, "point": row.point, "replication": row.replication,
                                 "seed": row.seed, "status": row.status, **row.parameters}
        for metric in metrics:
            entry[metric] = flat.get(metric)
        entry["wall_time_s"] = row.wall_time_s
        entry["worker"] = row.worker
        entry["error"] = row.error
        out.append(entry)
    return out


def run_columns(parameter_keys: Sequence[str], metrics: Sequence[str]) -> list[str]:
    """Column order of ``runs.csv``."""
    return ["run", "point", "replication", "seed", "status", *parameter_keys, *metrics, "wall_time_s", "worker",
            "error"]
