"""ROS map_server import: round trip, pixel rules, and clear errors for bad files."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from spherex_des.cave.grid import CaveMap, GridGeometry, paint_circles
from spherex_des.cave.map_import import MapFileError, load_ros_map, occupancy_states, write_ros_map
from spherex_des.scenario import load_scenario
from spherex_des.scenario.errors import ScenarioError


def _cave() -> CaveMap:
    g = GridGeometry(0.05, (-2.0, 1.0), (40, 120))
    occ = np.zeros(g.shape, dtype=bool)
    occ[0, :] = occ[-1, :] = True
    paint_circles(occ, g, [(1.0, 2.0, 0.3), (3.0, 1.5, 0.2)])
    return CaveMap(g, occ, np.where(occ, 0.0, 4.0).astype(np.float32), (-1.5, 2.0))


def test_round_trip(tmp_path: Path) -> None:
    cave = _cave()
    write_ros_map(cave, tmp_path / "m.yaml")
    back = load_ros_map(tmp_path / "m.yaml", 4.0, (-1.5, 2.0), 0.0)
    assert back.geometry == cave.geometry
    assert (back.occupied == cave.occupied).all()
    assert (back.ceiling_m == cave.ceiling_m).all()


def test_png_and_orientation(tmp_path: Path) -> None:
    pixels = np.full((3, 4), 254, dtype=np.uint8)
    pixels[0, 3] = 0  # top-right pixel is rock: largest y, largest x
    pixels[2, 0] = 205  # unknown grey -> rock in the truth
    Image.fromarray(pixels, mode="L").save(tmp_path / "m.png")
    (tmp_path / "m.yaml").write_text("image: m.png\nresolution: 0.5\norigin: [0.0, 0.0, 0.0]\n"
                                     "negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n")
    cave = load_ros_map(tmp_path / "m.yaml", 3.0, (0.75, 0.75), 0.0)
    assert cave.is_rock(1.75, 1.25)  # top-right
    assert cave.is_rock(0.25, 0.25)  # bottom-left (the grey pixel)
    assert not cave.is_rock(0.75, 0.75)
    assert int(cave.occupied.sum()) == 2


def test_trinary_thresholds_and_negate() -> None:
    px = np.array([[0, 100, 200, 255]], dtype=np.uint8)
    # occupancy (255 - p) / 255 = 1.0, 0.61, 0.22, 0.0
    assert occupancy_states(px, 0, 0.65, 0.196).tolist() == [[1, -1, -1, 0]]
    # negate: occupancy p / 255 = 0.0, 0.39, 0.78, 1.0
    assert occupancy_states(px, 1, 0.65, 0.196).tolist() == [[0, -1, 1, 1]]


@pytest.mark.parametrize(("yaml_text", "needle"), [
    ("resolution: 0.1\norigin: [0, 0, 0]\n", "'image'"),
    ("image: m.pgm\norigin: [0, 0, 0]\n", "'resolution'"),
    ("image: m.pgm\nresolution: -1\norigin: [0, 0, 0]\n", "'resolution' must be between 0.0001 and 10 m a cell"),
    ("image: m.pgm\nresolution: 0.1\norigin: [0, 0]\n", "'origin'"),
    ("image: m.pgm\nresolution: 0.1\norigin: [0, 0, 0.5]\n", "yaw"),
    ("image: m.pgm\nresolution: 0.1\norigin: [0, 0, 0]\nfree_thresh: 0.9\noccupied_thresh: 0.5\n", "thresholds"),
    ("image: m.pgm\nresolution: 0.1\norigin: [0, 0, 0]\nnegate: 3\n", "'negate'"),
    ("image: nothere.pgm\nresolution: 0.1\norigin: [0, 0, 0]\n", "not found"),
    ("image: m.pgm\nresolution: [1\n", "not valid YAML"),
    ("image: m.yaml\nresolution: 0.1\norigin: [0, 0, 0]\n", "not a readable"),
])
def test_bad_files_give_clear_errors(tmp_path: Path, yaml_text: str, needle: str) -> None:
    Image.fromarray(np.full((4, 4), 254, dtype=np.uint8), mode="L").save(tmp_path / "m.pgm")
    (tmp_path / "m.yaml").write_text(yaml_text)
    with pytest.raises(MapFileError, match=needle) as info:
        load_ros_map(tmp_path / "m.yaml", 3.0, (0.1, 0.1), 0.0)
    assert "m.yaml" in str(info.value) or "nothere.pgm" in str(info.value)


def test_entrance_on_rock_is_refused(tmp_path: Path) -> None:
    write_ros_map(_cave(), tmp_path / "m.yaml")
    with pytest.raises(MapFileError, match="entrance"):
        load_ros_map(tmp_path / "m.yaml", 3.0, (1.0, 2.0), 0.0)  # centre of a boulder


def test_scenario_names_the_key(tmp_path: Path) -> None:
    with pytest.raises(ScenarioError) as info:
        load_scenario("paper_case1", ["cave.generator=map_file", f"cave.map_yaml={tmp_path / 'none.yaml'}"])
    assert "cave.map_yaml" in str(info.value)
    write_ros_map(_cave(), tmp_path / "m.yaml")
    s = load_scenario("paper_case1", ["cave.generator=map_file", f"cave.map_yaml={tmp_path / 'm.yaml'}",
                                      "cave.entrance_xy_m=[-1.5, 2.0]", "robots.count=2"])
    from spherex_des import simulate

    result = simulate(s.model_copy(update={"mission": s.mission.model_copy(update={"max_iterations": 2})}))
    assert result.metrics["hops"] >= 1


def test_cave_cross_checks() -> None:
    for overrides, key in ((["cave.generator=lava_tube", "cave.min_ceiling_height_m=9.0"], "cave.min_ceiling_height_m"),
                           (["cave.ceiling_height_m=0.2"], "cave.ceiling_height_m"),
                           (["cave.map_yaml=x.yaml"], "cave.map_yaml")):
        with pytest.raises(ScenarioError) as info:
            load_scenario("paper_case1", overrides)
        assert key in str(info.value)
