"""``spherex-des report SWEEP_DIR``: metric-vs-parameter pictures with intervals and a self-contained page."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from spherex_des.cli import main

PNG = b"\x89PNG\r\n\x1a\n"


def test_sweep_report_draws_every_metric(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    spec = tmp_path / "spec.yaml"
    spec.write_text("scenario: paper_case2\nparameters: {robots.count: [2, 3]}\nreplications: 2\nseed: 5\n"
                    "fixed: {cave.resolution_m: 0.1, mission.max_iterations: 2}\n"
                    "metrics: [coverage_fraction, max_depth_m]\n")
    out = tmp_path / "sweep"
    assert main(["sweep", str(spec), "--executor", "serial", "--out", str(out)]) == 0
    capsys.readouterr()
    assert main(["report", str(out)]) == 0
    printed = capsys.readouterr().out
    for name in ("sweep_coverage_fraction.png", "sweep_max_depth_m.png", "report.html"):
        assert str(out / name) in printed
    for png in out.glob("sweep_*.png"):
        data = png.read_bytes()
        assert data.startswith(PNG) and len(data) > 10_000
    html = (out / "report.html").read_text()
    assert "paper_case2 sweep" in html and "robots.count" in html
    assert not re.search(r"""src=['"](?!data:)""", html)  # every image is embedded
