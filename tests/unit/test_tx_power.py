"""The transmit-power model: closed forms of the time on the air, the band held and the energy of a message."""

from __future__ import annotations

import itertools
import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from spherex_des.comms.radio.tx_power import (
    RadioDraw,
    RadioPower,
    air_units,
    held_band_fraction,
    message_tx_energy_j,
    on_air_fraction,
    tx_energy_j,
    tx_power_w,
)

FULL_W, FIXED_W, RX_W = 1.5, 0.3, 0.5
BITS, RATE = 8.0 * 2**20, 349_000.0


def test_a_link_holding_units_is_on_the_air_all_the_time_at_its_units() -> None:
    # 64 units, 4 links: 16 units each, on the air throughout, a quarter of the band
    assert on_air_fraction(0.25, 64) == 1.0
    assert held_band_fraction(0.25, 64) == 0.25


def test_with_more_links_than_units_a_link_holds_one_unit_part_of_the_time() -> None:
    # 64 units, 256 links: each holds one unit a quarter of the time
    assert on_air_fraction(1 / 256, 64) == 0.25
    assert held_band_fraction(1 / 256, 64) == 1 / 64


@given(st.floats(1e-6, 1.0), st.integers(1, 4096))
def test_time_on_the_air_times_band_held_is_the_share(share: float, units: int) -> None:
    assert on_air_fraction(share, units) * held_band_fraction(share, units) == pytest.approx(share, rel=1e-12)
    assert 0.0 < on_air_fraction(share, units) <= 1.0
    assert share <= held_band_fraction(share, units) <= 1.0


def test_units_of_a_channel() -> None:
    assert air_units("ofdma", 64, optical=False) == 64
    assert air_units("ofdma", 64, optical=True) == 1     # the optical path is time-shared whole
    assert air_units("per_link", 64, optical=False) == 1


def test_power_is_the_fixed_part_plus_the_radiated_part_of_the_band_held() -> None:
    assert tx_power_w(1.0, FIXED_W, FULL_W) == FULL_W
    assert tx_power_w(0.0, FIXED_W, FULL_W) == FIXED_W
    assert tx_power_w(0.25, FIXED_W, FULL_W) == pytest.approx(0.3 + 1.2 / 4)
    # 3GPP PUSCH: 10 log10(M) more output for M times the blocks, i.e. radiated power in proportion to the band
    radiated = [tx_power_w(m / 64, FIXED_W, FULL_W) - FIXED_W for m in (1, 2, 4, 8)]
    steps_db = [10 * math.log10(b / a) for a, b in itertools.pairwise(radiated)]
    assert steps_db == pytest.approx([10 * math.log10(2)] * 3)


def test_energy_of_a_transmission() -> None:
    assert tx_energy_j(10.0, 2.5, FIXED_W, FULL_W) == pytest.approx(0.3 * 10.0 + 1.2 * 2.5)


def test_a_lone_sender_on_the_whole_band_costs_the_same_under_both_models() -> None:
    for model in ("on_air", "elapsed"):
        assert message_tx_energy_j(BITS, RATE, 1.0, 64, FIXED_W, FULL_W, model) == pytest.approx(FULL_W * BITS / RATE)


@pytest.mark.parametrize("n", [128, 256, 1024])
def test_on_a_time_shared_band_the_energy_of_a_message_does_not_grow_with_the_senders(n: int) -> None:
    on_air = message_tx_energy_j(BITS, RATE, 1 / n, 64, FIXED_W, FULL_W, "on_air")
    assert on_air == pytest.approx(BITS / RATE * (FIXED_W * 64 + FULL_W - FIXED_W))
    elapsed = message_tx_energy_j(BITS, RATE, 1 / n, 64, FIXED_W, FULL_W, "elapsed")
    assert elapsed == pytest.approx(FULL_W * n * BITS / RATE)


def test_holding_fewer_units_costs_only_the_fixed_part_for_longer() -> None:
    # 6 of 64 units (robot 8 of deep_tube_bases): 10.7 times the elapsed time of the whole band
    share = 6 / 64
    on_air = message_tx_energy_j(BITS, RATE, share, 64, FIXED_W, FULL_W, "on_air")
    assert on_air == pytest.approx(BITS / RATE * (FIXED_W / share + FULL_W - FIXED_W))
    assert on_air < message_tx_energy_j(BITS, RATE, share, 64, FIXED_W, FULL_W, "elapsed")


def test_the_draws_of_each_model() -> None:
    on_air = RadioPower("on_air", FULL_W, FIXED_W, RX_W)
    draw = on_air.tx_draw(100.0, 40.0, 10.0)
    assert draw.duration_s == 40.0
    assert draw.power_w * draw.duration_s == pytest.approx(tx_energy_j(40.0, 10.0, FIXED_W, FULL_W))
    assert on_air.tx_draw(100.0, 0.0, 0.0) == RadioDraw(0.0, 0.0)
    assert on_air.rx_draw(100.0, 40.0) == RadioDraw(RX_W, 40.0)
    elapsed = RadioPower("elapsed", FULL_W, FIXED_W, RX_W)
    assert elapsed.tx_draw(100.0, 40.0, 10.0) == RadioDraw(FULL_W, 100.0)
    assert elapsed.rx_draw(100.0, 40.0) == RadioDraw(RX_W, 100.0)


def test_a_fixed_part_above_the_full_draw_is_refused() -> None:
    with pytest.raises(ValueError, match="fixed transmit draw"):
        RadioPower("on_air", 1.0, 1.5, RX_W)
    with pytest.raises(ValueError, match="tx_energy_model"):
        RadioPower("always", 1.0, 0.5, RX_W)  # type: ignore[arg-type]
