"""Figures of the ground-vibration results (matplotlib only here).

The only module of :mod:`frequency.ground` using matplotlib. Each function takes computed
results and returns a Figure; nothing is computed here beyond unit conversion for display.
"""
from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.axes import Axes  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

if TYPE_CHECKING:
    from frequency.ground.estimation import CrossSpectra, FrfEstimates
    from frequency.ground.measurements import Record

__all__ = [
    "green_figure",
    "psd_figure",
    "third_octave_figure",
    "records_figure",
    "record_psd_figure",
    "frf_figure",
    "floors_figure",
    "save",
]


_LEGEND_TITLE = "distance from the track"


def _labels(distances: np.ndarray | Sequence[float]) -> list[str]:
    return [f"{d:g} m" for d in distances]


def _finish(fig: Figure, ax: Axes, xlabel: str, ylabel: str, title: str) -> Figure:
    """Common axis labels, grid, legend and layout of the single-axis spectra figures."""
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(title=_LEGEND_TITLE, fontsize="small")
    fig.tight_layout()
    return fig


def green_figure(f_hz: np.ndarray, distances: np.ndarray | Sequence[float], green: np.ndarray,
                 h_eq31: np.ndarray | None = None) -> Figure:
    """Magnitude and phase of the soil receptance (and optionally of H of eq. 3.1)."""
    rows = 3 if h_eq31 is not None else 2
    fig, ax = plt.subplots(rows, 1, figsize=(7, 2.6 * rows), sharex=True)
    for j, lab in enumerate(_labels(distances)):
        ax[0].loglog(f_hz, np.abs(green[:, j]), label=lab)
        ax[1].plot(f_hz, np.unwrap(np.angle(green[:, j])), label=lab)
        if h_eq31 is not None:
            ax[2].loglog(f_hz, np.abs(h_eq31[:, j]), label=lab)
    ax[0].set_ylabel("receptance |G| [m/N]")
    ax[1].set_ylabel("phase of G [rad]")
    ax[0].set_title("Half-space surface receptance (footprint load)")
    if h_eq31 is not None:
        ax[2].set_ylabel("|H| = |w / v2| [-]")
    ax[-1].set_xlabel("frequency f [Hz]")
    ax[0].legend(title=_LEGEND_TITLE, fontsize="small")
    for a in ax:
        a.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    return fig


def psd_figure(f_hz: np.ndarray, distances: np.ndarray | Sequence[float], psd: np.ndarray,
               quantity: str, unit: str) -> Figure:
    """PSDs at the receivers on log axes."""
    fig, ax = plt.subplots(figsize=(7, 4))
    for j, lab in enumerate(_labels(distances)):
        ax.loglog(f_hz, psd[:, j], label=lab)
    return _finish(fig, ax, "frequency f [Hz]", f"{quantity} PSD [{unit}]",
                   f"Ground surface {quantity} PSD during the passage (one-sided)")


def third_octave_figure(bands: dict[str, np.ndarray], distances: np.ndarray | Sequence[float],
                        reference_label: str) -> Figure:
    """One-third-octave band levels as grouped bars."""
    fig, ax = plt.subplots(figsize=(9, 4))
    n = len(distances)
    x = np.arange(bands["centre"].size)
    width = 0.8 / n
    for j, lab in enumerate(_labels(distances)):
        ax.bar(x + (j - (n - 1) / 2) * width, bands["level"][:, j], width, label=lab)
    ax.set_xticks(x)
    ax.set_xticklabels([f"{v:g}" for v in bands["nominal"]], rotation=90)
    ax.set_xlabel("one-third-octave band centre [Hz]")
    ax.set_ylabel(f"velocity level Lv [dB {reference_label}]")
    ax.grid(True, axis="y", alpha=0.3)
    ax.legend(title=_LEGEND_TITLE, fontsize="small")
    fig.tight_layout()
    return fig


def records_figure(x: Record, y: Record, labels: Sequence[str] = ("input", "output"),
                   unit: str = "m/s^2") -> Figure:
    """Time histories of two records (the paper's Fig. 3.1, top)."""
    fig, ax = plt.subplots(2, 1, figsize=(8, 4.5), sharex=True)
    for a, rec, lab in zip(ax, (x, y), labels):
        a.plot(np.arange(rec.data.size) / rec.fs, rec.data, lw=0.5)
        a.set_ylabel(f"{lab} [{unit}]")
        a.grid(True, alpha=0.3)
    ax[-1].set_xlabel("time t [s]")
    fig.tight_layout()
    return fig


def record_psd_figure(cs: CrossSpectra, labels: Sequence[str] = ("input", "output"),
                      unit: str = "(m/s^2)^2/Hz") -> Figure:
    """Welch PSDs at both points (Fig. 3.1, middle)."""
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.semilogy(cs.f_hz, cs.sxx, label=labels[0])
    ax.semilogy(cs.f_hz, cs.syy, label=labels[1])
    return _finish(fig, ax, "frequency f [Hz]", f"PSD [{unit}]",
                   f"Welch, {cs.window} window, {cs.nperseg} samples, {cs.n_averages} averages")


def frf_figure(est: FrfEstimates, band: tuple[float, float] | None = None) -> Figure:
    """|H|^2 of the paper, |H1|^2, |H2|^2 and the coherence (Fig. 3.1, bottom)."""
    fig, ax = plt.subplots(2, 1, figsize=(7, 5.5), sharex=True)
    ax[0].semilogy(est.f_hz, est.h2_paper, label="|H|^2 = S_yy/S_xx (paper)")
    ax[0].semilogy(est.f_hz, np.abs(est.h1) ** 2, label="|H1|^2", alpha=0.8)
    ax[0].semilogy(est.f_hz, np.abs(est.h2) ** 2, label="|H2|^2", alpha=0.8)
    ax[0].set_ylabel("|H(f)|^2 [-]")
    ax[0].legend()
    ax[1].plot(est.f_hz, est.coherence)
    ax[1].set_ylabel("coherence [-]")
    ax[1].set_ylim(0, 1.05)
    ax[1].set_xlabel("frequency f [Hz]")
    if band is not None:
        for a in ax:
            a.axvspan(*band, color="0.9", zorder=0)
    for a in ax:
        a.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    return fig


def floors_figure(f_hz: np.ndarray, distances: np.ndarray | Sequence[float],
                  ground_psd_v: np.ndarray, floor_psd_v: np.ndarray) -> Figure:
    """Floor velocity PSDs of the building at the nearest receiver, with the free field."""
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.loglog(f_hz, ground_psd_v[:, 0], "k", lw=1.5, label="free field")
    for n in range(floor_psd_v.shape[2]):
        ax.loglog(f_hz, floor_psd_v[:, 0, n], lw=0.9, label=f"floor {n + 1}")
    return _finish(fig, ax, "frequency f [Hz]", "velocity PSD [(m/s)^2/Hz]",
                   f"Building at {distances[0]:g} m: floor mid-span response")


def save(fig: Figure, path: str | Path) -> Path:
    """Write a figure as PNG and close it."""
    p = Path(path)
    fig.savefig(p, dpi=120)
    plt.close(fig)
    return p
