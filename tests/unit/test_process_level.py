"""Properties that need real processes: determinism across interpreters, Ctrl-C, packaging."""

from __future__ import annotations

import hashlib
import json
import signal
import subprocess
import sys
import time
import zipfile
from pathlib import Path

from tests.conftest import REPO, SMALL, cli, cli_taking_ctrl_c

SMALL_ARGS = [a for o in SMALL for a in ("--set", o)]


def test_same_seed_same_bytes_across_processes(tmp_path: Path, cli_env: dict[str, str]) -> None:
    outs = []
    for name in ("a", "b"):
        out = tmp_path / name
        subprocess.run(cli("run", "paper_case2", *SMALL_ARGS, "--seed", "11", "--quiet", "--out", str(out)),
                       check=True, env=cli_env, capture_output=True)
        outs.append(out)
    a, b = ((o / "events.jsonl").read_bytes() for o in outs)
    assert a == b and len(a) > 1000
    other = tmp_path / "c"
    subprocess.run(cli("run", "paper_case2", *SMALL_ARGS, "--seed", "12", "--quiet", "--out", str(other)),
                   check=True, env=cli_env, capture_output=True)
    assert (other / "events.jsonl").read_bytes() != a


def test_ctrl_c_leaves_a_consistent_partial_run(tmp_path: Path, cli_env: dict[str, str]) -> None:
    out = tmp_path / "interrupted"
    # a run far longer than the test: 60 robots in the 420 m tube
    # SIGINT at its default action whatever this suite inherited (a suite run in the background ignores it)
    args = cli_taking_ctrl_c("run", "lunar_pit", "--quiet", "--out", str(out), "--set",
                             "mission.max_iterations=10000", "--set", "robots.count=60")
    # PYTHONFAULTHANDLER: a run that does not stop is made to print where it is (SIGABRT below)
    proc = subprocess.Popen(args, env={**cli_env, "PYTHONFAULTHANDLER": "1"}, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE)
    events = out / "events.jsonl"
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and not (events.exists() and events.stat().st_size > 20_000):
        time.sleep(0.05)
    assert proc.poll() is None, "the run ended before it could be interrupted"
    proc.send_signal(signal.SIGINT)
    try:
        _, err = proc.communicate(timeout=60)
    except subprocess.TimeoutExpired:
        proc.send_signal(signal.SIGABRT)   # the fault handler prints every thread's stack
        _, err = proc.communicate(timeout=30)
        raise AssertionError(f"the run had not stopped 60 s after SIGINT:\n{err.decode()}") from None
    assert proc.returncode == 130, err.decode()
    assert (out / "PARTIAL").exists()
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["partial"] is True and metrics["stop_reason"] == "interrupted"
    raw = (out / "events.jsonl").read_bytes()
    assert hashlib.sha256(raw).hexdigest() == metrics["event_log_sha256"]
    lines = raw.decode().splitlines()
    assert all(json.loads(line)["kind"] for line in lines)  # every line is a whole record
    assert not list(out.glob(".*.tmp"))
    assert b"Traceback" not in err


def test_wheel_ships_the_bundled_scenarios(tmp_path: Path) -> None:
    import importlib.util

    # the build backend is not a dependency: pip fetches it for an isolated build when it is not at hand
    isolation = [] if importlib.util.find_spec("hatchling") is None else ["--no-build-isolation"]
    subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", *isolation, "-q",
                    "-w", str(tmp_path), str(REPO)], check=True, capture_output=True)
    (wheel,) = tmp_path.glob("*.whl")
    names = zipfile.ZipFile(wheel).namelist()
    for scenario in (REPO / "scenarios").glob("*.yaml"):
        assert f"spherex_des/data/scenarios/{scenario.name}" in names
    assert "spherex_des/py.typed" in names


def test_top_level_scenarios_are_the_package_files() -> None:
    assert (REPO / "scenarios").resolve() == (REPO / "spherex_des" / "data" / "scenarios").resolve()
