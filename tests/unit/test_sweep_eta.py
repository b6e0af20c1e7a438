"""The sweep's time-left estimate on synthetic run durations: closed forms in grid and shuffled order."""

from __future__ import annotations

import itertools
from fractions import Fraction

import pytest

from spherex_des.sweep.order import run_order
from spherex_des.sweep.progress import RemainingTime
from spherex_des.sweep.spec import load_spec


def estimates(durations: list[float] | list[Fraction]) -> list[float | Fraction]:
    """The estimate after each run of a serial sweep whose runs take ``durations`` (in that order)."""
    eta = RemainingTime(len(durations), Fraction(0))  # type: ignore[arg-type]
    now: Fraction | float = Fraction(0)
    out = []
    for d in durations:
        now += d
        eta.finished(now)  # type: ignore[arg-type]
        out.append(eta.at_finish_s())
    return out  # type: ignore[return-value]


def test_constant_durations_give_the_exact_time_left() -> None:
    n, d = 7, Fraction(3, 2)
    assert estimates([d] * n) == [(n - k) * d for k in range(1, n + 1)]


def test_in_grid_order_a_ramp_is_underestimated_by_a_closed_form() -> None:
    # run i takes i seconds (runs get longer along the grid): after k runs t_k = k (k + 1) / 2, the
    # estimate is (n - k) t_k / k = (n - k)(k + 1) / 2 while (n - k)(n + k + 1) / 2 are left
    n = 20
    got = estimates([Fraction(i) for i in range(1, n + 1)])
    for k in range(1, n + 1):
        assert got[k - 1] == Fraction((n - k) * (k + 1), 2)
        assert sum(range(k + 1, n + 1)) == Fraction((n - k) * (n + k + 1), 2)
    assert got[1] / Fraction((n - 2) * (n + 3), 2) == Fraction(3, 23)  # after 2 runs: 13 % of the time left


def test_over_every_order_the_estimate_is_unbiased() -> None:
    # averaged over all 6! orders of the ramp, the estimate after k runs equals the mean time left
    durations = [Fraction(i) for i in range(1, 7)]
    orders = list(itertools.permutations(durations))
    for k in range(1, 7):
        mean_estimate = sum(estimates(list(o))[k - 1] for o in orders) / len(orders)  # type: ignore[misc]
        mean_left = sum(sum(o[k:]) for o in orders) / len(orders)
        assert mean_estimate == mean_left == (6 - k) * Fraction(7, 2)


def test_the_estimate_counts_down_between_runs() -> None:
    eta = RemainingTime(4, 100.0)
    assert eta.left_s(100.0) is None
    eta.finished(110.0)  # 10 s a run, 3 left
    assert eta.left_s(110.0) == 30.0 and eta.left_s(125.0) == 15.0 and eta.left_s(200.0) == 0.0


def test_shuffled_fig9_estimates_what_grid_order_cannot() -> None:
    # fig9: say runs take as long as their robot count (1..20 robots, both modes, 10 seeds). After the first
    # tenth (40 runs, robot counts 1 and 2 in grid order) grid order promises 1.5 / 11.5 = 13 % of the time
    # left; shuffled, the 40 runs are a sample of the grid whose mean duration has a relative standard
    # error of sqrt(399 / 12 x 0.9 / 40) / 10.5 = 8 %: this seed's order is 11 % over
    spec = load_spec("fig9")
    tasks = spec.tasks()
    shuffled = run_order(tasks, spec.seed)
    assert sorted(t.index for t in shuffled) == list(range(400))
    assert [t.index for t in run_order(tasks, spec.seed)] == [t.index for t in shuffled]
    assert [t.index for t in run_order(tasks, spec.seed + 1)] != [t.index for t in shuffled]
    tenth = len(tasks) // 10
    ratios = []
    for order in (tasks, shuffled):
        durations = [float(t.parameters["robots.count"]) for t in order]
        ratios.append(estimates(durations)[tenth - 1] / sum(durations[tenth:]))  # type: ignore[operator]
    assert ratios[0] == pytest.approx(1.5 * 360 / (400 * 10.5 - 40 * 1.5))
    assert 0.84 < ratios[1] < 1.16  # two standard errors


@pytest.mark.parametrize("label", ["sweep", "sensitivity"])
def test_the_bar_is_named_for_what_it_counts(label: str) -> None:
    import io

    from rich.console import Console

    from spherex_des.sweep.progress import SweepProgress

    console = Console(file=io.StringIO(), force_terminal=True, width=100, record=True)
    with SweepProgress(console, 2, label=label) as bar:
        bar.advance(True)
        bar.advance(False)
    text = console.export_text()
    assert label in text and "2/2" in text and "1 failed" in text
    assert ("sweep" in text) == (label == "sweep")
