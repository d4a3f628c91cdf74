"""Result objects of the frequency-domain model and their files.

:class:`FrequencyResult` holds, in SI, the frequency axis [Hz] and for every quantity under every
wheel its FRF from the roughness, one-sided PSD [unit^2/Hz] and standard deviation; plus the
receptances of vehicle, rail and sleeper. :meth:`FrequencyResult.write` writes ``summary.json``,
``psd.csv``, ``receptance.csv`` and ``results.nc`` (xarray/netCDF, complex FRFs, units as
attributes). Names, units and the wheel naming are those of :mod:`frequency.quantities` (the
``wheel`` coordinate 1..p, CSV columns ``Q_w1 [N^2/Hz]``); every file carries the
``schema_version`` of :mod:`frequency.outputs`, ``summary.json`` the provenance.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from frequency import outputs
from frequency.quantities import psd_unit, wheel_column, wheel_coordinate
from frequency.coupling import cross_psd

__all__ = ["Quantity", "FrequencyResult", "ModeConvergence", "SigmaQuadrature"]


@dataclass(frozen=True)
class ModeConvergence:
    """How a Ritz mode count was obtained.

    Attributes
    ----------
    modes : int
        Number of modes used [-].
    change : float
        Largest change of any output, relative to its peak over the check frequencies, between
        ``modes`` and the next refinement [-] (0 for the rigid sleeper).
    tolerance : float
        The section's ``tolerance`` [-].
    auto : bool
        ``modes = auto`` (else a fixed number, checked against one refinement).
    """

    modes: int
    change: float
    tolerance: float
    auto: bool

    @property
    def converged(self) -> bool:
        """Whether the last change is below the tolerance."""
        return self.change < self.tolerance


@dataclass(frozen=True)
class SigmaQuadrature:
    """How the standard deviations were integrated (:mod:`frequency.quadrature`).

    Attributes
    ----------
    band_hz : (float, float)
        Integration band: the roughness band intersected with the frequency range [Hz].
    roughness_band_hz : (float, float)
        c / wavelength_max .. c / wavelength_min [Hz].
    points : int
        Frequencies at which the model was evaluated [-].
    panels : int
        Panels of the final adaptive rule [-].
    rtol : float
        Tolerance on every variance [-].
    converged : bool
        Whether every variance met ``rtol``.
    sigma_relative_error : dict
        Quantity -> estimated relative error of sigma per wheel (half that of sigma^2) [-].
    """

    band_hz: tuple[float, float]
    roughness_band_hz: tuple[float, float]
    points: int
    panels: int
    rtol: float
    converged: bool
    sigma_relative_error: dict[str, np.ndarray]

    @property
    def max_sigma_relative_error(self) -> float:
        """Largest estimated relative error of any sigma [-]."""
        return float(max((float(np.max(v)) for v in self.sigma_relative_error.values()),
                         default=0.0))

    def summary(self) -> dict[str, Any]:
        """JSON-ready description (units in the keys)."""
        return {
            "method": "adaptive Simpson in ln f with Richardson extrapolation "
                      "(frequency.quadrature), independent of the output grid",
            "band_Hz": list(self.band_hz),
            "roughness_band_Hz": list(self.roughness_band_hz),
            "points": self.points,
            "panels": self.panels,
            "variance_rtol": self.rtol,
            "converged": self.converged,
            "sigma_relative_error_estimate_max": self.max_sigma_relative_error,
        }


@dataclass(frozen=True)
class Quantity:
    """One output quantity at every wheel.

    Attributes
    ----------
    name, unit, description : str
        Short name (``Q1``), SI unit, meaning.
    frf : ndarray (nf, p, p), complex
        Output at wheel i per unit roughness at wheel j [unit/m].
    psd : ndarray (nf, p)
        One-sided PSD under each wheel [unit^2/Hz].
    sigma : ndarray (p,)
        Standard deviation [unit]: the converged quadrature of the PSD over the roughness band
        within the frequency range (:mod:`frequency.quadrature`), not an integral over ``psd``
        on the output grid.
    phasor : ndarray (nf, p), complex
        Response to the common roughness of the leading wheel, frf @ rho [unit/m].
    """

    name: str
    unit: str
    description: str
    frf: np.ndarray
    psd: np.ndarray
    sigma: np.ndarray
    phasor: np.ndarray


@dataclass(frozen=True)
class FrequencyResult:
    """Solution of :func:`frequency.model.solve` (SI; frequencies in Hz)."""

    scenario: Any
    f_hz: np.ndarray
    speed: float
    wheel_positions: np.ndarray
    beam_positions: np.ndarray
    half_length: float
    static_loads: np.ndarray
    k_lin: np.ndarray
    hertz_constant: float
    modes: dict[str, int]
    roughness_psd: np.ndarray
    receptance_wheel: np.ndarray
    receptance_rail: np.ndarray
    sleeper: Any
    quantities: dict[str, Quantity]
    sleeper_spacing: float
    mode_convergence: dict[str, ModeConvergence] = field(default_factory=dict)
    quadrature: SigmaQuadrature | None = None
    warnings: list[str] = field(default_factory=list)
    solve_seconds: float = field(default=0.0, compare=False)

    @property
    def n_wheels(self) -> int:
        """Number of wheels p."""
        return int(self.wheel_positions.size)

    @property
    def names(self) -> list[str]:
        """Names of the quantities present (sleeper moments only for ``ritz_beam``)."""
        return list(self.quantities)

    def quantity(self, name: str) -> Quantity:
        """The :class:`Quantity` called ``name`` (``Q``, ``Q1``, ``v2``, ...)."""
        try:
            return self.quantities[name]
        except KeyError:
            raise KeyError(
                f"no quantity {name!r} in this result; available: {', '.join(self.quantities)}"
            ) from None

    def psd_matrix(self, name: str) -> np.ndarray:
        """Cross-PSD matrix between wheels (eq. 2.10), shape (nf, p, p) [unit^2/Hz]."""
        return cross_psd(self.roughness_psd, self.quantity(name).phasor)

    def sigma(self, name: str) -> np.ndarray:
        """Standard deviation of ``name`` under each wheel [unit]."""
        return self.quantity(name).sigma

    def design_forces(self) -> dict[str, Any]:
        """Design wheel force Q_static + k sigma_Q [N] and dynamic factor per wheel."""
        k = self.scenario.design.k_sigma
        s = self.sigma("Q")
        return {
            "k_sigma": k,
            "design_force_N": (self.static_loads + k * s).tolist(),
            "dynamic_factor": (1.0 + k * s / self.static_loads).tolist(),
        }

    def receptance_sleeper(self) -> np.ndarray:
        """Sleeper receptance at the rail seat per rail-seat force W2 [m/N], shape (nf,)."""
        return self.sleeper.W2

    # ------------------------------------------------------------------------------ files
    def summary(self) -> dict[str, Any]:
        """JSON-ready summary: provenance, speed, loads, k_lin, modes, sigmas with units.

        ``sigma`` maps each quantity to its ``unit``, ``description`` and ``per_wheel`` (a list
        in wheel order 1..p, as in the time-domain ``summary.json``).
        """
        sig = {n: {"unit": q.unit, "description": q.description,
                   "per_wheel": [float(v) for v in q.sigma]}
               for n, q in self.quantities.items()}
        sc = self.scenario
        return {
            **outputs.provenance(sc),
            "scenario": sc.name,
            "support": sc.track.support,
            "sleeper_model": sc.track.sleeper.model,
            "speed_m_per_s": self.speed,
            "speed_km_per_h": self.speed * 3.6,
            "frequency_range_Hz": [float(sc.frequency.min_hz), float(sc.frequency.max_hz)],
            "output_grid": {"spacing": sc.frequency.grid_kind,
                            "range_Hz": [float(self.f_hz[0]), float(self.f_hz[-1])],
                            "count": int(self.f_hz.size)},
            "frequency_count": int(self.f_hz.size),
            "wheel": wheel_coordinate(self.n_wheels),
            "wheel_positions_m": self.wheel_positions.tolist(),
            "static_wheel_loads_N": self.static_loads.tolist(),
            "k_lin_N_per_m": self.k_lin.tolist(),
            "hertz_constant_N_per_m1.5": self.hertz_constant,
            "rail_half_length_m": self.half_length,
            "modes_used": self.modes,
            "modes_convergence": {
                k: {"modes": m.modes, "auto": m.auto, "relative_change": m.change,
                    "tolerance": m.tolerance, "converged": m.converged}
                for k, m in self.mode_convergence.items()},
            "sigma_quadrature": self.quadrature.summary() if self.quadrature else None,
            "sigma": sig,
            "design": self.design_forces(),
            "warnings": list(self.warnings),
            "solve_seconds": self.solve_seconds,
        }

    def to_xarray(self) -> Any:
        """Return an xarray Dataset: complex FRFs (f, wheel, input_wheel), PSDs, sigmas, attrs."""
        import xarray as xr

        p = self.n_wheels
        wheels = wheel_coordinate(p)
        coords = {"f": ("f", self.f_hz, {"units": "Hz"}),
                  "wheel": ("wheel", wheels, {"long_name": "wheel number, 1 leading"}),
                  "input_wheel": ("input_wheel", wheels,
                                  {"long_name": "wheel whose roughness is the input"})}
        data: dict[str, tuple[tuple[str, ...], np.ndarray, dict[str, str]]] = {}
        for n, q in self.quantities.items():
            data[f"frf_{n}"] = (("f", "wheel", "input_wheel"), q.frf,
                                {"units": f"{q.unit}/m", "long_name": f"FRF roughness -> {n}",
                                 "description": q.description})
            data[f"psd_{n}"] = (("f", "wheel"), q.psd,
                                {"units": psd_unit(q.unit), "long_name": f"one-sided PSD of {n}"})
            data[f"sigma_{n}"] = (("wheel",), q.sigma,
                                  {"units": q.unit, "long_name": f"standard deviation of {n}"})
        data["receptance_wheel"] = (("f", "wheel", "input_wheel"), self.receptance_wheel,
                                    {"units": "m/N"})
        data["receptance_rail"] = (("f", "wheel", "input_wheel"), self.receptance_rail,
                                   {"units": "m/N"})
        data["receptance_sleeper"] = (("f",), self.sleeper.W2, {"units": "m/N"})
        data["roughness_psd"] = (("f",), self.roughness_psd, {"units": "m^2/Hz"})
        data["static_load"] = (("wheel",), self.static_loads, {"units": "N"})
        data["k_lin"] = (("wheel",), self.k_lin, {"units": "N/m"})
        data["wheel_position"] = (("wheel",), self.wheel_positions,
                                  {"units": "m", "long_name": "distance behind leading wheel"})
        attrs = {"scenario": self.scenario.name, "speed_m_per_s": self.speed,
                 "conventions": "exp(+i w t); displacements down, forces compression; "
                                "one-sided PSD per Hz",
                 "schema_version": outputs.SCHEMA_VERSION,
                 "code_version": outputs.code_version(),
                 "warnings": "\n".join(self.warnings)}
        if self.quadrature is not None:
            attrs["sigma_band_Hz"] = list(self.quadrature.band_hz)
            attrs["sigma_quadrature_points"] = self.quadrature.points
            attrs["sigma_note"] = ("sigma_* from the converged quadrature over sigma_band_Hz, "
                                   "not the integral of psd_* over this f axis")
        return xr.Dataset(data, coords=coords, attrs=attrs)

    def psd_columns(self) -> dict[str, np.ndarray]:
        """Columns of ``psd.csv``: ``f [Hz]`` and the PSD of every quantity under every wheel."""
        cols = {"f [Hz]": self.f_hz}
        for n, q in self.quantities.items():
            for i in range(self.n_wheels):
                cols[wheel_column(n, i + 1, psd_unit(q.unit))] = q.psd[:, i]
        return cols

    def receptance_columns(self) -> dict[str, np.ndarray]:
        """Columns of ``receptance.csv``: point receptances of rail, sleeper and wheels [m/N]."""
        cols = {"f [Hz]": self.f_hz}
        parts = ([(f"rail_w{i + 1}", self.receptance_rail[:, i, i])
                  for i in range(self.n_wheels)] + [("sleeper", self.sleeper.W2)]
                 + [(f"wheel_w{i + 1}", self.receptance_wheel[:, i, i])
                    for i in range(self.n_wheels)])
        for label, r in parts:
            cols[f"{label}_re [m/N]"] = r.real
            cols[f"{label}_im [m/N]"] = r.imag
        return cols

    def write(self, outdir: str | Path, figures: bool = True) -> list[Path]:
        """Write ``summary.json``, ``psd.csv``, ``receptance.csv``, ``results.nc`` and PNGs.

        Files are written to a temporary directory and moved into ``outdir`` only when all of
        them succeeded, so nothing half-written is left behind on failure.
        """
        import shutil
        import tempfile

        out = Path(outdir)
        out.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryDirectory(dir=out, prefix=".tmp-") as tmp:
            t = Path(tmp)
            outputs.write_csv(t / "psd.csv", self.psd_columns(), fmt="%.8e")
            outputs.write_csv(t / "receptance.csv", self.receptance_columns(), fmt="%.8e")
            self.to_xarray().to_netcdf(t / "results.nc", engine="netcdf4", auto_complex=True)
            if figures:
                from frequency import plotting

                plotting.save_standard_figures(self, t)
            summary = self.summary()
            summary["files"] = outputs.describe_files(
                sorted(t.iterdir()) + [t / "summary.json"])
            outputs.write_json(t / "summary.json", summary)
            written = []
            for src in sorted(t.iterdir()):
                dst = out / src.name
                shutil.move(str(src), dst)
                written.append(dst)
        return written
