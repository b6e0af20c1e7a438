"""``report.html``: one self-contained page (images embedded as data URIs, no external file)."""

from __future__ import annotations

import base64
from collections.abc import Sequence
from html import escape
from pathlib import Path
from typing import Any

from spherex_des.report.rundata import RunData
from spherex_des.sweep.flatten import flatten_metrics
from spherex_des.terminal.percent import percent_text
from spherex_des.terminal.summary import delivered_text, latency_all_text, recovery_text

_CSS = """
body{font-family:system-ui,sans-serif;margin:2em auto;max-width:1150px;color:#222}
h1{font-size:1.5em}h2{font-size:1.2em;border-bottom:1px solid #ccc;padding-bottom:.2em;margin-top:1.6em}
table{border-collapse:collapse}td,th{padding:.2em .8em;border-bottom:1px solid #eee;text-align:left}
td.num{text-align:right;font-variant-numeric:tabular-nums}
pre{background:#f6f6f6;padding:1em;overflow:auto;font-size:.85em}
img{max-width:100%;border:1px solid #ddd;margin:.5em 0}.partial{color:#b00;font-weight:bold}
"""


def _fmt(value: Any) -> str:
    if isinstance(value, float):
        return f"{value:,.6g}"
    if isinstance(value, int) and not isinstance(value, bool):
        return f"{value:,}"
    return "—" if value is None else str(value)


def headline(m: dict[str, Any]) -> list[tuple[str, str]]:
    """The figures a mission planner reads first, formatted with units."""
    lat = m.get("latency_s") or {}

    def num(value: Any, unit: str, digits: int = 1) -> str:
        return "—" if value is None else f"{float(value):,.{digits}f} {unit}"

    return [
        ("mission time", num(m.get("sim_time_s"), "s", 0)),
        ("explored floor", f"{percent_text(float(m.get('coverage_fraction') or 0.0))} % "
                           f"({num(m.get('explored_area_m2'), 'm²')})"),
        ("deepest point", num(m.get("max_depth_m"), "m")),
        ("hops", _fmt(m.get("hops"))),
        ("propellant used", num(m.get("propellant_used_kg"), "kg", 3)),
        ("energy used", num(m.get("energy_used_wh"), "Wh")),
        ("messages delivered / sent", f"{_fmt(m.get('messages_delivered'))} / {_fmt(m.get('messages_sent'))}"),
        ("latency p50 / p95 / max (delivered only)",
         " / ".join(num(lat.get(k), "s", 0) for k in ("p50", "p95", "max")) + f"  [{delivered_text(m)}]"),
        ("latency over every message (undelivered censored)", latency_all_text(m)),
        ("exploration / drain end", " / ".join(num(m.get(k), "s", 0) for k in ("exploration_end_s", "drain_end_s"))),
        ("recovery", recovery_text(m)),
        ("robots lost", f"{_fmt(m.get('robots_lost'))} of {_fmt(m.get('robots'))}"),
        ("mirrors deployed", _fmt(m.get("mirrors_deployed"))),
        ("relay bases laid / cable", f"{_fmt(m.get('bases_laid'))} / {num(m.get('cable_length_m'), 'm')}"),
    ]


def data_uri(image: Path) -> str:
    """A PNG or GIF file as a ``data:image/...;base64,...`` URI."""
    mime = "image/gif" if image.suffix.lower() == ".gif" else "image/png"
    return f"data:{mime};base64," + base64.b64encode(image.read_bytes()).decode("ascii")


def render_html(run: RunData, images: Sequence[tuple[str, Path]], faults: Sequence[tuple[float, str, str]]) -> str:
    """The report page of a run: headline metrics, stop and fault reasons, pictures, resolved YAML."""
    m = run.metrics
    parts = [
        "<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'>",
        f"<title>{escape(run.label)} — spherex-des report</title><style>{_CSS}</style></head><body>",
        f"<h1>{escape(run.scenario.name)} (seed {run.seed})</h1>",
        f"<p>{escape(run.scenario.description)}</p>",
    ]
    if run.partial:
        parts.append("<p class='partial'>PARTIAL run: interrupted before its end; figures cover the run so far.</p>")
    parts.append(f"<p><b>Stop reason:</b> {escape(str(m.get('stop_reason', '')))}</p>")
    parts.append("<h2>Headline</h2><table>")
    for name, text in headline(m):
        parts.append(f"<tr><th>{escape(name)}</th><td class='num'>{escape(text)}</td></tr>")
    parts.append("</table>")
    parts.append("<h2>All metrics</h2><table>")
    for key, value in flatten_metrics(m).items():
        cls = " class='num'" if isinstance(value, int | float) and not isinstance(value, bool) else ""
        parts.append(f"<tr><th>{escape(key)}</th><td{cls}>{escape(_fmt(value))}</td></tr>")
    parts.append("</table>")
    parts.append("<h2>Faults and stop reasons</h2>")
    if faults:
        parts.append("<table><tr><th>t (s)</th><th>who</th><th>what</th></tr>")
        for t, who, what in faults:
            parts.append(f"<tr><td class='num'>{t:,.1f}</td><td>{escape(who)}</td><td>{escape(what)}</td></tr>")
        parts.append("</table>")
    else:
        parts.append("<p>none</p>")
    parts.append("<h2>Pictures</h2>")
    for caption, png in images:
        parts.append(f"<figure><img alt='{escape(caption)}' src='{data_uri(png)}'>"
                     f"<figcaption>{escape(caption)}</figcaption></figure>")
    parts.append("<h2>Scenario (resolved)</h2>")
    parts.append(f"<pre>{escape(run.scenario_yaml)}</pre>")
    parts.append("</body></html>\n")
    return "\n".join(parts)
