"""Input that must get exit 2, not a traceback: over-long paths, markup and mathtext in user text, corrupt sweep
stores and run directories."""

from __future__ import annotations

import random
import shutil
import sqlite3
from pathlib import Path

import pytest

from spherex_des.cli import main
from spherex_des.scenario.errors import ScenarioError
from spherex_des.sweep.store import ResultStore

TINY = ["--set", "cave.resolution_m=0.1", "--set", "robots.count=3", "--set", "mission.max_iterations=2"]


def cli(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str]:
    code = main(list(argv))
    out = capsys.readouterr()
    assert "Traceback" not in out.err
    return code, out.out + out.err


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("runs") / "tiny"
    assert main(["run", "paper_case1", "--quiet", *TINY, "--out", str(out)]) == 0
    return out


def test_over_long_paths_are_bad_input(tmp_path: Path, capsys: pytest.CaptureFixture[str], run_dir: Path) -> None:
    long_name = tmp_path / ("a" * 300)
    deep = tmp_path.joinpath(*(["b" * 40] * 150))   # 6150 characters: past PATH_MAX
    for out in (long_name, deep):
        code, text = cli(capsys, "run", "paper_case1", "--quiet", *TINY, "--out", str(out))
        assert code == 2 and "--out: cannot use the directory: File name too long" in text
    for argv in (["validate", str(long_name)], ["validate", "a" * 300], ["report", str(long_name)],
                 ["compare", str(long_name), str(run_dir)]):
        code, text = cli(capsys, *argv)
        assert code == 2 and "File name too long" in text and "characters)" in text   # the path, shortened


def test_terminal_markup_in_user_text_prints_literally(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "x[/y]"
    code, text = cli(capsys, "run", "paper_case1", "--quiet", *TINY, "--out", str(out))
    assert code == 0 and f"run directory: {out}" in text
    spec = tmp_path / "sweep.yaml"
    spec.write_text('name: "[/bold]"\nscenario: paper_case1\nparameters:\n  robots.count: [2]\nfixed:\n'
                    "  cave.resolution_m: 0.1\n  mission.max_iterations: 1\nreplications: 1\nseed: 1\n")
    code, text = cli(capsys, "sweep", str(spec), "--executor", "serial", "--out", str(tmp_path / "sweep"))
    assert code == 2 and "[/bold]" in text   # refused by the name pattern, and the name is printed as written


def test_mathtext_in_a_directory_name_is_plotted_literally(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                                           run_dir: Path) -> None:
    odd = tmp_path / "m$\\bad{$"
    shutil.copytree(run_dir, odd)
    code, _ = cli(capsys, "compare", str(odd), str(run_dir), "--out", str(tmp_path / "cmp"))
    assert code == 0 and (tmp_path / "cmp" / "compare_progress.png").is_file()


@pytest.mark.parametrize("damage", ["garbage", "half", "foreign"])
def test_a_corrupt_results_store_is_named(tmp_path: Path, damage: str) -> None:
    good = tmp_path / "good.sqlite"
    with ResultStore(good) as store:
        store.set_meta("spec", "x" * 20_000)   # a few pages, so that half a file is a broken one
    path = tmp_path / "results.sqlite"
    if damage == "garbage":
        path.write_bytes(random.Random(1).randbytes(5000))
    elif damage == "half":
        path.write_bytes(good.read_bytes()[: good.stat().st_size // 2])
    else:
        db = sqlite3.connect(path)
        db.execute("CREATE TABLE runs (a, b)")
        db.commit()
        db.close()
    with pytest.raises(ScenarioError, match=r"results\.sqlite: not a sweep results database"):
        ResultStore(path)


def test_a_directory_where_a_report_file_goes_is_bad_input(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                                           run_dir: Path) -> None:
    target = tmp_path / "run"
    shutil.copytree(run_dir, target)
    (target / "progress.png").mkdir()
    code, text = cli(capsys, "report", str(target))
    assert code == 2 and "Is a directory" in text and "progress.png" in text


def damaged_copies(run_dir: Path, root: Path) -> list[tuple[str, Path]]:
    """A copy of ``run_dir`` per file and per damage: emptied, cut in half, garbled, removed."""
    out = []
    for f in sorted(p.relative_to(run_dir) for p in run_dir.rglob("*") if p.is_file()):
        data = (run_dir / f).read_bytes()
        for damage, new in (("empty", b""), ("half", data[: len(data) // 2]),
                            ("garbled", data[: len(data) // 3] + b"{[\xff\xfe" + data[len(data) // 3 + 4:]),
                            ("removed", None)):
            copy = root / f"{str(f).replace('/', '_')}-{damage}"
            shutil.copytree(run_dir, copy)
            if new is None:
                (copy / f).unlink()
            else:
                (copy / f).write_bytes(new)
            out.append((str(f), copy))
    return out


@pytest.mark.slow
def test_every_damaged_run_file_gives_a_report_or_names_the_file(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                                                 run_dir: Path) -> None:
    for name, copy in damaged_copies(run_dir, tmp_path):
        for argv in (["report", str(copy)], ["compare", str(copy), str(run_dir), "--out", str(copy / "cmp")]):
            code, text = cli(capsys, *argv)
            assert code in (0, 2), (name, copy.name, text[-500:])
            assert code == 0 or Path(name).name in text, (name, copy.name, text[-500:])


@pytest.mark.parametrize("address", ["foo", "tcp://", "tcp://localhost:99999", "inproc://x", "tcp://[::1", ":::",
                                     "tcp://host:8786/path", "tcp://host:0"])
def test_a_bad_scheduler_address_is_named(address: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    spec = tmp_path / "sweep.yaml"
    spec.write_text("name: s\nscenario: paper_case1\nparameters:\n  robots.count: [2]\nreplications: 1\n")
    code, text = cli(capsys, "sweep", str(spec), "--scheduler", address, "--out", str(tmp_path / "out"))
    assert code == 2 and "--scheduler:" in text and "expected tcp://HOST:PORT or tls://HOST:PORT" in text
    assert not (tmp_path / "out").exists()


def test_good_scheduler_addresses_pass_the_check() -> None:
    from spherex_des.commands.sweep import scheduler_address_problem

    assert [scheduler_address_problem(a) for a in ("tcp://10.0.0.5:8786", "tls://[::1]:8786", "tcp://host:1")] == \
        ["", "", ""]


def test_an_unreachable_scheduler_is_bad_input_and_leaves_nothing(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                                                  monkeypatch: pytest.MonkeyPatch) -> None:
    from spherex_des.sweep import dask_cluster

    monkeypatch.setattr(dask_cluster, "CONNECT_TIMEOUT_S", 1.0)   # nothing listens on port 1 of the loopback
    spec = tmp_path / "sweep.yaml"
    spec.write_text("name: s\nscenario: paper_case1\nparameters:\n  robots.count: [2]\nreplications: 1\nseed: 1\n")
    code, text = cli(capsys, "sweep", str(spec), "--scheduler", "tcp://127.0.0.1:1", "--out", str(tmp_path / "o"))
    assert code == 2 and "--scheduler: cannot reach a Dask scheduler at tcp://127.0.0.1:1" in text
    assert "Traceback" not in text
    # the scheduler is reached before anything is written: no spec copy, no empty store, no tables
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize("config", [{}, {"distributed.comm.tls.ca-file": "/nonexistent/ca.pem",
                                         "distributed.comm.tls.client.cert": "/nonexistent/client.pem"}])
def test_a_tls_scheduler_without_usable_certificates_is_bad_input(config: dict[str, str], tmp_path: Path,
                                                                  capsys: pytest.CaptureFixture[str]) -> None:
    import dask

    spec = tmp_path / "sweep.yaml"
    spec.write_text("name: s\nscenario: paper_case1\nparameters:\n  robots.count: [2]\nreplications: 1\nseed: 1\n")
    with dask.config.set(config):
        code, text = cli(capsys, "sweep", str(spec), "--scheduler", "tls://127.0.0.1:1", "--out", str(tmp_path / "o"))
    assert code == 2 and "--scheduler:" in text and "distributed.comm.tls" in text, text[-800:]
    assert "Traceback" not in text and not (tmp_path / "o").exists()


@pytest.mark.parametrize("name", ["timeseries.csv", "events.jsonl", "metrics.json"])
def test_a_huge_line_in_a_run_file_names_the_file(name: str, tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                                  run_dir: Path) -> None:
    copy = tmp_path / "run"
    shutil.copytree(run_dir, copy)
    (copy / name).write_bytes((copy / name).read_bytes() + b"9" * 200_000 + b"\n")
    for argv in (["report", str(copy)], ["compare", str(copy), str(run_dir), "--no-plots"]):
        code, text = cli(capsys, *argv)
        assert code == 2 and name in text, text[-500:]
