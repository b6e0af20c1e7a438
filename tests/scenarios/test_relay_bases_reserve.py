"""Relay bases with a reserve (``relays.bases.strategy: reserve``) in a straight 600 m tube, 12 robots, a base every
150 m: the team reaches the end; parked robots draw only their survival power (and their wake-up windows) and never
move; transit legs cost their closed form; released robots hand their data on; no base is refused."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from spherex_des import load_scenario
from spherex_des.agents.reserve import wake_time_s
from spherex_des.events import Event
from spherex_des.simulation import RunResult, simulate

TUBE = """\
name: tube600_reserve
seed: 5
body: {name: moon}
cave:
  generator: lava_tube
  length_m: 600.0
  width_m: 16.0
  resolution_m: 0.5
  ceiling_height_m: 12.0
  entrance_xy_m: [4.0, 8.0]
  skylight_depth_m: 40.0
  min_width_m: 6.0
  max_width_m: 8.0
  bend_amplitude_m: 0.0
  rubble_per_100m: 0.0
robots:
  count: 12
  hop_range_m: 7.0
  vision_radius_m: 6.0
  scan_duration_s: 10.0
  start_spacing_m: 0.8
comms:
  link_model: disk
  range_m: 20.0
  rate_model: fixed
  rate_bps: 1000000.0
  data_product_bytes: 32768
  fidelity: message
planner:
  mode: connected
  distance_step_m: 0.5
mission:
  duration_s: 2000000.0
  max_iterations: 5000
relays:
  bases:
    enabled: true
    spacing_m: 150.0
    strategy: reserve
    lay_duration_s: 60.0
"""


@pytest.fixture(scope="module")
def tube(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("reserve") / "tube600.yaml"
    path.write_text(TUBE)
    return path


@pytest.fixture(scope="module")
def run(tube: Path) -> RunResult:
    return simulate(load_scenario(tube, []))


def _of(events: list[Event], robot: int) -> list[Event]:
    return [ev for ev in events if ev.robot == robot]


def test_the_team_maps_the_whole_tube_laying_every_base_it_needs(run: RunResult) -> None:
    m = run.metrics
    assert m["stop_reason"] == "coverage target reached"
    assert m["max_depth_m"] > 580.0
    assert m["bases_laid"] == 3 + 1   # every 150 m of depth: at about 150, 300, 450 and 600 m less the start
    assert not [ev for ev in run.events if ev.kind == "base_refused"]
    assert m["transit_legs"] > 0 and m["reserve_calls"] >= m["transit_legs"]
    assert m["messages_dropped"] == 0 and m["messages_delivered"] == m["messages_sent"]


def test_robots_beyond_the_front_team_park_at_deployment_and_draw_only_survival_and_listening(run: RunResult) -> None:
    sc = run.scenario
    r, b = sc.robots, sc.relays.bases
    front = math.ceil(b.spacing_m / sc.comms.range_m) + 2
    assert front == 10
    end_s = run.metrics["sim_time_s"]
    for rid in range(front + 1, r.count + 1):
        evs = _of(run.events, rid)
        kinds = {ev.kind for ev in evs}
        if "reserve_called" in kinds:
            continue   # (this run never calls them: the front team is never short)
        assert kinds == {"robot_deployed", "radio_off", "parked", "survival_power", "reserve_listen"}, rid
        parked = next(ev for ev in evs if ev.kind == "parked")
        assert parked.t == 0.0 and parked["held_bytes"] == 0   # no scan at deployment: nothing to hand on
        survival = sum(ev["energy_wh"] for ev in evs if ev.kind == "survival_power")
        assert survival == pytest.approx(r.survival_power_w * end_s / 3600.0, rel=1e-9)
        listen = [ev for ev in evs if ev.kind == "reserve_listen"]
        wakes = math.floor(end_s / b.reserve_wake_interval_s)
        assert sum(ev["wakeups"] for ev in listen) == wakes
        assert sum(ev["energy_wh"] for ev in listen) == pytest.approx(
            wakes * b.reserve_listen_s * r.radio_rx_power_w / 3600.0, rel=1e-12)
    assert not [ev for ev in run.events if ev.kind == "plan" and ev.robot is not None and ev.robot > front
                and not any(e.kind == "reserve_called" for e in _of(run.events, ev.robot))]


def test_a_parked_robot_never_hops_scans_or_sends_between_parking_and_its_call(run: RunResult) -> None:
    state: dict[int, str] = {}
    for ev in run.events:
        rid = ev.robot
        if rid is None:
            continue
        if ev.kind == "parked":
            state[rid] = "parked"
        elif ev.kind == "reserve_called":
            state[rid] = "called"
        elif ev.kind == "transit_end":
            state[rid] = "front"
        elif state.get(rid) == "parked":
            assert ev.kind in ("survival_power", "reserve_listen"), ev


def test_every_transit_leg_costs_its_rolled_distance_over_the_roll_speed(run: RunResult) -> None:
    r = run.scenario.robots
    legs = [ev for ev in run.events if ev.kind == "transit"]
    assert legs
    for ev in legs:
        assert ev["hops"] == 0 and ev["propellant_kg"] == 0.0   # a level floor: every step rolled
        assert ev["duration_s"] == pytest.approx(ev["roll_m"] / r.roll_speed_mps, rel=1e-12)
        assert ev["energy_split_wh"]["roll"] == pytest.approx(r.roll_power_w * ev["duration_s"] / 3600.0, rel=1e-12)
        assert ev["energy_wh"] == pytest.approx(ev["energy_split_wh"]["roll"], rel=1e-12)
        crow = math.hypot(ev["to"][0] - ev["from"][0], ev["to"][1] - ev["from"][1])
        assert ev["roll_m"] >= crow - 1e-9   # never shorter than the straight line
    assert run.metrics["transit_distance_m"] == pytest.approx(sum(ev["roll_m"] for ev in legs))


def test_released_robots_leave_the_mesh_only_once_their_data_has_left_them(run: RunResult) -> None:
    laid = [ev for ev in run.events if ev.kind == "base_laid"]
    released = {rid for ev in laid for rid in ev["released"]}
    assert released
    off = [ev for ev in run.events if ev.kind == "radio_off"]
    assert {ev.robot for ev in off} >= released
    assert all(ev["held_bytes"] == 0 and not ev["on_mesh"] for ev in off)   # the hand-on never timed out here
    # each released robot's leg starts after its base was laid and no message it created is lost
    for ev in run.events:
        if ev.kind == "transit" and ev.robot in released:
            start_s = ev.t - ev["duration_s"]
            assert any(b.t <= start_s + 1e-9 and ev.robot in b["released"] for b in laid)


def test_with_no_time_to_hand_on_the_data_waits_with_the_parked_robot_and_is_not_dropped(tube: Path) -> None:
    # a slow band (30 kbit/s): released robots still hold messages when they leave at once
    res = simulate(load_scenario(tube, ["relays.bases.handoff_timeout_s=0", "comms.rate_bps=30000"]))
    m = res.metrics
    assert m["messages_dropped"] == 0
    assert m["messages_sent"] == m["messages_delivered"] + m["messages_in_flight"]   # the rest held, in the count
    assert not [ev for ev in res.events if ev.kind == "base_refused"]
    holding = [ev for ev in res.events if ev.kind == "radio_off" and ev["held_bytes"] > 0]
    assert holding and all(ev["on_mesh"] for ev in holding)   # silent on the mesh, its data held, not dropped


def test_at_the_end_of_exploration_parked_robots_hand_in_what_they_hold_and_the_drain_delivers_it(tube: Path) -> None:
    res = simulate(load_scenario(tube, ["relays.bases.handoff_timeout_s=0", "comms.rate_bps=30000"]))
    m = res.metrics
    assert m["messages_dropped"] == 0 and m["messages_in_flight"] == 0
    assert m["messages_delivered"] == m["messages_sent"]
    (end,) = [ev for ev in res.events if ev.kind == "exploration_end"]
    ons = [ev for ev in res.events if ev.kind == "radio_on"]
    assert ons and all(ev.t >= end.t and ev["held_bytes"] > 0 for ev in ons)
    interval_s = load_scenario(tube, []).relays.bases.reserve_wake_interval_s
    told = on_way = 0
    for on in ons:
        mine = [ev for ev in res.events if ev.robot == on.robot and ev.t <= on.t]
        last_park = [ev for ev in mine if ev.kind == "parked"][-1]
        wake_s, _ = wake_time_s(last_park.t, end.t, interval_s)   # a parked robot hears the end at its next wake-up
        if any(ev.kind == "reserve_listen" and ev.t == wake_s for ev in mine):
            told += 1
            legs = [ev for ev in mine if ev.kind == "transit" and ev.t > wake_s]
            assert all(ev.fields.get("reason") == "hand_in" for ev in legs)   # to the newest base, radios on there
            assert on.t == pytest.approx(wake_s + sum(ev["duration_s"] for ev in legs), abs=1e-6)
        else:   # called forward before the end, its leg ended behind the last base: it hands in on arrival
            on_way += 1
            assert [ev for ev in mine if ev.kind == "transit"][-1].t == on.t
    assert told and on_way


def test_a_relay_lost_in_the_chain_does_not_get_the_next_base_refused(tube: Path) -> None:
    # robot 4 relays in the chain to Base 2 when it is lost, shortly before Base 3 is due (about 6,290 s)
    res = simulate(load_scenario(tube, ["faults=[{kind: robot_loss, robot: 4, t_s: 6200.0}]"]))
    assert [ev.robot for ev in res.events if ev.kind == "robot_lost"] == [4]
    assert not [ev for ev in res.events if ev.kind == "base_refused"]
    assert res.metrics["bases_laid"] == 4 and res.metrics["stop_reason"] == "coverage target reached"
