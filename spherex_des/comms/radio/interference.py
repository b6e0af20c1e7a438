"""Which radio links interfere with each other: a protocol model of interference (pure, no SimPy).

The protocol model of Gupta and Kumar ("The capacity of wireless networks", IEEE Trans. Inf. Theory
46(2), 2000) says a transmission is received when no other transmitter on the same channel at the same
time is within a guard zone of its receiver.  Here the guard zone is one *interference range* for every
radio, a multiple of the link model's communication range:

``R_I = interference_range_factor x R_c``,

``R_c`` being the longest link of the model without rock (:func:`~spherex_des.comms.radio.links.link_range_m`:
``range_m`` for the disk, the budget's range for ``free_space`` and ``log_distance``).  The default factor,
1.78, is Xu, Gerla and Bae's ("How effective is the IEEE 802.11 RTS/CTS handshake in ad hoc networks?",
IEEE GLOBECOM 2002) interference range of a link at distance ``d``, ``d x SIR_min^(1/n)`` with a 10 dB
SIR threshold and the two-ray ground exponent ``n = 4``; taking ``d = R_c`` (every link at the edge of
its range) makes it the largest it can be for any link.

A radio *hears* another (:func:`hearing_rows`) when they are within ``R_I`` and the straight path between
them is open *as the link model decides for signals*: under ``rock_model: block`` a path that crosses rock
(the exact traversal the links use) carries no interference; under ``attenuate`` the budget models add the
rock's loss to the path loss and the path is open while it stays within the loss at ``R_I`` (the disk model
ignores rock loss for links, and so it does here); ``none`` ignores rock.  The relation is symmetric.

Two active links *conflict* (:func:`link_conflicts`) when a transmitter of one hears the receiver or the
transmitter of the other; links that share a radio always conflict (a radio hears itself).  Conflicting
links may not use the same resource unit at the same time; links that do not conflict may
(:func:`~spherex_des.comms.radio.scheduler.allocate_shares` with ``collision_domain: interference``).
Not modelled: the acknowledgements a receiver sends back (short frames), and the sum of many weak
interferers (the physical model); the tunnel link model has no finite range and is refused with this model.
"""

from __future__ import annotations

from collections.abc import Hashable, Mapping, Sequence
from collections.abc import Set as AbstractSet

import numpy as np
import numpy.typing as npt

from spherex_des.cave.grid import CaveMap
from spherex_des.comms.radio import budget
from spherex_des.comms.radio.links import link_range_m
from spherex_des.comms.radio.rock_memo import blocked_memo
from spherex_des.comms.radio.rock_traversal import rock_index
from spherex_des.scenario.comms import Comms

Node = Hashable
Link = tuple[Node, Node]
BoolMatrix = npt.NDArray[np.bool_]

__all__ = ["conflict_matrix", "hearing_matrix", "hearing_rows", "interference_range_m", "link_conflicts"]


def interference_range_m(config: Comms) -> float:
    """The interference range ``R_I = interference_range_factor x R_c``, m (see the module docstring).

    Raises
    ------
    ValueError
        For a link model without a finite range (``tunnel``).
    """
    reach_m = link_range_m(config)
    if not np.isfinite(reach_m):
        raise ValueError(f"comms.collision_domain: interference needs a link model with a finite range "
                         f"(link_model {config.link_model!r} has none)")
    return float(config.interference_range_factor * reach_m)


def _path_loss_db(distance_m: npt.ArrayLike, config: Comms) -> npt.NDArray[np.float64]:
    """Path loss of the budget models at ``distance_m`` (m), dB (free space below 1 mm, as the links)."""
    safe = np.maximum(np.asarray(distance_m, dtype=float), 1e-3)
    if config.link_model == "log_distance":
        return np.asarray(budget.log_distance_loss_db(safe, config.frequency_hz, config.path_loss_exponent,
                                                      config.reference_distance_m), dtype=float)
    return np.asarray(budget.fspl_db(safe, config.frequency_hz), dtype=float)


def hearing_rows(positions_xyz: npt.ArrayLike, rows: npt.ArrayLike, config: Comms,
                 cave: CaveMap | None = None) -> BoolMatrix:
    """Whether radio ``rows[r]`` hears radio ``j`` (shape ``(len(rows), n)``; a radio hears itself).

    Parameters
    ----------
    positions_xyz : array_like, shape (n, 3)
        Radio positions, m.
    rows : array_like of int
        Indices of the radios whose rows are wanted.
    config : Comms
        ``interference_range_factor``, the link model and the rock model.
    cave : CaveMap, optional
        Ground truth for the rock model (without it rock is ignored).
    """
    xyz = np.asarray(positions_xyz, dtype=float).reshape(-1, 3)
    idx = np.asarray(rows, dtype=np.int64).reshape(-1)
    reach_m = interference_range_m(config)
    diff = xyz[idx][:, None, :] - xyz[None, :, :]
    dist = np.sqrt(np.einsum("ijk,ijk->ij", diff, diff))
    hears: BoolMatrix = dist <= reach_m
    if cave is None or config.rock_model == "none" or (config.rock_model == "attenuate"
                                                      and config.link_model == "disk"):
        return hears
    r_idx, j_idx = np.nonzero(hears & (dist > 0.0))
    if len(r_idx) == 0:
        return hears
    a_xy, b_xy = xyz[idx[r_idx], :2], xyz[j_idx, :2]
    if config.rock_model == "block":
        cut = blocked_memo(cave).blocked(a_xy, b_xy)
    else:
        rock_m = rock_index(cave).lengths_m(a_xy, b_xy)
        loss = _path_loss_db(dist[r_idx, j_idx], config) + config.rock_loss_db_per_m * rock_m
        cut = loss > _path_loss_db(reach_m, config)
    hears[r_idx[cut], j_idx[cut]] = False
    return hears


def hearing_matrix(positions_xyz: npt.ArrayLike, config: Comms, cave: CaveMap | None = None) -> BoolMatrix:
    """Every pair of :func:`hearing_rows` (``(n, n)``, symmetric): the reference of the incremental map."""
    xyz = np.asarray(positions_xyz, dtype=float).reshape(-1, 3)
    return hearing_rows(xyz, np.arange(xyz.shape[0]), config, cave)


def link_conflicts(links: Sequence[Link], hears: Mapping[Node, AbstractSet[Node]],
                   receivers: Sequence[Node] | None = None) -> list[list[int]]:
    """The conflict graph of ``links``: for each link, the indices of the links it conflicts with (ascending).

    Link ``i`` (transmitter ``u_i``, receiver ``r_i``) and link ``j`` conflict when ``u_i`` hears ``r_j`` or
    ``u_j``, or ``u_j`` hears ``r_i``.

    Parameters
    ----------
    links : sequence of (transmitter, next hop)
        The active links.
    hears : mapping
        The radios each radio hears, itself included (symmetric).  A radio missing from it (no known
        position) is taken to hear every radio: its links conflict with all the others.
    receivers : sequence of Node, optional
        The radio that really receives each link (a relay base a link to the merged destination goes
        ``via``); the next hop by default.
    """
    n = len(links)
    rx = [v for _, v in links] if receivers is None else list(receivers)
    tx_at: dict[Node, list[int]] = {}
    rx_at: dict[Node, list[int]] = {}
    for i, (u, _) in enumerate(links):
        tx_at.setdefault(u, []).append(i)
        rx_at.setdefault(rx[i], []).append(i)
    everyone = set(range(n))
    unknown = {i for i, (u, _) in enumerate(links) if u not in hears or rx[i] not in hears}
    out: list[list[int]] = []
    for i, (u, _) in enumerate(links):
        if i in unknown:
            out.append(sorted(everyone - {i}))
            continue
        mine: set[int] = set(unknown)
        for x in hears[u]:
            mine.update(tx_at.get(x, ()))
            mine.update(rx_at.get(x, ()))
        for x in hears[rx[i]]:
            mine.update(tx_at.get(x, ()))
        mine.discard(i)
        out.append(sorted(mine))
    return out


def conflict_matrix(tx: Sequence[int], rx: Sequence[int], hears: BoolMatrix) -> BoolMatrix:
    """:func:`link_conflicts` as a symmetric ``(L, L)`` matrix, from the relation as a matrix (fast path).

    Parameters
    ----------
    tx, rx : sequence of int
        Row of each link's transmitter and receiver in ``hears``; -1 for a radio with no known position
        (its links conflict with every other).
    hears : ndarray of bool, shape (m, m)
        Whether radio ``a`` hears radio ``b`` (symmetric, ``True`` on the diagonal of live radios).
    """
    t = np.asarray(tx, dtype=np.int64)
    r = np.asarray(rx, dtype=np.int64)
    n = len(t)
    unknown = (t < 0) | (r < 0)
    t_safe, r_safe = np.where(t < 0, 0, t), np.where(r < 0, 0, r)
    from_tx = hears[t_safe]
    out: BoolMatrix = from_tx[:, t_safe] | from_tx[:, r_safe] | hears[r_safe][:, t_safe]
    out[unknown, :] = True
    out[:, unknown] = True
    out[np.arange(n), np.arange(n)] = False
    return out
