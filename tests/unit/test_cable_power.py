"""The powered cable's closed forms against hand calculations, and the battery with its loads carried."""

from __future__ import annotations

import math

import pytest
import simpy

from spherex_des.agents.battery import Battery
from spherex_des.relays.cable_power import (
    charge_time_s,
    charger_power_w,
    delivered_power_w,
    line_current_a,
    line_power_w,
    loop_resistance_ohm,
    robot_charge_power_w,
)

#: AWG 30 copper, one conductor, ohm/m
AWG30 = 0.3386


def test_the_loop_is_both_conductors_of_the_pair() -> None:
    assert loop_resistance_ohm(5000.0, AWG30) == pytest.approx(3386.0)


def test_the_power_delivered_is_v_i_less_the_i2r_heating_of_the_loop() -> None:
    # 400 V, 50 mA, 3,386 ohm: 20 W fed, 0.0025 x 3386 = 8.465 W lost, 11.535 W delivered
    assert delivered_power_w(400.0, 0.05, 3386.0) == pytest.approx(11.535)


def test_the_line_is_worked_at_v_over_2r_and_delivers_v2_over_4r() -> None:
    # 5 km of AWG 30 at 400 V: I = 400 / 6772 = 59.07 mA, P = 160000 / 13544 = 11.813 W
    assert line_current_a(400.0, 3386.0, 0.5) == pytest.approx(0.0590667, rel=1e-5)
    assert line_power_w(400.0, 5000.0, AWG30, 0.5) == pytest.approx(400.0 ** 2 / (4 * 3386.0))
    assert line_power_w(400.0, 5000.0, AWG30, 0.5) == pytest.approx(11.8133, rel=1e-4)
    # no other current delivers more
    best = line_power_w(400.0, 5000.0, AWG30, 0.5)
    assert all(delivered_power_w(400.0, i / 1000.0, 3386.0) <= best + 1e-12 for i in range(0, 200))


def test_on_a_short_line_the_conductors_rating_caps_the_current() -> None:
    # 300 m: R = 203.16 ohm, V / 2R = 0.984 A > 0.5 A, so P = 400 x 0.5 - 0.25 x 203.16 = 149.21 W
    assert line_current_a(400.0, 203.16, 0.5) == 0.5
    assert line_power_w(400.0, 300.0, AWG30, 0.5) == pytest.approx(149.21)


def test_the_power_falls_with_length_as_one_over_l_once_the_rating_no_longer_binds() -> None:
    p1, p2 = line_power_w(1000.0, 2000.0, AWG30, 0.5), line_power_w(1000.0, 4000.0, AWG30, 0.5)
    assert p1 / p2 == pytest.approx(2.0)


def test_the_bases_own_loads_come_off_the_charger_and_it_never_goes_negative() -> None:
    # 11.813 W less 17 bases at 0.5 W: 3.313 W; at 1 W each nothing is left
    assert charger_power_w(400.0, 5000.0, AWG30, 0.5, 17, 0.5) == pytest.approx(11.8133 - 8.5, rel=1e-4)
    assert charger_power_w(400.0, 5000.0, AWG30, 0.5, 17, 1.0) == 0.0


def test_each_robot_gets_its_share_at_most_the_charge_power() -> None:
    assert robot_charge_power_w(60.0, 20, 10.0) == 3.0
    assert robot_charge_power_w(449.0, 20, 10.0) == 10.0


def test_the_time_to_charge_is_the_room_over_the_power_left_after_the_loads() -> None:
    # 30 Wh of room at 3 W with 0.5 W of loads: 30 / 2.5 = 12 h
    assert charge_time_s(20.0, 50.0, 3.0, 0.5) == pytest.approx(12 * 3600.0)
    assert charge_time_s(50.0, 50.0, 3.0, 0.5) == 0.0
    assert charge_time_s(20.0, 50.0, 0.5, 0.5) == math.inf


def test_a_battery_whose_loads_are_carried_does_not_drain_and_one_partly_carried_drains_the_rest() -> None:
    env = simpy.Environment()
    full = Battery(env, 50.0, 0.5, rechargeable=True)
    part = Battery(env, 50.0, 0.5)
    full.supply_loads(0.5)
    part.supply_loads(0.2)
    env.run(until=36_000.0)
    full.settle()
    part.settle()
    assert full.level_wh == 50.0
    assert part.level_wh == pytest.approx(50.0 - 0.3 * 10.0)


def test_a_partly_carried_battery_empties_at_the_closed_form_time() -> None:
    env = simpy.Environment()
    gone: list[float] = []
    b = Battery(env, 3.0, 0.5, on_empty=lambda: gone.append(env.now))
    b.supply_loads(0.2)   # 0.3 W from the cells: 3 Wh last 10 h
    env.run(until=50_000.0)
    assert gone == [pytest.approx(36_000.0)]


def test_charging_on_top_of_carried_loads_never_exceeds_capacity() -> None:
    env = simpy.Environment()
    b = Battery(env, 50.0, 0.5, level_wh=49.0, rechargeable=True)
    b.supply_loads(0.5)
    assert b.charge(5.0) == pytest.approx(1.0)
    assert b.level_wh == 50.0
