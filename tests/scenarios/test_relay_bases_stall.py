"""A base laid where the chain cannot stretch (``lay_when_stalled``, a small tube with a sharp dog-leg bend), and
low robots that retire only where the chain can do without them (``retire_keeps_chain``)."""

from __future__ import annotations

from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from spherex_des import load_scenario
from spherex_des.agents.relay_bases import RelayBases
from spherex_des.cave.grid import CaveMap, GridGeometry
from spherex_des.cave.map_import import write_ros_map
from spherex_des.planning.connectivity import disk_model
from spherex_des.relays.base_site import stall_base_due
from spherex_des.simulation import RunResult, simulate

RES_M = 0.25
#: the free floor, (x0, x1, y0, y1) in m: a 7 m corridor along x, a 34 m dog-leg across it, a 7 m corridor on
BOXES_M = ((1.0, 40.0, 2.0, 9.0), (33.0, 40.0, 2.0, 36.0), (33.0, 83.0, 29.0, 36.0))

SCENARIO = """\
name: bend_bases
seed: 3
body: {{name: moon}}
cave:
  generator: map_file
  map_yaml: {map_yaml}
  ceiling_height_m: 8.0
  entrance_xy_m: [3.0, 5.5]
  skylight_depth_m: 40.0
robots:
  count: 6
  hop_range_m: 7.0
  vision_radius_m: 6.0
  scan_duration_s: 10.0
  start_spacing_m: 0.8
comms:
  link_model: disk
  range_m: 12.0
  rate_model: fixed
  rate_bps: 1000000.0
  data_product_bytes: 32768
  rock_model: block
planner:
  mode: connected
  distance_step_m: 0.25
mission:
  duration_s: 400000.0
  max_iterations: 400
relays:
  bases:
    enabled: true
    spacing_m: 60.0
    min_spacing_m: 20.0
    delivery: delivered
    lay_duration_s: 60.0
    cable_rate_bps: 1000000.0
"""


@pytest.fixture(scope="module")
def bend(tmp_path_factory: pytest.TempPathFactory) -> Path:
    folder = tmp_path_factory.mktemp("bend")
    g = GridGeometry(RES_M, (0.0, 0.0), (int(40.0 / RES_M), int(84.0 / RES_M)))
    free = np.zeros(g.shape, dtype=bool)
    for x0, x1, y0, y1 in BOXES_M:
        free[int(y0 / RES_M):int(y1 / RES_M), int(x0 / RES_M):int(x1 / RES_M)] = True
    occ = ~free
    write_ros_map(CaveMap(g, occ, np.where(occ, 0.0, 8.0).astype(np.float32), (3.0, 5.5)), folder / "bend.yaml")
    path = folder / "bend_bases.yaml"
    path.write_text(SCENARIO.format(map_yaml=folder / "bend.yaml"))
    return path


@pytest.fixture(scope="module")
def without(bend: Path) -> RunResult:
    return simulate(load_scenario(bend, []))


@pytest.fixture(scope="module")
def stalled(bend: Path) -> RunResult:
    return simulate(load_scenario(bend, ["relays.bases.lay_when_stalled=true"]))


def _deepest_landing_x(run: RunResult) -> float:
    return max(ev["to"][0] for ev in run.events if ev.kind == "hop")


def test_the_stall_rule_is_the_depth_beyond_the_last_base() -> None:
    assert stall_base_due(120.0, 20.0, 100.0)
    assert not stall_base_due(119.99, 20.0, 100.0)
    assert not stall_base_due(30.0, 20.0, 100.0)


@pytest.mark.slow
def test_without_it_the_chain_stops_in_the_bend_short_of_the_distance_trigger(without: RunResult) -> None:
    assert without.metrics["bases_laid"] == 0
    assert without.metrics["exploration_end"] == "no safe hop left"
    # round the corner (y > 29 m), 49.5 m deep: 60 m would lay a base, six 12 m links cannot reach
    assert without.metrics["max_depth_m"] == pytest.approx(49.52747, abs=1e-4)
    assert not any(ev.kind == "front_hold" for ev in without.events)


@pytest.mark.slow
def test_a_stalled_front_lays_the_base_where_it_stands_and_the_team_maps_the_tube(
        stalled: RunResult, without: RunResult) -> None:
    laid = [ev for ev in stalled.events if ev.kind == "base_laid"]
    assert len(laid) == 1
    base = laid[0]
    assert base["trigger"] == "stalled"
    # the same course up to the stall: the base stands on the deepest landing of the run without the rule
    assert base["at"][0] == pytest.approx(_deepest_landing_x(without), abs=1e-9)
    assert base["at"][0] == pytest.approx(52.52747, abs=1e-4)
    assert base["at"][1] > 29.0   # past the corner
    assert base["depth_m"] >= 20.0   # min_spacing_m beyond Base 1 (depth 0)
    # it was laid when an iteration had ended without a move, at the end of the iteration's last turn
    iters = [ev for ev in stalled.events if ev.kind == "iteration" and ev.t <= base.t]
    assert iters and iters[-1]["moved"] is False
    assert base.t - iters[-1].t == pytest.approx(60.0)   # lay_duration_s
    assert stalled.metrics["exploration_end"] == "coverage target reached"
    assert stalled.metrics["max_depth_m"] == pytest.approx(79.625, abs=1e-4)
    assert stalled.metrics["bases_laid"] == 1


@pytest.mark.slow
def test_a_stall_short_of_min_spacing_lays_nothing(bend: Path, without: RunResult) -> None:
    run = simulate(load_scenario(bend, ["relays.bases.lay_when_stalled=true", "relays.bases.min_spacing_m=50"]))
    assert run.metrics["bases_laid"] == 0
    assert run.metrics["max_depth_m"] == without.metrics["max_depth_m"]
    assert [ev.kind for ev in run.events] == [ev.kind for ev in without.events]


def _chain(energies_wh: list[float], spacing_m: float = 10.0) -> list[SimpleNamespace]:
    """Robots 1..n in a line along x from the last base at x = 0, ``spacing_m`` apart."""
    return [SimpleNamespace(id=i + 1, xyz=((i + 1) * spacing_m, 0.0, 0.0), energy_wh=e, alive=True)
            for i, e in enumerate(energies_wh)]


def _bases(retire_wh: float = 15.0) -> SimpleNamespace:
    ns = SimpleNamespace(cfg=SimpleNamespace(retire_energy_wh=retire_wh), bases=[("base2", (0.0, 0.0, 0.0))],
                         radio=disk_model(12.0))
    ns._linked_ids = lambda robots: RelayBases._linked_ids(ns, robots)
    return ns


def test_a_low_relay_the_chain_needs_does_not_retire() -> None:
    # 10 m links, 12 m radios: robot 2 carries every link beyond it; a second robot beside it frees it
    team = _chain([40.0, 10.0, 40.0, 40.0])
    assert RelayBases._free_to_retire(_bases(), team, [team[1]]) == []
    twin = SimpleNamespace(id=5, xyz=(20.0, 1.0, 0.0), energy_wh=40.0, alive=True)
    assert RelayBases._free_to_retire(_bases(), [*team, twin], [team[1]]) == [team[1]]


def test_the_chains_end_does_not_retire_before_a_fresh_robot_is_level_with_it() -> None:
    team = _chain([40.0, 40.0, 40.0, 10.0])   # robot 4 is the end: a leaf, but deeper than every fresh robot
    assert RelayBases._free_to_retire(_bases(), team, [team[3]]) == []
    level = SimpleNamespace(id=5, xyz=(40.0, 1.0, 0.0), energy_wh=40.0, alive=True)
    assert RelayBases._free_to_retire(_bases(), [*team, level], [team[3]]) == [team[3]]


def test_two_low_robots_side_by_side_do_not_both_retire() -> None:
    # robots 2 and 5 stand side by side: either may go, not both (each checked on the team the other left)
    team = _chain([40.0, 10.0, 40.0, 40.0])
    twin = SimpleNamespace(id=5, xyz=(20.0, 1.0, 0.0), energy_wh=10.0, alive=True)
    free = RelayBases._free_to_retire(_bases(), [*team, twin], [team[1], twin])
    assert [rb.id for rb in free] == [2]
