"""Recharging from the beam while a robot waits for its turn: closed-form bookkeeping with a real battery."""

from __future__ import annotations

from collections.abc import Generator
from typing import Any

import numpy as np
import pytest
import simpy

from spherex_des.agents.battery import Battery
from spherex_des.agents.mirrors import MirrorTrail
from spherex_des.events import EventLog
from spherex_des.metrics import compute_metrics
from spherex_des.units import j_to_wh
from tests.unit.test_mirror_trail import L_CORRIDOR, RHO_SITE, FakeRobot, laser_cfg, lay_two

#: Cells 3 m down the L corridor's leg, lit by the corner site (two periscope sites laid): 7.472 W.
P_LEG_W = 0.28 * 50.0 * 0.9 * 0.98 * RHO_SITE**2
LEG = (8.5, 4.5, 0.0)


class Cells:
    """A robot with a real SimPy battery (the trail's ``Charger``)."""

    def __init__(self, env: simpy.Environment, robot_id: int, xyz: tuple[float, float, float], level_wh: float,
                 survival_w: float = 0.5, rechargeable: bool = True) -> None:
        self.id = robot_id
        self.xyz = xyz
        self.alive = True
        self.battery = Battery(env, 100.0, survival_w, level_wh=level_wh, rechargeable=rechargeable,
                               log_interval_s=1e9)

    @property
    def energy_wh(self) -> float:
        return self.battery.level_wh

    @property
    def capacity_wh(self) -> float:
        return self.battery.capacity_wh

    @property
    def rechargeable(self) -> bool:
        return self.battery.rechargeable

    def draw_energy(self, power_w: float, duration_s: float) -> float:
        return self.battery.draw("other", power_w, duration_s)

    def charge(self, energy_wh: float) -> float:
        return self.battery.charge(energy_wh) if self.battery.rechargeable else 0.0


def trail_with_two_sites(**kw: Any) -> tuple[simpy.Environment, EventLog, MirrorTrail]:
    env = simpy.Environment()
    log = EventLog()
    trail = MirrorTrail(env, log, L_CORRIDOR, laser_cfg(**kw), "moon", 2, 100.0, np.random.default_rng(0), 1e5)
    trail.proc = env.process(trail.beam_schedule())
    lay_two(env, trail, FakeRobot(1, (5.5, 1.5, 0.0)), FakeRobot(2, (8.5, 1.5, 0.0)))
    return env, log, trail


def wait_for_turn(env: simpy.Environment, trail: MirrorTrail, robot: Cells, turn_at_s: float,
                  out: list[float]) -> Generator[simpy.Event, Any, None]:
    """A robot waiting for a turn that comes ``turn_at_s`` from now, charging meanwhile.

    The turn is a plain event succeeded later (like a granted ``Resource`` request, it is not triggered while
    pending; a ``Timeout`` is triggered from the start).
    """
    turn = env.event()

    def grant() -> Generator[simpy.Event, Any, None]:
        yield env.timeout(turn_at_s)
        turn.succeed()

    env.process(grant())
    out.append((yield from trail.charge_while(robot, turn)))
    yield turn


def test_charging_until_the_turn_is_power_times_time() -> None:
    env, log, trail = trail_with_two_sites()
    t0 = env.now  # 240 s: both sites laid
    robot = Cells(env, 3, LEG, level_wh=40.0)
    got: list[float] = []
    env.run(until=env.process(wait_for_turn(env, trail, robot, 1000.0, got)))
    # laser: constant power, so 1000 s (16 steps of 60 s and one of 40 s) store exactly P t
    assert trail.power_at(LEG) == pytest.approx(P_LEG_W)
    assert got == [pytest.approx(P_LEG_W * 1000.0 / 3600.0)]
    assert robot.battery.charged_wh == pytest.approx(got[0])
    # battery: launch level + charged - survival drawn
    assert robot.energy_wh == pytest.approx(40.0 + (P_LEG_W - 0.5) * 1000.0 / 3600.0)
    events = [(e.t, e.kind, e.get("reason")) for e in log if e.kind.startswith("recharge")]
    assert events == [(t0, "recharge_start", None), (t0 + 1000.0, "recharge", "turn")]
    end = next(e for e in log if e.kind == "recharge")
    assert end["duration_s"] == 1000.0 and end["mirror"] == 2
    assert end["power_w"] == pytest.approx(P_LEG_W)
    assert end["offered_wh"] == pytest.approx(end["recharged_wh"])
    m = compute_metrics(log, {})
    assert m["energy_recharged_wh"] == pytest.approx(P_LEG_W * 1000.0 / 3600.0)
    assert m["recharge_time_s"] == 1000.0


def test_charging_stops_at_capacity() -> None:
    env, log, trail = trail_with_two_sites()
    t0 = env.now
    robot = Cells(env, 3, LEG, level_wh=99.5)
    got: list[float] = []
    env.run(until=env.process(wait_for_turn(env, trail, robot, 5000.0, got)))
    # each 60 s step nets (P - survival) x 60 s: the fifth step would overfill, so the battery is full at 300 s
    net_wh = (P_LEG_W - 0.5) * 60.0 / 3600.0
    steps = int(np.ceil(0.5 / net_wh))
    assert steps == 5
    # stored = what was missing at the start + the survival draw meanwhile, not P t
    assert got == [pytest.approx(0.5 + 0.5 * steps * 60.0 / 3600.0)]
    end = next(e for e in log if e.kind == "recharge")
    assert (end.t, end["reason"]) == (t0 + steps * 60.0, "full")
    assert end["energy_left_wh"] == pytest.approx(100.0)
    assert end["offered_wh"] == pytest.approx(P_LEG_W * steps * 60.0 / 3600.0)
    assert end["recharged_wh"] < end["offered_wh"]


def test_a_primary_battery_or_a_full_threshold_takes_nothing() -> None:
    env, log, trail = trail_with_two_sites()
    primary = Cells(env, 3, LEG, level_wh=40.0, rechargeable=False)
    got: list[float] = []
    env.run(until=env.process(wait_for_turn(env, trail, primary, 1000.0, got)))
    assert got == [0.0]
    env, log, trail = trail_with_two_sites(recharge_below_fraction=0.3)
    above = Cells(env, 3, LEG, level_wh=40.0)
    env.run(until=env.process(wait_for_turn(env, trail, above, 1000.0, got)))
    assert got == [0.0, 0.0]
    assert not [e for e in log if e.kind.startswith("recharge")]


def test_out_of_sight_of_every_mirror_no_charge() -> None:
    env, log, trail = trail_with_two_sites()
    wall = Cells(env, 3, (3.5, 4.5, 0.0), level_wh=40.0)  # inside the rock below the straight run
    assert trail.visible_mirrors(wall.xyz) == []
    got: list[float] = []
    env.run(until=env.process(wait_for_turn(env, trail, wall, 1000.0, got)))
    assert got == [0.0]
    assert not [e for e in log if e.kind.startswith("recharge")]


def test_one_robot_in_the_beam_at_a_time() -> None:
    env, log, trail = trail_with_two_sites()
    t0 = env.now
    first = Cells(env, 3, LEG, level_wh=99.5)
    second = Cells(env, 4, (8.5, 5.5, 0.0), level_wh=50.0)
    got: list[float] = []
    done = env.process(wait_for_turn(env, trail, first, 5000.0, got))
    env.process(wait_for_turn(env, trail, second, 1000.0, got))
    env.run(until=done)
    starts = [(e.t, e.robot) for e in log if e.kind == "recharge_start"]
    ends = [(e.t, e.robot, e["reason"]) for e in log if e.kind == "recharge"]
    # the second robot waits for the beam until the first is full (300 s), then charges until its turn
    assert starts == [(t0, 3), (t0 + 300.0, 4)]
    assert ends == [(t0 + 300.0, 3, "full"), (t0 + 1000.0, 4, "turn")]
    assert got[1] == pytest.approx(trail.power_at(second.xyz) * 700.0 / 3600.0)


SUN_UP_AND_DOWN = [{"t_s": 0.0, "elevation_deg": 40.0}, {"t_s": 1000.0, "elevation_deg": 60.0},
                   {"t_s": 2000.0, "elevation_deg": 40.0}]


def sun_trail(schedule: list[dict[str, float]]) -> tuple[simpy.Environment, EventLog, MirrorTrail]:
    env = simpy.Environment()
    log = EventLog()
    cfg = laser_cfg(source="sun", min_elevation_deg=50.0, sun_azimuth_deg=0.0, sun_schedule=schedule)
    trail = MirrorTrail(env, log, L_CORRIDOR, cfg, "moon", 2, 100.0, np.random.default_rng(0), 4000.0)
    trail.proc = env.process(trail.beam_schedule())
    return env, log, trail


def test_no_recharge_while_the_sun_is_down() -> None:
    env, log, trail = sun_trail([{"t_s": 0.0, "elevation_deg": 40.0}])
    robot = Cells(env, 1, (5.5, 1.5, 0.0), level_wh=40.0)
    got: list[float] = []
    env.process(wait_for_turn(env, trail, robot, 3000.0, got))
    env.run(until=4000.0)
    robot.battery.settle()
    assert got == [0.0]
    assert robot.battery.charged_wh == 0.0
    assert [e.kind for e in log] == ["beam_change"]  # dark from the start, no session
    assert robot.energy_wh == pytest.approx(40.0 - 0.5 * 4000.0 / 3600.0)


def test_charging_only_while_the_sun_lights_the_entrance_mirror() -> None:
    env, log, trail = sun_trail(SUN_UP_AND_DOWN)
    robot = Cells(env, 1, (5.5, 1.5, 0.0), level_wh=40.0, survival_w=0.0)
    got: list[float] = []
    env.process(wait_for_turn(env, trail, robot, 3000.0, got))
    env.run(until=4000.0)
    robot.battery.settle()
    changes = [(e.t, e["lit"]) for e in log if e.kind == "beam_change"]
    assert changes == [(0.0, False), (500.0, True), (1500.0, False)]
    sessions = [(e.t, e.kind, e.get("reason")) for e in log if e.kind.startswith("recharge")]
    assert sessions == [(500.0, "recharge_start", None), (1500.0, "recharge", "dark")]
    # reference: fine midpoint integration of the cells' power over the lit hours only
    ts = np.linspace(500.0, 1500.0, 2001)
    mid = 0.5 * (ts[1:] + ts[:-1])
    ref_wh = j_to_wh(sum(trail.power_at(robot.xyz, t) for t in mid) * (ts[1] - ts[0]))
    assert ref_wh > 0.0
    assert got[0] == pytest.approx(ref_wh, rel=1e-3)
    assert robot.energy_wh == pytest.approx(40.0 + got[0])
    assert trail.power_at(robot.xyz, 1600.0) == 0.0


def test_mission_end_books_an_open_session() -> None:
    env, log, trail = trail_with_two_sites()
    t0 = env.now
    robot = Cells(env, 3, LEG, level_wh=40.0)
    env.process(wait_for_turn(env, trail, robot, 5000.0, []))
    env.run(until=t0 + 90.0)  # mid-step: 60 s booked, 30 s not yet
    assert trail.end_session(robot, "mission end") == pytest.approx(P_LEG_W * 90.0 / 3600.0)
    assert trail.end_session(robot, "mission end") == 0.0  # closed once
    end = [e for e in log if e.kind == "recharge"]
    assert [(e.t, e["reason"]) for e in end] == [(t0 + 90.0, "mission end")]
    assert robot.battery.charged_wh == pytest.approx(end[0]["recharged_wh"])


def test_a_robot_lost_while_charging_closes_its_session() -> None:
    env, log, trail = trail_with_two_sites()
    t0 = env.now
    robot = Cells(env, 3, LEG, level_wh=40.0)
    proc = env.process(wait_for_turn(env, trail, robot, 5000.0, []))

    def lose() -> Generator[simpy.Event, Any, None]:
        yield env.timeout(130.0)
        robot.alive = False
        robot.battery.stop()
        proc.interrupt("lost")

    env.process(lose())
    with pytest.raises(simpy.Interrupt):
        env.run()
    end = [e for e in log if e.kind == "recharge"]
    assert [(e.t, e["reason"]) for e in end] == [(t0 + 130.0, "lost")]
    assert end[0]["recharged_wh"] == pytest.approx(P_LEG_W * 120.0 / 3600.0)  # two full steps before the loss
    assert trail.beam.count == 0  # the beam is free for the others


def test_mirrors_beyond_the_recharge_range_do_not_aim_at_the_cells() -> None:
    env, log, trail = trail_with_two_sites(recharge_range_m=3.5)
    far = Cells(env, 3, (8.5, 5.5, 0.0), level_wh=40.0)  # 4 m from the corner site, its only mirror in sight
    near = Cells(env, 4, LEG, level_wh=40.0)  # 3 m from it
    got: list[float] = []
    env.run(until=env.process(wait_for_turn(env, trail, far, 600.0, got)))
    assert got == [0.0]
    env.run(until=env.process(wait_for_turn(env, trail, near, 600.0, got)))
    assert got[1] == pytest.approx(P_LEG_W * 600.0 / 3600.0)
    assert [e.robot for e in log if e.kind == "recharge"] == [4]
