"""The ``relays`` section: cross-field checks, the CLI's bad-input path, and the optical-bytes metric."""

from __future__ import annotations

import subprocess

import pytest

from spherex_des import load_scenario
from spherex_des.events import EventLog
from spherex_des.metrics import compute_metrics
from spherex_des.scenario import ScenarioError
from tests.conftest import cli


def issues(overrides: list[str]) -> list[tuple[str, str]]:
    with pytest.raises(ScenarioError) as info:
        load_scenario("lunar_pit_mirrors", overrides)
    return [(i.path, i.message) for i in info.value.issues]


def test_bundled_mirror_scenario_matches_lunar_pit_but_for_relays() -> None:
    a = load_scenario("lunar_pit")
    b = load_scenario("lunar_pit_mirrors")
    # both relay whole messages (docs/design-comms.md)
    assert a.comms.fidelity == b.comms.fidelity == "message"
    assert a.cave == b.cave and a.robots == b.robots and a.comms == b.comms and a.planner == b.planner
    assert b.relays.enabled and b.relays.mirrors_per_robot * b.relays.mirror_mass_kg <= b.relays.payload_bay_kg


def test_payload_bay_limits_the_mirrors_carried() -> None:
    (issue,) = issues(["relays.mirrors_per_robot=11"])
    assert issue[0] == "relays.mirrors_per_robot" and "1.1 kg" in issue[1] and "payload_bay_kg" in issue[1]
    assert load_scenario("lunar_pit_mirrors", ["relays.mirrors_per_robot=20", "relays.mirror_mass_kg=0.05"])
    (issue,) = issues(["relays.payload_bay_kg=0.3"])
    assert issue[0] == "relays.mirrors_per_robot"


def test_sun_schedule_checks() -> None:
    (issue,) = issues(["relays.sun_schedule=[{t_s: 5, elevation_deg: 30}]"])
    assert issue[0] == "relays.sun_schedule.0.t_s"
    (issue,) = issues(["relays.sun_schedule=[{t_s: 0, elevation_deg: 30}, {t_s: 0, elevation_deg: 40}]"])
    assert issue[0] == "relays.sun_schedule.1.t_s"
    (issue,) = issues(["relays.sun_schedule=[{t_s: 0, elevation_deg: 30}, {t_s: 100, elevation_deg: 40}]",
                       "relays.sun_period_s=50"])
    assert issue[0] == "relays.sun_period_s"
    (issue,) = issues(["relays.sun_schedule=[{t_s: 0, elevation_deg: 95}]"])
    assert issue[0].startswith("relays.sun_schedule.0.elevation_deg")


def test_other_relay_checks() -> None:
    assert issues(["relays.mirrors_per_robot=0"])[0][0] == "relays.mirrors_per_robot"
    assert issues(["relays.target_depth_m=5000"])[0][0] == "relays.target_depth_m"
    assert issues(["relays.mount_height_m=20"])[0][0] == "relays.mount_height_m"
    assert issues(["relays.policy=zigzag"])[0][0] == "relays.policy"


def test_cli_names_the_key(cli_env: dict[str, str]) -> None:
    proc = subprocess.run(cli("validate", "lunar_pit_mirrors", "--set", "relays.mirrors_per_robot=11"),
                          capture_output=True, text=True, env=cli_env, timeout=60)
    assert proc.returncode == 2
    assert "relays.mirrors_per_robot" in proc.stdout + proc.stderr
    assert "Traceback" not in proc.stderr


def test_optical_bytes_counts_optical_forwards_only() -> None:
    log = EventLog()
    log.emit(0.0, "msg_created", 1, msg=1, src="1", dst="base0", size_bytes=1000)
    log.emit(0.0, "msg_created", 2, msg=2, src="2", dst="base0", size_bytes=500)
    log.emit(1.0, "msg_forwarded", 1, msg=1, node="1", next="base0", duration_s=0.01, medium="optical")
    log.emit(1.0, "msg_forwarded", 2, msg=2, node="2", next="1", duration_s=0.2)
    log.emit(2.0, "msg_forwarded", 1, msg=2, node="1", next="base0", duration_s=0.01, medium="optical",
             size_bytes=500)
    log.emit(2.0, "msg_delivered", None, msg=1, src="1", size_bytes=1000, latency_s=1.0, hops=1)
    m = compute_metrics(log, {})
    assert m["optical_bytes"] == 1500
    assert m["energy_recharged_wh"] == 0.0 and m["beam_power_at_depth_w"] == []
