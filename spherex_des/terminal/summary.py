"""The end-of-run summary table."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from rich.table import Table

from spherex_des.terminal.percent import percent_text


def _fmt(value: Any, unit: str = "", digits: int = 2) -> str:
    if value is None:
        return "—"
    if isinstance(value, float):
        text = f"{value:,.{digits}f}"
    else:
        text = f"{value:,}" if isinstance(value, int) else str(value)
    return f"{text} {unit}".strip()


def _hours(seconds: Any) -> str:
    return "—" if seconds is None else _fmt(float(seconds) / 3600.0, "h")


def duration_text(seconds: Any) -> str:
    """A duration as a reader takes it in: whole seconds under an hour, hours (two decimals) from one hour on."""
    if seconds is None:
        return "—"
    value = float(seconds)
    return _fmt(value, "s", 0) if abs(value) < 3600.0 else _fmt(value / 3600.0, "h")


def delivered_text(metrics: dict[str, Any]) -> str:
    """The delivered fraction as shown beside every latency: ``26/119 delivered (21.8 %)``."""
    frac = metrics.get("delivered_fraction")
    pct = "—" if frac is None else f"{percent_text(float(frac))} %"
    return f"{_fmt(metrics.get('messages_delivered'))}/{_fmt(metrics.get('messages_sent'))} delivered ({pct})"


def latency_text(metrics: dict[str, Any]) -> str:
    """``latency_s`` (delivered messages only) with the delivered fraction beside it."""
    lat = metrics.get("latency_s") or {}
    figures = " / ".join(duration_text(lat.get(k)) for k in ("p50", "p95", "max"))
    return f"{figures}  [{delivered_text(metrics)}]"


def latency_all_text(metrics: dict[str, Any]) -> str:
    """``latency_all_s`` (every message, undelivered censored at the end): a hidden figure reads ``> lower bound``."""
    exact = metrics.get("latency_all_s") or {}
    lower = metrics.get("latency_all_lower_bound_s") or {}
    cells = []
    for k in ("p50", "p95", "max"):
        if exact.get(k) is not None or lower.get(k) is None:
            cells.append(duration_text(exact.get(k)))
        else:
            cells.append(f"> {duration_text(lower.get(k))}")
    return " / ".join(cells)


def recovery_text(metrics: dict[str, Any]) -> str:
    """The ``recovery`` block in words: no cut-off, never reconnected, or reconnected after how long."""
    rec = metrics.get("recovery") or {}
    if not rec.get("cut_offs"):
        return "no fault cut the team off"
    cut = duration_text(rec.get("cut_off_s"))
    count = int(rec["cut_offs"])
    if count == 1:
        if not rec.get("reconnected"):
            return f"cut off at {cut}, never reconnected"
        return f"cut off at {cut}, reconnected after {duration_text(rec.get('time_s'))}"
    # several cut-offs: the first one's time and the outcome of them all, never one paired with another's
    if not rec.get("reconnected"):
        return f"{count} cut-offs, the first at {cut}; not every one reconnected (one was open at the end)"
    longest = duration_text(rec.get("time_s"))
    return f"{count} cut-offs, the first at {cut}; each reconnected, the longest after {longest}"


def summary_table(metrics: dict[str, Any], run_dir: Path | None) -> Table:
    """Headline metrics of a run as a rich table."""
    title = f"{metrics.get('scenario')} (seed {metrics.get('seed')})"
    if metrics.get("partial"):
        title += " — PARTIAL (interrupted)"
    table = Table(title=title, show_header=False, title_style="bold")
    table.add_column("metric", style="bold")
    table.add_column("value", justify="right")
    rows = [
        ("stop reason", _fmt(metrics.get("stop_reason"))),
        ("mission time", _fmt(metrics.get("sim_time_s", 0.0) / 3600.0, "h")),
        ("exploration / drain end", f"{_hours(metrics.get('exploration_end_s'))} / "
                                    f"{_hours(metrics.get('drain_end_s'))}"),
        ("explored", f"{percent_text(float(metrics.get('coverage_fraction') or 0.0))} % "
                     f"({_fmt(metrics.get('explored_area_m2'), 'm²', 1)})"),
        ("deepest point", _fmt(metrics.get("max_depth_m"), "m", 1)),
        ("hops", _fmt(metrics.get("hops"))),
        ("propellant used", _fmt(metrics.get("propellant_used_kg"), "kg", 3)),
        ("energy used", _fmt(metrics.get("energy_used_wh"), "Wh", 1)),
        ("messages delivered", f"{_fmt(metrics.get('messages_delivered'))} / {_fmt(metrics.get('messages_sent'))}"
                               f" ({_fmt(metrics.get('messages_in_flight'))} in flight, "
                               f"{_fmt(metrics.get('messages_dropped'))} dropped)"),
        ("latency p50 / p95 / max", latency_text(metrics)),
        ("  all messages", latency_all_text(metrics)),
        ("robots lost", f"{_fmt(metrics.get('robots_lost'))} of {_fmt(metrics.get('robots'))}"),
        ("recovery", recovery_text(metrics)),
        ("mirrors deployed", _fmt(metrics.get("mirrors_deployed"))),
        *((("relay bases", f"{_fmt(metrics.get('bases_laid'))} ({_fmt(metrics.get('cable_length_m'), 'm', 1)} of "
                           f"cable, {_fmt(metrics.get('messages_cabled'))} messages down it)"),)
          if metrics.get("bases_laid") else ()),
        ("events processed", _fmt(metrics.get("events_processed"))),
        ("wall time", _fmt(metrics.get("wall_time_s"), "s", 2)),
    ]
    if run_dir is not None:
        rows.append(("run directory", str(run_dir)))
    for name, value in rows:
        table.add_row(name, value)
    return table
