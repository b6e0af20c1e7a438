"""Ballistic hop: closed forms, constraints, refusals, and agreement with the scipy reference."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from spherex_des.physics.hop import (
    InfeasibleHopError,
    height_at_fraction_m,
    impulses,
    launch_velocity,
    optimal_delta_v_mps,
    optimal_level_hop,
    solve_hop,
)
from spherex_des.physics.hop_numeric import solve_hop_numeric

G_MOON = 1.62


@pytest.mark.parametrize("d", [0.5, 1.0, 7.0, 100.0])
@pytest.mark.parametrize("g", [1.62, 3.71, 9.81])
def test_level_optimum_is_the_45_degree_hop(d: float, g: float) -> None:
    traj = solve_hop(d, 0.0, 0.0, g)
    tau = math.sqrt(2 * d / g)
    assert traj.flight_time_s == pytest.approx(tau, rel=1e-12)
    assert traj.launch_speed_mps == pytest.approx(math.sqrt(g * d), rel=1e-12)
    assert traj.delta_v_mps == pytest.approx(2 * math.sqrt(g * d), rel=1e-12)
    assert traj.apex_m == pytest.approx(g * tau * tau / 8, rel=1e-12)
    assert traj.apex_m == pytest.approx(d / 4, rel=1e-12)
    vx, _vy, vz = launch_velocity(d, 0.0, traj.flight_time_s, g)
    assert math.degrees(math.atan2(vz, vx)) == pytest.approx(45.0, abs=1e-9)
    ref = optimal_level_hop(d, g)
    assert (traj.flight_time_s, traj.delta_v_mps, traj.apex_m) == pytest.approx(
        (ref.flight_time_s, ref.delta_v_mps, ref.apex_m), rel=1e-12)
    assert not traj.ceiling_limited


def test_seven_metre_hop_peaks_at_1_75_m() -> None:
    assert solve_hop(7.0, 0.0, 0.0, G_MOON).apex_m == pytest.approx(1.75)


@pytest.mark.parametrize("rise", [-40.0, -3.0, -0.5, 0.5, 2.0, 6.0])
def test_height_change_closed_form(rise: float) -> None:
    d = 7.0
    traj = solve_hop(d, 10.0, 10.0 + rise, G_MOON)
    length = math.hypot(d, rise)
    assert traj.flight_time_s == pytest.approx(math.sqrt(2 * length / G_MOON), rel=1e-12)
    expected = math.sqrt(G_MOON * (length + rise)) + math.sqrt(G_MOON * (length - rise))
    assert traj.delta_v_mps == pytest.approx(expected, rel=1e-12)
    assert optimal_delta_v_mps(d, rise, G_MOON) == pytest.approx(expected, rel=1e-12)
    # it really lands on the target: integrate the parabola
    tau = traj.flight_time_s
    vx, _, vz = launch_velocity(d, 0.0, tau, G_MOON, rise)
    assert vx * tau == pytest.approx(d)
    assert vz * tau - 0.5 * G_MOON * tau * tau == pytest.approx(rise)
    # launches upwards, lands from above
    assert vz >= 0.0
    assert vz - G_MOON * tau <= 0.0


def test_low_ceiling_forces_a_flatter_costlier_hop() -> None:
    free = solve_hop(7.0, 0.0, 0.0, G_MOON)
    low = solve_hop(7.0, 0.0, 0.0, G_MOON, ceiling_z_m=1.2, clearance_m=0.4)
    assert low.ceiling_limited
    assert low.apex_m == pytest.approx(0.8, rel=1e-12)
    assert low.flight_time_s == pytest.approx(math.sqrt(8 * 0.8 / G_MOON), rel=1e-12)
    assert low.delta_v_mps > free.delta_v_mps
    v0, vf = impulses(7.0, 0.0, low.flight_time_s, G_MOON)
    assert low.delta_v_mps == pytest.approx(v0 + vf)
    # a ceiling above the free apex changes nothing
    high = solve_hop(7.0, 0.0, 0.0, G_MOON, ceiling_z_m=1.75 + 0.4 + 1e-6, clearance_m=0.4)
    assert high == free


def test_constant_profile_matches_scalar_ceiling() -> None:
    frac = np.linspace(0.0, 1.0, 2001)
    prof = solve_hop(7.0, 0.0, 0.0, G_MOON, ceiling_profile=(frac, np.full_like(frac, 1.2)), clearance_m=0.4)
    scal = solve_hop(7.0, 0.0, 0.0, G_MOON, ceiling_z_m=1.2, clearance_m=0.4)
    assert prof.flight_time_s == pytest.approx(scal.flight_time_s, rel=1e-6)


def test_profile_low_spot_bounds_only_where_it_is() -> None:
    frac = np.linspace(0.0, 1.0, 101)
    ceil = np.full_like(frac, 10.0)
    ceil[10] = 0.4 + 0.5  # low lip 10 % of the way along
    traj = solve_hop(7.0, 0.0, 0.0, G_MOON, ceiling_profile=(frac, ceil), clearance_m=0.4)
    assert traj.ceiling_limited
    h = height_at_fraction_m(frac, 0.0, traj.flight_time_s, G_MOON)
    assert np.all(h <= ceil - 0.4 + 1e-9)
    assert h[10] == pytest.approx(0.5)
    assert traj.apex_m > 0.5  # higher than the lip elsewhere


@pytest.mark.parametrize(
    ("kwargs", "words"),
    [
        ({"distance_m": 8.0, "max_range_m": 7.0}, "hop range"),
        ({"distance_m": 3.0, "ceiling_z_m": 0.3, "clearance_m": 0.4}, "ceiling too low"),
        ({"distance_m": 3.0, "z_end_m": 2.0, "ceiling_z_m": 2.2, "clearance_m": 0.4}, "landing point"),
        ({"distance_m": 0.0}, "zero-length"),
    ],
)
def test_infeasible_hops_are_refused_with_a_reason(kwargs: dict[str, float], words: str) -> None:
    args = {"z_start_m": 0.0, "z_end_m": 0.0, "g_mps2": G_MOON, **kwargs}
    d = args.pop("distance_m")
    with pytest.raises(InfeasibleHopError) as err:
        solve_hop(d, **args)
    assert words in err.value.reason


def test_profile_below_the_robot_is_refused() -> None:
    frac = np.linspace(0.0, 1.0, 11)
    ceil = np.full_like(frac, 3.0)
    ceil[5] = 0.35
    with pytest.raises(InfeasibleHopError, match="along the hop"):
        solve_hop(4.0, 0.0, 0.0, G_MOON, ceiling_profile=(frac, ceil), clearance_m=0.4)


hop_cases = st.tuples(
    st.floats(0.05, 100.0),          # distance
    st.floats(-20.0, 20.0),          # rise
    st.floats(0.01, 30.0),           # ceiling height above the higher end
    st.sampled_from([1.62, 3.71, 9.81]),
)


@settings(max_examples=200, deadline=None)
@given(hop_cases)
def test_delta_v_never_below_unconstrained_optimum(case: tuple[float, float, float, float]) -> None:
    d, rise, room, g = case
    ceiling = max(0.0, rise) + room + 0.4
    traj = solve_hop(d, 0.0, rise, g, ceiling_z_m=ceiling, clearance_m=0.4)
    assert traj.delta_v_mps >= optimal_delta_v_mps(d, rise, g) * (1 - 1e-12)
    assert traj.apex_m <= ceiling - 0.4 + 1e-9
    v0, vf = impulses(d, rise, traj.flight_time_s, g)
    assert traj.delta_v_mps == pytest.approx(v0 + vf)


@settings(max_examples=15, deadline=None, derandomize=True)
@given(hop_cases)
def test_closed_form_matches_scipy_reference(case: tuple[float, float, float, float]) -> None:
    d, rise, room, g = case
    # the reference starts from a grid of 240 flight times: below ~5 cm of headroom the feasible
    # interval of tau can fall between its grid points, so it is compared only above that
    assume(room >= 0.05)
    ceiling = max(0.0, rise) + room + 0.4
    fast = solve_hop(d, 0.0, rise, g, ceiling_z_m=ceiling, clearance_m=0.4)
    ref = solve_hop_numeric(d, 0.0, rise, g, ceiling_z_m=ceiling, clearance_m=0.4)
    assert fast.delta_v_mps == pytest.approx(ref.delta_v_mps, rel=1e-5)


def test_scipy_reference_on_the_worked_cases() -> None:
    for rise, ceiling in ((0.0, 1.2), (2.0, 3.5), (-3.0, 1.0), (0.0, None)):
        fast = solve_hop(7.0, 0.0, rise, G_MOON, ceiling_z_m=ceiling, clearance_m=0.4)
        ref = solve_hop_numeric(7.0, 0.0, rise, G_MOON, ceiling_z_m=ceiling, clearance_m=0.4)
        assert fast.flight_time_s == pytest.approx(ref.flight_time_s, rel=1e-5)
        assert fast.ceiling_limited == ref.ceiling_limited
