"""Rock along many straight segments at once: an exact grid traversal, vectorised (fast path).

:func:`spherex_des.comms.radio.links.rock_length_m` is the reference: it samples one segment every
half cell.  :class:`RockIndex` answers the same question for a whole batch of segments in a few
numpy passes, and answers it exactly: each segment is cut at every grid line it crosses (the cells
it visits are those of the Amanatides--Woo traversal), and the length of each piece whose midpoint
lies in a rock cell is added up.  The traversal runs on grids of blocks first and goes down to the
cells only inside blocks that are part rock, part free; a segment whose bounding box holds no rock
block -- most of them in an open cave -- is settled by summed-area tables without being traversed
(the box of the whole segment on the coarsest level, then the boxes of short parts of it, then cell by
cell along it).  For :meth:`RockIndex.blocked`, sample points deep inside rock cells settle most of
the rest.

The traversal and the reference agree on every segment up to the sampler's own error: the
reference can miss a rock run shorter than its sample step (half a cell), which the traversal
counts, and each rock/free transition moves the reference's length by at most one step.  Runs of
rock shorter than :data:`MIN_ROCK_M` (numerical slivers of a segment through a cell corner) are
not counted.  A segment is always traversed from its lower end (:func:`canonical_ends`), so its
reverse gets the same answer bit for bit, whichever end a caller measures from.

The index is built from the cave's ground truth, which is fixed for a run.
"""

from __future__ import annotations

import math
from functools import lru_cache
from itertools import pairwise
from typing import Final

import numpy as np
import numpy.typing as npt

from spherex_des.cave.grid import CaveMap

FloatArray = npt.NDArray[np.float64]

#: Rock runs shorter than this are numerical slivers (a segment through a cell corner), m.
MIN_ROCK_M: Final[float] = 1e-9
#: Upper bound of coarse grid-line crossings traversed per numpy pass (bounds the memory of a batch).
CHUNK_CROSSINGS: Final[int] = 1 << 18
#: Block sides of the levels of :class:`RockIndex` above the cells, coarsest first, cells.
BLOCKS: Final[tuple[int, ...]] = (64, 8)
#: Eight rock cells (bytes of value 1) read as one 64-bit word.
ALL_ROCK_WORD: Final[np.uint64] = np.uint64(0x0101010101010101)
#: Longest part of a segment in the pre-filter, blocks of the finest level above the cells.
PART_BLOCKS: Final[float] = 4.0
#: Most parts a segment is cut into by the pre-filter.
MAX_PARTS: Final[int] = 64
#: Spacing of the sample points that prove a segment in rock (:meth:`RockIndex.blocked`), cells.
SAMPLE_CELLS: Final[float] = 16.0
#: Most sample points per segment.
MAX_SAMPLES: Final[int] = 256

__all__ = ["BLOCKS", "MIN_ROCK_M", "ReferenceRockIndex", "RockIndex", "canonical_ends", "rock_index"]


class RockIndex:
    """The rock mask of a cave, ready for batch queries along straight segments (plan view).

    The mask is kept at several levels: blocks of ``blocks[0]`` x ``blocks[0]`` cells, then of
    ``blocks[1]`` cells, ..., then the cells; each block is empty, all rock, or mixed.  A segment is
    cut on the coarsest grid first; a piece in an empty block adds nothing, one in an all-rock
    block adds its length, and only a piece in a mixed block is cut again on the next level.
    Block edges are cell edges, so the pieces are those of a traversal of the cells alone.

    Parameters
    ----------
    cave : CaveMap
        Ground truth; off the map counts as rock, as in the reference.
    blocks : tuple of int, optional
        Block sides from the coarsest level down, cells; each a multiple of the next
        (``()``: the cells alone).
    """

    def __init__(self, cave: CaveMap, blocks: tuple[int, ...] = BLOCKS) -> None:
        geo = cave.geometry
        self.cave = cave
        #: the mask the index was built from (a new mask on the same cave builds a new index)
        self.mask = cave.occupied
        occupied = np.asarray(cave.occupied, dtype=bool)
        self.resolution_m = float(geo.resolution_m)
        self.origin = np.asarray(geo.origin_xy_m, dtype=float)
        sides = [int(b) for b in blocks if int(b) > 1]
        if any(big % small for big, small in pairwise(sides)):
            raise ValueError(f"each block side must be a multiple of the next: {blocks}")
        top = sides[0] if sides else 1
        rows, cols = int(geo.shape[0]), int(geo.shape[1])
        padded = np.ones((-(-rows // top) * top, -(-cols // top) * top), dtype=bool)  # off the map: rock
        padded[:rows, :cols] = occupied
        #: per level: (side in cells, state per block: 0 empty, 1 all rock, 2 mixed; the cells: rock or not)
        self.levels: list[tuple[int, npt.NDArray[np.uint8] | npt.NDArray[np.bool_]]] = [(1, padded)]
        anyv, allv, below = padded, padded, 1
        for side in reversed(sides):  # each level from the one below it
            f = side // below
            r, c = anyv.shape[0] // f, anyv.shape[1] // f
            if below == 1 and f == 8:  # eight cells in a row are one 64-bit word
                words = padded.view(np.uint64).reshape(r, f, c)
                anyv = np.logical_or.reduce(words != 0, axis=1)
                allv = np.logical_and.reduce(words == ALL_ROCK_WORD, axis=1)
            else:
                anyv = np.logical_or.reduce(np.logical_or.reduce(anyv.reshape(r, f, c, f), axis=3), axis=1)
                allv = np.logical_and.reduce(np.logical_and.reduce(allv.reshape(r, f, c, f), axis=3), axis=1)
            self.levels.insert(0, (side, np.where(allv, 1, np.where(anyv, 2, 0)).astype(np.uint8)))
            below = side
        top_rock = self.levels[0][1] != 0
        sat = np.zeros((top_rock.shape[0] + 1, top_rock.shape[1] + 1), dtype=np.int64)
        sat[1:, 1:] = np.cumsum(np.cumsum(top_rock, axis=0, dtype=np.int64), axis=1)
        self.top_sat = sat
        # the summed-area table of the blocks of the finest level above the cells (the cells alone
        # when there is none) that hold any rock, for the pre-filter
        self.box_side, box_state = self.levels[-2] if len(self.levels) > 1 else self.levels[-1]
        box_rock = box_state != 0
        sat = np.zeros((box_rock.shape[0] + 1, box_rock.shape[1] + 1), dtype=np.int64)
        sat[1:, 1:] = np.cumsum(np.cumsum(box_rock, axis=0, dtype=np.int64), axis=1)
        self.box_sat = sat

    def lengths_m(self, a_xy: npt.ArrayLike, b_xy: npt.ArrayLike) -> FloatArray:
        """Length of each segment ``a[i] -> b[i]`` that runs through rock, m.

        Parameters
        ----------
        a_xy, b_xy : array_like, shape (k, 2) or (k, 3)
            Segment ends, m (only x and y are used).

        Returns
        -------
        ndarray, shape (k,)
            Rock length of each segment, m (0 where the segment crosses no rock).
        """
        return self._query(a_xy, b_xy, stop_at_rock=False)

    def blocked(self, a_xy: npt.ArrayLike, b_xy: npt.ArrayLike) -> npt.NDArray[np.bool_]:
        """Whether each segment ``a[i] -> b[i]`` crosses rock (``lengths_m(a, b) > 0``, value for value).

        A segment found in rock on a coarse level is not followed further down.
        """
        result: npt.NDArray[np.bool_] = self._query(a_xy, b_xy, stop_at_rock=True) > 0.0
        return result

    # -- internals ----------------------------------------------------------------------------------
    def _query(self, a_xy: npt.ArrayLike, b_xy: npt.ArrayLike, stop_at_rock: bool) -> FloatArray:
        a, b = canonical_ends(a_xy, b_xy)
        k = len(a)
        out = np.zeros(k, dtype=float)
        if k == 0:
            return out
        length = np.hypot(b[:, 0] - a[:, 0], b[:, 1] - a[:, 1])
        ua = (a - self.origin) / self.resolution_m
        ub = (b - self.origin) / self.resolution_m
        todo = np.flatnonzero(length > 0.0)
        todo = todo[~self._clear_box(ua[todo], ub[todo])]
        if len(todo) == 0:
            return out
        todo = todo[~self._clear_by_parts(ua[todo], ub[todo])]
        if stop_at_rock and len(todo):
            hit = self._hit_by_samples(ua[todo], ub[todo])
            out[todo[hit]] = 1.0  # in rock: only the sign is asked for
            todo = todo[~hit]
        if len(todo) == 0:
            return out
        todo = todo[~self._clear_by_cells(ua[todo], ub[todo])]
        if len(todo) == 0:
            return out
        # grid lines each segment crosses on the coarsest grid, to size the chunks
        top = float(self.levels[0][0])
        ca, cb = ua[todo] / top, ub[todo] / top
        steps = (np.abs(np.floor(cb[:, 0]) - np.floor(ca[:, 0])) + np.abs(np.floor(cb[:, 1]) - np.floor(ca[:, 1]))
                 + 2.0)
        chunk = ((np.cumsum(steps) - 1.0) // CHUNK_CROSSINGS).astype(np.int64)
        for c in np.unique(chunk).tolist():
            sel = todo[chunk == c]
            out[sel] = self._descend(ua[sel], ub[sel], length[sel], stop_at_rock)
        return out

    def _clear_box(self, ua: FloatArray, ub: FloatArray) -> npt.NDArray[np.bool_]:
        """Whether the top blocks of each segment's bounding box (cell units) lie on the map and hold no rock."""
        side = float(self.levels[0][0])
        lo = np.floor(np.minimum(ua, ub) / side)
        hi = np.floor(np.maximum(ua, ub) / side)
        return _boxes_clear(lo, hi, self.top_sat)

    def _clear_by_parts(self, ua: FloatArray, ub: FloatArray) -> npt.NDArray[np.bool_]:
        """Whether each segment (cell units) surely crosses no rock: a conservative pre-filter.

        The segment is cut into equal parts of at most :data:`PART_BLOCKS` blocks of the pre-filter's
        level; a part lies inside the bounding box of its ends, so when the blocks of every part's
        box lie on the map and hold no rock, no piece of the traversal can be in rock.
        """
        side = float(self.box_side)
        ba, bb = ua / side, ub / side
        d = bb - ba
        parts = int(min(MAX_PARTS, max(1, math.ceil(float(np.abs(d).max()) / PART_BLOCKS)))) if len(d) else 1
        ends = ba[:, None, :] + _fractions(parts)[None, :, None] * d[:, None, :]  # (k, parts + 1, 2)
        lo = np.floor(np.minimum(ends[:, :-1], ends[:, 1:]))
        hi = np.floor(np.maximum(ends[:, :-1], ends[:, 1:]))
        clear: npt.NDArray[np.bool_] = np.logical_and.reduce(_boxes_clear(lo, hi, self.box_sat), axis=1)
        return clear

    def _clear_by_cells(self, ua: FloatArray, ub: FloatArray) -> npt.NDArray[np.bool_]:
        """Whether each segment (cell units) surely crosses no rock, cell by cell (a pre-filter).

        The segment is cut into equal parts no longer than a cell along either axis, so the box of a
        part spans at most 2 x 2 cells; when none of those cells is rock (or off the map), no piece of
        the traversal is in rock.
        """
        cells = self.levels[-1][1]
        rows, cols = cells.shape
        d = ub - ua
        parts = int(max(1, math.ceil(float(np.abs(d).max())))) if len(d) else 1
        ends = np.floor(ua[:, None, :] + _fractions(parts)[None, :, None] * d[:, None, :])  # (k, parts + 1, 2)
        size = np.asarray([cols, rows], dtype=float)
        inside = (ends >= 0.0) & (ends < size)
        on_map = (inside[..., 0] & inside[..., 1]).all(axis=1)
        at = np.clip(ends, 0.0, size - 1.0).astype(np.int64)
        row_at, col = at[..., 1] * cols, at[..., 0]
        flat = cells.reshape(-1)
        # the corners of each part's box: (r0, c0) and (r1, c1), then (r0, c1) and (r1, c0)
        rock = flat.take(row_at + col).any(axis=1)
        rock |= (flat.take(row_at[:, :-1] + col[:, 1:]) | flat.take(row_at[:, 1:] + col[:, :-1])).any(axis=1)
        clear: npt.NDArray[np.bool_] = on_map & ~rock
        return clear

    def _hit_by_samples(self, ua: FloatArray, ub: FloatArray) -> npt.NDArray[np.bool_]:
        """Whether each segment (cell units) surely crosses rock: a sample point deep enough inside a rock cell.

        Points every :data:`SAMPLE_CELLS` cells along the segment; one that lies in a rock cell at
        least :data:`MIN_ROCK_M` from the cell's edges (along both axes) proves a piece of rock of
        at least twice that length, so the traversal would find the segment in rock too.
        """
        cells = self.levels[-1][1]
        rows, cols = cells.shape
        d = ub - ua
        n = int(min(MAX_SAMPLES, max(2, math.ceil(float(np.abs(d).max()) / SAMPLE_CELLS) + 1))) if len(d) else 2
        pts = ua[:, None, :] + _midpoints(n)[None, :, None] * d[:, None, :]  # (k, n, 2)
        cell = np.floor(pts)
        frac = pts - cell
        margin = MIN_ROCK_M / self.resolution_m
        size = np.asarray([cols, rows], dtype=float)
        ok = (frac >= margin) & (frac <= 1.0 - margin) & (cell >= 0.0) & (cell < size)
        deep = ok[..., 0] & ok[..., 1]
        at = np.clip(cell, 0.0, size - 1.0).astype(np.int64)
        rock = cells.reshape(-1).take(at[..., 1] * cols + at[..., 0])
        hit: npt.NDArray[np.bool_] = (deep & rock).any(axis=1)
        return hit

    def _descend(self, ua: FloatArray, ub: FloatArray, length: FloatArray, stop_at_rock: bool) -> FloatArray:
        """Rock length of each segment (cell units in, metres out), level by level."""
        k = len(ua)
        total = np.zeros(k, dtype=float)
        owner = np.arange(k)
        sa, sb, sub_len = ua, ub, length
        for side, state in self.levels:
            if len(owner) == 0:
                break
            f = float(side)
            seg, lo, hi, row, col, off = _pieces(sa / f, sb / f, sub_len, state.shape[0], state.shape[1])
            total += np.bincount(owner, weights=off, minlength=k)
            piece = (hi - lo) * sub_len[seg]
            kind = state[row, col]
            big = piece >= MIN_ROCK_M
            full = big & (kind == 1)
            total += np.bincount(owner[seg[full]], weights=piece[full], minlength=k)
            mixed = np.flatnonzero(big & (kind == 2))
            if stop_at_rock:
                mixed = mixed[total[owner[seg[mixed]]] == 0.0]
            seg, lo, hi = seg[mixed], lo[mixed], hi[mixed]
            d = sb[seg] - sa[seg]
            sa, sb = sa[seg] + lo[:, None] * d, sa[seg] + hi[:, None] * d
            sub_len = (hi - lo) * sub_len[seg]
            owner = owner[seg]
        return total


class ReferenceRockIndex(RockIndex):
    """The reference of :class:`RockIndex`'s pre-filters: each as first written, over ``(k, n, 2)`` arrays.

    :class:`RockIndex` computes the same tests axis by axis with the summed-area tables and the cells read as
    flat arrays (the 2-D fancy indexing and the reductions over the last axis of two were most of its cost);
    every filter gives the same answer for every segment, and so every query the same bits.
    """

    def _clear_box(self, ua: FloatArray, ub: FloatArray) -> npt.NDArray[np.bool_]:
        """Whether the top blocks of each segment's bounding box (cell units) lie on the map and hold no rock."""
        side = float(self.levels[0][0])
        sat = self.top_sat
        rows, cols = sat.shape[0] - 1, sat.shape[1] - 1
        lo = np.floor(np.minimum(ua, ub) / side)
        hi = np.floor(np.maximum(ua, ub) / side)
        on_map = (lo[:, 0] >= 0) & (lo[:, 1] >= 0) & (hi[:, 0] < cols) & (hi[:, 1] < rows)
        c0 = _index(lo[:, 0], cols)
        r0 = _index(lo[:, 1], rows)
        c1 = _index(hi[:, 0], cols) + 1
        r1 = _index(hi[:, 1], rows) + 1
        count = sat[r1, c1] - sat[r0, c1] - sat[r1, c0] + sat[r0, c0]
        clear: npt.NDArray[np.bool_] = on_map & (count == 0)
        return clear

    def _clear_by_parts(self, ua: FloatArray, ub: FloatArray) -> npt.NDArray[np.bool_]:
        """Whether each segment (cell units) surely crosses no rock: a conservative pre-filter.

        The segment is cut into equal parts of at most :data:`PART_BLOCKS` blocks of the pre-filter's
        level; a part lies inside the bounding box of its ends, so when the blocks of every part's
        box lie on the map and hold no rock, no piece of the traversal can be in rock.
        """
        side = float(self.box_side)
        sat = self.box_sat
        rows, cols = sat.shape[0] - 1, sat.shape[1] - 1
        ba, bb = ua / side, ub / side
        span = np.abs(bb - ba).max(axis=1)
        parts = int(min(MAX_PARTS, max(1, np.ceil(span.max() / PART_BLOCKS)))) if len(span) else 1
        t = np.arange(parts + 1) / parts
        ends = ba[:, None, :] + t[None, :, None] * (bb - ba)[:, None, :]  # (k, parts + 1, 2)
        lo = np.floor(np.minimum(ends[:, :-1], ends[:, 1:]))
        hi = np.floor(np.maximum(ends[:, :-1], ends[:, 1:]))
        on_map = (lo[..., 0] >= 0) & (lo[..., 1] >= 0) & (hi[..., 0] < cols) & (hi[..., 1] < rows)
        c0 = _index(lo[..., 0], cols)
        r0 = _index(lo[..., 1], rows)
        c1 = _index(hi[..., 0], cols) + 1
        r1 = _index(hi[..., 1], rows) + 1
        count = sat[r1, c1] - sat[r0, c1] - sat[r1, c0] + sat[r0, c0]
        clear: npt.NDArray[np.bool_] = np.all(on_map & (count == 0), axis=1)
        return clear

    def _clear_by_cells(self, ua: FloatArray, ub: FloatArray) -> npt.NDArray[np.bool_]:
        """Whether each segment (cell units) surely crosses no rock, cell by cell (a pre-filter).

        The segment is cut into equal parts no longer than a cell along either axis, so the box of a
        part spans at most 2 x 2 cells; when none of those cells is rock (or off the map), no piece of
        the traversal is in rock.
        """
        cells = self.levels[-1][1]
        rows, cols = cells.shape
        span = np.abs(ub - ua).max(axis=1)
        parts = int(max(1, np.ceil(span.max()))) if len(span) else 1
        t = np.arange(parts + 1) / parts
        ends = np.floor(ua[:, None, :] + t[None, :, None] * (ub - ua)[:, None, :])  # (k, parts + 1, 2)
        col, row = ends[..., 0], ends[..., 1]
        on_map = np.all((col >= 0) & (col < cols) & (row >= 0) & (row < rows), axis=1)
        c = _index(col, cols)
        r = _index(row, rows)
        # the corners of each part's box: (r0, c0), (r1, c1), (r0, c1), (r1, c0)
        rock = np.any(cells[r, c], axis=1)
        rock |= np.any(cells[r[:, :-1], c[:, 1:]], axis=1)
        rock |= np.any(cells[r[:, 1:], c[:, :-1]], axis=1)
        clear: npt.NDArray[np.bool_] = on_map & ~rock
        return clear

    def _hit_by_samples(self, ua: FloatArray, ub: FloatArray) -> npt.NDArray[np.bool_]:
        """Whether each segment (cell units) surely crosses rock: a sample point deep enough inside a rock cell.

        Points every :data:`SAMPLE_CELLS` cells along the segment; one that lies in a rock cell at
        least :data:`MIN_ROCK_M` from the cell's edges (along both axes) proves a piece of rock of
        at least twice that length, so the traversal would find the segment in rock too.
        """
        cells = self.levels[-1][1]
        rows, cols = cells.shape
        span = np.abs(ub - ua).max(axis=1)
        n = int(min(MAX_SAMPLES, max(2, np.ceil(span.max() / SAMPLE_CELLS) + 1))) if len(span) else 2
        t = (np.arange(n) + 0.5) / n
        pts = ua[:, None, :] + t[None, :, None] * (ub - ua)[:, None, :]  # (k, n, 2)
        cell = np.floor(pts)
        frac = pts - cell
        margin = MIN_ROCK_M / self.resolution_m
        deep = np.all((frac >= margin) & (frac <= 1.0 - margin), axis=2)
        col, row = cell[..., 0], cell[..., 1]
        deep &= (col >= 0) & (col < cols) & (row >= 0) & (row < rows)
        rock = cells[_index(row, rows), _index(col, cols)] != 0
        hit: npt.NDArray[np.bool_] = np.any(deep & rock, axis=1)
        return hit


def canonical_ends(a_xy: npt.ArrayLike, b_xy: npt.ArrayLike) -> tuple[FloatArray, FloatArray]:
    """The ends ``(k, 2)`` of each segment ``a[i] -> b[i]``, the lower one first (by x, then y), m.

    Every query traverses a segment from this end, so a segment and its reverse give the same
    answer bit for bit, whichever end a caller measures from.
    """
    a = np.atleast_2d(np.asarray(a_xy, dtype=float))[:, :2]
    b = np.atleast_2d(np.asarray(b_xy, dtype=float))[:, :2]
    swap = (a[:, 0] > b[:, 0]) | ((a[:, 0] == b[:, 0]) & (a[:, 1] > b[:, 1]))
    if not swap.any():
        return a, b
    s = swap[:, None]
    return np.where(s, b, a), np.where(s, a, b)


def _boxes_clear(lo: FloatArray, hi: FloatArray, sat: npt.NDArray[np.int64]) -> npt.NDArray[np.bool_]:
    """Whether each box of blocks ``lo .. hi`` (floored block coordinates ``(..., 2)``, x then y) lies on the
    grid of the summed-area table ``sat`` and holds no rock block.

    The corners are clamped to the grid as :func:`_index` clamps them (a box off the grid is not clear
    whatever its count) and read from the flat table.
    """
    rows, cols = sat.shape[0] - 1, sat.shape[1] - 1
    size = np.asarray([cols, rows], dtype=float)
    inside = (lo >= 0.0) & (hi < size)
    on_map = inside[..., 0] & inside[..., 1]
    top = size - 1.0
    lo_at = np.clip(lo, 0.0, top).astype(np.int64)
    hi_at = np.clip(hi, 0.0, top).astype(np.int64)
    hi_at += 1
    width = cols + 1
    r0, r1 = lo_at[..., 1] * width, hi_at[..., 1] * width
    c0, c1 = lo_at[..., 0], hi_at[..., 0]
    flat = sat.reshape(-1)
    count = flat.take(r1 + c1)
    count -= flat.take(r0 + c1)
    count -= flat.take(r1 + c0)
    count += flat.take(r0 + c0)
    clear: npt.NDArray[np.bool_] = on_map & (count == 0)
    return clear


def _fractions(parts: int) -> FloatArray:
    """``np.arange(parts + 1) / parts``; up to :data:`MAX_PARTS` parts from a cache (read-only), more made anew."""
    return _cached_fractions(parts) if parts <= MAX_PARTS else np.arange(parts + 1) / parts


@lru_cache(maxsize=MAX_PARTS)
def _cached_fractions(parts: int) -> FloatArray:
    """:func:`_fractions` of a few parts, kept (each array at most ``MAX_PARTS + 1`` values)."""
    t = np.arange(parts + 1) / parts
    t.flags.writeable = False
    return t


@lru_cache(maxsize=MAX_SAMPLES)
def _midpoints(n: int) -> FloatArray:
    """``(np.arange(n) + 0.5) / n``, cached read-only."""
    t = (np.arange(n) + 0.5) / n
    t.flags.writeable = False
    return t


def _index(v: FloatArray, size: int) -> npt.NDArray[np.int64]:
    """``floor``-ed grid coordinates ``v`` as indices clamped to ``[0, size - 1]``."""
    out: npt.NDArray[np.int64] = np.minimum(np.maximum(v, 0.0), size - 1).astype(np.int64)
    return out


def _pieces(ua: FloatArray, ub: FloatArray, length: FloatArray, rows: int, cols: int) -> tuple[
        npt.NDArray[np.int64], FloatArray, FloatArray, npt.NDArray[np.int64], npt.NDArray[np.int64], FloatArray]:
    """Cut each segment (grid units) at every grid line it crosses on a ``rows`` x ``cols`` grid.

    The lines of the segment's major axis (the one along which it runs farther) come in order along
    it; between two of them the segment moves by at most one cell along the other axis, so each
    such strip holds one or two pieces and no sorting is needed.

    Returns
    -------
    seg, lo, hi, row, col : ndarray
        Each piece's segment, its parameters along the segment (0 at ``ua``, 1 at ``ub``) and its cell.
    off_map : ndarray
        Per segment, the length off the grid (``length`` is each segment's length, m), m; lengths
        under :data:`MIN_ROCK_M` count as none.
    """
    k = len(ua)
    d = ub - ua
    # clip each segment to the grid [0, cols] x [0, rows] (Liang--Barsky); the rest is off it
    t0 = np.zeros(k)
    t1 = np.ones(k)
    for axis, size in ((0, cols), (1, rows)):
        p, q0 = d[:, axis], ua[:, axis]
        moving = p != 0.0
        with np.errstate(divide="ignore", invalid="ignore"):
            ta = np.where(moving, (0.0 - q0) / p, -np.inf)
            tb = np.where(moving, (size - q0) / p, np.inf)
        t0 = np.maximum(t0, np.minimum(ta, tb))
        t1 = np.minimum(t1, np.maximum(ta, tb))
        t1 = np.where(~moving & ((q0 < 0.0) | (q0 >= size)), -1.0, t1)
    on = t1 > t0
    t1 = np.where(on, t1, t0)
    off_map = (1.0 - (t1 - t0)) * length
    off_map = np.where(off_map >= MIN_ROCK_M, off_map, 0.0)
    # the major axis of each segment, and its lines crossed strictly inside [t0, t1], in order
    x_major = np.abs(d[:, 0]) >= np.abs(d[:, 1])
    um, dm = np.where(x_major, ua[:, 0], ua[:, 1]), np.where(x_major, d[:, 0], d[:, 1])
    un, dn = np.where(x_major, ua[:, 1], ua[:, 0]), np.where(x_major, d[:, 1], d[:, 0])
    e0, e1 = um + t0 * dm, um + t1 * dm
    first = np.floor(np.minimum(e0, e1)) + 1.0
    last = np.ceil(np.maximum(e0, e1)) - 1.0
    count = np.where(on & (dm != 0.0), np.maximum(last - first + 1.0, 0.0), 0.0).astype(np.int64)
    n_bounds = np.where(on, count + 2, 0)
    bseg = np.repeat(np.arange(k), n_bounds)
    local = np.arange(len(bseg)) - np.repeat(np.cumsum(n_bounds) - n_bounds, n_bounds)
    line = np.where(dm[bseg] > 0.0, first[bseg] + (local - 1), last[bseg] - (local - 1))
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.where(local == 0, t0[bseg], np.where(local == n_bounds[bseg] - 1, t1[bseg],
                                                      (line - um[bseg]) / dm[bseg]))
    t = np.minimum(np.maximum(t, t0[bseg]), t1[bseg])
    # strips between consecutive bounds; the minor-axis line crossed inside a strip, if any
    inner = bseg[1:] == bseg[:-1]
    s = bseg[1:][inner]
    ta, tb = t[:-1][inner], t[1:][inner]
    va, vb = un[s] + ta * dn[s], un[s] + tb * dn[s]
    lo_v, hi_v = np.minimum(va, vb), np.maximum(va, vb)
    cut_line = np.floor(hi_v)
    cross = (cut_line > lo_v) & (cut_line < hi_v)
    with np.errstate(divide="ignore", invalid="ignore"):
        tk = np.where(cross, (cut_line - un[s]) / dn[s], tb)
    tk = np.minimum(np.maximum(tk, ta), tb)
    seg = np.concatenate([s, s[cross]])
    lo = np.concatenate([ta, tk[cross]])
    hi = np.concatenate([tk, tb[cross]])
    mid = 0.5 * (lo + hi)
    col = _index(np.floor(ua[seg, 0] + mid * d[seg, 0]), cols)
    row = _index(np.floor(ua[seg, 1] + mid * d[seg, 1]), rows)
    return seg, lo, hi, row, col, off_map


_CACHE: dict[int, RockIndex] = {}
_CACHE_SIZE: Final[int] = 8


def rock_index(cave: CaveMap) -> RockIndex:
    """The :class:`RockIndex` of ``cave``, built once per cave and rock mask (a few caves are kept)."""
    index = _CACHE.get(id(cave))
    if index is not None and index.cave is cave and index.mask is cave.occupied:
        return index
    index = RockIndex(cave)
    while len(_CACHE) >= _CACHE_SIZE:
        _CACHE.pop(next(iter(_CACHE)))
    _CACHE[id(cave)] = index
    return index
