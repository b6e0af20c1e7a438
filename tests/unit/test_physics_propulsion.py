"""Rocket equation, equal-hop counts, hovering and short flights."""

from __future__ import annotations

import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from spherex_des.physics.propulsion import (
    delta_v_available_mps,
    flight_propellant_kg,
    fly_equal_hops,
    hover_duration_s,
    hover_mass_flow_kgps,
    hover_propellant_kg,
    max_equal_hops_closed_form,
    propellant_for_delta_v,
    propellant_for_impulses,
)
from spherex_des.units import G0_MPS2

VE = 350.0 * G0_MPS2


def test_single_impulse_is_tsiolkovsky() -> None:
    burn = propellant_for_delta_v(3.0, 100.0, 350.0)
    assert burn == pytest.approx(3.0 * (1 - math.exp(-100.0 / VE)), rel=1e-15)
    assert VE * math.log(3.0 / (3.0 - burn)) == pytest.approx(100.0, rel=1e-12)


def test_impulses_compound_like_one_burn() -> None:
    split = propellant_for_impulses(3.0, (10.0, 25.0, 5.0), 350.0)
    assert split == pytest.approx(propellant_for_delta_v(3.0, 40.0, 350.0), rel=1e-12)


def test_available_delta_v() -> None:
    assert delta_v_available_mps(3.0, 1.0, 350.0) == pytest.approx(VE * math.log(1.5), rel=1e-15)
    assert delta_v_available_mps(3.0, 1.0, 350.0, reserve_kg=0.2) == pytest.approx(VE * math.log(3.0 / 2.2))


@pytest.mark.parametrize("dv", [2.5456, 7.0, 25.456, 38.52])
def test_fly_equal_hops_matches_closed_form(dv: float) -> None:
    hops, left = fly_equal_hops(3.0, 1.0, 350.0, (dv / 2, dv / 2))
    real = max_equal_hops_closed_form(3.0, 1.0, 350.0, dv)
    assert hops == math.floor(real)
    used = propellant_for_delta_v(3.0, hops * dv, 350.0)
    assert left == pytest.approx(1.0 - used, abs=1e-9)


@settings(max_examples=100, deadline=None)
@given(st.floats(0.5, 10.0), st.floats(0.01, 0.9), st.floats(0.0, 1.0), st.floats(0.5, 60.0),
       st.floats(100.0, 450.0))
def test_propellant_never_negative_and_reserve_kept(wet: float, frac: float, res_frac: float, dv: float,
                                                    isp: float) -> None:
    propellant = wet * frac
    reserve = propellant * res_frac
    hops, left = fly_equal_hops(wet, propellant, isp, (dv / 2, dv / 2), reserve, limit=100_000)
    assert left >= reserve - 1e-12
    assert left >= 0.0
    # one more hop would break the reserve
    if hops < 100_000:
        assert left - propellant_for_impulses(wet - (propellant - left), (dv / 2, dv / 2), isp) < reserve


def test_hover_flow_and_duration() -> None:
    flow = hover_mass_flow_kgps(3.0, 1.62, 350.0)
    assert flow == pytest.approx(3.0 * 1.62 / VE)
    assert hover_propellant_kg(3.0, 1.62, 350.0, 1.0) == pytest.approx(flow, rel=1e-3)
    t = hover_duration_s(3.0, 1.62, 350.0, 1.0)
    assert hover_propellant_kg(3.0, 1.62, 350.0, t) == pytest.approx(1.0, rel=1e-12)
    assert t == pytest.approx(VE / 1.62 * math.log(1.5))  # about 859 s on the Moon


def test_short_flight_costs_more_than_the_hop() -> None:
    burn, duration = flight_propellant_kg(3.0, 1.62, 350.0, 7.0, 1.0)
    assert duration == pytest.approx(7.0)
    expected = propellant_for_delta_v(3.0, 1.0 + 1.62 * 7.0 + 1.0, 350.0)
    assert burn == pytest.approx(expected, rel=1e-12)
    assert burn > propellant_for_delta_v(3.0, 2 * math.sqrt(1.62 * 7.0), 350.0)
