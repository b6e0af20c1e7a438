"""Map snapshots: taken at the chosen iterations and written to the run directory."""

from __future__ import annotations

import itertools
from pathlib import Path

import numpy as np

from spherex_des.cave.grid import FREE, UNKNOWN
from spherex_des.cli import main

ARGS = ["--set", "cave.resolution_m=0.05", "--set", "robots.count=4", "--set", "mission.max_iterations=4",
        "--set", "comms.data_product_bytes=1024", "--set", "mission.snapshot_iterations=[0, 2, 4, 9]"]


def test_run_writes_snapshots(tmp_path: Path) -> None:
    out = tmp_path / "run"
    assert main(["run", "paper_case1", "--quiet", "--out", str(out), *ARGS]) == 0
    files = sorted(p.name for p in (out / "snapshots").iterdir())
    assert files == ["k0000.npz", "k0002.npz", "k0004.npz"]  # iteration 9 never came
    snaps = [np.load(out / "snapshots" / f) for f in files]
    assert [int(s["k"]) for s in snaps] == [0, 2, 4]
    assert snaps[0]["state"].shape == (160, 1000)
    # knowledge only grows
    for a, b in itertools.pairwise(snaps):
        assert ((a["state"] != UNKNOWN) <= (b["state"] != UNKNOWN)).all()
        assert float(b["t_s"]) >= float(a["t_s"])
    last = snaps[-1]
    assert last["robot_xyz"].shape == (4, 3)
    assert set(last["node_names"].tolist()) == {"1", "2", "3", "4", "base0", "base1"}
    # every robot stands on explored floor, and every link joins two listed nodes
    res, (x0, y0) = float(last["resolution_m"]), last["origin_xy_m"]
    for x, y, _ in last["robot_xyz"]:
        assert last["state"][int((y - y0) // res), int((x - x0) // res)] == FREE
    assert (last["edges"] < len(last["node_names"])).all()
