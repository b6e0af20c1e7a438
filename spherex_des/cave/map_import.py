"""Import of occupancy maps in the ROS ``map_server`` format (image + YAML).

The YAML file names the image and how to read it::

    image: tube.pgm          # PGM or PNG, relative to the YAML file
    resolution: 0.05         # m per pixel
    origin: [-10.0, -4.0, 0.0]   # map-frame pose of the lower-left pixel (x m, y m, yaw rad)
    negate: 0                # 0: white is free; 1: black is free
    occupied_thresh: 0.65    # occupancy probability above which a pixel is rock
    free_thresh: 0.196       # below which it is free; in between it is unknown
    mode: trinary            # optional; trinary and scale are read alike here

A pixel of value ``p`` (0..255, first channel, alpha ignored) has occupancy
``(255 - p) / 255`` (``negate: 0``) or ``p / 255`` (``negate: 1``).  Unknown pixels are treated
as rock in the ground truth (nothing is known to be there to land on).  The image's first row
is the top of the map (largest y), as in ``map_server``.  Only ``yaw = 0`` is supported.

Every problem with the files raises :class:`MapFileError` with a message that names the file
and the key.
"""

from __future__ import annotations

import math
import os
import stat
import warnings
from pathlib import Path
from typing import Any, Final

import numpy as np
import numpy.typing as npt
import yaml

from spherex_des.cave.grid import CaveMap, GridGeometry


class MapFileError(ValueError):
    """A map file is missing, unreadable or inconsistent."""


#: Largest map YAML read, B (a map_server YAML is a few lines; anything larger is not one).
MAX_YAML_BYTES: Final = 1 << 20

#: Largest map image read, B (a 2e8-pixel 8-bit PGM, the cell limit of generated caves, is 191 MiB raw; a
#: 64 MiB file holds 6.7e7 raw pixels, a 8 km x 8 km tube at 1 m, or far more compressed in a PNG).
MAX_IMAGE_BYTES: Final = 64 << 20

#: Most pixels a map image may have (checked from its header before it is decoded, so that a small compressed
#: file that expands to gigabytes is refused): 1.5e8, under the 2e8 cells of generated caves and under
#: Pillow's own decompression-bomb error (at 1.8e8 pixels), so that the message is ours.
MAX_IMAGE_PIXELS: Final = 150_000_000

#: Cell sizes a map YAML may give, m: 0.1 mm is finer than any lidar or photogrammetry map of a tube floor
#: (assumed); 10 m is ``cave.resolution_m``'s own upper bound (coarser than any robot or obstacle).  Within
#: them, and with :data:`MAX_ORIGIN_M`, a point's cell index is a finite number.
MIN_RESOLUTION_M: Final = 1e-4
MAX_RESOLUTION_M: Final = 10.0

#: Largest distance of the map origin's x or y from the frame's zero, m: the 100 km bound of
#: ``cave.entrance_xy_m``, which lies in the same frame (assumed: a tube's map is drawn near its frame's zero,
#: as ``map_server`` maps are).
MAX_ORIGIN_M: Final = 1e5


def check_regular_file(path: Path, what: str, max_bytes: int) -> None:
    """Refuse anything but a regular file of at most ``max_bytes`` (B), before it is opened.

    A device (``/dev/zero``) would be read until memory runs out and a FIFO would block forever.

    Raises
    ------
    MapFileError
        Naming the file, when it is missing, not a regular file or too large.
    """
    try:
        info = os.stat(path)
    except FileNotFoundError:
        raise MapFileError(f"{path}: {what} not found") from None
    except OSError as exc:
        raise MapFileError(f"{path}: cannot read {what} ({exc.strerror or exc})") from None
    if not stat.S_ISREG(info.st_mode):
        raise MapFileError(f"{path}: {what} is not a regular file")
    if info.st_size > max_bytes:
        raise MapFileError(f"{path}: {what} is {info.st_size} bytes; the limit is {max_bytes} bytes")


def _number(meta: dict[str, Any], key: str, source: Path, default: float | None = None) -> float:
    if key not in meta:
        if default is None:
            raise MapFileError(f"{source}: required key '{key}' is missing")
        return default
    value = meta[key]
    if not _is_finite_number(value):
        raise MapFileError(f"{source}: '{key}' must be a finite number (got {_short(value)})")
    return float(value)


def _is_finite_number(value: object) -> bool:
    """Whether ``value`` is an int or float (not a bool) that is a finite float (an int past 1e308 is not)."""
    if isinstance(value, bool) or not isinstance(value, int | float):
        return False
    try:
        return math.isfinite(float(value))
    except OverflowError:
        return False


def _short(value: object) -> str:
    """``repr(value)``, cut to 60 characters."""
    if isinstance(value, int) and abs(value) >= 10**60:
        return f"an integer of {len(str(abs(value)))} digits"
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def read_map_yaml(path: Path) -> dict[str, Any]:
    """Read and check a ``map_server`` YAML file; return its fields with defaults filled in.

    Raises
    ------
    MapFileError
        On a missing file, bad YAML, a missing key or an out-of-range value.
    """
    check_regular_file(path, "map YAML", MAX_YAML_BYTES)
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError:
        raise MapFileError(f"{path}: map YAML is not UTF-8 text") from None
    except OSError as exc:
        raise MapFileError(f"{path}: cannot read map YAML ({exc.strerror or exc})") from None
    try:
        meta = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise MapFileError(f"{path}: not valid YAML ({exc})") from None
    if not isinstance(meta, dict):
        raise MapFileError(f"{path}: expected a mapping with keys image, resolution, origin, ...")
    image = meta.get("image")
    if not isinstance(image, str) or not image:
        raise MapFileError(f"{path}: required key 'image' (the PGM/PNG file name) is missing or not a string")
    resolution = _number(meta, "resolution", path)
    if not MIN_RESOLUTION_M <= resolution <= MAX_RESOLUTION_M:
        raise MapFileError(f"{path}: 'resolution' must be between {MIN_RESOLUTION_M:g} and {MAX_RESOLUTION_M:g} m "
                           f"a cell (got {resolution:g})")
    origin = meta.get("origin")
    if (not isinstance(origin, list) or len(origin) != 3
            or not all(_is_finite_number(v) for v in origin)):
        raise MapFileError(f"{path}: 'origin' must be a list of three numbers [x_m, y_m, yaw_rad] "
                           f"(got {_short(origin)})")
    if any(abs(float(v)) > MAX_ORIGIN_M for v in origin[:2]):
        raise MapFileError(f"{path}: 'origin' x and y must lie within {MAX_ORIGIN_M:g} m of the map frame's zero, "
                           f"as cave.entrance_xy_m does (got {_short(origin)})")
    if abs(float(origin[2])) > 1e-12:
        raise MapFileError(f"{path}: 'origin' yaw {origin[2]} is not supported (only 0)")
    negate = meta.get("negate", 0)
    if negate not in (0, 1) or isinstance(negate, bool):
        raise MapFileError(f"{path}: 'negate' must be 0 or 1 (got {negate!r})")
    occ_t = _number(meta, "occupied_thresh", path, 0.65)
    free_t = _number(meta, "free_thresh", path, 0.196)
    if not 0.0 <= free_t < occ_t <= 1.0:
        raise MapFileError(f"{path}: thresholds must satisfy 0 <= free_thresh < occupied_thresh <= 1 "
                           f"(got free_thresh={free_t}, occupied_thresh={occ_t})")
    mode = meta.get("mode", "trinary")
    if mode not in ("trinary", "scale"):
        raise MapFileError(f"{path}: 'mode' {mode!r} is not supported (trinary or scale)")
    image_path = Path(image) if Path(image).is_absolute() else path.parent / image
    return {"image": image_path, "resolution": resolution, "origin": (float(origin[0]), float(origin[1])),
            "negate": int(negate), "occupied_thresh": occ_t, "free_thresh": free_t, "mode": mode}


def read_image(path: Path) -> npt.NDArray[np.uint8]:
    """Read a PGM or PNG image as a ``(rows, cols)`` uint8 array (first channel), top row first."""
    from PIL import Image, UnidentifiedImageError

    check_regular_file(path, "map image", MAX_IMAGE_BYTES)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", Image.DecompressionBombWarning)   # the size is checked below
            img_cm = Image.open(path)
    except Image.DecompressionBombError:
        raise MapFileError(f"{path}: the image has more than {MAX_IMAGE_PIXELS} pixels") from None
    except FileNotFoundError:
        raise MapFileError(f"{path}: map image not found") from None
    except (UnidentifiedImageError, OSError, SyntaxError, ValueError) as exc:
        raise MapFileError(f"{path}: not a readable PGM/PNG image ({exc})") from None
    try:
        with img_cm as img:
            width, height = img.size
            if width * height > MAX_IMAGE_PIXELS:
                raise MapFileError(f"{path}: the image is {width} x {height} pixels; the limit is "
                                   f"{MAX_IMAGE_PIXELS} pixels")
            img.load()
            if img.mode in ("I;16", "I;16B", "I", "F"):
                arr = np.asarray(img, dtype=np.float64)
                peak = float(arr.max()) if arr.size else 1.0
                scale = 65535.0 if img.mode.startswith("I;16") or peak > 255 else 255.0
                return np.clip(np.rint(arr * 255.0 / scale), 0, 255).astype(np.uint8)
            if img.mode not in ("L", "P", "LA", "RGB", "RGBA", "1"):
                raise MapFileError(f"{path}: unsupported image mode {img.mode}")
            gray = img.convert("RGBA" if img.mode == "P" else img.mode)
            data = np.asarray(gray)
    except (OSError, SyntaxError, ValueError) as exc:   # truncated data, a bad maxval, ...
        raise MapFileError(f"{path}: not a readable PGM/PNG image ({exc})") from None
    if data.ndim == 3:
        data = data[:, :, 0]
    if data.dtype == bool:
        data = data.astype(np.uint8) * 255
    if data.size == 0:
        raise MapFileError(f"{path}: the image is empty")
    return np.ascontiguousarray(data, dtype=np.uint8)


def occupancy_states(pixels: npt.NDArray[np.uint8], negate: int, occupied_thresh: float,
                     free_thresh: float) -> npt.NDArray[np.int8]:
    """Per pixel: 1 rock, 0 free, -1 unknown, following ``map_server``'s trinary rule."""
    p = pixels.astype(np.float64)
    occ = p / 255.0 if negate else (255.0 - p) / 255.0
    out = np.full(pixels.shape, -1, dtype=np.int8)
    out[occ > occupied_thresh] = 1
    out[occ < free_thresh] = 0
    return out


def load_ros_map(yaml_path: Path, ceiling_height_m: float, entrance_xy_m: tuple[float, float],
                 skylight_depth_m: float) -> CaveMap:
    """Build a ground-truth :class:`CaveMap` from a ``map_server`` YAML + image.

    Parameters
    ----------
    yaml_path : Path
        The map's YAML file.
    ceiling_height_m : float
        Ceiling height given to every free cell, m.
    entrance_xy_m : tuple of float
        Base 1 position in the map frame, m.
    skylight_depth_m : float
        Height of the pit rim above the floor, m.

    Raises
    ------
    MapFileError
        If a file is bad or the entrance is not on free floor of the map.
    """
    meta = read_map_yaml(yaml_path)
    pixels = read_image(meta["image"])
    states = occupancy_states(pixels, meta["negate"], meta["occupied_thresh"], meta["free_thresh"])[::-1, :]
    occupied = np.ascontiguousarray(states != 0)
    geometry = GridGeometry(meta["resolution"], meta["origin"], (int(occupied.shape[0]), int(occupied.shape[1])))
    row, col = geometry.cell_of(*entrance_xy_m)
    if not geometry.inside(row, col):
        raise MapFileError(f"{yaml_path}: the entrance {list(entrance_xy_m)} lies outside the map")
    if occupied[row, col]:
        raise MapFileError(f"{yaml_path}: the entrance {list(entrance_xy_m)} lies on rock or unknown space")
    ceiling = np.where(occupied, 0.0, ceiling_height_m).astype(np.float32)
    return CaveMap(geometry, occupied, ceiling, entrance_xy_m, skylight_depth_m)


def write_ros_map(cave: CaveMap, yaml_path: Path, image_name: str | None = None) -> None:
    """Write a map as ``map_server`` YAML + PGM (rock black, free white); the inverse of :func:`load_ros_map`."""
    from PIL import Image

    image_name = image_name or yaml_path.with_suffix(".pgm").name
    pixels = np.where(cave.occupied, 0, 254).astype(np.uint8)[::-1, :]
    Image.fromarray(pixels, mode="L").save(yaml_path.parent / image_name)
    meta = {"image": image_name, "resolution": cave.geometry.resolution_m,
            "origin": [cave.geometry.origin_xy_m[0], cave.geometry.origin_xy_m[1], 0.0],
            "negate": 0, "occupied_thresh": 0.65, "free_thresh": 0.196}
    yaml_path.write_text(yaml.safe_dump(meta, sort_keys=False), encoding="utf-8")


def map_digest(yaml_path: Path) -> str:
    """SHA-256 (hex) of a map: the YAML file's bytes followed by its image's bytes (``cave.map_sha256``).

    Raises
    ------
    MapFileError
        On a bad YAML file or an image that is not a regular file under the size limit.
    """
    import hashlib

    meta = read_map_yaml(yaml_path)
    check_regular_file(meta["image"], "map image", MAX_IMAGE_BYTES)
    digest = hashlib.sha256()
    try:
        digest.update(yaml_path.read_bytes())
        digest.update(Path(meta["image"]).read_bytes())
    except OSError as exc:
        raise MapFileError(f"{yaml_path}: cannot read the map ({exc.strerror or exc})") from None
    return digest.hexdigest()


def map_copy(yaml_path: Path) -> tuple[str, dict[str, bytes]]:
    """The files of a copy of a map (YAML and image) for one folder: the copy's YAML name and name -> bytes.

    The copy's YAML names its image by the bare file name (the YAML is rewritten only when the original
    names it by another path).

    Raises
    ------
    MapFileError
        On a bad map file.
    """
    meta = read_map_yaml(yaml_path)
    image = Path(meta["image"])
    check_regular_file(image, "map image", MAX_IMAGE_BYTES)
    yaml_name = yaml_path.name if yaml_path.name != image.name else f"{yaml_path.stem}.map.yaml"
    try:
        yaml_bytes = yaml_path.read_bytes()
        image_bytes = image.read_bytes()
    except OSError as exc:
        raise MapFileError(f"{yaml_path}: cannot read the map ({exc.strerror or exc})") from None
    raw = yaml.safe_load(yaml_bytes.decode("utf-8"))
    if raw.get("image") != image.name:
        raw["image"] = image.name
        yaml_bytes = yaml.safe_dump(raw, sort_keys=False, allow_unicode=True).encode("utf-8")
    return yaml_name, {image.name: image_bytes, yaml_name: yaml_bytes}
