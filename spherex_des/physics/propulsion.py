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
