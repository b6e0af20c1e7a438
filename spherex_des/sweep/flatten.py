"""Dotted names for nested metrics (``latency_s.p95``)."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any


def flatten_metrics(metrics: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    """Flatten nested mappings into one level with dotted keys; lists and scalars are kept as they are."""
    out: dict[str, Any] = {}
    for key, value in metrics.items():
        name = f"{prefix}{key}"
        if isinstance(value, Mapping):
            out.update(flatten_metrics(value, name + "."))
        else:
            out[name] = value
    return out


def numeric(value: Any) -> float | None:
    """A metric value as a float, or None when it is missing or not a number (booleans count as 0/1)."""
    if isinstance(value, bool):
        return float(value)
    if isinstance(value, int | float):
        return float(value)
    return None
