"""The hop's ceiling sampling and profile bound, worked in place, against the plain numpy expressions they
replace: the same arrays and the same trajectories (or refusals) bit for bit, on random tracks and ceilings."""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from spherex_des.physics.ceiling import ceiling_profile, sample_fractions
from spherex_des.physics.hop import HopTrajectory, InfeasibleHopError, solve_hop

FloatArray = npt.NDArray[np.float64]


def reference_profile(ceiling_m: npt.NDArray[np.floating], resolution_m: float, origin_xy_m: tuple[float, float],
                      start_xy_m: tuple[float, float], end_xy_m: tuple[float, float]) -> tuple[FloatArray, FloatArray]:
    """``ceiling_profile`` as first written."""
    (x0, y0), (x1, y1) = start_xy_m, end_xy_m
    n = max(2, math.ceil(math.hypot(x1 - x0, y1 - y0) / resolution_m) + 1)
    frac = np.linspace(0.0, 1.0, n)
    cols = np.floor((x0 + frac * (x1 - x0) - origin_xy_m[0]) / resolution_m).astype(np.int64)
    rows = np.floor((y0 + frac * (y1 - y0) - origin_xy_m[1]) / resolution_m).astype(np.int64)
    rows = np.clip(rows, 0, ceiling_m.shape[0] - 1)
    cols = np.clip(cols, 0, ceiling_m.shape[1] - 1)
    return frac, np.asarray(ceiling_m[rows, cols], dtype=np.float64)


def reference_bound(frac_in: FloatArray, ceil_in: FloatArray, distance_m: float, z_start_m: float, rise: float,
                    g_mps2: float, clearance_m: float, hi: float) -> float:
    """The profile part of ``solve_hop`` as first written: the new upper bound on the transfer time."""
    frac, ceil_z = (np.asarray(a, dtype=float) for a in (frac_in, ceil_in))
    allowed = ceil_z - clearance_m - z_start_m - frac * rise
    if np.any(allowed < -1e-12):
        i = int(np.argmin(allowed))
        raise InfeasibleHopError(f"ceiling too low: {ceil_z[i]:.2f} m at {frac[i] * distance_m:.2f} m along "
                                 "the hop leaves no room for the robot")
    inner = (frac > 0.0) & (frac < 1.0)
    if np.any(inner):
        f = frac[inner]
        bound = 2.0 * np.maximum(allowed[inner], 0.0) / (g_mps2 * f * (1.0 - f))
        hi = min(hi, math.sqrt(float(np.min(bound))))
    return hi


def reference_solve(distance_m: float, z_start_m: float, z_end_m: float, g_mps2: float,
                    profile: tuple[FloatArray, FloatArray], clearance_m: float) -> HopTrajectory:
    """``solve_hop`` with a ceiling profile, as first written (no scalar ceiling, no range)."""
    rise = z_end_m - z_start_m
    if distance_m == 0.0 and rise == 0.0:
        raise InfeasibleHopError("zero-length hop")
    lo = math.sqrt(2.0 * abs(rise) / g_mps2)
    hi = reference_bound(profile[0], profile[1], distance_m, z_start_m, rise, g_mps2, clearance_m, math.inf)
    if lo > hi * (1.0 + 1e-12):
        raise InfeasibleHopError(f"ceiling too low for a {distance_m:.2f} m hop: no trajectory clears it")
    best = math.sqrt(2.0 * math.hypot(distance_m, rise) / g_mps2)
    tau = min(max(best, lo), hi)
    if tau <= 0.0:
        raise InfeasibleHopError("ceiling too low: the hop would need an infinitely fast flight")
    vx = distance_m / tau
    vz0 = rise / tau + g_mps2 * tau / 2.0
    vzf = rise / tau - g_mps2 * tau / 2.0
    apex = max(0.0, vz0) ** 2 / (2.0 * g_mps2)
    return HopTrajectory(distance_m, tau, math.hypot(vx, vz0), math.hypot(vx, vzf), max(apex, rise, 0.0), rise,
                         tau < best * (1.0 - 1e-12))


def outcome(fn: object, *args: object, **kw: object) -> object:
    try:
        return fn(*args, **kw)  # type: ignore[operator]
    except InfeasibleHopError as exc:
        return ("refused", exc.reason)


GRID = np.random.default_rng(5).uniform(0.3, 4.0, size=(60, 90)).astype(np.float32)
coord = st.floats(-1.0, 10.0)


@settings(max_examples=300, deadline=None)
@given(coord, coord, coord, coord, st.sampled_from([0.01, 0.1, 0.137, 0.25]),
       st.tuples(st.floats(-0.5, 0.5), st.floats(-0.5, 0.5)))
def test_profile_matches_the_plain_expressions(x0: float, y0: float, x1: float, y1: float, res: float,
                                               origin: tuple[float, float]) -> None:
    frac, ceil = ceiling_profile(GRID, res, origin, (x0, y0), (x1, y1))
    ref_frac, ref_ceil = reference_profile(GRID, res, origin, (x0, y0), (x1, y1))
    assert frac.dtype == ref_frac.dtype and ceil.dtype == ref_ceil.dtype
    assert np.array_equal(frac, ref_frac) and np.array_equal(ceil, ref_ceil)


def test_fractions_are_shared_and_read_only() -> None:
    assert sample_fractions(7) is sample_fractions(7)
    assert np.array_equal(sample_fractions(7), np.linspace(0.0, 1.0, 7))
    with pytest.raises(ValueError):
        sample_fractions(7)[3] = 0.5


@settings(max_examples=300, deadline=None)
@given(st.floats(0.0, 6.0), st.floats(-0.5, 0.5), st.floats(-1.0, 1.0), st.floats(0.0, 0.6),
       st.sampled_from([1.62, 3.71, 9.81]), st.integers(2, 80), st.floats(0.2, 3.0), st.floats(0.0, 2.0),
       st.integers(0, 2**31))
def test_solve_hop_with_a_profile_matches_the_first_version(distance: float, z0: float, dz: float, clearance: float,
                                                            g: float, n: int, base_m: float, spread_m: float,
                                                            seed: int) -> None:
    rng = np.random.default_rng(seed)
    frac = np.linspace(0.0, 1.0, n) if seed % 3 else np.sort(rng.uniform(0.0, 1.0, n))
    ceil = base_m + spread_m * rng.uniform(-1.0, 1.0, n)
    new = outcome(solve_hop, distance, z0, z0 + dz, g, ceiling_profile=(frac, ceil), clearance_m=clearance)
    assert new == outcome(reference_solve, distance, z0, z0 + dz, g, (frac, ceil), clearance)


def test_a_profile_with_no_inner_sample_leaves_the_flight_free() -> None:
    frac = np.array([0.0, 1.0])
    traj = solve_hop(2.0, 0.0, 0.0, 1.62, ceiling_profile=(frac, np.full(2, 5.0)), clearance_m=0.4)
    assert traj == solve_hop(2.0, 0.0, 0.0, 1.62) and not traj.ceiling_limited
