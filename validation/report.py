"""Report files of ``railmbs validate``: PNG figures, ``report.md`` and ``report.html``.

``validation.json`` is written by :func:`validation.pipeline.validate` from the same summary
(:meth:`validation.summary.ValidationResult.to_dict`).
"""
from __future__ import annotations

import json
import time
from pathlib import Path
from typing import TYPE_CHECKING

from frequency.formatting import display_unit, fmt_number, fmt_range, fmt_seconds, plural
from frequency.report_html import provenance_markdown, write_report
from frequency.quantities import QUANTITIES
from frequency.status import status
from validation.cases import reference_label

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["write", "markdown", "write_figures", "write_linearity_figures", "verdict_line",
           "verdict_headline", "standing_markdown"]


def _fmt(x: float | None, unit: str = "") -> str:
    if isinstance(x, bool):
        return "yes" if x else "no"
    if isinstance(x, int):
        return str(x)
    return fmt_number(x, unit)


def write_figures(summary: dict, raw: dict, out: Path) -> dict:
    """Write the PNGs of every case; returns case -> list of file names."""
    from validation import plots

    figs = {}
    for name, case in raw.items():
        ref = case["reference"]
        files = []
        f = plots.psd_overlay(case["stat"][ref], f"{name} support: ensemble PSD vs the "
                              f"{reference_label(ref)}")
        files.append(_save(f, out / f"psd_{name}.png"))
        f = plots.time_overlay(case["det"][ref], title=f"{name} support, passage 0, leading wheel")
        files.append(_save(f, out / f"time_{name}.png"))
        f = plots.sigma_bars(summary["cases"][name]["quantities"],
                             f"{name} support: sigma TD / FD ({ref} load)")
        files.append(_save(f, out / f"sigma_{name}.png"))
        figs[name] = files
    return figs


#: file-name prefix -> caption of the report's figures
_CAPTIONS = {
    "psd_": "Ensemble Welch PSD of the time domain (red) against the Welch PSD expected from "
            "eq. 2.10 (blue line) and its confidence band (blue area); black crosses: "
            "time-domain bins outside the band",
    "time_": "Passage 0 under the leading wheel: time-domain record, the frequency-domain FRF "
             "applied to the same roughness profile, and their difference",
    "sigma_": "sigma TD / sigma FD per quantity with its confidence interval (blue), the "
              "same-realisation ratio (green) and the tolerance band (grey)",
    "validity_map": "Validity of linear theory: sigma_Q Hertz / linear - 1 over speed and "
                    "roughness amplitude factor",
    "standing_error": "Error of the sigma of eq. 2.10's standing load on discrete support "
                      "against the moving periodic model, per quantity (bars: speeds): wheel "
                      "over a sleeper, mid-span, and the PSD averaged over the positions in "
                      "the bay (own scale)",
    "linearity_moving": "Discrete support: sigma_Q of the Hertz and linear passages against "
                        "the moving periodic model (continuous part and sleeper-passing lines) "
                        "and Hertz against linear on the same profiles, over the roughness "
                        "amplitude factor",
    "linearity": "Contact-loss fraction (with the Gaussian prediction), skewness and peak "
                 "factor of Q against the roughness amplitude factor",
}


def _caption(fname: str) -> str:
    return next((c for k, c in _CAPTIONS.items() if fname.startswith(k)), fname)


def _save(fig: Figure, path: Path) -> str:
    import matplotlib.pyplot as plt

    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path.name


def markdown(summary: dict, figs: dict | None = None, linearity_figs: list[str] | None = None,
             standing_figs: list[str] | None = None) -> str:
    """The text of ``report.md``."""
    L = []
    sc = summary["scenario"]
    L.append(f"# Validation report: {sc['name']}\n")
    acc = summary.get("acceptance", {})
    if acc.get("evaluated"):
        L.append(f"**{verdict_headline(summary)}**\n")
    L.append(f"Scenario `{sc.get('source')}`, speed {sc['speed_m_per_s']:.4g} m/s. Created "
             f"{summary.get('created_utc')}, wall time {fmt_seconds(summary.get('wall_s', 0))}.\n")
    if acc.get("evaluated"):
        L.append(f"Rule: {acc['rule']['statement']}.\n")
        if acc["failed"]:
            L.append("- failed: " + ", ".join(acc["failed"]))
        if acc["unresolved"]:
            L.append("- unresolved (not resolved by this ensemble; passages that would resolve "
                     "it if the model is right): " + ", ".join(
                         f"{k} ({_fmt(acc['resolve_passages'].get(k))})"
                         for k in acc["unresolved"]))
        L.append(f"- primary quantity {acc['rule'].get('primary', '')}: " + ", ".join(
            f"{c} support {s}" for c, s in acc["primary"].items()))
        L.append("")
    for w in summary.get("warnings", []):
        L.append(f"- warning: {w}")
    if summary.get("warnings"):
        L.append("")
    for name, c in summary.get("cases", {}).items():
        L.append(f"## {name} support ({c['sleeper_model']} sleepers), {c['contact']} contact\n")
        e = c["ensemble"]
        L.append(f"{c['passages']} passages ({e['computed']} computed, {e['reused']} reused, "
                 f"{len(e['failed'])} failed) on `{e['executor']}` in {e['wall_s']:.0f} s; "
                 f"window {c['window_s']:.3g} s each, total record {c['record_total_s']:.4g} s, "
                 f"time step {c['time_step_s']:.3g} s. Reference: the "
                 f"**{reference_label(c['reference'])}**. PSD band "
                 f"{c['band_hz'][0]:.3g}-{c['band_hz'][1]:.4g} Hz, "
                 f"Welch {c['welch']['window']} window, {c['welch']['nperseg']} samples, 50 % "
                 "overlap, the same for every record.\n")
        if c.get("sizing"):
            s = c["sizing"]
            power = summary.get("acceptance", {}).get("rule", {}).get("power", float("nan"))
            L.append(f"Ensemble sized from the eq. 2.10 PSD of Q: equivalent bandwidth "
                     f"{s['bandwidth_hz']:.3g} Hz; {s['required_dof']:.4g} degrees of freedom "
                     f"({s['required_record_s']:.4g} s of record, {s['passages_needed']} "
                     f"passages) for Q to pass with probability "
                     f"{power:.2g} "
                     f"if the model is right; used {s['passages']}, expected interval half "
                     f"width {100 * s['expected_halfwidth']:.2f} % at "
                     f"{100 * s['per_test_confidence']:.3g} %, expected pass probability "
                     f"{s['expected_pass_probability']:.3f}.\n")
        q0 = next(iter(c["quantities"].values()))
        lvl = f"{100 * q0['ci_level']:.3g} %"
        L.append("Standard deviations (sigma) of the dynamic part under the leading wheel; "
                 "'same-real.': the frequency-domain FRF applied to each passage's own roughness "
                 "profile. " + "; ".join(f"**{n}**: {QUANTITIES[n].description}"
                                         for n in c["quantities"] if n in QUANTITIES) + ".\n")
        L.append(f"| quantity | unit | sigma FD | sigma TD | {lvl} CI of sigma TD | TD/FD [-] | "
                 "same-real. TD/FD [-] | rms diff [%] | rms diff w/o lines [%] | "
                 "rms diff vs eq. 2.10 standing [%] | PSD bins in band [%] | "
                 "tol rms / sigma [%] | checks sigma/rms/psd(/lines) | status | "
                 "passages to resolve |")
        L.append("|---" * 15 + "|")
        for n, q in c["quantities"].items():
            du, k = display_unit(q["unit"])
            ch = q["checks"]
            L.append(
                f"| {n}{' (band)' if q['sigma_measure'] == 'band' else ''} | {du} | "
                f"{_fmt(k * q['sigma_fd'])} | {_fmt(k * q['sigma_td'])} | "
                f"{fmt_range(k * q['ci_low'], k * q['ci_high'])} | {q['ratio']:.4f} | "
                f"{q['same_realisation_sigma_ratio']:.4f} | {100 * q['rms_difference']:.2f} | "
                f"{_pct(q['rms_difference_no_lines'])} | "
                f"{_pct(q.get('rms_difference_standing', q['rms_difference']))} | "
                f"{100 * q['psd_fraction_in_band']:.0f} | "
                f"{100 * q['tolerance']['rms']:.0f} / {100 * q['tolerance']['sigma']:.0f} | "
                f"{ch['sigma']}/{ch['rms']}/{ch['psd']}"
                f"{'/' + ch['lines'] if ch.get('lines') else ''} | {q['status']} | "
                f"{_fmt(q['passages_to_resolve'])} |")
        for n, q in c["quantities"].items():
            if q["sigma_measure"] == "band":
                b = q["sigma_band_hz"]
                L.append(f"\n{n} (band): sigma compared over {b[0]:.3g}..{b[1]:.4g} Hz "
                         f"(wavelengths {c['speed_m_per_s'] / b[1]:.3g}.."
                         f"{c['speed_m_per_s'] / b[0]:.3g} m), which the {c['window_s']:.3g} s "
                         f"window resolves; it holds {100 * q['band_variance_share_fd']:.3g} % "
                         f"of the FD variance over the window. Whole window: TD/FD "
                         f"{q['ratio_window']:.4f}, CI "
                         f"{q['ci_low_window'] / q['sigma_fd_window']:.4f} .. "
                         f"{q['ci_high_window'] / q['sigma_fd_window']:.4f} of sigma FD "
                         f"{_fmt(q['sigma_fd_window'], q['unit'])} (stated level; not judged).")
        L.append("")
        L.append("Status (rule of `validation.policy`): the sigma check *passes* when the "
                 "interval of sigma TD (level in the header: Bonferroni over the judged "
                 "quantities) lies within (1 +- tolerance) sigma FD, *fails* when sigma FD lies "
                 "outside the interval, and is *unresolved* when the interval contains sigma FD "
                 "but reaches across a tolerance edge; the rms check (support quantities Q1, Q2, "
                 "v2: with the passing lines removed) and the PSD check (fraction of bins in "
                 "band) pass or fail. A quantity fails if a check fails, is unresolved if one is "
                 "unresolved, else passes. On discrete support with linear contact the "
                 "reference is the moving periodic model: sigma by the control variate of "
                 "`validation.periodic` over whole bays, and a lines check (the sleeper-passing "
                 "lines n v/d, n = 1..4); with Hertz contact the discrete case is *informative* "
                 "(the model is linear). 'passages to resolve': how "
                 "many passages would let a correct model pass the sigma check with the rule's "
                 "power, from the measured degrees of freedom per passage.\n")
        L.append("Tolerances and why:\n")
        for n, q in c["quantities"].items():
            L.append(f"- **{n}**: {q['tolerance']['reason']}.")
        L.append("")
        if c["support"] == "discrete" and "rms_difference_moving" in next(iter(
                c["quantities"].values())):
            L.append("Same-realisation rms difference against the moving-load prediction of "
                     "the smeared (continuous) track: " + ", ".join(
                         f"{n} {100 * q['rms_difference_moving']:.2f} %"
                         for n, q in c["quantities"].items()) + ".\n")
        L.append("Differences by construction (frequency-domain sigma over the same band):\n")
        if "load_motion_effect" in c:
            lm = ", ".join(f"{n} {100 * v:+.2f} %" for n, v in c["load_motion_effect"].items())
            ft = ", ".join(f"{n} {100 * v:+.2f} %" for n, v in c["finite_track_effect"].items())
            L.append(f"- load motion (moving / standing load, infinite track): {lm}")
            L.append(f"- finite hinged rail of eq. 2.3 (infinite / finite, standing): {ft}")
        gf = ", ".join(f"{n} {100 * (q['generator_sigma_factor'] - 1):+.2f} %"
                       for n, q in c["quantities"].items())
        L.append("- roughness generator (line sum of bin-integrated powers vs the PSD integral, "
                 f"in sigma): {gf}")
        lines = c.get("passing_lines_hz") or []
        if lines:
            shown = list(dict.fromkeys(f"{x:.4g}" for x in lines))[:6]
            L.append(f"- passing lines of the time-domain discretisation (rail nodes, sleepers): "
                     f"{', '.join(shown)} Hz; the column 'rms diff w/o "
                     "lines' removes +-3 Hz around them from both records, and PSD bins within "
                     "+-3 Hz of them are not counted in 'PSD in band'")
        if "sleeper_passing" in c:
            sp = c["sleeper_passing"]
            L.append(f"- sleeper passing at v/d = {sp['f_pass_hz']:.4g} Hz (ensemble-mean record): "
                     "share of the variance (and its rms relative to sigma) "
                     + ", ".join(f"{n} {100 * v['share']:.2f} % ({100 * v['share'] ** 0.5:.1f} %)"
                                 for n, v in sp["quantities"].items()))
            for n, v in sp["quantities"].items():
                if v["lines"]:
                    L.append(f"  - {n} PSD TD/FD at harmonics: " + ", ".join(
                        f"{x['f_hz']:.4g} Hz x{x['ratio']:.3g}" for x in v["lines"]))
        L.append("")
        L.append("Compared where comparable: the rail bending moment M1 and the sleeper "
                 "acceleration a2 under the wheel are recorded at the moving contact point "
                 "(M1 = -EI w'' with the element's local correction, a2 from the sleeper-layer "
                 "accelerations); the fixed-sleeper records of the time-domain model (a "
                 "non-stationary passage record that eq. 2.10 does not describe) are not.\n")
        for fname in (figs or {}).get(name, []):
            L.append(f"![{_caption(fname)}]({fname})\n")
    if summary.get("standing_error"):
        L += standing_markdown(summary["standing_error"])
        L += [f"![{_caption(f)}]({f})\n" for f in standing_figs or []]
    lin = summary.get("linearity")
    if lin:
        L.append("## Linearity study (Hertz vs linear contact)\n")
        mv = lin.get("moving")
        L.append(f"Speeds {lin['speeds']} m/s, amplitude factors {lin['scales']}, "
                 f"{lin['passages']} paired passages per point (same profiles for both laws); "
                 f"{lin.get('support', 'continuous')} support, frequency-domain reference "
                 f"(TD lin/FD: the roughness-driven part): "
                 f"{lin.get('fd_reference', 'eq. 2.10 (standing load)')}.\n")
        if mv:
            L += _linearity_moving_text(lin)
        extra = " sigma_Q moving [N] | Hertz/moving | linear/moving |" if mv else ""
        L.append("| speed | factor | sigma_Q lin [N] | Hertz/linear | TD lin/FD | loss TD | "
                 "loss Gauss | skew | peak factor | linear holds |" + extra)
        L.append("|---" * (10 + (3 if mv else 0)) + "|")
        for i, v in enumerate(lin["speeds"]):
            for j, s in enumerate(lin["scales"]):
                row = (f"| {v:g} | {s:g} | {lin['sigma_linear'][i][j]:.4g} | "
                       f"{lin['hertz_over_linear'][i][j]:.4f} | "
                       f"{lin['linear_over_fd'][i][j]:.4f} | "
                       f"{100 * lin['loss_fraction'][i][j]:.2f} % | "
                       f"{100 * lin['loss_gaussian'][i][j]:.2f} % | "
                       f"{lin['skewness'][i][j]:.3f} | "
                       f"{lin['peak_factor'][i][j]:.2f} | "
                       f"{'yes' if lin['valid'][i][j] else 'no'} |")
                if mv:
                    row += (f" {lin['sigma_moving'][i][j]:.4g} | "
                            f"{lin['hertz_over_moving'][i][j]:.4f} | "
                            f"{lin['linear_over_moving'][i][j]:.4f} |")
                L.append(row)
        L.append("")
        if lin.get("wheel_flat"):
            L.append("Wheel flat (length {:.3g} m):\n".format(lin["wheel_flat"]["length_m"]))
            L.append("| speed | max Q Hertz [N] | max Q linear [N] | min Q linear [N] | "
                     "loss Hertz | Hertz/linear sigma |")
            L.append("|---|---|---|---|---|---|")
            for row in lin["wheel_flat"]["rows"]:
                L.append(f"| {row['speed']:g} | {row['Qmax_hertz']:.4g} | "
                         f"{row['Qmax_linear']:.4g} | {row['Qmin_linear']:.4g} | "
                         f"{100 * row['loss_hertz']:.2f} % | {row['sigma_ratio']:.3f} |")
            L.append("")
        for fname in linearity_figs or []:
            L.append(f"![{_caption(fname)}]({fname})\n")
    num = summary.get("numerics")
    if num:
        L.append("## Numerical sensitivity (same passages, one setting refined at a time)\n")
        L.append(f"{num['passages']} passages per variant, compared with the {num['reference']} "
                 "load prediction; rms difference (without passing lines) per quantity.\n")
        names = None
        for label, v in num["variants"].items():
            if "quantities" in v:
                names = list(v["quantities"])
                break
        if names:
            L.append("| variant | h [s] | l_e [m] | s/passage | " + " | ".join(names) + " |")
            L.append("|---" * (4 + len(names)) + "|")
            for label, v in num["variants"].items():
                if "quantities" not in v:
                    L.append(f"| {label} | failed: {len(v['failed'])} |")
                    continue
                cells = [f"{100 * q['rms_difference']:.2f} % "
                         f"({_pct(q['rms_difference_no_lines'])} %)"
                         for q in v["quantities"].values()]
                L.append(f"| {label} | {v['time_step_s']:.3g} | {_fmt(v['element_length_m'])} | "
                         f"{_fmt(v['wall_per_passage_s'])} | " + " | ".join(cells) + " |")
            L.append("")
    L += _provenance(summary)
    L.append("## Software\n")
    L.append("```\n" + json.dumps(summary.get("software", {}), indent=1) + "\n```\n")
    L.append("## Scenario validation settings\n")
    L.append("```\n" + json.dumps(sc.get("validation", {}), indent=1) + "\n```\n")
    return "\n".join(L)


def verdict_headline(summary: dict) -> str:
    """``acceptance: PASS (bundled acceptance case one_axle_uic60)``: the report's first line.

    ``acceptance rule: FAIL (applied to scenario <name>)`` for another scenario.
    """
    acc = summary["acceptance"]
    name = summary["scenario"]["name"]
    if acc.get("acceptance_case", True):
        return f"acceptance: {acc['verdict']} (bundled acceptance case {name})"
    return f"acceptance rule: {acc['verdict']} (applied to scenario {name})"


def verdict_line(summary: dict) -> str:
    """The console's last line: :func:`verdict_headline` with the failed and unresolved ones.

    Each unresolved quantity carries the passages that would resolve it.
    """
    acc = summary["acceptance"]
    extra = []
    if acc.get("failed"):
        extra.append("failed: " + ", ".join(acc["failed"]))
    if acc.get("unresolved"):
        res = acc.get("resolve_passages", {})
        extra.append("unresolved, with the passages that would resolve it: " + ", ".join(
            f"{k} ~{res[k]}" if res.get(k) else k for k in acc["unresolved"]))
    return verdict_headline(summary) + "".join(f"; {e}" for e in extra)


def _provenance(summary: dict) -> list[str]:
    """Provenance section: code version, scenario and source, overrides, command line."""
    from frequency.outputs import code_version

    sc = summary["scenario"]
    prov = summary.get("provenance") or {}
    over = prov.get("overrides", sc.get("overrides"))
    lines = provenance_markdown(
        code_version=prov.get("code_version") or summary.get("code_version") or code_version(),
        scenario=sc["name"], source=sc.get("source"), overrides=over or (),
        argv=prov.get("argv"))
    if over is None:
        lines.insert(-1, "Overrides: as on the command line.")
    if sc.get("scenario"):
        lines += ["Resolved scenario (after the overrides):", "",
                  "```", json.dumps(sc["scenario"], indent=1), "```", ""]
    return lines


def _linearity_moving_text(lin: dict) -> list[str]:
    """Discrete support: how Hertz is treated, and the static load over the bay per speed."""
    L = ["On discrete support the moving periodic model (like the linear time-domain contact) "
         "uses one constant k_lin, the Hertz tangent stiffness at the mean static load Q0. With "
         "Hertz the static contact force varies over the sleeper bay (the smooth-rail lines), "
         "and so does the tangent stiffness 1.5 kH^(2/3) Q^(1/3): the Hertz/linear difference "
         "includes this parametric stiffness variation besides the contact non-linearity. "
         "'sigma_Q moving' = sqrt((s sigma_FD)^2 + lines^2), the moving model's continuous "
         "part and its sleeper-passing lines over the window; Hertz/moving = Hertz/linear x "
         "linear/moving (linear/moving: sampling scatter and time-domain discretisation).\n",
         "| speed [m/s] | Q0 [kN] | Q min .. max over the bay [kN] | variation +- [%] | "
         "k_Hertz min .. max [MN/mm] | mean k_Hertz / k_lin - 1 | lines rms model [N] | "
         "lines rms TD / model |", "|---" * 8 + "|"]
    for m in lin["moving"]:
        q = m["static_load"]
        L.append(f"| {m['speed']:g} | {q['Q0'] / 1e3:.4g} | "
                 f"{fmt_range(q['Q_min'] / 1e3, q['Q_max'] / 1e3)} | "
                 f"{100 * q['variation']:.3g} | "
                 f"{fmt_range(q['k_hertz_min'] / 1e9, q['k_hertz_max'] / 1e9)} | "
                 f"{q['k_hertz_mean_over_k_lin'] - 1:.2e} | {m['lines_sigma']:.4g} | "
                 f"{_fmt(m['td_lines_over_moving'])} |")
    L.append("")
    return L


def standing_markdown(std: dict) -> list[str]:
    """Section of the standing-load error (:mod:`validation.discrete_standing`): text, table."""
    L = ["## Standing load on discrete support against the moving periodic model\n",
         "Eq. 2.10 holds the wheel at one place over the sleepers; the wheel moves. Sigma of the "
         "continuous (roughness) part under the leading wheel: eq. 2.10's standing load with the "
         "wheel over a sleeper and mid-span, and its PSD averaged over the wheel positions in "
         "the bay (the moving model's sideband responses at 0.02 m/s, by Parseval the average "
         "over positions), against the moving periodic model at the speed (period-averaged PSD, "
         f"N = {std['nharm']}; bay average N = {std['nharm_bay']}); lines (the static loads "
         "moving over the sleepers) apart. Error = standing / moving - 1. Frequency domain "
         f"only: {fmt_seconds(std['wall_s'])}.\n",
         "| speed [m/s] | quantity | unit | sigma moving | sigma sleeper | error sleeper [%] | "
         "sigma mid-span | error mid-span [%] | sigma bay average | error bay average [%] |",
         "|---" * 10 + "|"]
    for v in std["speeds"]:
        for n, e in std["cases"][f"{v:g}"].items():
            du, k = display_unit(std["units"][n])
            L.append(f"| {v:g} | {n} | {du} | {_fmt(k * e['moving'])} | "
                     f"{_fmt(k * e['sleeper'])} | {100 * e['error_sleeper']:+.2f} | "
                     f"{_fmt(k * e['midspan'])} | {100 * e['error_midspan']:+.2f} | "
                     f"{_fmt(k * e['bay_average'])} | {100 * e['error_bay_average']:+.2f} |")
    L.append("")
    return L


def _pct(x: float | None) -> str:
    """A fraction as a percentage number for the '[%]' columns."""
    return "-" if x is None else f"{100 * x:.2f}"


def write(summary: dict, raw: dict, out: Path, figures: bool = True,
          linearity_figs: list[str] | None = None, started: float | None = None,
          progress: bool = True) -> list[Path]:
    """Write the figures, ``report.md`` and the self-contained ``report.html`` into ``out``.

    Parameters
    ----------
    summary : dict
        Content of ``validation.json``; its ``wall_s`` is set here when ``started`` is given.
    raw : dict
        Cases as returned by :func:`validation.pipeline.run_case` (for the figures).
    out : Path
        Output folder.
    figures : bool
        Write the PNG figures (embedded in ``report.html`` as well).
    linearity_figs : list of str, optional
        File names of the linearity study's figures, already written into ``out``.
    started : float, optional
        ``time.perf_counter()`` at the start of the run: the run's one wall time, taken after
        the figures and stated in the report, the console and ``validation.json`` alike.
    progress : bool
        Status lines on stderr.
    """
    out = Path(out)
    figs = {}
    if figures and raw:
        status(f"writing the figures of {plural(len(raw), 'case')}", progress)
        figs = write_figures(summary, raw, out)
    if started is not None:
        summary["wall_s"] = time.perf_counter() - started
    std_figs = []
    if figures and summary.get("standing_error"):
        from validation import plots

        std_figs = [_save(plots.standing_error(summary["standing_error"]),
                          out / "standing_error.png")]
    status("writing report.md and report.html", progress)
    md = markdown(summary, figs, linearity_figs, std_figs)
    return write_report(md, out, f"railmbs validation: {summary['scenario']['name']}")


def write_linearity_figures(lin: dict, out: Path) -> list[str]:
    """Write the validity map and the linearity curves as PNGs; returns the file names.

    On discrete support also the comparison with the moving periodic model
    (:func:`validation.plots.moving_ratios`).
    """
    from validation import plots

    files = [_save(plots.validity_map(lin, lin["tolerance"]), Path(out) / "validity_map.png"),
             _save(plots.linearity_curves(lin), Path(out) / "linearity.png")]
    if lin.get("moving"):
        files.append(_save(plots.moving_ratios(lin), Path(out) / "linearity_moving.png"))
    return files
