"""Frequency-domain train-track model of railmbs (numpy/scipy only; never Exudyn).

Modules: :mod:`frequency.scenario` (the scenario language), :mod:`frequency.vehicle`,
:mod:`frequency.sleeper`, :mod:`frequency.rail`, :mod:`frequency.contact`,
:mod:`frequency.roughness`, :mod:`frequency.model` (coupling, chained FRFs, PSDs),
:mod:`frequency.results` (result object, files), :mod:`frequency.plotting` (figures only).
"""
from __future__ import annotations

from typing import TYPE_CHECKING

from frequency.scenario import Scenario, ScenarioError, load_scenario, scenario_from_dict

if TYPE_CHECKING:
    from frequency.results import FrequencyResult

__all__ = ["Scenario", "ScenarioError", "load_scenario", "scenario_from_dict", "solve"]


def solve(scenario: Scenario) -> FrequencyResult:
    """Solve the frequency-domain model; see :func:`frequency.model.solve`."""
    from frequency.model import solve as _solve

    return _solve(scenario)
