"""What the command line imports: its start pays for no simulator, and a run for no pictures, sweeps or panel.

Each check runs a fresh interpreter and reads its ``sys.modules``.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

from tests.conftest import REPO, SMALL

#: Never needed by ``spherex-des run``: the report's pictures, the sweep machinery, the live panel.
NOT_FOR_A_RUN = ("matplotlib", "dask", "distributed", "PIL", "rich.live", "rich.progress", "spherex_des.report",
                 "spherex_des.sweep")
#: Allowed all the same: the executor names the sweep and sensitivity parsers list (the package file and
#: ``sweep.choice`` import nothing of the machinery: the executors load when one is made).
EXECUTOR_NAMES = ("spherex_des.sweep", "spherex_des.sweep.choice")
#: Not needed to parse the command line (``--help``, ``--version``, ``list``, ``validate``).
NOT_FOR_THE_START = (*NOT_FOR_A_RUN, "numpy", "scipy", "networkx", "simpy", "spherex_des.simulation")


def _modules_after(code: str) -> set[str]:
    probe = f"{code}\nimport json, sys\nprint(json.dumps(sorted(sys.modules)))"
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, cwd=REPO, check=True,
                         timeout=120).stdout
    return set(json.loads(out.strip().splitlines()[-1]))


def _offenders(modules: set[str], forbidden: tuple[str, ...]) -> list[str]:
    return sorted(m for m in modules if m not in EXECUTOR_NAMES
                  and any(m == f or m.startswith(f + ".") for f in forbidden))


def test_importing_the_command_line_loads_no_simulator() -> None:
    modules = _modules_after("import spherex_des.cli")
    assert "spherex_des.commands.run" in modules  # the probe did import the command line
    assert _offenders(modules, NOT_FOR_THE_START) == []


def test_a_quiet_run_loads_no_pictures_sweeps_or_panel(tmp_path: Path) -> None:
    args = ["run", "paper_case2", *[a for o in SMALL for a in ("--set", o)], "--quiet", "--out", str(tmp_path / "r")]
    modules = _modules_after("import contextlib, io\nfrom spherex_des.cli import main\n"
                             f"with contextlib.redirect_stdout(io.StringIO()):\n    assert main({args!r}) == 0")
    assert "spherex_des.simulation" in modules and (tmp_path / "r" / "metrics.json").is_file()
    assert _offenders(modules, NOT_FOR_A_RUN) == []
    assert _offenders(modules, ("scipy",)) == []   # a team of a few robots: no large graph, erfc from math
    assert "spherex_des.terminal.timeline" not in modules  # no timeline printed: its choices come from filters
    assert "spherex_des.cave.map_import" not in modules  # the paper's grid: no map file to read


def test_a_piped_run_loads_no_panel(tmp_path: Path) -> None:
    args = ["run", "paper_case2", *[a for o in SMALL for a in ("--set", o)], "--out", str(tmp_path / "r")]
    modules = _modules_after("import contextlib, io\nfrom spherex_des.cli import main\n"
                             f"with contextlib.redirect_stdout(io.StringIO()):\n    assert main({args!r}) == 0")
    assert "spherex_des.terminal.timeline" in modules
    assert _offenders(modules, NOT_FOR_A_RUN) == []
