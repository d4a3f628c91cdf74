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


from frequency import outputs
from railmbs_cli.common import EXIT_OK, add_scenario_args, out_dir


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
    p.add_argument("--no-moving", action="store_true",
                   help="skip the moving-load prediction (quasi-static, dynamic and total levels "
                   "with the critical speed, and on discrete support the sleeper-passing part; "
                   "docs/ground.md section 6)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Predict and write the ground vibration; prints a table per distance."""
    # imported here: every command's parser is built at each start (railmbs_cli.main)
    from frequency import load_scenario, solve
    from frequency.formatting import fmt_number, plural
    from frequency.ground import report as ground_report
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
    # the track's warnings first: a ground prediction inherits a doubtful frequency-domain result
    warning_lines = (list(res.warnings) + list(pred.info["warnings"])
                     + sorted({str(w.message) for w in caught}))
    f, d = pred.f_hz, pred.distances
    moving = None
    if not args.no_moving:
        from frequency.ground.moving_prediction import predict_moving

        moving = predict_moving(res, sc.ground, sc.track)
        warning_lines += moving.warnings
    written, summary = pred.write(out, sc.name, res.speed, sc.ground, warning_lines,
                                  provenance=outputs.provenance(sc), moving=moving)
    if not args.no_figures:
        from frequency.ground import plotting as gp  # matplotlib only when figures are drawn

        bv = pred.third_octaves()["velocity"]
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
    lv = pred.levels()
    print(tables.ground_table(d, {"velocity": lv.velocity, "acceleration": lv.acceleration,
                                  "kb_eff": lv.kb_eff}, lv.velocity_level_db))
    if moving is not None:
        print(tables.moving_ground_lines(moving, res.speed))
        for note in moving.notes:
            if note not in pred.info["band_notes"]:
                print(f"note: {note}")
    print(f"written {plural(len(written), 'file')} to {out}/ (report.html: the report with its "
          "figures)")
    for w in warning_lines:
        print(f"warning: {w}", file=sys.stderr)
    return EXIT_OK
