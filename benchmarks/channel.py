"""Channel shares per move: one collision domain against spatial reuse (``channel.reuse``).

A brigade of n robots (50, 200, 1,000) spread over the first kilometre of a straight tube under
``deep_tube``'s link model (a 20 m disk, interference range 35.6 m), every robot sending to the next one
towards Base 0 (n active links: the busiest the band can be), hops one robot at a time.  After every move
the shares are allocated three ways, in alternating order, and the two reuse answers compared:

- ``one``: :func:`~spherex_des.comms.radio.scheduler.allocate_shares` on one domain;
- ``reuse``: the same with ``collision_domain: interference`` as the mesh runs it: the "hears" relation kept
  by :class:`~spherex_des.comms.radio.interference_map.HearingMap` (the mover's row evaluated), the conflict
  matrix from it and :func:`~spherex_des.comms.radio.reuse_matrix.reuse_shares_matrix`;
- ``reference``: the relation rebuilt from :func:`~spherex_des.comms.radio.interference.hearing_matrix`
  (every pair), :func:`~spherex_des.comms.radio.interference.link_conflicts` on its sets and
  :func:`~spherex_des.comms.radio.ofdma.reuse_shares` (the references of the three fast paths).

A round's figures are the milliseconds per move of each; the row gives their medians over the rounds and
the median of ``reference / reuse`` (what the fast paths buy together).
"""

from __future__ import annotations

import time
from collections.abc import Hashable, Sequence
from pathlib import Path

import numpy as np

from benchmarks import Row, case
from benchmarks.rounds import rounds, summarize
from spherex_des import load_scenario
from spherex_des.comms.radio.interference import hearing_matrix, link_conflicts
from spherex_des.comms.radio.interference_map import HearingMap
from spherex_des.comms.radio.scheduler import allocate_shares
from spherex_des.scenario.comms import Comms

SCENARIO = Path(__file__).with_name("scenarios") / "deep_tube.yaml"
#: robots, and the moves timed per round
SIZES = ((50, 200), (200, 100), (1000, 20))
Link = tuple[Hashable, Hashable]


def chain_links(positions: dict[Hashable, tuple[float, float, float]]) -> list[Link]:
    """Every robot to the nearest radio closer to Base 0 (by x), in order of x."""
    order = sorted(positions, key=lambda n: (positions[n][0], str(n)))
    return [(order[i], order[i - 1]) for i in range(1, len(order))]


def one_round(n: int, moves: int, seed: int) -> tuple[float, float, float]:
    """Seconds per move of the three allocations over ``moves`` moves of an ``n``-robot brigade."""
    comms = load_scenario(str(SCENARIO)).comms
    one = comms.model_copy(update={"collision_domain": "one"})
    reuse = comms.model_copy(update={"collision_domain": "interference"})
    rng = np.random.default_rng(seed)
    positions: dict[Hashable, tuple[float, float, float]] = {"base0": (0.0, 0.0, 0.0)}
    for r in range(1, n + 1):
        positions[f"robot{r}"] = (float(rng.uniform(1, 1000)), float(rng.uniform(-4, 4)), 0.0)
    hearing = HearingMap(reuse)
    hearing.update(positions)
    spent = [0.0, 0.0, 0.0]
    for step in range(moves):
        robot = f"robot{int(rng.integers(1, n + 1))}"
        x, _, z = positions[robot]
        positions[robot] = (float(np.clip(x + rng.uniform(-2, 6), 1, 1000)), float(rng.uniform(-4, 4)), z)
        links = chain_links(positions)
        backlog = dict.fromkeys((u for u, _ in links), 1.0)
        got: list[dict[Hashable, float]] = [{}, {}, {}]
        for side in ((0, 1, 2) if step % 2 else (2, 1, 0)):
            t0 = time.perf_counter()
            if side == 0:
                got[0] = allocate_shares(links, backlog, one)
            elif side == 1:
                hearing.update(positions)
                got[1] = allocate_shares(links, backlog, reuse, hearing.conflicts)
            else:
                full = reference(positions, reuse)
                got[2] = allocate_shares(links, backlog, reuse, lambda ls, h=full: link_conflicts(ls, h))
            spent[side] += time.perf_counter() - t0
        if got[1] != got[2]:
            raise AssertionError(f"the incremental relation differs from the reference at move {step} of {n} robots")
    return spent[0] / moves, spent[1] / moves, spent[2] / moves


def reference(positions: dict[Hashable, tuple[float, float, float]], comms: Comms) -> dict[Hashable, set[Hashable]]:
    """The "hears" relation of ``positions`` from every pair (no cave)."""
    nodes: Sequence[Hashable] = list(positions)
    table = hearing_matrix(np.asarray([positions[n] for n in nodes], dtype=float), comms)
    return {n: {nodes[j] for j in np.flatnonzero(table[i]).tolist()} for i, n in enumerate(nodes)}


@case("channel.reuse")
def reuse_case() -> list[Row]:
    """Milliseconds per move of one domain, spatial reuse, and reuse from the full relation."""
    rows: list[Row] = []
    for n, moves in SIZES:
        ones, reuses, refs, gains = [], [], [], []
        for r in range(rounds(3)):
            one, reuse, ref = one_round(n, moves, seed=r)
            ones.append(one * 1e3)
            reuses.append(reuse * 1e3)
            refs.append(ref * 1e3)
            gains.append(ref / reuse)
        rows.append({"robots": n, "moves": moves, "one_ms_per_move_median": float(np.median(ones)),
                     "reuse_ms_per_move_median": float(np.median(reuses)),
                     "reference_ms_per_move_median": float(np.median(refs)),
                     "reuse_over_one_median": float(np.median(reuses)) / float(np.median(ones)),
                     **summarize("reference_over_reuse", gains)})
    return rows
