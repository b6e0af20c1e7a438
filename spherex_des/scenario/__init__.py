"""Scenario files: schema, safe loading, overrides and error reporting."""

from spherex_des.scenario.errors import Issue, ScenarioError
from spherex_des.scenario.loader import (
    bundled_names,
    dump_scenario,
    load_scenario,
    resolve_path,
    scenario_from_data,
)
from spherex_des.scenario.schema import Scenario

__all__ = [
    "Issue",
    "Scenario",
    "ScenarioError",
    "bundled_names",
    "dump_scenario",
    "load_scenario",
    "resolve_path",
    "scenario_from_data",
]
