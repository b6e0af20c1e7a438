"""Scenario loading: YAML safety, schema errors with key paths and lines, overrides, round trips."""

from __future__ import annotations

from pathlib import Path

import pytest

from spherex_des.scenario import ScenarioError, bundled_names, dump_scenario, load_scenario, scenario_from_data
from spherex_des.scenario.yamlio import parse_yaml


def write(tmp_path: Path, text: str | bytes, name: str = "s.yaml") -> Path:
    path = tmp_path / name
    if isinstance(text, bytes):
        path.write_bytes(text)
    else:
        path.write_text(text)
    return path


def issues_of(path: Path | str, overrides: list[str] | None = None) -> list:
    with pytest.raises(ScenarioError) as info:
        load_scenario(path, overrides)
    return info.value.issues


def test_bundled_scenarios_are_listed_and_valid() -> None:
    names = bundled_names()
    assert {"lunar_pit", "paper_case1", "paper_case2"} <= set(names)
    for name in names:
        assert load_scenario(name).name == name


def test_duplicate_key_is_rejected_with_both_lines(tmp_path: Path) -> None:
    path = write(tmp_path, "name: a\nrobots:\n  count: 3\n  count: 4\n")
    (issue,) = issues_of(path)
    assert issue.path == "robots.count"
    assert issue.line == 4
    assert "duplicate key (first defined on line 3)" in issue.message


def test_python_tags_are_refused(tmp_path: Path) -> None:
    path = write(tmp_path, "name: !!python/object/apply:os.system ['echo hi']\n")
    (issue,) = issues_of(path)
    assert "unsupported YAML tag" in issue.message
    assert issue.line == 1


def test_non_utf8_bytes(tmp_path: Path) -> None:
    path = write(tmp_path, b"name: a\ndescription: \xff\xfe\n")
    (issue,) = issues_of(path)
    assert "not UTF-8" in issue.message
    assert issue.line == 2


def test_yaml_syntax_error_has_line(tmp_path: Path) -> None:
    path = write(tmp_path, "name: a\nrobots: [1, 2\n")
    (issue,) = issues_of(path)
    assert "YAML syntax error" in issue.message


def test_all_errors_of_a_file_at_once_with_paths_and_lines(tmp_path: Path) -> None:
    path = write(tmp_path, "name: a\nrobots:\n  count: -3\n  hop_range_m: abc\ncomms:\n  rnage_m: 5\n")
    issues = issues_of(path)
    by_path = {i.path: i for i in issues}
    assert set(by_path) == {"robots.count", "robots.hop_range_m", "comms.rnage_m"}
    assert by_path["robots.count"].line == 3
    assert "greater than or equal to 1" in by_path["robots.count"].message
    assert by_path["robots.hop_range_m"].line == 4
    assert "unknown key" in by_path["comms.rnage_m"].message
    assert "range_m" in by_path["comms.rnage_m"].message  # lists the allowed keys
    assert all(i.source == str(path) for i in issues)


def test_nan_and_inf_are_refused(tmp_path: Path) -> None:
    path = write(tmp_path, "name: a\nrobots:\n  hop_range_m: .nan\n  radius_m: .inf\n")
    assert {i.path for i in issues_of(path)} == {"robots.hop_range_m", "robots.radius_m"}


def test_no_type_coercion(tmp_path: Path) -> None:
    path = write(tmp_path, "name: a\nrobots:\n  count: '5'\n  hop_range_m: true\n")
    assert {i.path for i in issues_of(path)} == {"robots.count", "robots.hop_range_m"}


def test_missing_name_and_non_mapping(tmp_path: Path) -> None:
    (issue,) = issues_of(write(tmp_path, ""))
    assert issue.path == "name" and "required" in issue.message
    (issue,) = issues_of(write(tmp_path, "- 1\n- 2\n"))
    assert "mapping" in issue.message


def test_cross_field_checks_name_the_key(tmp_path: Path) -> None:
    path = write(tmp_path, "name: a\nrobots:\n  count: 2\nfaults:\n  - {kind: robot_loss, robot: 5, t_s: 10}\n")
    (issue,) = issues_of(path)
    assert issue.path == "faults.0.robot"
    assert issue.line == 5
    assert "does not exist" in issue.message


def test_impossible_values_explained() -> None:
    issues = issues_of("paper_case1", ["robots.hop_range_m=0.001"])
    by_path = {i.path: i.message for i in issues}
    assert "smaller than one grid cell" in by_path["robots.hop_range_m"]
    issues = issues_of("paper_case1", ["robots.radius_m=5"])
    assert "no robot fits" in issues[0].message


def test_overrides_apply_and_validate() -> None:
    s = load_scenario("paper_case1", ["robots.count=4", "planner.mode=swarm", "cave.entrance_xy_m=[1.0, 2.0]"])
    assert s.robots.count == 4
    assert s.planner.mode == "swarm"
    assert s.cave.entrance_xy_m == [1.0, 2.0]
    (issue,) = issues_of("paper_case1", ["robots.count=abc"])
    assert issue.source == "--set robots.count" and issue.path == "robots.count" and issue.line is None
    (issue,) = issues_of("paper_case1", ["robots.nosuch=1"])
    assert issue.path == "robots.nosuch" and "unknown key" in issue.message
    (issue,) = issues_of("paper_case1", ["robots.count"])
    assert "KEY=VALUE" in issue.message
    (issue,) = issues_of("paper_case1", ["robots.count.deeper=1"])
    assert issue.path == "robots.count.deeper" and "cannot set a key inside" in issue.message


def test_override_of_list_item() -> None:
    s = load_scenario("paper_case1", ["cave.obstacles.0.radius_m=0.5"])
    assert s.cave.obstacles[0].radius_m == 0.5


def test_resolved_dump_round_trips() -> None:
    for name in bundled_names():
        s = load_scenario(name)
        text = dump_scenario(s)
        data, lines = parse_yaml(text, "resolved")
        again = scenario_from_data(data, "resolved", lines)
        assert again == s
        assert dump_scenario(again) == text
        assert "gravity_mps2: 1.62" in text or s.body.name != "moon"


def test_unknown_scenario_name_lists_bundled() -> None:
    (issue,) = issues_of("no_such_scenario")
    assert "lunar_pit" in issue.message
    (issue,) = issues_of("missing/file.yaml")
    assert issue.message == "no such file"


def test_oversized_file(tmp_path: Path) -> None:
    path = write(tmp_path, "name: a\n" + "#" * 1_100_000 + "\n")
    (issue,) = issues_of(path)
    assert "limit" in issue.message


def test_error_render_format(tmp_path: Path) -> None:
    path = write(tmp_path, "name: a\nrobots:\n  count: 0\n")
    with pytest.raises(ScenarioError) as info:
        load_scenario(path)
    text = info.value.render()
    assert text.splitlines()[0] == "1 error in scenario input:"
    assert f"{path}:3: robots.count: Input should be greater than or equal to 1 (got 0)" in text
