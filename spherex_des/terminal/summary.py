"""The end-of-run summary table."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from rich.table import Table


def _fmt(value: Any, unit: str = "", digits: int = 2) -> str:
    if value is None:
        return "—"
    if isinstance(value, float):
        text = f"{value:,.{digits}f}"
    else:
        text = f"{value:,}" if isinstance(value, int) else str(value)
    return f"{text} {unit}".strip()


def summary_table(metrics: dict[str, Any], run_dir: Path | None) -> Table:
    """Headline metrics of a run as a rich table."""
    lat = metrics.get("latency_s") or {}
    title = f"{metrics.get('scenario')} (seed {metrics.get('seed')})"
    if metrics.get("partial"):
        title += " — PARTIAL (interrupted)"
    table = Table(title=title, show_header=False, title_style="bold")
    table.add_column("metric", style="bold")
    table.add_column("value", justify="right")
    rows = [
        ("stop reason", _fmt(metrics.get("stop_reason"))),
        ("mission time", _fmt(metrics.get("sim_time_s", 0.0) / 3600.0, "h")),
        ("explored", f"{_fmt(100 * metrics.get('coverage_fraction', 0.0), '%', 1)} "
                     f"({_fmt(metrics.get('explored_area_m2'), 'm²', 1)})"),
        ("deepest point", _fmt(metrics.get("max_depth_m"), "m", 1)),
        ("hops", _fmt(metrics.get("hops"))),
        ("propellant used", _fmt(metrics.get("propellant_used_kg"), "kg", 3)),
        ("energy used", _fmt(metrics.get("energy_used_wh"), "Wh", 1)),
        ("messages delivered", f"{_fmt(metrics.get('messages_delivered'))} / {_fmt(metrics.get('messages_sent'))}"
                               f" ({_fmt(metrics.get('messages_in_flight'))} in flight, "
                               f"{_fmt(metrics.get('messages_dropped'))} dropped)"),
        ("latency p50 / p95 / max", " / ".join(_fmt(lat.get(k), "s", 0) for k in ("p50", "p95", "max"))),
        ("robots lost", f"{_fmt(metrics.get('robots_lost'))} of {_fmt(metrics.get('robots'))}"),
        ("mirrors deployed", _fmt(metrics.get("mirrors_deployed"))),
        ("events processed", _fmt(metrics.get("events_processed"))),
        ("wall time", _fmt(metrics.get("wall_time_s"), "s", 2)),
    ]
    if run_dir is not None:
        rows.append(("run directory", str(run_dir)))
    for name, value in rows:
        table.add_row(name, value)
    return table
