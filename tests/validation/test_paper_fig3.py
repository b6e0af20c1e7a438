"""Paper Fig. 3: number of hops and total distance for 1 kg of propellant, Isp 350 s, 3 kg robot."""

from __future__ import annotations

import math

import pytest

from spherex_des.physics.hop_budget import hop_budget, hops_real
from spherex_des.units import G0_MPS2


def test_moon_1_m_gives_546_hops() -> None:
    b = hop_budget(1.0, 1.62)
    assert b.hops == 546
    assert b.total_distance_m == 546.0
    assert b.delta_v_per_hop_mps == pytest.approx(2 * math.sqrt(1.62))
    assert b.apex_m == pytest.approx(0.25)


def test_moon_100_m_gives_about_55_hops() -> None:
    b = hop_budget(100.0, 1.62)
    assert hops_real(100.0, 1.62) == pytest.approx(54.67, abs=0.01)  # the paper rounds to 55
    assert b.hops == 54  # whole hops
    assert b.total_distance_m == pytest.approx(5400.0)
    assert abs(b.total_distance_m - 5500.0) / 5500.0 < 0.02


def test_mars_from_physics() -> None:
    assert hop_budget(1.0, 3.71).hops == 361  # paper: 359 m
    assert hop_budget(100.0, 3.71).total_distance_m == pytest.approx(3600.0)  # paper: 4,100 m


def test_total_distance_grows_as_sqrt_of_hop_distance_on_any_body() -> None:
    for g in (1.62, 3.71):
        ratio = 100.0 * hops_real(100.0, g) / (1.0 * hops_real(1.0, g))
        assert ratio == pytest.approx(10.0, rel=1e-12)
    # the paper's Mars pair (359 m, 4,100 m) has ratio 11.4: no single gravity gives both
    paper_ratio = 4100.0 / 359.0
    assert paper_ratio == pytest.approx(11.42, abs=0.01)


def test_gravity_implied_by_each_paper_mars_figure() -> None:
    dv = 350.0 * G0_MPS2 * math.log(1.5)
    g_1m = (dv / (2 * 359.0)) ** 2 / 1.0
    g_100m = (dv / (2 * 41.0)) ** 2 / 100.0
    assert g_1m == pytest.approx(3.76, abs=0.01)
    assert g_100m == pytest.approx(2.88, abs=0.01)


def test_total_delta_v_is_the_propellant_budget() -> None:
    dv = 350.0 * G0_MPS2 * math.log(1.5)
    for d in (1, 2, 5, 10, 20, 50, 100):
        b = hop_budget(float(d), 1.62)
        assert b.delta_v_total_mps <= dv
        assert dv - b.delta_v_total_mps < b.delta_v_per_hop_mps


def test_low_ceiling_costs_hops() -> None:
    free = hop_budget(7.0, 1.62)
    low = hop_budget(7.0, 1.62, ceiling_m=1.5, clearance_m=0.4)
    assert low.apex_m == pytest.approx(1.1)
    assert low.hops < free.hops
