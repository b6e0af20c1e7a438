"""Who hears whom, kept up to date one moved radio at a time (fast path of :func:`hearing_matrix`).

:func:`~spherex_des.comms.radio.interference.hearing_matrix` evaluates every pair of radios, and the
rock test of every pair within the interference range.  Between two allocations of the channel at most
a few radios have moved (a robot's hop), so :class:`HearingMap` keeps each radio's set of the radios it
hears and re-evaluates only the rows of the radios added or moved
(:func:`~spherex_des.comms.radio.interference.hearing_rows`, an O(n) distance row and the rock test of
the pairs within range), the same relation value for value (tested against the reference).  Its
:attr:`HearingMap.version` changes only when the relation does, so the shares computed from it can be
kept while it stays.
"""

from __future__ import annotations

from collections.abc import Hashable, Mapping, Sequence

import numpy as np
import numpy.typing as npt

from spherex_des.cave.grid import CaveMap
from spherex_des.comms.radio.interference import BoolMatrix, conflict_matrix, hearing_rows
from spherex_des.scenario.comms import Comms

Node = Hashable
XYZ = tuple[float, float, float]

__all__ = ["HearingMap"]


class HearingMap:
    """The symmetric "hears" relation of the live radios, updated as they move.

    Parameters
    ----------
    config : Comms
        ``interference_range_factor``, the link and rock models.
    cave : CaveMap, optional
        Ground truth for the rock model.
    """

    def __init__(self, config: Comms, cave: CaveMap | None = None) -> None:
        self.config = config
        self.cave = cave
        #: the radios each radio hears, itself included
        self.hears: dict[Node, set[Node]] = {}
        #: the same relation as a matrix over :attr:`index` (rows of radios gone are all False)
        self.matrix: npt.NDArray[np.bool_] = np.zeros((0, 0), dtype=bool)
        #: each radio's row and column in :attr:`matrix`
        self.index: dict[Node, int] = {}
        self._free: list[int] = []
        self._xyz: dict[Node, tuple[float, ...]] = {}
        #: changes whenever the relation does
        self.version = 0
        #: rows evaluated by the last :meth:`update`
        self.evaluated_rows = 0

    def update(self, positions: Mapping[Node, XYZ]) -> int:
        """Bring the relation to ``positions`` (m); returns :attr:`version`."""
        self.evaluated_rows = 0
        gone = [n for n in self._xyz if n not in positions]
        changed = [n for n, xyz in positions.items() if self._xyz.get(n) != tuple(xyz)]
        if not gone and not changed:
            return self.version
        before = {n: set(self.hears.get(n, ())) for n in changed}
        for node in gone:
            for other in self.hears.pop(node):
                if other != node:
                    self.hears[other].discard(node)
            del self._xyz[node]
            at = self.index.pop(node)
            self.matrix[at, :] = False
            self.matrix[:, at] = False
            self._free.append(at)
        if changed:
            nodes = list(positions)
            index = {n: i for i, n in enumerate(nodes)}
            xyz = np.asarray([positions[n] for n in nodes], dtype=float).reshape(-1, 3)
            table = hearing_rows(xyz, [index[n] for n in changed], self.config, self.cave)
            self.evaluated_rows = len(changed)
            for node in changed:
                if node not in self.index:
                    self.index[node] = self._free.pop() if self._free else self._grow()
            cols = np.asarray([self.index[n] for n in nodes], dtype=np.int64)
            for node, row in zip(changed, table, strict=True):
                at = self.index[node]
                self.matrix[at, :] = False
                self.matrix[:, at] = False
                self.matrix[at, cols[row]] = True
                self.matrix[cols[row], at] = True
                self._xyz[node] = tuple(positions[node])
                for other in self.hears.get(node, set()):
                    if other != node and other in self.hears:
                        self.hears[other].discard(node)
                mine = {nodes[j] for j in np.flatnonzero(row).tolist()}
                self.hears[node] = mine
                for other in mine:
                    if other != node and other in self.hears:
                        self.hears[other].add(node)
            # a pair of two moved radios: the later row's answer is the one kept on both sides (the
            # relation is symmetric, so both rows agree)
        if gone or any(before[n] != self.hears[n] for n in changed):
            self.version += 1
        return self.version

    def _grow(self) -> int:
        """A new row and column for a radio (the matrix doubles when full)."""
        used = len(self.index) + len(self._free)
        if used >= self.matrix.shape[0]:
            size = max(16, 2 * self.matrix.shape[0])
            grown = np.zeros((size, size), dtype=bool)
            grown[:used, :used] = self.matrix[:used, :used]
            self.matrix = grown
        return used

    def conflicts(self, links: Sequence[tuple[Node, Node]], receivers: Sequence[Node] | None = None) -> BoolMatrix:
        """The conflict matrix of ``links`` (:func:`~spherex_des.comms.radio.interference.conflict_matrix`)."""
        rx = [v for _, v in links] if receivers is None else receivers
        return conflict_matrix([self.index.get(u, -1) for u, _ in links], [self.index.get(v, -1) for v in rx],
                               self.matrix)
