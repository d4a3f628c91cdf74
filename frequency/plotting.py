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
from frequency.quantities import psd_unit  # noqa: E402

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
    ax1.set_ylabel("|v1/Q| [m/N]")
    ax1.set_title(f"Vertical track receptance, {res.scenario.name}, wheel {wheel + 1}")
    ax1.grid(True, which="both", alpha=0.3)
    ax2.semilogx(res.f_hz, np.degrees(np.angle(r)))
    ax2.set_ylabel("phase [deg]")
    ax2.set_xlabel("frequency [Hz]")
    ax2.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    return fig


def psd_figure(res: FrequencyResult, name: str, title: str | None = None) -> Figure:
    """One-sided PSD of quantity ``name`` under every wheel [unit^2/Hz]."""
    q = res.quantity(name)
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for i in range(res.n_wheels):
        label = f"wheel {i + 1}: sigma = {q.sigma[i]:.3g} {q.unit}"
        ax.semilogy(res.f_hz, q.psd[:, i], label=label)
    top = float(np.max(q.psd)) if np.max(q.psd) > 0 else 1.0
    ax.set_ylim(top * 1e-6, top * 3.0)  # six decades below the peak: the range that matters
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel(f"PSD of {name} [{psd_unit(q.unit)}]")
    ax.set_title(title or f"{q.description} ({res.scenario.name})")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize="small")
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
    """Sigma of some quantities (wheel 1) against the first swept key of a sweep Dataset."""
    dim = [d for d in ds["sigma_Q"].dims if d != "wheel"][0]
    names = [n for n in names if f"sigma_{n}" in ds]
    fig, axes = plt.subplots(len(names), 1, sharex=True, figsize=(7, 2.2 * len(names)))
    axes = np.atleast_1d(axes)
    for ax, n in zip(axes, names):
        da = ds[f"sigma_{n}"].isel(wheel=0)
        other = [d for d in da.dims if d != dim]
        if other:
            da = da.stack(rest=other)
            for j in range(da.sizes["rest"]):
                ax.plot(ds[dim].values, da.isel(rest=j).values, marker="o",
                        label=str(da["rest"].values[j]))
            ax.legend(fontsize="x-small")
        else:
            ax.plot(ds[dim].values, da.values, marker="o")
        ax.set_ylabel(f"sigma {n} [{da.attrs.get('units', '')}]")
        ax.grid(True, alpha=0.3)
    key = ds[dim].attrs.get("key", dim)
    axes[-1].set_xlabel(key)
    fig.suptitle(f"Sweep of {ds.attrs.get('scenario', '')}: wheel 1")
    fig.tight_layout()
    return fig


def save_sweep_figure(ds: xr.Dataset, path: str | Path) -> Path:
    """Write :func:`sweep_figure` to ``path``."""
    fig = sweep_figure(ds)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return Path(path)
