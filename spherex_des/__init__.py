"""spherex_des: discrete-event simulation of SphereX robot teams exploring lava tubes.

Public API::

    from spherex_des import load_scenario, simulate
    scenario = load_scenario("lunar_pit", overrides=["robots.count=8"])
    result = simulate(scenario, seed=3)
    result.metrics["max_depth_m"]
"""

__version__ = "0.1.0"

from spherex_des.scenario import Scenario, ScenarioError, load_scenario
from spherex_des.simulation import RunResult, Simulation, simulate

__all__ = ["RunResult", "Scenario", "ScenarioError", "Simulation", "__version__", "load_scenario", "simulate"]
