"""A sweep on a failing machine: its parent killed or terminated, a worker killed, a full disk."""

from __future__ import annotations

import signal
import sqlite3
import subprocess
import time
from pathlib import Path
from typing import Any

import psutil
import pytest

from spherex_des.cli import main
from spherex_des.sweep.process_pool import ProcessExecutor
from spherex_des.sweep.runner import run_sweep
from spherex_des.sweep.serial import SerialExecutor
from spherex_des.sweep.spec import SweepSpec, spec_from_data
from spherex_des.sweep.store import ResultStore
from spherex_des.sweep.task import RunTask
from spherex_des.sweep.worker import RunOutcome
from tests.conftest import cli
from tests.unit.test_sweep_cli import _rows, _spec

#: 2 points x 6 replications of about 0.15 s each.
SLOWER = {"scenario": "paper_case1", "parameters": {"planner.mode": ["connected", "swarm"]},
          "fixed": {"mission.max_iterations": 6, "cave.resolution_m": 0.05, "robots.count": 5},
          "replications": 6, "seed": 9}


def _stored(out: Path) -> list[tuple[int, int, str, dict[str, Any] | None]]:
    with ResultStore(out / "results.sqlite") as store:
        rows = store.rows()
    return [(r.index, r.seed, r.status,
             None if r.metrics is None else {k: v for k, v in r.metrics.items() if k != "wall_time_s"})
            for r in rows]


def _start_sweep(tmp_path: Path, env: dict[str, str], rows: int = 2,
                 executor: str = "process") -> tuple[subprocess.Popen[bytes], Path]:
    """A sweep of 60 runs in a subprocess (process pool, or a Dask LocalCluster on the loopback), returned once
    ``rows`` runs are stored."""
    spec = _spec(tmp_path, {**SLOWER, "replications": 30})
    out = tmp_path / "out"
    proc = subprocess.Popen(cli("sweep", str(spec), "--executor", executor, "--workers", "2", "--out", str(out),
                                "--quiet"), env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    deadline = time.monotonic() + 90
    while time.monotonic() < deadline:
        try:
            if (out / "results.sqlite").exists() and len(_rows(out)) >= rows:
                break
        except sqlite3.OperationalError:
            pass
        time.sleep(0.05)
    assert proc.poll() is None, "the sweep ended too soon"
    return proc, out


def test_killed_sweep_leaves_no_process_behind(tmp_path: Path, cli_env: dict[str, str]) -> None:
    proc, out = _start_sweep(tmp_path, cli_env)
    children = psutil.Process(proc.pid).children(recursive=True)
    assert len(children) >= 3  # the workers, the fork server, the resource tracker
    proc.kill()
    # the output ends once no process holds it any more: every orphan has gone
    proc.communicate(timeout=20)
    _, alive = psutil.wait_procs(children, timeout=10)
    assert not [p for p in alive if p.status() != psutil.STATUS_ZOMBIE]
    assert len(_rows(out)) >= 2  # what was stored is kept


@pytest.mark.slow
def test_sigterm_of_a_sweep_is_handled_like_ctrl_c(tmp_path: Path, cli_env: dict[str, str]) -> None:
    proc, out = _start_sweep(tmp_path, cli_env)
    children = psutil.Process(proc.pid).children(recursive=True)
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=30)
    assert proc.returncode == 143, err.decode()
    assert b"terminated (SIGTERM): the runs finished so far are stored in" in err
    assert b"--resume" in err and b"Traceback" not in err
    _, alive = psutil.wait_procs(children, timeout=10)
    assert not [p for p in alive if p.status() != psutil.STATUS_ZOMBIE]
    assert len(_rows(out)) >= 2 and (out / "runs.csv").exists()


def _gone(children: list[psutil.Process], timeout_s: float) -> list[psutil.Process]:
    """The processes of ``children`` still alive (zombies aside) after up to ``timeout_s`` seconds."""
    _, alive = psutil.wait_procs(children, timeout=timeout_s)
    return [p for p in alive if p.status() != psutil.STATUS_ZOMBIE]


@pytest.mark.slow
def test_sigterm_of_a_dask_sweep_keeps_its_runs_and_leaves_no_process(tmp_path: Path, cli_env: dict[str, str]) -> None:
    proc, out = _start_sweep(tmp_path, cli_env, executor="dask")
    children = psutil.Process(proc.pid).children(recursive=True)
    assert len(children) >= 2   # the two worker processes (their nannies and the scheduler live in the sweep)
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 143, err.decode()
    assert b"terminated (SIGTERM): the runs finished so far are stored in" in err
    assert b"--resume" in err and b"Traceback" not in err
    assert not _gone(children, 10)
    assert len(_rows(out)) >= 2 and (out / "runs.csv").exists()


@pytest.mark.slow
def test_a_killed_dask_sweep_leaves_no_process_and_resume_runs_each_run_once(
        tmp_path: Path, cli_env: dict[str, str]) -> None:
    proc, out = _start_sweep(tmp_path, cli_env, rows=3, executor="dask")
    children = psutil.Process(proc.pid).children(recursive=True)
    assert len(children) >= 2
    proc.kill()
    proc.communicate(timeout=20)   # the output ends once no process holds it: the workers have gone
    assert not _gone(children, 10)
    kept = _stored(out)
    assert len(kept) >= 3
    spec = out.parent / "spec.yaml"
    resumed = subprocess.run(cli("sweep", str(spec), "--executor", "dask", "--workers", "2", "--out", str(out),
                                 "--resume", "--quiet"), env=cli_env, capture_output=True, timeout=300)
    assert resumed.returncode == 0, resumed.stderr.decode()
    assert f"60/60 runs stored ({len(kept)} from before, {60 - len(kept)} now)".encode() in resumed.stdout
    after = _stored(out)
    assert [r[0] for r in after] == list(range(60)) and {r[2] for r in after} == {"ok"}
    assert [r for r in after if r[0] in {k[0] for k in kept}] == kept   # the stored runs were not run again
    # equal to a clean serial sweep of the same spec
    serial = tmp_path / "serial"
    run_sweep(spec_from_data({**SLOWER, "replications": 30}, "spec.yaml"), serial, SerialExecutor())
    assert after == _stored(serial)


@pytest.fixture(scope="module")
def reference(tmp_path_factory: pytest.TempPathFactory) -> list[tuple[int, int, str, dict[str, Any] | None]]:
    """The clean serial sweep."""
    out = tmp_path_factory.mktemp("serial")
    run_sweep(spec_from_data(SLOWER, "slower.yaml"), out, SerialExecutor())
    return _stored(out)


def _pool_workers() -> list[psutil.Process]:
    """The pool's workers: the children of this process's fork server."""
    me = psutil.Process()
    servers = [p for p in me.children() if "forkserver" in " ".join(p.cmdline())]
    return [w for server in servers for w in server.children()]


def _busy(proc: psutil.Process, timeout_s: float = 5.0) -> bool:
    """Wait until ``proc`` spends CPU time (it holds a run, not an idle worker waiting for one)."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        before = sum(proc.cpu_times()[:2])
        time.sleep(0.05)
        if sum(proc.cpu_times()[:2]) - before > 0.01:
            return True
    return False


def test_a_killed_worker_costs_only_its_own_run_and_resume_retries_it(
        tmp_path: Path, reference: list[tuple[int, int, str, dict[str, Any] | None]]) -> None:
    spec: SweepSpec = spec_from_data(SLOWER, "slower.yaml")
    killed: list[int] = []

    def kill_the_other_worker(task: RunTask, outcome: RunOutcome) -> None:
        if killed:
            return
        victims = [p for p in _pool_workers() if not outcome.worker.endswith(f":{p.pid}") and _busy(p)]
        if victims:
            killed.append(victims[0].pid)
            victims[0].kill()  # it is in the middle of a run: that run, and only it, is charged

    out = tmp_path / "out"
    report = run_sweep(spec, out, ProcessExecutor(2, retries=0), on_outcome=kill_the_other_worker)
    assert killed
    failed = [r for r in _stored(out) if r[2] == "failed"]
    assert report.stored == 12 and report.failed == len(failed) == 1
    with ResultStore(out / "results.sqlite") as store:
        (row,) = [r for r in store.rows() if r.status == "failed"]
    assert row.worker.endswith(f":{killed[0]}") and "worker process died" in (row.error or "")

    kept = run_sweep(spec, out, ProcessExecutor(2), resume=True, keep_failed=True)
    assert (kept.skipped, kept.ran, kept.failed) == (12, 0, 1)
    again: list[int] = []
    resumed = run_sweep(spec, out, ProcessExecutor(2), resume=True, on_outcome=lambda t, o: again.append(t.index))
    assert again == [row.index] and (resumed.skipped, resumed.ran, resumed.failed) == (11, 1, 0)
    assert _stored(out) == reference  # every run once, equal to the clean serial sweep


def test_rerun_runs_one_run_again(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    data = {**SLOWER, "fixed": {"mission.max_iterations": 2, "cave.resolution_m": 0.1}, "replications": 2}
    spec = _spec(tmp_path, data)
    out = tmp_path / "out"
    base = ["sweep", str(spec), "--executor", "serial", "--out", str(out), "--quiet"]
    assert main([*base, "--rerun", "1"]) == 2
    assert "holds no sweep to rerun" in capsys.readouterr().err
    assert main(base) == 0
    before = _stored(out)
    with sqlite3.connect(out / "results.sqlite") as db:
        db.execute("UPDATE runs SET finished_at = 'then'")
    assert main([*base, "--rerun", "9"]) == 2
    assert "no run 9: run ids go from 0 to 3" in capsys.readouterr().err
    capsys.readouterr()
    assert main([*base, "--rerun", "1"]) == 0
    assert "4/4 runs stored (3 from before, 1 now)" in capsys.readouterr().out
    with sqlite3.connect(out / "results.sqlite") as db:
        assert db.execute("SELECT run_index FROM runs WHERE finished_at != 'then'").fetchall() == [(1,)]
    assert _stored(out) == before


def test_a_full_store_stops_the_sweep_with_one_line_and_resume_finishes(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]) -> None:
    """SQLite's own "database or disk is full", from a page limit on the store's connection."""
    data = {**SLOWER, "fixed": {"mission.max_iterations": 2, "cave.resolution_m": 0.1}, "replications": 5}
    spec = _spec(tmp_path, data)
    out = tmp_path / "out"
    real_init = ResultStore.__init__

    def small_disk(self: ResultStore, path: Path) -> None:
        real_init(self, path)
        pages = self._db.execute("PRAGMA page_count").fetchone()[0]
        self._db.execute(f"PRAGMA max_page_count = {pages + 2}")

    monkeypatch.setattr(ResultStore, "__init__", small_disk)
    base = ["sweep", str(spec), "--executor", "serial", "--out", str(out), "--quiet"]
    assert main(base) == 74
    err = capsys.readouterr().err
    assert f"cannot write {out / 'results.sqlite'}: database or disk is full" in err
    assert "--resume" in err and "Traceback" not in err and len(err.strip().splitlines()) == 1
    first = _rows(out)
    assert 0 < len(first) < 10
    monkeypatch.setattr(ResultStore, "__init__", real_init)
    assert main([*base, "--resume"]) == 0
    assert [i for i, _ in _rows(out)] == list(range(10))


@pytest.mark.slow
@pytest.mark.skipif(not Path("/proc/self/fd").is_dir(), reason="finds the file of a descriptor in /proc")
def test_a_full_disk_under_the_run_directories_stops_the_sweep_and_resume_finishes(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]) -> None:
    """Every ``events.jsonl`` write past the first 20 kB of the sweep fails with ENOSPC, as on a full disk."""
    import errno
    import os

    data = {**SLOWER, "fixed": {"mission.max_iterations": 2, "cave.resolution_m": 0.1}, "replications": 3,
            "save_runs": True}
    spec = _spec(tmp_path, data)
    out = tmp_path / "out"
    real = os.write
    written = [0]

    def write(fd: int, data: bytes | memoryview) -> int:
        if not os.readlink(f"/proc/self/fd/{fd}").endswith("events.jsonl"):
            return real(fd, data)
        if written[0] >= 20_000:
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        n = real(fd, bytes(data[:20_000 - written[0]]))
        written[0] += n
        return n

    monkeypatch.setattr(os, "write", write)
    base = ["sweep", str(spec), "--executor", "serial", "--out", str(out), "--quiet"]
    assert main(base) == 74
    err = capsys.readouterr().err
    assert "events.jsonl: No space left on device (ENOSPC); the sweep stopped" in err
    assert "--resume" in err and "Traceback" not in err and len(err.strip().splitlines()) == 1
    rows = _rows(out)
    assert sum(status == "failed" for _, status in rows) == 1  # the run that met the full disk; none after it
    (failed_dir,) = [out / "runs" / f"{i:06d}" for i, s in rows if s == "failed"]
    assert (failed_dir / "PARTIAL").exists() and not list(failed_dir.rglob(".*.tmp"))
    monkeypatch.setattr(os, "write", real)
    assert main([*base, "--resume"]) == 0
    assert _rows(out) == [(i, "ok") for i in range(6)]
    assert not (failed_dir / "PARTIAL").exists()


def test_only_the_runs_of_workers_that_died_by_themselves_are_charged() -> None:
    from types import SimpleNamespace

    from spherex_des.sweep.process_pool import _died_by_themselves, _held_runs

    processes = [SimpleNamespace(pid=11, exitcode=-signal.SIGKILL), SimpleNamespace(pid=12, exitcode=-signal.SIGTERM),
                 SimpleNamespace(pid=13, exitcode=None), SimpleNamespace(pid=14, exitcode=1)]
    dead = _died_by_themselves(processes)
    assert dead == {11, 14}  # the pool's own SIGTERM to the survivors charges nobody
    slots = [11, 5, 12, 7, 14, -1, 0, 0]  # (pid, run index) pairs: 14 died idle
    assert _held_runs(slots, dead) == {5: 11}
