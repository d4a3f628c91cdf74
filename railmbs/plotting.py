"""Figures of a time-domain passage (PNG only; the only module of railmbs using matplotlib).

* ``force_history.png``: contact force Q(t) under each wheel, evaluation window shaded;
* ``force_psd.png``: one-sided Welch PSD of Q over the evaluation window [N^2/Hz];
* ``sleeper_passage.png``: railpad force Q1, ground force Q2 and deflection v2 of the recorded
  sleeper(s) during the passage (the paper's "sleeper deflection in the time domain").
"""
from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from railmbs.results import TimeResult

__all__ = ["save_figures"]


def _save(fig: Figure, path: Path) -> Path:
    import matplotlib.pyplot as plt

    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def save_figures(res: TimeResult, outdir: str | Path) -> list[Path]:
    """Write the three PNG figures of a :class:`railmbs.results.TimeResult`; return the paths."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = Path(outdir)
    paths = []
    t = res.t
    Q = res.wheel["Q"]
    fig, ax = plt.subplots(figsize=(8, 4))
    for j in range(Q.shape[1]):
        ax.plot(t, Q[:, j] / 1e3, lw=0.7, label=f"wheel {j + 1}")
    ax.axvspan(res.t_eval, t[-1], color="0.9", zorder=0, label="evaluation window")
    ax.set_xlabel("time t [s]")
    ax.set_ylabel("contact force Q [kN] (compression +)")
    ax.legend(fontsize=7, ncol=2)
    ax.grid(alpha=0.3)
    paths.append(_save(fig, out / "force_history.png"))

    f, S = res.psd("Q")
    fig, ax = plt.subplots(figsize=(8, 4))
    for j in range(S.shape[1]):
        ax.loglog(f[1:], S[1:, j], lw=0.8, label=f"wheel {j + 1}")
    ax.set_xlim(f[1], min(f[-1], 1.2 * res.info.get("f_max", f[-1])))
    ax.set_xlabel("frequency f [Hz]")
    ax.set_ylabel("PSD of Q [N^2/Hz] (one-sided, Welch)")
    ax.legend(fontsize=7, ncol=2)
    ax.grid(alpha=0.3, which="both")
    paths.append(_save(fig, out / "force_psd.png"))

    fig, axs = plt.subplots(3, 1, figsize=(8, 7), sharex=True)
    for j, x in enumerate(res.sleeper_x):
        axs[0].plot(t, res.sleeper["Q1"][:, j] / 1e3, lw=0.8, label=f"sleeper at {x:.2f} m")
        axs[1].plot(t, res.sleeper["Q2"][:, j] / 1e3, lw=0.8)
        axs[2].plot(t, res.sleeper["v2"][:, j] * 1e3, lw=0.8)
    axs[0].set_ylabel("railpad force Q1 [kN]")
    axs[1].set_ylabel("ground force Q2 [kN]")
    axs[2].set_ylabel("sleeper deflection v2 [mm]")
    axs[2].set_xlabel("time t [s]")
    axs[0].legend(fontsize=7)
    for a in axs:
        a.grid(alpha=0.3)
    paths.append(_save(fig, out / "sleeper_passage.png"))
    return paths
