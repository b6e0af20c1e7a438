"""Optional GIF of the map over the mission (Pillow), one frame per snapshot time."""

from __future__ import annotations

import io
from collections.abc import Sequence
from pathlib import Path

from PIL import Image

from spherex_des.cave.grid import CaveMap
from spherex_des.events import Event
from spherex_des.report.explored import StateGrid
from spherex_des.report.maps import map_figure
from spherex_des.report.replay import RobotTrack
from spherex_des.report.style import DPI
from spherex_des.scenario import Scenario


def write_gif(path: Path, truth: CaveMap, snapshots: Sequence[StateGrid], marks: Sequence[tuple[str, float]],
              stride: int, scenario: Scenario, tracks: dict[int, RobotTrack], events: Sequence[Event],
              label: str, frame_ms: int = 600, x_view_m: tuple[float, float] | None = None) -> Path:
    """Render one map frame per snapshot and write them as a looping GIF."""
    frames: list[Image.Image] = []
    for state, mark in zip(snapshots, marks, strict=True):
        fig = map_figure(truth, [state], [mark], stride, scenario, tracks, events, label, title="Map",
                         x_view_m=x_view_m)
        buf = io.BytesIO()
        fig.savefig(buf, dpi=DPI // 2 + 20, format="png")
        buf.seek(0)
        frames.append(Image.open(buf).convert("P", palette=Image.Palette.ADAPTIVE))
    if not frames:
        raise ValueError("no frame to animate")
    tmp = path.with_name(f".{path.name}.tmp")
    frames[0].save(tmp, format="GIF", save_all=True, append_images=frames[1:], duration=frame_ms, loop=0)
    tmp.replace(path)
    return path
