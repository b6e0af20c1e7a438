"""Fuzz the command line with hostile input: every case must end in a clear exit, never a traceback::

    python tools/fuzz.py --cases 2000 --seed 0

Case ``k`` of seed ``S`` draws from ``random.Random(f"{S}:{k}")`` one of: a mutated bundled scenario (type swaps,
out-of-range numbers, NaN/inf strings, deleted and added keys, deep nesting), ``--set`` override strings,
``--fault`` strings, sweep specs (``sweep --validate``), map files (PGM headers, map YAML), special files (a FIFO,
a symlink to ``/dev/zero``, a directory), YAML bombs, hostile names (terminal markup, mathtext, 300 characters,
path traversal), each given to ``validate``, a tiny ``run``, ``report`` or ``compare`` (on a damaged copy of a tiny
run). Each case runs in its own process and folder with 5 s of CPU time (``RLIMIT_CPU``), 30 s of wall time (a
process blocked on a FIFO uses no CPU) and a 1 GiB address-space limit (``RLIMIT_AS``). A case fails on a traceback
or ``MemoryError`` in its output, on a hang past either limit or on death by a signal; ``--first K --cases 1``
re-runs case ``K`` alone. With ``--isolation fork`` (the default) each case is a child forked by a server that
has imported the package once (``tools/fuzz_fork.py``, one per job); ``--isolation process`` starts a new
interpreter per case, the reference (both give the same exit codes; a new interpreter costs about a second of
imports per case). Prints each failure with its reproducer, then the counts per exit code as JSON; exit 0
when no case failed, 1 otherwise.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import random
import select
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time
from collections import Counter
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

#: A tiny run of a bundled paper scenario (a few seconds at most).
TINY = ["--set", "cave.resolution_m=0.1", "--set", "robots.count=3", "--set", "mission.max_iterations=1"]

#: Strings that have broken programs before: markup, mathtext, traversal, control and huge text.
HOSTILE_TEXT = ["[/bold]", "[red]x[/red]", "x[/y]", "$\\bad{$", "$x^{$", "$$", "../../../../ESCAPED", "/etc/passwd",
                "a" * 300, "/".join(["p"] * 150), "", " ", "\x1b[31mred", "<script>x</script>",
                "%s%n%x", "{0}", "é☃𝔘", "-rf", "--help", "\n", "x" * 5000, "~", "."]

#: Values of the wrong kind or out of any range.
HOSTILE_VALUES: list[Any] = [None, True, False, 0, -1, 1, 2**63, -(2**63), 10**400, 1e308, -1e308, 1e-320, 0.5,
                             ".nan", ".inf", "-.inf", "nan", "inf", "NaN", "1e999", "-0", "", "x", [], {}, [1, 2],
                             {"a": 1}, [[[[]]]], "[1,2", "{", "!!python/object:os.system", "0x10", "1_000",
                             "2026-01-01", "~", "*a", "&a x"]

#: The fork server of ``--isolation fork``.
FORK_SERVER = Path(__file__).resolve().with_name("fuzz_fork.py")

#: A run directory's files a damaged copy may lose or have garbled.
RUN_FILES = ["scenario.yaml", "events.jsonl", "metrics.json", "timeseries.csv", "PARTIAL", "snapshots/k0001.npz"]


@dataclass
class Case:
    """One fuzz case: the command's arguments and the files to create in its folder first."""

    index: int
    kind: str
    argv: list[str]
    files: dict[str, bytes] = field(default_factory=dict)
    special: list[tuple[str, str]] = field(default_factory=list)   # (name, "fifo" | "devzero" | "dir")
    needs_run: bool = False   # the folder gets a copy of the tiny base run as ``base/``

    def reproducer(self) -> str:
        """A shell line that re-runs the case alone."""
        return f"python tools/fuzz.py --first {self.index} --cases 1 --seed SEED   # {self.kind}: {self.argv!r}"


# ---------------------------------------------------------------------------------------------------------- draws


def _bundled(name: str) -> dict[str, Any]:
    from spherex_des.scenario.loader import bundled_dir

    data = yaml.safe_load((bundled_dir() / f"{name}.yaml").read_text(encoding="utf-8"))
    return data if isinstance(data, dict) else {}


def _leaf_paths(node: Any, prefix: tuple[Any, ...] = ()) -> list[tuple[Any, ...]]:
    if len(prefix) > 8:   # inside a deep nest made by an earlier mutation
        return [prefix]
    if isinstance(node, dict):
        return [p for k, v in node.items() for p in _leaf_paths(v, (*prefix, k))] or [prefix]
    if isinstance(node, list) and node:
        return [p for i, v in enumerate(node) for p in _leaf_paths(v, (*prefix, i))]
    return [prefix]


def _set(node: Any, path: tuple[Any, ...], value: Any) -> None:
    for part in path[:-1]:
        node = node[part]
    node[path[-1]] = value


def _get(node: Any, path: tuple[Any, ...]) -> Any:
    for part in path:
        node = node[part]
    return node


def _delete(node: Any, path: tuple[Any, ...]) -> None:
    for part in path[:-1]:
        node = node[part]
    del node[path[-1]]


def _nested(depth: int) -> Any:
    value: Any = 1
    for i in range(depth):
        value = {"k": value} if i % 2 else [value]
    return value


def _mutate(rng: random.Random, data: dict[str, Any]) -> None:
    for _ in range(rng.randint(1, 3)):
        paths = [p for p in _leaf_paths(data) if p]
        if not paths:
            data["name"] = rng.choice(HOSTILE_VALUES)
            continue
        path = rng.choice(paths)
        what = rng.choice(["swap", "range", "special", "delete", "add", "nest"])
        old = _get(data, path)
        if what == "swap":
            _set(data, path, rng.choice(HOSTILE_VALUES))
        elif what == "range":
            scale = rng.choice([-1.0, 0.0, 1e-12, 1e6, 1e12, 1e300])
            _set(data, path, (old * scale if isinstance(old, int | float) and not isinstance(old, bool) else scale))
        elif what == "special":
            _set(data, path, rng.choice([".nan", ".inf", "-.inf", "nan", "inf", float("nan"), float("inf")]))
        elif what == "delete":
            _delete(data, path)
        elif what == "add":
            parent = _get(data, path[:-1])
            if isinstance(parent, dict):
                parent[rng.choice(["extra", "x" * 300, "[/b]", "name", "__class__", 1, None])] = rng.choice(
                    HOSTILE_VALUES)
        else:
            _set(data, path, _nested(rng.choice([5, 50, 500])))


def _dump(data: Any) -> bytes:
    limit = sys.getrecursionlimit()
    sys.setrecursionlimit(max(limit, 20_000))   # a deeply nested value (the dumper recurses per level)
    try:
        return yaml.safe_dump(data, sort_keys=False, allow_unicode=True).encode("utf-8")
    finally:
        sys.setrecursionlimit(limit)


def _scenario_keys() -> list[str]:
    from spherex_des.scenario.schema import Scenario

    keys: list[str] = []

    def walk(model: Any, prefix: str) -> None:
        for name, info in model.model_fields.items():
            ann = info.annotation
            if isinstance(ann, type) and hasattr(ann, "model_fields"):
                walk(ann, f"{prefix}{name}.")
            else:
                keys.append(f"{prefix}{name}")

    walk(Scenario, "")
    return keys


def _value_text(rng: random.Random) -> str:
    value = rng.choice(HOSTILE_VALUES + HOSTILE_TEXT[:12])
    return value if isinstance(value, str) else json.dumps(value)


def _override(rng: random.Random, keys: list[str]) -> str:
    key = rng.choice([*keys, "", "x", "robots", "robots.count.x", "a..b", "." * 20, "robots.0", "[/b]"])
    if rng.random() < 0.1:
        return rng.choice(["", "=", "=1", "robots.count", "robots.count==2", "a=b=c", "x" * 400 + "=1"])
    return f"{key}={_value_text(rng)}"


FAULT_KINDS = ["robot_loss", "radio_failure", "hop_mishap", "stuck", "battery_cell_loss", "mirror_misalignment",
               "base1_outage", "meteor", "", "ROBOT_LOSS"]
FAULT_KEYS = ["robot", "t", "rate_per_hour", "rate_per_hop", "duration_s", "radio", "mishap",
              "capacity_lost_fraction", "pointing_error_mrad", "x", "", "t.t"]


def _fault(rng: random.Random) -> str:
    kind = rng.choice(FAULT_KINDS)
    parts = []
    for _ in range(rng.randint(0, 4)):
        value = rng.choice(["1", "0", "-1", "3", "48", "1e9", "nan", "inf", "-inf", "tx", "rx", "both", "tumble",
                            "0.5", "2", "", "x", "1e-300", "9" * 5000, "[1]", "{a: 1}"])
        parts.append(f"{rng.choice(FAULT_KEYS)}={value}" if rng.random() < 0.9 else rng.choice(["=", ",", "a"]))
    sep = rng.choice([":", ":", ":", "", "::", ";"])
    return f"{kind}{sep}{','.join(parts)}"


def _sweep_spec(rng: random.Random, keys: list[str]) -> bytes:
    spec: dict[Any, Any] = {"name": "fz", "scenario": "paper_case1",
                            "parameters": {"robots.count": [2, 3]}, "replications": 1, "seed": 1}
    for _ in range(rng.randint(1, 3)):
        what = rng.choice(["name", "scenario", "range", "param", "repl", "seed", "delete", "extra", "fixed"])
        if what == "name":
            spec["name"] = rng.choice(HOSTILE_TEXT + HOSTILE_VALUES)
        elif what == "scenario":
            spec["scenario"] = rng.choice(["nope", "../../etc/passwd", "/dev/zero", ".", "s.yaml", 3, None, []])
        elif what == "range":
            spec["parameters"] = {rng.choice(keys): rng.choice(["1..10000000000", "1..3", "3..1", "1..", "..",
                                                                "0.1..0.5:0.1", "1..5:0", "1..5:-1", "a..b"])}
        elif what == "param":
            spec["parameters"] = {rng.choice([*keys, "x", ""]): rng.choice([[], [None], HOSTILE_VALUES[:6], 5,
                                                                            "x", {"a": 1}])}
        elif what == "repl":
            spec["replications"] = rng.choice([0, -1, 10**12, 1.5, "x", None, 10**400])
        elif what == "seed":
            spec["seed"] = rng.choice([-1, 2**70, "x", None, 1.5])
        elif what == "delete":
            spec.pop(rng.choice(list(spec) or ["name"]), None)
        elif what == "extra":
            spec[rng.choice(["extra", "[/b]", 1])] = rng.choice(HOSTILE_VALUES)
        else:
            spec["fixed"] = {rng.choice(keys): rng.choice(HOSTILE_VALUES)}
    return _dump(spec)


def _pgm(rng: random.Random) -> bytes:
    w, h = rng.choice([(60, 20), (0, 0), (1, 1), (10**6, 10**6), (-1, 5), (60, 20)])
    maxval = rng.choice([255, 255, 0, 65535, 65536, -1, 10**30])
    header = rng.choice([f"P5\n{w} {h}\n{maxval}\n", f"P2\n{w} {h}\n{maxval}\n", "P5\n", "P9\n1 1\n255\n",
                         f"P5 {w} {h} {maxval} ", "", "\x89PNG\r\n\x1a\n"]).encode()
    size = max(0, min(w * h if w > 0 and h > 0 else 0, 5000))
    body = bytes([254]) * size
    if rng.random() < 0.3:
        body = body[: size // 2]
    return header + body


def _map_yaml(rng: random.Random) -> bytes:
    meta: dict[Any, Any] = {"image": "m.pgm", "resolution": 0.1, "origin": [0.0, 0.0, 0.0], "negate": 0,
                            "occupied_thresh": 0.65, "free_thresh": 0.196}
    for _ in range(rng.randint(0, 2)):
        key = rng.choice([*meta, "mode", "extra"])
        meta[key] = rng.choice([*HOSTILE_VALUES, "m.pgm", "/dev/zero", "..", "sub", [1e308, 1e308, 0],
                                [-1e308, 0, 0], [0, 0, 1], "scale", "raw"])
    return _dump(meta)


def _corridor_pgm() -> bytes:
    rows = [bytes([0]) * 60] + [bytes([0]) + bytes([254]) * 58 + bytes([0]) for _ in range(18)] + [bytes([0]) * 60]
    return b"P5\n60 20\n255\n" + b"".join(rows)


BOMBS = [b"name: x\na: &a [*a, *a]\n",
         b"a: &a [x, x, x, x, x, x, x, x, x]\nb: &b [*a, *a, *a, *a, *a, *a, *a, *a, *a]\n"
         b"c: &c [*b, *b, *b, *b, *b, *b, *b, *b, *b]\nd: &d [*c, *c, *c, *c, *c, *c, *c, *c, *c]\n"
         b"e: &e [*d, *d, *d, *d, *d, *d, *d, *d, *d]\nf: &f [*e, *e, *e, *e, *e, *e, *e, *e, *e]\n"
         b"g: &g [*f, *f, *f, *f, *f, *f, *f, *f, *f]\nh: &h [*g, *g, *g, *g, *g, *g, *g, *g, *g]\n"
         b"i: &i [*h, *h, *h, *h, *h, *h, *h, *h, *h]\n",
         b"[" * 100_000 + b"]" * 100_000, b"{a: " * 50_000 + b"1" + b"}" * 50_000, b"\xff\xfe\x00garbage",
         b"!!python/object/apply:os.system ['echo pwned']\n", b"name: " + b"9" * 100_000 + b"\n",
         b"robots:\n  count: " + b"9" * 5000 + b"\n", b"- " * 10_000 + b"x\n", b"&a x: *a\n", b"? " * 3000 + b"x\n",
         b"%YAML 9.9\n---\nname: x\n", b"name: x\n---\nname: y\n", b"\x00" * 1000]


def draw_case(seed: int, index: int, keys: list[str]) -> Case:
    """Case ``index`` of ``seed`` (a pure function of both)."""
    rng = random.Random(f"{seed}:{index}")
    kind = rng.choice(["scenario", "scenario", "override", "override", "fault", "fault", "sweep", "map", "special",
                       "bomb", "name", "report", "compare"])
    if kind == "scenario":
        data = _bundled(rng.choice(["paper_case1", "paper_case2", "lunar_pit", "lunar_pit_mirrors"]))
        _mutate(rng, data)
        cmd = ["validate", "s.yaml"] if rng.random() < 0.7 else ["run", "s.yaml", "--quiet", *TINY, "--out", "r"]
        return Case(index, kind, cmd, {"s.yaml": _dump(data)})
    if kind == "override":
        sets = [a for _ in range(rng.randint(1, 3)) for a in ("--set", _override(rng, keys))]
        cmd = ["validate", "paper_case1", *sets] if rng.random() < 0.7 else \
            ["run", "paper_case1", "--quiet", *TINY, *sets, "--out", "r"]
        return Case(index, kind, cmd)
    if kind == "fault":
        faults = [a for _ in range(rng.randint(1, 3)) for a in ("--fault", _fault(rng))]
        cmd = ["validate", "paper_case1", *faults] if rng.random() < 0.5 else \
            ["run", "paper_case1", "--quiet", *TINY, "--set", "mission.max_iterations=2", *faults, "--out", "r"]
        return Case(index, kind, cmd)
    if kind == "sweep":
        return Case(index, kind, ["sweep", "spec.yaml", "--validate"], {"spec.yaml": _sweep_spec(rng, keys)})
    if kind == "map":
        files = {"m.yaml": _map_yaml(rng), "m.pgm": _pgm(rng) if rng.random() < 0.6 else _corridor_pgm()}
        cmd = ["validate" if rng.random() < 0.6 else "run", "paper_case1", "--set", "cave.generator=map_file",
               "--set", "cave.map_yaml=m.yaml", "--set", "cave.entrance_xy_m=[0.5,1.0]", "--set", "robots.count=2",
               "--set", "mission.max_iterations=1"]
        if cmd[0] == "run":
            cmd += ["--quiet", "--out", "r"]
        return Case(index, kind, cmd, files)
    if kind == "special":
        what = rng.choice(["fifo", "devzero", "dir"])
        target = rng.choice(["scenario", "map_yaml", "image", "spec", "report"])
        special = [("x", what)]
        if target == "scenario":
            return Case(index, kind, ["validate", "x"], special=special)
        if target == "map_yaml":
            return Case(index, kind, ["validate", "paper_case1", "--set", "cave.generator=map_file",
                                      "--set", "cave.map_yaml=x"], special=special)
        if target == "image":
            meta = _dump({"image": "x", "resolution": 0.1, "origin": [0.0, 0.0, 0.0]})
            return Case(index, kind, ["validate", "paper_case1", "--set", "cave.generator=map_file",
                                      "--set", "cave.map_yaml=m.yaml"], {"m.yaml": meta}, special)
        if target == "spec":
            return Case(index, kind, ["sweep", "x", "--validate"], special=special)
        name = rng.choice(RUN_FILES[:4])
        return Case(index, kind, ["report", "base"], special=[(f"base/{name}", what)], needs_run=True)
    if kind == "bomb":
        bomb = rng.choice(BOMBS)
        cmd = rng.choice([["validate", "b.yaml"], ["sweep", "b.yaml", "--validate"], ["run", "b.yaml", "--quiet"]])
        return Case(index, kind, cmd, {"b.yaml": bomb})
    if kind == "name":
        name = rng.choice(HOSTILE_TEXT)
        where = rng.choice(["set", "out", "spec", "scenario_file"])
        if where == "set":
            return Case(index, kind, ["validate", "paper_case1", "--set", f"name={name}"])
        if where == "out":
            return Case(index, kind, ["run", "paper_case1", "--quiet", *TINY, "--out", name or "."])
        if where == "spec":
            spec = _dump({"name": name, "scenario": "paper_case1", "parameters": {"robots.count": [2]}})
            return Case(index, kind, ["sweep", "spec.yaml", "--validate"], {"spec.yaml": spec})
        return Case(index, kind, ["validate", name or "."])
    # report / compare on a damaged copy of the tiny base run
    damage = rng.choice(["empty", "half", "garble", "remove", "dir", "huge_line", "nan"])
    name = rng.choice(RUN_FILES)
    argv = ["report", "base"] if kind == "report" else ["compare", "base", "good", "--out", "cmp"]
    if kind == "compare" and rng.random() < 0.3:
        argv = ["compare", "base", "base", "--no-plots", "--json"]
    return Case(index, kind, argv, {"__damage__": f"{name}:{damage}".encode()}, needs_run=True)


# ---------------------------------------------------------------------------------------------------------- cases


def _damage(run: Path, spec: str, rng: random.Random) -> None:
    name, how = spec.rsplit(":", 1)
    path = run / name
    if not path.exists() and how != "dir":
        return
    if how == "remove":
        path.unlink() if path.is_file() else shutil.rmtree(path)
    elif how == "dir":
        if path.is_file():
            path.unlink()
        path.mkdir(parents=True, exist_ok=True)
    elif how == "empty":
        path.write_bytes(b"")
    elif how == "half":
        data = path.read_bytes()
        path.write_bytes(data[: len(data) // 2])
    elif how == "garble":
        data = bytearray(path.read_bytes())
        for _ in range(max(1, len(data) // 50)):
            if data:
                data[rng.randrange(len(data))] = rng.randrange(256)
        path.write_bytes(bytes(data))
    elif how == "huge_line":
        path.write_bytes(path.read_bytes() + b"9" * 200_000 + b"\n")
    else:
        path.write_bytes(path.read_bytes().replace(b"0.", b"NaN", 3))


def prepare(case: Case, folder: Path, base_run: Path | None) -> None:
    """Create the case's files in ``folder`` (a copy of the base run, damaged, when it needs one)."""
    if case.needs_run and base_run is not None:
        shutil.copytree(base_run, folder / "base", symlinks=True)
        shutil.copytree(base_run, folder / "good", symlinks=True)
    for name, data in case.files.items():
        if name == "__damage__":
            _damage(folder / "base", data.decode(), random.Random(case.index))
            continue
        (folder / name).write_bytes(data)
    for name, what in case.special:
        path = folder / name
        if path.is_dir() and not path.is_symlink():
            shutil.rmtree(path)
        elif path.exists() or path.is_symlink():
            path.unlink()
        if what == "fifo":
            os.mkfifo(path)
        elif what == "devzero":
            path.symlink_to("/dev/zero")
        else:
            path.mkdir()


def _limits(mem_bytes: int, cpu_s: float) -> Callable[[], None]:
    def apply() -> None:
        import resource

        resource.setrlimit(resource.RLIMIT_AS, (mem_bytes, mem_bytes))
        cpu = max(1, int(cpu_s + 0.999))
        resource.setrlimit(resource.RLIMIT_CPU, (cpu, cpu + 1))   # SIGXCPU past the limit
        os.setsid()
    return apply


@dataclass
class Outcome:
    """What one case gave: its exit code (or ``timeout``/``signal N``) and the failure, if any."""

    case: Case
    code: str
    failure: str = ""
    seconds: float = 0.0


FAILURE_MARKS = ("Traceback (most recent call last)", "MemoryError", "internal error")


def case_env() -> dict[str, str]:
    """The environment of a case: one thread per numerical library, no display, a wide terminal, fault handler."""
    return {**os.environ, "OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1",
            "MPLBACKEND": "Agg", "COLUMNS": "200", "PYTHONFAULTHANDLER": "1"}


def judge(case: Case, returncode: int, text: str, seconds: float, timeout_s: float) -> Outcome:
    """The outcome of a case that ended with ``returncode`` (negative: killed by that signal) and printed ``text``."""
    if returncode < 0:
        what = f"more than {timeout_s:g} s of CPU time" if -returncode == 24 else f"killed by signal {-returncode}"
        return Outcome(case, f"signal {-returncode}", what, seconds)
    for mark in FAILURE_MARKS:
        if mark in text:
            return Outcome(case, str(returncode), f"{mark!r} in the output:\n{text[-1500:]}", seconds)
    return Outcome(case, str(returncode), "", seconds)


def run_case(case: Case, base_run: Path | None, timeout_s: float, mem_bytes: int, wall_s: float) -> Outcome:
    """Run one case in a new interpreter (``--isolation process``, the reference) and folder; judge its output.

    ``timeout_s`` is CPU time (``RLIMIT_CPU``: a busy loop is killed by SIGXCPU); ``wall_s`` catches a process
    that blocks without using the CPU (a FIFO).  On a loaded machine wall time says little about a hang.
    """
    with tempfile.TemporaryDirectory(prefix="fuzz-") as tmp:
        folder = Path(tmp)
        prepare(case, folder, base_run)
        t0 = time.perf_counter()
        proc = subprocess.Popen([sys.executable, "-m", "spherex_des", *case.argv], cwd=folder, env=case_env(),
                                stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                preexec_fn=_limits(mem_bytes, timeout_s))
        try:
            out, err = proc.communicate(timeout=wall_s)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, 9)
            proc.communicate()
            return Outcome(case, "timeout", f"no exit within {wall_s:g} s (wall time)", time.perf_counter() - t0)
        seconds = time.perf_counter() - t0
    text = err.decode("utf-8", "replace") + out.decode("utf-8", "replace")
    return judge(case, proc.returncode, text, seconds, timeout_s)


class ForkServer:
    """A ``tools/fuzz_fork.py`` process: the package imported once, one forked child per case."""

    def __init__(self, command: list[str] | None = None) -> None:
        self.proc = subprocess.Popen(command or [sys.executable, str(FORK_SERVER)], env=case_env(),
                                     stdin=subprocess.PIPE, stdout=subprocess.PIPE)
        assert self.proc.stdin is not None and self.proc.stdout is not None
        self.requests, self.replies = self.proc.stdin, self.proc.stdout
        # the replies are read from the descriptor into a buffer of our own: a reader's buffer could hold the
        # next line already while the descriptor, which ``select`` waits on, has nothing more to give
        self._fd, self._pending = self.replies.fileno(), b""
        ready = self._line(None)
        if ready is None or not ready.startswith(b"ready"):
            raise RuntimeError(f"the fork server did not start (it said {ready!r})")

    def _line(self, timeout_s: float | None) -> bytes | None:
        """The server's next reply line; None when none is complete within ``timeout_s`` seconds (None: wait)."""
        deadline = None if timeout_s is None else time.monotonic() + timeout_s
        while b"\n" not in self._pending:
            if deadline is not None:
                ready, _, _ = select.select([self._fd], [], [], max(0.0, deadline - time.monotonic()))
                if not ready:
                    return None
            chunk = os.read(self._fd, 4096)
            if not chunk:
                raise RuntimeError(f"the fork server ended (exit status {self.proc.wait()})")
            self._pending += chunk
        line, _, self._pending = self._pending.partition(b"\n")
        return line

    def run(self, request: dict[str, Any], wall_s: float) -> tuple[int, bool]:
        """Run one case; its wait status and whether it was killed past ``wall_s`` seconds of wall time."""
        self.requests.write(json.dumps(request).encode() + b"\n")
        self.requests.flush()
        pid = int(self._line(None) or b"")
        status = self._line(wall_s)
        if status is not None:
            return int(status), False
        with contextlib.suppress(ProcessLookupError, PermissionError):
            os.killpg(pid, signal.SIGKILL)   # the child leads its own session: its whole group
        return int(self._line(None) or b""), True

    def close(self) -> None:
        """End the server (it leaves when its request pipe closes)."""
        self.requests.close()
        self.proc.wait()
        self.replies.close()


def run_case_fork(case: Case, base_run: Path | None, timeout_s: float, mem_bytes: int, wall_s: float,
                  server: ForkServer) -> Outcome:
    """Run one case in a child forked by ``server`` (``--isolation fork``), in its own folder; judge its output."""
    with tempfile.TemporaryDirectory(prefix="fuzz-") as tmp, tempfile.TemporaryDirectory(prefix="fuzz-io-") as io:
        folder = Path(tmp)
        prepare(case, folder, base_run)
        out, err = Path(io) / "stdout", Path(io) / "stderr"
        t0 = time.perf_counter()
        status, timed_out = server.run({"cwd": str(folder), "stdout": str(out), "stderr": str(err),
                                        "argv": case.argv, "mem_bytes": mem_bytes, "cpu_s": timeout_s}, wall_s)
        seconds = time.perf_counter() - t0
        if timed_out:
            return Outcome(case, "timeout", f"no exit within {wall_s:g} s (wall time)", seconds)
        text = err.read_text("utf-8", "replace") + out.read_text("utf-8", "replace")
    return judge(case, os.waitstatus_to_exitcode(status), text, seconds, timeout_s)


class CaseRunner:
    """Runs cases in the chosen isolation from any number of threads (a fork server per thread)."""

    def __init__(self, isolation: str, base_run: Path | None, timeout_s: float, mem_bytes: int,
                 wall_s: float) -> None:
        self.isolation, self.base_run = isolation, base_run
        self.timeout_s, self.mem_bytes, self.wall_s = timeout_s, mem_bytes, wall_s
        self.local = threading.local()
        self.servers: list[ForkServer] = []
        self.lock = threading.Lock()

    def __call__(self, case: Case) -> Outcome:
        if self.isolation == "process":
            return run_case(case, self.base_run, self.timeout_s, self.mem_bytes, self.wall_s)
        server = getattr(self.local, "server", None)
        if server is None:
            server = self.local.server = ForkServer()
            with self.lock:
                self.servers.append(server)
        return run_case_fork(case, self.base_run, self.timeout_s, self.mem_bytes, self.wall_s, server)

    def close(self) -> None:
        """End the fork servers."""
        for server in self.servers:
            server.close()


def make_base_run(folder: Path) -> Path:
    """A tiny complete run (with a snapshot) for ``report`` and ``compare`` cases to damage."""
    run = folder / "base"
    subprocess.run([sys.executable, "-m", "spherex_des", "run", "paper_case1", "--quiet", *TINY,
                    "--set", "mission.snapshot_iterations=[1]", "--out", str(run)], check=True,
                   stdout=subprocess.DEVNULL)
    return run


def main(argv: list[str] | None = None) -> int:
    """Run the cases; print failures and the counts; 0 when none failed."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", type=int, default=200)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--first", type=int, default=0, help="index of the first case")
    parser.add_argument("--timeout", type=float, default=5.0, help="CPU seconds a case may take")
    parser.add_argument("--wall-timeout", type=float, default=30.0,
                        help="wall-clock seconds a case may take (a process blocked without using the CPU)")
    parser.add_argument("--mem-mb", type=int, default=1024, help="address-space limit of a case, MiB")
    parser.add_argument("--jobs", type=int, default=1, help="cases run at once")
    parser.add_argument("--isolation", choices=["fork", "process"], default="fork",
                        help="fork: a child of a server that has imported the package (fast); process: a new "
                             "interpreter per case (the reference)")
    args = parser.parse_args(argv)
    keys = _scenario_keys()
    cases = [draw_case(args.seed, k, keys) for k in range(args.first, args.first + args.cases)]
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="fuzz-base-") as tmp:
        base = make_base_run(Path(tmp)) if any(c.needs_run for c in cases) else None
        runner = CaseRunner(args.isolation, base, args.timeout, args.mem_mb << 20, args.wall_timeout)
        try:
            with ThreadPoolExecutor(max_workers=max(1, args.jobs)) as pool:
                outcomes = list(pool.map(runner, cases))
        finally:
            runner.close()
    codes: Counter[str] = Counter(o.code for o in outcomes)
    kinds: Counter[str] = Counter(o.case.kind for o in outcomes)
    failures = [o for o in outcomes if o.failure]
    for o in failures:
        print(f"FAIL case {o.case.index} ({o.case.kind}, exit {o.code}): {o.failure}\n  reproduce: "
              f"{o.case.reproducer().replace('SEED', str(args.seed))}", flush=True)
    summary = {"cases": len(outcomes), "seed": args.seed, "isolation": args.isolation, "jobs": args.jobs,
               "failures": len(failures),
               "exit_codes": dict(sorted(codes.items())), "kinds": dict(sorted(kinds.items())),
               "slowest_s": round(max((o.seconds for o in outcomes), default=0.0), 2),
               "wall_s": round(time.perf_counter() - t0, 1)}
    print(json.dumps(summary))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
