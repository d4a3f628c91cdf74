"""``[simulation]`` section: the time-domain Exudyn passage (``railmbs simulate``).

Pure pydantic (no Exudyn import): :func:`frequency.load_scenario` validates a whole file at once.
Every field has a default; ``"auto"`` values are resolved by :mod:`railmbs.simulate` from the
scenario (highest frequency of interest, contact stiffness, vehicle length) and reported in the
run's ``summary.json``.
"""
from __future__ import annotations

import math
from typing import Annotated, Any, Literal, Union

from pydantic import BaseModel, ConfigDict, Field, field_validator, model_validator
from pydantic_core import PydanticCustomError

__all__ = ["SimulationSection", "WheelFlat", "DippedJoint", "Defect"]


class _S(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False, strict=True)


class WheelFlat(_S):
    """A wheel flat: a chord of the running circle, met once per wheel revolution."""

    kind: Literal["wheel_flat"]
    length: float = Field(gt=0, description="length of the flat (chord) [m]")
    wheel: int = Field(1, ge=1, description="wheel carrying the flat, 1 = leading wheel [-]")
    phase: float = Field(
        0.5, ge=0, description="rolled distance of the wheel to the first flat centre [m]"
    )
    shape: Literal["chord", "rounded"] = Field(
        "rounded", description="new (sharp-edged chord) or rounded (1 - cos) flat [-]"
    )


class DippedJoint(_S):
    """A dipped rail joint: a symmetric V-shaped dip of the running surface."""

    kind: Literal["dipped_joint"]
    depth: float = Field(gt=0, description="depth of the dip at the joint [m]")
    length: float = Field(gt=0, description="total length of the dip [m]")
    position: float = Field(
        ge=0,
        description="distance of the joint ahead of the leading wheel's start position [m]",
    )


Defect = Annotated[Union[WheelFlat, DippedJoint], Field(discriminator="kind")]


def _auto_pos(v: Any, unit: str) -> Any:
    if v == "auto":
        return v
    if isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) and v > 0:
        return float(v)
    raise PydanticCustomError("gt", "must be > 0 [{unit}] or 'auto'", {"unit": unit})


class SimulationSection(_S):
    """Time-domain passage settings; every field has a default."""

    contact: Literal["hertz", "linear"] = Field(
        "hertz",
        description="contact law: non-linear Hertz with loss of contact, or the linearised "
        "spring k_lin about the static load (may go into tension) [-]",
    )
    time_step: float | Literal["auto"] | None = Field(
        "auto",
        description="time step h [s]; auto: min(1/(20 f_max), 1/(5 f_contact)) rounded down to "
        "1, 2 or 5 x 10^k [s]",
    )
    max_frequency: float | Literal["auto"] = Field(
        "auto", description="highest frequency of interest f_max; auto: frequency.max_hz [Hz]"
    )
    element_length: float | Literal["auto"] = Field(
        "auto",
        description="rail element length; auto: bending wavelength at f_max / "
        "elements_per_wavelength (a divisor of the spacing when discrete) [m]",
    )
    elements_per_wavelength: float = Field(
        20.0, ge=4,
        description="rail elements per bending wavelength at f_max (20: element-passing lines "
        "of the moving contact converged, docs/time_domain.md) [-]"
    )
    rail_beam: Literal["scenario", "euler", "rayleigh", "timoshenko"] = Field(
        "scenario", description="beam theory of the FE rail; scenario: track.rail.beam [-]"
    )
    rail_shear_modulus: float = Field(8.1e10, gt=0, description="rail shear modulus G [Pa]")
    rail_shear_coefficient: float = Field(
        0.4, gt=0, le=1, description="shear coefficient kappa of the rail section [-]"
    )
    track_length: float | Literal["auto"] = Field(
        "auto",
        description="FE track length; auto: 2 end zones + 2 end margins + vehicle length + "
        "settle_length + evaluation_length [m]",
    )
    end_zone_length: float = Field(6.0, gt=0, description="length of each damped end zone [m]")
    end_zone_damping: float | Literal["auto"] = Field(
        "auto",
        description="peak dashpot per metre of rail at the ends; auto: 2 m_r (2 pi 200 Hz) "
        "[N s/m^2]",
    )
    end_margin: float = Field(
        4.0, ge=0, description="closest distance of any wheel to an end zone [m]"
    )
    settle_length: float = Field(
        4.0, ge=0, description="distance run before the evaluation window [m]"
    )
    fade_length: float = Field(
        1.0, ge=0, description="roughness fade-in (cosine taper) at the start of the run [m]"
    )
    evaluation_length: float = Field(
        20.0, gt=0, description="distance run by the train within the evaluation window [m]"
    )
    recorded_sleepers: list[float] | None = Field(
        None,
        description="sleepers recorded over the passage, as distances ahead of the leading "
        "wheel's start position (nearest sleeper taken); default: one centred in the run [m]",
    )
    newton_tolerance: float = Field(
        1e-3, gt=0, le=1e-2,
        description="relative Newton tolerance of the implicit solver (reduction of the step's "
        "initial residual; 1e-3 changes sigma(Q) by < 1e-4 against 1e-8, 1e-8 stalls) [-]",
    )
    spectral_radius: float = Field(
        0.9, ge=0, le=1, description="generalized-alpha spectral radius at infinity [-]"
    )
    roughness_source: Literal["psd", "sine", "none"] = Field(
        "psd",
        description="rail roughness: random profile from [roughness], a single sinusoid, or "
        "none (defects only) [-]",
    )
    sine_amplitude: float = Field(1e-5, gt=0, description="amplitude of the sinusoid [m]")
    sine_wavelength: float = Field(0.5, gt=0, description="wavelength of the sinusoid [m]")
    defects: list[Defect] = Field(
        default_factory=list, description="discrete defects added to the profile [m]"
    )
    seed: int = Field(0, ge=0, description="seed of the roughness realisation [-]")

    @field_validator("time_step")
    @classmethod
    def _ts(cls, v: Any) -> Any:
        return "auto" if v is None else _auto_pos(v, "s")

    @field_validator("max_frequency")
    @classmethod
    def _fm(cls, v: Any) -> Any:
        return _auto_pos(v, "Hz")

    @field_validator("element_length", "track_length")
    @classmethod
    def _len(cls, v: Any) -> Any:
        return _auto_pos(v, "m")

    @field_validator("end_zone_damping")
    @classmethod
    def _ed(cls, v: Any) -> Any:
        return _auto_pos(v, "N s/m^2")

    @model_validator(mode="after")
    def _fade(self) -> "SimulationSection":
        if self.fade_length > self.settle_length:
            raise PydanticCustomError(
                "fade", "fade_length [m] must not exceed settle_length [m]"
            )
        return self
