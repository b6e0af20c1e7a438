"""Relative localization, eq. (3)-(4): closed forms, zero noise, error growth with chain length."""

from __future__ import annotations

import math

import numpy as np

from spherex_des import load_scenario, simulate
from spherex_des.planning.localization import Pose, RelativeLocalizer, chain_step


def test_chain_step_closed_form() -> None:
    obs = Pose(1.0, 2.0, math.pi / 2, 3)
    p = chain_step(obs, 2.0, math.pi / 2, 0.25)  # beta = pi: straight back along -X
    assert math.isclose(p.x_m, -1.0) and math.isclose(p.y_m, 2.0, abs_tol=1e-12)
    assert math.isclose(p.phi_rad, math.pi / 2 + 0.25) and p.chain == 4


def test_zero_noise_reproduces_truth_along_a_chain() -> None:
    loc = RelativeLocalizer(np.random.default_rng(0), 0.0, 0.0, 0.0)
    loc.place("base1", 0.0, 0.0)
    loc.place(1, 0.3, 0.0, chain=1)
    loc.place(2, 0.0, 0.3, chain=1)
    rng = np.random.default_rng(1)
    prev: object = "base1"
    for k in range(30):
        robot = 1 + k % 2
        x, y = rng.uniform(-20, 20, size=2)
        fix = loc.fix(robot, float(x), float(y), [prev], (0.0, 0.0))
        assert fix.error_m < 1e-9
        assert fix.estimate.chain == loc.estimate[prev].chain + 1  # type: ignore[index]
        prev = robot


def test_range_noise_grows_like_the_square_root_of_the_chain() -> None:
    sigma, n, trials = 0.05, 9, 600
    errs = []
    for t in range(trials):
        loc = RelativeLocalizer(np.random.default_rng(t), sigma, 0.0, 0.0)
        loc.place("base1", 0.0, 0.0)
        for i in range(1, n + 1):
            loc.place(i, 0.0, 0.0, chain=99)
        prev: object = "base1"
        for i in range(1, n + 1):  # robot i lands 2 m beyond robot i-1 on the X axis
            fix = loc.fix(i, 2.0 * i, 0.0, [prev], (0.0, 0.0))
            prev = i
        errs.append(fix.estimate.x_m - 2.0 * n)
    std = float(np.std(errs))
    assert abs(std - sigma * math.sqrt(n)) < 0.15 * sigma * math.sqrt(n)


def test_whole_run_zero_noise_estimates_equal_truth() -> None:
    s = load_scenario("paper_case1", ["cave.resolution_m=0.05", "robots.count=5", "mission.max_iterations=6",
                                      "comms.data_product_bytes=1024", "planner.localization_range_sigma_m=0",
                                      "planner.localization_bearing_sigma_rad=0",
                                      "planner.localization_heading_sigma_rad=0"])
    result = simulate(s, 2)
    fixes = [ev for ev in result.events if ev.kind == "localized"]
    assert fixes and all(ev["error_m"] < 1e-9 for ev in fixes)
    assert result.metrics["localization_error_m"]["max"] < 1e-9
    noisy = simulate(load_scenario("paper_case1", ["cave.resolution_m=0.05", "robots.count=5",
                                                   "mission.max_iterations=6", "comms.data_product_bytes=1024"]), 2)
    assert noisy.metrics["localization_error_m"]["max"] > 1e-4
    assert noisy.metrics["localization_max_chain"] >= 2


def test_error_by_chain_metric_is_a_pure_function_of_the_fixes() -> None:
    from spherex_des.events import EventLog
    from spherex_des.metrics import compute_metrics

    log = EventLog()
    for chain, err in ((1, 0.1), (1, 0.3), (2, 0.5), (4, 1.0)):
        log.emit(0.0, "localized", 1, estimate=[0.0, 0.0], truth=[0.0, 0.0], error_m=err, chain=chain,
                 observer="base1")
    m = compute_metrics(log.records, {})
    assert m["localization_error_by_chain_m"] == {
        "1": {"fixes": 2, "mean": 0.2, "max": 0.3}, "2": {"fixes": 1, "mean": 0.5, "max": 0.5},
        "4": {"fixes": 1, "mean": 1.0, "max": 1.0}}
    assert m["localization_error_m"] == {"p50": 0.4, "p95": 0.925, "max": 1.0}
    assert m["localization_max_chain"] == 4
