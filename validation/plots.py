"""Figures of the validation (matplotlib, Agg backend; plotting only, no computation).

Each function takes already computed results and returns a Figure; :mod:`validation.report`
saves them as PNG.
"""
from __future__ import annotations

from collections.abc import Sequence

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

__all__ = ["psd_overlay", "time_overlay", "sigma_bars", "validity_map", "linearity_curves",
           "standing_error", "moving_ratios"]

_LABEL = {"Q": "Q [N]", "Q1": "Q1 [N]", "Q2": "Q2 [N]", "v1": "v1 [m]", "v2": "v2 [m]",
          "z": "z [m]", "M1": "M1 [N m]", "a2": "a2 [m/s^2]"}
_PSD_UNIT = {"Q": "N^2/Hz", "Q1": "N^2/Hz", "Q2": "N^2/Hz", "v1": "m^2/Hz", "v2": "m^2/Hz",
             "z": "m^2/Hz", "M1": "(N m)^2/Hz", "a2": "(m/s^2)^2/Hz"}


def psd_overlay(stat: dict, title: str = "") -> Figure:
    """Ensemble Welch PSD of each quantity against the expected eq. 2.10 PSD and its band.

    One legend for all panels (below them), naming the crosses: time-domain bins outside the
    band.
    """
    names = list(stat["quantities"])
    ncol = 3
    nrow = int(np.ceil(len(names) / ncol))
    fig, axes = plt.subplots(nrow, ncol, figsize=(13, 3.6 * nrow + 0.6), squeeze=False)
    for ax, n in zip(axes.ravel(), names):
        p = stat["quantities"][n]["psd"]
        ax.fill_between(p["f_hz"], p["low"], p["high"], color="C0", alpha=0.25,
                        label="FD (eq. 2.10): confidence band of the Welch estimate")
        ax.loglog(p["f_hz"], p["expected"], "C0-", lw=1.2,
                  label="FD (eq. 2.10): expected Welch PSD")
        ax.loglog(p["f_hz"], p["td"], "C3-", lw=0.9, label="TD ensemble: Welch PSD")
        out = ~np.asarray(p["inside"], dtype=bool)
        ax.loglog(np.asarray(p["f_hz"])[out], np.asarray(p["td"])[out], "kx", ms=3,
                  label="TD bin outside the band")
        ax.set_title(f"{n}: {100 * p['fraction_in_band']:.0f} % of bins in band")
        ax.set_xlabel("frequency f [Hz]")
        ax.set_ylabel(f"PSD of {n} [{_PSD_UNIT.get(n, '')}]")
        ax.grid(True, which="both", alpha=0.3)
    for ax in axes.ravel()[len(names):]:
        ax.axis("off")
    handles, labels = axes[0, 0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=4, fontsize=9, frameon=False)
    fig.suptitle(title)
    fig.tight_layout(rect=(0, 0.5 / (3.6 * nrow + 0.6), 1, 1))
    return fig


def time_overlay(det: dict, names: Sequence[str] = ("Q", "v1", "Q1"), title: str = ""
                 ) -> Figure:
    """Time history of one passage: simulated against filtered roughness, and the difference."""
    names = [n for n in names if n in det and det[n].get("example")]
    fig, axes = plt.subplots(len(names), 1, figsize=(11, 2.8 * len(names)), squeeze=False)
    for ax, n in zip(axes[:, 0], names):
        ex = det[n]["example"]
        ax.plot(ex["t"], ex["td"], "C3-", lw=1.0, label="time domain (Exudyn)")
        ax.plot(ex["t"], ex["fd"], "C0--", lw=1.0, label="FD FRF x own roughness")
        ax.plot(ex["t"], np.asarray(ex["td"]) - np.asarray(ex["fd"]), "k-", lw=0.6,
                label="difference")
        ax.set_ylabel("dynamic " + _LABEL.get(n, n))
        ax.set_title(f"{n}: normalised rms difference {100 * det[n]['rms_difference']:.2f} %")
        ax.grid(True, alpha=0.3)
    axes[-1, 0].set_xlabel("time t [s]")
    handles, labels = axes[0, 0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=3, fontsize=9, frameon=False)
    fig.suptitle(title)
    fig.tight_layout(rect=(0, 0.4 / (2.8 * len(names)), 1, 1))
    return fig


def sigma_bars(quantities: dict, title: str = "") -> Figure:
    """Ratio sigma_TD / sigma_FD with its confidence interval and tolerance, per quantity."""
    names = list(quantities)
    x = np.arange(len(names))
    r = np.array([quantities[n]["ratio"] for n in names])
    lo = np.array([quantities[n]["ci_low"] / quantities[n]["sigma_fd"] for n in names])
    hi = np.array([quantities[n]["ci_high"] / quantities[n]["sigma_fd"] for n in names])
    same = np.array([quantities[n]["same_realisation_sigma_ratio"] for n in names])
    tol = np.array([quantities[n]["tolerance"]["sigma"] for n in names])
    fig, ax = plt.subplots(figsize=(10, 4))
    ax.bar(x - 0.18, r, 0.34, yerr=[r - lo, hi - r], capsize=4, color="C0",
           label="ensemble sigma TD/FD with CI")
    ax.bar(x + 0.18, same, 0.34, color="C2", label="same realisation TD/FD")
    for i, t in enumerate(tol):
        ax.add_patch(plt.Rectangle((i - 0.45, 1 - t), 0.9, 2 * t, color="0.85", zorder=0))
    ax.axhline(1.0, color="k", lw=0.8)
    ax.set_xticks(x, names)
    ax.set_xlabel("quantity under the leading wheel")
    ax.set_ylim(min(0.85, np.nanmin(lo) - 0.02), max(1.15, np.nanmax(hi) + 0.02))
    ax.set_ylabel("sigma TD / sigma FD [-] (grey: tolerance)")
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.0, 1.0), frameon=False)
    ax.set_title(title)
    fig.tight_layout()
    return fig


def validity_map(study: dict, tolerance: float) -> Figure:
    """Where linear theory holds: |sigma_Q,Hertz / sigma_Q,linear - 1| over speed and scale."""
    speeds = np.array(study["speeds"], dtype=float)
    scales = np.array(study["scales"], dtype=float)
    dev = np.array(study["hertz_over_linear"], dtype=float) - 1.0  # (nv, ns)
    fig, ax = plt.subplots(figsize=(7.5, 4.5))
    lim = max(0.3, float(np.nanmax(np.abs(dev))))
    m = ax.pcolormesh(np.arange(scales.size + 1) - 0.5, np.arange(speeds.size + 1) - 0.5,
                      dev * 100, cmap="RdBu_r", vmin=-100 * lim, vmax=100 * lim, shading="flat")
    for i in range(speeds.size):
        for j in range(scales.size):
            ok = abs(dev[i, j]) <= tolerance
            loss = study["loss_fraction"][i][j]
            ax.text(j, i, f"{100 * dev[i, j]:+.1f}%\n{'ok' if ok else 'NO'}"
                    + (f"\nloss {100 * loss:.1f}%" if loss > 0 else ""),
                    ha="center", va="center", fontsize=7)
    ax.set_xticks(np.arange(scales.size), [f"x{s:g}" for s in scales])
    ax.set_yticks(np.arange(speeds.size), [f"{v:g}" for v in speeds])
    ax.set_xlabel("roughness amplitude factor [-]")
    ax.set_ylabel("speed [m/s]")
    fig.colorbar(m, ax=ax, label="sigma_Q Hertz / linear - 1 [%]")
    ax.set_title(f"Validity of linear theory (within {100 * tolerance:g} %: 'ok')")
    fig.tight_layout()
    return fig


def linearity_curves(study: dict) -> Figure:
    """Contact-loss fraction against the Gaussian prediction, skewness and peak factor."""
    fig, axes = plt.subplots(1, 3, figsize=(13, 3.8))
    scales = np.array(study["scales"], dtype=float)
    for i, v in enumerate(study["speeds"]):
        axes[0].semilogx(scales, np.array(study["loss_fraction"][i]) * 100, "o-",
                         label=f"{v:g} m/s TD")
        axes[0].semilogx(scales, np.array(study["loss_gaussian"][i]) * 100, "--", color=f"C{i}")
        axes[1].semilogx(scales, study["skewness"][i], "o-", label=f"{v:g} m/s")
        axes[2].semilogx(scales, study["peak_factor"][i], "o-", label=f"{v:g} m/s")
    axes[0].set_ylabel("contact-loss time fraction [%]\n(dashed: Phi(-Q_static/sigma_Q))")
    axes[1].set_ylabel("skewness of Q (Hertz) [-]")
    axes[2].set_ylabel("peak factor max|Q - mean|/sigma [-]")
    for ax in axes:
        ax.set_xlabel("roughness amplitude factor [-]")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
    fig.tight_layout()
    return fig


def standing_error(result: dict) -> Figure:
    """Error of each standing-load variant of eq. 2.10 against the moving periodic model [%].

    ``result`` is :meth:`validation.discrete_standing.StandingErrorStudy.to_dict`'s: per speed
    [m/s] and quantity the sigma error over a sleeper, mid-span and averaged over the bay. One
    panel per variant (own scale: the bay average is much closer), bars per quantity, one per
    speed.
    """
    speeds = result["speeds"]
    names = list(next(iter(result["cases"].values())))
    x = np.arange(len(names))
    width = 0.8 / len(speeds)
    fig, axes = plt.subplots(1, 3, figsize=(13, 3.8))
    titles = {"sleeper": "wheel over a sleeper", "midspan": "wheel mid-span",
              "bay_average": "PSD averaged over the bay"}
    for ax, k in zip(axes, ("sleeper", "midspan", "bay_average")):
        for i, v in enumerate(speeds):
            e = [100 * result["cases"][f"{v:g}"][n][f"error_{k}"] for n in names]
            ax.bar(x + (i - 0.5 * (len(speeds) - 1)) * width, e, width, color=f"C{i}",
                   label=f"{v:g} m/s")
        ax.axhline(0.0, color="k", lw=0.6)
        ax.set_xticks(x, names)
        ax.set_title(f"standing load, {titles[k]}", fontsize=10)
        ax.set_xlabel("quantity under the leading wheel")
        ax.grid(True, axis="y", alpha=0.3)
    axes[0].set_ylabel("sigma standing / moving - 1 [%]")
    axes[-1].legend(fontsize=7, title="speed", title_fontsize=7)
    fig.tight_layout()
    return fig


def moving_ratios(study: dict) -> Figure:
    """Discrete support: sigma_Q of Hertz and linear passages against the moving periodic model.

    Per speed over the amplitude factor: Hertz / linear (paired, the decision), Hertz / moving
    and linear / moving (``sigma_moving``: continuous part and lines); the static-load variation
    over the bay in the legend.
    """
    scales = np.array(study["scales"], dtype=float)
    fig, axes = plt.subplots(1, 3, figsize=(13, 3.8), sharey=True)
    keys = (("hertz_over_linear", "Hertz / linear (paired)"),
            ("hertz_over_moving", "Hertz TD / moving model"),
            ("linear_over_moving", "linear TD / moving model"))
    for i, v in enumerate(study["speeds"]):
        var = study["moving"][i]["static_load"]["variation"] if study.get("moving") else None
        lab = f"{v:g} m/s" + (f" (static Q +-{100 * var:.2g} % over the bay)" if var else "")
        for ax, (k, _) in zip(axes, keys):
            ax.semilogx(scales, study[k][i], "o-", label=lab)
    tol = study["tolerance"]
    for ax, (_, title) in zip(axes, keys):
        ax.axhspan(1 - tol, 1 + tol, color="0.9", zorder=0)
        ax.axhline(1.0, color="k", lw=0.6)
        ax.set_title(title, fontsize=10)
        ax.set_xlabel("roughness amplitude factor [-]")
        ax.grid(True, which="both", alpha=0.3)
    axes[0].set_ylabel("sigma_Q ratio [-] (grey: validity tolerance)")
    axes[-1].legend(fontsize=7)
    fig.tight_layout()
    return fig
