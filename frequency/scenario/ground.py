"""``[ground]`` section: the soil half-space and the receivers (``railmbs ground``).

Damping is given as **damping ratios** zeta (complex moduli mu* = mu (1 + 2 i zeta)); a loss
factor eta equals 2 zeta. Theory and assumptions: ``docs/ground.md``.
"""
from __future__ import annotations

from typing import Literal

from pydantic import BaseModel, ConfigDict, Field, field_validator, model_validator
from pydantic_core import PydanticCustomError


class BuildingSection(BaseModel):
    """Vertical screening model of a building standing at every receiver distance."""

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False, strict=True)

    storeys: int = Field(ge=1, le=60, description="number of floors above the foundation [-]")
    floor_mass: float = Field(gt=0, description="mass of one floor carried by the columns [kg]")
    column_stiffness: float = Field(
        gt=0, description="axial stiffness of the columns of one storey [N/m]"
    )
    column_damping: float = Field(
        0.02, ge=0, lt=1, description="hysteretic damping ratio of the column chain [-]"
    )
    slab_frequency: float = Field(
        20.0, gt=0, description="fundamental vertical natural frequency of the slabs [Hz]"
    )
    slab_damping: float = Field(0.03, ge=0, lt=1, description="damping ratio of the slabs [-]")


class SoilProperties(BaseModel):
    """Material of a soil layer or half-space (damping as damping ratios)."""

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False, strict=True)

    shear_wave_speed: float = Field(gt=0, description="elastic shear-wave speed c_s [m/s]")
    compression_wave_speed: float | None = Field(
        None, gt=0,
        description="elastic compression-wave speed c_p; give it or poisson_ratio [m/s]",
    )
    poisson_ratio: float | None = Field(
        None, gt=0, lt=0.5, description="Poisson ratio; give it or compression_wave_speed [-]"
    )
    density: float = Field(gt=0, description="soil density [kg/m^3]")
    shear_damping: float = Field(
        0.02, ge=0, lt=0.5,
        description="shear damping ratio zeta_s, mu* = mu (1 + 2 i zeta_s) (not a loss factor) [-]",
    )
    compression_damping: float = Field(
        0.02, ge=0, lt=0.5,
        description="damping ratio zeta_p of the constrained modulus, M* = M (1 + 2 i zeta_p) [-]",
    )

    @model_validator(mode="after")
    def _one_speed_form(self) -> "SoilProperties":
        given = [n for n in ("compression_wave_speed", "poisson_ratio") if getattr(self, n)]
        if len(given) != 1:
            raise PydanticCustomError(
                "one_form",
                "give exactly one of compression_wave_speed [m/s] or poisson_ratio [-]; got "
                "{given}", {"given": ", ".join(given) or "none"},
            )
        if self.compression_wave_speed is not None and (
            self.compression_wave_speed <= self.shear_wave_speed * (4.0 / 3.0) ** 0.5
        ):
            raise PydanticCustomError(
                "cp", "compression_wave_speed [m/s] must exceed sqrt(4/3) shear_wave_speed"
            )
        return self


class FitAssumptionsSection(BaseModel):
    """Soil properties the ``railmbs ground-frf`` half-space fit assumes.

    Without a scenario the command builds it from its options (``--density``, ``--poisson``);
    with one, from the scenario's ``[ground]`` soil (the top layer when layers are given).
    """

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False, strict=True)

    density: float = Field(
        1850.0, gt=0,
        description="soil density for G = rho c_s^2; default a medium-dense sandy loam "
        "(docs/ground.md, section 5) [kg/m^3]",
    )
    poisson_ratio: float | None = Field(
        None, gt=-1, lt=0.5,
        description="Poisson ratio of the half-space model; None: fitted with c_R, zeta and "
        "n [-]",
    )


class LayerSection(SoilProperties):
    """A horizontal soil layer over the half-space (or over the next layer)."""

    thickness: float = Field(gt=0, description="layer thickness [m]")


class GroundSection(SoilProperties):
    """Soil (half-space, optional layers over it), sleeper footprint, passage and receivers.

    The top-level soil fields describe the half-space; ``layers`` (from the surface down) lie
    over it.
    """

    distances: list[float] = Field(
        default_factory=lambda: [8.0, 16.0, 24.0], min_length=1,
        description="receiver distances from the track axis, strictly increasing [m]",
    )
    footprint_length: float | None = Field(
        None, gt=0,
        description="sleeper footprint across the track; default track.sleeper.length or 2.6 [m]",
    )
    footprint_width: float = Field(
        0.26, gt=0, description="sleeper footprint (base width) along the track [m]"
    )
    wheel_correlation: Literal["cross_spectral", "incoherent"] = Field(
        "cross_spectral",
        description="wheel forces correlated through the common roughness (cross_spectral) or "
        "incoherent line of sources [-]",
    )
    source_model: Literal["all_sleepers", "single_sleeper_eq31"] = Field(
        "all_sleepers",
        description="force into the ground: every sleeper loaded by every wheel along the rail's "
        "deflection line (all_sleepers), or the paper's eq. 3.1 form from the sleeper under "
        "each wheel alone (single_sleeper_eq31, about 8-10 dB low) [-]",
    )
    footprint_pressure: Literal["sleeper_model", "uniform"] = Field(
        "sleeper_model",
        description="pressure along the sleeper footprint: the ballast pressure of the sleeper "
        "model (ritz_beam; uniform for a rigid sleeper) or uniform [-]",
    )
    rails: Literal["coherent", "incoherent", "correlated"] = Field(
        "coherent",
        description="how the two rails' forces add at a sleeper: coherent (upper bound, the "
        "symmetric per-rail track model), incoherent (-3 dB) or correlated by rail_coherence [-]",
    )
    rail_coherence: float | None = Field(
        None, ge=0, le=1,
        description="real cross-rail coherence gamma of the roughness (not squared) for "
        "rails = 'correlated': PSD factor 2 (1 + gamma) [-]",
    )
    bay_positions: int = Field(
        2, ge=1, le=64,
        description="continuous support: positions of the wheels in a sleeper bay averaged over "
        "the passage (1 and 8 differ by < 0.05 % on the default scenario) [-]",
    )
    passage_margin: float = Field(
        0.0, ge=0,
        description="window of the passage average beyond the first and last wheels [m]",
    )
    min_hz: float = Field(1.0, gt=0, description="lowest frequency of the ground analysis [Hz]")
    max_hz: float = Field(
        250.0, gt=0, description="highest frequency of the ground analysis [Hz]"
    )
    layers: list[LayerSection] = Field(
        default_factory=list,
        description="horizontal layers from the surface down over the half-space above; needs "
        "damping ratios >= 0.005 [m, m/s, kg/m^3, -]",
    )
    building: BuildingSection | None = Field(
        None, description="optional building on the ground motion: floor response spectra "
        "[kg, N/m, Hz, -]",
    )

    @field_validator("distances")
    @classmethod
    def _increasing(cls, v: list[float]) -> list[float]:
        if any(d <= 0 for d in v):
            raise PydanticCustomError("gt", "distances must be > 0 [m]")
        if any(b <= a for a, b in zip(v, v[1:])):
            raise PydanticCustomError("increasing", "distances must be strictly increasing [m]")
        return v

    @model_validator(mode="after")
    def _checks(self) -> "GroundSection":
        if self.min_hz >= self.max_hz:
            raise PydanticCustomError("range", "min_hz [Hz] must be < max_hz [Hz]")
        if self.rails == "correlated" and self.rail_coherence is None:
            raise PydanticCustomError(
                "rails", "rails = 'correlated' needs rail_coherence (0..1) [-]"
            )
        if self.rails != "correlated" and self.rail_coherence is not None:
            raise PydanticCustomError(
                "rails", "rail_coherence [-] is used only with rails = 'correlated', got "
                "rails = '{rails}'", {"rails": self.rails},
            )
        if self.footprint_length is not None and self.distances[0] <= self.footprint_length / 2:
            raise PydanticCustomError(
                "footprint", "distances [m] must exceed half the footprint_length [m]"
            )
        return self
