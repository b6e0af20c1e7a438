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
  neighbourhood of any link of its own closed neighbourhood (:func:`reuse_shares`).  Those shares are
  always feasible: taken in order, each link finds its whole share among the units and times its
  conflicting predecessors left free (:func:`first_fit`, the witness).  Where every link conflicts with
  every other (a small cave) they are the one-domain split exactly.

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

from spherex_des.comms.radio.routing import is_optical
from spherex_des.scenario.comms import Comms

Node = Hashable
Link = tuple[Node, Node]
#: ``conflicts(links)``: for each of ``links``, the indices of the links it conflicts with
Conflicts = Callable[[Sequence[Link]], Sequence[Sequence[int]]]
#: Band-time a link may be short of its share in :func:`first_fit` (float rounding of the pieces)
FIT_TOLERANCE = 1e-12


def largest_remainder(weights: Sequence[float], units: int) -> list[int]:
    """Split ``units`` integer units in proportion to ``weights``, at least one each.

    Requires ``len(weights) <= units``.  Ties in the remainders go to the earlier entry.
    """
    n = len(weights)
    if n == 0:
        return []
    if n > units:
        raise ValueError(f"{n} links cannot each get one of {units} units")
    spare = units - n
    total = float(sum(weights))
    ideal = [spare * (w / total if total > 0 else 1.0 / n) for w in weights]
    base = [int(x) for x in ideal]
    left = spare - sum(base)
    order = sorted(range(n), key=lambda i: (-(ideal[i] - base[i]), i))
    for i in order[:left]:
        base[i] += 1
    return [1 + b for b in base]


def one_domain_shares(weights: Sequence[float], units: int) -> list[float]:
    """The ``ofdma`` split of one collision domain: each link's share (0..1] of the band.

    With at most ``units`` links, whole units by :func:`largest_remainder` (at least one each); with more,
    the units time-shared in proportion to ``weights``.
    """
    if len(weights) <= units:
        return [ru / units for ru in largest_remainder(weights, units)]
    total = sum(weights)
    return [w / total for w in weights]


def reuse_shares(weights: Sequence[float], neighbours: Sequence[Sequence[int]], units: int) -> list[float]:
    """Shares (0..1] of the band with spatial reuse: the smallest one-domain share over the neighbourhoods.

    ``N[i]`` is link ``i`` with the links it conflicts with (``neighbours[i]``, in ascending order of
    index); ``s_H(i)`` is ``i``'s entry of :func:`one_domain_shares` of the links of ``H`` in that order.
    Link ``i`` gets ``t_i = min over j in N[i] of s_N[j](i)``.

    Feasibility: the conflicting links before ``i`` in any order hold at most
    ``sum over j in N(i) of t_j <= sum over j in N(i) of s_N[i](j) = 1 - s_N[i](i) <= 1 - t_i`` of the band
    (each ``t_j`` is at most its share in ``N[i]``, since ``i`` is in ``N[j]``, and the shares of one domain
    sum to the whole band), so each link finds its whole share free (:func:`first_fit`).  When every link
    conflicts with every other each ``N[j]`` is all of them and ``t`` is the one-domain split exactly.

    Parameters
    ----------
    weights : sequence of float
        Weight of each link (positive).
    neighbours : sequence of sequences of int
        For each link, the links it conflicts with (a symmetric relation, no self-loops).
    units : int
        Resource units of the band.
    """
    n = len(weights)
    hoods = [sorted({i, *neighbours[i]}) for i in range(n)]
    equal = all(w == weights[0] for w in weights)
    memo: dict[int, list[float]] = {}
    best = [1.0] * n
    for hood in hoods:
        if equal:
            split = memo.get(len(hood))
            if split is None:
                split = memo[len(hood)] = one_domain_shares([weights[0]] * len(hood), units)
        else:
            split = one_domain_shares([weights[j] for j in hood], units)
        for j, share in zip(hood, split, strict=True):
            if share < best[j]:
                best[j] = share
    return best


def first_fit(shares: Sequence[float], neighbours: Sequence[Sequence[int]],
              tolerance: float = FIT_TOLERANCE) -> list[list[tuple[float, float]]]:
    """A schedule of the band that gives each link its share, no two conflicting links at once (the witness).

    The band over a frame is the interval ``[0, 1)`` (the units side by side, each a slice of time-frequency);
    in order, each link takes the lowest pieces of it that no conflicting link before it holds, until it has
    its share.

    Returns
    -------
    list of lists of (start, end)
        The pieces of each link, disjoint from those of every link it conflicts with.

    Raises
    ------
    ValueError
        When a link cannot find its share free (more than ``tolerance`` short): the shares are not feasible
        in this order.
    """
    pieces: list[list[tuple[float, float]]] = []
    for i, want in enumerate(shares):
        busy = sorted(p for j in neighbours[i] if j < i for p in pieces[j])
        mine: list[tuple[float, float]] = []
        at, left = 0.0, want
        for start, end in [*busy, (1.0, 1.0)]:
            if left <= 0.0:
                break
            stop = min(at + left, start)
            if stop > at:
                mine.append((at, stop))
                left -= stop - at
            at = max(at, end)
        if left > tolerance:
            raise ValueError(f"link {i} finds {want - left} of its share {want} free")
        pieces.append(mine)
    return pieces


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
            shares = reuse_shares(weights, conflicts(links), units)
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
