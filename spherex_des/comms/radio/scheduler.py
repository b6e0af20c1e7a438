"""Channel access: which share of its link's full-band rate each active transmitter gets (pure).

Two channel models:

* ``ofdma`` -- every active link is in one collision domain (cave distances are far below the
  radio range) and the band's ``resource_units`` are split among them, one unit each and the rest
  by the largest-remainder method on the weights (equal, or the bits each has queued).  With more
  active links than units the units are time-shared in proportion to the weights.  Shares are
  disjoint, so no node ever transmits and receives on the same unit.  This is ``collision_domain: one``.
  With ``collision_domain: interference`` only links that conflict
  (:func:`~spherex_des.comms.radio.interference.link_conflicts`) must keep off each other's units, and
  each link gets the smallest of the shares it would get in the one-domain split of the closed conflict
  neighbourhood of any link of its own closed neighbourhood (:func:`~spherex_des.comms.radio.ofdma.reuse_shares`;
  the mesh uses the same on a conflict matrix, :mod:`~spherex_des.comms.radio.reuse_matrix`).  Those shares are
  always feasible: taken in order, each link finds its whole share among the units and times its
  conflicting predecessors left free (:func:`~spherex_des.comms.radio.ofdma.first_fit`, the witness).
  Where every link conflicts with every other (a small cave) they are the one-domain split exactly.

Three schedulers decide which links hold a share and with what weight:

* ``work_conserving`` (the default) -- only a link whose sender has bits queued holds units, and all
  of them are dealt equally among those links (integer units, largest remainder): a link with nothing
  to send leaves its units to the links that have data, so the band is never idle while some link
  has data.  A relay between two packets of a message holds no units.
* ``equal`` -- every link at whose sender a message is *present* (its first packet has arrived, its
  last has not left) holds an equal share, whether or not it has a packet to send (the units of a
  relay waiting for its next packet stay idle).
* ``backlog`` -- as ``equal``, in proportion to the bits each sender has queued (at least 1).
* ``per_link`` -- every link has a full-band channel of its own (perfect reuse, the paper's
  Fig. 4 assumption).  A half-duplex node splits its airtime among all its active links (in and
  out); a full-duplex node splits it among its outgoing links and, separately, its incoming ones.
  A link gets the smallest of the shares its two ends can give it.

Optical links along the mirror trail (next hop an :class:`~spherex_des.comms.radio.routing.OpticalHop`) are a
medium of their own: they take no resource units or airtime from the radio links, and the radio links
are shared as if they were not there.  The trail is one optical path into one receiver at Base 0, so
concurrent optical senders time-share it equally (a lone optical sender gets its full rate, share 1).
"""

from __future__ import annotations

from collections.abc import Callable, Hashable, Mapping, Sequence

import numpy as np
import numpy.typing as npt

from spherex_des.comms.radio.ofdma import FIT_TOLERANCE, first_fit, largest_remainder, one_domain_shares, reuse_shares
from spherex_des.comms.radio.reuse_matrix import reuse_shares_matrix
from spherex_des.comms.radio.routing import is_optical
from spherex_des.scenario.comms import Comms

Node = Hashable
Link = tuple[Node, Node]
#: ``conflicts(links)``: which of ``links`` conflict, as a symmetric boolean matrix (fast path) or, for each
#: link, the indices of the links it conflicts with (the reference)
Conflicts = Callable[[Sequence[Link]], "npt.NDArray[np.bool_] | Sequence[Sequence[int]]"]

__all__ = ["FIT_TOLERANCE", "Conflicts", "allocate_shares", "first_fit", "largest_remainder", "one_domain_shares",
           "reuse_shares", "with_data"]


def with_data(links: Sequence[Link], backlog_bits: Mapping[Node, float]) -> list[Link]:
    """The links whose sender has bits queued (``backlog_bits[sender] > 0``, bit), in the given order."""
    return [(u, v) for u, v in links if float(backlog_bits.get(u, 0.0)) > 0.0]


def allocate_shares(links: Sequence[Link], backlog_bits: Mapping[Node, float], config: Comms,
                    conflicts: Conflicts | None = None) -> dict[Node, float]:
    """Share (0..1] of the full-band rate for the transmitter of each active link.

    Parameters
    ----------
    links : sequence of (sender, receiver)
        The active links, one per transmitting node, in a deterministic order; a receiver that is an
        :class:`~spherex_des.comms.radio.routing.OpticalHop` marks an optical link.
    backlog_bits : mapping
        Bits queued at each sender, bit (the ``backlog`` scheduler's weights; with ``work_conserving`` a
        sender with no bits, or missing, gets no share and is left out of the result).
    config : Comms
        ``channel``, ``scheduler``, ``resource_units``, ``half_duplex``.
    conflicts : callable, optional
        ``conflicts(radio links)``: which of the radio links conflict (``collision_domain: interference``,
        :func:`~spherex_des.comms.radio.interference.link_conflicts`); ``None``: one collision domain.  Only
        the ``ofdma`` channel uses it.

    Returns
    -------
    dict
        Share of each sender that holds one, in (0, 1].
    """
    if config.scheduler == "work_conserving":
        links = with_data(links, backlog_bits)
    if not links:
        return {}
    optical = [u for u, v in links if is_optical(v)]
    if optical:
        radio = [(u, v) for u, v in links if not is_optical(v)]
        radio_shares = allocate_shares(radio, backlog_bits, config, conflicts)
        return {u: 1.0 / len(optical) if is_optical(v) else radio_shares[u] for u, v in links}
    if config.scheduler == "backlog":
        weights = [max(float(backlog_bits.get(u, 0.0)), 1.0) for u, _ in links]
    else:
        weights = [1.0] * len(links)
    if config.channel == "ofdma":
        units = config.resource_units
        if conflicts is None:
            shares = one_domain_shares(weights, units)
        else:
            found = conflicts(links)
            shares = (reuse_shares_matrix(weights, found, units) if isinstance(found, np.ndarray)
                      else reuse_shares(weights, found, units))
        return {u: share for (u, _), share in zip(links, shares, strict=True)}
    groups: dict[tuple[str, Node], float] = {}
    keys: list[list[tuple[str, Node]]] = []
    for (u, v), w in zip(links, weights, strict=True):
        mine = [("node", u), ("node", v)] if config.half_duplex else [("out", u), ("in", v)]
        keys.append(mine)
        for k in mine:
            groups[k] = groups.get(k, 0.0) + w
    return {u: min(w / groups[k] for k in mine)
            for (u, _), w, mine in zip(links, weights, keys, strict=True)}
