"""Regression guard on the headline speed ratios (ratios measured side by side, never absolute times).

The guard (marker ``bench``, run alone after the other tests) fails when a ratio is worse than its baseline in
``benchmarks/baseline.json`` by more than that ratio's margin: ``burst`` losing its speed-up over ``packet``,
our cost per SimPy event growing against a bare SimPy loop (the engine-only workload, the run's observers, a
small whole mission), ``burst`` costing more against ``message`` on ``paper_case1``, or the cost per event
growing with the team (40 robots over 10).  The margins are wide because the machines that run the suite are
shared and noisy; a real regression (a re-plan per packet, an O(n^2) pass) moves these ratios by far more.

The comparison itself is tested here without timing anything: a slowed-down row fails, the baseline's row
passes, each way of being better is honoured.
"""

from __future__ import annotations

import copy
from typing import Any

import pytest

from benchmarks.headline import GUARDED, guard_failures, headline, load_baseline


def _row_at_baseline(base: dict[str, Any]) -> dict[str, float]:
    return {name: float(entry["baseline"]) for name, entry in base["ratios"].items()}


def test_the_baseline_holds_every_guarded_ratio_with_a_margin_and_a_direction() -> None:
    base = load_baseline()
    assert tuple(base["ratios"]) == GUARDED
    for name, entry in base["ratios"].items():
        assert entry["baseline"] > 0 and entry["margin"] >= 1.0, name
        assert entry["better"] in ("higher", "lower"), name
    assert base["ratios"]["burst_vs_packet"]["better"] == "higher"


def test_the_baselines_own_figures_pass_the_guard() -> None:
    base = load_baseline()
    assert guard_failures(_row_at_baseline(base), base) == []


@pytest.mark.parametrize("name", GUARDED)
def test_a_ratio_slowed_past_its_margin_fails_and_one_within_it_passes(name: str) -> None:
    base = load_baseline()
    entry = base["ratios"][name]

    def slower(factor: float) -> float:   # a speed-up that shrinks, or a cost ratio that grows, by factor
        return float(entry["baseline"] / factor if entry["better"] == "higher" else entry["baseline"] * factor)

    row = _row_at_baseline(base)
    row[name] = slower(entry["margin"] * 1.01)
    failures = guard_failures(row, base)
    assert len(failures) == 1 and failures[0].startswith(f"{name} = "), failures
    row[name] = slower(entry["margin"] * 0.99)
    assert guard_failures(row, base) == []


def test_a_ratio_better_than_its_baseline_by_any_factor_passes() -> None:
    base = load_baseline()
    row = _row_at_baseline(base)
    for name, entry in base["ratios"].items():
        row[name] = entry["baseline"] * (100.0 if entry["better"] == "higher" else 0.01)
    assert guard_failures(row, base) == []


def test_a_missing_ratio_or_a_bad_entry_is_an_error_not_a_pass() -> None:
    base = load_baseline()
    row = _row_at_baseline(base)
    del row["observers_vs_simpy"]
    with pytest.raises(KeyError, match="observers_vs_simpy"):
        guard_failures(row, base)
    bad = copy.deepcopy(base)
    bad["ratios"]["engine_vs_simpy"]["better"] = "faster"
    with pytest.raises(ValueError, match="engine_vs_simpy"):
        guard_failures(_row_at_baseline(base), bad)
    bad = copy.deepcopy(base)
    bad["ratios"]["engine_vs_simpy"]["margin"] = 0.5
    with pytest.raises(ValueError, match="margin"):
        guard_failures(_row_at_baseline(base), bad)


@pytest.mark.bench
def test_headline_ratios_hold_against_the_baseline() -> None:
    base = load_baseline()
    now = headline(3)
    assert now["max_delivery_diff_s"] < 1e-9   # the two fidelities deliver at the same instants
    assert guard_failures(now, base) == [], now
