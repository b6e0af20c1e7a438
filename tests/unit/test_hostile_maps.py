"""Map files that are not what they claim: special files, huge files, bad PGM headers, decompression bombs."""

from __future__ import annotations

import os
import struct
import subprocess
import sys
import zlib
from pathlib import Path

import pytest

from spherex_des import load_scenario
from spherex_des.cave.map_import import MAX_IMAGE_PIXELS
from spherex_des.scenario.errors import ScenarioError


def map_issue(map_yaml: Path | str, *extra: str) -> str:
    """The one error validation gives for ``map_yaml`` (it names ``cave.map_yaml``)."""
    with pytest.raises(ScenarioError) as info:
        load_scenario("paper_case1", ["cave.generator=map_file", f"cave.map_yaml={map_yaml}", *extra])
    issues = [i for i in info.value.issues if i.path == "cave.map_yaml"]
    assert len(issues) == 1, info.value.render()
    return issues[0].message


def yaml_for(tmp_path: Path, image: str) -> Path:
    path = tmp_path / "map.yaml"
    path.write_text(f"image: {image}\nresolution: 0.1\norigin: [0, 0, 0]\n")
    return path


def png(width: int, height: int) -> bytes:
    """A PNG whose header claims ``width x height`` 8-bit grey pixels, with a few bytes of data."""
    def chunk(tag: bytes, data: bytes) -> bytes:
        return struct.pack(">I", len(data)) + tag + data + struct.pack(">I", zlib.crc32(tag + data) & 0xFFFFFFFF)
    header = struct.pack(">IIBBBBB", width, height, 8, 0, 0, 0, 0)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", header) + chunk(b"IDAT", zlib.compress(b"\x00" * 1000))
            + chunk(b"IEND", b""))


@pytest.mark.timeout(30)
def test_special_files_are_refused_before_they_are_read(tmp_path: Path) -> None:
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    assert map_issue("/dev/zero").endswith("/dev/zero: map YAML is not a regular file")
    assert map_issue(fifo).endswith("fifo: map YAML is not a regular file")   # opening it would block
    assert map_issue(tmp_path).endswith(": map YAML is not a regular file")
    assert map_issue(yaml_for(tmp_path, "/dev/zero")).endswith("/dev/zero: map image is not a regular file")
    assert map_issue(yaml_for(tmp_path, "fifo")).endswith("fifo: map image is not a regular file")


def test_files_over_the_size_limits_are_refused(tmp_path: Path) -> None:
    big_yaml = tmp_path / "big.yaml"
    with big_yaml.open("wb") as fh:
        fh.truncate(2 << 20)   # sparse: nothing is written
    assert "map YAML is 2097152 bytes; the limit is 1048576 bytes" in map_issue(big_yaml)
    big_image = tmp_path / "big.pgm"
    with big_image.open("wb") as fh:
        fh.truncate(65 << 20)
    assert "map image is 68157440 bytes; the limit is 67108864 bytes" in map_issue(yaml_for(tmp_path, "big.pgm"))
    not_text = tmp_path / "bin.yaml"
    not_text.write_bytes(b"\xff\xfe\x00image")
    assert map_issue(not_text).endswith("map YAML is not UTF-8 text")


@pytest.mark.parametrize("maxval", ["0", "65536", "-5", "1e9", "abc"])
def test_a_bad_pgm_maxval_is_a_bad_image(tmp_path: Path, maxval: str) -> None:
    (tmp_path / "a.pgm").write_bytes(f"P5\n4 4\n{maxval}\n".encode() + bytes(range(16)))
    assert "a.pgm: not a readable PGM/PNG image" in map_issue(yaml_for(tmp_path, "a.pgm"))


@pytest.mark.parametrize("name, data", [
    ("bomb.png", png(100_000, 100_000)),                # 1e10 pixels in a 1 kB file (Pillow's own error)
    ("wide.png", png(20_000, 10_000)),                  # 2e8 pixels: over our limit, under Pillow's
    ("bomb.pgm", b"P5\n30000 30000\n255\n" + bytes(1000)),   # a header that claims 9e8 pixels
])
def test_decompression_bombs_are_refused_from_the_header(tmp_path: Path, name: str, data: bytes) -> None:
    (tmp_path / name).write_bytes(data)
    message = map_issue(yaml_for(tmp_path, name))
    assert f"{MAX_IMAGE_PIXELS} pixels" in message and message.startswith(str(tmp_path / name))


@pytest.mark.timeout(60)
def test_the_command_exits_2_naming_the_key(tmp_path: Path) -> None:
    (tmp_path / "a.pgm").write_bytes(b"P5\n4 4\n0\n" + bytes(16))
    for target in ("/dev/zero", str(yaml_for(tmp_path, "a.pgm"))):
        res = subprocess.run([sys.executable, "-m", "spherex_des", "validate", "paper_case1", "--set",
                              "cave.generator=map_file", "--set", f"cave.map_yaml={target}"],
                             capture_output=True, text=True, timeout=50, check=False)
        assert res.returncode == 2, res.stderr
        assert "cave.map_yaml" in res.stdout + res.stderr and "Traceback" not in res.stderr


@pytest.mark.parametrize("line", ["resolution: 1" + "0" * 400, "origin: [1" + "0" * 400 + ", 0, 0]",
                                  "free_thresh: -1" + "0" * 400, "origin: [0, 0, 1" + "0" * 400 + "]"])
def test_integers_too_large_for_a_float_in_a_map_yaml_are_bad_input(tmp_path: Path, line: str) -> None:
    path = tmp_path / "map.yaml"
    fields = {"image": "m.pgm", "resolution": "0.1", "origin": "[0, 0, 0]"}
    key = line.split(":")[0]
    fields[key] = line.split(": ", 1)[1]
    path.write_text("".join(f"{k}: {v}\n" for k, v in fields.items()))
    (tmp_path / "m.pgm").write_bytes(b"P5\n4 4\n255\n" + bytes([254]) * 16)
    assert key in map_issue(path)


@pytest.mark.parametrize(("line", "key"), [("origin: [1.0e+308, 1.0e+308, 0]", "origin"),   # fuzz case 3564, seed 0
                                           ("origin: [-1.5e+5, 0, 0]", "origin"),
                                           ("origin: [0, 200000, 0]", "origin"),
                                           ("resolution: 1.0e-320", "resolution"),
                                           ("resolution: 11", "resolution")])
def test_a_map_origin_or_cell_size_past_its_bounds_is_bad_input(tmp_path: Path, line: str, key: str) -> None:
    path = tmp_path / "map.yaml"
    fields = {"image": "m.pgm", "resolution": "0.1", "origin": "[0, 0, 0]"}
    fields[key] = line.split(": ", 1)[1]
    path.write_text("".join(f"{k}: {v}\n" for k, v in fields.items()))
    (tmp_path / "m.pgm").write_bytes(b"P5\n4 4\n255\n" + bytes([254]) * 16)
    message = map_issue(path, "cave.entrance_xy_m=[0.5,1.0]")
    assert f"'{key}'" in message, message
