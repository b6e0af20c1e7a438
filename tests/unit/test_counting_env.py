"""The counting environment's own run loop against counting every ``step`` through SimPy's ``run``: the same
count, the same results and the same errors, for every kind of ``until``."""

from __future__ import annotations

from collections.abc import Callable, Generator
from typing import Any

import pytest
import simpy

from spherex_des.counting_env import CountingEnvironment


class StepCounting(simpy.Environment):
    """The reference: SimPy's ``run`` with every ``step`` counted."""

    def __init__(self) -> None:
        super().__init__()
        self.events_processed = 0

    def step(self) -> None:
        self.events_processed += 1
        super().step()


def workload(env: simpy.Environment, log: list[tuple[float, str]]) -> simpy.Event:
    """Three processes, a shared resource and a condition; returns the event the last one ends with."""
    res = simpy.Resource(env, capacity=1)

    def worker(name: str, pause: float) -> Generator[simpy.Event, Any, str]:
        for _ in range(4):
            with res.request() as req:
                yield req
                yield env.timeout(pause)
                log.append((env.now, name))
        return name

    a = env.process(worker("a", 1.5))
    b = env.process(worker("b", 0.5))
    return env.process(worker("c", 2.0)) & a & b


Run = Callable[[simpy.Environment, simpy.Event], Any]
RUNS: dict[str, Run] = {
    "to the end": lambda env, done: env.run(),
    "until the event": lambda env, done: env.run(until=done) is not None,
    "until a time": lambda env, done: env.run(until=7.25),
    "until a processed event": lambda env, done: (env.run(until=done), env.run(until=done))[1] is not None,
}


@pytest.mark.parametrize("name", sorted(RUNS))
def test_the_same_count_and_trace_as_counting_every_step(name: str) -> None:
    outcome = []
    for env in (CountingEnvironment(), StepCounting()):
        log: list[tuple[float, str]] = []
        done = workload(env, log)
        result = RUNS[name](env, done)
        outcome.append((result, log, env.now, env.events_processed))
    assert outcome[0] == outcome[1]
    assert outcome[0][3] > 0


def test_an_event_never_triggered_is_the_same_error() -> None:
    errors, counts = [], []
    for env in (CountingEnvironment(), StepCounting()):
        env.timeout(3.0)
        with pytest.raises(RuntimeError) as info:
            env.run(until=env.event())
        errors.append(str(info.value).split(":")[0])
        counts.append(env.events_processed)
    assert errors[0] == errors[1] and counts[0] == counts[1] == 2


def test_a_failing_process_is_counted_and_raised() -> None:
    counts = []
    for env in (CountingEnvironment(), StepCounting()):
        def boom(env: simpy.Environment = env) -> Generator[simpy.Event, Any, None]:
            yield env.timeout(1.0)
            raise KeyError("boom")

        env.process(boom())
        with pytest.raises(KeyError):
            env.run()
        counts.append(env.events_processed)
    assert counts[0] == counts[1]


def test_steps_taken_by_hand_count_too() -> None:
    env = CountingEnvironment()
    env.timeout(1.0)
    env.timeout(2.0)
    env.step()
    env.run()
    assert env.events_processed == 3  # two timeouts and the step that found the schedule empty
