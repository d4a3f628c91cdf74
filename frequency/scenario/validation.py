"""``[validation]`` section: Monte-Carlo ensembles against eq. 2.10 (``railmbs validate``)."""
from __future__ import annotations

from typing import Annotated, Literal

from pydantic import BaseModel, ConfigDict, Field


class ValidationSection(BaseModel):
    """Ensemble settings; every field has a default."""

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False, strict=True)

    seed: int = Field(0, ge=0, description="root seed of the ensemble SeedSequence [-]")
    passages: int | None = Field(
        None, ge=1,
        description="number of passages; default: sized so that a correct model's primary "
        "quantity (sigma_Q) passes its interval test with probability power [-]")
    target_halfwidth: float | None = Field(
        None, gt=0, lt=0.5,
        description="size the ensemble for this relative half width of the sigma_Q interval "
        "(at the per-test level) instead of by power; default: by power [-]")
    confidence: float = Field(
        0.95, gt=0.5, lt=1,
        description="family-wise confidence of the verdict: each of the m judged quantities' "
        "sigma intervals is taken at 1 - (1 - confidence)/m (Bonferroni); also the level of the "
        "PSD bands [-]")
    power: float = Field(
        0.9, gt=0.5, lt=1,
        description="probability with which a correct model's primary quantity (Q) passes in a "
        "sized ensemble [-]")
    min_passages: int = Field(8, ge=2, description="fewest passages of a sized ensemble [-]")
    max_passages: int = Field(
        160, ge=2, description="most passages of a sized ensemble (run-time cap) [-]")
    discrete_passages: int = Field(
        16, ge=0,
        description="passages of the discrete-support companion case (0: skip it) [-]")
    contact: Literal["linear", "hertz"] = Field(
        "linear", description="contact law of the acceptance ensembles [-]")
    segment_duration: float | None = Field(
        None, gt=0,
        description="Welch segment length; default half the evaluation window [s]")
    psd_fraction: float = Field(
        0.9, gt=0, le=1,
        description="least fraction of PSD bins inside the confidence band for a pass [-]")
    pad_time: float = Field(
        6.0, gt=0,
        description="zero padding of the FFT filtering, longer than the slowest vehicle mode's "
        "decay [s]")
    linearity_scales: list[float] = Field(
        default_factory=lambda: [0.25, 0.5, 1.0, 2.0, 4.0, 8.0, 16.0], min_length=1,
        description="roughness amplitude factors of the linearity study (PSD x factor^2) [-]")
    linearity_speeds: list[float] = Field(
        default_factory=lambda: [10.0, 20.0, 30.0], min_length=1,
        description="train speeds of the linearity study [m/s]")
    linearity_passages: int = Field(
        3, ge=1, description="passages per point of the linearity study [-]")
    wheel_flat_length: float = Field(
        0.05, gt=0, description="length of the wheel flat of the linearity study [m]")
    standing_speeds: list[Annotated[float, Field(gt=0)]] | None = Field(
        None, min_length=1,
        description="speeds of the standing-load error on discrete support against the moving "
        "periodic model (run with every discrete-support case); default: the scenario's speed, "
        "and the linearity_speeds when the linearity study runs [m/s]")
    validity_tolerance: float = Field(
        0.05, gt=0, lt=1,
        description="largest |sigma_Q,Hertz / sigma_Q,linear - 1| for linear theory to hold [-]")
