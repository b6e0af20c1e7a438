"""Engine overhead: a robot-cycle workload through our engine path against a bare SimPy timeout loop.

The workload has the shape of a robot's turn in :meth:`spherex_des.agents.robot.Robot.explore`
without the maths: each robot waits for the team's FIFO turn token (a ``simpy.Resource``), then
plans (a timeout, a ``plan`` record), turns (attitude timeout), flies (a timeout, a ``hop`` record)
and scans (a timeout, a ``scan`` record).  No planner, sensing or transport runs: what is timed is
the engine itself -- our :class:`~spherex_des.world.CountingEnvironment`, the turn token, and every
record going through :meth:`~spherex_des.events.EventLog.emit` to the observers a
:class:`~spherex_des.simulation.Simulation` subscribes (the ``events.jsonl`` hasher, the invariant
monitor and the metrics tally, in one call per record).  The ``events.jsonl`` lines are encoded in batches
(:class:`~spherex_des.events.JsonlBatch`): the timed region ends after the run's hash is taken and, when
streaming, after the writer has written its last batch, so the records still waiting at the end of
``env.run()`` are counted too.

The reference is a bare loop of ``env.timeout`` processes on a plain ``simpy.Environment`` with
the same number of processed events, timed in the same round.  ``engine_vs_simpy`` is our wall
time per processed SimPy event over the bare loop's (best round over best round: load on a shared
machine only ever adds time), with the median and spread of the per-round ratios beside it.
Beside it: the same workload without records (the SimPy side alone) and with ``events.jsonl`` streamed
to a run directory as the command line does.
"""

from __future__ import annotations

import statistics
import tempfile
import time
from collections.abc import Callable, Generator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import simpy

from benchmarks import Row, case
from benchmarks.headline import bare_simpy_per_event_s
from benchmarks.rounds import rounds
from spherex_des.events import EventLog, JsonlHasher
from spherex_des.invariants import InvariantMonitor
from spherex_des.metrics import MetricsObserver
from spherex_des.rundir import RunWriter
from spherex_des.simulation import Simulation
from spherex_des.world import CountingEnvironment

#: Durations of the steps of a turn, s (Table II orders of magnitude; they only order the events).
PLAN_S, ATTITUDE_S, FLIGHT_S, SCAN_S = 2.0, 1.0, 3.3, 10.0


@dataclass(frozen=True)
class CycleRun:
    """What one robot-cycle run did.

    Attributes
    ----------
    wall_s : float
        Wall time of ``env.run()`` and of the deferred encoding at its end, s.
    events : int
        SimPy events processed.
    records : int
        Event-log records emitted.
    """

    wall_s: float
    events: int
    records: int

    @property
    def per_event_s(self) -> float:
        """Wall time per processed SimPy event, s."""
        return self.wall_s / self.events


def engine_simulation() -> Simulation:
    """A fresh :class:`~spherex_des.simulation.Simulation`, for its event log and the observers it subscribes.

    Only the log, its hasher and its metrics tally are used: the world (cave, team, mesh) is never built.
    """
    from spherex_des import load_scenario

    return Simulation(load_scenario("paper_case1"))


def robot_cycles(robots: int = 10, turns: int = 400, records: bool = True, stream: bool = False) -> CycleRun:
    """Run ``robots`` robots for ``turns`` turns each through the engine path (see the module notes).

    Parameters
    ----------
    robots : int
        Team size.
    turns : int
        Turns per robot.
    records : bool
        Emit the ``plan``/``hop``/``scan`` records (``False`` times the SimPy part alone).
    stream : bool
        Also stream ``events.jsonl`` into a run directory, as ``spherex-des run`` does (a
        :class:`~spherex_des.rundir.RunWriter` in a temporary directory).
    """
    return observed_cycles(robots, turns, ("run+writer" if stream else "run") if records else "none")


#: What records go to in :func:`observed_cycles`, from nothing to everything a ``spherex-des run`` has
#: (``chain``: the reference of ``run``, its three observers subscribed one by one).
OBSERVER_LEVELS: tuple[str, ...] = ("none", "log", "log+hash", "chain", "run", "run+writer")


def observed_cycles(robots: int, turns: int, level: str) -> CycleRun:
    """:func:`robot_cycles` with the records going to the observers of ``level``.

    ``none``: no records; ``log``: an :class:`~spherex_des.events.EventLog` without observers (records kept);
    ``log+hash``: the log and the run hasher; ``chain``: the log, the run hasher, an invariant monitor and a
    metrics tally, each subscribed on its own (the reference of ``run``); ``run``: a
    :class:`~spherex_des.simulation.Simulation`'s log and its observers (the same three in one call per record,
    :class:`~spherex_des.run_observers.RunObservers`); ``run+writer``: those and a
    :class:`~spherex_des.rundir.RunWriter` streaming ``events.jsonl`` to a temporary run directory.
    """
    if level not in OBSERVER_LEVELS:
        raise ValueError(f"unknown observer level {level!r}; one of {OBSERVER_LEVELS}")
    with tempfile.TemporaryDirectory() as folder:
        writer = RunWriter(Path(folder) / "run") if level == "run+writer" else None
        if level in ("none", "log", "log+hash", "chain"):
            log = EventLog()
            hasher = JsonlHasher() if level in ("log+hash", "chain") else None
            tally = MetricsObserver() if level == "chain" else None
            for observer in (hasher, InvariantMonitor() if level == "chain" else None, tally):
                if observer is not None:
                    log.subscribe(observer)

            def finish() -> None:
                if hasher is not None:
                    hasher.hexdigest()
                if tally is not None:
                    tally.finish()
        else:
            sim = engine_simulation()
            log = sim.log
            if writer is not None:
                sim.stream_events_to(writer.take)

            def finish() -> None:
                sim.hasher.hexdigest()   # hands the last batch to the writer too
                sim.tally.finish()
        run = _robot_cycles(robots, turns, log if level != "none" else None, log, finish)
        if writer is not None:
            writer.finish({}, [], False)
    return run


def _robot_cycles(robots: int, turns: int, emitting: EventLog | None, log: EventLog,
                  finish: Callable[[], None]) -> CycleRun:
    env = CountingEnvironment()
    turn = simpy.Resource(env, capacity=1)
    emit = emitting.emit if emitting is not None else None
    propellant = {rid: 0.5 for rid in range(1, robots + 1)}

    def explore(rid: int) -> Generator[simpy.Event, Any, None]:
        x = float(rid)
        yield env.timeout(SCAN_S)
        if emit:
            emit(env.now, "scan", rid, at=[x, 0.0, 0.0], new_cells=100, explored_m2=1.0, coverage=0.01,
                 energy_wh=0.01)
        for _ in range(turns):
            with turn.request() as token:
                yield token
                yield env.timeout(PLAN_S)
                if emit:
                    emit(env.now, "plan", rid, energy_wh=0.001)
                yield env.timeout(ATTITUDE_S)
                yield env.timeout(FLIGHT_S)
                propellant[rid] -= 1e-4
                if emit:
                    emit(env.now, "hop", rid, **{"from": [x, 0.0, 0.0], "to": [x + 1.0, 0.0, 0.0]},
                         distance_m=1.0, flight_time_s=FLIGHT_S, delta_v_mps=2.0, propellant_kg=1e-4,
                         propellant_left_kg=propellant[rid], depth_m=x + 1.0, energy_wh=0.002)
                x += 1.0
                yield env.timeout(SCAN_S)
                if emit:
                    emit(env.now, "scan", rid, at=[x, 0.0, 0.0], new_cells=100, explored_m2=1.0, coverage=0.01,
                         energy_wh=0.01)

    for rid in range(1, robots + 1):
        log.emit(0.0, "robot_deployed", rid, at=[float(rid), 0.0, 0.0])
        env.process(explore(rid))
    t0 = time.perf_counter()
    env.run()
    # what is deferred to the end of a run: the last batch of lines for the hash (and the file), the last row
    finish()
    wall = time.perf_counter() - t0
    return CycleRun(wall, env.events_processed, len(log))


def engine_overhead(rounds: int = 3, robots: int = 10, turns: int = 400) -> Row:
    """Per-event cost of :func:`robot_cycles` over a bare SimPy loop of as many events, side by side."""
    ours, quiet, streamed, bare, ratios = [], [], [], [], []
    run = robot_cycles(robots, turns)
    for _ in range(rounds):
        run = robot_cycles(robots, turns)
        silent = robot_cycles(robots, turns, records=False)
        written = robot_cycles(robots, turns, stream=True)
        floor = bare_simpy_per_event_s(run.events)
        ours.append(run.per_event_s)
        quiet.append(silent.per_event_s)
        streamed.append(written.per_event_s)
        bare.append(floor)
        ratios.append(run.per_event_s / floor)
    return {"robots": robots, "turns": turns, "rounds": rounds, "events": run.events, "records": run.records,
            "records_per_event": run.records / run.events,
            "ours_per_event_us": min(ours) * 1e6, "no_records_per_event_us": min(quiet) * 1e6,
            "bare_simpy_per_event_us": min(bare) * 1e6,
            "engine_vs_simpy": min(ours) / min(bare),
            "engine_vs_simpy_median": statistics.median(ratios),
            "engine_vs_simpy_spread": max(ratios) / min(ratios),
            "no_records_vs_simpy": min(quiet) / min(bare),
            "streamed_per_event_us": min(streamed) * 1e6, "streamed_vs_simpy": min(streamed) / min(bare),
            "target": 2.0}


@case("engine.robot_cycle")
def robot_cycle_case() -> list[Row]:
    """Robot turns through the engine path (token, timeouts, records and observers) vs bare SimPy."""
    return [engine_overhead(rounds(3))]


def observer_overhead(rounds: int = 5, robots: int = 10, turns: int = 400) -> Row:
    """Per-event cost of the robot-cycle workload at each of :data:`OBSERVER_LEVELS` over bare SimPy's.

    Every round runs the bare loop and each level once, one after the other; a level's ratio is the median
    over the rounds of its wall time per SimPy event over that round's bare loop's.
    """
    per_event: dict[str, list[float]] = {level: [] for level in OBSERVER_LEVELS}
    bare: list[float] = []
    events = observed_cycles(robots, turns, "run").events   # and a warm-up
    for _ in range(rounds):
        bare.append(bare_simpy_per_event_s(events))
        for level in OBSERVER_LEVELS:
            per_event[level].append(observed_cycles(robots, turns, level).per_event_s)
    row: Row = {"robots": robots, "turns": turns, "rounds": rounds, "events": events,
                "bare_simpy_per_event_us": statistics.median(bare) * 1e6}
    for level in OBSERVER_LEVELS:
        ratios = [ours / floor for ours, floor in zip(per_event[level], bare, strict=True)]
        name = level.replace("+", "_")
        row[f"{name}_per_event_us"] = statistics.median(per_event[level]) * 1e6
        row[f"{name}_vs_simpy"] = statistics.median(ratios)
        row[f"{name}_vs_simpy_spread"] = max(ratios) / min(ratios)
    row["target"] = 3.0
    return row


@case("engine.observers")
def observers_case() -> list[Row]:
    """The robot-cycle workload with no records, the log alone, log and hash, the run's observers one by one and
    fused, and a writer."""
    return [observer_overhead(rounds(5))]
