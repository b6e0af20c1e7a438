"""Optical links along the mirror trail: their own medium in the scheduler, edges in the router and the
mesh, connectivity for the planner, localization resets at mirrors and the handover of tiles."""

from __future__ import annotations

import math
from collections.abc import Hashable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import networkx as nx
import numpy as np
import pytest
import simpy

from spherex_des.agents.mirrors import MirrorTrail
from spherex_des.comms.analysis.chain import chain_config
from spherex_des.comms.analysis.pipeline import pipeline_time_s
from spherex_des.comms.radio.routing import OpticalHop, add_optical_edges, is_optical, next_hops
from spherex_des.comms.radio.scheduler import allocate_shares
from spherex_des.comms.radio.tx_power import RadioDraw, RadioPower, tx_energy_j
from spherex_des.comms.transport import Mesh
from spherex_des.events import EventLog
from spherex_des.metrics import compute_metrics
from spherex_des.planning.connectivity import LinkCheck, OpticalAdjacency, disk_model
from spherex_des.planning.localization import Pose, RelativeLocalizer
from tests.unit.test_mirror_trail import FakeRobot, laser_cfg, lay_two, make
from tests.unit.test_relay_sight import ascii_map

RF_BPS = 200_000.0
OPTICAL_BPS = 1_000_000.0


@dataclass(frozen=True)
class Link:
    a: Hashable
    b: Hashable
    rate_bps: float
    path_m: float
    loss_db: float = 1.0
    per: float = 0.0


# -- scheduler --------------------------------------------------------------------------------------
def test_optical_sender_takes_no_resource_units() -> None:
    cfg = chain_config(RF_BPS, channel="ofdma")
    data = dict.fromkeys(["a", "b", "o", "p"], 1024.0)   # every sender has packets queued
    radio = [("a", "r"), ("b", "r")]
    alone = allocate_shares(radio, data, cfg)
    both = allocate_shares([*radio, ("o", OpticalHop("base0"))], data, cfg)
    assert alone == {"a": 0.5, "b": 0.5}
    assert both == {"a": 0.5, "b": 0.5, "o": 1.0}
    # two optical senders time-share the one optical path; the radio shares stay as they were
    two = allocate_shares([*radio, ("o", OpticalHop("base0")), ("p", OpticalHop("base0"))], data, cfg)
    assert two == {"a": 0.5, "b": 0.5, "o": 0.5, "p": 0.5}
    assert allocate_shares([("o", OpticalHop("base0"))], data, chain_config(RF_BPS, channel="per_link")) == {"o": 1.0}
    # an optical sender with nothing queued holds no share of the path (work-conserving), nor radio units
    idle = allocate_shares([*radio, ("o", OpticalHop("base0")), ("p", OpticalHop("base0"))], {**data, "p": 0.0}, cfg)
    assert idle == {"a": 0.5, "b": 0.5, "o": 1.0}
    equal = chain_config(RF_BPS, channel="ofdma", scheduler="equal")
    assert allocate_shares([*radio, ("o", OpticalHop("base0"))], {}, equal) == both


def test_optical_hop_is_the_plain_name() -> None:
    hop = OpticalHop("base0")
    assert hop == "base0" and hash(hop) == hash("base0") and str(hop) == "base0"
    assert type(str(hop)) is str
    assert is_optical(hop) and not is_optical("base0")
    assert {"base0": 1}[hop] == 1


# -- router -----------------------------------------------------------------------------------------
def test_router_uses_an_optical_edge_where_it_exists() -> None:
    cfg = chain_config(RF_BPS)
    g = nx.Graph()
    g.add_edge(2, "base0", distance_m=1.0, path_loss_db=60.0, rate_bps=RF_BPS, per=0.0, packet_bits=1024.0,
               medium="rf")
    g.add_node(1)
    assert next_hops(g, "base0", "hops")[0] == {2: "base0"}
    add_optical_edges(g, [Link(1, "base0", OPTICAL_BPS, 80.0, loss_db=2.5, per=0.01)], cfg)
    edge = g.edges[1, "base0"]
    assert edge["medium"] == "optical" and edge["rate_bps"] == OPTICAL_BPS
    assert edge["distance_m"] == 80.0 and edge["path_loss_db"] == 2.5 and edge["per"] == 0.01
    nxt, _ = next_hops(g, "base0", "hops")
    assert nxt == {1: "base0", 2: "base0"}
    assert is_optical(nxt[1]) and not is_optical(nxt[2])
    # where a radio edge joins the same pair, the cheaper one is kept (signal cost: the loss in dB)
    add_optical_edges(g, [Link(2, "base0", OPTICAL_BPS, 5.0, loss_db=3.0)], chain_config(RF_BPS,
                                                                                          routing_weight="signal"))
    assert g.edges[2, "base0"]["medium"] == "optical"
    add_optical_edges(g, [Link(2, "base0", OPTICAL_BPS, 5.0, loss_db=90.0)], chain_config(RF_BPS,
                                                                                           routing_weight="signal"))
    assert g.edges[2, "base0"]["path_loss_db"] == 3.0


# -- mesh -------------------------------------------------------------------------------------------
def run_mesh(fidelity: str, optical_on: bool, size_bytes: int = 40_000, radio_power: RadioPower | None = None,
             drawn: dict[Hashable, list[RadioDraw]] | None = None, **comms: object) -> tuple[EventLog, Mesh]:
    """Base 0 at the origin, an RF chain 3 -> 2 -> base0 (1 m links) and robot 1 50 m away on the trail."""
    env = simpy.Environment()
    log = EventLog()
    cfg = chain_config(RF_BPS, fidelity=fidelity, channel="ofdma", **comms)

    def optical(positions: Mapping[Hashable, Sequence[float]]) -> list[Link]:
        return [Link(1, "base0", OPTICAL_BPS, 50.0)] if optical_on and 1 in positions else []

    def draw_energy(node: Hashable, draw: RadioDraw) -> float:
        if drawn is not None:
            drawn.setdefault(node, []).append(draw)
        return draw.power_w * draw.duration_s / 3600.0

    mesh = Mesh(env, log, cfg, (), draw_energy, None, np.random.default_rng(0), optical=optical,
                radio_power=radio_power)
    for node, xyz in (("base0", (0.0, 0.0, 0.0)), (2, (1.0, 0.0, 0.0)), (3, (1.7, 0.7, 0.0)), (1, (50.0, 0.0, 0.0))):
        mesh.add_node(node, xyz)
    mesh.send(3, "base0", size_bytes)
    if optical_on:
        mesh.send(1, "base0", size_bytes)
    env.run()
    return log, mesh


@pytest.mark.parametrize("fidelity", ["packet", "burst"])
def test_optical_link_is_not_slowed_by_radio_traffic(fidelity: str) -> None:
    size = 40_000
    with_optical, mesh = run_mesh(fidelity, True, size)
    radio_only, _ = run_mesh(fidelity, False, size)
    done = {e["src"]: e.t for e in with_optical if e.kind == "msg_delivered"}
    # the optical message crosses its one link at the full optical rate, closed form
    assert done["1"] == pytest.approx(pipeline_time_s(1, size, 1024, OPTICAL_BPS), abs=1e-9)
    # ...and the radio message is exactly as fast as with no optical traffic at all
    rf_alone = [e.t for e in radio_only if e.kind == "msg_delivered"]
    assert done["3"] == pytest.approx(rf_alone[0], abs=1e-9)
    media = {(e["node"], e["medium"]) for e in with_optical if e.kind == "msg_forwarded"}
    assert media == {("1", "optical"), ("3", "rf"), ("2", "rf")}
    metrics = compute_metrics(list(with_optical), {})
    assert metrics["optical_bytes"] == size and metrics["optical_hops"] == 1
    assert mesh.delivered_bytes == 2 * size


@pytest.mark.parametrize("fidelity", ["packet", "burst"])
@pytest.mark.parametrize("model", ["on_air", "elapsed"])
def test_an_optical_sender_draws_its_terminal_power_for_its_time_on_the_path(fidelity: str, model: str) -> None:
    size = 40_000
    terminal = RadioPower(model, 1.5, 0.3, 0.5, optical_tx_w=0.5)   # type: ignore[arg-type]
    drawn: dict[Hashable, list[RadioDraw]] = {}
    log, _ = run_mesh(fidelity, True, size, terminal, drawn, tx_energy_model=model)
    alone_s = pipeline_time_s(1, size, 1024, OPTICAL_BPS)   # alone on the trail's one path: on the air throughout
    (draw,) = drawn[1]
    assert draw.power_w == 0.5
    assert draw.duration_s == pytest.approx(alone_s, rel=1e-12)
    (optical,) = [e for e in log if e.kind == "msg_forwarded" and e["medium"] == "optical"]
    assert optical["energy_wh"] == pytest.approx(0.5 * alone_s / 3600.0, rel=1e-12)
    # the radio senders keep the radio's draws, exactly as with the radio model for the optical sender
    radio_drawn: dict[Hashable, list[RadioDraw]] = {}
    run_mesh(fidelity, True, size, RadioPower(model, 1.5, 0.3, 0.5), radio_drawn,   # type: ignore[arg-type]
             tx_energy_model=model)
    assert radio_drawn[2] == drawn[2] and radio_drawn[3] == drawn[3]
    assert radio_drawn[1][0].power_w == 1.5 and radio_drawn[1][0].duration_s == pytest.approx(alone_s, rel=1e-12)


@pytest.mark.parametrize("model", ["on_air", "elapsed"])
def test_a_message_sent_partly_on_radio_partly_on_the_trail_is_charged_per_medium(model: str) -> None:
    """A route that changes medium mid-message: each stretch at the draw of the medium it was sent on."""
    drawn: dict[Hashable, list[RadioDraw]] = {}
    terminal = RadioPower(model, 1.5, 0.3, 0.5, optical_tx_w=0.5)   # type: ignore[arg-type]
    _, mesh = run_mesh("burst", False, 1, terminal, drawn, tx_energy_model=model)
    drawn.clear()
    # 30 s elapsed in all, 12 s of it on the air; of those, 10 s elapsed and 4 s on the air on the trail; 9
    # band-seconds, 4 of them optical (a whole path held for its time on the air)
    wh = mesh._charge_sender(3, 30.0, 12.0, 9.0, (10.0, 4.0))
    radio, laser = drawn[3]
    if model == "on_air":
        assert radio == RadioDraw(tx_energy_j(8.0, 5.0, 0.3, 1.5) / 8.0, 8.0) and laser == RadioDraw(0.5, 4.0)
        assert wh == pytest.approx((tx_energy_j(8.0, 5.0, 0.3, 1.5) + 0.5 * 4.0) / 3600.0, rel=1e-12)
    else:
        assert radio == RadioDraw(1.5, 20.0) and laser == RadioDraw(0.5, 10.0)
    # the radio model, or nothing sent on the trail: one draw at the radio's, as before
    drawn.clear()
    mesh._charge_sender(3, 30.0, 12.0, 9.0, None)
    assert drawn[3] == [terminal.tx_draw(30.0, 12.0, 9.0)]


def test_the_optical_draw_is_the_on_level_over_the_wall_plug_efficiency() -> None:
    from spherex_des.scenario import load_scenario
    from spherex_des.world import radio_power_of

    s = load_scenario("lunar_pit_mirrors", ["relays.optical_tx_power_w=0.15", "relays.optical_tx_efficiency=0.25"])
    assert radio_power_of(s).optical_tx_w == pytest.approx(0.6)
    assert radio_power_of(load_scenario("lunar_pit_mirrors", ["relays.optical_energy=radio"])).optical_tx_w is None
    assert radio_power_of(load_scenario("lunar_pit_mirrors", [])).optical_tx_w == pytest.approx(0.1 / 0.2)


def test_refresh_topology_adds_a_link_that_appears_without_a_move() -> None:
    env = simpy.Environment()
    log = EventLog()
    links: list[Link] = []
    mesh = Mesh(env, log, chain_config(RF_BPS), (), lambda n, d: 0.0, optical=lambda pos: list(links))
    mesh.add_node("base0", (0.0, 0.0, 0.0))
    mesh.add_node(1, (50.0, 0.0, 0.0))
    mesh.send(1, "base0", 10_000)
    assert 1 not in mesh.connected_to("base0")
    links.append(Link(1, "base0", OPTICAL_BPS, 50.0))
    mesh.refresh_topology()
    assert 1 in mesh.connected_to("base0")
    env.run()
    assert [e.kind for e in log if e.kind in ("msg_held", "msg_delivered")] == ["msg_held", "msg_delivered"]


# -- planner ----------------------------------------------------------------------------------------
def test_link_check_counts_optical_paths_to_the_base() -> None:
    rf = disk_model(20.0)
    fixed = np.array([[0.0, 0.0, 0.0], [15.0, 0.0, 0.0]])  # the base (anchor 0) and one relay
    mover = np.array([30.0, 0.0, 0.0])  # linked through the relay
    far = np.array([[50.0, 0.0, 0.0], [33.0, 0.0, 0.0]])
    assert LinkCheck(fixed, mover, rf, 0).allows(far).tolist() == [False, True]

    def reach(points: np.ndarray, mover_xyz: np.ndarray | None) -> np.ndarray:
        return np.asarray(points)[:, 0] >= 45.0  # a mirror serves x >= 45 m

    optical = OpticalAdjacency(rf, reach)
    assert (optical(far) == rf(far)).all()  # called, it is the radio model
    assert LinkCheck(fixed, mover, optical, 0).allows(far).tolist() == [True, True]
    # the mover bridges a radio-only relay (90 m) to one linked optically (60 m, a mirror serves x <= 65 m):
    # it may only go where it still touches both, and its own optical path does not help the 90 m relay
    lone = np.array([[0.0, 0.0, 0.0], [60.0, 0.0, 0.0], [90.0, 0.0, 0.0]])
    check = LinkCheck(lone, np.array([75.0, 0.0, 0.0]),
                      OpticalAdjacency(rf, lambda p, m: np.asarray(p)[:, 0] <= 65.0), 0)
    assert check.allows(np.array([[50.0, 0.0, 0.0], [80.0, 0.0, 0.0], [82.0, 0.0, 0.0]])).tolist() == [
        False, True, False]
    # swarm mode ignores the base and its optical paths
    assert LinkCheck(fixed, mover, optical, None).allows(far).tolist() == [False, True]


def test_trail_reach_matches_its_optical_links() -> None:
    env, _log, trail = make(laser_cfg(optical_range_m=3.5))
    lay_two(env, trail, FakeRobot(1, (5.5, 1.5, 0.0)), FakeRobot(2, (8.5, 1.5, 0.0)))
    pts = np.array([[8.5, 4.5, 0.0], [8.5, 5.5, 0.0], [3.5, 1.5, 0.0], [6.5, 1.5, 0.0]])
    # (8.5, 5.5) is 4 m from the corner site: beyond the 3.5 m reach
    assert trail.optical_reach(pts).tolist() == [True, False, True, True]
    links = trail.optical_links({i: tuple(p) for i, p in enumerate(pts.tolist())})
    assert sorted(ln.a for ln in links) == [0, 2, 3]
    loss = {ln.a: ln.loss_db for ln in links}
    # mirror 2 (two periscope sites and the entrance): five bounces at 0.9 x 0.98
    assert loss[0] == pytest.approx(-10.0 * 5 * math.log10(0.9 * 0.98))
    assert not trail.can_extend(1, (3.5, 1.5, 0.0))  # behind the last site
    # a straight corridor and only the entrance mirror: a robot 8 m in can extend the trail where it stands,
    # and the site it would lay serves a point 14 m in, beyond the 10 m reach of the entrance mirror
    straight = ascii_map(["#" * 40, "#" + "." * 38 + "#", "#" * 40])
    straight.entrance_xy_m = (1.5, 1.5)
    line = MirrorTrail(simpy.Environment(), EventLog(), straight, laser_cfg(optical_range_m=10.0), "moon", 1, 100.0,
                       np.random.default_rng(0), 1e4)
    ahead = np.array([[15.5, 1.5, 0.0]])
    assert line.optical_reach(ahead).tolist() == [False]
    assert line.can_extend(1, (9.5, 1.5, 0.0))
    assert line.optical_reach(ahead, (9.5, 1.5, 0.0), can_lay=True).tolist() == [True]
    assert line.optical_reach(ahead, (4.5, 1.5, 0.0), can_lay=True).tolist() == [False]  # 11 m from that site
    assert not line.can_extend(None, (9.5, 1.5, 0.0))


# -- localization -----------------------------------------------------------------------------------
def test_landmark_fix_resets_the_chain_and_the_error() -> None:
    loc = RelativeLocalizer(np.random.default_rng(1), 0.0, 0.0, 0.0)
    loc.place("base1", 0.0, 0.0)
    loc.place(7, 12.0, 3.0, chain=1)
    loc.add_landmark(("mirror", 0), "base1")
    # a long chain of fixes has put robot 7 two metres off
    loc.truth[7] = Pose(12.0, 3.0, 0.4, 0)
    loc.estimate[7] = Pose(13.5, 4.0, 0.3, 6)
    fix = loc.landmark_fix(7, [("mirror", 0)])
    assert fix is not None and fix.observer == ("mirror", 0)
    assert fix.error_m == pytest.approx(0.0, abs=1e-12)  # noiseless: the landmark is surveyed
    assert (loc.estimate[7].x_m, loc.estimate[7].y_m, loc.estimate[7].chain) == pytest.approx((12.0, 3.0, 1))
    assert fix.range_m == pytest.approx(math.hypot(12.0, 3.0))
    # no landmark with a shorter chain: nothing changes
    assert loc.landmark_fix(7, [("mirror", 0)]) is None
    assert loc.landmark_fix(7, []) is None and loc.landmark_fix(7, [("mirror", 9)]) is None


def test_robot_that_sees_a_mirror_resets_and_the_log_says_so() -> None:
    _env, log, trail = make(laser_cfg(landmark_range_m=5.0))
    loc = RelativeLocalizer(np.random.default_rng(0), 0.0, 0.0, 0.0)
    loc.place("base1", 1.5, 1.5)
    trail.attach_localizer(loc)
    robot = FakeRobot(1, (4.5, 1.5, 0.0))
    loc.place(1, 4.5, 1.5, chain=1)
    loc.estimate[1] = Pose(5.0, 1.0, 0.0, 4)
    fix = trail.landmark_fix(robot)
    assert fix is not None
    (ev,) = [e for e in log if e.kind == "localization_reset"]
    assert ev["mirror"] == 0 and ev["chain"] == 1 and ev["chain_before"] == 4
    assert ev["error_before_m"] == pytest.approx(math.hypot(0.5, 0.5))
    assert ev["error_m"] == pytest.approx(0.0, abs=1e-12)
    far = FakeRobot(2, (8.5, 4.5, 0.0))  # sees no mirror within 5 m
    loc.place(2, 8.5, 4.5, chain=5)
    assert trail.landmark_fix(far) is None
    m = compute_metrics(list(log), {})
    assert m["localization_resets"] == 1 and m["localization_reset_gain_m"]["max"] == pytest.approx(math.sqrt(0.5))


def test_a_laid_mirror_keeps_its_layers_estimate() -> None:
    env, _log, trail = make(laser_cfg())
    loc = RelativeLocalizer(np.random.default_rng(0), 0.0, 0.0, 0.0)
    loc.place("base1", 1.5, 1.5)
    for rid, xyz in ((1, (5.5, 1.5)), (2, (8.5, 1.5))):
        loc.place(rid, *xyz, chain=3)
    trail.attach_localizer(loc)
    lay_two(env, trail, FakeRobot(1, (5.5, 1.5, 0.0)), FakeRobot(2, (8.5, 1.5, 0.0)))
    assert sorted(loc.landmarks) == [("mirror", 0), ("mirror", 1), ("mirror", 2)]
    assert loc.landmarks[("mirror", 2)][1].chain == 3


# -- handover ---------------------------------------------------------------------------------------
def test_robot_out_of_tiles_takes_a_site_from_a_neighbour() -> None:
    env, log, trail = make(laser_cfg(mirrors_per_robot=2, handover_range_m=2.0, handover_duration_s=30.0))
    r1, r2, r3 = FakeRobot(1, (5.5, 1.5, 0.0)), FakeRobot(2, (6.5, 1.5, 0.0)), FakeRobot(3, (1.5, 1.5, 0.0))
    robots = {1: r1, 2: r2, 3: r3}
    trail.team_positions = lambda: {rid: rb.xyz for rid, rb in robots.items()}
    out: list[Any] = []

    def run() -> Any:
        out.append((yield from trail.before_hop(r1, (8.5, 3.5, 0.0))))  # r1 lays its only site
        r1.xyz = (8.5, 1.5, 0.0)
        r2.xyz = (8.5, 2.5, 0.0)
        out.append((yield from trail.before_hop(r1, (8.5, 5.0, 0.0))))  # out of sight again: r2 hands a site over
        out.append(env.now)

    env.process(run())
    env.run(until=1e4)
    assert out[:2] == [True, True]
    (ev,) = [e for e in log if e.kind == "mirror_handover"]
    assert ev.robot == 1 and ev["donor"] == 2 and ev["donor_stock_left"] == 0
    assert out[2] == pytest.approx(120.0 + 30.0 + 120.0)
    assert trail.stock(1) == 0 and trail.stock(2) == 0 and trail.stock(3) == 1
    # r3 is 7 m away: out of handover range
    assert trail._donor(1, (8.5, 1.5, 0.0)) is None
