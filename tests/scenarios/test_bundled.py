"""Every bundled scenario runs (briefly) and keeps the run's invariants."""

from __future__ import annotations

import numpy as np
import pytest

from spherex_des import load_scenario, simulate
from spherex_des.events import Event
from spherex_des.scenario import bundled_names

BRIEF = ["mission.max_iterations=2"]


def positions_after_each_hop(events: list[Event]) -> list[dict[int, np.ndarray]]:
    pos: dict[int, np.ndarray] = {}
    frames = []
    for ev in events:
        if ev.kind == "robot_deployed":
            pos[ev.robot] = np.asarray(ev["at"], dtype=float)  # type: ignore[index]
        elif ev.kind == "hop":
            pos[ev.robot] = np.asarray(ev["to"], dtype=float)  # type: ignore[index]
            frames.append(dict(pos))
    return frames


@pytest.mark.parametrize("name", bundled_names())
def test_bundled_scenario_runs_briefly(name: str) -> None:
    scenario = load_scenario(name, BRIEF)
    result = simulate(scenario)
    m = result.metrics
    assert m["scenario"] == name and m["seed"] == scenario.seed
    assert m["hops"] > 0 and 0.0 < m["coverage_fraction"] <= 1.0
    assert m["bytes_generated"] == m["bytes_delivered"] + m["bytes_dropped"] + m["bytes_in_flight"]
    assert m["propellant_used_kg"] > 0.0
    kinds = [e.kind for e in result.events]
    assert kinds[0] == "mission_start" and kinds[-1] == "mission_end"
    times = [e.t for e in result.events]
    assert times == sorted(times)
    for ev in result.events:
        if ev.kind == "hop":
            assert ev["propellant_left_kg"] >= 0.0
            assert ev["distance_m"] <= scenario.robots.hop_range_m + 1e-9


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_connected_mode_keeps_every_robot_linked_to_the_base(seed: int) -> None:
    scenario = load_scenario("paper_case1", ["cave.resolution_m=0.04", "robots.count=6", "mission.max_iterations=6"])
    result = simulate(scenario, seed=seed)
    base = np.array([*scenario.cave.entrance_xy_m, 0.0])
    r = scenario.comms.range_m
    frames = positions_after_each_hop(result.events)
    assert frames
    for frame in frames:
        nodes = [base, *frame.values()]
        reached = {0}
        frontier = [0]
        while frontier:
            i = frontier.pop()
            for j, p in enumerate(nodes):
                if j not in reached and np.linalg.norm(nodes[i] - p) <= r:
                    reached.add(j)
                    frontier.append(j)
        assert len(reached) == len(nodes)


def test_no_landing_in_rock() -> None:
    from spherex_des.cave.generators import build_cave
    from spherex_des.rng import RandomStreams

    scenario = load_scenario("lunar_pit", BRIEF)
    result = simulate(scenario)
    cave = build_cave(scenario.cave, RandomStreams(scenario.seed)["terrain"])
    for ev in result.events:
        if ev.kind == "hop":
            x, y, _ = ev["to"]
            assert not cave.is_rock(x, y)


def test_exact_opening_trace() -> None:
    scenario = load_scenario("paper_case2", ["cave.resolution_m=0.05", "robots.count=2", "mission.max_iterations=1",
                                             "robots.scan_duration_s=20", "robots.plan_duration_s=1"])
    events = simulate(scenario, seed=4).events
    head = [(e.t, e.kind, e.robot) for e in events[:7]]
    assert head == [
        (0.0, "mission_start", None),
        (0.0, "robot_deployed", 1),
        (0.0, "robot_deployed", 2),
        (20.0, "scan", 1),  # both robots scan on landing, in parallel
        (20.0, "msg_created", 1),
        (20.0, "scan", 2),
        (20.0, "msg_created", 2),
    ]
    # the first scans reach the base while robot 1 scans again (transport events are checked elsewhere)
    moves = [e for e in events[7:] if e.kind not in ("msg_forwarded", "msg_delivered")][:5]
    assert [e.kind for e in moves] == ["hop", "localized", "scan", "msg_created", "hop"]
    hop1, fix1, scan1, _, hop2 = moves
    assert fix1.t == hop1.t and fix1.robot == 1  # the landing is measured by a stationary neighbour
    g = scenario.body.g_mps2
    turn_s = scenario.robots.attitude_time_s
    # robot 1 plans for 1 s, points its thruster, then flies the 45-degree hop: tau = sqrt(2 d / g)
    assert (hop1.kind, hop1.robot) == ("hop", 1)
    assert hop1.t == pytest.approx(21.0 + turn_s + np.sqrt(2 * hop1["distance_m"] / g), abs=1e-9)
    assert (scan1.kind, scan1.t) == ("scan", pytest.approx(hop1.t + 20.0, abs=1e-9))
    # one robot hops at a time: robot 2's turn starts when robot 1's scan ends
    assert (hop2.kind, hop2.robot) == ("hop", 2)
    assert hop2.t == pytest.approx(scan1.t + 1.0 + turn_s + np.sqrt(2 * hop2["distance_m"] / g), abs=1e-9)
