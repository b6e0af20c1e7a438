"""Reference solver for the constrained hop: a general optimiser over the transfer time (scipy).

:func:`spherex_des.physics.hop.solve_hop` uses the closed form (clip the unconstrained optimum
into the feasible interval of ``tau``).  This module solves the same problem without that
insight: it integrates the parabola, samples its height against the ceiling at many points and
lets ``scipy.optimize.minimize`` (SLSQP) minimise the total delta-v under those inequality
constraints, starting from the best feasible point of a coarse grid.  It is slower and is used
to check the closed form (tests, benchmark), and for ceiling shapes the closed form does not
cover should one be added.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import minimize

from spherex_des.physics.hop import FloatArray, HopTrajectory, InfeasibleHopError, impulses, optimal_flight_time_s


def _heights_m(tau_s: float, rise_m: float, g_mps2: float, samples: int) -> tuple[FloatArray, FloatArray]:
    """Fractions of the way and heights above launch of the parabola at ``samples`` instants."""
    t = np.linspace(0.0, tau_s, samples)
    vz0 = rise_m / tau_s + g_mps2 * tau_s / 2.0
    return t / tau_s, vz0 * t - 0.5 * g_mps2 * t * t


def solve_hop_numeric(distance_m: float, z_start_m: float, z_end_m: float, g_mps2: float, *,
                      ceiling_z_m: float | None = None, clearance_m: float = 0.0,
                      ceiling_profile: tuple[FloatArray, FloatArray] | None = None,
                      samples: int = 1001) -> HopTrajectory:
    """Minimise the hop's delta-v numerically; same arguments and meaning as ``solve_hop``.

    Raises
    ------
    InfeasibleHopError
        When no sampled transfer time satisfies the constraints.
    """
    rise = z_end_m - z_start_m
    best = optimal_flight_time_s(distance_m, rise, g_mps2)

    def slack(tau: float) -> FloatArray:
        """Constraint values, all >= 0 when feasible (m and m/s mixed, each scaled to metres)."""
        frac, height = _heights_m(tau, rise, g_mps2, samples)
        vz0 = rise / tau + g_mps2 * tau / 2.0
        vzf = rise / tau - g_mps2 * tau / 2.0
        parts = [np.array([vz0 * tau, -vzf * tau])]
        if ceiling_z_m is not None:
            parts.append(ceiling_z_m - clearance_m - z_start_m - height)
        if ceiling_profile is not None:
            pf, pz = (np.asarray(a, dtype=float) for a in ceiling_profile)
            parts.append(np.interp(frac, pf, pz) - clearance_m - z_start_m - height)
        return np.concatenate(parts)

    def cost(x: FloatArray) -> float:
        v0, vf = impulses(distance_m, rise, float(x[0]), g_mps2)
        return v0 + vf

    grid = best * np.geomspace(1e-3, 10.0, 240)
    feasible = [tau for tau in grid if float(np.min(slack(float(tau)))) >= -1e-9]
    if not feasible:
        raise InfeasibleHopError("no sampled trajectory clears the ceiling")
    start = min(feasible, key=lambda tau: cost(np.array([tau])))
    res = minimize(cost, np.array([start]), method="SLSQP", bounds=[(grid[0], grid[-1])],
                   constraints=[{"type": "ineq", "fun": lambda x: slack(float(x[0]))}],
                   options={"ftol": 1e-12, "maxiter": 200})
    tau = float(res.x[0])
    if not (res.success and float(np.min(slack(tau))) >= -1e-7) or cost(res.x) > cost(np.array([start])):
        tau = start
    v0, vf = impulses(distance_m, rise, tau, g_mps2)
    vz0 = rise / tau + g_mps2 * tau / 2.0
    apex = max(vz0, 0.0) ** 2 / (2.0 * g_mps2)
    return HopTrajectory(distance_m, tau, v0, vf, max(apex, rise, 0.0), rise,
                         ceiling_limited=tau < best * (1.0 - 1e-6) and not math.isclose(tau, best))
