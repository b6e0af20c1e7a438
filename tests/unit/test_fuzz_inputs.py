"""Hard inputs never crash: generated scenario files and overrides give exit 0 or 2, never a traceback.

The example count is bounded for CI; set ``SPHEREX_FUZZ_EXAMPLES=2000`` for a longer run by hand.
"""

from __future__ import annotations

import contextlib
import io
import os
from pathlib import Path

import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from spherex_des.cli import main

EXAMPLES = int(os.environ.get("SPHEREX_FUZZ_EXAMPLES", "60"))
FUZZ = settings(max_examples=EXAMPLES, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture,
                                                                             HealthCheck.too_slow])

KEYS = {
    "": ["name", "description", "seed", "body", "cave", "robots", "comms", "planner", "relays", "faults",
         "mission", "bogus"],
    "body": ["name", "gravity_mps2", "g"],
    "cave": ["generator", "length_m", "width_m", "resolution_m", "obstacles", "entrance_xy_m", "skylight_depth_m",
             "min_width_m", "max_width_m"],
    "robots": ["count", "hop_range_m", "radius_m", "propellant_kg", "wet_mass_kg", "vision_radius_m", "colour"],
    "comms": ["range_m", "rate_bps", "bandwidth_hz", "link_model", "data_product_bytes"],
    "planner": ["mode", "direction_tries", "min_hop_m"],
    "mission": ["duration_s", "max_iterations", "coverage_target"],
}

scalars = st.one_of(
    st.none(), st.booleans(), st.integers(min_value=-10**30, max_value=10**30),
    st.floats(allow_nan=True, allow_infinity=True), st.text(max_size=20),
    st.sampled_from(["moon", "mars", "connected", "swarm", "paper_grid", "lava_tube", "disk"]),
)
values = st.recursive(scalars, lambda inner: st.one_of(
    st.lists(inner, max_size=4), st.dictionaries(st.text(max_size=8), inner, max_size=4)), max_leaves=12)


@st.composite
def scenario_docs(draw: st.DrawFn) -> dict[str, object]:
    doc: dict[str, object] = {"name": draw(st.sampled_from(["fz", "", "bad name!", 3]))}
    for key in draw(st.lists(st.sampled_from(KEYS[""]), max_size=6, unique=True)):
        if key in KEYS and draw(st.booleans()):
            doc[key] = {k: draw(values) for k in draw(st.lists(st.sampled_from(KEYS[key]), max_size=4, unique=True))}
        else:
            doc[key] = draw(values)
    return doc


def run_cli(*args: str) -> tuple[int, str]:
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        code = main(list(args))
    return code, err.getvalue()


@FUZZ
@given(doc=scenario_docs())
def test_generated_scenarios_validate_or_exit_2(tmp_path_factory, doc: dict[str, object]) -> None:  # type: ignore[no-untyped-def]
    path = Path(tmp_path_factory.mktemp("fz")) / "s.yaml"
    path.write_text(yaml.safe_dump(doc, allow_unicode=True))
    code, err = run_cli("validate", str(path))
    assert code in (0, 2), err
    assert "Traceback" not in err
    if code == 2:
        assert str(path) in err


@FUZZ
@given(blob=st.one_of(
    st.binary(max_size=300),
    st.text(max_size=300),
    st.builds(lambda k, v: f"name: a\n{k}: {v}\n{k}: {v}\n", st.sampled_from(["robots", "seed", "x"]),
              st.sampled_from(["1", "{count: 2}", "[1]"])),
    st.sampled_from(["name: !!python/object/apply:os.system ['true']\n", "!!binary aGVsbG8=\n",
                     "name: a\nrobots: " + "[" * 200 + "]" * 200 + "\n", "name: &a [*a]\n",
                     "a: &x 1\nb: *x\n", "\ufeffname: bom\n", "name: a\r\nrobots:\r\n  count: 2\r\n"]),
))
def test_raw_bytes_never_crash(tmp_path_factory, blob: bytes | str) -> None:  # type: ignore[no-untyped-def]
    path = Path(tmp_path_factory.mktemp("fz")) / "s.yaml"
    if isinstance(blob, str):
        blob = blob.encode("utf-8", "surrogatepass") if blob.isprintable() else blob.encode("utf-8", "replace")
    path.write_bytes(blob)
    code, err = run_cli("validate", str(path))
    assert code in (0, 2), err
    assert "Traceback" not in err


@FUZZ
@given(key=st.sampled_from(["robots.count", "robots.hop_range_m", "cave.resolution_m", "comms.range_m",
                            "planner.mode", "mission.max_iterations", "robots.vision_radius_m", "nope.x",
                            "robots", "faults.0.t_s", "cave.entrance_xy_m"]),
       value=st.one_of(st.sampled_from(["-1", "0", "1e308", ".nan", "-.inf", "[]", "{}", "abc", "", "2",
                                        "0.001", "[1, 2]", "!!python/name:os.system", "'", "1: 2: 3"]),
                       st.text(max_size=12)))
def test_overrides_never_crash_and_runs_end(tmp_path_factory, key: str, value: str) -> None:  # type: ignore[no-untyped-def]
    out = Path(tmp_path_factory.mktemp("run")) / "out"
    cwd_before = set(Path.cwd().iterdir())
    code, err = run_cli("run", "paper_case2", "--quiet", "--out", str(out), "--set", "cave.resolution_m=0.1",
                        "--set", "robots.count=2", "--set", "mission.max_iterations=2", "--set", f"{key}={value}")
    assert code in (0, 2), err
    assert "Traceback" not in err
    if code == 2:
        assert key.split(".")[0] in err or "--set" in err
        assert not out.exists()  # nothing written for bad input
    assert set(Path.cwd().iterdir()) == cwd_before  # nothing written outside the chosen directory
