"""Regression guard on the headline speed ratios (ratios measured side by side, never absolute times).

Fails when ``burst`` loses more than the baseline's ``margin`` (a factor) of its speed-up over
``packet``, or when our cost per SimPy event (in the engine-only robot-cycle workload, and in a small
whole mission) grows by more than that factor relative to a bare SimPy loop.  The margin is wide
because the machines that run the suite are shared and noisy; a real regression (a re-plan per
packet, an O(n^2) pass) moves these ratios by far more.
"""

from __future__ import annotations

import pytest

from benchmarks.headline import headline, load_baseline


@pytest.mark.bench
def test_headline_ratios_hold_against_the_baseline() -> None:
    base = load_baseline()
    margin = float(base["margin"])
    now = headline(3)
    assert now["max_delivery_diff_s"] < 1e-9   # the two fidelities deliver at the same instants
    assert now["burst_vs_packet"] > base["burst_vs_packet"] / margin, now
    assert now["engine_vs_simpy"] < base["engine_vs_simpy"] * margin, now
    assert now["mission_vs_simpy"] < base["mission_vs_simpy"] * margin, now
