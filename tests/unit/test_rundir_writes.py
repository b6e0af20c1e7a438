"""Run-directory writes: snapshots written alongside the run, and the time-series CSV.

Each shortcut is checked against the code it replaces: snapshots handed to a background thread while the
run goes on give the same files, byte for byte, as writing ``RunResult.snapshots`` after the run; the
time-series CSV is the text ``csv.DictWriter`` writes.
"""

from __future__ import annotations

import csv
import io
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from spherex_des import load_scenario
from spherex_des.metrics import TIMESERIES_COLUMNS
from spherex_des.rundir import RunWriter, timeseries_csv
from spherex_des.simulation import Simulation
from tests.conftest import SMALL

SNAPSHOTS = [*SMALL, "mission.snapshot_iterations=[0, 1, 3, 7]"]


def _dictwriter_csv(rows: list[dict[str, Any]]) -> str:
    """The reference: one ``csv.DictWriter`` row per time-series row, missing columns empty."""
    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=list(TIMESERIES_COLUMNS), lineterminator="\n")
    writer.writeheader()
    for row in rows:
        writer.writerow({k: row.get(k, "") for k in TIMESERIES_COLUMNS})
    return buf.getvalue()


def test_snapshots_reach_the_sink_during_the_run_in_order() -> None:
    handed: list[tuple[dict[str, Any], int]] = []
    sim = Simulation(load_scenario("paper_case2", SNAPSHOTS),
                     snapshot_sink=lambda arrays: handed.append((arrays, len(sim.log))))
    result = sim.run()
    assert [int(s["k"]) for s in result.snapshots] == [0, 1, 3]  # iteration 7 never came
    assert [a for a, _ in handed] == result.snapshots
    assert all(a is b for (a, _), b in zip(handed, result.snapshots, strict=True))
    # each one at the first record after it was taken, long before the last record
    assert all(seen < len(sim.log) for _, seen in handed)
    assert [seen for _, seen in handed] == sorted(seen for _, seen in handed)


def test_background_snapshots_are_the_files_written_after_the_run(tmp_path: Path) -> None:
    scenario = load_scenario("paper_case2", SNAPSHOTS)
    later = RunWriter(tmp_path / "later")
    result = Simulation(scenario).run()
    for snap in result.snapshots:
        later.write_snapshot(snap)
    soon = RunWriter(tmp_path / "soon")
    again = Simulation(scenario, snapshot_sink=soon.write_snapshot_soon).run()
    assert again.metrics["event_log_sha256"] == result.metrics["event_log_sha256"]
    paths = soon.wait_snapshots()
    assert [p.name for p in paths] == ["k0000.npz", "k0001.npz", "k0003.npz"]
    for p in paths:
        assert p.read_bytes() == (tmp_path / "later" / "snapshots" / p.name).read_bytes()
    assert soon.wait_snapshots() == []  # the queue is empty now; the writer can take more
    soon.write_snapshot_soon(result.snapshots[0])
    soon.finish(again.metrics, again.timeseries, partial=False)
    assert sorted(p.name for p in (tmp_path / "soon" / "snapshots").iterdir()) == [p.name for p in paths]
    assert not any(p.name.endswith(".tmp") for p in (tmp_path / "soon" / "snapshots").iterdir())


def test_a_failed_background_snapshot_is_raised_by_finish(tmp_path: Path) -> None:
    writer = RunWriter(tmp_path / "run")
    (tmp_path / "run" / "snapshots").write_text("a file where the folder should be\n")
    arrays = {"k": np.asarray(2, dtype=np.int64), "state": np.zeros((3, 4), dtype=np.uint8)}
    writer.write_snapshot_soon(arrays)
    writer.write_snapshot_soon(arrays)
    with pytest.raises(OSError):
        writer.finish({"sim_time_s": 0.0}, [], partial=False)


def test_timeseries_csv_of_a_run_is_the_dictwriter_text(small_scenario: Any) -> None:
    rows = Simulation(small_scenario).run().timeseries
    assert len(rows) > 10
    assert timeseries_csv(rows) == _dictwriter_csv(rows)


_VALUES = st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.integers(), st.booleans(),
                    st.text(max_size=6), st.none())


@given(st.lists(st.dictionaries(st.sampled_from(TIMESERIES_COLUMNS), _VALUES), max_size=6))
def test_timeseries_csv_is_the_dictwriter_text_for_any_rows(rows: list[dict[str, Any]]) -> None:
    assert timeseries_csv(rows) == _dictwriter_csv(rows)


def test_timeseries_csv_round_trips_floats_exactly() -> None:
    rows = [{k: (0.1 * (i + 1) if k != "hops" else i) for k in TIMESERIES_COLUMNS} for i in range(3)]
    rows[1]["t_s"] = math.pi
    back = list(csv.DictReader(io.StringIO(timeseries_csv(rows))))
    assert [float(r["t_s"]) for r in back] == [r["t_s"] for r in rows]
    assert [int(r["hops"]) for r in back] == [0, 1, 2]


def test_timeline_filters_cover_the_event_categories() -> None:
    from typing import get_args

    from spherex_des.events import EVENT_KINDS, Category
    from spherex_des.terminal.filters import CATEGORIES, FILTERS
    from spherex_des.terminal.timeline import STYLE

    assert FILTERS["all"] == frozenset(CATEGORIES) == frozenset(STYLE) == frozenset(get_args(Category))
    assert {spec.category for spec in EVENT_KINDS.values()} <= FILTERS["all"]
    assert all(f <= FILTERS["all"] for f in FILTERS.values()) and FILTERS["none"] == frozenset()


def test_timeseries_csv_reuses_a_text_only_for_the_same_object() -> None:
    zero, one = 0.0, 1
    rows: list[dict[str, Any]] = [
        {"t_s": zero, "hops": one}, {"t_s": zero, "hops": one},      # the same objects: the same text
        {"t_s": -0.0, "hops": 1.0}, {"t_s": 0.0, "hops": True},       # equal values of another look
        {"t_s": np.float64(0.1), "hops": np.int64(2)}, {"t_s": float("nan"), "hops": "a,b"},
        {"t_s": float("nan"), "hops": one},
    ]
    text = timeseries_csv(rows)
    assert text == _dictwriter_csv(rows)
    assert [line.split(",")[:5] for line in text.splitlines()[3:5]] == [["-0.0", "", "", "", "1.0"],
                                                                         ["0.0", "", "", "", "True"]]


def test_background_snapshots_get_the_umask_read_when_the_writer_was_made(tmp_path: Path) -> None:
    import os

    old = os.umask(0o027)
    try:
        writer = RunWriter(tmp_path / "run")
        writer.write_snapshot_soon({"k": np.asarray(1, dtype=np.int64), "state": np.zeros((2, 2), dtype=np.uint8)})
        (path,) = writer.wait_snapshots()
    finally:
        os.umask(old)
    assert path.stat().st_mode & 0o777 == 0o640 == (tmp_path / "run" / "PARTIAL").stat().st_mode & 0o777
