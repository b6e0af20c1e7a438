"""``tools/fuzz.py``: hostile input to the command line ends in a clear exit, never a traceback.

The default suite runs 30 fast cases in this process (``validate`` and ``sweep --validate``, through the CLI's
``main``) and CASES_FORKED cases of every kind in children of the fork server under the tool's limits; the
slow suite runs 1,000 more and checks on a seeded sample that the fork server and a new interpreter per case
(the reference) give the same exit codes.  The 10,000-case run is a documented command (docs/reliability.md).
"""

from __future__ import annotations

import contextlib
import importlib.util
import io
import os
import random
import socket
import sys
from pathlib import Path
from types import ModuleType

import pytest

from spherex_des.cli import main

TOOL = Path(__file__).resolve().parents[2] / "tools" / "fuzz.py"


def load_tool() -> ModuleType:
    spec = importlib.util.spec_from_file_location("fuzz_tool", TOOL)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module   # its dataclasses look their module up
    spec.loader.exec_module(module)
    return module


fuzz = load_tool()


def in_process_cases(count: int) -> list[object]:
    keys = fuzz._scenario_keys()
    out, index = [], 0
    while len(out) < count:
        case = fuzz.draw_case(0, index, keys)
        index += 1
        fast = case.argv[0] == "validate" or (case.argv[:1] == ["sweep"] and "--validate" in case.argv)
        if fast and not case.needs_run and all(what != "fifo" for _, what in case.special):
            out.append(case)
    return out


def test_draws_are_deterministic() -> None:
    keys = fuzz._scenario_keys()
    assert [fuzz.draw_case(3, k, keys) for k in range(20)] == [fuzz.draw_case(3, k, keys) for k in range(20)]


@pytest.mark.parametrize("case", in_process_cases(30), ids=lambda c: f"{c.index}-{c.kind}")
def test_fuzz_case_in_process(case: object, tmp_path: Path) -> None:
    fuzz.prepare(case, tmp_path, None)
    err, old = io.StringIO(), Path.cwd()
    os.chdir(tmp_path)
    try:
        with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
            code = main(list(case.argv))  # type: ignore[attr-defined]
    finally:
        os.chdir(old)
    assert code in (0, 2) and "Traceback" not in err.getvalue(), (case, err.getvalue()[-1500:])


#: Cases of seed 1 the default suite runs in children of the fork server (every kind, two at a time).
CASES_FORKED = 200


def test_fuzz_cases_in_forked_children(capsys: pytest.CaptureFixture[str]) -> None:
    code = fuzz.main(["--cases", str(CASES_FORKED), "--seed", "1", "--jobs", "2", "--isolation", "fork"])
    assert code == 0, capsys.readouterr().out[-3000:]


@pytest.mark.slow
def test_fuzz_1000_more_cases_in_forked_children(capsys: pytest.CaptureFixture[str]) -> None:
    code = fuzz.main(["--cases", "1000", "--first", str(CASES_FORKED), "--seed", "1", "--jobs", "2"])
    assert code == 0, capsys.readouterr().out[-3000:]


def test_the_fork_server_reports_a_memory_failure_and_a_hang(tmp_path: Path) -> None:
    server = fuzz.ForkServer()
    try:
        probe = fuzz.Case(0, "probe", ["validate", "paper_case1"])
        ok = fuzz.run_case_fork(probe, None, 5.0, 1 << 30, 30.0, server)
        assert (ok.code, ok.failure) == ("0", "")
        # an address space smaller than what the server had mapped: the first allocation fails
        starved = fuzz.run_case_fork(probe, None, 5.0, 64 << 20, 30.0, server)
        assert starved.failure and ("MemoryError" in starved.failure or starved.code.startswith("signal"))
        # a scheduler that takes the connection and never answers: the wall limit kills the child's group
        with socket.socket() as listener:
            listener.bind(("127.0.0.1", 0))
            listener.listen(1)
            spec = tmp_path / "spec.yaml"
            spec.write_text("name: s\nscenario: paper_case1\nparameters:\n  robots.count: [2]\n"
                            "replications: 1\nseed: 1\n", encoding="utf-8")
            hang = fuzz.Case(1, "probe", ["sweep", str(spec), "--quiet", "--out", str(tmp_path / "o"),
                                          "--scheduler", f"tcp://127.0.0.1:{listener.getsockname()[1]}"])
            hung = fuzz.run_case_fork(hang, None, 5.0, 1 << 30, 2.0, server)
        assert hung.code == "timeout" and "wall time" in hung.failure
        again = fuzz.run_case_fork(probe, None, 5.0, 1 << 30, 30.0, server)   # the server goes on
        assert (again.code, again.failure) == ("0", "")
    finally:
        server.close()
    assert server.proc.returncode == 0


#: A stand-in fork server that answers a request's two lines (a process id, a wait status) in one write, as the
#: real one does when its child ends before the caller has read the first line.
BOTH_LINES_AT_ONCE = ("import os, sys\nsys.stdout.buffer.write(b'ready 0\\n'); sys.stdout.flush()\n"
                      "for line in sys.stdin.buffer:\n"
                      "    os.write(1, f'{os.getpid()}\\n{2 << 8}\\n'.encode())\n")


def test_a_status_that_comes_with_the_process_id_is_not_a_hang() -> None:
    # found by the 10,000-case run: 7 instant cases were "no exit within 30 s", the status read into the
    # reply pipe's buffer with the process id while the wait looked at the pipe itself
    server = fuzz.ForkServer([sys.executable, "-c", BOTH_LINES_AT_ONCE])
    try:
        for _ in range(3):
            assert server.run({"argv": []}, 5.0) == (2 << 8, False)
    finally:
        server.close()


@pytest.mark.slow
def test_fork_and_process_isolation_give_the_same_exit_codes(tmp_path: Path) -> None:
    keys = fuzz._scenario_keys()
    sample = sorted(random.Random(22).sample(range(10_000), 40))
    cases = [fuzz.draw_case(0, k, keys) for k in sample]
    base = fuzz.make_base_run(tmp_path)
    server = fuzz.ForkServer()
    try:
        forked = [fuzz.run_case_fork(c, base, 5.0, 1 << 30, 30.0, server) for c in cases]
    finally:
        server.close()
    spawned = [fuzz.run_case(c, base, 5.0, 1 << 30, 30.0) for c in cases]
    assert [(o.case.index, o.code, bool(o.failure)) for o in forked] == \
        [(o.case.index, o.code, bool(o.failure)) for o in spawned]
    assert len({o.code for o in spawned}) > 1   # the sample is not all of one exit code
