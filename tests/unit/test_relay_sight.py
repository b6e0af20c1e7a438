"""Line of sight on hand-drawn maps, including ceilings that block a segment mounted high."""

from __future__ import annotations

import numpy as np
import pytest

from spherex_des.cave.grid import CaveMap, GridGeometry
from spherex_des.relays.sight import line_of_sight, visible_from


def ascii_map(lines: list[str], res: float = 1.0, ceiling_m: float = 3.0) -> CaveMap:
    """'#' rock, '.' floor under ``ceiling_m``, a digit: floor under a ceiling that many metres high.

    Line ``i`` of the drawing is row ``i`` (y from ``i * res`` to ``(i + 1) * res``), character ``j`` column ``j``.
    """
    rows, cols = len(lines), len(lines[0])
    occ = np.array([[ch == "#" for ch in line] for line in lines])
    ceil = np.array([[float(ch) if ch.isdigit() else (0.0 if ch == "#" else ceiling_m) for ch in line]
                     for line in lines], dtype=np.float32)
    return CaveMap(GridGeometry(res, (0.0, 0.0), (rows, cols)), occ, ceil, (0.5, 0.5), 0.0)


ROOM = ascii_map([
    "..........",
    "..........",
    "....#.....",
    "....#.....",
    "..........",
])


def test_open_floor_sees_itself() -> None:
    assert line_of_sight(ROOM, (0.5, 0.5, 0.3), (9.5, 0.5, 0.3))
    assert line_of_sight(ROOM, (0.5, 4.5, 0.3), (9.5, 4.5, 0.3))
    assert not line_of_sight(ROOM, (0.5, 0.5, 0.3), (9.5, 4.5, 0.3))  # the diagonal crosses the pillar
    assert line_of_sight(ROOM, (0.5, 0.5, 0.3), (0.5, 0.5, 0.3))


def test_a_pillar_blocks_the_line_through_it() -> None:
    assert not line_of_sight(ROOM, (0.5, 2.5, 0.3), (9.5, 2.5, 0.3))
    assert not line_of_sight(ROOM, (0.5, 3.5, 0.3), (9.5, 2.5, 0.3))
    # a line that passes above the pillar's top row is clear
    assert line_of_sight(ROOM, (0.5, 1.5, 0.3), (9.5, 1.5, 0.3))


def test_corner_is_not_skipped() -> None:
    # a diagonal through the pillar's corner cell
    assert not line_of_sight(ROOM, (3.5, 1.5, 0.3), (5.5, 3.5, 0.3))


def test_symmetric() -> None:
    a, b = (0.5, 3.5, 0.3), (9.5, 2.5, 0.3)
    assert line_of_sight(ROOM, a, b) == line_of_sight(ROOM, b, a)


LOW_ARCH = ascii_map([
    "#########",
    "....1....",
    "....1....",
    "#########",
], ceiling_m=4.0)


def test_low_ceiling_blocks_high_mirrors_but_not_low_ones() -> None:
    # mirrors mounted at 2 m: the 1 m arch in the middle blocks the line
    assert not line_of_sight(LOW_ARCH, (0.5, 1.5, 2.0), (8.5, 1.5, 2.0))
    # at 0.5 m the beam passes under the arch
    assert line_of_sight(LOW_ARCH, (0.5, 1.5, 0.5), (8.5, 1.5, 0.5))
    # a sloping segment from 3 m down to 0.2 m is at about 1.6 m under the arch: blocked
    assert not line_of_sight(LOW_ARCH, (0.5, 1.5, 3.0), (8.5, 1.5, 0.2))
    # the segment enters the arch's cell (x = 4..5) at its highest point there
    def z_at_arch(z0: float, z1: float) -> float:
        return z0 + (z1 - z0) * (4.0 - 0.5) / 8.0
    assert z_at_arch(1.9, 0.1) == pytest.approx(1.1125)  # above the 1 m arch: blocked
    assert not line_of_sight(LOW_ARCH, (0.5, 1.5, 1.9), (8.5, 1.5, 0.1))
    assert z_at_arch(1.5, 0.1) == pytest.approx(0.8875)  # below it: clear
    assert line_of_sight(LOW_ARCH, (0.5, 1.5, 1.5), (8.5, 1.5, 0.1))


def test_walls_and_the_map_edge_block() -> None:
    assert not line_of_sight(LOW_ARCH, (0.5, 1.5, 0.5), (0.5, 3.5, 0.5))  # into the wall
    assert not line_of_sight(LOW_ARCH, (0.5, 1.5, 0.5), (12.0, 1.5, 0.5))  # off the map
    assert not line_of_sight(LOW_ARCH, (0.5, 1.5, 0.5), (8.5, 1.5, -0.1))  # below the floor


def test_vectorised_equals_one_by_one() -> None:
    rng = np.random.default_rng(3)
    pts = np.c_[rng.uniform(0, 10, 200), rng.uniform(0, 5, 200), rng.uniform(0, 3.5, 200)]
    origin = (0.5, 0.5, 0.3)
    many = visible_from(ROOM, origin, pts)
    one = np.array([line_of_sight(ROOM, origin, p) for p in pts])
    assert many.tolist() == one.tolist()
    assert 0 < many.sum() < len(pts)


@pytest.mark.parametrize("res", [0.1, 0.05])
def test_fine_grid_same_answer(res: float) -> None:
    scale = int(round(1.0 / res))
    fine = ["".join(ch * scale for ch in line) for line in ROOM_LINES for _ in range(scale)]
    m = ascii_map(fine, res=res)
    assert not line_of_sight(m, (0.5, 2.5, 0.3), (9.5, 2.5, 0.3))
    assert line_of_sight(m, (0.5, 1.5, 0.3), (9.5, 1.5, 0.3))


ROOM_LINES = [
    "..........",
    "..........",
    "....#.....",
    "....#.....",
    "..........",
]


def test_answer_per_pair_does_not_depend_on_the_batch_or_the_direction() -> None:
    rng = np.random.default_rng(5)
    rubble = ascii_map(["".join("#" if rng.random() < 0.15 else "." for _ in range(30)) for _ in range(12)],
                       res=0.5)
    pts = np.column_stack([rng.uniform(0.0, 15.0, 300), rng.uniform(0.0, 6.0, 300), np.full(300, 0.3)])
    a, far = pts[0], np.array([[14.9, 5.9, 0.3], [0.1, 0.1, 0.3]])
    alone = np.array([visible_from(rubble, a, p[None, :])[0] for p in pts[1:]])
    assert alone.any() and not alone.all()
    batched = visible_from(rubble, a, np.vstack([pts[1:], far]))[:-2]
    assert (batched == alone).all()  # one long segment in the call does not resample the short ones
    reverse = np.array([visible_from(rubble, p, a[None, :])[0] for p in pts[1:]])
    assert (reverse == alone).all()
