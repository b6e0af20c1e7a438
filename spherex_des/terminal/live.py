"""The live panel shown on a terminal while a run goes.

Mission clock, explored fraction, deepest point, robots alive, messages in flight, one row per
robot with propellant and battery bars, a scrolling timeline and a progress bar against the
mission's end condition.  The panel is redrawn from the simulation thread at most a few times per
second of wall time (no background thread touches the state).  On a pipe or a dumb terminal the
run command uses :class:`~spherex_des.terminal.timeline.TimelinePrinter` (plain lines) instead.
"""

from __future__ import annotations

import time
from collections import deque
from collections.abc import Iterable
from dataclasses import dataclass

from rich.console import Console, Group, RenderableType
from rich.live import Live
from rich.panel import Panel
from rich.progress_bar import ProgressBar
from rich.table import Table
from rich.text import Text

from spherex_des.events import Event
from spherex_des.scenario import Scenario
from spherex_des.terminal.percent import percent_text
from spherex_des.terminal.timeline import format_event, format_reroutes, shows, summarises_reroutes
from spherex_des.units import format_mission_clock


@dataclass
class RobotGauge:
    """What the panel shows of one robot."""

    propellant_kg: float
    battery_wh: float
    depth_m: float = 0.0
    alive: bool = True
    note: str = ""


class PanelState:
    """Figures of the live panel, folded in event by event (no reference to live objects).

    Parameters
    ----------
    scenario : Scenario
        The resolved scenario (consumable capacities and the end conditions).
    """

    def __init__(self, scenario: Scenario) -> None:
        self.scenario = scenario
        self.t_s = 0.0
        self.coverage = 0.0
        self.explored_m2 = 0.0
        self.max_depth_m = 0.0
        self.iteration = 0
        self.sent = 0
        self.delivered = 0
        self.exploration_end_s: float | None = None
        self.finished = 0
        self.robots: dict[int, RobotGauge] = {}
        self.ended = ""
        self.bases_laid = 0
        self.cable_m = 0.0
        self.last_base_depth_m = 0.0

    def add(self, ev: Event) -> None:
        """Fold one event in."""
        self.t_s = ev.t
        kind = ev.kind
        gauge = self.robots.get(ev.robot) if ev.robot is not None else None
        if kind == "robot_deployed" and ev.robot is not None:
            r = self.scenario.robots
            gauge = self.robots[ev.robot] = RobotGauge(r.propellant_kg, r.battery_capacity_wh)
        elif kind == "hop" and gauge is not None:
            gauge.propellant_kg = float(ev["propellant_left_kg"])
            gauge.depth_m = float(ev["depth_m"])
            self.max_depth_m = max(self.max_depth_m, gauge.depth_m)
        elif kind == "scan":
            self.coverage = float(ev["coverage"])
            self.explored_m2 = float(ev["explored_m2"])
        elif kind == "iteration":
            self.iteration = int(ev["k"])
        elif kind == "msg_created":
            self.sent += 1
        elif kind in ("msg_delivered", "msg_dropped"):
            self.finished += 1
            self.delivered += kind == "msg_delivered"
        elif kind == "exploration_end":
            self.exploration_end_s = ev.t
        elif kind == "robot_lost" and gauge is not None:
            gauge.alive = False
            gauge.note = str(ev["cause"])
        elif kind == "propellant_exhausted" and gauge is not None:
            gauge.note = "out of propellant"
        elif kind == "mission_end":
            self.ended = str(ev["reason"])
        elif kind == "base_laid":
            self.bases_laid += 1
            self.cable_m += float(ev["cable_length_m"])
            self.last_base_depth_m = float(ev["depth_m"])
            for rid in ev["released"]:
                released = self.robots.get(int(rid))
                if released is not None and released.alive:
                    released.note = "in transit"
        elif kind == "transit_end" and gauge is not None:
            gauge.note = ""
        used = ev.get("energy_wh")
        if gauge is not None and used is not None:
            gauge.battery_wh = max(0.0, gauge.battery_wh - float(used))

    @property
    def in_flight(self) -> int:
        """Messages created and neither delivered nor dropped."""
        return self.sent - self.finished

    @property
    def alive(self) -> int:
        """Robots deployed and not lost."""
        return sum(1 for g in self.robots.values() if g.alive)

    def progress(self) -> tuple[float, str]:
        """Fraction of the way to the nearest end condition, and which one it is."""
        m = self.scenario.mission
        if self.ended:
            return 1.0, "mission ended"
        candidates = [(self.t_s / m.duration_s, "time limit"),
                      (self.coverage / m.coverage_target, "coverage target")]
        if m.max_iterations > 0:
            candidates.append((self.iteration / m.max_iterations, "iteration limit"))
        frac, name = max(candidates)
        return min(1.0, frac), name


class LivePanel:
    """Event-log observer that keeps a rich live panel on a terminal.

    Parameters
    ----------
    console : rich.console.Console
        A terminal console.
    scenario : Scenario
        The resolved scenario.
    categories : iterable of str
        Event categories shown in the scrolling timeline (empty: no timeline).
    robots : iterable of int
        Show only these robots (timeline and gauges); empty: all.
    timeline_lines : int
        Timeline lines kept on screen.  As in the plain timeline, the ``msg_rerouted`` records of one
        topology change (consecutive, at one time) make one line (``--timeline comms``: one each).
    refresh_s : float
        Shortest wall time between redraws, s.
    max_share : float
        Largest share of the wall time spent redrawing: after a redraw that took ``d`` seconds the
        next one waits at least ``d / max_share`` (a frame of 15 robot gauges costs about 20 ms).
    """

    MAX_ROBOT_ROWS = 16

    def __init__(self, console: Console, scenario: Scenario, categories: Iterable[str], robots: Iterable[int] = (),
                 timeline_lines: int = 10, refresh_s: float = 0.2, max_share: float = 0.05) -> None:
        self.console = console
        self.state = PanelState(scenario)
        self.categories = frozenset(categories)
        self.robots = frozenset(robots)
        #: The timeline's lines: one event, or the reroutes of one topology change.
        self.shown: deque[Event | list[Event]] = deque(maxlen=timeline_lines)
        self.summarise_reroutes = summarises_reroutes(self.categories)
        self.refresh_s = refresh_s
        self.max_share = max_share
        self._next = 0.0
        self.live = Live(self.render(), console=console, auto_refresh=False, transient=False)
        self.live.start()

    def __call__(self, event: Event) -> None:
        self.state.add(event)
        if self.categories and shows(event, self.categories, self.robots):
            self._add_line(event)
        now = time.monotonic()
        if now >= self._next or event.kind == "mission_end":
            self.live.update(self.render(), refresh=True)
            done = time.monotonic()
            self._next = now + max(self.refresh_s, (done - now) / self.max_share if self.max_share > 0 else 0.0)

    def _add_line(self, event: Event) -> None:
        """Keep ``event`` for the timeline (formatted when drawn: only the last few lines are ever on screen);
        a reroute joins the reroutes of its topology change just before it."""
        if self.summarise_reroutes and event.kind == "msg_rerouted":
            last = self.shown[-1] if self.shown else None
            if isinstance(last, list) and last[0].t == event.t:
                last.append(event)
            else:
                self.shown.append([event])
            return
        self.shown.append(event)

    @staticmethod
    def timeline_line(item: Event | list[Event]) -> Text:
        """One line of the scrolling timeline: the plain timeline's line, cut at the panel's edge."""
        line = format_reroutes(item) if isinstance(item, list) else format_event(item)
        line.no_wrap = True
        line.overflow = "ellipsis"
        return line

    def render(self) -> RenderableType:
        """The panel as a rich renderable."""
        s = self.state
        head = Text()
        head.append(format_mission_clock(s.t_s), style="bold")
        head.append(f"   explored {percent_text(s.coverage):>5} % ({s.explored_m2:,.1f} m²)")
        head.append(f"   deepest {s.max_depth_m:,.1f} m")
        head.append(f"   robots alive {s.alive}/{len(s.robots)}")
        head.append(f"   messages in flight {s.in_flight}")
        head.append(f"   delivered {s.delivered}/{s.sent}")
        if s.bases_laid:
            head.append(f"   relay bases {s.bases_laid} (last at {s.last_base_depth_m:,.1f} m, "
                        f"{s.cable_m:,.0f} m of cable)")
        if s.exploration_end_s is not None and not s.ended:
            head.append("   draining (exploration ended)")
        cfg = s.scenario.robots
        gauges = Table(box=None, pad_edge=False, expand=False, show_header=True, header_style="bold")
        for name in ("robot", "depth", "propellant", "", "battery", "", "state"):
            gauges.add_column(name)
        shown = [(rid, g) for rid, g in s.robots.items() if not self.robots or rid in self.robots]
        for rid, g in shown[: self.MAX_ROBOT_ROWS]:
            prop = ProgressBar(total=max(cfg.propellant_kg, 1e-12), completed=g.propellant_kg, width=16)
            batt = ProgressBar(total=cfg.battery_capacity_wh, completed=g.battery_wh, width=16)
            gauges.add_row(f"R{rid:02d}", f"{g.depth_m:6.1f} m", prop, f"{g.propellant_kg:.3f} kg", batt,
                           f"{g.battery_wh:6.1f} Wh", g.note if g.note else ("ok" if g.alive else "lost"),
                           style=None if g.alive else "red")
        if len(shown) > self.MAX_ROBOT_ROWS:
            gauges.add_row(f"… {len(shown) - self.MAX_ROBOT_ROWS} more (use --robot ID)", "", "", "", "", "", "")
        frac, name = s.progress()
        bar = Table.grid(padding=(0, 1))
        bar.add_row(ProgressBar(total=1.0, completed=frac, width=40),
                    Text(f"{100 * frac:5.1f} % of the way to the {name}"
                         f" (iteration {s.iteration}/{s.scenario.mission.max_iterations})"))
        parts: list[RenderableType] = [head, gauges]
        if self.categories:
            lines = [self.timeline_line(ev) for ev in self.shown]
            parts.append(Panel(Group(*lines) if lines else Text(""), title="timeline",
                               title_align="left", height=self.shown.maxlen + 2 if self.shown.maxlen else None))
        parts.append(bar)
        return Panel(Group(*parts), title=f"{s.scenario.name} (seed {s.scenario.seed})", title_align="left")

    def close(self) -> None:
        """Draw the final state and stop the live display."""
        self.live.update(self.render(), refresh=True)
        self.live.stop()
