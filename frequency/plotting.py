"""Figures of the frequency-domain results (the only module of ``frequency`` using matplotlib).

Functions take a :class:`frequency.results.FrequencyResult` and return a matplotlib Figure;
:func:`save_standard_figures` writes the three an engineer looks at first: rail receptance
magnitude and phase (the paper's Fig. 2.3), sleeper acceleration PSD (Fig. 2.4) and the wheel-force
PSD.
"""
from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from frequency.formatting import display_unit, fmt_number  # noqa: E402
from frequency.quantities import psd_unit  # noqa: E402
from frequency.sweep import coord_label  # noqa: E402

if TYPE_CHECKING:
    import xarray as xr

    from frequency.results import FrequencyResult

__all__ = [
    "rail_receptance_figure", "psd_figure", "save_standard_figures", "sweep_figure",
    "save_sweep_figure",
]


def rail_receptance_figure(res: FrequencyResult, wheel: int = 0) -> Figure:
    """Rail point receptance under ``wheel`` (index): magnitude [m/N] and phase [deg]."""
    r = res.receptance_rail[:, wheel, wheel]
    fig, (ax1, ax2) = plt.subplots(2, 1, sharex=True, figsize=(7, 6))
    ax1.loglog(res.f_hz, np.abs(r))
    ax1.set_ylabel("receptance |v1/Q| [m/N]")
    ax1.set_title(f"Vertical track receptance, {res.scenario.name}, wheel {wheel + 1}")
    ax1.grid(True, which="both", alpha=0.3)
    ax2.semilogx(res.f_hz, np.degrees(np.angle(r)))
    ax2.set_ylabel("phase of v1/Q [deg]")
    ax2.set_xlabel("frequency f [Hz]")
    ax2.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    return fig


def psd_figure(res: FrequencyResult, name: str, title: str | None = None) -> Figure:
    """One-sided PSD of quantity ``name`` under every wheel [unit^2/Hz], log-log.

    The frequency axis spans the band where the PSD is non-zero (the roughness band within the
    frequency range); the PSD axis the six decades below its peak.
    """
    q = res.quantity(name)
    fig, ax = plt.subplots(figsize=(7, 4.5))
    du, k = display_unit(q.unit)
    for i in range(res.n_wheels):
        label = f"wheel {i + 1}: sigma = {fmt_number(k * q.sigma[i], du)}"
        shown = np.where(q.psd[:, i] > 0, q.psd[:, i], np.nan)  # no drop to zero off the band
        ax.loglog(res.f_hz, shown, label=label)
    top = float(np.max(q.psd)) if np.max(q.psd) > 0 else 1.0
    ax.set_ylim(top * 1e-6, top * 3.0)  # six decades below the peak: the range that matters
    live = np.flatnonzero(np.any(q.psd > top * 1e-12, axis=1))
    if live.size:
        lo, hi = res.f_hz[live[0]], res.f_hz[live[-1]]
        ax.set_xlim(lo / 1.1, hi * 1.1)
    ax.set_xlabel("frequency f [Hz]")
    ax.set_ylabel(f"PSD of {name} [{psd_unit(q.unit)}]")
    ax.set_title(title or f"{q.description} ({res.scenario.name})")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize="small", loc="best")
    fig.tight_layout()
    return fig


def save_standard_figures(res: FrequencyResult, outdir: str | Path) -> list[Path]:
    """Write rail_receptance.png, sleeper_acceleration_psd.png and wheel_force_psd.png."""
    out = Path(outdir)
    figs = {
        "rail_receptance.png": rail_receptance_figure(res),
        "sleeper_acceleration_psd.png": psd_figure(res, "a2", "Sleeper acceleration PSD"),
        "wheel_force_psd.png": psd_figure(res, "Q", "Wheel-rail force PSD"),
    }
    paths = []
    for name, fig in figs.items():
        fig.savefig(out / name, dpi=120)
        plt.close(fig)
        paths.append(out / name)
    return paths


def sweep_figure(ds: xr.Dataset, names: Sequence[str] = ("Q", "Q1", "Q2", "v1")) -> Figure:
    """Sigma of some quantities (wheel 1) against the first swept key of a sweep Dataset.

    One curve per value of the other swept keys, labelled ``key = value unit``; the legend sits
    below the panels, off the data. A time-domain sweep names its panels' variables in the
    attribute ``figure_variables`` (comma-separated data variables; ``names`` is then unused).
    """
    if ds.attrs.get("figure_variables"):
        variables = [v for v in str(ds.attrs["figure_variables"]).split(",") if v in ds]
    else:
        variables = [f"sigma_{n}" for n in names if f"sigma_{n}" in ds]
    dim = [d for d in ds[variables[0]].dims if d != "wheel"][0]
    fig, axes = plt.subplots(len(variables), 1, sharex=True,
                             figsize=(7.5, 2.3 * len(variables)),
                             squeeze=False)
    axes = axes[:, 0]
    if dim == "case":  # zip mode: plot against the first swept key's values
        keys = [c for c in ds.coords if c not in ("case", "wheel") and ds[c].dims == ("case",)]
        x_dim = keys[0] if keys else "case"
    else:
        x_dim = dim
    handles: list = []
    for ax, var in zip(axes, variables):
        da = ds[var].isel(wheel=0)
        other = [d for d in da.dims if d != dim]
        if other:
            labels = []
            for idx in np.ndindex(*[da.sizes[d] for d in other]):
                sel = dict(zip(other, idx))
                labels.append(", ".join(
                    f"{ds[d].attrs.get('key', d)} = {ds[d].values[i]:.4g}"
                    + (f" {ds[d].attrs['units']}"
                       if ds[d].attrs.get("units", "-") not in ("", "-") else "")
                    for d, i in sel.items()))
                ax.plot(ds[x_dim].values, da.isel(sel).values, marker="o", label=labels[-1])
            handles = ax.get_legend_handles_labels()[0]
        else:
            ax.plot(ds[x_dim].values, da.values, marker="o")
        unit = da.attrs.get("units", "")
        label = f"sigma of {var[6:]}" if var.startswith("sigma_") else var
        ax.set_ylabel(f"{label} [{'-' if unit in ('1', '') else unit}]")
        ax.grid(True, alpha=0.3)
    axes[-1].set_xlabel(coord_label(ds, x_dim))
    run = ds.attrs.get("run", "frf")
    what = "standard deviations" if run == "frf" else \
        f"{run}, {ds.attrs.get('passages')} passage(s) per case,"
    fig.suptitle(f"Sweep of {ds.attrs.get('scenario', '')}: {what} under wheel 1")
    fig.tight_layout()
    if handles:
        labels = [str(h.get_label()) for h in handles]
        ncol = 1 if max(len(t) for t in labels) > 40 else min(4, len(labels))
        # below the panels, off the data; save_sweep_figure keeps it (bbox_inches="tight")
        fig.legend(handles, labels, loc="upper center", bbox_to_anchor=(0.5, 0.0), ncol=ncol,
                   fontsize="small", frameon=False)
    return fig


def save_sweep_figure(ds: xr.Dataset, path: str | Path) -> Path:
    """Write :func:`sweep_figure` to ``path``."""
    fig = sweep_figure(ds)
    fig.savefig(path, dpi=120, bbox_inches="tight")
    plt.close(fig)
    return Path(path)
