"""``relays``: mirror relays laid by the robots."""

from __future__ import annotations

from spherex_des.scenario.base import StrictModel, field


class Relays(StrictModel):
    """Mirror trail (the mirror model is not active yet; these keys reserve the section)."""

    enabled: bool = field(False, "Lay mirrors along the tube")
    mirrors_per_robot: int = field(0, "Mirrors each robot carries in its payload bay", ge=0, le=1000)
