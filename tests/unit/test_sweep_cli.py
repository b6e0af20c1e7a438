"""``spherex-des sweep``: exit codes, failed runs, Ctrl-C and --resume."""

from __future__ import annotations

import contextlib
import os
import signal
import sqlite3
import subprocess
import time
from pathlib import Path
from typing import Any

import psutil
import pytest
import yaml

from spherex_des.cli import main
from spherex_des.simulation import Simulation
from spherex_des.sweep.export import parquet_available
from tests.conftest import cli_taking_ctrl_c

TINY = {"scenario": "paper_case1", "parameters": {"robots.count": [2, 3]},
        "fixed": {"mission.max_iterations": 2, "cave.resolution_m": 0.1}, "replications": 3, "seed": 7}


def _spec(tmp_path: Path, data: dict[str, Any]) -> Path:
    path = tmp_path / "spec.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False), encoding="utf-8")
    return path


def _rows(out: Path) -> list[tuple[int, str]]:
    with sqlite3.connect(out / "results.sqlite") as db:
        return db.execute("SELECT run_index, status FROM runs ORDER BY run_index").fetchall()


def test_bad_spec_exits_2_naming_file_key_and_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    spec = _spec(tmp_path, {**TINY, "parameters": {"robots.count": [2, -1]}})
    assert main(["sweep", str(spec), "--executor", "serial", "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert f"{spec}:3: parameters.robots.count: value -1: Input should be greater than or equal to 1" in err
    assert "Traceback" not in err
    assert not (tmp_path / "o").exists()


def test_bad_options_exit_2(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    spec = _spec(tmp_path, TINY)
    assert main(["sweep", str(spec), "--executor", "serial", "--scheduler", "tcp://127.0.0.1:1"]) == 2
    assert "--scheduler: only used with --executor dask" in capsys.readouterr().err
    assert main(["sweep", str(spec), "--workers", "0"]) == 2
    if not parquet_available():
        assert main(["sweep", str(spec), "--parquet", "--out", str(tmp_path / "p")]) == 2
        assert "Parquet export needs the optional package pyarrow (pip install pyarrow)" in capsys.readouterr().err


def test_dask_without_the_cluster_extra_says_how_to_install_it(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                                                 capsys: pytest.CaptureFixture[str]) -> None:
    import spherex_des.commands.sweep as sweep_command

    monkeypatch.setattr(sweep_command, "dask_available", lambda: False)
    spec = _spec(tmp_path, TINY)
    for args in (["--executor", "dask"], ["--scheduler", "tcp://127.0.0.1:1"]):
        assert main(["sweep", str(spec), *args, "--out", str(tmp_path / "d")]) == 2
        err = capsys.readouterr().err
        assert "pip install 'spherex-des[cluster]'" in err and "Traceback" not in err
    assert not (tmp_path / "d").exists()


def test_failed_runs_are_recorded_and_the_sweep_goes_on(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                                        capsys: pytest.CaptureFixture[str]) -> None:
    original = Simulation.run

    def flaky(self: Simulation, catch_interrupt: bool = False) -> Any:
        if self.scenario.robots.count == 3 and self.seed % 2 == 0:
            raise RuntimeError(f"thruster valve stuck (seed {self.seed})")
        return original(self, catch_interrupt)

    monkeypatch.setattr(Simulation, "run", flaky)
    spec = _spec(tmp_path, TINY)
    out = tmp_path / "out"
    code = main(["sweep", str(spec), "--executor", "serial", "--out", str(out), "--quiet"])
    rows = _rows(out)
    failed = [i for i, status in rows if status == "failed"]
    assert len(rows) == 6 and failed and all(i >= 3 for i in failed)
    assert code == 1
    runs_csv = (out / "runs.csv").read_text()
    assert runs_csv.count("RuntimeError: thruster valve stuck") == len(failed)
    assert f"{len(failed)} run(s) failed" in capsys.readouterr().err
    aggregate = (out / "aggregate.csv").read_text().splitlines()
    assert aggregate[2].startswith(f"1,3,3,{3 - len(failed)},{len(failed)},")


def test_complete_sweep_exits_0_and_resume_reruns_nothing(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    spec = _spec(tmp_path, TINY)
    out = tmp_path / "out"
    assert main(["sweep", str(spec), "--executor", "serial", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "6/6 runs stored (0 from before, 6 now): 6 ok, 0 failed" in text
    assert sorted(p.name for p in out.iterdir()) == ["aggregate.csv", "results.sqlite", "runs.csv", "spec.yaml"]
    assert main(["sweep", str(spec), "--executor", "serial", "--out", str(out)]) == 2
    assert "already holds a sweep; pass --resume" in capsys.readouterr().err
    assert main(["sweep", str(spec), "--executor", "serial", "--out", str(out), "--resume", "--quiet"]) == 0
    assert "6/6 runs stored (6 from before, 0 now)" in capsys.readouterr().out


def test_ctrl_c_stops_the_process_pool_cleanly_and_resume_finishes(tmp_path: Path) -> None:
    data = {**TINY, "fixed": {"mission.max_iterations": 6, "cave.resolution_m": 0.05, "robots.count": 5},
            "parameters": {"planner.mode": ["connected", "swarm"]}, "replications": 20}
    spec = _spec(tmp_path, data)
    out = tmp_path / "out"
    # SIGINT at its default action whatever this suite inherited (a suite run in the background ignores it)
    cmd = cli_taking_ctrl_c("sweep", str(spec), "--executor", "process", "--workers", "2", "--out", str(out),
                            "--quiet")
    # PYTHONFAULTHANDLER: a sweep that does not stop is made to print where it is (SIGABRT below)
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            env={**os.environ, "PYTHONFAULTHANDLER": "1"})
    try:
        deadline = time.monotonic() + 120
        stored = 0
        while stored < 2:
            assert time.monotonic() < deadline, "the sweep stored no 2 runs within 120 s"
            assert proc.poll() is None, proc.communicate()
            if (out / "results.sqlite").exists():
                with contextlib.suppress(sqlite3.OperationalError):
                    stored = len(_rows(out))
            time.sleep(0.05)
        children = psutil.Process(proc.pid).children(recursive=True)
        assert children, "the pool should be running"
        proc.send_signal(signal.SIGINT)
        try:
            _, err = proc.communicate(timeout=60)
        except subprocess.TimeoutExpired:
            proc.send_signal(signal.SIGABRT)   # the fault handler prints every thread's stack
            _, err = proc.communicate(timeout=30)
            raise AssertionError(f"the sweep had not stopped 60 s after SIGINT:\n{err}") from None
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
    assert proc.returncode == 130, err
    assert "continue with: spherex-des sweep" in err and "--resume" in err
    assert "Traceback" not in err
    psutil.wait_procs(children, timeout=10)
    assert not [c for c in children if c.is_running() and c.status() != psutil.STATUS_ZOMBIE]
    first = _rows(out)
    assert 2 <= len(first) < 40
    assert main(["sweep", str(spec), "--executor", "process", "--workers", "2", "--out", str(out), "--resume",
                 "--quiet"]) == 0
    assert [i for i, _ in _rows(out)] == list(range(40))
