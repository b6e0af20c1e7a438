"""``spherex-des budget hops``: JSON keys, the Fig. 3 table, bad input."""

from __future__ import annotations

import json

import pytest

from spherex_des.cli import main

KEYS = {"hops", "total_distance_m", "delta_v_per_hop_mps", "delta_v_total_mps", "flight_time_s", "apex_m"}


def test_json_one_distance(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["budget", "hops", "--body", "moon", "--distance-m", "1", "--json"]) == 0
    obj = json.loads(capsys.readouterr().out)
    assert set(obj) == KEYS
    assert obj["hops"] == 546
    assert obj["total_distance_m"] == 546.0
    assert obj["apex_m"] == pytest.approx(0.25)


def test_json_several_distances_is_one_object_of_columns(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["budget", "hops", "--gravity-mps2", "1.62", "--distance-m", "1,100", "--json"]) == 0
    obj = json.loads(capsys.readouterr().out)
    assert set(obj) == KEYS | {"distance_m"}
    assert obj["distance_m"] == [1.0, 100.0]
    assert obj["hops"] == [546, 54]


def test_table_reproduces_fig3(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["budget", "hops", "--body", "mars", "--distance-m", "1,2,5,10,20,50,100"]) == 0
    out = capsys.readouterr().out
    assert "361" in out and "3,600" in out and "mars" in out


def test_ceiling_flattens_the_hop(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["budget", "hops", "--distance-m", "7", "--ceiling-m", "1.5", "--json"]) == 0
    obj = json.loads(capsys.readouterr().out)
    assert obj["apex_m"] == pytest.approx(1.1)
    assert obj["hops"] < 206


@pytest.mark.parametrize(
    ("argv", "words"),
    [
        (["--distance-m", "7,x"], "--distance-m"),
        (["--distance-m", "-1"], "--distance-m"),
        (["--distance-m", "7", "--ceiling-m", "0.3"], "--ceiling-m"),
        (["--distance-m", "7", "--propellant-kg", "3"], "--propellant-kg"),
        (["--distance-m", "7", "--isp-s", "0"], "--isp-s"),
        (["--distance-m", "7", "--body", "moon", "--gravity-mps2", "2"], "not allowed"),
    ],
)
def test_bad_input_exits_2(argv: list[str], words: str, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["budget", "hops", *argv]) == 2
    err = capsys.readouterr().err
    assert words in err
    assert "Traceback" not in err
