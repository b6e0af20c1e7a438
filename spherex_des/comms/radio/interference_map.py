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

from collections.abc import Hashable, Mapping

import numpy as np

from spherex_des.cave.grid import CaveMap
from spherex_des.comms.radio.interference import hearing_rows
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
        if changed:
            nodes = list(positions)
            index = {n: i for i, n in enumerate(nodes)}
            xyz = np.asarray([positions[n] for n in nodes], dtype=float).reshape(-1, 3)
            table = hearing_rows(xyz, [index[n] for n in changed], self.config, self.cave)
            self.evaluated_rows = len(changed)
            for node, row in zip(changed, table, strict=True):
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
