"""Routes after each move: the full Dijkstra against the dynamic update (``routing.incremental``).

A brigade of n robots (10, 50, 200, 1,000) spread over the first 40 m of a tube, under ``deep_tube``'s link
model (a 20 m disk, so the graph is nearly complete, as at the front of that scenario), hops one robot at a
time; after every move the mesh's graph comes from :class:`~spherex_des.comms.radio.radio_graph.RadioGraph`
(not timed) and both :func:`~spherex_des.comms.radio.routing.next_hops` and
:class:`~spherex_des.comms.radio.incremental_routes.IncrementalRoutes` route it to Base 0, in alternating
order, their answers compared; the update is given the radios that moved, as the mesh gives them
(:meth:`~spherex_des.comms.radio.radio_graph.RadioGraph.touched_since`).  A round's figure is the full time
over the incremental time of its moves; the row gives the median and spread of the rounds, and the share of
moves the update answered itself.
"""

from __future__ import annotations

import time
from collections.abc import Hashable
from pathlib import Path

import numpy as np

from benchmarks import Row, case
from benchmarks.rounds import rounds, summarize
from spherex_des import load_scenario
from spherex_des.comms.radio.incremental_routes import IncrementalRoutes
from spherex_des.comms.radio.radio_graph import RadioGraph
from spherex_des.comms.radio.routing import next_hops

SCENARIO = Path(__file__).with_name("scenarios") / "deep_tube.yaml"
#: robots, and the moves timed per round
SIZES = ((10, 400), (50, 200), (200, 60), (1000, 8))


def one_round(n: int, moves: int, seed: int) -> tuple[float, float, int]:
    """Full and incremental seconds over ``moves`` moves of an ``n``-robot brigade, and the updates made."""
    comms = load_scenario(str(SCENARIO)).comms
    radio = RadioGraph(comms, None, (("base0", "base1"),))
    rng = np.random.default_rng(seed)
    positions: dict[Hashable, tuple[float, float, float]] = {"base0": (0.0, 0.0, 30.0), "base1": (0.0, 0.0, 0.0)}
    for r in range(1, n + 1):
        positions[f"robot{r}"] = (float(rng.uniform(1, 40)), float(rng.uniform(-4, 4)), 0.0)
    router = IncrementalRoutes()
    radio.update(positions)
    router.next_hops(radio.graph(), "base0", comms.routing_weight)
    version = radio.version
    full = incremental = 0.0
    for step in range(moves):
        robot = f"robot{int(rng.integers(1, n + 1))}"
        x, _, z = positions[robot]
        positions[robot] = (float(np.clip(x + rng.uniform(-2, 6), 1, 40)), float(rng.uniform(-4, 4)), z)
        radio.update(positions)
        graph = radio.graph()
        touched = radio.touched_since(version)
        version = radio.version
        for side in ((0, 1) if step % 2 else (1, 0)):
            t0 = time.perf_counter()
            got = router.next_hops(graph, "base0", comms.routing_weight, touched) if side else next_hops(
                graph, "base0", comms.routing_weight)
            spent = time.perf_counter() - t0
            if side:
                incremental += spent
                mine = got
            else:
                full += spent
                want = got
        if list(mine[0].items()) != list(want[0].items()) or list(mine[1].items()) != list(want[1].items()):
            raise AssertionError(f"the update differs from Dijkstra at move {step} of {n} robots")
    return full, incremental, router.incremental_runs


@case("routing.incremental")
def incremental() -> list[Row]:
    """The full Dijkstra over the dynamic update per move, at 10, 50, 200 and 1,000 robots."""
    rows: list[Row] = []
    for n, moves in SIZES:
        ratios, fulls, incs, updated = [], [], [], 0
        for r in range(rounds(3)):
            full, inc, runs = one_round(n, moves, seed=r)
            ratios.append(full / inc)
            fulls.append(full / moves * 1e3)
            incs.append(inc / moves * 1e3)
            updated += runs
        rows.append({"robots": n, "moves": moves, **summarize("full_over_incremental", ratios),
                     "full_ms_per_move_median": float(np.median(fulls)),
                     "incremental_ms_per_move_median": float(np.median(incs)),
                     "updated_share": updated / (moves * len(ratios))})
    return rows
