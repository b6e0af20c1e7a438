"""The battery against the implementation it replaced (a ``simpy.Container`` of Wh whose survival process
waited on ``timeout | changed`` conditions): the same levels, bookings, exhaustion times and the same order
of events among other processes, bit for bit, on random schedules of draws, charges and cell losses."""

from __future__ import annotations

from collections.abc import Callable, Generator
from typing import Any

import simpy
from hypothesis import given, settings
from hypothesis import strategies as st

from spherex_des.agents.battery import EMPTY_WH, Battery
from spherex_des.physics.energy import activity_energy_wh, time_to_empty_s


class ContainerBattery:
    """The battery as first written: the level in a ``simpy.Container``, the survival process on conditions."""

    def __init__(self, env: simpy.Environment, capacity_wh: float, survival_power_w: float = 0.0, *,
                 level_wh: float | None = None, rechargeable: bool = False, log_interval_s: float = 3600.0,
                 on_survival: Callable[[float, float], None] | None = None,
                 on_empty: Callable[[], None] | None = None) -> None:
        level = capacity_wh if level_wh is None else level_wh
        self.env = env
        self.container = simpy.Container(env, capacity=capacity_wh, init=level)
        self.capacity_wh = capacity_wh
        self.survival_power_w = survival_power_w
        self.rechargeable = rechargeable
        self.log_interval_s = log_interval_s
        self.on_survival = on_survival
        self.on_empty = on_empty
        self.drawn_wh: dict[str, float] = {}
        self.charged_wh = 0.0
        self.running = True
        self.exhausted = False
        self._settled_s = env.now
        self._unbooked_wh = 0.0
        self._changed = env.event()
        self.proc: simpy.Process | None = None
        if survival_power_w > 0.0:
            self.proc = env.process(self.survive())

    @property
    def level_wh(self) -> float:
        return float(self.container.level)

    def _take(self, activity: str, energy_wh: float) -> float:
        amount = min(self.level_wh, energy_wh)
        if amount > 0.0:
            self.container.get(amount)
        self.drawn_wh[activity] = self.drawn_wh.get(activity, 0.0) + amount
        return amount

    def _notify(self) -> None:
        changed, self._changed = self._changed, self.env.event()
        changed.succeed()

    def settle(self) -> None:
        if not self.running:
            return
        dt = self.env.now - self._settled_s
        self._settled_s = self.env.now
        if dt <= 0.0 or self.survival_power_w <= 0.0:
            return
        need = activity_energy_wh(self.survival_power_w, dt)
        self._unbooked_wh += self._take("survival", need)
        if self.level_wh <= EMPTY_WH:
            self._empty()

    def draw(self, activity: str, power_w: float, duration_s: float) -> float:
        self.settle()
        if not self.running:
            return 0.0
        got = self._take(activity, activity_energy_wh(power_w, duration_s))
        if self.level_wh <= EMPTY_WH and (got > 0.0 or power_w * duration_s > 0.0):
            self._empty()
        elif got > 0.0 and self.proc is not None:
            self._notify()
        return got

    def charge(self, energy_wh: float) -> float:
        self.settle()
        room = self.capacity_wh - self.level_wh
        amount = min(room, energy_wh)
        if amount > 0.0 and self.running:
            self.container.put(amount)
            self.charged_wh += amount
            if self.proc is not None:
                self._notify()
            return amount
        return 0.0

    def lose_cells(self, fraction: float) -> float:
        self.settle()
        if not self.running:
            return 0.0
        self.capacity_wh *= 1.0 - fraction
        lost = self._take("cell_loss", self.level_wh * fraction)
        if self.level_wh <= EMPTY_WH:
            self._empty()
        elif self.proc is not None:
            self._notify()
        return lost

    def book_survival(self) -> float:
        self.settle()
        energy, self._unbooked_wh = self._unbooked_wh, 0.0
        if energy > 0.0 and self.on_survival is not None:
            self.on_survival(energy, self.level_wh)
        return energy

    def stop(self) -> None:
        if not self.running:
            return
        self.book_survival()
        self.running = False
        if self.proc is not None:
            self._notify()

    def _empty(self) -> None:
        energy, self._unbooked_wh = self._unbooked_wh, 0.0
        if energy > 0.0 and self.on_survival is not None:
            self.on_survival(energy, self.level_wh)
        self.running = False
        self.exhausted = True
        if self.on_empty is not None:
            self.on_empty()

    def survive(self) -> Generator[simpy.Event, Any, None]:
        next_book = self.env.now + self.log_interval_s
        while self.running:
            wait = min(next_book - self.env.now, time_to_empty_s(self.level_wh, self.survival_power_w))
            yield self.env.timeout(max(wait, 0.0)) | self._changed
            if not self.running:
                return
            if self.env.now >= next_book - 1e-9:
                self.book_survival()
                next_book += self.log_interval_s
            else:
                self.settle()


#: One step of a schedule: (wait s, what, amount) with what 0 draw (power W for 60 s), 1 charge (Wh),
#: 2 cell loss (fraction), 3 stop.
steps = st.lists(st.tuples(st.sampled_from([0.0, 0.0, 1.0, 60.0, 900.0, 3600.0]) | st.floats(0.0, 5000.0),
                           st.sampled_from([0, 0, 0, 0, 1, 2, 3]), st.floats(0.0, 400.0)), max_size=25)


def trace(kind: type[Battery] | type[ContainerBattery], schedule: list[tuple[float, int, float]],
          capacity_wh: float, survival_w: float, interval_s: float) -> list[tuple[Any, ...]]:
    """Everything observable of one battery under ``schedule``, beside a clock process that reads the level."""
    env = simpy.Environment()
    out: list[tuple[Any, ...]] = []
    bat = kind(env, capacity_wh, survival_w, rechargeable=True, log_interval_s=interval_s,
               on_survival=lambda e, lvl: out.append(("book", env.now, e, lvl)),
               on_empty=lambda: out.append(("empty", env.now)))

    def work() -> Generator[simpy.Event, Any, None]:
        for wait, what, amount in schedule:
            yield env.timeout(wait)
            if what == 0:
                out.append(("draw", env.now, bat.draw("act", amount, 60.0)))
            elif what == 1:
                out.append(("charge", env.now, bat.charge(amount / 4.0)))
            elif what == 2:
                out.append(("loss", env.now, bat.lose_cells(min(0.9, max(0.01, amount / 400.0)))))
            else:
                bat.stop()
            out.append(("level", env.now, bat.level_wh, bat.running))

    def clock() -> Generator[simpy.Event, Any, None]:  # sees the battery's state between its events
        while True:
            yield env.timeout(450.0)
            out.append(("clock", env.now, bat.level_wh, bat.running))

    env.process(work())
    env.process(clock())
    env.run(until=sum(w for w, _, _ in schedule) + 3 * interval_s + 1.0)
    bat.stop()
    out.append(("end", bat.level_wh, sorted(bat.drawn_wh.items()), bat.charged_wh, bat.exhausted))
    return out


@settings(max_examples=150, deadline=None)
@given(steps, st.floats(1.0, 200.0), st.sampled_from([0.0, 0.01, 0.5, 2.0]) | st.floats(0.0, 50.0),
       st.sampled_from([450.0, 900.0, 3600.0]))
def test_same_trace_as_the_container_battery(schedule: list[tuple[float, int, float]], capacity_wh: float,
                                             survival_w: float, interval_s: float) -> None:
    assert trace(Battery, schedule, capacity_wh, survival_w, interval_s) == \
        trace(ContainerBattery, schedule, capacity_wh, survival_w, interval_s)


def test_same_trace_when_the_survival_load_empties_it_between_draws() -> None:
    schedule = [(100.0, 0, 50.0), (0.0, 0, 20.0), (3600.0, 1, 8.0), (1.0, 2, 100.0), (7000.0, 0, 10.0)]
    new = trace(Battery, schedule, 3.0, 1.0, 900.0)
    assert new == trace(ContainerBattery, schedule, 3.0, 1.0, 900.0)
    assert any(entry[0] == "empty" for entry in new)
