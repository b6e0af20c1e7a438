"""Beam budget along a mirror chain against hand calculations (docs/validation.md, "Mirror relays")."""

from __future__ import annotations

import math

import numpy as np
import pytest

from spherex_des.relays.beam import (
    Beam,
    capture_fraction,
    cell_power_w,
    chain_budget,
    circle_overlap_area_m2,
    cos_incidence,
    propagate,
    sun_direction,
    sun_source,
)
from spherex_des.units import BODY_SUN_DISTANCE_AU, SUN_HALF_ANGLE_1AU_RAD, solar_irradiance_wpm2

S = 1361.0  # W/m^2 at the Moon
PSI = 4.65e-3  # rad
RHO, DUST = 0.9, 0.02
TILE = 0.0225  # m^2, a 15 cm tile
A = math.sqrt(TILE / math.pi)  # equal-area disc radius, 0.0846 m


def entrance_beam() -> Beam:
    """1 m^2 heliostat, Sun at 60 degrees elevation straight down the tube axis (azimuth 0), beam along +x."""
    ci = cos_incidence(-sun_direction(60.0, 0.0), (1.0, 0.0, 0.0))
    assert ci == pytest.approx(math.sqrt(0.75), rel=1e-12)  # cos i = sqrt((1 + cos 60) / 2)
    return sun_source(S, 1.0, ci, PSI, RHO, DUST)


def test_body_sunlight() -> None:
    assert solar_irradiance_wpm2(BODY_SUN_DISTANCE_AU["moon"]) == pytest.approx(1361.0)
    assert solar_irradiance_wpm2(BODY_SUN_DISTANCE_AU["mars"]) == pytest.approx(1361.0 / 1.524**2)
    assert solar_irradiance_wpm2(1.524) == pytest.approx(586.0, abs=0.5)
    assert SUN_HALF_ANGLE_1AU_RAD == 4.65e-3


def test_entrance_mirror_by_hand() -> None:
    beam = entrance_beam()
    # intercepted 1361 * 1 * 0.8660 = 1178.7 W, sent on 0.9 * 0.98 of it
    assert beam.power_w == pytest.approx(1361.0 * 0.8660254 * 0.882, rel=1e-6)
    assert beam.power_w == pytest.approx(1039.58, abs=0.01)
    assert beam.radius_m == pytest.approx(math.sqrt(0.8660254 / math.pi), rel=1e-6)  # 0.5250 m
    assert beam.half_angle_rad == PSI


def test_one_mirror_by_hand() -> None:
    beam = entrance_beam()
    budgets, _ = chain_budget(beam, [50.0], [0.0], [1.0], TILE, RHO, DUST)
    (m1,) = budgets
    r_beam = 0.5250376 + 4.65e-3 * 50.0  # 0.7575 m
    expected = 1039.58 * (0.0846284 / r_beam) ** 2  # the tile catches (a / R)^2 of the beam
    assert m1.arrival.beam_radius_m == pytest.approx(r_beam, rel=1e-6)
    assert m1.arrival.capture_fraction == pytest.approx(0.012480, rel=1e-4)
    assert m1.arrival.incident_w == pytest.approx(expected, rel=1e-4)
    assert m1.arrival.incident_w == pytest.approx(12.97, abs=0.01)
    assert m1.reflected_w == pytest.approx(m1.arrival.incident_w * 0.882, rel=1e-12)


def test_five_mirrors_by_hand() -> None:
    beam = entrance_beam()
    budgets, last = chain_budget(beam, [50.0] * 5, [0.0] * 5, [1.0] * 5, TILE, RHO, DUST)
    # after mirror 1 the beam is cut to the tile (radius a): every further 50 m leg keeps
    # 0.882 * (a / (a + 0.2325))^2 = 0.882 * 0.071213 = 0.062810 of it
    per_leg = 0.882 * (0.0846284 / (0.0846284 + 0.2325)) ** 2
    assert per_leg == pytest.approx(0.062810, rel=1e-4)
    p = [12.9745 * per_leg**k for k in range(5)]
    assert [b.arrival.incident_w for b in budgets] == pytest.approx(p, rel=1e-4)
    assert budgets[4].arrival.incident_w == pytest.approx(2.019e-4, rel=1e-3)
    assert last.radius_m == pytest.approx(A, rel=1e-9)


def test_laser_five_mirrors_lose_only_reflection() -> None:
    laser = Beam(50.0, 0.01, 1e-4)
    budgets, _ = chain_budget(laser, [50.0] * 5, [0.0] * 5, [1.0] * 5, TILE, RHO, DUST)
    # 0.01 + 1e-4 * 50 = 0.015 m << a: the whole beam lands on every tile
    assert [b.arrival.incident_w for b in budgets] == pytest.approx([50.0 * 0.882**k for k in range(5)], rel=1e-12)


def test_focusing_chain_keeps_the_beam_after_the_first_leg() -> None:
    beam = entrance_beam()
    flat, _ = chain_budget(beam, [50.0] * 5, [0.0] * 5, [1.0] * 5, TILE, RHO, DUST)
    focus, _ = chain_budget(beam, [50.0] * 5, [0.0] * 5, [1.0] * 5, TILE, RHO, DUST, focusing=True)
    assert focus[0].arrival.incident_w == pytest.approx(flat[0].arrival.incident_w)
    # leg 2: spot psi * d = 0.2325 m; then the spread is a / d and the spot a: everything is caught
    assert focus[1].arrival.capture_fraction == pytest.approx((A / 0.2325) ** 2, rel=1e-9)
    for k in (2, 3, 4):
        assert focus[k].arrival.capture_fraction == pytest.approx(1.0)
        assert focus[k].arrival.incident_w == pytest.approx(focus[k - 1].arrival.incident_w * 0.882)


def test_capture_fraction_limits() -> None:
    a = A
    # close: the beam is no wider than the tile -> all of it is caught
    assert capture_fraction(0.05, a, 0.0) == 1.0
    near = propagate(Beam(1.0, 0.05, PSI), 1.0, 0.0, TILE)
    assert near.capture_fraction == 1.0
    # far: fraction -> (a / (psi d))^2, i.e. 1/d^2
    f = [propagate(Beam(1.0, a, PSI), d, 0.0, TILE).capture_fraction for d in (1e4, 2e4, 4e4)]
    assert f[0] * (PSI * 1e4 / a) ** 2 == pytest.approx(1.0, rel=1e-2)
    assert f[1] / f[0] == pytest.approx(0.25, rel=1e-2)
    assert f[2] / f[1] == pytest.approx(0.25, rel=1e-2)
    # pointing offset beyond both radii: nothing caught
    assert capture_fraction(0.1, a, 0.1 + a + 1e-9) == 0.0


@pytest.mark.parametrize(("r1", "r2", "d"), [(1.0, 1.0, 1.0), (1.0, 0.5, 0.8), (0.3, 1.0, 1.1), (2.0, 0.7, 1.9)])
def test_circle_overlap_closed_form_against_a_fine_grid(r1: float, r2: float, d: float) -> None:
    h = 0.002
    xs = np.arange(-r1, r1 + h, h)
    x, y = np.meshgrid(xs, xs)
    inside = (x**2 + y**2 <= r1**2) & ((x - d) ** 2 + y**2 <= r2**2)
    numeric = inside.sum() * h * h
    assert circle_overlap_area_m2(r1, r2, d) == pytest.approx(numeric, rel=5e-3)
    assert circle_overlap_area_m2(r1, r2, d) == pytest.approx(circle_overlap_area_m2(r2, r1, d), rel=1e-12)


def test_equal_circles_at_one_radius_lens_area() -> None:
    # two unit circles one radius apart share 2 pi / 3 - sqrt(3) / 2
    assert circle_overlap_area_m2(1.0, 1.0, 1.0) == pytest.approx(2 * math.pi / 3 - math.sqrt(3) / 2, rel=1e-12)


def test_incidence_geometry() -> None:
    assert cos_incidence((1, 0, 0), (-1, 0, 0)) == pytest.approx(1.0)  # straight back
    assert cos_incidence((1, 0, 0), (0, 1, 0)) == pytest.approx(math.sqrt(0.5))  # 90 degree turn
    assert cos_incidence((1, 0, 0), (1, 0, 0)) == pytest.approx(0.0)  # no turn: grazing
    # a 10 degree turn meets the mirror at 85 degrees: cos i = sin 5 degrees
    u = (math.cos(math.radians(10)), math.sin(math.radians(10)), 0.0)
    assert cos_incidence((1, 0, 0), u) == pytest.approx(math.sin(math.radians(5)))


def test_grazing_mirror_catches_less() -> None:
    beam = Beam(1.0, 0.5, PSI)
    face_on = propagate(beam, 10.0, 0.0, TILE, 1.0)
    grazing = propagate(beam, 10.0, 0.0, TILE, 0.1)
    assert face_on.incident_w == grazing.incident_w  # available power at the site
    assert grazing.captured_w == pytest.approx(0.1 * face_on.captured_w, rel=1e-9)  # both wider than the tile


def test_cells_in_the_beam() -> None:
    laser = Beam(10.0, 0.01, 1e-4)
    # 0.02 m^2 of cells, radius 0.0798 m, catch the whole 0.011 m beam at 10 m: 28 % of 10 W
    assert cell_power_w(laser, 10.0, 0.0, 0.02, 0.28) == pytest.approx(2.8)
    assert cell_power_w(laser, 10.0, 0.0, 0.0, 0.28) == 0.0
