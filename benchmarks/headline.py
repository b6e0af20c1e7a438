"""Headline speed ratios, each measured side by side in one process (machine speed cancels out), and their guard.

* ``burst_vs_packet`` -- wall time of the ``packet`` transport over that of ``burst`` for one message
  over a static chain (both give the same delivery time; the ratio is the event saving), best round over
  best round;
* ``engine_vs_simpy`` -- our cost per processed SimPy event in the engine-only robot-cycle workload of
  :mod:`benchmarks.engine` (turn token, timeouts, every record through the run's observers; no
  planner, sensing or transport) over the cost per event of a bare loop of ``env.timeout``
  processes, the floor of any SimPy model (best round over best round);
* ``observers_vs_simpy`` -- the ``run`` level of ``engine.observers``: the same workload at its full length
  (10 robots, 400 turns; per event it costs about 1.2x what 200 turns cost, measured side by side) over a
  bare loop of as many events, the median over the rounds of each
  round's ratio (the figure of the target, at most 3x);
* ``mission_vs_simpy`` -- the per-event ratio for a whole small mission (robots hopping, scanning, planning
  and sending through the mesh), where the maths behind each event dominates;
* ``burst_over_message_cpu`` -- CPU time of ``paper_case1`` (3 iterations, its defaults) under
  ``comms.fidelity=burst`` over the same run under ``message``, the two alternating (the
  ``work_conserving`` row of ``missions.scheduler``; target at most 2);
* ``scaling_40_over_10_cpu`` -- CPU time per SimPy event of ``deep_tube`` shrunk to a 200 m tube (2
  iterations, no faults, no mirrors) with 40 robots over the same with 10, alternating: a short proxy
  of the ``scaling`` benchmark's 200-over-10 ratio (target at most 2).

:func:`headline` returns the figures of ``repeats`` rounds; ``benchmarks/baseline.json`` holds, per ratio,
its baseline, the guard's margin (a factor) and which way is better; :func:`guard_failures` compares.
"""

from __future__ import annotations

import gc
import json
import statistics
import time
from collections.abc import Generator, Mapping
from pathlib import Path
from typing import Any

import simpy

from benchmarks import Row, case
from benchmarks.rounds import rounds
from spherex_des import load_scenario
from spherex_des.comms.analysis.chain import chain_config, simulate_chain
from spherex_des.simulation import Simulation

BASELINE = Path(__file__).with_name("baseline.json")

#: The small mission of the engine ratio (a few seconds of wall time at most).
MISSION = ("paper_case1", ["mission.max_iterations=3", "robots.count=6", "comms.rate_model=fixed",
                           "cave.resolution_m=0.05", "comms.fidelity=burst",    # (the baseline's transport
                           "comms.rock_model=none"])                             # and link model)

#: The run of ``burst_over_message_cpu``: the run of ``missions.scheduler`` (its scheduler is the default).
FIDELITY_RUN = ("paper_case1", ["mission.max_iterations=3"])

#: The runs of ``scaling_40_over_10_cpu`` besides the team size: the scaling benchmark's ``deep_tube``
#: (no faults, no relays), 2 iterations, a 200 m tube (the tube's length costs nothing measurable).
SCALING_RUN = ["faults=[]", "relays.enabled=false", "cave.length_m=200", "mission.max_iterations=2"]
SCALING_ROBOTS = (10, 40)

#: The ratios the guard compares with ``benchmarks/baseline.json`` (each has an entry there).
GUARDED = ("burst_vs_packet", "engine_vs_simpy", "observers_vs_simpy", "mission_vs_simpy", "burst_over_message_cpu",
           "scaling_40_over_10_cpu")


def bare_simpy_per_event_s(n_events: int, processes: int = 16) -> float:
    """Wall time per event of ``processes`` SimPy processes that only wait, s."""
    env = simpy.Environment()
    per = max(1, n_events // processes)

    def idle(k: int) -> Generator[simpy.Event, Any, None]:
        for _ in range(per):
            yield env.timeout(1.0 + 0.001 * k)

    for k in range(processes):
        env.process(idle(k))
    t0 = time.perf_counter()
    env.run()
    return (time.perf_counter() - t0) / (per * processes)


def mission_per_event_s() -> tuple[float, int]:
    """Wall time per processed SimPy event of :data:`MISSION`, s, and the event count."""
    name, overrides = MISSION
    sim = Simulation(load_scenario(name, overrides))
    t0 = time.perf_counter()
    result = sim.run()
    wall = time.perf_counter() - t0
    events = int(result.metrics["events_processed"])
    return wall / events, events


def run_cpu_s(name: str, overrides: list[str]) -> tuple[float, int]:
    """CPU time of this process for one whole run of a scenario, s, and its SimPy events."""
    scenario = load_scenario(name, overrides)
    c0 = time.process_time()
    metrics = Simulation(scenario).run().metrics
    return time.process_time() - c0, int(metrics["events_processed"])


def burst_vs_packet(hops: int = 10, size_bytes: int = 262_144, burst_tries: int = 5) -> tuple[float, float, float]:
    """``(packet wall, best burst wall, largest delivery-time difference)`` on a static chain, s.

    The ``burst`` run takes about 2 ms, so it runs ``burst_tries`` times and the fastest counts (a shared
    machine only ever adds time); the collector runs before each side (the ``packet`` run's garbage: a
    collection inside a ``burst`` run doubled it, every other round).
    """
    gc.collect()
    packet = simulate_chain(hops, size_bytes, chain_config(20_000.0, fidelity="packet"))
    walls = []
    for _ in range(burst_tries):
        gc.collect()
        burst = simulate_chain(hops, size_bytes, chain_config(20_000.0, fidelity="burst"))
        walls.append(burst.wall_time_s)
    diff = max(abs(packet.delivered_s[k] - burst.delivered_s[k]) for k in packet.delivered_s)
    return packet.wall_time_s, min(walls), diff


def fidelity_cpu_s(first: bool) -> dict[str, float]:
    """CPU time of :data:`FIDELITY_RUN` under ``burst`` and ``message``, s; ``first``: burst runs first."""
    name, extra = FIDELITY_RUN
    order = ("burst", "message") if first else ("message", "burst")
    return {fid: run_cpu_s(name, [*extra, f"comms.fidelity={fid}"])[0] for fid in order}


def scaling_cpu_per_event_s(first: bool) -> dict[int, float]:
    """CPU time per SimPy event of the :data:`SCALING_RUN` at each of :data:`SCALING_ROBOTS`, s.

    ``first``: the smaller team runs first (the order is swapped every round).
    """
    from benchmarks.scaling import SCENARIO

    out: dict[int, float] = {}
    for robots in SCALING_ROBOTS if first else SCALING_ROBOTS[::-1]:
        cpu_s, events = run_cpu_s(SCENARIO, [*SCALING_RUN, f"robots.count={robots}"])
        out[robots] = cpu_s / events
    return out


def headline(repeats: int = 3) -> dict[str, Any]:
    """Every headline ratio over ``repeats`` rounds (medians, spreads max/min, and the figures behind them)."""
    from benchmarks.engine import observed_cycles, robot_cycles
    from benchmarks.scaling import SCENARIO

    run_cpu_s(*FIDELITY_RUN)      # warm-up: the imports and the caches of a run, of each scenario
    run_cpu_s(SCENARIO, [*SCALING_RUN, f"robots.count={SCALING_ROBOTS[0]}"])
    diffs, bare_s = [], []
    chain: dict[str, list[float]] = {"packet": [], "burst": []}
    per_event: dict[str, list[float]] = {"engine": [], "mission": []}
    observers: list[float] = []
    fid: dict[str, list[float]] = {"burst": [], "message": []}
    scale: dict[int, list[float]] = {n: [] for n in SCALING_ROBOTS}
    for r in range(repeats):
        packet_s, burst_s, d = burst_vs_packet()
        chain["packet"].append(packet_s)
        chain["burst"].append(burst_s)
        diffs.append(d)
        per_event["engine"].append(robot_cycles(10, 200).per_event_s)
        per_event["mission"].append(mission_per_event_s()[0])
        bare_s.append(bare_simpy_per_event_s(200_000))   # long enough (about 0.3 s) to time reliably
        run = observed_cycles(10, 400, "run")
        observers.append(run.per_event_s / bare_simpy_per_event_s(run.events))
        for k, v in fidelity_cpu_s(r % 2 == 0).items():
            fid[k].append(v)
        for n, v in scaling_cpu_per_event_s(r % 2 == 0).items():
            scale[n].append(v)
    speedups = [p / b for p, b in zip(chain["packet"], chain["burst"], strict=True)]
    row: dict[str, Any] = {"burst_vs_packet": min(chain["packet"]) / min(chain["burst"]),   # best against best
                           "burst_vs_packet_median": statistics.median(speedups),
                           "burst_vs_packet_spread": max(speedups) / min(speedups)}
    for name, ours_s in per_event.items():
        ratios = [o / b for o, b in zip(ours_s, bare_s, strict=True)]
        # best round against best round: a shared machine only ever adds time
        row[f"{name}_vs_simpy"] = min(ours_s) / min(bare_s)
        row[f"{name}_vs_simpy_median"] = statistics.median(ratios)
        row[f"{name}_vs_simpy_spread"] = max(ratios) / min(ratios)
    row.update({"observers_vs_simpy": statistics.median(observers),
                "observers_vs_simpy_spread": max(observers) / min(observers)})
    fid_ratios = [b / m for b, m in zip(fid["burst"], fid["message"], strict=True)]
    row.update({"burst_over_message_cpu": statistics.median(fid_ratios),
                "burst_over_message_cpu_spread": max(fid_ratios) / min(fid_ratios),
                "burst_cpu_s": statistics.median(fid["burst"]), "message_cpu_s": statistics.median(fid["message"])})
    small, large = SCALING_ROBOTS
    scale_ratios = [b / a for a, b in zip(scale[small], scale[large], strict=True)]
    row.update({"scaling_40_over_10_cpu": statistics.median(scale_ratios),
                "scaling_40_over_10_cpu_spread": max(scale_ratios) / min(scale_ratios),
                **{f"cpu_us_per_event_{n}_robots": statistics.median(scale[n]) * 1e6 for n in SCALING_ROBOTS}})
    row.update({"max_delivery_diff_s": max(diffs), "repeats": repeats})
    return row


def load_baseline() -> dict[str, Any]:
    """The committed guard figures: per ratio its ``baseline``, ``margin``, ``better`` and ``target``."""
    data: dict[str, Any] = json.loads(BASELINE.read_text(encoding="utf-8"))
    return data


def guard_failures(now: Mapping[str, Any], baseline: Mapping[str, Any]) -> list[str]:
    """The guarded ratios of ``now`` that are worse than their baseline by more than their margin.

    A ratio whose better side is ``higher`` fails below ``baseline / margin``; a ``lower`` one above
    ``baseline * margin``.

    Parameters
    ----------
    now : mapping
        A :func:`headline` row.
    baseline : mapping
        :func:`load_baseline`'s figures.

    Returns
    -------
    list of str
        One line per failing ratio (empty when every ratio holds).

    Raises
    ------
    KeyError
        If a ratio of the baseline is missing from ``now``, or a baseline entry lacks a key.
    ValueError
        If an entry's ``better`` is neither ``higher`` nor ``lower``, or its margin is below 1.
    """
    failures = []
    for name, entry in baseline["ratios"].items():
        base, margin, better = float(entry["baseline"]), float(entry["margin"]), entry["better"]
        if margin < 1.0:
            raise ValueError(f"{name}: a margin is a factor of at least 1, got {margin}")
        value = float(now[name])
        if better == "higher":
            limit = base / margin
            if value < limit:
                failures.append(f"{name} = {value:.3g}, below {limit:.3g} (baseline {base:.3g} / margin {margin:g})")
        elif better == "lower":
            limit = base * margin
            if value > limit:
                failures.append(f"{name} = {value:.3g}, above {limit:.3g} (baseline {base:.3g} x margin {margin:g})")
        else:
            raise ValueError(f"{name}: better must be 'higher' or 'lower', got {better!r}")
    return failures


@case("headline")
def headline_case() -> list[Row]:
    """The guarded ratios, with the committed baseline beside them."""
    row: Row = headline(rounds(5))
    base = load_baseline()
    for name, entry in base["ratios"].items():
        row[f"baseline_{name}"] = entry["baseline"]
    row["guard_failures"] = guard_failures(row, base)
    return [row]
