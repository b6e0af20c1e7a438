"""Map pictures (the paper's Fig. 8/10): unknown, explored and rock cells, robots, bases, links, mirrors."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import numpy.typing as npt
from matplotlib.axes import Axes
from matplotlib.cm import ScalarMappable
from matplotlib.collections import LineCollection
from matplotlib.colors import ListedColormap, Normalize
from matplotlib.figure import Figure
from matplotlib.patches import Patch

from spherex_des.cave.grid import FREE, OCCUPIED, CaveMap
from spherex_des.events import Event
from spherex_des.report.explored import StateGrid
from spherex_des.report.replay import RobotTrack, base_positions, links_between, node_positions_at, relay_bases_at
from spherex_des.report.style import new_figure, titled
from spherex_des.scenario import Scenario

#: Cell colours: unknown floor, explored floor, unknown rock, sensed rock (paper: purple/green/yellow).
CELL_COLOURS = ListedColormap(["#3b1f5c", "#3fae5a", "#8c7a2b", "#f2d43d"])
LINK_CMAP = "RdYlGn"

#: Longest side of a map image, cells (bigger maps are shown strided).
MAX_IMAGE_CELLS = 1600


def display_stride(shape: tuple[int, int]) -> int:
    """Row/column stride that keeps a map image under :data:`MAX_IMAGE_CELLS` per side."""
    return max(1, int(np.ceil(max(shape) / MAX_IMAGE_CELLS)))


def cell_classes(truth: CaveMap, state: StateGrid, stride: int) -> npt.NDArray[np.uint8]:
    """0 unknown floor, 1 explored floor, 2 unknown rock, 3 sensed rock (strided like ``state``)."""
    rock = truth.occupied[::stride, ::stride]
    sensed = (state == FREE) | (state == OCCUPIED)
    classes: npt.NDArray[np.uint8] = (rock.astype(np.uint8) * 2 + sensed.astype(np.uint8)).astype(np.uint8)
    return classes


def mirror_points(events: Sequence[Event], t_s: float) -> list[tuple[float, float]]:
    """Mirrors placed by ``t_s``, in placement order, m."""
    return [(float(ev["at"][0]), float(ev["at"][1])) for ev in events
            if ev.kind == "mirror_placed" and ev.t <= t_s]


def explored_extent_x(truth: CaveMap, state: StateGrid, stride: int, tracks: dict[int, RobotTrack],
                      ) -> tuple[float, float] | None:
    """An x range (m) framing the sensed cells and the robots, or ``None`` when that is most of the map.

    Long tubes explored only near the entrance are shown cropped to what the team has seen, with a
    margin of 10 % of the map length (at least 5 m).
    """
    g = truth.geometry
    x0 = g.origin_xy_m[0]
    length = g.shape[1] * g.resolution_m
    cols = np.flatnonzero((state != 0).any(axis=0))
    xs = [x0 + (c * stride + 0.5) * g.resolution_m for c in cols[[0, -1]]] if cols.size else []
    xs += [p[0] for tr in tracks.values() for _, p in tr.moves]
    if not xs:
        return None
    margin = max(5.0, 0.1 * length)
    lo, hi = max(x0, min(xs) - margin), min(x0 + length, max(xs) + margin)
    return (lo, hi) if hi - lo < 0.7 * length else None


def draw_relay_bases(ax: Axes, nodes: dict[str, tuple[float, float, float]],
                     bases: dict[str, tuple[tuple[float, float, float], str]]) -> None:
    """Relay bases (squares) and their cables, drawn straight from each base to the one it is wired to.

    The cable really follows the chain's links (its length is in the ``base_laid`` record); the straight
    segment only shows which bases are wired together.
    """
    if not bases:
        return
    segs = [[nodes[prev][:2], at[:2]] for at, prev in bases.values() if prev in nodes]
    if segs:
        ax.add_collection(LineCollection(segs, colors="#d62728", linewidths=0.9, linestyles=":", zorder=4,
                                         label="cable (schematic)"))
    xy = np.asarray([at[:2] for at, _prev in bases.values()])
    ax.scatter(xy[:, 0], xy[:, 1], s=36, marker="s", c="#d62728", edgecolors="black", linewidths=0.6,
               zorder=7, label="relay base")


def draw_map(ax: Axes, truth: CaveMap, state: StateGrid, stride: int, scenario: Scenario,
             tracks: dict[int, RobotTrack], events: Sequence[Event], t_s: float, subtitle: str,
             x_view_m: tuple[float, float] | None = None) -> None:
    """Draw the map at ``t_s`` on ``ax``: cells, links coloured by quality, robots, bases, cables, mirrors."""
    g = truth.geometry
    x0, y0 = g.origin_xy_m
    rows, cols = g.shape
    extent = (x0, x0 + cols * g.resolution_m, y0, y0 + rows * g.resolution_m)
    ax.imshow(cell_classes(truth, state, stride), origin="lower", extent=extent, cmap=CELL_COLOURS,
              vmin=-0.5, vmax=3.5, interpolation="nearest", aspect="equal")
    nodes = node_positions_at(tracks, scenario, t_s, events)
    links = [lk for lk in links_between(nodes, scenario) if {lk.a, lk.b} != {"base0", "base1"}]
    if links:
        segs = [[nodes[lk.a][:2], nodes[lk.b][:2]] for lk in links]
        lc = LineCollection(segs, cmap=LINK_CMAP, norm=Normalize(0.0, 1.0), linewidths=1.2, zorder=3)
        lc.set_array(np.asarray([lk.quality for lk in links]))
        ax.add_collection(lc)
    mirrors = mirror_points(events, t_s)
    if mirrors:
        bx, by, _ = base_positions(scenario)["base1"]
        path = np.asarray([(bx, by), *mirrors])
        ax.plot(path[:, 0], path[:, 1], color="#ffb000", lw=1.0, ls="--", zorder=4, label="beam path")
        ax.scatter(path[1:, 0], path[1:, 1], marker="D", s=22, c="white", edgecolors="#ffb000", zorder=5,
                   label="mirror")
    alive = [(tr.position_at(t_s), rid) for rid, tr in tracks.items() if tr.alive_at(t_s)]
    lost = [tr.position_at(t_s) for tr in tracks.values() if tr.lost_s is not None and tr.lost_s <= t_s]
    if alive:
        xy = np.asarray([p[:2] for p, _ in alive if p is not None])
        ax.scatter(xy[:, 0], xy[:, 1], s=16, facecolors="none", edgecolors="black", linewidths=1.0, zorder=6,
                   label="robot")
    lost_xy = [p[:2] for p in lost if p is not None]
    if lost_xy:
        arr = np.asarray(lost_xy)
        ax.scatter(arr[:, 0], arr[:, 1], s=30, marker="x", c="red", zorder=6, label="robot lost")
    bx, by, _ = base_positions(scenario)["base1"]
    ax.scatter([bx], [by], s=40, c="red", zorder=7, label="base")
    draw_relay_bases(ax, nodes, relay_bases_at(events, t_s))
    ax.set_xlim(*(x_view_m or (extent[0], extent[1])))
    ax.set_ylim(extent[2], extent[3])
    ax.set_ylabel("y (m)")
    ax.set_title(subtitle, fontsize=9, loc="left")


def map_figure(truth: CaveMap, snapshots: Sequence[StateGrid], marks: Sequence[tuple[str, float]], stride: int,
               scenario: Scenario, tracks: dict[int, RobotTrack], events: Sequence[Event], label: str,
               title: str = "Explored map", x_view_m: tuple[float, float] | None = None) -> Figure:
    """One panel per snapshot, stacked (like the paper's Fig. 8/10), with a shared link colour bar.

    ``x_view_m`` crops every panel to that x range, m (see :func:`explored_extent_x`).
    """
    g = truth.geometry
    shown_m = (x_view_m[1] - x_view_m[0]) if x_view_m else g.shape[1] * g.resolution_m
    aspect = g.shape[0] * g.resolution_m / max(shown_m, g.resolution_m)
    width = 11.0
    panel_h = min(4.0, max(0.9, width * aspect)) + 0.45
    fig = new_figure(width, panel_h * len(snapshots) + 0.9)
    axes = fig.subplots(len(snapshots), 1, squeeze=False)[:, 0]
    for ax, state, (name, t) in zip(axes, snapshots, marks, strict=True):
        draw_map(ax, truth, state, stride, scenario, tracks, events, t, f"{name}, t = {t:,.0f} s", x_view_m)
    axes[-1].set_xlabel("x along the tube (m)")
    handles, _names = axes[-1].get_legend_handles_labels()
    handles += [Patch(color=CELL_COLOURS(i), label=n) for i, n in
                enumerate(["unknown", "explored", "rock (unseen)", "rock (sensed)"])]
    fig.legend(handles=handles, loc="outside lower center", ncol=min(8, len(handles)), fontsize=8)
    sm = ScalarMappable(norm=Normalize(0.0, 1.0), cmap=LINK_CMAP)
    fig.colorbar(sm, ax=list(axes), label="link quality (1 − d/range)", location="bottom", shrink=0.45,
                 fraction=0.25 / (panel_h * len(snapshots) + 0.9), aspect=40, pad=0.01)
    fig.suptitle(titled(title, label))
    return fig
