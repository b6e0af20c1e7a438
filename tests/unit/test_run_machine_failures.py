"""A run on a failing machine: SIGTERM, SIGKILL, a second Ctrl-C, a full disk, a file size limit.

The disk is made full two ways, both without root: in a subprocess by ``RLIMIT_FSIZE`` (Python ignores
SIGXFSZ, so the write past the limit fails with ``EFBIG``, as the kernel does it), and in process by an
``os.write`` that takes only the room left on a pretend disk, then raises ``ENOSPC`` (the short write then
the error a full file system gives).
"""

from __future__ import annotations

import errno
import hashlib
import json
import os
import resource
import signal
import subprocess
import time
from collections.abc import Callable
from pathlib import Path

import pytest

from spherex_des.cli import main
from tests.conftest import cli, cli_taking_ctrl_c

#: A run far longer than the tests (60 robots in the 420 m tube).
LONG = ("run", "lunar_pit", "--quiet", "--set", "mission.max_iterations=10000", "--set", "robots.count=60")
#: A run of about 0.5 MB of events in a second or two.
BUSY = ("run", "paper_case2", "--quiet", "--set", "cave.resolution_m=0.05", "--set", "robots.count=8",
        "--set", "mission.max_iterations=40")


def _start_long_run(out: Path, env: dict[str, str], min_bytes: int = 20_000, *extra: str) -> subprocess.Popen[bytes]:
    """Start the long run (with ``extra`` arguments) into ``out``; return once its event log holds ``min_bytes``."""
    proc = subprocess.Popen(cli_taking_ctrl_c(*LONG, *extra, "--out", str(out)), env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE)
    events = out / "events.jsonl"
    deadline = time.monotonic() + 90
    while time.monotonic() < deadline and not (events.exists() and events.stat().st_size >= min_bytes):
        time.sleep(0.02)
    assert proc.poll() is None, "the run ended before it could be stopped"
    return proc


def _whole_lines(raw: bytes) -> list[dict[str, object]]:
    """The records of an event log; every line must be a whole JSON record ending in a newline."""
    assert raw.endswith(b"\n")
    return [json.loads(line) for line in raw.decode().splitlines()]


def test_sigterm_is_handled_like_ctrl_c_and_sigkill_keeps_a_prefix(tmp_path: Path, cli_env: dict[str, str]) -> None:
    killed = tmp_path / "killed"
    proc = _start_long_run(killed, cli_env)
    proc.send_signal(signal.SIGKILL)
    proc.communicate(timeout=30)
    assert proc.returncode == -signal.SIGKILL
    kept = (killed / "events.jsonl").read_bytes()
    assert (killed / "PARTIAL").exists() and not (killed / "metrics.json").exists()
    # a kill in the middle of a write may cut the last line: the lines before it are whole records
    whole = kept[:kept.rfind(b"\n") + 1]
    assert len(_whole_lines(whole)) > 50

    term = tmp_path / "terminated"
    proc = _start_long_run(term, cli_env, len(kept) + 1)
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 143, err.decode()
    assert b"Traceback" not in err and b"terminated (SIGTERM): partial run written to" in err
    metrics = json.loads((term / "metrics.json").read_text())
    assert metrics["partial"] is True and metrics["stop_reason"] == "interrupted"
    raw = (term / "events.jsonl").read_bytes()
    assert hashlib.sha256(raw).hexdigest() == metrics["event_log_sha256"]
    _whole_lines(raw)
    assert (term / "PARTIAL").exists() and not list(term.glob(".*.tmp"))
    # the same seed gives the same log: what the SIGKILL left is the start of it
    assert raw.startswith(kept)


def _csv_rows(raw: bytes) -> list[str]:
    """The whole lines of a streamed ``timeseries.csv`` (a kill in the middle of a write may cut the last)."""
    return raw[:raw.rfind(b"\n") + 1].decode().splitlines()


def test_a_sigkilled_streamed_run_keeps_its_time_series_so_far_and_no_temporary_file(
        tmp_path: Path, cli_env: dict[str, str]) -> None:
    killed = tmp_path / "killed"
    proc = _start_long_run(killed, cli_env, 200_000, "--stream")
    proc.send_signal(signal.SIGKILL)
    proc.communicate(timeout=30)
    assert proc.returncode == -signal.SIGKILL
    assert not list(killed.rglob(".*.tmp")), sorted(p.name for p in killed.iterdir())
    assert sorted(p.name for p in killed.iterdir()) == ["PARTIAL", "events.jsonl", "scenario.yaml", "timeseries.csv"]
    series = _csv_rows((killed / "timeseries.csv").read_bytes())
    assert series[0].startswith("t_s,") and len(series) > 2
    events = (killed / "events.jsonl").read_bytes()
    # the report says the run is partial (and why there are no figures), in one line, exit 2
    report = subprocess.run(cli("report", str(killed)), env=cli_env, capture_output=True, timeout=60)
    err = report.stderr.decode()
    assert report.returncode == 2, err
    assert "Traceback" not in err and "partial run" in err and "metrics.json" in err

    # SIGTERM of the same run: its series (and log) begin with what the SIGKILL left
    term = tmp_path / "terminated"
    proc = _start_long_run(term, cli_env, len(events) + 1, "--stream")
    proc.send_signal(signal.SIGTERM)
    _, err_bytes = proc.communicate(timeout=60)
    assert proc.returncode == 143, err_bytes.decode()
    assert not list(term.rglob(".*.tmp"))
    whole = (term / "timeseries.csv").read_bytes()
    assert whole.endswith(b"\n") and whole.decode().splitlines()[:len(series)] == series
    assert (term / "events.jsonl").read_bytes().startswith(events[:events.rfind(b"\n") + 1])


@pytest.mark.slow
def test_a_second_ctrl_c_keeps_the_log_written_so_far(tmp_path: Path, cli_env: dict[str, str]) -> None:
    out = tmp_path / "twice"
    proc = _start_long_run(out, cli_env)
    proc.send_signal(signal.SIGINT)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err.decode()
    assert b"Traceback" not in err
    assert (out / "PARTIAL").exists() and not list(out.glob(".*.tmp"))
    assert len(_whole_lines((out / "events.jsonl").read_bytes())) > 50


def _limit_file_size(limit: int) -> Callable[[], None]:
    def apply() -> None:
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))
    return apply


def test_a_file_size_limit_stops_the_run_with_one_line_and_exit_74(tmp_path: Path, cli_env: dict[str, str]) -> None:
    out = tmp_path / "limited"
    limit = 200_000
    proc = subprocess.run(cli(*BUSY, "--out", str(out)), env=cli_env, capture_output=True,
                          preexec_fn=_limit_file_size(limit), timeout=120)
    err = proc.stderr.decode()
    assert proc.returncode == 74, err
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1
    assert f"cannot write {out / 'events.jsonl'}: File too large (EFBIG)" in err
    assert "marked PARTIAL" in err and proc.stdout == b""
    assert sorted(p.name for p in out.iterdir()) == ["PARTIAL", "events.jsonl", "scenario.yaml", "snapshots"]
    assert not list(out.rglob(".*.tmp"))
    raw = (out / "events.jsonl").read_bytes()
    assert 0 < len(raw) <= limit
    assert len(_whole_lines(raw)) > 100
    assert "File too large" in (out / "PARTIAL").read_text()


def _disk_with_room(monkeypatch: pytest.MonkeyPatch, target: Path, room: int) -> None:
    """Writes to ``target`` get ``room`` bytes in all, as on a disk that fills up: a short write, then ENOSPC."""
    real = os.write

    def write(fd: int, data: bytes | memoryview) -> int:
        try:
            same = target.exists() and os.path.samestat(os.fstat(fd), os.stat(target))
        except OSError:
            same = False
        if not same:
            return real(fd, data)
        left = room - os.fstat(fd).st_size
        if left <= 0:
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        return real(fd, bytes(data[:left]))

    monkeypatch.setattr(os, "write", write)


def test_a_full_disk_during_a_streamed_run_leaves_a_consistent_partial_directory(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "full"
    _disk_with_room(monkeypatch, out / "events.jsonl", 150_000)
    code = main([*BUSY, "--stream", "--out", str(out)])
    err = capsys.readouterr().err
    assert code == 74, err
    assert f"cannot write {out / 'events.jsonl'}: No space left on device (ENOSPC)" in err
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1
    # no temporary file; the streamed time series keeps its rows so far; the log is cut back to its last whole batch
    assert sorted(p.name for p in out.iterdir()) == ["PARTIAL", "events.jsonl", "scenario.yaml", "snapshots",
                                                     "timeseries.csv"]
    assert (out / "timeseries.csv").read_bytes().endswith(b"\n")
    assert not list(out.rglob(".*.tmp"))
    raw = (out / "events.jsonl").read_bytes()
    assert 0 < len(raw) <= 150_000
    _whole_lines(raw)


def test_a_full_disk_on_the_streamed_time_series_keeps_whole_rows(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "full"
    _disk_with_room(monkeypatch, out / "timeseries.csv", 50_000)
    code = main([*BUSY, "--stream", "--out", str(out)])
    err = capsys.readouterr().err
    assert code == 74, err
    assert f"cannot write {out / 'timeseries.csv'}: No space left on device (ENOSPC)" in err
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1
    assert not list(out.rglob(".*.tmp")) and (out / "PARTIAL").exists() and not (out / "metrics.json").exists()
    raw = (out / "timeseries.csv").read_bytes()
    # cut back to the last whole batch of rows: every line whole, with every column
    assert 0 < len(raw) <= 50_000 and raw.endswith(b"\n")
    lines = raw.decode().splitlines()
    assert len(lines) > 1 and {line.count(",") for line in lines} == {lines[0].count(",")}
    _whole_lines((out / "events.jsonl").read_bytes())
