"""Reading a run directory back: events, metrics, time series and the resolved scenario."""

from __future__ import annotations

import csv
import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from spherex_des.events import Event, read_jsonl
from spherex_des.rundir import PARTIAL_MARKER, RUN_FILES
from spherex_des.scenario import Scenario, ScenarioError, load_scenario
from spherex_des.scenario.errors import Issue

#: The files every finished run directory holds.


@dataclass
class RunData:
    """Everything a report needs, read from one run directory.

    Attributes
    ----------
    path : Path
        The run directory.
    scenario : Scenario
        The resolved scenario (its ``seed`` is the run's seed).
    scenario_yaml : str
        Text of ``scenario.yaml``.
    events : list of Event
        The event log.
    metrics : dict
        ``metrics.json``.
    timeseries : list of dict
        Rows of ``timeseries.csv`` (floats).
    partial : bool
        Whether the run was interrupted (``PARTIAL`` marker present).
    """

    path: Path
    scenario: Scenario
    scenario_yaml: str
    events: list[Event]
    metrics: dict[str, Any]
    timeseries: list[dict[str, float]] = field(default_factory=list)
    partial: bool = False

    @property
    def seed(self) -> int:
        """The run's root seed."""
        return int(self.metrics.get("seed", self.scenario.seed))

    @property
    def label(self) -> str:
        """``<scenario> seed <N>``: what every picture's title names."""
        return f"{self.scenario.name} seed {self.seed}"


def is_run_dir(path: Path) -> bool:
    """Whether ``path`` looks like a single run directory (it holds ``events.jsonl``)."""
    return (path / "events.jsonl").is_file()


def read_timeseries(path: Path) -> list[dict[str, float]]:
    """Parse ``timeseries.csv`` into rows of floats."""
    with path.open(encoding="utf-8", newline="") as fh:
        return [{k: float(v) for k, v in row.items() if v not in ("", None)} for row in csv.DictReader(fh)]


def load_run(path: Path) -> RunData:
    """Read a run directory.

    Raises
    ------
    ScenarioError
        If a file is missing or unreadable (the CLI turns it into exit code 2).
    """
    missing = [name for name in RUN_FILES if not (path / name).is_file()]
    marker = path / PARTIAL_MARKER
    if "metrics.json" in missing and marker.is_file():
        # stopped before its end (killed, or a disk that filled up): say so, and what it keeps
        try:
            why = marker.read_text(encoding="utf-8", errors="replace").strip().splitlines()[0][:300]
        except (OSError, IndexError):
            why = "no reason given"
        raise ScenarioError([Issue(str(path), "", f"a partial run stopped before its end ({why}): it has no "
                                   "metrics.json to report; events.jsonl holds the records written so far")],
                            "run directory")
    if missing:
        raise ScenarioError([Issue(str(path), "", f"not a run directory: missing {', '.join(missing)}")],
                            "run directory")
    name = "scenario.yaml"
    try:
        scenario = load_scenario(str(path / name))
        name = "events.jsonl"
        events = read_jsonl((path / name).read_text(encoding="utf-8").splitlines())
        name = "metrics.json"
        metrics = json.loads((path / name).read_text(encoding="utf-8"))
        name = "timeseries.csv"
        rows = read_timeseries(path / name)
    except (OSError, ValueError, KeyError, csv.Error) as exc:
        raise ScenarioError([Issue(str(path / name), "", f"cannot read run directory: {exc}")],
                            "run directory") from None
    seed = int(metrics.get("seed", scenario.seed))
    scenario = scenario.model_copy(update={"seed": seed})
    return RunData(path, scenario, (path / "scenario.yaml").read_text(encoding="utf-8"), events, metrics, rows,
                   (path / PARTIAL_MARKER).exists())
