"""Per-run seeds, aggregation statistics and the SQLite results store."""

from __future__ import annotations

import math
import sqlite3
from pathlib import Path

import numpy as np
import pytest

from spherex_des.sweep.aggregate import aggregate, summarize
from spherex_des.sweep.seeds import run_seed
from spherex_des.sweep.spec import spec_from_data
from spherex_des.sweep.store import ResultStore, RunRow
from spherex_des.sweep.worker import RunOutcome, failed_outcome


def test_run_seed_is_the_spawned_child() -> None:
    children = np.random.SeedSequence(123).spawn(6)
    for index, child in enumerate(children):
        assert run_seed(123, index) == int(child.generate_state(1, np.uint64)[0]) >> 1
    assert all(0 <= run_seed(123, i) < 2**63 for i in range(100))


def test_distinct_seeds_per_replication_and_independent_of_order() -> None:
    spec = spec_from_data({"scenario": "paper_case2", "parameters": {"robots.count": [2, 4, 6]}, "replications": 10,
                           "seed": 5}, "s")
    tasks = spec.tasks()
    seeds = [t.seed for t in tasks]
    assert len(set(seeds)) == len(seeds) == 30
    assert [t.seed for t in reversed(spec.tasks())] == list(reversed(seeds))
    assert all(t.seed == run_seed(5, t.index) for t in tasks)
    other = spec_from_data({"scenario": "paper_case2", "parameters": {"robots.count": [2, 4, 6]}, "replications": 10,
                            "seed": 6}, "s")
    assert not set(seeds) & {t.seed for t in other.tasks()}


def test_summarize_closed_form() -> None:
    s = summarize([1.0, 2.0, 3.0, 4.0])
    assert s.n == 4 and s.mean == 2.5 and s.min == 1.0 and s.max == 4.0
    std = math.sqrt(5.0 / 3.0)
    assert s.std == pytest.approx(std, rel=1e-15)
    # t(0.975, 3) = 3.182446305284263
    assert s.ci95_half_width == pytest.approx(3.182446305284263 * std / 2.0, rel=1e-12)
    one = summarize([7.0])
    assert (one.n, one.mean, one.std, one.ci95_lo, one.min) == (1, 7.0, None, None, 7.0)
    assert summarize([]).mean is None


def _row(index: int, point: int, status: str, hops: float | None) -> RunRow:
    metrics = None if status != "ok" else {"hops": hops, "latency_s": {"p50": None if hops is None else 2 * hops}}
    return RunRow(index, point, index % 3, index, {"robots.count": point + 2}, status, metrics, 0.1, None, "w", "t")


def test_aggregate_per_point_skips_failed_and_missing() -> None:
    points = [{"robots.count": 2}, {"robots.count": 3}]
    rows = [_row(0, 0, "ok", 4), _row(1, 0, "ok", 6), _row(2, 0, "failed", None), _row(3, 1, "ok", None)]
    table = aggregate(rows, points, ["hops", "latency_s.p50"])
    first, second = table
    assert (first["runs"], first["ok"], first["failed"]) == (3, 2, 1)
    assert first["hops_mean"] == 5.0 and first["hops_min"] == 4.0 and first["hops_max"] == 6.0
    assert first["latency_s.p50_mean"] == 10.0
    assert second["ok"] == 1 and second["hops_mean"] is None and second["robots.count"] == 3


def test_store_keeps_each_run_once(tmp_path: Path) -> None:
    spec = spec_from_data({"scenario": "paper_case2", "parameters": {"robots.count": [2, 3]}, "replications": 2,
                           "seed": 1}, "s")
    tasks = spec.tasks()
    path = tmp_path / "results.sqlite"
    with ResultStore(path) as store:
        assert store.record(tasks[1], RunOutcome(1, "ok", {"hops": 3, "latency_s": {"p50": 1.5}}, 0.25, None, "h:1"))
        assert store.record(tasks[2], failed_outcome(2, "ValueError: boom", 0.5, "h:2"))
        assert not store.record(tasks[1], RunOutcome(1, "ok", {"hops": 99}, 0.25))
        store.set_meta("fingerprint", "abc")
    with ResultStore(path) as store:
        rows = store.rows()
        assert store.stored_indices() == {1, 2} and store.get_meta("fingerprint") == "abc"
    assert [(r.index, r.point, r.replication, r.status, r.seed) for r in rows] == [
        (1, 0, 1, "ok", tasks[1].seed), (2, 1, 0, "failed", tasks[2].seed)]
    assert rows[0].metrics == {"hops": 3, "latency_s": {"p50": 1.5}} and rows[0].parameters == {"robots.count": 2}
    assert rows[1].error == "ValueError: boom" and rows[1].metrics is None and rows[1].wall_time_s == 0.5
    # a plain sqlite3 reader sees the same rows (the file is an ordinary SQLite database)
    with sqlite3.connect(path) as db:
        assert db.execute("SELECT run_index, status FROM runs ORDER BY run_index").fetchall() == [(1, "ok"),
                                                                                                  (2, "failed")]


def test_csv_export_and_optional_parquet(tmp_path: Path) -> None:
    from spherex_des.sweep.export import PARQUET_HINT, csv_text, parquet_available, write_parquet

    rows = [{"a": 1, "b": None, "c": {"p50": 2.0}}, {"a": 2.5, "b": "x"}]
    assert csv_text(rows, ["a", "b", "c"]) == 'a,b,c\n1,,"{""p50"": 2.0}"\n2.5,x,\n'
    if parquet_available():
        pq = pytest.importorskip("pyarrow.parquet")
        write_parquet(rows, ["a", "b"], tmp_path / "t.parquet")
        assert pq.read_table(tmp_path / "t.parquet").to_pylist() == [{"a": 1.0, "b": None}, {"a": 2.5, "b": "x"}]
    else:
        with pytest.raises(RuntimeError, match="pip install pyarrow"):
            write_parquet(rows, ["a"], tmp_path / "t.parquet")
        assert "pyarrow" in PARQUET_HINT
