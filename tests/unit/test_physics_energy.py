"""Energy maths and the ceiling profile sampler."""

from __future__ import annotations

import numpy as np
import pytest

from spherex_des.physics.ceiling import ceiling_profile, scatter_offset_m
from spherex_des.physics.energy import (
    activity_energy_wh,
    battery_capacity_wh,
    roll_duration_s,
    roll_energy_wh,
    time_to_empty_s,
)


def test_energy_closed_forms() -> None:
    assert battery_capacity_wh(0.2) == pytest.approx(100.0)
    assert activity_energy_wh(6.0, 20.0) == pytest.approx(6.0 * 20.0 / 3600.0)
    assert roll_duration_s(2.0, 0.05) == pytest.approx(40.0)
    assert roll_energy_wh(2.0, 0.05, 3.0) == pytest.approx(3.0 * 40.0 / 3600.0)
    assert time_to_empty_s(100.0, 0.5) == pytest.approx(720_000.0)
    assert time_to_empty_s(1.0, 0.0) == float("inf")


def test_ceiling_profile_reads_cells_along_the_segment() -> None:
    grid = np.full((10, 20), 5.0, dtype=np.float32)
    grid[:, 10] = 1.0  # a low lip across the tube at x in [1.0, 1.1)
    frac, h = ceiling_profile(grid, 0.1, (0.0, 0.0), (0.05, 0.5), (1.95, 0.5))
    assert frac[0] == 0.0 and frac[-1] == 1.0
    assert len(frac) == 20
    xs = 0.05 + frac * 1.9
    assert np.all((h == 1.0) == ((xs >= 1.0) & (xs < 1.1)))


def test_scatter_is_proportional_to_distance() -> None:
    rng = np.random.default_rng(3)
    offsets = np.array([scatter_offset_m(10.0, 0.02, rng) for _ in range(4000)])
    assert offsets.std(axis=0) == pytest.approx([0.2, 0.2], rel=0.05)
    assert scatter_offset_m(10.0, 0.0, np.random.default_rng(1)) == (0.0, 0.0)
