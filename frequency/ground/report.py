"""The report of ``railmbs ground``: ``report.md`` and the self-contained ``report.html``.

Headline first (the rms ground velocity, its level and DIN 4150-2 KB_eff at every distance), then
the soil and source assumptions, the warnings, the figures of
:mod:`frequency.ground.plotting` (already written as PNG into the output folder, embedded by
:mod:`frequency.report_html`) and the provenance block. Text only, from the content of the
command's ``summary.json``.
"""
from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

from frequency.formatting import fmt_number
from frequency.outputs import code_version
from frequency.report_html import md_table, provenance_markdown, write_report

__all__ = ["markdown", "write", "FIGURES"]

#: figure file -> caption (files written by ``railmbs ground``)
FIGURES = {
    "psd_velocity.png": "One-sided PSD of the ground-surface velocity at each distance during "
                        "the passage",
    "third_octave_velocity.png": "One-third-octave band velocity levels (dB re 1e-9 m/s, "
                                 "ISO 1683) at each distance",
    "psd_acceleration.png": "One-sided PSD of the ground-surface acceleration at each distance",
    "ground_frf.png": "Half-space surface receptance of the sleeper footprint load (magnitude, "
                      "phase) and |H| = |w / v2| of eq. 3.1",
    "floors_velocity.png": "Floor velocity PSDs of the building at the nearest distance, with "
                           "the free field",
}


def markdown(summary: dict[str, Any], figures: Sequence[str] = (), source: str | None = None,
             overrides: Sequence[str] = ()) -> str:
    """The text of the ``ground`` report from the content of its ``summary.json``.

    Parameters
    ----------
    summary : dict
        ``summary.json`` of ``railmbs ground`` (``rms``, ``soil``, ``assumptions``, ...).
    figures : sequence of str
        PNG file names in the report's folder (captions from :data:`FIGURES`).
    source : str, optional
        Where the scenario was read from.
    overrides : sequence of str
        The ``--set`` overrides applied.
    """
    r = summary["rms"]
    d = list(summary["distances_m"])
    soil = summary["soil"]
    info = summary.get("assumptions", {})
    band = summary["band_hz"]
    L = [f"# Ground-borne vibration: {summary['scenario']}", "",
         f"**Headline: rms ground velocity {fmt_number(1e3 * r['velocity_m_s'][0], 'mm/s')} at "
         f"{d[0]:g} m, KB_eff {fmt_number(r['kb_eff_din4150_2_mm_s'][0], 'mm/s')} "
         "(DIN 4150-2)**", "",
         f"Train at {fmt_number(summary['speed_m_s'] * 3.6, 'km/h')}; band "
         f"{fmt_number(band[0])}..{fmt_number(band[1], 'Hz')}; "
         f"{info.get('soil_model', 'half-space')} with shear-wave speed "
         f"{soil['shear_wave_speed']:g} m/s, density {soil['density']:g} kg/m^3, damping "
         f"ratio {soil['shear_damping']:g} (as given).", ""]
    rows = []
    for j, dist in enumerate(d):
        rows.append([f"{dist:g}", fmt_number(1e3 * r["velocity_m_s"][j]),
                     f"{r['velocity_level_dB_re_1e-9_m_s'][j]:.1f}",
                     f"{summary['max_third_octave_velocity_level_dB'][j]:.1f}",
                     fmt_number(r["acceleration_m_s2"][j]),
                     f"{r['acceleration_level_dB_re_1e-6_m_s2'][j]:.1f}",
                     fmt_number(1e6 * r["displacement_m"][j]),
                     fmt_number(r["kb_eff_din4150_2_mm_s"][j])])
    L += ["## Levels at each distance", ""]
    L += md_table(["distance [m]", "v_rms [mm/s]", "Lv [dB re 1e-9 m/s]",
                   "max 1/3-octave Lv [dB re 1e-9 m/s]", "a_rms [m/s^2]",
                   "La [dB re 1e-6 m/s^2]", "w_rms [um]", "KB_eff [mm/s]"], rows)
    L.append("")
    bld = summary.get("building")
    if bld:
        L += ["Building floors (rows: distances, columns: floors 1..N), KB_eff [mm/s]: "
              + "; ".join(", ".join(fmt_number(v) for v in row)
                          for row in bld["floor_kb_eff_mm_s"]) + ".", ""]
    warnings = summary.get("warnings") or []
    notes = info.get("band_notes") or []
    if warnings or notes:
        L += ["## Warnings and notes", ""]
        L += [f"- warning: {w}" for w in warnings] + [f"- note: {n}" for n in notes] + [""]
    L += ["## Source and soil assumptions", ""]
    rows2 = [["source model", str(info.get("source_model", soil.get("source_model")))],
             ["rails", f"{info.get('rails')} (PSD factor {info.get('rail_psd_factor')})"],
             ["footprint pressure", str(info.get("footprint_pressure"))],
             ["wheel correlation", str(info.get("wheel_correlation"))],
             ["Rayleigh-wave speed of the half-space",
              fmt_number(info.get("halfspace_rayleigh_speed_m_s"), "m/s")],
             ["Poisson ratio", "-" if soil.get("poisson_ratio") is None
              else f"{soil['poisson_ratio']:g}"],
             ["damping convention", str(info.get("damping_convention"))]]
    L += md_table(["item", "value"], rows2)
    L.append("")
    refs = summary.get("references") or {}
    if refs:
        L += ["References: " + "; ".join(f"{k}: {v}" for k, v in refs.items()) + ".", ""]
    figs = [f for f in FIGURES if f in figures]
    if figs:
        L += ["## Figures", ""]
        L += [f"![{FIGURES[f]}]({f})\n" for f in figs]
    L += provenance_markdown(code_version=code_version(), scenario=summary["scenario"],
                             source=source, overrides=overrides)
    return "\n".join(L)


def write(summary: dict[str, Any], out: str | Path, written: Sequence[str | Path] = (),
          source: str | None = None, overrides: Sequence[str] = ()) -> list[Path]:
    """Write ``report.md`` and ``report.html`` into ``out``, embedding this run's figures."""
    folder = Path(out)
    names = {Path(p).name for p in written}
    figs = [f for f in FIGURES if f in names and (folder / f).is_file()]
    md = markdown(summary, figs, source, overrides)
    return write_report(md, folder, f"railmbs ground: {summary['scenario']}")
