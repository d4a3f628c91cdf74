"""Console tables of the sub-commands: every column with its unit, one number format.

Each function takes computed results and returns the text the command prints (no computation
beyond unit conversion for display). Numbers follow :mod:`frequency.formatting` (four significant
digits, forces in kN, lengths in mm, as the ``unit`` column says).
"""
from __future__ import annotations

import textwrap
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from frequency.formatting import display_unit, fmt_number, fmt_range, fmt_seconds, plural
from frequency.sweep import coord_label

if TYPE_CHECKING:
    import xarray as xr

    from frequency.results import FrequencyResult

__all__ = [
    "frf_table", "validate_tables", "linearity_lines", "sweep_table", "ground_table",
    "ground_frf_lines", "quantity_legend", "simulate_table",
]

_WIDTH = 100


def _wrap(text: str, indent: str = "") -> str:
    return textwrap.fill(text, _WIDTH, initial_indent=indent, subsequent_indent=indent + "  ")


def quantity_legend(names: Sequence[str], indent: str = "") -> str:
    """``Q: dynamic wheel-rail contact force ...; z: wheel-centre displacement ...`` wrapped."""
    from frequency.quantities import QUANTITIES

    return _wrap("; ".join(f"{n}: {QUANTITIES[n].description}" for n in names if n in QUANTITIES),
                 indent)


def _columns(header: Sequence[str], rows: Sequence[Sequence[str]], indent: str = "",
             left: int = 2, left_last: bool = False) -> str:
    """Right-aligned columns (the first ``left``, and the last if ``left_last``, left-aligned)."""
    widths = [max(len(h), *(len(r[j]) for r in rows)) if rows else len(h)
              for j, h in enumerate(header)]

    def line(cells: Sequence[str]) -> str:
        last = len(widths) - 1
        return indent + "  ".join(
            c.ljust(w) if j < left or (left_last and j == last) else c.rjust(w)
            for j, (c, w) in enumerate(zip(cells, widths))).rstrip()

    return "\n".join([line(header)] + [line(r) for r in rows])


def frf_table(res: FrequencyResult) -> str:
    """The ``railmbs frf`` table: the standard deviation of every quantity under every wheel."""
    head = ["quantity", "unit"] + [f"wheel {i + 1}" for i in range(res.n_wheels)]
    rows = []
    for name in res.names:
        q = res.quantity(name)
        du, k = display_unit(q.unit)
        rows.append([name, du] + [fmt_number(k * v) for v in q.sigma])
    d = res.design_forces()
    rows.append([f"Q_static + {d['k_sigma']:g} sigma_Q", "kN"]
                + [fmt_number(v / 1e3) for v in d["design_force_N"]])
    title = ("standard deviations (sigma) of the dynamic response under each wheel "
             "(one-sided PSD integrated over the roughness band), and the design force:")
    return "\n".join([_wrap(title), _columns(head, rows), quantity_legend(res.names)])


def validate_tables(summary: dict) -> str:
    """The ``railmbs validate`` tables of every case (sigmas with units, CI, checks, status)."""
    from validation.cases import reference_label  # validation loads only for validate

    out = []
    for cname, c in summary["cases"].items():
        out.append(f"{cname} support (against the {reference_label(c['reference'])}), "
                   f"{plural(c['passages'], 'passage')}, {fmt_number(c['record_total_s'], 's')} "
                   "of record; sigma: standard deviation of the dynamic part under the leading "
                   "wheel:")
        q0 = next(iter(c["quantities"].values()))
        lvl = f"{100 * q0['ci_level']:.3g} % CI of sigma TD"
        head = ["qty", "unit", "sigma FD", "sigma TD", lvl, "TD/FD", "rms diff",
                "PSD in band", "status"]
        rows = []
        for n, q in c["quantities"].items():
            du, k = display_unit(q["unit"])
            rows.append([n, du, fmt_number(k * q["sigma_fd"]), fmt_number(k * q["sigma_td"]),
                         fmt_range(k * q["ci_low"], k * q["ci_high"]), f"{q['ratio']:.4f}",
                         f"{100 * q['rms_difference']:.2f} %",
                         f"{100 * q['psd_fraction_in_band']:.0f} %", q["status"]])
        out.append(_columns(head, rows, indent="  "))
        if "load_motion_effect" in c:
            out.append(f"  load-motion effect on sigma_Q: "
                       f"{100 * c['load_motion_effect']['Q']:+.2f} %")
        if "sleeper_passing" in c:
            sp = c["sleeper_passing"]
            out.append(f"  sleeper passing {fmt_number(sp['f_pass_hz'], 'Hz')}: share of var(Q) "
                       f"{100 * sp['quantities']['Q']['share']:.2f} %")
    if summary["cases"]:
        names = list(next(iter(summary["cases"].values()))["quantities"])
        out.append(_wrap("FD: frequency domain (the reference named in each case's title), "
                         "TD: time-domain ensemble; CI of sigma TD by the control variate (the "
                         "passages' own roughness through the FD filter; the chi-square interval "
                         "below 3 passages); rms diff: rms of the TD record minus the FD filter "
                         "applied to the same roughness, over sigma; PSD in band: share of Welch "
                         "bins inside the FD band.", ""))
        out.append(quantity_legend(names))
    for label, v in summary.get("numerics", {}).get("variants", {}).items():
        if "quantities" in v:
            q = v["quantities"]["Q"]
            out.append(f"  numerics {label:<20} rms diff Q {100 * q['rms_difference']:.2f} %, "
                       f"sigma ratio {q['sigma_ratio']:.4f}")
    return "\n".join(out)


def linearity_lines(summary: dict) -> str:
    """Summary lines of the linearity study."""
    lin = summary["linearity"]
    out = [f"linearity study: {plural(len(lin['speeds']), 'speed')} x "
           f"{plural(len(lin['scales']), 'amplitude factor')}, "
           f"{plural(lin['passages'], 'paired passage')} each"]
    for i, v in enumerate(lin["speeds"]):
        ok = [f"x{x:g}" for x, good in zip(lin["scales"], lin["valid"][i]) if good]
        out.append(f"  {v:g} m/s: linear within {100 * lin['tolerance']:g} % for "
                   f"{', '.join(ok) or 'none'}")
    return "\n".join(out)


def _given(v: object) -> str:
    """A swept value as the user gave it (``60``, ``2.17e+08``, ``"rigid"``)."""
    return f"{v:g}" if isinstance(v, (int, float, np.number)) else str(v)


def sweep_table(ds: xr.Dataset) -> str:
    """sigma_Q of wheel 1 over the swept keys (rows: first key; columns: the second, if any).

    A time-domain sweep names its table variable in the attribute ``table_variable``
    (``hertz_over_linear`` of a linearity sweep); forces are shown in kN.
    """
    var = str(ds.attrs.get("table_variable", "sigma_Q"))
    unit = ds[var].attrs.get("units", "1")
    scale, shown = (1e3, "kN") if unit == "N" else (1.0, "-" if unit in ("1", "") else unit)
    sig = ds[var].isel(wheel=0) / scale
    dims = [d for d in sig.dims]
    n_cases = int(np.prod([ds.sizes[d] for d in dims]))
    keys = ds.attrs["keys"].split(",")
    run = ds.attrs.get("run", "frf")
    head = (f"sweep of {', '.join(keys)} ({ds.attrs['mode']}"
            + (f", {run}, {plural(int(ds.attrs['passages']), 'passage')} per case"
               if run != "frf" else "")
            + f"): {plural(n_cases, 'case')}; {var} of wheel 1 [{shown}]:")
    if dims == ["case"]:
        extra = [d for d in ds.coords if d not in ("case", "wheel") and ds[d].dims == ("case",)]
        table_head = ["case"] + [coord_label(ds, d) for d in extra] + [f"{var} [{shown}]"]
        rows = [[str(i)] + [_given(ds[d].values[i]) for d in extra]
                + [fmt_number(float(sig.values[i]))] for i in range(n_cases)]
        return "\n".join([head, _columns(table_head, rows, left=1)])
    first = dims[0]
    if len(dims) == 1:
        rows = [[_given(x), fmt_number(float(v))]
                for x, v in zip(ds[first].values, sig.values)]
        return "\n".join([head, _columns([coord_label(ds, first), f"{var} [{shown}]"], rows,
                                         left=0)])
    second = dims[1]
    rest = dims[2:]
    arr = sig.transpose(first, second, *rest).values.reshape(ds.sizes[first], ds.sizes[second],
                                                              -1)
    lines = [head]
    for r in range(arr.shape[2]):
        if rest:
            idx = np.unravel_index(r, [ds.sizes[d] for d in rest])
            lines.append("  at " + ", ".join(
                f"{coord_label(ds, d)} = {_given(ds[d].values[i])}"
                for d, i in zip(rest, idx)))
        lines.append(f"rows: {coord_label(ds, first)}; columns: {coord_label(ds, second)}")
        table_head = [""] + [_given(v) for v in ds[second].values]
        rows = [[_given(x)] + [fmt_number(float(v)) for v in arr[i, :, r]]
                for i, x in enumerate(ds[first].values)]
        lines.append(_columns(table_head, rows, left=1))
    return "\n".join(lines)


def ground_table(distances: Sequence[float] | np.ndarray, rms: dict[str, Any],
                 lv: Sequence[float] | np.ndarray) -> str:
    """``railmbs ground``: rms velocity, level, rms acceleration and KB_eff per distance."""
    head = ["distance [m]", "v_rms [mm/s]", "Lv [dB re 1e-9 m/s]", "a_rms [m/s^2]",
            "KB_eff [mm/s]"]
    rows = [[f"{d:g}", fmt_number(rms["velocity"][j] * 1e3), f"{lv[j]:.1f}",
             fmt_number(rms["acceleration"][j]), fmt_number(rms["kb_eff"][j] * 1e3)]
            for j, d in enumerate(distances)]
    return _columns(head, rows, left=0)


def moving_ground_lines(moving: Any, speed: float) -> str:
    """``railmbs ground``: the critical speed and the moving-train levels per distance.

    Per part (quasi-static, sleeper passing on discrete support, dynamic, total): v_rms,
    KB_eff, KB_F,max and the highest third-octave level.
    """
    cr = moving.critical
    bound = "" if cr.get("below_rayleigh", 1.0) else ">= "
    soil = getattr(moving, "soil_model", "homogeneous half-space").replace("homogeneous ", "")
    out = [f"moving loads (smeared track on the {soil}): critical speed {bound}"
           f"{fmt_number(cr['speed_m_s'], 'm/s')} ({fmt_number(cr['speed_m_s'] * 3.6, 'km/h')}, "
           f"c_R {fmt_number(cr['rayleigh_speed_m_s'], 'm/s')}); the train runs at "
           f"{speed / cr['speed_m_s']:.2f} of it"]
    head = ["distance [m]", "part", "v_rms [mm/s]", "KB_eff [mm/s]", "KB_F,max [mm/s]",
            "max Lv [dB re 1e-9 m/s]"]
    lvm = moving.levels()
    rows = [[f"{dist:g}", part, fmt_number(moving.v_rms[part][j] * 1e3),
             fmt_number(moving.kb_eff[part][j] * 1e3),
             fmt_number(moving.kb_f_max[part][j] * 1e3),
             f"{np.nanmax(lvm[part][:, j]):.1f}"]
            for j, dist in enumerate(moving.distances)
            for part in getattr(moving, "parts", ("quasi_static", "dynamic", "total"))]
    return "\n".join(out + [_columns(head, rows, left=0)])


def ground_frf_lines(gr: Any, att: Any, moduli: dict[str, float], rho: float, source: str,
                     estimator: str) -> str:
    """``railmbs ground-frf``: the fitted soil properties with their intervals and units."""
    pct = f"{100 * gr.level:g} %"
    n_txt = "fitted" if gr.n_fitted else "stated"
    out = [f"half-space fit {fmt_number(gr.f_lo)}..{fmt_number(gr.f_hi, 'Hz')} ({estimator}), "
           f"{pct} intervals ({gr.uncertainty}), chi2/dof = {fmt_number(gr.chi2_dof)}:"]
    head = ["property", "unit", "value", "std. error", f"{pct} interval", "note"]
    rows = [["Rayleigh speed c_R", "m/s", fmt_number(gr.speed, digits=5),
             fmt_number(gr.speed_std, digits=2),
             fmt_range(*gr.speed_interval), ""],
            ["damping ratio zeta", "-", fmt_number(gr.damping_ratio),
             fmt_number(gr.damping_ratio_std, digits=2), fmt_range(*gr.damping_interval), ""],
            ["spreading n", "-", fmt_number(gr.n), fmt_number(gr.n_std, digits=2), "",
             f"{n_txt}; 0.5 point load"]]
    if gr.poisson_fitted:
        rows.append(["Poisson ratio nu", "-", fmt_number(gr.poisson_ratio),
                     fmt_number(gr.poisson_ratio_std, digits=2), fmt_range(*gr.poisson_interval),
                     "fitted"])
    else:
        rows.append(["Poisson ratio nu", "-", fmt_number(gr.poisson_ratio), "", "",
                     f"stated: {source}"])
    rows.append(["shear-wave speed c_s", "m/s",
                 fmt_number(moduli["shear_wave_speed"], digits=5), "", "", ""])
    rows.append(["shear modulus G", "MPa", fmt_number(moduli["shear_modulus"] / 1e6), "", "",
                 f"rho = {rho:g} kg/m^3"])
    out.append(_columns(head, rows, indent="  ", left=2, left_last=True))
    if att is not None:
        out.append(_wrap(f"Bornitz far-field form {fmt_number(att.f_lo)}.."
                         f"{fmt_number(att.f_hi, 'Hz')}: n = {fmt_number(att.n)} +- "
                         f"{fmt_number(att.n_std, digits=2)}, zeta = "
                         f"{fmt_number(att.damping_ratio)} +- "
                         f"{fmt_number(att.damping_ratio_std, digits=2)} (the paper's form; "
                         "biased where k_R r is small)"))
    return "\n".join(out)


def simulate_table(res: Any) -> str:
    """``railmbs simulate``: sigma of every wheel record per wheel, with units."""
    from frequency.quantities import unit

    p = res.wheel_positions.size
    head = ["quantity", "unit"] + [f"wheel {j + 1}" for j in range(p)]
    rows = []
    for k in res.wheel:
        du, f = display_unit(unit(k))
        rows.append([f"sigma {k}", du] + [fmt_number(f * v) for v in res.sigma(k)])
    return _columns(head, rows)


def wall_line(wall_s: float, out: object) -> str:
    """``wall time 258 s; written to out/``: the run's one wall time."""
    return f"wall time {fmt_seconds(wall_s)}; written to {out}/"
