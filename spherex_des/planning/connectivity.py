"""How a candidate hop changes the communication graph (vectorised over candidates).

The link model is a parameter: an *adjacency function* maps ``(n, 3)`` node positions (m) to an
``(n, n)`` boolean matrix of links (symmetric, no self-links).  The disk model of
:func:`spherex_des.comms.radio.links.disk_adjacency` is one such function; a path-loss model with rock
occlusion is another.  All candidates are evaluated with a single call of the function.

Optical links along a mirror trail join a node straight to the base, whatever the radio graph.  A link
model that has them is an :class:`OpticalAdjacency`: called, it gives the radio links; its
:meth:`~OpticalAdjacency.optical` says which positions have an optical path to the base.
:class:`LinkCheck` counts those paths in connected mode.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import numpy.typing as npt

from spherex_des.cave.grid import CaveMap
from spherex_des.comms.radio.links import disk_adjacency, disk_rows, link_adjacency, link_adjacency_to, link_rows
from spherex_des.comms.radio.rock_memo import blocked_memo
from spherex_des.planning.adjacency_memo import AdjacencyMemo
from spherex_des.planning.touched_components import touched_components
from spherex_des.scenario.comms import Comms

Adjacency = Callable[[npt.NDArray[np.float64]], npt.NDArray[np.bool_]]
#: ``reach(points (m, 3), mover_xyz or None) -> (m,) bool``: which points have an optical path to the base
#: (``mover_xyz``: the robot about to hop from there, which may extend the trail first).
OpticalReach = Callable[[npt.NDArray[np.float64], npt.NDArray[np.float64] | None], npt.NDArray[np.bool_]]


def adjacency_rows(adjacency: Adjacency, positions: npt.NDArray[np.float64],
                   rows: npt.ArrayLike) -> npt.NDArray[np.bool_]:
    """Rows ``rows`` of ``adjacency(positions)``, shape ``(len(rows), n)``.

    A link model with a ``rows(positions, rows)`` method (:class:`DiskModel`, :class:`OpticalAdjacency`,
    the world's budget model) evaluates only those rows -- O(n) per row instead of O(n^2) -- and gives the
    same values; any other callable is evaluated in full and sliced.
    """
    idx = np.asarray(rows, dtype=np.int64).reshape(-1)
    method = getattr(adjacency, "rows", None)
    if method is None:
        full: npt.NDArray[np.bool_] = np.asarray(adjacency(positions), dtype=bool)[idx]
        return full
    part: npt.NDArray[np.bool_] = np.asarray(method(positions, idx), dtype=bool)
    return part


def touched_by(adjacency: Adjacency, points: npt.NDArray[np.float64], others: npt.NDArray[np.float64],
               labels: npt.NDArray[np.int64], n_comp: int, wanted: npt.NDArray[np.bool_],
               need_all: bool) -> npt.NDArray[np.bool_]:
    """For each of ``points`` (m, 3) and each component of ``others`` (n, 3), whether some node of it links.

    ``labels`` (n,) numbers the components of ``others`` ``0 .. n_comp - 1``.  The columns of the
    ``wanted`` components equal those of ``adjacency_to(adjacency, points, others) @ onehot > 0`` (the
    others are not to be read); with ``need_all`` only whether a point touches every wanted component
    counts, so for a point that does not, only ``touched[i, wanted].all()`` (``False``) is kept.  A link
    model with a ``touches`` method (:class:`DiskRockModel`, :class:`OpticalAdjacency` around one) evaluates
    fewer links; any other goes through :func:`adjacency_to`.
    """
    method = getattr(adjacency, "touches", None)
    if method is not None:
        touched: npt.NDArray[np.bool_] = np.asarray(method(points, others, labels, n_comp, wanted, need_all),
                                                    dtype=bool)
        return touched
    onehot = np.zeros((len(labels), n_comp), dtype=np.int64)
    onehot[np.arange(len(labels)), labels] = 1
    full: npt.NDArray[np.bool_] = (adjacency_to(adjacency, points, others).astype(np.int64) @ onehot) > 0
    return full


def adjacency_to(adjacency: Adjacency, points: npt.NDArray[np.float64],
                 others: npt.NDArray[np.float64]) -> npt.NDArray[np.bool_]:
    """Links of each of ``points`` (m, 3) to each of ``others`` (n, 3), shape ``(m, n)``.

    The value equals the block ``[n:, :n]`` of ``adjacency(vstack([others, points]))``: the rows of the
    points, the columns of the others.  A link model with a ``links_to(points, others)`` method
    (:class:`DiskModel`, :class:`BudgetModel`, :class:`OpticalAdjacency`) evaluates only those ``m * n``
    pairs; any other goes through :func:`adjacency_rows` and drops the columns of the points.
    """
    n, m = len(others), len(points)
    method = getattr(adjacency, "links_to", None)
    if method is None:
        rows = adjacency_rows(adjacency, np.vstack([others, points]), np.arange(n, n + m))
        block: npt.NDArray[np.bool_] = rows[:, :n]
        return block
    links: npt.NDArray[np.bool_] = np.asarray(method(points, others), dtype=bool).reshape(m, n)
    return links


class OpticalAdjacency:
    """A radio link model plus the optical links of a mirror trail to the base.

    Parameters
    ----------
    radio : callable
        The radio link model (positions -> bool matrix).
    reach : callable
        ``reach(points, mover_xyz)``: which points have an optical path to the base.
    """

    def __init__(self, radio: Adjacency, reach: OpticalReach) -> None:
        self.radio = radio
        self.reach = reach

    def __call__(self, positions: npt.NDArray[np.float64]) -> npt.NDArray[np.bool_]:
        """The radio links only (the optical ones go to the base, which is not a row here)."""
        return self.radio(positions)

    def rows(self, positions: npt.NDArray[np.float64], rows: npt.ArrayLike) -> npt.NDArray[np.bool_]:
        """Rows of the radio links (see :func:`adjacency_rows`)."""
        return adjacency_rows(self.radio, positions, rows)

    def links_to(self, points: npt.NDArray[np.float64], others: npt.NDArray[np.float64]) -> npt.NDArray[np.bool_]:
        """Radio links of ``points`` to ``others`` (see :func:`adjacency_to`)."""
        return adjacency_to(self.radio, points, others)

    def touches(self, points: npt.NDArray[np.float64], others: npt.NDArray[np.float64], labels: npt.NDArray[np.int64],
                n_comp: int, wanted: npt.NDArray[np.bool_], need_all: bool) -> npt.NDArray[np.bool_]:
        """Components of ``others`` that ``points`` touch by radio (see :func:`touched_by`)."""
        return touched_by(self.radio, points, others, labels, n_comp, wanted, need_all)

    def optical(self, points: npt.NDArray[np.float64],
                mover_xyz: npt.NDArray[np.float64] | None = None) -> npt.NDArray[np.bool_]:
        """Which points have an optical path to the base (``mover_xyz``: see :data:`OpticalReach`)."""
        return np.asarray(self.reach(points, mover_xyz), dtype=bool).reshape(-1)


class DiskModel:
    """The disk link model as an adjacency function (links up to ``range_m``, m), with row evaluation."""

    def __init__(self, range_m: float) -> None:
        self.range_m = range_m
        #: the last matrix, re-evaluated in the rows of new positions only (links are a function of distance)
        self.memo = AdjacencyMemo(self.rows, self.full)

    def __call__(self, positions: npt.NDArray[np.float64]) -> npt.NDArray[np.bool_]:
        return self.memo(positions)

    def full(self, positions: npt.NDArray[np.float64]) -> npt.NDArray[np.bool_]:
        """The matrix evaluated in full (:func:`~spherex_des.comms.radio.links.disk_adjacency`; the reference)."""
        return disk_adjacency(positions, self.range_m)

    def rows(self, positions: npt.NDArray[np.float64], rows: npt.ArrayLike) -> npt.NDArray[np.bool_]:
        """Rows ``rows`` of the matrix, value for value (:func:`~spherex_des.comms.radio.links.disk_rows`)."""
        return disk_rows(np.asarray(positions, dtype=float).reshape(-1, 3), rows, self.range_m)

    def links_to(self, points: npt.NDArray[np.float64], others: npt.NDArray[np.float64]) -> npt.NDArray[np.bool_]:
        """Links of ``points`` to ``others``, value for value the block of the full matrix (:func:`adjacency_to`).

        The distance of each pair is computed by the same expression as in
        :func:`~spherex_des.comms.radio.links.disk_rows`, so it is the same number bit for bit.
        """
        a = np.asarray(points, dtype=float).reshape(-1, 3)
        b = np.asarray(others, dtype=float).reshape(-1, 3)
        diff = a[:, None, :] - b[None, :, :]
        links: npt.NDArray[np.bool_] = np.sqrt(np.einsum("ijk,ijk->ij", diff, diff)) <= self.range_m
        return links


def disk_model(range_m: float) -> DiskModel:
    """The disk link model as an adjacency function (links up to ``range_m``, m)."""
    return DiskModel(range_m)


class DiskRockModel(DiskModel):
    """The disk link model with ``rock_model: block``: links up to ``range_m`` (m) that cross no rock.

    Value for value the mesh's links under ``link_model: disk`` and ``rock_model: block``
    (:class:`BudgetModel`): the same distances, and each pair's rock tested from its lower index to
    its higher one (the others before the points in :meth:`links_to`), by
    :meth:`~spherex_des.comms.radio.rock_traversal.RockIndex.blocked`, without the budget tables.
    Rock only removes links, so :meth:`LinkCheck.may_allow_many`'s distance bound holds for it too.

    Parameters
    ----------
    range_m : float
        Link range, m.
    cave : CaveMap
        Ground truth.
    """

    def __init__(self, range_m: float, cave: CaveMap) -> None:
        super().__init__(range_m)
        self.cave = cave
        self.rock = blocked_memo(cave)  # the traversal, each segment once (shared with the mesh)

    def __call__(self, positions: npt.NDArray[np.float64]) -> npt.NDArray[np.bool_]:
        return self.full(positions)

    def full(self, positions: npt.NDArray[np.float64]) -> npt.NDArray[np.bool_]:
        """The matrix in full (a pair's rock depends on which end comes first: no memo)."""
        xyz = np.asarray(positions, dtype=float).reshape(-1, 3)
        adj = disk_adjacency(xyz, self.range_m)
        i, j = np.nonzero(np.triu(adj, 1))
        cut = self.rock.blocked(xyz[i, :2], xyz[j, :2])
        adj[i[cut], j[cut]] = False
        adj[j[cut], i[cut]] = False
        return adj

    def rows(self, positions: npt.NDArray[np.float64], rows: npt.ArrayLike) -> npt.NDArray[np.bool_]:
        """Rows ``rows`` of the matrix, value for value."""
        xyz = np.asarray(positions, dtype=float).reshape(-1, 3)
        idx = np.asarray(rows, dtype=np.int64).reshape(-1)
        adj = disk_rows(xyz, idx, self.range_m)
        r, j = np.nonzero(adj)
        lo, hi = np.minimum(idx[r], j), np.maximum(idx[r], j)
        cut = self.rock.blocked(xyz[lo, :2], xyz[hi, :2])
        adj[r[cut], j[cut]] = False
        return adj

    def links_to(self, points: npt.NDArray[np.float64], others: npt.NDArray[np.float64]) -> npt.NDArray[np.bool_]:
        """Links of ``points`` to ``others``, value for value the block of the full matrix (:func:`adjacency_to`)."""
        a = np.asarray(points, dtype=float).reshape(-1, 3)
        b = np.asarray(others, dtype=float).reshape(-1, 3)
        links = super().links_to(a, b)
        r, j = np.nonzero(links)
        cut = self.rock.blocked(b[j, :2], a[r, :2])
        links[r[cut], j[cut]] = False
        return links

    def touches(self, points: npt.NDArray[np.float64], others: npt.NDArray[np.float64], labels: npt.NDArray[np.int64],
                n_comp: int, wanted: npt.NDArray[np.bool_], need_all: bool) -> npt.NDArray[np.bool_]:
        """Which components of ``others`` each of ``points`` links to, testing rock on as few links as it can.

        See :func:`touched_by`; the links are those of :meth:`links_to` (the same distances, the rock of
        each pair from the other node to the point), tested nearest first
        (:func:`~spherex_des.planning.touched_components.touched_components`).
        """
        a = np.asarray(points, dtype=float).reshape(-1, 3)
        b = np.asarray(others, dtype=float).reshape(-1, 3)
        diff = a[:, None, :] - b[None, :, :]
        dist2 = np.einsum("ijk,ijk->ij", diff, diff)
        near: npt.NDArray[np.bool_] = np.sqrt(dist2) <= self.range_m  # the expression of DiskModel.links_to

        def linked(r: npt.NDArray[np.int64], j: npt.NDArray[np.int64]) -> npt.NDArray[np.bool_]:
            clear: npt.NDArray[np.bool_] = ~self.rock.blocked(b[j, :2], a[r, :2])
            return clear

        return touched_components(near, dist2, labels, n_comp, wanted, need_all, linked)


def disk_rock_model(range_m: float, cave: CaveMap) -> DiskRockModel:
    """The disk link model with rock blocking as an adjacency function (see :class:`DiskRockModel`)."""
    return DiskRockModel(range_m, cave)


class BudgetModel:
    """The mesh's link model (budget, rock) as an adjacency function, with row evaluation.

    Parameters
    ----------
    comms : Comms
        The scenario's ``comms`` section.
    cave : CaveMap, optional
        Ground truth for the rock models.
    """

    def __init__(self, comms: Comms, cave: CaveMap | None) -> None:
        self.comms = comms
        self.cave = cave

    def __call__(self, positions: npt.NDArray[np.float64]) -> npt.NDArray[np.bool_]:
        return link_adjacency(positions, self.comms, self.cave)

    def rows(self, positions: npt.NDArray[np.float64], rows: npt.ArrayLike) -> npt.NDArray[np.bool_]:
        """Rows ``rows`` of the matrix, value for value (:func:`~spherex_des.comms.radio.links.link_rows`)."""
        return link_rows(positions, rows, self.comms, self.cave).adjacency

    def links_to(self, points: npt.NDArray[np.float64], others: npt.NDArray[np.float64]) -> npt.NDArray[np.bool_]:
        """Links of ``points`` to ``others``, value for value the block of the full matrix (:func:`adjacency_to`).

        Only those pairs are evaluated (:func:`~spherex_des.comms.radio.links.link_adjacency_to`), with
        the rock of all of them measured in one batch.
        """
        return link_adjacency_to(points, others, self.comms, self.cave)


#: Graphs up to this many nodes are labelled by a plain search (cheaper than building a sparse matrix).
SMALL_GRAPH_NODES = 64
#: Larger graphs with more than this many links per node on average are labelled by a search over the dense
#: matrix (:func:`_dense_components`; building the sparse matrix costs more); sparser ones go to scipy.
DENSE_LINKS_PER_NODE = 16


def _dense_components(adj: npt.NDArray[np.bool_]) -> tuple[int, npt.NDArray[np.int64]]:
    """:func:`_components` by a breadth-first search over the rows of the dense matrix (fast path).

    From the lowest node not labelled yet, each step ORs the rows of the nodes reached last (numpy, O(n) per
    node reached), so a component costs its size times ``n`` and one Python step per hop of its depth; the
    labels are those of :func:`_components` (by each component's lowest node).
    """
    n = len(adj)
    sym = np.asarray(adj, dtype=bool)
    sym = sym | sym.T
    label = np.full(n, -1, dtype=np.int64)
    n_comp = 0
    seed = 0
    while True:
        reached = np.zeros(n, dtype=bool)
        reached[seed] = True
        frontier = np.asarray([seed], dtype=np.int64)
        while frontier.size:
            new = sym[frontier].any(axis=0)
            new &= ~reached
            reached |= new
            frontier = np.flatnonzero(new)
        label[reached] = n_comp
        n_comp += 1
        rest = np.flatnonzero(label[seed:] < 0)
        if not rest.size:
            return n_comp, label
        seed += int(rest[0])


def _components(adj: npt.NDArray[np.bool_]) -> tuple[int, npt.NDArray[np.int64]]:
    """Connected components of an undirected graph: their number and each node's label.

    Labels count from 0 in the order of each component's lowest node, as
    :func:`scipy.sparse.csgraph.connected_components` numbers them (a link in either direction
    counts).  Small graphs are searched in plain Python, larger dense ones over their matrix
    (:func:`_dense_components`), the others go to scipy.
    """
    n = len(adj)
    if n == 0:
        return 0, np.zeros(0, dtype=np.int64)
    if n > SMALL_GRAPH_NODES and int(np.count_nonzero(adj)) > DENSE_LINKS_PER_NODE * n:
        return _dense_components(adj)
    if n > SMALL_GRAPH_NODES:
        from scipy.sparse import csr_matrix  # only large graphs: a run of a few robots never imports scipy
        from scipy.sparse.csgraph import connected_components

        n_comp, labels = connected_components(csr_matrix(adj), directed=False)
        return int(n_comp), np.asarray(labels, dtype=np.int64)
    sym = np.asarray(adj, dtype=bool)
    sym = sym | sym.T
    neighbours: list[list[int]] = [[] for _ in range(n)]
    src, dst = np.nonzero(sym)
    for i, j in zip(src.tolist(), dst.tolist(), strict=True):
        neighbours[i].append(j)
    label = [-1] * n
    n_comp = 0
    for seed in range(n):
        if label[seed] >= 0:
            continue
        label[seed] = n_comp
        stack = [seed]
        while stack:
            for j in neighbours[stack.pop()]:
                if label[j] < 0:
                    label[j] = n_comp
                    stack.append(j)
        n_comp += 1
    return n_comp, np.asarray(label, dtype=np.int64)


class LinkCheck:
    """Which candidate positions of a moving node keep the communication graph together.

    The graph of the fixed nodes is analysed once; :meth:`allows` then tests candidates in
    batches with one call of the link model per batch.

    Parameters
    ----------
    fixed_xyz : ndarray, shape (n, 3)
        Nodes that stay where they are, m.
    current_xyz : ndarray, shape (3,)
        Where the mover stands now, m.
    adjacency : callable
        Link model (positions -> bool matrix).
    anchor : int or None
        Index in ``fixed_xyz`` of the base node (connected mode), or ``None`` (swarm mode).
    heard_xyz : ndarray, shape (n + 1, 3), optional
        Where the links of now are evaluated, the fixed nodes then the mover (m): the nodes' true positions
        when the others are estimates (``planner.position_source: estimated``), since the radios hear which
        links exist whatever the robots believe; the candidates' links are still predicted from
        ``fixed_xyz``.  ``None``: ``fixed_xyz`` and ``current_xyz``.

    Notes
    -----
    Connected mode: every node that has a path to the anchor now (the mover included) must still
    have one with the mover at the candidate; a mover already cut off from the base may go
    anywhere that cuts nobody else off.  Swarm mode: the graph of all nodes must not fall into
    more pieces than it has now.

    With an :class:`OpticalAdjacency` in connected mode, a node with an optical path is linked to the
    anchor directly; a candidate may use the site the mover would lay where it stands.
    """

    def __init__(self, fixed_xyz: npt.NDArray[np.float64], current_xyz: npt.NDArray[np.float64],
                 adjacency: Adjacency, anchor: int | None, heard_xyz: npt.NDArray[np.float64] | None = None) -> None:
        self.fixed = np.asarray(fixed_xyz, dtype=float).reshape(-1, 3)
        self.adjacency = adjacency
        self.anchor = anchor
        self.current = np.asarray(current_xyz, dtype=float).reshape(3)
        self.optical = adjacency.optical if isinstance(adjacency, OpticalAdjacency) and anchor is not None else None
        n = len(self.fixed)
        if heard_xyz is None:
            pts = np.vstack([self.fixed, self.current[None, :]])
        else:
            pts = np.asarray(heard_xyz, dtype=float).reshape(n + 1, 3)
        adj = adjacency(pts)
        if self.optical is not None and anchor is not None:
            linked = self.optical(pts, None)
            linked[anchor] = False
            adj = adj.copy()
            adj[anchor, linked] = adj[linked, anchor] = True
        self.n_comp, labels = _components(adj[:n, :n])
        self.labels = labels
        self.onehot = np.zeros((n, self.n_comp), dtype=np.int64)
        self.onehot[np.arange(n), labels] = 1
        now = (adj[n:, :n].astype(np.int64) @ self.onehot)[0] > 0
        self.pieces_now = self.n_comp - int(now.sum()) + 1
        self.free_to_roam = anchor is not None and not bool(now[labels[anchor]])
        self.must = now
        # the disk model's range, for the distance bound of may_allow_many (None: no bound is used)
        self.disk_range_m: float | None = None
        # (rock only removes links, so the bound holds with DiskRockModel too)
        if isinstance(adjacency, DiskModel) and self.optical is None and n and not self.free_to_roam:
            self.disk_range_m = float(adjacency.range_m)

    def may_allow(self, start_xy: npt.NDArray[np.float64], direction_xy: npt.NDArray[np.float64], z_m: float,
                  lo_m: float, hi_m: float) -> bool:
        """Whether any candidate ``start + d * direction`` (at height ``z_m``) with ``lo_m <= d <= hi_m`` may pass.

        One direction of :meth:`may_allow_many`.
        """
        many = self.may_allow_many(start_xy, np.asarray(direction_xy, dtype=float).reshape(1, 2), z_m, lo_m,
                                   np.asarray([hi_m], dtype=float))
        return bool(many[0])

    def may_allow_many(self, start_xy: npt.NDArray[np.float64], directions_xy: npt.NDArray[np.float64], z_m: float,
                       lo_m: float, hi_m: npt.NDArray[np.float64]) -> npt.NDArray[np.bool_]:
        """For each direction, whether a candidate ``start + d * direction`` with ``lo_m <= d <= hi_m`` may pass.

        ``False`` only when :meth:`allows` rejects every candidate on that stretch (at height ``z_m``):
        with the disk link model a candidate links a fixed node only within ``range_m`` of it, so a
        component none of whose nodes comes within range of the stretch cannot be touched from anywhere
        on it.  In connected mode the move fails when that component is one the mover must keep
        touching; in swarm mode when too few components can be touched to keep the pieces together.
        The bound keeps a margin of a micrometre (and takes the stretch a micrometre longer at its near
        end), far above the rounding of positions and distances, so it never rejects a candidate that
        :meth:`allows` accepts.  With any other link model, with optical links, or when every candidate
        passes anyway, the answer is ``True`` throughout.

        Parameters
        ----------
        start_xy : ndarray, shape (2,)
            Where the stretches start, m.
        directions_xy : ndarray, shape (m, 2)
            Unit direction of each stretch.
        z_m : float
            Height of the candidates, m.
        lo_m : float
            Distance of the nearest candidate along each stretch, m.
        hi_m : ndarray, shape (m,)
            Distance of the farthest candidate along each stretch, m.

        Returns
        -------
        ndarray of bool, shape (m,)
        """
        m = len(directions_xy)
        range_m = self.disk_range_m
        if range_m is None:
            return np.ones(m, dtype=bool)
        fixed = self.fixed
        wx = fixed[None, :, 0] - float(start_xy[0])  # (1, n)
        wy = fixed[None, :, 1] - float(start_xy[1])
        ux, uy = directions_xy[:, 0:1], directions_xy[:, 1:2]  # (m, 1)
        # the point of each stretch nearest to each node, and its squared distance to the node
        t_m = wx * ux + wy * uy  # (m, n)
        np.maximum(t_m, lo_m - 1e-6, out=t_m)
        np.minimum(t_m, np.asarray(hi_m, dtype=float).reshape(m, 1), out=t_m)
        d2 = (t_m * ux - wx) ** 2
        d2 += (t_m * uy - wy) ** 2
        d2 += (z_m - fixed[None, :, 2]) ** 2
        reach = min(range_m, 1e150) + 1e-6  # a range past any distance (1e308) must not overflow its square
        near = d2 <= reach * reach
        touchable = (near.astype(np.int64) @ self.onehot) > 0  # (m, n_comp)
        if self.anchor is None:
            result: npt.NDArray[np.bool_] = touchable.sum(axis=1) >= self.n_comp + 1 - self.pieces_now
            return result
        ok: npt.NDArray[np.bool_] = np.all(touchable[:, self.must], axis=1)
        return ok

    def allows(self, candidates_xyz: npt.NDArray[np.float64]) -> npt.NDArray[np.bool_]:
        """For each candidate ``(m, 3)`` position, whether the move keeps the graph together."""
        n, m = len(self.fixed), len(candidates_xyz)
        if m == 0:
            return np.zeros(0, dtype=bool)
        if n == 0 or self.free_to_roam:
            return np.ones(m, dtype=bool)
        connected = self.anchor is not None
        wanted = self.must if connected else np.ones(self.n_comp, dtype=bool)
        # only whether every component the mover must keep is touched counts in connected mode (an optical
        # path may touch the anchor's component instead, so then every component is answered in full)
        touched = touched_by(self.adjacency, np.asarray(candidates_xyz, dtype=float).reshape(m, 3), self.fixed,
                             self.labels, self.n_comp, wanted, connected and self.optical is None)  # (m, n_comp)
        if self.optical is not None and self.anchor is not None:
            touched[self.optical(candidates_xyz, self.current), self.labels[self.anchor]] = True
        if self.anchor is None:
            result: npt.NDArray[np.bool_] = self.n_comp - touched.sum(axis=1) + 1 <= self.pieces_now
            return result
        ok: npt.NDArray[np.bool_] = (touched | ~self.must[None, :]).all(axis=1)
        return ok


def keeps_links(fixed_xyz: npt.NDArray[np.float64], current_xyz: npt.NDArray[np.float64],
                candidates_xyz: npt.NDArray[np.float64], adjacency: Adjacency,
                anchor: int | None) -> npt.NDArray[np.bool_]:
    """One-shot form of :class:`LinkCheck`: which candidates keep the graph together."""
    return LinkCheck(fixed_xyz, current_xyz, adjacency, anchor).allows(candidates_xyz)


def connected_to_anchor(positions_xyz: npt.NDArray[np.float64], adjacency: Adjacency,
                        anchor: int) -> npt.NDArray[np.bool_]:
    """For each node, whether it has a multi-hop path to node ``anchor``."""
    _, labels = _components(adjacency(positions_xyz))
    result: npt.NDArray[np.bool_] = labels == labels[anchor]
    return result


def component_count(positions_xyz: npt.NDArray[np.float64], adjacency: Adjacency) -> int:
    """Number of connected components of the link graph."""
    return _components(adjacency(positions_xyz))[0]
