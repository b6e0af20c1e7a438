"""The ``--timeline`` choices: which event categories each one shows.

Apart from the printers so that the command line can offer the choices without importing them (a
``--quiet`` run prints no timeline).
"""

from __future__ import annotations

from typing import Final

#: The event categories (:data:`spherex_des.events.Category`), in the timeline's order.
CATEGORIES: Final = ("mission", "hops", "sensing", "comms", "faults", "relays")

#: Which categories each ``--timeline`` choice shows.
FILTERS: Final[dict[str, frozenset[str]]] = {
    "all": frozenset(CATEGORIES),
    "hops": frozenset({"mission", "hops", "faults"}),
    "comms": frozenset({"mission", "comms", "faults"}),
    "faults": frozenset({"mission", "faults"}),
    "relays": frozenset({"mission", "relays", "faults"}),
    "none": frozenset(),
}
