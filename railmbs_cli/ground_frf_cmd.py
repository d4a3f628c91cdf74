"""``railmbs ground-frf``: the ground's FRF and properties from two simultaneous records.

``railmbs ground-frf near.csv far.csv --distances 8 24 -o out/`` reads the input (near) and
output (far) records (CSV with a ``time`` column or ``--fs``; WAV; .npy), and writes
``frf.csv`` (|H|^2 = S_yy/S_xx, H1, H2, coherence), ``phase_velocity.csv``, ``summary.json``
(Rayleigh speed, spreading exponent, damping ratio, shear-wave speed and modulus with standard
errors, warnings) and the figures of the paper's Fig. 3.1 (time histories, PSDs, FRF).
"""
from __future__ import annotations

import argparse
import sys
import warnings
from pathlib import Path

from railmbs_cli.common import Subparsers, ensure_out_dir

DEFAULT_DENSITY = 1850.0  # kg/m^3, medium-dense sandy loam (docs/ground.md, section 5)


class GroundFrfInputError(ValueError):
    """Options of ``ground-frf`` that contradict each other (one-line cause)."""


def add_parser(sub: Subparsers) -> None:
    """Register the ``ground-frf`` sub-command."""
    p = sub.add_parser(
        "ground-frf", help="ground FRF, Rayleigh speed and damping from two records (Fig. 3.1)",
        description="Welch spectra (one window and segment for all), |H|^2 = S_yy/S_xx, H1, H2, "
        "coherence; Rayleigh-wave speed from the cross-spectrum phase; damping ratio and "
        "spreading exponent by fitting the ratio of the exact half-space Green's functions at "
        "the two distances (jackknife intervals), with the paper's far-field form "
        "r^-n exp(-alpha r) (Bornitz) reported beside it. Records: CSV with a header row and a "
        "'time' column [s] (or --fs), WAV or .npy. Try it on the bundled sample records: "
        "railmbs ground-frf ground_near_8m.csv ground_far_24m.csv --distances 8 24.",
    )
    p.add_argument("near", type=Path, help="input record (nearer to the track)")
    p.add_argument("far", type=Path, help="output record (farther from the track)")
    p.add_argument("--distances", type=float, nargs=2, required=True, metavar=("R1", "R2"),
                   help="distances of the two records from the track / source [m]")
    p.add_argument("--fs", type=float, default=None,
                   help="sampling rate [Hz] (required without a time column)")
    p.add_argument("--column", default=None, help="signal column name (CSV) or index")
    p.add_argument("--scale", type=float, default=1.0,
                   help="calibration factor applied to both records [unit per file unit]")
    p.add_argument("--unit", default="m/s^2", help="unit of the records after --scale")
    p.add_argument("--resolution", type=float, default=0.5, help="frequency resolution [Hz]")
    p.add_argument("--window", default="hann", help="Welch window for every spectrum")
    p.add_argument("--overlap", type=float, default=0.5, help="segment overlap [-]")
    p.add_argument("--fmin", type=float, default=None, help="lowest fitting frequency [Hz]")
    p.add_argument("--fmax", type=float, default=None, help="highest fitting frequency [Hz]")
    p.add_argument("--coherence-min", type=float, default=0.8,
                   help="coherence threshold of the fitting band [-]")
    p.add_argument("--n", type=float, default=None, dest="spreading",
                   help="state the far-field spreading exponent >= 0 (0.5 point source); "
                   "default: fitted")
    p.add_argument("--estimator", choices=("Hv", "H1", "H2", "paper"), default="Hv",
                   help="FRF estimator of both fits: Hv (noise on both records in the ratio "
                   "--noise-ratio), H1 (noise on the far record only), H2, paper (S_yy/S_xx)")
    p.add_argument("--noise-ratio", type=float, default=1.0,
                   help="noise-PSD ratio far/near of the Hv estimator (1: same sensors) [-]")
    p.add_argument("--scenario", default=None,
                   help="scenario whose [ground] section gives the density and Poisson ratio "
                   "(the first of [[ground.layers]] when layers are given)")
    p.add_argument("--set", dest="overrides", action="append", default=[],
                   metavar="PATH=VALUE", help="override a scenario field (with --scenario)")
    p.add_argument("--density", type=float, default=None,
                   help="soil density for the shear modulus, without --scenario "
                   f"(default {DEFAULT_DENSITY:g}) [kg/m^3]")
    p.add_argument("--poisson", type=float, default=None,
                   help="state the Poisson ratio in (-1, 0.5) of the half-space model and c_s, "
                   "without --scenario (default: fitted with c_R, zeta, n) [-]")
    p.add_argument("--level", type=float, default=0.95,
                   help="confidence level of the reported intervals [-]")
    p.add_argument("--kr-min", type=float, default=2.0,
                   help="warn where k_R r1 is below this in the Bornitz band [-]")
    p.add_argument("-o", "--out", type=Path, default=Path("out") / "ground-frf",
                   help="output directory")
    p.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    p.set_defaults(func=run)


def _column(text: str | None) -> int | str | None:
    if text is None:
        return None
    return int(text) if text.lstrip("-").isdigit() else text


def _soil_assumptions(args: argparse.Namespace) -> tuple[float, float | None, str, list[str]]:
    """Density [kg/m^3], Poisson ratio [-] (None: fitted), their source and notes."""
    if args.scenario is None:
        if args.overrides:
            raise GroundFrfInputError("--set needs --scenario")
        notes = []
        if args.density is None:
            notes.append(
                f"assumed soil density {DEFAULT_DENSITY:g} kg/m^3 for G = rho c_s^2 (give "
                "--density or --scenario)"
            )
        rho = DEFAULT_DENSITY if args.density is None else float(args.density)
        nu = None if args.poisson is None else float(args.poisson)
        return rho, nu, "options" if nu is not None else "options; Poisson ratio fitted", notes
    if args.density is not None or args.poisson is not None:
        raise GroundFrfInputError(
            "--density/--poisson and --scenario both given: the scenario's [ground] section "
            "sets them (change it with --set ground.density=...)"
        )
    from frequency import load_scenario
    from frequency.ground.halfspace import Soil

    sc = load_scenario(args.scenario, args.overrides)
    if sc.ground is None:
        raise GroundFrfInputError(f"scenario {sc.name} has no [ground] section")
    mat = sc.ground.layers[0] if sc.ground.layers else sc.ground
    soil = Soil(mat.shear_wave_speed, mat.density, poisson_ratio=mat.poisson_ratio,
                compression_wave_speed=mat.compression_wave_speed)
    where = "[[ground.layers]][0]" if sc.ground.layers else "[ground]"
    notes = []
    if sc.ground.layers:
        notes.append(f"scenario {sc.name} has layers: density and Poisson ratio of the top "
                     "layer used for the half-space fit")
    return float(soil.density), float(soil.nu), f"scenario {sc.name} {where}", notes


def run(args: argparse.Namespace) -> int:
    """Estimate, fit and write; prints the fitted properties."""
    from frequency.ground import files
    from frequency.ground.experimental import (
        check_density,
        check_distances,
        check_poisson_ratio,
        estimate_soil,
        frf_estimates,
        soil_moduli,
    )
    from frequency.ground.records import read_record, resolve_record_path
    from railmbs_cli.tables import ground_frf_lines

    check_distances(*args.distances)
    rho, nu, source, notes = _soil_assumptions(args)
    check_density(rho)
    if nu is not None:
        check_poisson_ratio(nu)
    out = ensure_out_dir(args.out)
    col = _column(args.column)
    x = read_record(resolve_record_path(args.near), fs=args.fs, column=col, scale=args.scale)
    y = read_record(resolve_record_path(args.far), fs=args.fs, column=col, scale=args.scale)
    dist = tuple(args.distances)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = estimate_soil(
            x, y, dist, nu, args.spreading, args.fmin, args.fmax, args.coherence_min,
            args.estimator, args.noise_ratio, args.resolution, args.window, args.overlap,
            args.kr_min, args.level)
    notes += res.warnings
    cs, ray, att, gr = res.spectra, res.rayleigh, res.bornitz, res.green
    est = frf_estimates(cs)
    moduli = soil_moduli(gr, rho)
    soil: dict[str, object] = dict(moduli)
    soil["assumptions_source"] = source

    u2 = f"({args.unit})^2/Hz"
    written = [files.write_csv(out / "frf.csv", {
        "f_hz": cs.f_hz,
        f"S_xx [{u2}]": cs.sxx,
        f"S_yy [{u2}]": cs.syy,
        "H2_paper_Syy_over_Sxx [-]": est.h2_paper,
        "H1_re [-]": est.h1.real, "H1_im [-]": est.h1.imag,
        "H2_re [-]": est.h2.real, "H2_im [-]": est.h2.imag,
        "coherence [-]": est.coherence,
        "rel_std [-]": est.rel_std,
    })]
    written.append(files.write_csv(out / "phase_velocity.csv", {
        "f_hz": ray.phase_velocity_f_hz, "phase_velocity [m/s]": ray.phase_velocity}))
    summary = {
        "records": {"near": x.name, "far": y.name, "fs_hz": x.fs, "samples": x.data.size,
                    "duration_s": x.duration, "unit": args.unit},
        "distances_m": list(dist),
        "welch": {"window": cs.window, "nperseg": cs.nperseg, "overlap": args.overlap,
                  "averages": cs.n_averages, "resolution_hz": x.fs / cs.nperseg,
                  "far_record_advanced_samples": cs.shift},
        "units": {"speed": "m/s", "damping_ratio": "-", "n": "-", "f": "Hz",
                  "shear_modulus": "Pa", "density": "kg/m^3", "alpha_per_hz": "1/(m Hz)"},
        "estimate": gr.summary(),
        "rayleigh_phase_fit": ray.summary(),
        "bornitz_far_field_fit": None if att is None else att.summary(),
        "soil": soil,
        "damping_convention": "damping ratio zeta: mu* = mu (1 + 2 i zeta); loss factor 2 zeta",
        "warnings": notes,
    }
    written.append(files.write_json(out / "summary.json", summary))
    if not args.no_figures:
        from frequency.ground import plotting as gp

        labels = (f"near {dist[0]:g} m", f"far {dist[1]:g} m")
        written += [
            gp.save(gp.records_figure(x, y, labels, args.unit), out / "records.png"),
            gp.save(gp.record_psd_figure(cs, labels, u2), out / "psd.png"),
            gp.save(gp.frf_figure(est, (gr.f_lo, gr.f_hi)), out / "frf.png"),
        ]
    for note in notes:
        print(f"warning: {note}", file=sys.stderr)
    print(ground_frf_lines(gr, att, moduli, rho, source, args.estimator))
    print(f"written {len(written)} files to {out}/")
    return 0
