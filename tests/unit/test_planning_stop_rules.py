"""Every stop rule ends exploration with its reason logged."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from spherex_des import load_scenario, simulate
from spherex_des.cave.grid import CaveMap, GridGeometry
from spherex_des.cave.map_import import write_ros_map

BASE = ["cave.resolution_m=0.05", "robots.count=4", "comms.data_product_bytes=1024"]


@pytest.mark.parametrize(("overrides", "reason"), [
    (["mission.coverage_target=0.05"], "coverage target reached"),
    (["mission.max_iterations=2"], "iteration limit"),
    (["robots.propellant_kg=0.001", "mission.max_iterations=50"], "propellant exhausted"),
    (["mission.duration_s=60", "mission.max_iterations=50"], "mission time limit"),
    # under a 0.35 m ceiling the shortest allowed hop (1 m: apex 0.25 m + radius 0.15 m) does not fit
    (["cave.ceiling_height_m=0.35", "planner.min_hop_m=1.0", "mission.max_iterations=50"], "no safe hop left"),
])
def test_stop_reason_is_logged(overrides: list[str], reason: str) -> None:
    result = simulate(load_scenario("paper_case1", [*BASE, *overrides]), 1)
    ends = [ev for ev in result.events if ev.kind == "exploration_end"]
    assert len(ends) == 1
    assert ends[0]["reason"] == reason
    assert result.metrics["exploration_end"] == reason


def test_no_frontier_left_when_the_rest_is_sealed_off(tmp_path: Path) -> None:
    g = GridGeometry(0.05, (0.0, 0.0), (80, 200))
    occ = np.zeros(g.shape, dtype=bool)
    occ[:2, :] = occ[-2:, :] = True
    occ[:, :2] = occ[:, -2:] = True
    occ[:, 120:124] = True  # a rock wall seals off the floor behind it
    write_ros_map(CaveMap(g, occ, np.where(occ, 0.0, 5.0).astype(np.float32), (1.0, 2.0)), tmp_path / "m.yaml")
    s = load_scenario("paper_case1", [*BASE, "cave.generator=map_file", f"cave.map_yaml={tmp_path / 'm.yaml'}",
                                      "cave.entrance_xy_m=[1.0, 2.0]", "mission.max_iterations=60",
                                      "robots.vision_radius_m=5.0"])
    result = simulate(s, 1)
    assert result.metrics["exploration_end"] == "no frontier left"
    assert result.metrics["coverage_fraction"] < 0.95
