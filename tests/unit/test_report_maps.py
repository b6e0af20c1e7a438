"""Map drawing with mirrors, a beam path, relay bases, a lost robot and links (synthetic log, real figure)."""

from __future__ import annotations

import io

import numpy as np
from PIL import Image

from spherex_des import load_scenario
from spherex_des.events import Event
from spherex_des.report.explored import ground_truth, replay_snapshots
from spherex_des.report.maps import display_stride, map_figure, mirror_points
from spherex_des.report.replay import node_positions_at, relay_bases_at, robot_tracks

SCEN = load_scenario("paper_case2", ["cave.resolution_m=0.1", "robots.count=2"])
LOG = [
    Event(0.0, "robot_deployed", 1, {"at": [1.0, 4.0, 0.0]}),
    Event(0.0, "robot_deployed", 2, {"at": [1.0, 4.4, 0.0]}),
    Event(20.0, "scan", 1, {"at": [1.0, 4.0, 0.0], "new_cells": 1, "explored_m2": 1.0, "coverage": 0.1,
                            "energy_wh": 0.1}),
    Event(30.0, "mirror_placed", 1, {"at": [3.0, 4.0, 0.0]}),
    Event(40.0, "mirror_placed", 2, {"at": [6.0, 5.0, 0.0]}),
    Event(45.0, "base_laid", 1, {"base": "rb1", "at": [5.0, 4.0, 0.0], "depth_m": 4.0, "previous": "base1",
                                 "cable_length_m": 4.2, "delivery": "carried", "released": []}),
    Event(50.0, "robot_lost", 2, {"cause": "test"}),
]


def test_mirrors_are_listed_in_placement_order_up_to_a_time() -> None:
    assert mirror_points(LOG, 35.0) == [(3.0, 4.0)]
    assert mirror_points(LOG, 60.0) == [(3.0, 4.0), (6.0, 5.0)]


def test_map_figure_renders_every_layer() -> None:
    truth = ground_truth(SCEN)
    stride = display_stride(truth.geometry.shape)
    times = [20.0, 60.0]
    snaps, known = replay_snapshots(truth, SCEN, LOG, times, stride)
    assert np.count_nonzero(snaps[0]) == known.explored_cells  # one scan before t = 20 s, none after
    fig = map_figure(truth, snaps, [("a", 20.0), ("b", 60.0)], stride, SCEN, robot_tracks(LOG, SCEN), LOG,
                     "paper_case2 seed 1")
    labels = {t.get_label() for ax in fig.axes for t in ax.get_children()}
    assert {"mirror", "beam path", "robot lost", "base", "robot", "relay base", "cable (schematic)"} <= labels
    assert "paper_case2 seed 1" in fig.get_suptitle()
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    with Image.open(buf) as img:
        assert img.size[0] > 500


def test_relay_bases_are_mesh_nodes_from_the_time_they_are_laid() -> None:
    assert relay_bases_at(LOG, 44.0) == {}
    assert relay_bases_at(LOG, 45.0) == {"rb1": ((5.0, 4.0, 0.0), "base1")}
    tracks = robot_tracks(LOG, SCEN)
    assert "rb1" not in node_positions_at(tracks, SCEN, 44.0, LOG)
    assert node_positions_at(tracks, SCEN, 45.0, LOG)["rb1"] == (5.0, 4.0, 0.0)
    assert "rb1" not in node_positions_at(tracks, SCEN, 45.0)  # without the log: the scenario's bases only
