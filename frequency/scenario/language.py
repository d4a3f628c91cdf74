"""Scenario language: one declarative TOML file for every railmbs command.

A scenario is read with :func:`load_scenario` (file) or :func:`scenario_from_dict` (mapping),
validated by pydantic v2 models defined here, and returned as a frozen :class:`Scenario`.
Everything inside is SI (m, kg, s, N, Pa, Hz named explicitly); every field states its unit in its
description. A problem is reported as one :class:`ScenarioError` (a ``ValueError``) whose lines name
the exact key path (``track.railpad.stiffness``), the value given and the expected unit.

Conventions (see ``docs/conventions.md``): displacements positive downward, contact and support
forces positive in compression, roughness positive upward (height of the running surface), time
dependence ``exp(+i w t)``, one-sided PSDs per Hz.
"""
from __future__ import annotations

import importlib.resources
import math
import re

import tomllib
from pathlib import Path
from typing import Annotated, Any, Literal, NamedTuple, Union

from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    PrivateAttr,
    ValidationError,
    field_validator,
    model_validator,
)
from pydantic_core import PydanticCustomError

from frequency.scenario.plausibility import range_warnings
from frequency.scenario.ground import GroundSection
from frequency.scenario.simulation import SimulationSection
from frequency.scenario.sweep import SweepSection
from frequency.scenario.validation import ValidationSection

__all__ = [
    "ScenarioError",
    "Scenario",
    "load_scenario",
    "scenario_from_dict",
    "apply_overrides",
    "key_unit",
    "parse_value",
    "default_scenario_path",
    "resolve_scenario_path",
    "bundled_scenarios",
]

G_ACCEL = 9.81
"""Gravitational acceleration [m/s^2] used for static wheel loads."""


class ScenarioError(ValueError):
    """A scenario file or mapping is invalid; the message names key path, value and unit."""


def _pos(desc: str, **kw: Any) -> Any:
    return Field(gt=0, allow_inf_nan=False, description=desc, **kw)


def _nonneg(desc: str, default: Any = 0.0, **kw: Any) -> Any:
    return Field(default, ge=0, allow_inf_nan=False, description=desc, **kw)


class _Section(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False, strict=True)


# ----------------------------------------------------------------------------------------- vehicle
class Suspension(_Section):
    """A suspension stage (one spring and one viscous damper in parallel)."""

    stiffness: float = _pos("spring stiffness of the stage, per rail [N/m]")
    damping: float = _nonneg("viscous damping of the stage, per rail [N s/m]")


class _VehicleBase(_Section):
    axle_mass: float = _pos("unsprung mass per wheel, i.e. half a wheelset for one rail [kg]")
    wheel_radius: float = Field(
        0.46, gt=0, allow_inf_nan=False, description="nominal rolling radius of the wheels [m]"
    )
    primary: Suspension = Field(description="primary suspension, per axle and rail [N/m, N s/m]")


class OneAxleVehicle(_VehicleBase):
    """One axle, 3 DOF: car-body share, bogie (frame) share, wheel; all bounce only."""

    type: Literal["one_axle"]
    body_mass: float = _pos("car-body mass carried by this wheel [kg]")
    bogie_mass: float = _pos("bogie/frame mass carried by this wheel [kg]")
    secondary: Suspension = Field(description="secondary suspension body-bogie [N/m, N s/m]")


class TwoAxleVehicle(_VehicleBase):
    """Two axles without bogies, 4 DOF: body bounce and pitch, two wheels."""

    type: Literal["two_axle"]
    body_mass: float = _pos("car-body mass per rail [kg]")
    body_pitch_inertia: float = _pos("car-body pitch moment of inertia per rail [kg m^2]")
    axle_base: float = _pos("distance between the two axles [m]")


class FourAxleBogieVehicle(_VehicleBase):
    """Four axles on two bogies, 10 DOF: body and bogies bounce and pitch, four wheels."""

    type: Literal["four_axle_bogie"]
    body_mass: float = _pos("car-body mass per rail [kg]")
    body_pitch_inertia: float = _pos("car-body pitch moment of inertia per rail [kg m^2]")
    bogie_mass: float = _pos("mass of one bogie per rail [kg]")
    bogie_pitch_inertia: float = _pos("pitch moment of inertia of one bogie per rail [kg m^2]")
    axle_base: float = _pos("distance between the axles of one bogie [m]")
    bogie_base: float = _pos("distance between the bogie pivots [m]")
    secondary: Suspension = Field(
        description="secondary suspension per bogie and rail [N/m, N s/m]"
    )


Vehicle = Annotated[
    Union[OneAxleVehicle, TwoAxleVehicle, FourAxleBogieVehicle], Field(discriminator="type")
]
VEHICLE_TYPES = ("one_axle", "two_axle", "four_axle_bogie")


class TrainUnit(_Section):
    """One or more identical vehicles of a train, coupled behind the preceding unit."""

    vehicle: Vehicle = Field(description="the vehicle of this unit")
    count: int = Field(1, ge=1, description="number of identical vehicles [-]")
    gap: float = Field(
        0.0,
        ge=0,
        allow_inf_nan=False,
        description="distance from the last wheel of the preceding vehicle to the first wheel "
        "of each vehicle of this unit [m] (ignored for the very first vehicle)",
    )


class Train(_Section):
    """A train: vehicles in running order (the first is the leading one)."""

    units: list[TrainUnit] = Field(min_length=1, description="vehicles in running order")


# ----------------------------------------------------------------------------------------- contact
class ContactGeometry(_Section):
    """Wheel and rail-head geometry and elastic constants for Hertz's constant."""

    wheel_radius: float = _pos("wheel rolling radius [m]")
    rail_head_radius: float = _pos("transverse radius of the rail head crown [m]")
    wheel_profile_radius: float = Field(
        math.inf,
        gt=0,
        description="transverse radius of the wheel profile [m] (inf: conical tread)",
    )
    youngs_modulus: float = _pos("Young's modulus of wheel and rail steel [Pa]", default=2.1e11)
    poisson_ratio: float = Field(0.3, gt=0, lt=0.5, description="Poisson's ratio [-]")


class Contact(_Section):
    """Wheel-rail contact: exactly one of hertz_constant, geometry or linear_stiffness."""

    hertz_constant: float | None = Field(
        None, gt=0, allow_inf_nan=False, description="Hertz constant kH in F = kH y^1.5 [N/m^1.5]"
    )
    geometry: ContactGeometry | None = Field(None, description="compute kH from radii [m, Pa]")
    linear_stiffness: float | None = Field(
        None,
        gt=0,
        allow_inf_nan=False,
        description="linearised contact stiffness at the static load [N/m]",
    )
    static_load: float | None = Field(
        None,
        gt=0,
        allow_inf_nan=False,
        description="static wheel load [N]; default: from the vehicle's weight",
    )

    @model_validator(mode="after")
    def _exactly_one(self) -> "Contact":
        given = [n for n in ("hertz_constant", "geometry", "linear_stiffness") if getattr(self, n)]
        if len(given) != 1:
            raise PydanticCustomError(
                "one_form",
                "give exactly one of hertz_constant [N/m^1.5], geometry (radii [m]) or "
                "linear_stiffness [N/m]; got {given}",
                {"given": ", ".join(given) or "none"},
            )
        return self


# ------------------------------------------------------------------------------------------- track
class Rail(_Section):
    """The rail: a hinged Rayleigh (or Euler) beam of length 2L, solved by the Ritz method."""

    youngs_modulus: float = _pos("Young's modulus E1 [Pa]")
    second_moment: float = _pos("second moment of area I1 [m^4]")
    mass_per_length: float = _pos("mass per unit length m_r [kg/m]")
    density: float = _pos("density rho1, for the rotary inertia I1 rho1 [kg/m^3]", default=7850.0)
    beam: Literal["euler", "rayleigh"] = Field("rayleigh", description="beam theory")
    half_length: float | Literal["auto"] = Field(
        "auto",
        description="half length L of the hinged rail [m]; auto: 12.12 m beyond the outer wheels",
    )
    modes: int | Literal["auto"] = Field("auto", description="number of Ritz sine modes [-]")
    tolerance: float = Field(
        0.01, gt=0, lt=1, description="relative tolerance for modes = auto [-]"
    )

    @field_validator("half_length")
    @classmethod
    def _hl(cls, v: Any) -> Any:
        if v != "auto" and not (isinstance(v, float) and math.isfinite(v) and v > 0):
            raise PydanticCustomError("gt", "must be > 0 [m] or 'auto'")
        return v

    @field_validator("modes")
    @classmethod
    def _modes(cls, v: Any) -> Any:
        if v != "auto" and not 1 <= v <= 8192:  # frequency.model.MAX_RAIL_MODES
            raise PydanticCustomError("range", "must be in 1..8192 or 'auto'")
        return v


class _SupportLayer(_Section):
    stiffness: float | None = Field(
        None, gt=0, allow_inf_nan=False, description="stiffness per rail seat [N/m]"
    )
    stiffness_per_length: float | None = Field(
        None, gt=0, allow_inf_nan=False, description="stiffness per metre of rail [N/m^2]"
    )
    damping: float | None = Field(
        None, ge=0, allow_inf_nan=False, description="viscous damping per rail seat [N s/m]"
    )
    damping_per_length: float | None = Field(
        None, ge=0, allow_inf_nan=False, description="damping per metre of rail [N s/m^2]"
    )

    @model_validator(mode="after")
    def _one_form(self) -> "_SupportLayer":
        layer_forms = (("stiffness", self._stiff_forms()), ("damping", self._damp_forms()))
        for quantity, forms in layer_forms:
            given = [f for f in forms if getattr(self, f) is not None]
            if len(given) > 1 or (quantity == "stiffness" and not given):
                units = {
                    "stiffness": "[N/m]",
                    "stiffness_per_length": "[N/m^2]",
                    "stiffness_per_sleeper_length": "[N/m^2]",
                    "damping": "[N s/m]",
                    "damping_per_length": "[N s/m^2]",
                    "damping_per_sleeper_length": "[N s/m^2]",
                }
                raise PydanticCustomError(
                    "one_form",
                    "give exactly one {q} form: {forms}; got {given}",
                    {
                        "q": quantity,
                        "forms": " | ".join(f"{f} {units[f]}" for f in forms),
                        "given": ", ".join(given) or "none",
                    },
                )
        return self

    def _stiff_forms(self) -> tuple[str, ...]:
        return ("stiffness", "stiffness_per_length")

    def _damp_forms(self) -> tuple[str, ...]:
        return ("damping", "damping_per_length")

    def per_seat(
        self, spacing: float, half_sleeper_length: float | None = None
    ) -> tuple[float, float]:
        """Stiffness [N/m] and damping [N s/m] per rail seat.

        Parameters
        ----------
        spacing : float
            Sleeper spacing d [m] (per-metre-of-rail values are multiplied by it).
        half_sleeper_length : float, optional
            l/2 [m], for values per metre of sleeper.
        """
        def one(base: str) -> float:
            if getattr(self, base) is not None:
                return float(getattr(self, base))
            if getattr(self, base + "_per_length") is not None:
                return float(getattr(self, base + "_per_length")) * spacing
            v = getattr(self, base + "_per_sleeper_length", None)
            if v is not None:
                if half_sleeper_length is None:
                    raise ScenarioError(
                        f"track.ballast.{base}_per_sleeper_length needs track.sleeper.length [m]"
                    )
                return float(v) * half_sleeper_length
            return 0.0

        return one("stiffness"), one("damping")


class Railpad(_SupportLayer):
    """Railpad (and fastening): spring and damper in parallel between rail and sleeper."""


class Ballast(_SupportLayer):
    """Ballast and subgrade under the sleeper: spring and damper (Winkler/Pasternak)."""

    stiffness_per_sleeper_length: float | None = Field(
        None,
        gt=0,
        allow_inf_nan=False,
        description="stiffness per metre of sleeper, k2 of eq. 2.1 [N/m^2]",
    )
    damping_per_sleeper_length: float | None = Field(
        None, ge=0, allow_inf_nan=False, description="damping per metre of sleeper, b2 [N s/m^2]"
    )

    def _stiff_forms(self) -> tuple[str, ...]:
        return ("stiffness", "stiffness_per_length", "stiffness_per_sleeper_length")

    def _damp_forms(self) -> tuple[str, ...]:
        return ("damping", "damping_per_length", "damping_per_sleeper_length")


def _required(value: float | None, key: str) -> float:
    """A value a model validator has made mandatory; ScenarioError naming ``key`` if absent."""
    if value is None:
        raise ScenarioError(f"{key} is required by this sleeper model but not given")
    return value


class SleeperBeam(NamedTuple):
    """Section properties of the Ritz-beam sleeper, all given (SI units)."""

    length: float  #: sleeper length l [m]
    rail_seat_distance: float  #: distance e between the rail seats [m]
    youngs_modulus: float  #: E2 [Pa]
    second_moment: float  #: I2 [m^4]
    area: float  #: A2 [m^2]
    density: float  #: rho2 [kg/m^3]


class Sleeper(_Section):
    """Sleeper: a Ritz Rayleigh beam on a Pasternak foundation with mass layer, or rigid."""

    model: Literal["ritz_beam", "rigid"] = Field(description="sleeper model")
    spacing: float = _pos("sleeper spacing d [m]", le=2.0)
    # rigid
    mass: float | None = Field(
        None, gt=0, allow_inf_nan=False, description="rigid model: half-sleeper mass [kg]"
    )
    ballast_mass: float = _nonneg(
        "rigid model: participating ballast mass moving with the half sleeper [kg] (added to "
        "the mass layer a h rho_b l/2 when the layer is given)"
    )
    # beam (also length for rigid with ballast per metre of sleeper)
    length: float | None = Field(
        None, gt=0, allow_inf_nan=False, description="sleeper length l [m]"
    )
    rail_seat_distance: float | None = Field(
        None, gt=0, allow_inf_nan=False, description="distance e between the two rail seats [m]"
    )
    youngs_modulus: float | None = Field(None, gt=0, allow_inf_nan=False, description="E2 [Pa]")
    second_moment: float | None = Field(
        None, gt=0, allow_inf_nan=False, description="second moment of area I2 [m^4]"
    )
    area: float | None = Field(
        None, gt=0, allow_inf_nan=False, description="cross-section A2 [m^2]"
    )
    density: float | None = Field(None, gt=0, allow_inf_nan=False, description="rho2 [kg/m^3]")
    shear_stiffness: float = _nonneg("Pasternak shear parameter c2 [N]")
    layer_width: float = _nonneg("width a of the ballast mass layer [m]")
    layer_height: float = _nonneg("height h of the ballast mass layer [m]")
    layer_density: float = _nonneg("density rho_b of the ballast mass layer [kg/m^3]")
    modes: int | Literal["auto"] = Field("auto", description="number of sine terms n [-]")
    tolerance: float = Field(0.01, gt=0, lt=1, description="relative tolerance for auto [-]")

    @model_validator(mode="after")
    def _needed(self) -> "Sleeper":
        need = (
            ("mass",)
            if self.model == "rigid"
            else ("length", "rail_seat_distance", "youngs_modulus", "second_moment", "area",
                  "density")
        )
        missing = [n for n in need if getattr(self, n) is None]
        if missing:
            raise PydanticCustomError(
                "missing_for_model",
                "sleeper model '{m}' needs {miss}",
                {"m": self.model, "miss": ", ".join(missing)},
            )
        layer = self.layer_width * self.layer_height * self.layer_density
        if self.model == "rigid" and layer > 0 and self.length is None:
            raise PydanticCustomError(
                "missing_for_model", "a rigid sleeper with a ballast mass layer needs length [m]"
            )
        if (self.model == "ritz_beam" and self.rail_seat_distance is not None
                and self.length is not None and self.rail_seat_distance >= self.length):
            raise PydanticCustomError(
                "seat", "rail_seat_distance [m] must be smaller than length [m]"
            )
        return self

    @property
    def rigid_mass(self) -> float:
        """Rigid model: half-sleeper mass + ballast_mass + mass layer a h rho_b l/2 [kg]."""
        layer = self.layer_width * self.layer_height * self.layer_density
        mass = _required(self.mass, "track.sleeper.mass [kg]")
        return mass + self.ballast_mass + (
            layer * 0.5 * _required(self.length, "track.sleeper.length [m]") if layer > 0 else 0.0
        )

    @property
    def beam(self) -> SleeperBeam:
        """Ritz-beam model: the section properties its validator requires, as floats (SI)."""
        return SleeperBeam(
            length=_required(self.length, "track.sleeper.length [m]"),
            rail_seat_distance=_required(self.rail_seat_distance,
                                         "track.sleeper.rail_seat_distance [m]"),
            youngs_modulus=_required(self.youngs_modulus, "track.sleeper.youngs_modulus [Pa]"),
            second_moment=_required(self.second_moment, "track.sleeper.second_moment [m^4]"),
            area=_required(self.area, "track.sleeper.area [m^2]"),
            density=_required(self.density, "track.sleeper.density [kg/m^3]"),
        )

    @property
    def mass_per_length(self) -> float:
        """mu2 = A2 rho2 + a h rho_b, sleeper plus mass layer per metre of sleeper [kg/m]."""
        beam = self.beam
        return beam.area * beam.density + self.layer_width * self.layer_height * self.layer_density


class Discrete(_Section):
    """Discrete support: where the wheels stand relative to the sleepers."""

    wheel_offset: float = Field(
        0.0,
        allow_inf_nan=False,
        description="position of the first wheel after the nearest sleeper [m] "
        "(0: above a sleeper, spacing/2: mid-span); in [0, spacing)",
    )
    method: Literal["exact", "ritz"] = Field(
        "exact",
        description="rail solution: exact (spectral bays between the sleepers, no mode "
        "truncation) or ritz (the paper's sine modes, track.rail.modes)",
    )
    moving: bool = Field(
        False,
        description="also solve the vehicles moving over the sleepers (harmonic balance, "
        "frequency.moving_periodic): `railmbs frf` writes moving_periodic.json and "
        "moving_periodic_psd.csv beside the standing-load results",
    )


class Track(_Section):
    """Ballasted track: rail, railpads, sleepers, ballast and the kind of support."""

    support: Literal["continuous", "discrete"] = Field(description="rail support model")
    rail: Rail = Field(description="the rail beam")
    railpad: Railpad = Field(description="railpad per rail seat or per metre of rail")
    sleeper: Sleeper = Field(description="sleeper model and data")
    ballast: Ballast = Field(description="ballast under the sleeper")
    discrete: Discrete = Field(default_factory=Discrete)

    @model_validator(mode="after")
    def _offset_within_bay(self) -> "Track":
        off, d = self.discrete.wheel_offset, self.sleeper.spacing
        if not 0.0 <= off < d:
            raise PydanticCustomError(
                "bay",
                "track.discrete.wheel_offset = {off} m must lie in [0, track.sleeper.spacing = "
                "{d} m)",
                {"off": off, "d": d},
            )
        return self

    @model_validator(mode="after")
    def _ballast_per_sleeper_needs_length(self) -> "Track":
        per_sleeper = [f for f in ("stiffness_per_sleeper_length", "damping_per_sleeper_length")
                       if getattr(self.ballast, f) is not None]
        if per_sleeper and self.sleeper.length is None:
            raise PydanticCustomError(
                "missing_for_model",
                "ballast.{f} [N/m^2 or N s/m^2] needs sleeper.length [m]",
                {"f": per_sleeper[0]},
            )
        return self


# --------------------------------------------------------------------------------------- roughness
class PowerLaw(_Section):
    """The paper's power law (2.8): S = A (F/F_ref)^-exponent."""

    kind: Literal["power_law"]
    A: float = _pos("PSD level at the reference spatial frequency [m^2/(cycle/m)] or "
                    "[m^2/(rad/m)] for axis = angular")
    exponent: float = Field(allow_inf_nan=False, description="exponent a [-]")
    reference: float = _pos("reference spatial frequency [cycle/m] or [rad/m]", default=1.0)
    axis: Literal["cyclic", "angular"] = Field(
        "cyclic", description="spatial frequency F [cycle/m] (cyclic) or Omega [rad/m] (angular)"
    )
    source: Literal["rail", "wheel"] = Field("rail", description="label: rail or wheel roughness")


class FRASpectrum(_Section):
    """US FRA vertical track profile spectrum, track classes 1 (worst) to 6 (best)."""

    kind: Literal["fra"]
    track_class: int = Field(ge=1, le=6, description="FRA track class [-]")
    source: Literal["rail", "wheel"] = Field("rail", description="label")


class GermanSpectrum(_Section):
    """German (DB) track vertical irregularity spectrum, low or high disturbance."""

    kind: Literal["german"]
    level: Literal["low", "high"] = Field(description="disturbance level")
    source: Literal["rail", "wheel"] = Field("rail", description="label")


RoughnessComponent = Annotated[
    Union[PowerLaw, FRASpectrum, GermanSpectrum], Field(discriminator="kind")
]
ROUGHNESS_KINDS = ("power_law", "fra", "german")


class Roughness(_Section):
    """Vertical roughness of the running surface: components added as independent PSDs."""

    components: list[RoughnessComponent] = Field(min_length=1, description="PSD components")
    wavelength_min: float = _pos("shortest wavelength kept [m]", default=0.1)
    wavelength_max: float = _pos("longest wavelength kept [m]", default=30.0)
    amplitude_scale: float = _pos(
        "factor on the roughness amplitude (PSD x scale^2) [-]", default=1.0
    )

    @model_validator(mode="after")
    def _band(self) -> "Roughness":
        if self.wavelength_min >= self.wavelength_max:
            raise PydanticCustomError("band", "wavelength_min [m] must be < wavelength_max [m]")
        return self


# --------------------------------------------------------------------------------------- frequency
class FrequencyAxis(_Section):
    """Frequency range of the model and the output grid of FRFs and PSDs.

    ``min_hz`` .. ``max_hz`` is the model's range: the rail and sleeper modes are converged up to
    ``max_hz`` and the sigmas integrate the roughness band within it (converged quadrature,
    independent of the grid). The output grid is ``count`` frequencies, linear or log-spaced over
    the range, or the explicit list ``frequencies`` (``spacing = "list"``; the range then defaults
    to the list's first and last values).
    """

    min_hz: float = _pos("lowest frequency of the model [Hz]", default=0.5)
    max_hz: float = _pos("highest frequency of the model [Hz]", default=500.0)
    count: int = Field(2048, ge=8, le=200_000,
                       description="number of output frequencies, linear or log (not used "
                       "with spacing = list) [-]")
    spacing: Literal["linear", "log", "list"] = Field(
        "linear", description="output grid: linear, log or the explicit list frequencies")
    frequencies: list[float] | None = Field(
        None, min_length=1, max_length=200_000,
        description="explicit output frequencies, increasing, within min_hz..max_hz [Hz]")

    @model_validator(mode="before")
    @classmethod
    def _list_defaults(cls, data: Any) -> Any:
        if isinstance(data, dict) and data.get("frequencies") is not None:
            data = dict(data)
            freqs = data["frequencies"]
            data.setdefault("spacing", "list")
            if isinstance(freqs, list) and freqs and all(
                    isinstance(v, (int, float)) and not isinstance(v, bool) for v in freqs):
                if "min_hz" not in data:
                    data["min_hz"] = min(freqs)
                if "max_hz" not in data:
                    data["max_hz"] = max(freqs)
        return data

    @model_validator(mode="after")
    def _range(self) -> "FrequencyAxis":
        if self.min_hz >= self.max_hz:
            raise PydanticCustomError(
                "range", "min_hz = {lo} Hz must be < max_hz = {hi} Hz",
                {"lo": self.min_hz, "hi": self.max_hz})
        if self.spacing == "list" and self.frequencies is None:
            raise PydanticCustomError(
                "list_missing", "spacing = \"list\" needs frequencies [Hz]")
        if self.frequencies is not None:
            f = self.frequencies
            if self.spacing != "list":
                raise PydanticCustomError(
                    "list_spacing", "frequencies [Hz] is an explicit grid: spacing "
                    "must be \"list\" (or left out), got \"{sp}\"", {"sp": self.spacing})
            bad = [v for v in f if not (math.isfinite(v) and v > 0)]
            if bad:
                raise PydanticCustomError(
                    "list_value", "frequencies = {v} Hz: every value must be a "
                    "finite frequency > 0 [Hz]", {"v": bad[0]})
            for a, b in zip(f[:-1], f[1:]):
                if not b > a:
                    raise PydanticCustomError(
                        "list_order", "frequencies must be strictly increasing [Hz], "
                        "got {a} then {b}", {"a": a, "b": b})
            if f[0] < self.min_hz or f[-1] > self.max_hz:
                raise PydanticCustomError(
                    "list_range", "frequencies {a}..{b} Hz must lie within "
                    "min_hz..max_hz = {lo}..{hi} Hz",
                    {"a": f[0], "b": f[-1], "lo": self.min_hz, "hi": self.max_hz})
        return self

    @property
    def grid_kind(self) -> str:
        """``linear``, ``log`` or ``list``."""
        return self.spacing


class Design(_Section):
    """Design wheel force Q_static + k sigma_Q."""

    k_sigma: float = _pos("multiple k of the standard deviation [-]", default=3.0)


# ---------------------------------------------------------------------------------------- scenario
class Scenario(_Section):
    """A complete railmbs scenario (all commands read the same file)."""

    name: str = Field("scenario", description="scenario name")
    description: str = Field("", description="free text, with sources")
    # hard bound: 170 m/s (612 km/h) is beyond the wheel-on-rail record of 574.8 km/h (2007)
    speed: float | None = Field(
        None, gt=0, le=170.0, allow_inf_nan=False, description="train speed c [m/s]"
    )
    speed_kmh: float | None = Field(
        None, gt=0, le=612.0, allow_inf_nan=False,
        description="train speed [km/h] (alternative to speed)",
    )
    vehicle: Vehicle | None = Field(None, description="a single vehicle (or give [train])")
    train: Train | None = Field(None, description="several vehicles in running order")
    contact: Contact = Field(description="wheel-rail contact")
    track: Track = Field(description="rail, railpads, sleepers, ballast")
    roughness: Roughness = Field(description="roughness of the running surfaces")
    frequency: FrequencyAxis = Field(default_factory=FrequencyAxis,
                                   description="frequency range and output grid")
    design: Design = Field(default_factory=Design, description="design wheel force")
    # sections of the other commands (schemas live with their owners, no heavy imports)
    ground: GroundSection | None = Field(None, description="soil and receivers (railmbs ground)")
    simulation: SimulationSection = Field(
        default_factory=SimulationSection, description="time-domain passage (railmbs simulate)"
    )
    validation: ValidationSection = Field(
        default_factory=ValidationSection, description="ensembles (railmbs validate)"
    )
    sweep: SweepSection = Field(
        default_factory=SweepSection, description="parameter sweep (railmbs sweep)"
    )

    @model_validator(mode="after")
    def _one_of(self) -> "Scenario":
        if (self.speed is None) == (self.speed_kmh is None):
            raise PydanticCustomError(
                "one_form", "give exactly one of speed [m/s] or speed_kmh [km/h]"
            )
        if (self.vehicle is None) == (self.train is None):
            raise PydanticCustomError("one_form", "give exactly one of [vehicle] or [train]")
        return self

    #: where the scenario came from (set by :func:`load_scenario`; not a scenario key)
    _origin: dict[str, Any] = PrivateAttr(default_factory=dict)

    @property
    def origin(self) -> dict[str, Any]:
        """``source`` (file) and ``overrides`` (``--set``) it was loaded with, for provenance."""
        return dict(self._origin)

    def __eq__(self, other: object) -> bool:
        """Scenarios with equal keys are equal (their :attr:`origin` is not compared)."""
        if not isinstance(other, Scenario):
            return NotImplemented
        return self.__dict__ == other.__dict__

    def with_origin(self, source: str | None, overrides: list[str] | None) -> "Scenario":
        """Record the file and the overrides this scenario was loaded with (:attr:`origin`)."""
        self._origin = {"source": source, "overrides": list(overrides or [])}
        return self

    @property
    def speed_ms(self) -> float:
        """Train speed c [m/s]."""
        if self.speed is not None:
            return float(self.speed)
        if self.speed_kmh is None:  # excluded by the validator
            raise ScenarioError("give exactly one of speed [m/s] or speed_kmh [km/h]")
        return float(self.speed_kmh) / 3.6

    def input_warnings(self) -> list[str]:
        """Out-of-range values (:mod:`~frequency.scenario.plausibility`), one per line."""
        return range_warnings(self)

    def vehicles(self) -> list[tuple[Vehicle, float]]:
        """Vehicles in running order with the gap before each [m] (0 for the first)."""
        if self.vehicle is not None:
            return [(self.vehicle, 0.0)]
        if self.train is None:  # excluded by the validator
            raise ScenarioError("give exactly one of [vehicle] or [train]")
        out: list[tuple[Vehicle, float]] = []
        for unit in self.train.units:
            for _ in range(unit.count):
                out.append((unit.vehicle, unit.gap if out else 0.0))
        return out


# ------------------------------------------------------------------------------------- reading
_TAGS = set(VEHICLE_TYPES) | set(ROUGHNESS_KINDS)


def _field_unit(model: type[BaseModel], loc: tuple) -> str:
    """Unit in brackets from the description of the field at ``loc``, or ''."""
    cur: Any = model
    desc = ""
    for part in loc:
        if isinstance(part, int) or part in _TAGS:
            continue
        fields = getattr(cur, "model_fields", None)
        if not fields or part not in fields:
            return ""
        info = fields[part]
        desc = info.description or ""
        ann = info.annotation
        cur = _first_model(ann)
    m = re.search(r"\[([^\]]+)\]\s*$", desc) or re.search(r"\[([^\]]+)\]", desc)
    return m.group(1) if m else ""


def key_unit(path: str) -> str:
    """SI unit of the scenario key ``path`` (``track.railpad.stiffness`` -> ``N/m``), or ''.

    Read from the field's description, as the error messages do; list items are addressed by
    index (``train.units.0.count``).
    """
    loc = tuple(int(p) if p.isdigit() else p for p in path.split("."))
    return _field_unit(Scenario, loc)


def _first_model(ann: Any) -> Any:
    import typing

    if isinstance(ann, type) and issubclass(ann, BaseModel):
        return ann
    for a in typing.get_args(ann):
        got = _first_model(a)
        if got is not None:
            return got
    return None


def _format_errors(exc: ValidationError, source: str) -> str:
    lines = []
    for err in exc.errors():
        loc = tuple(p for p in err["loc"] if not (isinstance(p, str) and p in _TAGS))
        loc = tuple(p for p in loc if not (isinstance(p, str) and p.startswith("function-")))
        path = ".".join(str(p) for p in loc) or "(top level)"
        msg = err["msg"]
        if err["type"] == "extra_forbidden":
            msg = "unknown key"
        elif err["type"] == "missing":
            msg = "missing"
        unit = _field_unit(Scenario, err["loc"])
        given = err.get("input")
        value = ""
        if err["type"] not in ("missing",) and not isinstance(given, dict):
            value = f" (got {given!r})"
        tail = f"; expected unit [{unit}]" if unit and "[" not in msg else ""
        lines.append(f"{path}: {msg}{value}{tail}")
    head = f"invalid scenario {source}: " if source else "invalid scenario: "
    return head + "; ".join(lines)


def scenario_from_dict(data: dict[str, Any], source: str = "") -> Scenario:
    """Validate a mapping (as read from TOML) into a :class:`Scenario`.

    Raises
    ------
    ScenarioError
        Naming each offending key path, the value and the expected unit.
    """
    try:
        return Scenario.model_validate(data)
    except ValidationError as exc:
        raise ScenarioError(_format_errors(exc, source)) from None


def parse_value(text: str) -> Any:
    """A ``--set``/``--param`` value parsed as TOML (``1.5e9``, ``"rigid"``); else a string."""
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        return text


def apply_overrides(data: dict[str, Any], overrides: list[str] | None) -> dict[str, Any]:
    """Return a copy of ``data`` with ``path=value`` overrides applied (``--set``).

    Values are parsed as TOML (``1.5e9``, ``"rigid"``, ``true``); a bare word is a string.
    List items are addressed by index (``train.units.0.count=3``).
    """
    import copy

    out = copy.deepcopy(data)
    for item in overrides or []:
        if "=" not in item:
            raise ScenarioError(f"--set {item!r}: expected path=value")
        path, text = item.split("=", 1)
        keys = path.strip().split(".")
        if not all(keys):
            raise ScenarioError(f"--set {item!r}: the key path before '=' has an empty part")
        cur: Any = out
        for i, k in enumerate(keys[:-1]):
            if isinstance(cur, list):
                try:
                    cur = cur[int(k)]
                except (ValueError, IndexError):
                    raise ScenarioError(f"--set {path}: no list item {k!r}") from None
                continue
            if k not in cur or not isinstance(cur[k], (dict, list)):
                cur[k] = {}
            cur = cur[k]
        last = keys[-1]
        if isinstance(cur, list):
            try:
                cur[int(last)] = parse_value(text.strip())
            except (ValueError, IndexError):
                raise ScenarioError(f"--set {path}: no list item {last!r}") from None
        else:
            cur[last] = parse_value(text.strip())
    return out


def read_toml(path: str | Path) -> dict[str, Any]:
    """Read a TOML file into a dict, with a one-line error naming the file."""
    p = Path(path)
    if not p.is_file():
        raise ScenarioError(f"scenario file not found: {p}")
    try:
        with p.open("rb") as fh:
            return tomllib.load(fh)
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError(f"{p}: not valid TOML: {exc}") from None
    except UnicodeDecodeError:
        raise ScenarioError(f"{p}: not a text (UTF-8) TOML file") from None


def load_scenario(path: str | Path | None = None, overrides: list[str] | None = None) -> Scenario:
    """Read and validate a scenario file (default: the bundled default scenario).

    Parameters
    ----------
    path : str or Path, optional
        TOML file; ``None`` selects :func:`default_scenario_path`. A bare name such as
        ``one_axle_uic60`` is looked up among the bundled scenarios.
    overrides : list of str, optional
        ``path=value`` strings applied before validation (the CLI's ``--set``).
    """
    p = resolve_scenario_path(path)
    data = apply_overrides(read_toml(p), overrides)
    return scenario_from_dict(data, source=str(p)).with_origin(str(p), overrides)


def resolve_scenario_path(path: str | Path | None) -> Path:
    """The file a scenario argument names: a path, a bundled name, or None (the default)."""
    p = Path(path) if path is not None else default_scenario_path()
    if not p.exists() and p.suffix == "" and (bundled_dir() / f"{p.name}.toml").exists():
        p = bundled_dir() / f"{p.name}.toml"
    return p


def bundled_dir() -> Path:
    """Directory of the bundled scenarios: the package data of ``railmbs_scenarios``.

    In the repository that is ``scenarios/`` at the root (mapped to the package name by
    ``pyproject.toml``); after an install it is the installed package folder. Located with
    :func:`importlib.resources.files`, so it does not depend on where the sources sit.
    """
    root = importlib.resources.files("railmbs_scenarios")
    path = Path(str(root))
    if not path.is_dir():  # a zipped install: not supported, the wheel is installed unpacked
        raise ScenarioError(f"bundled scenarios are not a folder on disk: {root}")
    return path


def default_scenario_path() -> Path:
    """The bundled default scenario: Skoda E 699 on R65 rail and SB8 sleepers (Table 2.1)."""
    return bundled_dir() / "skoda_e699_r65_sb8.toml"


def bundled_scenarios() -> list[Path]:
    """All bundled scenario files."""
    return sorted(bundled_dir().glob("*.toml"))
