"""``spherex-des budget link`` and ``budget transfer``."""

from __future__ import annotations

import json

import pytest

from spherex_des.cli import main
from spherex_des.comms.analysis.pipeline import pipeline_time_s


def run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out = capsys.readouterr()
    return code, out.out, out.err


def test_budget_link_prints_the_consistent_budget_and_the_paper_one(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, _ = run(capsys, "budget", "link")
    assert code == 0 and "consistent" in out and "62.7 m" in out and "76.00" in out and "pointing loss" in out
    code, out, _ = run(capsys, "budget", "link", "--paper")
    assert code == 0 and "range_m" in out and "498.2" in out and "94.00" in out and "pointing loss" in out
    code, out, _ = run(capsys, "budget", "link", "--paper", "--json", "--tx-power-dbm", "31")
    data = json.loads(out)
    assert data["budget"] == "paper" and data["differs_from_consistent"]
    assert data["max_path_loss_db"] == pytest.approx(100.0)
    assert data["range_m"] == pytest.approx(498.195 * 10 ** (6 / 20), rel=1e-4)  # +6 dB: range x 1.995
    code, out, _ = run(capsys, "budget", "link", "--json")
    data = json.loads(out)
    assert data["budget"] == "consistent" and data["range_m"] == pytest.approx(62.719, rel=1e-4)
    assert any("pointing" in line for line in data["differs_from_paper"])


def test_budget_transfer_analytic_and_simulated(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, _ = run(capsys, "budget", "transfer", "--hops", "5", "--size-bytes", "20000", "--rate-bps", "20000",
                       "--channel", "per_link", "--no-half-duplex", "--json")
    data = json.loads(out)
    assert code == 0 and data["packets"] == 157
    assert data["analytic_time_s"] == pytest.approx(pipeline_time_s(5, 20000, 1024, 20000.0))
    # a full-duplex channel per link, simulated, is the pipelined closed form
    assert data["time_s"] == pytest.approx(data["analytic_time_s"], abs=1e-9)
    assert data["events"] > 0 and data["wall_time_s"] >= 0
    code, out, _ = run(capsys, "budget", "transfer", "--hops", "2-4", "--size-bytes", "5000", "--json")
    rows = json.loads(out)
    assert [r["hops"] for r in rows] == [2, 3, 4]
    # the bundled rate: VHT MCS 9 (4.33 bit/s/Hz) over 20 kHz at 5 m
    assert rows[0]["rate_bps"] == pytest.approx(20e3 * 260 / 3 / 20, rel=1e-9)
    assert "VHT MCS 9" in rows[0]["rate_from"]


def test_budget_transfer_answers_with_the_bundled_channel_and_orders_the_models(
        capsys: pytest.CaptureFixture[str]) -> None:
    # the fast test of the slow one below: the same 20 hops and relations between the models, a 16 KiB message
    size = 16 * 2**10
    code, out, _ = run(capsys, "budget", "transfer", "--hops", "20", "--size", "16KiB", "--rate-bps", "229745.08",
                       "--json")
    data = json.loads(out)
    assert code == 0 and data["answer"] == "channel" and data["size_bytes"] == size
    models = data["models"]
    assert data["time_s"] == models["channel"]["time_s"]
    assert models["pipelined"]["time_s"] == pytest.approx(pipeline_time_s(20, size, 1024, 229745.08), rel=1e-12)
    assert models["bucket_brigade"]["time_s"] == pytest.approx(20 * 8 * size / 229745.08, rel=1e-12)
    assert models["shared_band_all_send"]["time_s"] == pytest.approx(210 * 8 * size / 229745.08, rel=1e-12)
    assert models["channel"]["time_s"] > models["pipelined"]["time_s"]
    assert models["channel_all_send"]["time_s"] >= models["shared_band_all_send"]["time_s"] * (1 - 1e-9)
    assert all(m["name"] and m["method"] in ("simulated", "closed form") for m in models.values())
    code, out, _ = run(capsys, "budget", "transfer", "--hops", "3", "--size", "64kB")
    assert code == 0 and "64000 B" in out and "bucket brigade" in out and "shared band" in out
    assert "pipelined" in out and "answer" in out


@pytest.mark.slow   # about 2 minutes of CPU: the burst engine moves 8,192 packets over 20 hops of one band, twice
@pytest.mark.timeout(900)   # a shared machine triples its wall time
def test_budget_transfer_answers_with_the_bundled_channel_and_names_every_model(
        capsys: pytest.CaptureFixture[str]) -> None:
    code, out, _ = run(capsys, "budget", "transfer", "--hops", "20", "--size", "1MiB", "--rate-bps", "229745.08",
                       "--json")
    data = json.loads(out)
    assert code == 0 and data["answer"] == "channel" and data["size_bytes"] == 2**20
    models = data["models"]
    assert data["time_s"] == models["channel"]["time_s"]
    # 36.6 s pipelined over a channel per link, 730 s the bucket brigade; the shared band takes longer
    assert models["pipelined"]["time_s"] == pytest.approx(pipeline_time_s(20, 2**20, 1024, 229745.08), rel=1e-12)
    assert models["pipelined"]["time_s"] == pytest.approx(36.6, abs=0.05)
    assert models["bucket_brigade"]["time_s"] == pytest.approx(20 * 8 * 2**20 / 229745.08, rel=1e-12)
    assert models["shared_band_all_send"]["time_s"] == pytest.approx(210 * 8 * 2**20 / 229745.08, rel=1e-12)
    assert models["channel"]["time_s"] > models["pipelined"]["time_s"]
    assert models["channel_all_send"]["time_s"] >= models["shared_band_all_send"]["time_s"] * (1 - 1e-9)
    assert all(m["name"] and m["method"] in ("simulated", "closed form") for m in models.values())
    code, out, _ = run(capsys, "budget", "transfer", "--hops", "3", "--size", "1MB")
    assert code == 0 and "1000000 B" in out and "bucket brigade" in out and "shared band" in out
    assert "pipelined" in out and "answer" in out


def test_budget_transfer_table(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, _ = run(capsys, "budget", "transfer", "--hops", "2-3", "--size-bytes", "3000", "--simulate")
    assert code == 0 and "every" in out and "simulated" in out and "answer" in out


@pytest.mark.parametrize(("text", "size"), [("1MB", 10**6), ("1MiB", 2**20), ("512kB", 512_000), ("2KiB", 2048),
                                            ("4096", 4096), ("4096B", 4096), ("1.5MB", 1_500_000), ("1 GiB", 2**30)])
def test_sizes_take_units(text: str, size: int) -> None:
    from spherex_des.commands.budget_transfer import parse_size

    assert parse_size(text) == size


@pytest.mark.parametrize(("argv", "option"), [
    (["--hops", "0"], "--hops"), (["--hops", "x"], "--hops"), (["--hops", "5-2"], "--hops"),
    (["--hops", "2", "--rate-bps", "-1"], "--rate-bps"), (["--hops", "2", "--size-bytes", "0"], "--size-bytes"),
    (["--hops", "2", "--size", "1XB"], "--size"), (["--hops", "2", "--size", "0.5B"], "--size"),
    (["--hops", "2", "--size", "MB"], "--size"), (["--hops", "2", "--size", "1MB", "--size-bytes", "5"], "--size"),
    (["--hops", "2", "--hop-m", "0"], "--hop-m"), (["--hops", "2", "--hop-m", "1e9"], "--hop-m")])
def test_budget_transfer_bad_input(capsys: pytest.CaptureFixture[str], argv: list[str], option: str) -> None:
    code, _, err = run(capsys, "budget", "transfer", *argv)
    assert code == 2 and option in err and "Traceback" not in err


def test_budget_transfer_energy_against_the_closed_form(capsys: pytest.CaptureFixture[str]) -> None:
    """Whole messages, one link on the air at a time: each hop holds the band alone for its message time."""
    code, out, _ = run(capsys, "budget", "transfer", "--hops", "3", "--size-bytes", "20000", "--rate-bps", "20000",
                       "--fidelity", "message", "--json")
    assert code == 0
    row = json.loads(out)
    hop_s = row["time_s"] / 3   # the whole-message brigade: three equal hops one after the other
    assert row["time_s"] == pytest.approx(row["models"]["bucket_brigade"]["time_s"])
    p = row["radio_power"]
    assert (p["model"], p["tx_full_w"], p["tx_fixed_w"], p["rx_w"]) == ("on_air", 1.5, 0.3, 0.5)
    # on_air at the whole band: the full-band draw for the time on the air, by each of the three senders
    assert row["tx_wh"] == pytest.approx(3 * 1.5 * hop_s / 3600.0, rel=1e-12)
    # two robots receive (the base draws nothing), each for one hop's time on the air
    assert row["rx_wh"] == pytest.approx(2 * 0.5 * hop_s / 3600.0, rel=1e-12)
    code, out, _ = run(capsys, "budget", "transfer", "--hops", "3", "--size-bytes", "20000", "--rate-bps", "20000",
                       "--fidelity", "message")
    assert f"radio energy: {row['tx_wh']:.4g} Wh sent, {row['rx_wh']:.4g} Wh received" in out


def test_budget_transfer_energy_of_every_robot_sending_is_more(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, _ = run(capsys, "budget", "transfer", "--hops", "2-3", "--size-bytes", "5000", "--rate-bps", "20000",
                       "--json")
    rows = json.loads(out)
    for row in rows:
        one, every = row["models"]["channel"], row["models"]["channel_all_send"]
        assert every["tx_wh"] > one["tx_wh"] > 0.0 and every["rx_wh"] > one["rx_wh"] > 0.0
        assert (row["tx_wh"], row["rx_wh"]) == (one["tx_wh"], one["rx_wh"])
    code, out, _ = run(capsys, "budget", "transfer", "--hops", "1-2", "--size-bytes", "5000", "--rate-bps", "20000")
    assert code == 0 and "radio energy of the answer (Wh sent / received): 1 hop " in out and ", 2 hops " in out
