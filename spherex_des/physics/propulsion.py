"""Propellant use from the rocket equation."""

from __future__ import annotations

import math

from spherex_des.units import G0_MPS2


def propellant_for_delta_v(wet_mass_kg: float, delta_v_mps: float, isp_s: float) -> float:
    """Propellant burned by one impulse of ``delta_v_mps`` starting at ``wet_mass_kg``.

    ``m_p = m0 * (1 - exp(-dv / (Isp g0)))`` (Tsiolkovsky).

    Parameters
    ----------
    wet_mass_kg : float
        Mass before the burn, kg.
    delta_v_mps : float
        Velocity change, m/s.
    isp_s : float
        Specific impulse, s.
    """
    return wet_mass_kg * (1.0 - math.exp(-delta_v_mps / (isp_s * G0_MPS2)))


def propellant_for_impulses(wet_mass_kg: float, impulses_mps: tuple[float, ...], isp_s: float) -> float:
    """Propellant for a sequence of impulses, each burned at the mass the previous left, kg."""
    mass = wet_mass_kg
    for dv in impulses_mps:
        mass -= propellant_for_delta_v(mass, dv, isp_s)
    return wet_mass_kg - mass


def delta_v_available_mps(wet_mass_kg: float, propellant_kg: float, isp_s: float,
                          reserve_kg: float = 0.0) -> float:
    """Delta-v of burning the propellant down to the reserve: ``Isp g0 ln(m0 / (m0 - mp + reserve))``, m/s."""
    usable = max(0.0, propellant_kg - reserve_kg)
    return isp_s * G0_MPS2 * math.log(wet_mass_kg / (wet_mass_kg - usable))


def max_equal_hops_closed_form(wet_mass_kg: float, propellant_kg: float, isp_s: float,
                               delta_v_per_hop_mps: float, reserve_kg: float = 0.0) -> float:
    """Number of equal hops the propellant allows, as a real number (floor it for whole hops).

    The rocket equation compounds, so equal hops share the total delta-v evenly:
    ``N = Isp g0 ln(m0 / m_end) / dv_hop``.
    """
    return delta_v_available_mps(wet_mass_kg, propellant_kg, isp_s, reserve_kg) / delta_v_per_hop_mps


def fly_equal_hops(wet_mass_kg: float, propellant_kg: float, isp_s: float,
                   impulses_mps: tuple[float, ...], reserve_kg: float = 0.0,
                   limit: int = 10_000_000) -> tuple[int, float]:
    """Fly identical hops impulse by impulse at the current mass until the next would break the reserve.

    Returns
    -------
    hops : int
        Whole hops flown.
    propellant_left_kg : float
        Propellant remaining, kg (never below ``reserve_kg``).
    """
    mass, left, hops = wet_mass_kg, propellant_kg, 0
    while hops < limit:
        burn = propellant_for_impulses(mass, impulses_mps, isp_s)
        if burn <= 0.0 or left - burn < reserve_kg:
            break
        mass -= burn
        left -= burn
        hops += 1
    return hops, left


def hover_mass_flow_kgps(mass_kg: float, g_mps2: float, isp_s: float) -> float:
    """Propellant flow that holds ``mass_kg`` against gravity: ``m g / (Isp g0)``, kg/s."""
    return mass_kg * g_mps2 / (isp_s * G0_MPS2)


def hover_propellant_kg(mass_kg: float, g_mps2: float, isp_s: float, duration_s: float) -> float:
    """Propellant to hover for ``duration_s`` as the mass falls: ``m0 (1 - exp(-g t / (Isp g0)))``, kg.

    Integrating ``dm/dt = -m g / (Isp g0)``; for short hovers this is ``hover_mass_flow * t``.
    """
    return propellant_for_delta_v(mass_kg, g_mps2 * duration_s, isp_s)


def hover_duration_s(mass_kg: float, g_mps2: float, isp_s: float, propellant_kg: float) -> float:
    """Longest hover the propellant allows, s (inverse of :func:`hover_propellant_kg`)."""
    return isp_s * G0_MPS2 / g_mps2 * math.log(mass_kg / (mass_kg - propellant_kg))


def flight_propellant_kg(mass_kg: float, g_mps2: float, isp_s: float, distance_m: float,
                         speed_mps: float) -> tuple[float, float]:
    """A short powered flight: accelerate to ``speed_mps``, hover across ``distance_m``, stop.

    Returns
    -------
    propellant_kg : float
        Burned, kg (two lateral impulses of ``speed_mps`` plus the hover, at the falling mass).
    duration_s : float
        Time aloft, s.
    """
    duration = distance_m / speed_mps
    after_start = mass_kg - propellant_for_delta_v(mass_kg, speed_mps, isp_s)
    after_hover = after_start - hover_propellant_kg(after_start, g_mps2, isp_s, duration)
    after_stop = after_hover - propellant_for_delta_v(after_hover, speed_mps, isp_s)
    return mass_kg - after_stop, duration
