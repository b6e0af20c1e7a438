"""Power down the relay-base cable: a resistive copper pair fed from the surface (pure maths, no simpy).

``relays.bases.power: cable``.  The cable from Base 1 to the newest relay base is a copper pair beside the
fibre.  Base 1 feeds it at ``V`` (surface power at the skylight); the pair's loop resistance over a cable of
length ``L`` is ``R = 2 r L`` (``r`` the resistance of one conductor per metre).  Drawing a current ``I``
delivers, at the far end,

``P(I) = V I - I^2 R``,

which is largest at ``I = V / (2 R)``: ``P_max = V^2 / (4 R)`` (half the power then heats the line).  The
conductor's current rating ``I_max`` caps ``I``, so the line delivers ``P(min(I_max, V / (2 R)))``.  Every
relay base on the line draws its own electronics' load; what is left is the charger's, at the newest base
(:func:`charger_power_w`).  That is conservative: every base's load is counted as if it were at the far end,
where the line loses the most.

A robot on the charger has its loads (the survival draw) carried by the base and its pack charged with what
is left, so a rechargeable pack fills in the closed form :func:`charge_time_s`.
"""

from __future__ import annotations

import math

__all__ = ["charge_time_s", "charger_power_w", "delivered_power_w", "line_current_a", "line_power_w",
           "loop_resistance_ohm", "robot_charge_power_w"]


def loop_resistance_ohm(length_m: float, ohm_per_m: float) -> float:
    """Loop resistance of a pair ``length_m`` long (out and back), ``2 r L``, ohm."""
    return 2.0 * ohm_per_m * length_m


def delivered_power_w(feed_v: float, current_a: float, loop_ohm: float) -> float:
    """Power delivered at the far end of the line at ``current_a``: ``V I - I^2 R``, W."""
    return feed_v * current_a - current_a * current_a * loop_ohm


def line_current_a(feed_v: float, loop_ohm: float, max_current_a: float) -> float:
    """The current that delivers the most power: ``V / (2 R)``, at most ``max_current_a``, A."""
    if loop_ohm <= 0.0:
        return max_current_a
    return min(max_current_a, feed_v / (2.0 * loop_ohm))


def line_power_w(feed_v: float, length_m: float, ohm_per_m: float, max_current_a: float) -> float:
    """Most power the line delivers at ``length_m``: ``P(min(I_max, V / 2R))``, at most ``V^2 / 4R``, W."""
    loop = loop_resistance_ohm(length_m, ohm_per_m)
    return delivered_power_w(feed_v, line_current_a(feed_v, loop, max_current_a), loop)


def charger_power_w(feed_v: float, length_m: float, ohm_per_m: float, max_current_a: float, bases: int,
                    base_load_w: float) -> float:
    """Power left for the newest base's charger: the line's power less ``bases`` times ``base_load_w``, W (>= 0).

    Parameters
    ----------
    feed_v : float
        Feed voltage at Base 1, V.
    length_m : float
        Cable length from Base 1 to the newest base, m.
    ohm_per_m : float
        Resistance of one conductor, ohm/m.
    max_current_a : float
        Current rating of the conductors, A.
    bases : int
        Relay bases on the line (each draws ``base_load_w``).
    base_load_w : float
        Each base's own electronics, W.
    """
    return max(0.0, line_power_w(feed_v, length_m, ohm_per_m, max_current_a) - bases * base_load_w)


def robot_charge_power_w(charger_w: float, slots: int, charge_power_w: float) -> float:
    """Power each robot on a charger gets: the charger's power over its ``slots``, at most ``charge_power_w``, W."""
    return min(charge_power_w, charger_w / slots)


def charge_time_s(level_wh: float, capacity_wh: float, power_w: float, load_w: float) -> float:
    """Time to fill a pack from ``level_wh`` to ``capacity_wh`` on ``power_w`` with ``load_w`` carried, s.

    The base carries the robot's loads (``load_w``); the pack takes the rest, ``power_w - load_w``:
    ``t = 3600 (C - E) / (P - P_load)``.  ``inf`` when nothing is left for the pack; 0 when full.
    """
    room = capacity_wh - level_wh
    if room <= 0.0:
        return 0.0
    net = power_w - load_w
    if net <= 0.0:
        return math.inf
    return 3600.0 * room / net
