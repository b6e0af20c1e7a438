"""The SimPy battery: bookkeeping, survival draw, exhaustion, recharge."""

from __future__ import annotations

from collections.abc import Generator
from typing import Any

import pytest
import simpy
from hypothesis import given, settings
from hypothesis import strategies as st

from spherex_des.agents.battery import Battery


def test_draws_take_the_energy_at_once() -> None:
    env = simpy.Environment()
    bat = Battery(env, 100.0)
    assert bat.draw("scan", 6.0, 3600.0) == pytest.approx(6.0)
    assert bat.level_wh == pytest.approx(94.0)
    assert bat.drawn_wh == {"scan": pytest.approx(6.0)}
    assert env.peek() == simpy.core.Infinity  # no survival load: nothing scheduled, not even for the draw


def test_survival_draw_empties_the_battery_at_the_exact_time() -> None:
    env = simpy.Environment()
    booked: list[tuple[float, float, float]] = []
    empty: list[float] = []
    bat = Battery(env, 10.0, 0.5, log_interval_s=3600.0,
                  on_survival=lambda e, lvl: booked.append((env.now, e, lvl)), on_empty=lambda: empty.append(env.now))
    env.run(until=200_000)
    assert empty == [pytest.approx(72_000.0)]
    assert [t for t, _, _ in booked][:3] == [3600.0, 7200.0, 10800.0]
    assert sum(e for _, e, _ in booked) == pytest.approx(10.0)
    assert bat.level_wh == pytest.approx(0.0, abs=1e-9)
    assert bat.exhausted and not bat.running


def test_activity_draws_bring_the_survival_end_forward() -> None:
    env = simpy.Environment()
    empty: list[float] = []
    bat = Battery(env, 10.0, 1.0, on_empty=lambda: empty.append(env.now))

    def work() -> Generator[simpy.Event, Any, None]:
        yield env.timeout(3600.0)
        bat.draw("scan", 4.0, 3600.0)  # 4 Wh at t = 1 h, after 1 Wh of survival

    env.process(work())
    env.run(until=100_000)
    assert empty == [pytest.approx(6 * 3600.0)]  # 10 - 1 - 4 = 5 Wh left at t = 1 h, lasting 5 h at 1 W
    assert bat.drawn_wh["survival"] == pytest.approx(6.0)


def test_short_draw_gives_what_is_left_and_stops() -> None:
    env = simpy.Environment()
    calls: list[int] = []
    bat = Battery(env, 1.0, on_empty=lambda: calls.append(1))
    assert bat.draw("radio_tx", 3600.0, 2.0) == pytest.approx(1.0)
    assert calls == [1]
    assert bat.draw("scan", 1.0, 1.0) == 0.0
    assert calls == [1]


def test_recharge_only_rechargeable() -> None:
    env = simpy.Environment()
    with pytest.raises(ValueError, match="primary"):
        Battery(env, 10.0).charge(1.0)
    pack = Battery(env, 10.0, rechargeable=True)
    pack.draw("scan", 3600.0, 5.0)
    assert pack.charge(8.0) == pytest.approx(5.0)
    assert pack.level_wh == pytest.approx(10.0)


def test_stop_books_the_survival_energy() -> None:
    env = simpy.Environment()
    booked: list[float] = []
    bat = Battery(env, 10.0, 2.0, on_survival=lambda e, lvl: booked.append(e))
    env.run(until=1800.0)
    bat.stop()
    assert booked == [pytest.approx(1.0)]
    env.run(until=7200.0)
    assert bat.level_wh == pytest.approx(9.0)


draws = st.lists(st.tuples(st.floats(0.0, 5000.0), st.floats(0.0, 50.0), st.floats(0.0, 600.0)), max_size=30)


@settings(max_examples=100, deadline=None)
@given(draws, st.floats(0.0, 5.0), st.floats(1.0, 200.0))
def test_bookkeeping_adds_up(schedule: list[tuple[float, float, float]], survival_w: float, cap: float) -> None:
    env = simpy.Environment()
    booked: list[float] = []
    bat = Battery(env, cap, survival_w, log_interval_s=900.0, on_survival=lambda e, lvl: booked.append(e))
    supplied: list[float] = []

    def work() -> Generator[simpy.Event, Any, None]:
        for wait, power, duration in schedule:
            yield env.timeout(wait)
            supplied.append(bat.draw("act", power, duration))

    env.process(work())
    env.run(until=sum(w for w, _, _ in schedule) + 1.0)
    bat.stop()
    assert bat.level_wh >= 0.0
    assert cap == pytest.approx(bat.level_wh + sum(bat.drawn_wh.values()), abs=1e-9)
    assert sum(booked) == pytest.approx(bat.drawn_wh.get("survival", 0.0), abs=1e-9)
    assert sum(supplied) == pytest.approx(bat.drawn_wh.get("act", 0.0), abs=1e-9)


def test_specific_energy_defaults_by_battery_kind() -> None:
    from spherex_des import load_scenario

    primary = load_scenario("lunar_pit").robots
    pack = load_scenario("lunar_pit", ["robots.battery_kind=rechargeable"]).robots
    explicit = load_scenario("lunar_pit", ["robots.battery_kind=rechargeable",
                                           "robots.battery_specific_energy_wh_per_kg=300"]).robots
    assert primary.battery_specific_energy_wh_per_kg == 500.0   # Li-SOCl2
    assert primary.battery_capacity_wh == pytest.approx(primary.battery_mass_kg * 500.0)
    assert pack.battery_specific_energy_wh_per_kg == 250.0      # Li-ion
    assert pack.battery_capacity_wh == pytest.approx(pack.battery_mass_kg * 250.0)
    assert explicit.battery_capacity_wh == pytest.approx(explicit.battery_mass_kg * 300.0)
