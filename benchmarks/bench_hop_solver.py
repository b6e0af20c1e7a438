"""Constrained hop: the closed-form solver against the scipy reference it replaces, side by side.

Run: ``.venv/bin/python -m benchmarks hop_solver``.
"""

from __future__ import annotations

import time

import numpy as np

from spherex_des.physics.hop import solve_hop
from spherex_des.physics.hop_numeric import solve_hop_numeric


def cases(n: int, seed: int = 0) -> list[tuple[float, float, float]]:
    """``n`` random (distance, rise, ceiling) hops on the Moon, m."""
    rng = np.random.default_rng(seed)
    d = rng.uniform(0.5, 7.0, n)
    rise = rng.uniform(-2.0, 2.0, n)
    ceiling = np.maximum(rise, 0.0) + 0.4 + rng.uniform(0.05, 3.0, n)
    return list(zip(d.tolist(), rise.tolist(), ceiling.tolist(), strict=True))


def main(argv: list[str] | None = None, n: int = 200) -> int:
    """Time both solvers on the same hops and print the ratio and the worst disagreement."""
    hops = cases(n)
    t0 = time.perf_counter()
    fast = [solve_hop(d, 0.0, h, 1.62, ceiling_z_m=c, clearance_m=0.4) for d, h, c in hops]
    t1 = time.perf_counter()
    ref = [solve_hop_numeric(d, 0.0, h, 1.62, ceiling_z_m=c, clearance_m=0.4) for d, h, c in hops]
    t2 = time.perf_counter()
    worst = max(abs(a.delta_v_mps - b.delta_v_mps) / b.delta_v_mps for a, b in zip(fast, ref, strict=True))
    print(f"{n} hops: closed form {1e6 * (t1 - t0) / n:.1f} us/hop, scipy SLSQP {1e3 * (t2 - t1) / n:.2f} ms/hop, "
          f"ratio {(t2 - t1) / (t1 - t0):.0f}x, worst relative delta-v difference {worst:.1e}")
    return 0 if worst < 1e-5 else 1


if __name__ == "__main__":
    raise SystemExit(main())
