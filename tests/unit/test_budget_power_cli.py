"""``spherex-des budget power``: the line's power per cable length against a hand calculation, bad input."""

from __future__ import annotations

import json

import pytest

from spherex_des.cli import main


def test_json_rows_match_the_hand_calculation(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["budget", "power", "--length-m", "300", "--length-m", "5000", "--robots", "20", "--json",
                 "--set", "robots.battery_kind=rechargeable", "--set", "relays.bases.retire_energy_wh=15"]) == 0
    short, far = json.loads(capsys.readouterr().out)
    # 300 m of AWG 30 (0.3386 ohm/m): loop 203.16 ohm; V/2R = 0.98 A > 0.5 A, so 400 x 0.5 - 0.25 x 203.16
    assert short["loop_ohm"] == pytest.approx(203.16)
    assert short["current_a"] == 0.5
    assert short["line_power_w"] == pytest.approx(149.21)
    assert short["bases"] == 1
    assert short["robot_power_w"] == 149.21 / 20
    # 5 km: 3,386 ohm, 400^2 / (4 x 3386) = 11.813 W over 17 bases, 0.591 W each of 20 robots
    assert far["line_power_w"] == pytest.approx(11.8133, rel=1e-4)
    assert far["max_power_w"] == pytest.approx(far["line_power_w"])
    assert far["bases"] == 17
    assert far["robot_power_w"] == pytest.approx(11.8133 / 20, rel=1e-4)
    # 50 Wh Li-ion pack from 15 Wh with 0.5 W of loads carried: 35 Wh / (0.5907 - 0.5) W
    assert far["charge_time_s"] == pytest.approx(3600.0 * 35.0 / (11.8133 / 20 - 0.5), rel=1e-3)


def test_a_charger_that_cannot_carry_the_loads_never_charges(capsys: pytest.CaptureFixture[str]) -> None:
    args = ["--length-m", "5000", "--robots", "100", "--set", "robots.battery_kind=rechargeable"]
    assert main(["budget", "power", *args, "--json"]) == 0
    (row,) = json.loads(capsys.readouterr().out)
    assert row["robot_power_w"] < 0.5
    assert (row["charge_time_s"], row["loads_carried"]) == (None, False)
    assert "never charges: the share does not carry the 0.5 W survival loads" in _text(args, capsys)


def test_the_default_is_one_robot_alone_on_the_line(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["budget", "power", "--length-m", "5000", "--json"]) == 0
    (row,) = json.loads(capsys.readouterr().out)
    # 11.81 W at 5 km, more than the 10 W charger: one robot takes its charger's rating
    assert row["robots"] == 1
    assert row["robot_power_w"] == 10.0
    # the default primary cells take no charge; the base carries their 0.5 W survival loads
    assert (row["rechargeable"], row["charge_time_s"], row["loads_carried"]) == (False, None, True)
    assert "primary cells take no charge; the share carries the 0.5 W" in _text(["--length-m", "5000"], capsys)
    # a rechargeable 50 Wh pack from retire_energy_wh (15 Wh) at 10 - 0.5 W
    assert main(["budget", "power", "--length-m", "5000", "--json", "--set", "robots.battery_kind=rechargeable",
                 "--set", "relays.bases.retire_energy_wh=15"]) == 0
    (row,) = json.loads(capsys.readouterr().out)
    assert row["charge_time_s"] == pytest.approx(3600.0 * 35.0 / 9.5)


def _text(args: list[str], capsys: pytest.CaptureFixture[str]) -> str:
    assert main(["budget", "power", *args]) == 0
    return " ".join(capsys.readouterr().out.split())


def test_more_robots_than_charge_slots_share_among_the_slots(capsys: pytest.CaptureFixture[str]) -> None:
    assert "each of 50 (charge_slots)" in _text(["--length-m", "300", "--robots", "400",
                                                  "--set", "relays.bases.charge_slots=50"], capsys)
    assert main(["budget", "power", "--length-m", "300", "--robots", "400", "--json",
                 "--set", "relays.bases.charge_slots=50"]) == 0
    (row,) = json.loads(capsys.readouterr().out)
    assert (row["robots"], row["robots_asked"]) == (50, 400)
    assert row["robot_power_w"] == pytest.approx(149.21 / 50, rel=1e-4)


def test_a_bad_length_is_refused_naming_the_option(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["budget", "power", "--length-m", "-3"]) == 2
    assert "--length-m" in capsys.readouterr().err
