"""Power down the relay-base cable (``relays.bases.power: cable``) with a reserve that follows the bases, in a
straight 600 m tube with 12 robots on small rechargeable packs and a base every 100 m: the powered team goes
farther than the unpowered one; no pack ever holds more than its capacity; only powered bases charge, only
rechargeable packs take charge, and each session's energy stays within its closed form."""

from __future__ import annotations

from pathlib import Path

import pytest

from spherex_des import load_scenario
from spherex_des.simulation import RunResult, simulate
from tests.scenarios.test_relay_bases_reserve import TUBE

#: the reserve tests' straight 600 m tube and team, on 4 Wh rechargeable packs, a base every 100 m, the reserve
#: following the bases and robots at 2.5 Wh or less going back to charge
SMALL_PACKS = ["robots.battery_kind=rechargeable", "robots.battery_wh=4.0", "relays.bases.spacing_m=100.0",
               "relays.bases.reserve_follow=true", "relays.bases.retire_energy_wh=2.5"]
POWERED = ["relays.bases.power=cable"]


@pytest.fixture(scope="module")
def tube(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("power") / "tube600.yaml"
    path.write_text(TUBE)   # the reserve tests' tube; every run here adds SMALL_PACKS
    return path


@pytest.fixture(scope="module")
def unpowered(tube: Path) -> RunResult:
    return simulate(load_scenario(tube, SMALL_PACKS))


@pytest.fixture(scope="module")
def powered(tube: Path) -> RunResult:
    return simulate(load_scenario(tube, [*SMALL_PACKS, *POWERED]))


def test_powered_bases_take_the_team_farther_than_unpowered_ones(unpowered: RunResult, powered: RunResult) -> None:
    assert round(unpowered.metrics["max_depth_m"], 2) == 200.38
    assert round(powered.metrics["max_depth_m"], 2) == 533.71
    assert unpowered.metrics["bases_laid"] == 1
    assert powered.metrics["bases_laid"] == 5


def test_an_unpowered_base_never_charges(unpowered: RunResult) -> None:
    assert not [ev for ev in unpowered.events if ev.kind == "recharge"]
    assert unpowered.metrics["energy_recharged_wh"] == 0.0


def test_no_pack_ever_holds_more_than_its_capacity(powered: RunResult) -> None:
    levels = [ev.fields["energy_left_wh"] for ev in powered.events if "energy_left_wh" in ev.fields]
    assert levels and max(levels) <= 4.0 + 1e-9
    assert powered.metrics["energy_recharged_wh"] > 0.0


def test_every_session_is_at_a_powered_base_and_within_its_closed_form(powered: RunResult) -> None:
    laid = {ev.fields["base"] for ev in powered.events if ev.kind == "base_laid"}
    sessions = [ev for ev in powered.events if ev.kind == "recharge"]
    assert sessions
    survival_w = 0.5
    for ev in sessions:
        f = ev.fields
        assert f["base"] in laid | {"base1"}
        assert (f["source"] == "surface") == (f["base"] == "base1")
        assert f["power_w"] <= 10.0 + 1e-12   # charge_power_w
        hours = f["duration_s"] / 3600.0
        assert f["recharged_wh"] <= max(0.0, f["power_w"] - survival_w) * hours + 1e-9
        assert f["loads_wh"] <= min(f["power_w"], survival_w) * hours + 1e-9


def test_a_primary_pack_on_a_charger_takes_no_charge_but_its_loads_are_carried(tube: Path) -> None:
    run = simulate(load_scenario(tube, [*SMALL_PACKS, *POWERED, "robots.battery_kind=primary"]))
    sessions = [ev for ev in run.events if ev.kind == "recharge"]
    assert sessions
    assert all(ev.fields["recharged_wh"] == 0.0 for ev in sessions)
    assert sum(ev.fields["loads_wh"] for ev in sessions) > 0.0
    assert run.metrics["energy_recharged_wh"] == 0.0


def test_no_robot_below_the_retire_threshold_is_called_forward(powered: RunResult) -> None:
    retire = [ev for ev in powered.events if ev.kind == "reserve_called" and ev.fields["reason"] == "retire to charge"]
    assert all(ev.fields["energy_left_wh"] <= 2.5 for ev in retire)
    forward = [ev for ev in powered.events if ev.kind == "reserve_called"
               and ev.fields["reason"] not in ("retire to charge", "leapfrog")]
    assert forward
    assert all(ev.fields["energy_left_wh"] > 2.5 for ev in forward)


def test_the_robots_a_base_frees_park_next_to_the_newest_base(powered: RunResult) -> None:
    legs = [ev for ev in powered.events if ev.kind == "transit" and ev.fields.get("reason") == "depot"]
    assert legs
    laid = [(ev.t, ev.fields["at"]) for ev in powered.events if ev.kind == "base_laid"]
    for ev in legs:
        newest = [at for t, at in laid if t <= ev.t][-1]
        assert abs(ev.fields["to"][0] - newest[0]) < abs(ev.fields["from"][0] - newest[0]) + 1e-9


@pytest.mark.parametrize(("sets", "key"), [
    (["relays.bases.strategy=fly_forward", "relays.bases.reserve_follow=false", *POWERED], "relays.bases.power"),
    (["relays.bases.strategy=fly_forward"], "relays.bases.reserve_follow"),
])
def test_power_and_a_following_reserve_need_the_reserve_strategy(tube: Path, sets: list[str], key: str) -> None:
    from spherex_des.scenario.errors import ScenarioError

    with pytest.raises(ScenarioError, match=key.replace(".", r"\.")):
        load_scenario(tube, [*SMALL_PACKS, *sets])
