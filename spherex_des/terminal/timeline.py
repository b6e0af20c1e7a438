"""The mission timeline: one line per event, ``T+hh:mm:ss.s  R03  hop  ...``."""

from __future__ import annotations

import time
from collections.abc import Callable, Iterable
from typing import TYPE_CHECKING

from rich.console import Console
from rich.text import Text

from spherex_des.events import Event
from spherex_des.terminal.filters import FILTERS
from spherex_des.terminal.percent import percent_text
from spherex_des.units import format_mission_clock

if TYPE_CHECKING:
    from rich.progress import Progress

STYLE = {
    "mission": "bold yellow",
    "hops": "cyan",
    "sensing": "green",
    "comms": "magenta",
    "faults": "bold red",
    "relays": "blue",
}

#: Kinds left out of the default timeline (too many to read), with the one filter that shows them
#: (``None``: never shown; they are in events.jsonl all the same).
QUIET_KINDS: dict[str, str | None] = {
    "msg_forwarded": "comms", "localized": "hops", "plan": None, "radio_rx": "comms", "survival_power": None,
    "localization_reset": "relays", "recharge_start": "relays", "msg_cabled": "comms",
}

def _xy(p: list[float]) -> str:
    return f"({p[0]:.1f}, {p[1]:.1f})"


def _dur(t_s: float) -> str:
    if t_s < 60:
        return f"{t_s:.1f} s"
    if t_s < 3600:
        return f"{t_s / 60:.1f} min"
    return f"{t_s / 3600:.2f} h"


def _mib(n: int) -> str:
    return f"{n / 1048576:.2f} MiB" if n >= 1048576 else f"{n / 1024:.1f} KiB"


FORMATS: dict[str, Callable[[Event], str]] = {
    "mission_start": lambda e: (f"mission start: {e['scenario']} seed {e['seed']}, {e['robots']} robots, "
                                f"{e['mode']} mode, {e.get('body', '')}"),
    "robot_deployed": lambda e: f"deployed at {_xy(e['at'])}",
    "iteration": lambda e: f"── iteration {e['k']} done ── explored {percent_text(e['coverage'])} %",
    "exploration_end": lambda e: f"exploration ends: {e['reason']}",
    "mission_end": lambda e: f"mission end: {e['reason']}",
    "hop": lambda e: (f"{e['distance_m']:.2f} m → {_xy(e['to'])}  depth {e['depth_m']:.1f} m  "
                      f"Δv {e['delta_v_mps']:.2f} m/s  propellant {e['propellant_left_kg']:.3f} kg"),
    "hop_refused": lambda e: f"hop refused: {e['reason']}",
    "roll": lambda e: f"rolled {e['distance_m']:.2f} m → {_xy(e['to'])}  depth {e['depth_m']:.1f} m",
    "hover": lambda e: f"hovered {e['duration_s']:.1f} s  propellant {e['propellant_left_kg']:.3f} kg",
    "survival_power": lambda e: f"survival draw {e['energy_wh']:.2f} Wh, battery {e['energy_left_wh']:.1f} Wh",
    "no_hop": lambda e: f"passes: {e['reason']}",
    "propellant_exhausted": lambda e: f"propellant exhausted ({e['propellant_left_kg']:.3f} kg left)",
    "scan": lambda e: (f"+{e['new_cells']} cells, explored {e['explored_m2']:.1f} m² "
                       f"({percent_text(e['coverage'])} %)"),
    "battery_exhausted": lambda e: "battery exhausted",
    "map_mismatch": lambda e: (f"scan marked from an estimate {e['error_m']:.2f} m off: {e['misplaced_cells']} "
                               f"cells wrong"),
    "landing_mismatch": lambda e: (
        ("no safe landing on the flown track" if e["aborted"] else
         f"cut short by {e['cut_m']:.2f} m" if e["cut_short"] else
         f"lands {e['shortfall_m']:.2f} m inside the planned {e['margin_m']:.2f} m margin")
        + f" (estimate {e['error_m']:.2f} m off)"),
    "msg_created": lambda e: f"msg #{e['msg']} {_mib(e['size_bytes'])} → {e['dst']}",
    "msg_forwarded": lambda e: f"msg #{e['msg']} {e['node']} → {e['next']} in {_dur(e['duration_s'])}",
    "radio_rx": lambda e: f"received msg #{e['msg']} in {_dur(e['duration_s'])}",
    "msg_rerouted": lambda e: f"msg #{e['msg']} rerouted at {e['node']}: {e['old_next']} → {e['new_next']}",
    "localized": lambda e: (f"fix by {e['observer']}: error {e['error_m']:.3f} m after {e['chain']} "
                            f"transformations"),
    "return_start": lambda e: f"swarm returns to upload: {e['reason']} ({_mib(int(e['held_bytes']))} held)",
    "return_end": lambda e: f"swarm return ends: {e['reason']}",
    "msg_held": lambda e: f"msg #{e['msg']} held at {e['node']}: {e['reason']}",
    "msg_delivered": lambda e: (f"msg #{e['msg']} from {e['src']} delivered after {_dur(e['latency_s'])} "
                                f"({e['hops']} hops)"),
    "msg_dropped": lambda e: f"msg #{e['msg']} DROPPED at {e['node']}: {e['reason']}",
    "link_change": lambda e: f"links changed ({e['edges']} edges)",
    "robot_lost": lambda e: f"ROBOT LOST: {e['cause']}",
    "mirror_placed": lambda e: (f"mirror #{e['index']} placed at {_xy(e['at'])}  depth {e['depth_m']:.1f} m  "
                                f"beam {e['power_w']:.3g} W"),
    "beam_change": lambda e: (f"beam {'ON' if e['lit'] else 'OFF'}"
                              + (" (laser)" if e.get("source") == "laser" else
                                 f" (sun {e['elevation_deg']:.1f} deg, lit above {e.get('min_elevation_deg', 0):.1f})")
                              + f": {e['source_w']:.3g} W at the entrance mirror"),
    "recharge": lambda e: f"recharged {e['recharged_wh']:.2f} Wh in {_dur(e['duration_s'])} at {e['power_w']:.3g} W",
    "trail_end": lambda e: f"mirror trail ends: {e['reason']} ({e['mirrors']} mirrors)",
    "recharge_start": lambda e: (f"recharging from mirror #{e['mirror']} at {e['power_w']:.3g} W "
                                 f"(battery {e['energy_left_wh']:.1f} Wh)"),
    "trail_home": lambda e: f"follows the trail home from {_xy(e['at'])} via {len(e['mirrors'])} mirrors",
    "trail_home_end": lambda e: (f"trail home ends at {_xy(e['at'])}: "
                                 + ("at Base 1" if e["reached"] else "short of Base 1")
                                 + f" ({e['distance_to_base1_m']:.1f} m from it)"),
    "mirror_aimed": lambda e: (f"aimed mirror #{e['mirror']} at site {_xy(e['at'])} (it missed by "
                               f"{1e3 * e['miss_rad']:.1f} mrad; {e['duration_s']:g} s, {e['energy_wh']:.3f} Wh)"),
    "mirror_unaimed": lambda e: (f"mirror #{e['mirror']} left unaimed: misses site {_xy(e['at'])} by "
                                 f"{1e3 * e['miss_rad']:.1f} mrad"),
    "mirror_handover": lambda e: f"took {e['tiles']} tiles from R{e['donor']:02d} ({e['donor_stock_left']} left there)",
    "plan": lambda e: f"planned the next hop ({e['energy_wh']:.3f} Wh)",
    "radio_failure": lambda e: f"RADIO FAILURE ({e['radio']}) at {e['node']} for {_dur(e['duration_s'])}",
    "radio_restored": lambda e: f"radio restored at {e['node']}",
    "robot_stuck": lambda e: f"STUCK at {_xy(e['at'])}",
    "hop_mishap": lambda e: (f"hop mishap ({e['mishap']}): aimed at {_xy(e['target'])}, landed at {_xy(e['to'])}, "
                             f"{e['propellant_kg']:.3f} kg burnt"),
    "battery_cell_loss": lambda e: (f"battery cells lost: {e['energy_lost_wh']:.1f} Wh gone, capacity "
                                    f"{e['capacity_wh']:.1f} Wh, {e['energy_left_wh']:.1f} Wh left"),
    "mirror_misaligned": lambda e: f"mirror #{e['mirror']} knocked off aim by {1e3 * e['pointing_error_rad']:.2f} mrad",
    "base1_outage": lambda e: f"BASE 1 OUTAGE for {_dur(e['duration_s'])}",
    "team_cut_off": lambda e: (f"CUT OFF from the base: robots {e['robots']} ({e['cause']}), "
                               f"{_mib(int(e['queued_bytes']))} queued"),
    "team_reconnected": lambda e: (f"reconnected after {_dur(e['cut_off_s'])}, "
                                   f"{_mib(int(e['queued_bytes']))} queued"),
    "brigade_reform": lambda e: f"brigade re-forms: {e['state']}" + (f" (robots {e['robots']})" if e["robots"] else ""),
    "localization_reset": lambda e: (f"fix from mirror #{e['mirror']}: error {e['error_before_m']:.3f} -> "
                                     f"{e['error_m']:.3f} m"),
    "base_laid": lambda e: (f"BASE {e['base']} laid at {_xy(e['at'])}  depth {e['depth_m']:.1f} m, "
                            f"{e['cable_length_m']:.1f} m of cable to {e['previous']} ({e['delivery']}); "
                            f"{len(e['released'])} robots released"),
    "base_refused": lambda e: f"a base is due beyond {e['previous']} but cannot be laid: {e['reason']}",
    "transit_end": lambda e: f"joined the front past {e['base']} at depth {e['depth_m']:.1f} m",
    "parked": lambda e: f"parked in reserve at {_xy(e['at'])} (last base {e['base']})",
    "radio_off": lambda e: ("radio off, " + (f"{_mib(int(e['held_bytes']))} held aboard" if e["held_bytes"]
                                             else "nothing held") + ("" if e["on_mesh"] else ", off the mesh")),
    "radio_on": lambda e: f"radio on at the end of exploration: {_mib(int(e['held_bytes']))} to hand in",
    "reserve_called": lambda e: f"called forward from {_xy(e['at'])}: {e['reason']}",
    "reserve_listen": lambda e: f"{e['wakeups']} wake-ups listened for a call",
    "transit": lambda e: (f"transit {_xy(e['from'])} -> {_xy(e['to'])}: {e['roll_m']:.1f} m rolled, "
                          f"{e['hops']} hops, {_dur(e['duration_s'])}"),
    "front_hold": lambda e: "the front holds for a robot called forward",
    "msg_cabled": lambda e: (f"msg #{e['msg']} down the cable {e['base']} → {e['to']} "
                             f"({e['cable_m']:.0f} m) in {_dur(e['duration_s'])}"),
}


def _parts(event: Event) -> tuple[str, str, str, str]:
    """The four pieces of a timeline line: clock, who (padded), kind (padded), body."""
    who = f"R{event.robot:02d}" if event.robot is not None else "team"
    fmt = FORMATS.get(event.kind)
    body = fmt(event) if fmt else " ".join(f"{k}={v}" for k, v in event.fields.items())
    return format_mission_clock(event.t), f"  {who:<4}  ", f"{event.kind:<18}", body


#: How many nodes a reroute summary names (the others are counted).
REROUTE_NODES_NAMED = 3


def _reroute_parts(events: list[Event]) -> tuple[str, str, str, str]:
    """The four pieces of the one line summarising the ``msg_rerouted`` records of one topology change.

    Parameters
    ----------
    events : list of Event
        Consecutive ``msg_rerouted`` records at the same time (at least one).

    Returns
    -------
    tuple of str
        Clock, who, kind and body as :func:`_parts` gives them: one record keeps its own line;
        several give ``12 messages rerouted (node 5: 8, 3 → 6; node 7: 4; +1 node)``, the count at
        each node (most first, then in order of appearance) with its next hop where all its
        messages took the same one.
    """
    if len(events) == 1:
        return _parts(events[0])
    per_node: dict[str, list[Event]] = {}
    for ev in events:
        per_node.setdefault(str(ev["node"]), []).append(ev)
    ranked = sorted(per_node.items(), key=lambda item: -len(item[1]))
    named = []
    for node, evs in ranked[:REROUTE_NODES_NAMED]:
        hops = {(str(e["old_next"]), str(e["new_next"])) for e in evs}
        way = f", {next(iter(hops))[0]} → {next(iter(hops))[1]}" if len(hops) == 1 else ""
        named.append(f"node {node}: {len(evs)}{way}")
    rest = len(ranked) - REROUTE_NODES_NAMED
    if rest > 0:
        named.append(f"+{rest} node{'s' if rest > 1 else ''}")
    robots = {ev.robot for ev in events}
    robot = next(iter(robots)) if len(robots) == 1 else None
    who = f"R{robot:02d}" if robot is not None else "team"
    body = f"{len(events)} messages rerouted ({'; '.join(named)})"
    return format_mission_clock(events[0].t), f"  {who:<4}  ", f"{events[0].kind:<18}", body


def _styled(parts: tuple[str, str, str, str], category: str) -> Text:
    """A timeline line from its four pieces, styled as :func:`format_event` styles it."""
    clock, who, kind, body = parts
    line = Text()
    line.append(clock, style="dim")
    line.append(who)
    line.append(kind, style=STYLE[category])
    line.append(body)
    return line


def summarises_reroutes(categories: frozenset[str]) -> bool:
    """Whether a timeline of ``categories`` prints the ``msg_rerouted`` records of one topology change as one
    line: all timelines but ``--timeline comms``, which shows each reroute."""
    return categories != FILTERS["comms"]


def format_reroutes(events: list[Event]) -> Text:
    """The one timeline line for the ``msg_rerouted`` records of one topology change (see :func:`_reroute_parts`)."""
    return _styled(_reroute_parts(events), events[0].category)


def format_event(event: Event) -> Text:
    """One timeline line for an event."""
    return _styled(_parts(event), event.category)


def format_plain(event: Event) -> str:
    """The text of :func:`format_event` without its styles (rich also drops control characters)."""
    return "".join(_parts(event))


def plain_output(console: Console) -> bool:
    """Whether ``console.print(text, soft_wrap=True)`` writes just ``text.plain`` and a newline.

    True for a console that is not a terminal, has no colours, does not record and is not muted:
    the usual pipe or file.  Lines of printable characters only are written that way (rich
    removes control characters and expands tabs; those lines still go through rich).
    """
    return (not console.is_terminal and console.color_system is None and not console.record
            and not console.quiet and not console.is_jupyter and not console.legacy_windows)


def shows(event: Event, categories: frozenset[str], robots: frozenset[int]) -> bool:
    """Whether the timeline filter (categories, robot ids) lets ``event`` through.

    Team events (``robot`` is ``None``) pass any robot filter; per-link forwarding
    (:data:`QUIET_KINDS`) is shown only with ``--timeline comms``.
    """
    if event.category not in categories:
        return False
    if robots and event.robot is not None and event.robot not in robots:
        return False
    if event.kind in QUIET_KINDS:
        only = QUIET_KINDS[event.kind]
        return only is not None and categories == FILTERS[only]
    return True


class TimelinePrinter:
    """Event-log observer that prints the timeline and keeps a progress line below it.

    Parameters
    ----------
    console : rich.console.Console
        Where to print.
    categories : iterable of str
        Event categories to show.
    robots : iterable of int, optional
        Show only events of these robots (team events are always shown).
    total_iterations : int
        Progress bar length (the mission's iteration limit).
    batch_s : float
        With the progress line, lines are printed together at most this often, s: rich redraws the
        line after every print (1.4 ms), which is what printing one line at a time cost.

    Notes
    -----
    Except with ``--timeline comms``, the consecutive ``msg_rerouted`` records at one time (one
    topology change) print as one line (:func:`format_reroutes`), printed before the next line
    and at :meth:`close`, so that lines stay in the order of time.
    """

    def __init__(self, console: Console, categories: Iterable[str], robots: Iterable[int] = (),
                 total_iterations: int = 0, batch_s: float = 0.1) -> None:
        self.console = console
        self.categories = frozenset(categories)
        self.robots = frozenset(robots)
        self.progress: Progress | None = None
        self._task = None
        self.batch_s = batch_s
        self._pending: list[Text] = []
        #: Whether the ``msg_rerouted`` records of one topology change print as one line (all but
        #: ``--timeline comms``, which shows each reroute).
        self.summarise_reroutes = summarises_reroutes(self.categories)
        self._reroutes: list[Event] = []
        self._print_at = 0.0
        if console.is_terminal and total_iterations > 0:
            from rich.progress import BarColumn, Progress, TextColumn  # the progress line: only on a terminal

            self.progress = Progress(TextColumn("{task.description}"), BarColumn(),
                                     TextColumn("iteration {task.completed:.0f}/{task.total:.0f}"),
                                     console=console, transient=True)
            self._task = self.progress.add_task("T+00:00:00.0", total=total_iterations)
            self.progress.start()
        self._plain = self.progress is None and plain_output(console)

    def _print(self, event: Event) -> None:
        """Print the line of one event (after the reroute summary held back, if any)."""
        self._flush_reroutes()
        self._print_line(_parts(event), event.category)

    def _flush_reroutes(self) -> None:
        """Print the summary of the ``msg_rerouted`` records held back, if any."""
        if self._reroutes:
            held, self._reroutes = self._reroutes, []
            self._print_line(_reroute_parts(held), held[0].category)

    def _print_line(self, parts: tuple[str, str, str, str], category: str) -> None:
        """Print one line; on a pipe, write its text directly (the bytes rich would write, without
        building and rendering a styled ``Text``: 0.2 ms a line)."""
        if self._plain:
            text = "".join(parts)
            if text.isprintable():
                file = self.console.file
                try:
                    file.write(text + "\n")
                    file.flush()  # as rich does after each print: a reader of the pipe sees every line at once
                except BrokenPipeError:  # the reader has gone (``| head``): rich's way out, exit code 1
                    self.console.on_broken_pipe()
                return
        if self.progress is not None:
            self._pending.append(_styled(parts, category))
            now = time.monotonic()
            if now >= self._print_at:
                self._print_at = now + self.batch_s
                self._print_pending()
            return
        self.console.print(_styled(parts, category), soft_wrap=True)

    def _print_pending(self) -> None:
        """Print the lines held back for the progress line, as one block."""
        if self._pending:
            self.console.print(Text("\n").join(self._pending), soft_wrap=True)
            self._pending.clear()

    def __call__(self, event: Event) -> None:
        if self._reroutes and event.t != self._reroutes[0].t:
            self._flush_reroutes()
        if shows(event, self.categories, self.robots):
            if self.summarise_reroutes and event.kind == "msg_rerouted":
                self._reroutes.append(event)
            else:
                self._print(event)
        if self.progress is not None and self._task is not None:
            update: dict[str, object] = {"description": format_mission_clock(event.t)}
            if event.kind == "iteration":
                update["completed"] = event["k"]
            self.progress.update(self._task, **update)  # type: ignore[arg-type]

    def close(self) -> None:
        """Print the lines held back (a reroute summary too) and remove the progress line."""
        self._flush_reroutes()
        if self.progress is not None:
            self._print_pending()
            self.progress.stop()
            self.progress = None
