"""Beam budget along a chain of flat mirrors.

The beam is modelled as a disc of uniform irradiance that widens linearly with distance:

- it leaves a node (the entrance mirror, a relay mirror) with power ``W`` (W), radius ``r`` (m) and
  half-angle ``psi`` (rad); after a path of length ``d`` its radius is ``R = r + psi * d``;
- the node aims at the next one with a pointing error ``eps`` (rad), so the beam centre misses the next
  mirror's centre by ``delta = d * eps``;
- the next mirror catches the part of the disc that falls on its aperture.  A mirror of area ``A``
  turning the beam by ``beta`` meets it at incidence ``i = (pi - beta) / 2`` and presents the projected
  area ``A cos i``; it is treated as the disc of equal area, radius ``a = sqrt(A cos i / pi)``.  The
  captured fraction is the circle-circle overlap ``O(R, a, delta) / (pi R^2)``;
- the reflected beam carries ``rho * (1 - dust)`` of the captured power, keeps the half-angle (a flat
  mirror does not focus) and is truncated to the mirror's aperture: its radius is ``min(R, a)``.

Close to a mirror (``psi d << a``, small offset) the whole beam is caught; far away
(``psi d >> a``) the caught fraction is ``(a / (psi d))^2``: the 1/r^2 fall-off.

A *focusing* (concave) mirror is the ideal alternative: it images the angular spread of the light it
catches onto the next mirror.  Light arriving with half-angle ``psi`` leaves a focusing mirror of illuminated
radius ``r`` and, over ``d``, forms a spot of radius ``psi * d`` that arrives with half-angle ``r / d``
(the product radius x angle, the beam's etendue, is kept).  After the first focusing mirror a chain of equal
legs passes the whole beam on, losing only ``rho (1 - dust)`` per bounce.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.float64]


def circle_overlap_area_m2(r1_m: float, r2_m: float, offset_m: float) -> float:
    """Area common to two discs of radii ``r1_m`` and ``r2_m`` whose centres are ``offset_m`` apart, m^2.

    Closed form (the lens of two intersecting circles); full containment and separation are the limits.
    """
    r1, r2, d = float(r1_m), float(r2_m), abs(float(offset_m))
    if r1 <= 0.0 or r2 <= 0.0:
        return 0.0
    if d >= r1 + r2:
        return 0.0
    small, large = min(r1, r2), max(r1, r2)
    if d <= large - small:
        return math.pi * small * small
    c1 = (d * d + r1 * r1 - r2 * r2) / (2.0 * d * r1)
    c2 = (d * d + r2 * r2 - r1 * r1) / (2.0 * d * r2)
    a1 = r1 * r1 * math.acos(max(-1.0, min(1.0, c1)))
    a2 = r2 * r2 * math.acos(max(-1.0, min(1.0, c2)))
    k = (-d + r1 + r2) * (d + r1 - r2) * (d - r1 + r2) * (d + r1 + r2)
    return a1 + a2 - 0.5 * math.sqrt(max(0.0, k))


def disc_radius_m(area_m2: float) -> float:
    """Radius of the disc of area ``area_m2`` (m^2), m."""
    return math.sqrt(max(0.0, area_m2) / math.pi)


def capture_fraction(beam_radius_m: float, aperture_radius_m: float, offset_m: float) -> float:
    """Fraction of a uniform beam disc (radius ``beam_radius_m``, m) falling on an aperture disc
    (radius ``aperture_radius_m``, m) whose centre is ``offset_m`` (m) from the beam's centre."""
    if beam_radius_m <= 0.0:
        return 1.0 if abs(offset_m) < aperture_radius_m else 0.0
    return circle_overlap_area_m2(beam_radius_m, aperture_radius_m, offset_m) / (math.pi * beam_radius_m ** 2)


def cos_incidence(u_in: Sequence[float] | FloatArray, u_out: Sequence[float] | FloatArray) -> float:
    """Cosine of the incidence angle on a flat mirror that turns propagation direction ``u_in`` into ``u_out``.

    The normal bisects ``-u_in`` and ``u_out``, so ``cos i = sqrt((1 - u_in . u_out) / 2)`` (unit vectors):
    1 for a beam sent straight back, 0 for a beam that goes on undeflected (grazing).
    """
    a = np.asarray(u_in, dtype=float)
    b = np.asarray(u_out, dtype=float)
    a = a / np.linalg.norm(a)
    b = b / np.linalg.norm(b)
    return math.sqrt(max(0.0, (1.0 - float(a @ b)) / 2.0))


def sun_direction(elevation_deg: float, azimuth_deg: float) -> FloatArray:
    """Unit vector towards the Sun in the map frame (x along the tube, z up); azimuth from +x towards +y."""
    e, az = math.radians(elevation_deg), math.radians(azimuth_deg)
    return np.array([math.cos(e) * math.cos(az), math.cos(e) * math.sin(az), math.sin(e)])


@dataclass(frozen=True)
class Beam:
    """A beam leaving a node.

    Attributes
    ----------
    power_w : float
        Optical power, W.
    radius_m : float
        Radius of the beam disc at the node, m.
    half_angle_rad : float
        Divergence half-angle, rad.
    focused : bool
        Sent by a focusing mirror: it arrives as a spot of radius ``half_angle_rad * d`` with half-angle
        ``radius_m / d`` instead of widening to ``radius_m + half_angle_rad * d``.
    """

    power_w: float
    radius_m: float
    half_angle_rad: float
    focused: bool = False


@dataclass(frozen=True)
class Arrival:
    """The beam arriving at a receiver (a mirror or solar cells).

    Attributes
    ----------
    distance_m : float
        Path length from the previous node, m.
    beam_radius_m : float
        Beam radius on arrival, m.
    offset_m : float
        Pointing offset of the beam centre from the receiver centre, m.
    incident_w : float
        Power falling on the receiver's full area facing the beam (the power available there), W.
    captured_w : float
        Power caught by the receiver's projected aperture (what a mirror passes on before losses), W.
    capture_fraction : float
        ``captured_w`` over the arriving beam power.
    spread_rad : float
        Half-angle of the light on arrival, rad.
    """

    distance_m: float
    beam_radius_m: float
    offset_m: float
    incident_w: float
    captured_w: float
    capture_fraction: float
    spread_rad: float


def propagate(beam: Beam, distance_m: float, pointing_error_rad: float, area_m2: float,
              cos_incidence_: float = 1.0) -> Arrival:
    """Carry ``beam`` over ``distance_m`` to a receiver of area ``area_m2`` (m^2) met at incidence
    ``acos(cos_incidence_)``, aimed with ``pointing_error_rad`` (rad)."""
    if beam.focused and distance_m > 0.0:
        radius = beam.half_angle_rad * distance_m
        spread = beam.radius_m / distance_m
    else:
        radius = beam.radius_m + beam.half_angle_rad * distance_m
        spread = beam.half_angle_rad
    offset = distance_m * abs(pointing_error_rad)
    full = capture_fraction(radius, disc_radius_m(area_m2), offset)
    frac = capture_fraction(radius, disc_radius_m(area_m2 * max(0.0, cos_incidence_)), offset)
    return Arrival(distance_m, radius, offset, beam.power_w * full, beam.power_w * frac, frac, spread)


def reflect(arrival: Arrival, area_m2: float, cos_incidence_: float, reflectivity: float,
            dust_loss: float, focusing: bool = False) -> Beam:
    """The beam a mirror sends on: losses per bounce, truncated to the mirror's projected aperture.

    A flat mirror keeps the arriving half-angle; a focusing one sends a beam that converges on the next mirror.
    """
    aperture = disc_radius_m(area_m2 * max(0.0, cos_incidence_))
    return Beam(arrival.captured_w * reflectivity * (1.0 - dust_loss), min(arrival.beam_radius_m, aperture),
                arrival.spread_rad, focusing)


def sun_source(irradiance_wpm2: float, area_m2: float, cos_incidence_: float, half_angle_rad: float,
               reflectivity: float, dust_loss: float) -> Beam:
    """The beam the entrance mirror sends into the tube under sunlight.

    The mirror intercepts ``S * A * cos i`` (W) and sends on ``rho (1 - dust)`` of it; the reflected beam's
    cross-section is the projected area ``A cos i`` and its half-angle that of the solar disc.
    """
    intercepted = irradiance_wpm2 * area_m2 * max(0.0, cos_incidence_)
    return Beam(intercepted * reflectivity * (1.0 - dust_loss), disc_radius_m(area_m2 * max(0.0, cos_incidence_)),
                half_angle_rad)


@dataclass(frozen=True)
class MirrorBudget:
    """Beam budget at one relay mirror of the chain (index 1..n; the entrance mirror is 0)."""

    index: int
    arrival: Arrival
    cos_incidence: float
    reflected_w: float


def chain_budget(source: Beam, distances_m: Sequence[float], pointing_errors_rad: Sequence[float],
                 cos_incidences: Sequence[float], area_m2: float, reflectivity: float, dust_loss: float,
                 focusing: bool = False) -> tuple[list[MirrorBudget], Beam]:
    """Power at every mirror of a chain and the beam leaving the last one.

    Parameters
    ----------
    source : Beam
        Beam leaving the entrance mirror (index 0).
    distances_m : sequence of float
        ``d[k]``: path from mirror ``k`` to mirror ``k + 1``, m.
    pointing_errors_rad : sequence of float
        ``eps[k]``: pointing error of mirror ``k`` (the one sending over ``d[k]``), rad.
    cos_incidences : sequence of float
        ``cos i`` at mirrors ``1..n`` (from the turn each makes; 1 for the last one when it faces back).
    area_m2, reflectivity, dust_loss : float
        Relay mirror area (m^2), reflectivity per bounce and dust loss fraction per bounce.
    focusing : bool
        Relay mirrors are focusing (concave) instead of flat.

    Returns
    -------
    budgets, beam
        One :class:`MirrorBudget` per relay mirror, and the beam leaving the last mirror.
    """
    if not len(distances_m) == len(pointing_errors_rad) == len(cos_incidences):
        raise ValueError("distances, pointing errors and incidences must have one entry per relay mirror")
    beam = source
    out: list[MirrorBudget] = []
    for k, (d, eps, ci) in enumerate(zip(distances_m, pointing_errors_rad, cos_incidences, strict=True), start=1):
        arrival = propagate(beam, d, eps, area_m2, ci)
        beam = reflect(arrival, area_m2, ci, reflectivity, dust_loss, focusing)
        out.append(MirrorBudget(k, arrival, ci, beam.power_w))
    return out, beam


def cell_power_w(beam: Beam, distance_m: float, pointing_error_rad: float, cell_area_m2: float,
                 efficiency: float) -> float:
    """Electrical power of solar cells (area ``cell_area_m2``, m^2, facing the beam) ``distance_m`` (m) from
    the mirror that aims the beam at them, W."""
    return efficiency * propagate(beam, distance_m, pointing_error_rad, cell_area_m2, 1.0).incident_w
