"""Running one scenario: the Simulation object and the ``simulate()`` API."""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from spherex_des._version import __version__
from spherex_des.events import Event, EventLog, JsonlHasher, Observer
from spherex_des.invariants import InvariantMonitor
from spherex_des.metrics import MetricsObserver
from spherex_des.run_observers import RunObservers
from spherex_des.scenario.schema import Scenario
from spherex_des.world import World, build_world

if TYPE_CHECKING:   # pandas is imported by the frame methods, when one is asked for
    import pandas as pd


@dataclass
class RunResult:
    """The outcome of one run.

    Attributes
    ----------
    scenario : Scenario
        The resolved scenario (its ``seed`` is the seed used).
    metrics : dict
        Headline figures (see ``metrics.json``).
    events : list of Event
        The event log (empty when the run did not keep events in memory).
    timeseries : list of dict
        Rows of ``timeseries.csv``.
    partial : bool
        Whether the run was interrupted before its end.
    snapshots : list of dict
        Map snapshots taken at ``mission.snapshot_iterations`` (arrays by name, see ``docs/design-cave.md``).
    """

    scenario: Scenario
    metrics: dict[str, Any]
    events: list[Event] = field(default_factory=list)
    timeseries: list[dict[str, float]] = field(default_factory=list)
    partial: bool = False
    snapshots: list[dict[str, Any]] = field(default_factory=list)

    def events_frame(self) -> pd.DataFrame:
        """The event log as a DataFrame: ``t`` (s), ``kind`` (categorical), ``robot`` (``Int64``), the fields.

        See :func:`spherex_des.frames.events_frame` for the column types.
        """
        from spherex_des.frames import events_frame

        return events_frame(self.events)

    def timeseries_frame(self) -> pd.DataFrame:
        """The time series as a DataFrame: the ``timeseries.csv`` columns, ``t_s`` in s, counts ``int64``."""
        from spherex_des.frames import timeseries_frame

        return timeseries_frame(self.timeseries)

    def metrics_frame(self, long: bool = False) -> pd.DataFrame:
        """The metrics as a one-row DataFrame (flattened keys), or one row per key with ``long=True``.

        See :func:`spherex_des.frames.metrics_frame`.
        """
        from spherex_des.frames import metrics_frame

        return metrics_frame(self.metrics, long)

    def to_parquet(self, directory: str | Path) -> list[Path]:
        """Write ``events.parquet``, ``timeseries.parquet`` and ``metrics.parquet`` into ``directory``.

        The files keep the frames' column types (:func:`spherex_des.frames.write_parquet`);
        :func:`spherex_des.read_frames` reads them back.  Needs the ``parquet`` extra (pyarrow).

        Returns
        -------
        list of Path
            The files written, in the order above.
        """
        from spherex_des.frames import PARQUET_FILES, write_parquet

        folder = Path(directory)
        folder.mkdir(parents=True, exist_ok=True)
        frames = {"events": self.events_frame, "timeseries": self.timeseries_frame, "metrics": self.metrics_frame}
        return [write_parquet(frames[name](), folder / file) for name, file in PARQUET_FILES.items()]


class Simulation:
    """One run of a scenario with a given seed; observers see every event as it happens.

    Parameters
    ----------
    scenario : Scenario
        Validated scenario.
    seed : int, optional
        Root seed; defaults to the scenario's ``seed``.
    keep_events : bool
        Keep the event log in memory (``RunResult.events``); metrics do not need it.
    timeseries_sink : callable, optional
        Receives time-series rows as they are final instead of keeping them in memory.
    snapshot_sink : callable, optional
        Receives each map snapshot (the arrays of one ``RunResult.snapshots`` entry, not to be changed)
        at the first event after the team took it, and the ones still held when the run ends, in the
        order they were taken (a run directory writes them while the run goes on).
        ``RunResult.snapshots`` lists them all as well.
    """

    def __init__(self, scenario: Scenario, seed: int | None = None, keep_events: bool = True,
                 timeseries_sink: Callable[[dict[str, float]], None] | None = None,
                 snapshot_sink: Callable[[dict[str, Any]], None] | None = None) -> None:
        self.seed = scenario.seed if seed is None else int(seed)
        if self.seed < 0:
            raise ValueError("seed must be non-negative")
        self.scenario = scenario.model_copy(update={"seed": self.seed})
        self.log = EventLog(keep=keep_events)
        self.hasher = JsonlHasher()
        self.invariants = InvariantMonitor()
        self.tally = MetricsObserver(timeseries_sink)
        # the three in one call per record (subscribing them one by one, in this order, is the reference)
        self.log.subscribe(RunObservers(self.hasher, self.invariants, self.tally))
        self.world: World | None = None
        self._snapshot_sink = snapshot_sink
        self._snapshots_passed = 0

    def subscribe(self, observer: Observer) -> None:
        """Call ``observer(event)`` for every event of the run."""
        self.log.subscribe(observer)

    def stream_events_to(self, sink: Callable[[bytes], None]) -> None:
        """Hand ``sink`` the ``events.jsonl`` bytes of the run, batch by batch, as they are hashed.

        The bytes are those of ``metrics["event_log_sha256"]``; the last batch is handed over when the run
        ends (:meth:`run` returns after it).
        """
        self.hasher.add_sink(sink)

    def run(self, catch_interrupt: bool = False) -> RunResult:
        """Run to the end (or to Ctrl-C when ``catch_interrupt``), finalise the run, then compute the metrics.

        The steps, in this order: build the world; run it until the mission has booked its end (open
        charging sessions closed, survival energy settled, ``mission_end``: :meth:`MissionControl.book_end
        <spherex_des.agents.mission.MissionControl.book_end>`); finalise the observers (the last time-series
        row, the snapshots still held, the event log's digest); compute the metrics from the finished log;
        check the end-of-run invariants.
        """
        t0 = time.perf_counter()
        self.world = world = build_world(self.scenario, self.seed, self.log)
        if self._snapshot_sink is not None:
            self.log.subscribe(self._pass_snapshots)
        partial = self._run_to_end(world, catch_interrupt)
        wall = time.perf_counter() - t0
        rows, digest = self._finalise()
        info = {
            "scenario": self.scenario.name,
            "seed": self.seed,
            "wall_time_s": wall,
            "events_processed": world.env.events_processed,
            "event_records": len(self.log),
            "event_log_sha256": digest,
            "version": __version__,
            "partial": partial,
        }
        metrics = self.tally.metrics(info)
        self.invariants.check_end(metrics)
        if partial:
            metrics["stop_reason"] = "interrupted"
        return RunResult(self.scenario, metrics, self.log.records, rows, partial, list(world.snapshots.taken))

    @staticmethod
    def _run_to_end(world: World, catch_interrupt: bool) -> bool:
        """Run the world until its mission has booked the end; return whether Ctrl-C cut it short."""
        try:
            world.env.run(until=world.mission.finished)
        except KeyboardInterrupt:
            if not catch_interrupt:
                raise
            return True
        return False

    def _finalise(self) -> tuple[list[dict[str, float]], str]:
        """After the last event: hand on the snapshots still held, flush the last time-series row, digest the log.

        Returns the kept time-series rows and the event log's SHA-256.
        """
        if self._snapshot_sink is not None:
            self._pass_snapshots(None)
        rows = self.tally.finish()
        return rows, self.hasher.hexdigest()

    def _pass_snapshots(self, event: Event | None) -> None:
        """Hand the snapshots taken since the last call to the sink (an observer: called for every event)."""
        assert self.world is not None and self._snapshot_sink is not None
        taken = self.world.snapshots.taken
        while self._snapshots_passed < len(taken):
            snapshot = taken[self._snapshots_passed]
            self._snapshots_passed += 1
            self._snapshot_sink(snapshot)


def simulate(scenario: Scenario, seed: int | None = None) -> RunResult:
    """Run a scenario to its end and return metrics, events and time series.

    Parameters
    ----------
    scenario : Scenario
        From :func:`spherex_des.load_scenario`.
    seed : int, optional
        Root seed; defaults to the scenario's ``seed``.
    """
    return Simulation(scenario, seed).run()
