"""Typical ranges of the scenario's physical inputs: legal but unusual values get a warning.

The scenario language (:mod:`frequency.scenario`) refuses what is physically impossible (its hard
bounds: a negative stiffness, a Poisson ratio of 0.5 or more, a train at 1000 km/h). This module
holds the second tier: the ranges found in engineering practice, outside which a value is probably
a unit slip (N/m given for MN/m, a per-metre value given per rail seat) or a case the project's
references do not cover. Such a value runs, with one ``warning`` line per key, also written into
the ``warnings`` list of the JSON outputs. ``docs/input_bounds.md`` lists both tiers with sources.

References
----------
EN 13674-1:2011 (rail profiles: 49E1 I = 1.82e-5 m^4, 60E1 3.04e-5 m^4, R65 3.54e-5 m^4);
D. Thompson, *Railway Noise and Vibration*, Elsevier 2009 (ch. 3 track parameters, ch. 5 contact);
C. Esveld, *Modern Railway Track*, 2nd ed., MRT-Productions 2001 (sleepers, pads, ballast);
K. Knothe & S. Grassie, Veh. Syst. Dyn. 22 (1993) 209-262 (track and vehicle parameter ranges);
UIC 505-1 / TSI LOC&PAS (wheel diameters, axle loads, speeds); soil: Kramer, *Geotechnical
Earthquake Engineering*, Prentice Hall 1996, tables 6-1 and 6-2.
"""
from __future__ import annotations

import fnmatch
import functools
import math
from dataclasses import dataclass
from typing import Any

__all__ = ["TypicalRange", "TYPICAL_RANGES", "typical_range", "range_warnings"]


@dataclass(frozen=True)
class TypicalRange:
    """The range of a scenario key found in practice (outside it: a warning).

    Attributes
    ----------
    pattern : str
        Key path pattern (``fnmatch``; list items appear as ``*``), e.g. ``*vehicle.axle_mass``.
    low, high : float
        Typical range in SI units.
    unit : str
        SI unit of the key.
    source : str
        Where the range comes from.
    """

    pattern: str
    low: float
    high: float
    unit: str
    source: str


_TH = "Thompson 2009 ch. 3"
_KG = "Knothe & Grassie 1993"
_ES = "Esveld 2001"
_SOIL = "Kramer 1996 tab. 6-1/6-2"

#: typical ranges of the physical inputs (SI)
TYPICAL_RANGES: tuple[TypicalRange, ...] = (
    TypicalRange("speed", 1.0, 97.3, "m/s", "TSI: 350 km/h highest service speed"),
    TypicalRange("speed_kmh", 3.6, 350.0, "km/h", "TSI: 350 km/h highest service speed"),
    TypicalRange("*vehicle.axle_mass", 250.0, 2000.0, "kg",
                 "half a wheelset, 0.5-4 t per wheelset (Knothe & Grassie 1993)"),
    TypicalRange("*vehicle.wheel_radius", 0.3, 0.65, "m", "wheel diameters 0.6-1.3 m (UIC 510-2)"),
    TypicalRange("*vehicle.body_mass", 500.0, 6.0e4, "kg", _KG),
    TypicalRange("*vehicle.bogie_mass", 100.0, 1.0e4, "kg", _KG),
    TypicalRange("*vehicle.primary.stiffness", 1.0e5, 3.0e7, "N/m", _KG),
    TypicalRange("*vehicle.secondary.stiffness", 2.0e4, 1.0e7, "N/m", _KG),
    TypicalRange("*vehicle.axle_base", 1.5, 12.0, "m", "UIC 505-1"),
    TypicalRange("*vehicle.bogie_base", 5.0, 20.0, "m", "UIC 505-1"),
    TypicalRange("contact.hertz_constant", 3.0e10, 2.5e11, "N/m^1.5", "Thompson 2009 ch. 5"),
    TypicalRange("contact.linear_stiffness", 3.0e8, 5.0e9, "N/m", "Thompson 2009 ch. 5"),
    TypicalRange("contact.static_load", 1.5e4, 1.8e5, "N", "axle loads 3-36 t (UIC 700)"),
    TypicalRange("contact.geometry.wheel_radius", 0.3, 0.65, "m", "UIC 510-2"),
    TypicalRange("contact.geometry.rail_head_radius", 0.08, 1.0, "m", "EN 13674-1 crowns"),
    TypicalRange("contact.geometry.youngs_modulus", 1.9e11, 2.2e11, "Pa", "steel"),
    TypicalRange("track.rail.youngs_modulus", 1.9e11, 2.2e11, "Pa", "rail steel, EN 13674-1"),
    TypicalRange("track.rail.second_moment", 5.0e-6, 6.0e-5, "m^4",
                 "EN 13674-1 profiles (49E1 1.82e-5 .. R65 3.54e-5)"),
    TypicalRange("track.rail.mass_per_length", 30.0, 80.0, "kg/m", "EN 13674-1 profiles"),
    TypicalRange("track.rail.density", 7700.0, 7900.0, "kg/m^3", "steel"),
    TypicalRange("track.railpad.stiffness", 2.0e7, 3.0e9, "N/m", _TH),
    TypicalRange("track.railpad.stiffness_per_length", 3.0e7, 5.0e9, "N/m^2", _TH),
    TypicalRange("track.railpad.damping", 1.0e3, 3.0e5, "N s/m", _TH),
    TypicalRange("track.railpad.damping_per_length", 1.5e3, 5.0e5, "N s/m^2", _TH),
    TypicalRange("track.ballast.stiffness", 1.0e7, 5.0e8, "N/m", _TH),
    TypicalRange("track.ballast.stiffness_per_length", 1.5e7, 8.0e8, "N/m^2", _TH),
    TypicalRange("track.ballast.stiffness_per_sleeper_length", 1.0e7, 4.0e8, "N/m^2", _ES),
    TypicalRange("track.ballast.damping", 5.0e3, 5.0e5, "N s/m", _TH),
    TypicalRange("track.sleeper.spacing", 0.45, 0.8, "m", _ES),
    TypicalRange("track.sleeper.mass", 40.0, 250.0, "kg", "half sleeper, EN 13230 monoblocks"),
    TypicalRange("track.sleeper.length", 2.0, 3.0, "m", "EN 13230"),
    TypicalRange("track.sleeper.rail_seat_distance", 1.0, 1.8, "m", "gauges 1.0-1.67 m"),
    TypicalRange("track.sleeper.youngs_modulus", 8.0e9, 5.0e10, "Pa",
                 "timber 8-15 GPa, concrete 30-50 GPa (Esveld 2001)"),
    TypicalRange("track.sleeper.density", 500.0, 2700.0, "kg/m^3", _ES),
    TypicalRange("roughness.amplitude_scale", 0.1, 10.0, "-",
                 "beyond it the linearised contact is outside the linearity study"),
    TypicalRange("ground.shear_wave_speed", 60.0, 800.0, "m/s", _SOIL),
    TypicalRange("ground.layers.*.shear_wave_speed", 60.0, 800.0, "m/s", _SOIL),
    TypicalRange("ground.density", 1200.0, 2400.0, "kg/m^3", _SOIL),
    TypicalRange("ground.layers.*.density", 1200.0, 2400.0, "kg/m^3", _SOIL),
    TypicalRange("ground.shear_damping", 0.002, 0.1, "-", _SOIL),
    TypicalRange("ground.compression_damping", 0.002, 0.1, "-", _SOIL),
)


def _leaves(obj: Any, path: str = "") -> list[tuple[str, float]]:
    """Numeric leaves of a nested mapping as ``(dotted path, value)``; list items by index."""
    if isinstance(obj, dict):
        return [leaf for k, v in obj.items()
                for leaf in _leaves(v, f"{path}.{k}" if path else str(k))]
    if isinstance(obj, (list, tuple)):
        return [leaf for i, v in enumerate(obj) for leaf in _leaves(v, f"{path}.{i}")]
    if isinstance(obj, (int, float)) and not isinstance(obj, bool) and math.isfinite(obj):
        return [(path, float(obj))]
    return []


@functools.lru_cache(maxsize=4096)
def typical_range(path: str) -> TypicalRange | None:
    """The entry of :data:`TYPICAL_RANGES` for a key path (list indices or ``*``), if any.

    Cached: every solve checks the same key paths (the patterns are fixed).
    """
    generic = ".".join("*" if part.isdigit() else part for part in path.split("."))
    return next((r for r in TYPICAL_RANGES if fnmatch.fnmatchcase(generic, r.pattern)), None)


def range_warnings(data: Any) -> list[str]:
    """One line per scenario value outside its typical range (:data:`TYPICAL_RANGES`).

    Parameters
    ----------
    data : Scenario or mapping
        A validated scenario (pydantic model) or its plain mapping.

    Returns
    -------
    list of str
        ``"<key> = <value> [<unit>] is outside the typical range <lo>..<hi> [<unit>] (<source>)"``.
    """
    if hasattr(data, "model_dump"):
        data = data.model_dump(exclude_none=True, exclude={"sweep"})
    out = []
    for path, value in _leaves(data):
        rng = typical_range(path)
        if rng is not None and not rng.low <= value <= rng.high:
            out.append(f"{path} = {value:g} [{rng.unit}] is outside the typical range "
                       f"{rng.low:g}..{rng.high:g} [{rng.unit}] ({rng.source})")
    return out
