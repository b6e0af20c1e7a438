"""Sun elevation schedule and the lit/dark changes of the entrance mirror."""

from __future__ import annotations

import math

import pytest

from spherex_des.relays.sun import elevation_deg, lit_changes, min_elevation_deg

RAMP = [(0.0, 40.0), (100.0, 60.0), (200.0, 40.0)]


def test_pit_geometry_sets_the_lowest_lighting_sun() -> None:
    # rim 40 m above the floor, skylight radius 30 m, mirror 0.3 m up: atan(39.7 / 30)
    assert min_elevation_deg(40.0, 30.0, 0.3) == pytest.approx(math.degrees(math.atan(39.7 / 30.0)))
    assert min_elevation_deg(40.0, 30.0, 0.3) == pytest.approx(52.92, abs=0.01)
    assert min_elevation_deg(0.0, 30.0) == 0.0


def test_piecewise_linear_elevation() -> None:
    assert elevation_deg(RAMP, 0.0) == 40.0
    assert elevation_deg(RAMP, 25.0) == pytest.approx(45.0)
    assert elevation_deg(RAMP, 150.0) == pytest.approx(50.0)
    assert elevation_deg(RAMP, 1e6) == 40.0  # held after the last point
    assert elevation_deg([(0.0, 12.0)], 5e5) == 12.0


def test_lit_changes_are_exact_crossings() -> None:
    assert lit_changes(RAMP, 50.0, 1000.0) == [(0.0, False), (50.0, True), (150.0, False)]
    assert lit_changes(RAMP, 30.0, 1000.0) == [(0.0, True)]
    assert lit_changes(RAMP, 70.0, 1000.0) == [(0.0, False)]
    assert lit_changes(RAMP, 50.0, 120.0) == [(0.0, False), (50.0, True)]


def test_periodic_schedule_repeats() -> None:
    changes = lit_changes(RAMP, 50.0, 700.0, period_s=300.0)
    assert changes == [(0.0, False), (50.0, True), (150.0, False), (350.0, True), (450.0, False),
                       (650.0, True)]
    assert elevation_deg(RAMP, 325.0, 300.0) == pytest.approx(45.0)
    # between the last point (200 s, 40 deg) and the next period's first (300 s, 40 deg)
    assert elevation_deg(RAMP, 250.0, 300.0) == pytest.approx(40.0)
