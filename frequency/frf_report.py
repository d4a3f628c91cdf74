"""The report of ``railmbs frf``: ``report.md`` and the self-contained ``report.html``.

Headline first (design wheel force, sigma_Q, the scenario in one line), then the table of
standard deviations with units, the figures written by :func:`frequency.plotting.
save_standard_figures`, the warnings, the sigma quadrature and the provenance block. Text only:
the figures are the PNG files already in the output folder, embedded by
:mod:`frequency.report_html`.
"""
from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

from frequency.formatting import display_unit, fmt_number, plural
from frequency.outputs import code_version
from frequency.report_html import md_table, provenance_markdown, write_report

if TYPE_CHECKING:
    from frequency.results import FrequencyResult

__all__ = ["markdown", "write", "headline"]

#: figure file -> caption (files of frequency.plotting.save_standard_figures)
FIGURES = {
    "wheel_force_psd.png": "One-sided PSD of the dynamic wheel-rail force Q under each wheel "
                           "(log-log, over the roughness band)",
    "rail_receptance.png": "Vertical point receptance of the rail under the leading wheel: "
                           "magnitude and phase (the paper's Fig. 2.3)",
    "sleeper_acceleration_psd.png": "One-sided PSD of the sleeper acceleration at the rail "
                                    "seat under each wheel (the paper's Fig. 2.4)",
}


def headline(res: FrequencyResult) -> str:
    """``design force Q_static + 3 sigma_Q: 168.6 kN (wheel 2); sigma_Q 25.21 kN``."""
    d = res.design_forces()
    forces = d["design_force_N"]
    i = max(range(len(forces)), key=lambda j: forces[j])
    sq = res.sigma("Q")
    return (f"Design wheel force Q_static + {d['k_sigma']:g} sigma_Q: "
            f"**{fmt_number(forces[i] / 1e3, 'kN')}** (largest, wheel {i + 1}); "
            f"sigma_Q {fmt_number(float(sq.min()) / 1e3)}..{fmt_number(float(sq.max()) / 1e3)} kN")


def markdown(res: FrequencyResult, figures: Sequence[str] = (), source: str | None = None,
             overrides: Sequence[str] = ()) -> str:
    """The text of the ``frf`` report.

    Parameters
    ----------
    res : FrequencyResult
        The solution.
    figures : sequence of str
        PNG file names in the report's folder (captions from :data:`FIGURES`).
    source : str, optional
        Where the scenario was read from.
    overrides : sequence of str
        The ``--set`` overrides applied.
    """
    sc = res.scenario
    L = [f"# Frequency-domain solution: {sc.name}", "", headline(res) + ".", "",
         f"{sc.track.support} support, {sc.track.sleeper.model} sleepers, "
         f"{fmt_number(res.speed * 3.6, 'km/h')} ({fmt_number(res.speed, 'm/s')}), "
         f"{plural(res.n_wheels, 'wheel')}, static wheel loads "
         + ", ".join(fmt_number(v / 1e3) for v in res.static_loads) + " kN; Ritz modes: rail "
         f"{res.modes['rail']}, sleeper {res.modes['sleeper']}.", ""]
    if res.warnings:
        L += ["Warnings (results whose premises are doubtful):", ""]
        L += [f"- {w}" for w in res.warnings] + [""]
    L += ["## Standard deviations under each wheel", "",
          "Standard deviation (sigma) of the dynamic response: the one-sided PSD integrated "
          "over the roughness band within the frequency range (converged quadrature).", ""]
    rows = []
    for n in res.names:
        q = res.quantity(n)
        du, k = display_unit(q.unit)
        rows.append([f"{n}: {q.description}", du] + [fmt_number(k * v) for v in q.sigma])
    d = res.design_forces()
    rows.append([f"design force Q_static + {d['k_sigma']:g} sigma_Q", "kN"]
                + [fmt_number(v / 1e3) for v in d["design_force_N"]])
    rows.append(["dynamic factor 1 + k sigma_Q / Q_static", "-"]
                + [fmt_number(v) for v in d["dynamic_factor"]])
    L += md_table(["quantity", "unit"] + [f"wheel {i + 1}" for i in range(res.n_wheels)], rows)
    L.append("")
    quad = res.quadrature
    if quad is not None:
        L += [f"Sigmas integrated over {fmt_number(quad.band_hz[0])}.."
              f"{fmt_number(quad.band_hz[1], 'Hz')} with {quad.points} model evaluations, "
              f"estimated relative error < {quad.max_sigma_relative_error:.1g} (independent of "
              f"the {res.f_hz.size}-point output grid of the PSD files).", ""]
    figs = [f for f in FIGURES if f in figures]
    if figs:
        L += ["## Figures", ""]
        L += [f"![{FIGURES[f]}]({f})\n" for f in figs]
    L += provenance_markdown(code_version=code_version(), scenario=sc.name, source=source,
                             overrides=overrides)
    L += ["Resolved scenario (after the overrides):", "", "```",
          json.dumps(sc.model_dump(mode="json"), indent=1), "```", ""]
    return "\n".join(L)


def write(res: FrequencyResult, out: str | Path, written: Sequence[str | Path] = (),
          source: str | None = None, overrides: Sequence[str] = ()) -> list[Path]:
    """Write ``report.md`` and ``report.html`` into ``out``.

    ``written`` are the files of this run (:meth:`frequency.results.FrequencyResult.write`);
    its figures are embedded (a PNG left from an earlier run is not).
    """
    folder = Path(out)
    names = {Path(p).name for p in written}
    figs = [f for f in FIGURES if f in names and (folder / f).is_file()]
    md = markdown(res, figs, source, overrides)
    return write_report(md, folder, f"railmbs frf: {res.scenario.name}")
