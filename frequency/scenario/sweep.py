"""``[sweep]`` section: parameter sweeps (``railmbs sweep``).

Sweeps of the frequency-domain model, of time-domain passages and of Hertz-versus-linear
contact studies (``run``).
"""
from __future__ import annotations

from typing import Literal

from pydantic import BaseModel, ConfigDict, Field, field_validator


class SweepSection(BaseModel):
    """Parameters to vary: scenario key path -> list of values (each a valid value of that key)."""

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False, strict=True)

    parameters: dict[str, list[float | int | str | bool]] = Field(
        default_factory=dict,
        description="key path (e.g. 'track.railpad.stiffness') -> values, in the key's unit [SI]",
    )
    mode: Literal["grid", "zip"] = Field(
        "grid", description="grid: every combination; zip: the i-th values together [-]"
    )
    run: Literal["frf", "simulate", "linearity"] = Field(
        "frf", description="what each point runs: frf: the frequency-domain model (sigmas, design "
        "forces); simulate: `passages` time-domain passages with simulation.contact (sigmas, "
        "peak forces, loss of contact); linearity: the same passages with the Hertz and the "
        "linearised contact on the same profiles (sigma ratio Hertz/linear) [-]"
    )
    passages: int = Field(
        1, ge=1, description="time-domain passages per point (run = simulate, linearity) [-]"
    )
    seed: int = Field(
        0, ge=0, description="sweep seed (run = simulate, linearity): point seed = "
        "SeedSequence(seed, spawn_key = hash of the point's values), passage n of a point the "
        "n-th child of its point seed [-]"
    )
    seeds: Literal["per_point", "common"] = Field(
        "per_point", description="per_point: every point draws its own profiles (from its "
        "values, so adding points keeps the others' seeds); common: every point runs the same "
        "profiles, those of the sweep seed (common random numbers: smoother curves) [-]"
    )

    @field_validator("parameters")
    @classmethod
    def _non_empty(cls, v: dict) -> dict:
        for key, vals in v.items():
            if not vals:
                raise ValueError(f"{key}: give at least one value")
            if key.startswith("sweep"):
                raise ValueError(f"{key}: the sweep section cannot sweep itself")
        return v
