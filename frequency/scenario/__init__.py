"""The scenario language: one declarative TOML file for every railmbs command.

Modules
-------
:mod:`~frequency.scenario.language`
    The schema of the frequency-domain model (vehicle, track, contact, roughness, outputs), the
    loader (:func:`load_scenario`), overrides (``--set path=value``) and the bundled files.
:mod:`~frequency.scenario.ground`, :mod:`~frequency.scenario.simulation`,
:mod:`~frequency.scenario.validation`, :mod:`~frequency.scenario.sweep`
    The sections the other commands read (``[ground]``, ``[simulation]``, ``[validation]``,
    ``[sweep]``): pure pydantic schemas, so that a whole file is validated at once.
:mod:`~frequency.scenario.plausibility`
    Typical ranges: legal but unusual values get a warning.
:mod:`~frequency.scenario.reference`
    Writes ``docs/scenario_reference.md`` from the schemas
    (``python -m frequency.scenario.reference > docs/scenario_reference.md``).

The public names of :mod:`~frequency.scenario.language` are re-exported here
(``from frequency.scenario import Scenario, load_scenario``).
"""
from __future__ import annotations

from frequency.scenario.language import (
    G_ACCEL,
    ScenarioError,
    Suspension,
    OneAxleVehicle,
    TwoAxleVehicle,
    FourAxleBogieVehicle,
    Vehicle,
    VEHICLE_TYPES,
    TrainUnit,
    Train,
    ContactGeometry,
    Contact,
    Rail,
    Railpad,
    Ballast,
    SleeperBeam,
    Sleeper,
    Discrete,
    Track,
    PowerLaw,
    FRASpectrum,
    GermanSpectrum,
    RoughnessComponent,
    ROUGHNESS_KINDS,
    Roughness,
    FrequencyAxis,
    Design,
    Scenario,
    key_unit,
    scenario_from_dict,
    parse_value,
    apply_overrides,
    read_toml,
    load_scenario,
    resolve_scenario_path,
    bundled_dir,
    default_scenario_path,
    bundled_scenarios,
)

__all__ = [
    "G_ACCEL",
    "ScenarioError",
    "Suspension",
    "OneAxleVehicle",
    "TwoAxleVehicle",
    "FourAxleBogieVehicle",
    "Vehicle",
    "VEHICLE_TYPES",
    "TrainUnit",
    "Train",
    "ContactGeometry",
    "Contact",
    "Rail",
    "Railpad",
    "Ballast",
    "SleeperBeam",
    "Sleeper",
    "Discrete",
    "Track",
    "PowerLaw",
    "FRASpectrum",
    "GermanSpectrum",
    "RoughnessComponent",
    "ROUGHNESS_KINDS",
    "Roughness",
    "FrequencyAxis",
    "Design",
    "Scenario",
    "key_unit",
    "scenario_from_dict",
    "parse_value",
    "apply_overrides",
    "read_toml",
    "load_scenario",
    "resolve_scenario_path",
    "bundled_dir",
    "default_scenario_path",
    "bundled_scenarios",
]
