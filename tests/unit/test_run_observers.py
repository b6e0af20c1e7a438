"""The run's observers fused into one call per record (``RunObservers``) against the three subscribed one by one,
and ``EventLog.emit``'s in-frame value checks and record against the reference conversion."""

from __future__ import annotations

import math
import random
from typing import Any

import numpy as np
import pytest

from spherex_des import load_scenario
from spherex_des.events import Event, EventLog, JsonlHasher, jsonable_reference
from spherex_des.invariants import InvariantError, InvariantMonitor
from spherex_des.metrics import MetricsObserver
from spherex_des.run_observers import RunObservers
from spherex_des.simulation import Simulation
from tests.unit.test_observers_fast_path import monitor_stream, random_stream


class Chain:
    """The reference: a hasher, a monitor and a tally, each subscribed to a log of its own, in that order."""

    def __init__(self, fused: bool, sink: list[dict[str, float]] | None = None) -> None:
        self.hasher, self.monitor = JsonlHasher(), InvariantMonitor()
        self.tally = MetricsObserver(None if sink is None else sink.append)
        self.log = EventLog(keep=False)
        if fused:
            self.log.subscribe(RunObservers(self.hasher, self.monitor, self.tally))
        else:
            for observer in (self.hasher, self.monitor, self.tally):
                self.log.subscribe(observer)

    def feed(self, event: Event) -> str:
        """Emit ``event``; the monitor's error, or ``""``."""
        try:
            self.log.emit(event.t, event.kind, event.robot, **event.fields)
        except InvariantError as exc:
            return str(exc)
        return ""

    def state(self) -> tuple[Any, ...]:
        """Everything the three observers hold: digest, metrics, rows, the tally's and the monitor's state."""
        rows = self.tally.finish()
        return (self.hasher.hexdigest(), self.tally.metrics({}), rows, vars(self.tally.tally),
                {k: v for k, v in vars(self.tally).items() if k not in ("tally", "_sink")}, vars(self.monitor))


@pytest.mark.parametrize("seed", range(8))
def test_fused_observers_give_the_chains_hash_metrics_rows_and_state(seed: int) -> None:
    events = random_stream(2500, seed)
    fused, chain = Chain(True), Chain(False)
    for event in events:
        assert fused.feed(event) == chain.feed(event)
    assert fused.state() == chain.state()
    streamed, reference = [], []
    sinking, sinking_reference = Chain(True, streamed), Chain(False, reference)
    for event in events:
        sinking.feed(event)
        sinking_reference.feed(event)
    assert sinking.state() == sinking_reference.state() and streamed == reference and streamed


@pytest.mark.parametrize("seed", range(40))
def test_fused_observers_raise_the_chains_errors_at_the_same_record(seed: int) -> None:
    stream = monitor_stream(700, seed)
    fused, chain = Chain(True), Chain(False)
    for event in stream:
        expected = chain.feed(event)
        assert fused.feed(event) == expected
        if expected:
            break
    assert fused.state() == chain.state()


def test_a_negative_stock_fails_in_the_fused_observers_as_in_the_monitor() -> None:
    for name in ("propellant_left_kg", "energy_left_wh"):
        fused, chain = Chain(True), Chain(False)
        fields = {"energy_wh": 0.1, name: -1e-9}
        errors = {c.feed(Event(1.0, "plan", 1, dict(fields))) for c in (fused, chain)}
        assert len(errors) == 1 and f"{name} = -1e-09 < 0" in errors.pop()


def test_a_simulation_gives_the_hash_and_metrics_of_the_reference_chain() -> None:
    scenario = load_scenario("lunar_pit_mirrors", ["mission.max_iterations=2", "robots.count=4",
                                                   "faults=[{kind: robot_loss, robot: 2, t_s: 150}]"])
    result = Simulation(scenario).run()
    chain = Chain(False)
    for event in result.events:
        assert chain.feed(event) == ""
    assert chain.hasher.hexdigest() == result.metrics["event_log_sha256"]
    assert chain.tally.finish() == result.timeseries
    volatile = ("scenario", "seed", "wall_time_s", "events_processed", "event_records", "event_log_sha256",
                "version", "partial")
    reference = chain.tally.metrics({})
    assert {k: v for k, v in result.metrics.items() if k not in volatile} == \
        {k: v for k, v in reference.items() if k not in volatile}


def reference_record(t: float, kind: str, robot: Any, fields: dict[str, Any]) -> Event:
    """The record ``emit`` makes, by the reference conversion of every field."""
    return Event(float(t), kind, None if robot is None else int(robot),
                 {name: jsonable_reference(value) for name, value in fields.items()})


def random_value(rng: random.Random) -> Any:
    """A field value of any type ``emit`` takes (exact built-ins, subclasses, numpy values, sequences)."""
    pick = rng.randrange(12)
    scalars = [rng.uniform(-5.0, 5.0), rng.randint(-3, 3), "x", None, True, np.float64(rng.random()),
               np.int64(7), -0.0, 1e-7]
    if pick < 6:
        return rng.choice(scalars)
    if pick < 9:
        items = [rng.uniform(0.0, 1.0) for _ in range(rng.randint(0, 4))]
        if pick == 8 and items:
            items[rng.randrange(len(items))] = rng.choice(scalars)
        return items if rng.random() < 0.7 else tuple(items)
    if pick == 9:
        return np.arange(rng.randint(0, 3), dtype=float)
    if pick == 10:
        return {"a": rng.random(), 2: [1.0, np.float32(0.5)]}
    return [[1.0, 2.0], (3.0,)]


@pytest.mark.parametrize("seed", range(5))
def test_emit_makes_the_reference_records(seed: int) -> None:
    rng = random.Random(seed)
    log = EventLog()
    for n in range(400):
        fields = {f"f{k}": random_value(rng) for k in range(rng.randint(0, 6))}
        fields["energy_wh"] = rng.random()
        robot = rng.choice([None, 1, np.int64(3)])
        expected = reference_record(n * 0.5, "plan", robot, fields)
        made = log.emit(n * 0.5, "plan", robot, **fields)
        assert made == expected
        assert [type(v) for v in made.fields.values()] == [type(v) for v in expected.fields.values()]
        for name, value in fields.items():   # lists are the record's own copies
            if isinstance(value, list | tuple):
                assert made.fields[name] is not value and made.fields[name].__class__ is list


@pytest.mark.parametrize("bad", [[1.0, math.nan], (math.inf,), [0.0, [1.0, -math.inf]], math.nan])
def test_emit_refuses_a_non_finite_number_anywhere(bad: Any) -> None:
    with pytest.raises(ValueError, match="non-finite"):
        EventLog().emit(0.0, "plan", 1, energy_wh=0.1, value=bad)


def test_an_observer_of_any_form_sees_every_record() -> None:
    seen: list[tuple[str, float]] = []

    class Counter:
        def __call__(self, event: Event) -> None:
            seen.append(("instance", event.t))

        def method(self, event: Event) -> None:
            seen.append(("method", event.t))

    class Subclass(Counter):
        pass

    log = EventLog()
    for observer in (Counter(), Subclass(), Counter().method, lambda event: seen.append(("function", event.t))):
        log.subscribe(observer)
    log.emit(1.0, "plan", 1, energy_wh=0.1)
    assert seen == [("instance", 1.0), ("instance", 1.0), ("method", 1.0), ("function", 1.0)]


def test_the_fused_observers_take_the_three_classes_only() -> None:
    class Tally(MetricsObserver):
        pass

    with pytest.raises(TypeError, match="takes a MetricsObserver itself, not a Tally"):
        RunObservers(JsonlHasher(), InvariantMonitor(), Tally())
