"""``railmbs ground``: ground-borne vibration at the ``[ground]`` distances (section 3, eq. 3.1).

The source is the force into the ground at every sleeper from every wheel (``docs/ground.md``
section 2; ``[ground] source_model = "single_sleeper_eq31"`` selects the paper's single-sleeper
form, with a warning on stderr and in ``summary.json``).

The scenario must have a ``[ground]`` section (soil, receivers): there are no silent default
soil values, because the result scales directly with them (the bundled default scenario has one,
for the paper's Bratislava site). Writes ``ground_frf.csv``, ``psd.csv``, ``third_octave.csv``,
``summary.json``, PNG figures and ``report.html`` (self-contained) with ``report.md``.
"""
from __future__ import annotations

import argparse
import sys
import warnings
from typing import Any

import numpy as np

from railmbs_cli.common import add_scenario_args, out_dir


class GroundInputError(ValueError):
    """The scenario cannot be used for a ground prediction (one-line cause)."""


def add_parser(sub: Any) -> None:
    """Register the ``ground`` sub-command."""
    p = sub.add_parser(
        "ground", help="ground-borne vibration at the [ground] distances (eq. 3.1)",
        description="Solve the track model, transmit the force into the ground at every sleeper "
        "from every wheel (the rail's deflection line) through a viscoelastic half-space "
        "(sleeper footprint, passage of all wheels) and write the ground FRF, "
        "displacement/velocity/acceleration PSDs, rms, one-third-octave band levels "
        "(dB re 1e-9 m/s, ISO 1683), DIN 4150-2 KB_eff and figures. The scenario needs a "
        "[ground] section.",
    )
    add_scenario_args(p, "ground")
    p.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    p.set_defaults(func=run)


def _tag(d: float) -> str:
    return f"{d:g}m"


def run(args: argparse.Namespace) -> int:
    """Predict and write the ground vibration; prints a table per distance."""
    from frequency import load_scenario, solve
    from frequency.formatting import fmt_number, plural
    from frequency.ground import files
    from frequency.ground import report as ground_report
    from frequency.ground.levels import A_REF, V_REF, level_db
    from frequency.ground.track_to_ground import predict
    from railmbs_cli import tables

    sc = load_scenario(args.scenario, args.overrides)
    if sc.ground is None:
        raise GroundInputError(
            f"scenario {sc.name} has no [ground] section: add one with shear_wave_speed [m/s], "
            "poisson_ratio [-] or compression_wave_speed [m/s], density [kg/m^3] and distances "
            "[m] (see scenarios/skoda_e699_r65_sb8.toml)"
        )
    out = out_dir(args, sc.name, "ground")
    res = solve(sc)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        pred = predict(res, sc.ground, sc.track.sleeper.length)
    warning_lines = list(pred.info["warnings"]) + sorted({str(w.message) for w in caught})
    f, d = pred.f_hz, pred.distances

    cols = {"f_hz": f}
    for j, dist in enumerate(d):
        t = _tag(dist)
        g = pred.green_point[:, j]
        cols[f"G_point_re_{t} [m/N]"] = g.real
        cols[f"G_point_im_{t} [m/N]"] = g.imag
        cols[f"G_footprint_abs_{t} [m/N]"] = np.abs(pred.green_footprint[:, j])
        cols[f"H_eq31_abs_{t} [-]"] = np.abs(pred.h_eq31[:, j])
    written = [files.write_csv(out / "ground_frf.csv", cols)]

    cols = {"f_hz": f}
    for j, dist in enumerate(d):
        t = _tag(dist)
        cols[f"S_w_{t} [m^2/Hz]"] = pred.psd_w[:, j]
        cols[f"S_v_{t} [(m/s)^2/Hz]"] = pred.psd_v[:, j]
        cols[f"S_a_{t} [(m/s^2)^2/Hz]"] = pred.psd_a[:, j]
        cols[f"S_w_eq31_leading_wheel_{t} [m^2/Hz]"] = pred.psd_w_eq31[:, j]
    written.append(files.write_csv(out / "psd.csv", cols))

    bands = pred.third_octaves()
    bv, ba = bands["velocity"], bands["acceleration"]
    cols = {"nominal_hz": bv["nominal"], "centre_hz": bv["centre"], "lower_hz": bv["lower"],
            "upper_hz": bv["upper"]}
    for j, dist in enumerate(d):
        cols[f"Lv_{_tag(dist)} [dB re 1e-9 m/s]"] = bv["level"][:, j]
    for j, dist in enumerate(d):
        cols[f"La_{_tag(dist)} [dB re 1e-6 m/s^2]"] = ba["level"][:, j]
    written.append(files.write_csv(out / "third_octave.csv", cols))

    r = pred.rms()
    lv = level_db(r["velocity"], V_REF)
    la = level_db(r["acceleration"], A_REF)
    summary = {
        "scenario": sc.name,
        "speed_m_s": res.speed,
        "band_hz": [float(f[0]), float(f[-1])],
        "distances_m": d,
        "soil": sc.ground.model_dump(),
        "assumptions": pred.info,
        "warnings": warning_lines,
        "rms": {
            "displacement_m": r["displacement"],
            "velocity_m_s": r["velocity"],
            "acceleration_m_s2": r["acceleration"],
            "velocity_level_dB_re_1e-9_m_s": lv,
            "acceleration_level_dB_re_1e-6_m_s2": la,
            "kb_eff_din4150_2_mm_s": r["kb_eff"] * 1e3,
        },
        "max_third_octave_velocity_level_dB": np.nanmax(bv["level"], axis=0),
        "references": {
            "levels": "ISO 1683:2015 (v0 = 1e-9 m/s, a0 = 1e-6 m/s^2)",
            "bands": "IEC 61260-1:2014 base-10 one-third-octave bands",
            "weighting": "DIN 4150-2:1999 KB (1/sqrt(1+(5.6 Hz/f)^2)), KB_eff from the PSD",
        },
    }
    if pred.floor_psd_v is not None and sc.ground.building is not None:
        from frequency.ground.levels import kb_eff, rms

        cols = {"f_hz": f}
        for j, dist in enumerate(d):
            for n in range(pred.floor_psd_v.shape[2]):
                cols[f"S_v_floor{n + 1}_{_tag(dist)} [(m/s)^2/Hz]"] = pred.floor_psd_v[:, j, n]
        written.append(files.write_csv(out / "floors.csv", cols))
        summary["building"] = {
            "model": sc.ground.building.model_dump(),
            "floor_velocity_rms_m_s": rms(f, pred.floor_psd_v),
            "floor_kb_eff_mm_s": kb_eff(f, pred.floor_psd_v) * 1e3,
            "note": "rows: distances, columns: floors 1..N; foundation follows the free field",
        }
    written.append(files.write_json(out / "summary.json", summary))

    if not args.no_figures:
        from frequency.ground import plotting as gp

        written += [
            gp.save(gp.green_figure(f, d, pred.green_footprint, pred.h_eq31),
                    out / "ground_frf.png"),
            gp.save(gp.psd_figure(f, d, pred.psd_v, "velocity", "(m/s)^2/Hz"),
                    out / "psd_velocity.png"),
            gp.save(gp.psd_figure(f, d, pred.psd_a, "acceleration", "(m/s^2)^2/Hz"),
                    out / "psd_acceleration.png"),
            gp.save(gp.third_octave_figure(bv, d, "re 1e-9 m/s"),
                    out / "third_octave_velocity.png"),
        ]
        if pred.floor_psd_v is not None:
            written.append(gp.save(gp.floors_figure(f, d, pred.psd_v, pred.floor_psd_v),
                                   out / "floors_velocity.png"))

    written += ground_report.write(summary, out, written, source=args.scenario or sc.name,
                                   overrides=args.overrides)
    for note in pred.info["band_notes"]:
        print(f"note: {note}")
    info = pred.info
    print(f"source: {info['source_model']}, rails {info['rails']} (PSD factor "
          f"{info['rail_psd_factor']:g}), footprint pressure {info['footprint_pressure']}")
    print(f"scenario {sc.name}: {fmt_number(res.speed * 3.6, 'km/h')}, "
          f"{plural(res.n_wheels, 'wheel')}, {pred.info['soil_model']} (c_s "
          f"{sc.ground.shear_wave_speed:g} m/s, zeta_s {sc.ground.shear_damping:g}), "
          f"{fmt_number(f[0])}..{fmt_number(f[-1], 'Hz')}")
    print(tables.ground_table(d, r, lv))
    print(f"written {plural(len(written), 'file')} to {out}/ (report.html: the report with its "
          "figures)")
    for w in warning_lines:
        print(f"warning: {w}", file=sys.stderr)
    return 0
