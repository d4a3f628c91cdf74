"""``[sweep]`` section: parameter sweeps of the frequency-domain model (``railmbs sweep``)."""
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

    @field_validator("parameters")
    @classmethod
    def _non_empty(cls, v: dict) -> dict:
        for key, vals in v.items():
            if not vals:
                raise ValueError(f"{key}: give at least one value")
            if key.startswith("sweep"):
                raise ValueError(f"{key}: the sweep section cannot sweep itself")
        return v
