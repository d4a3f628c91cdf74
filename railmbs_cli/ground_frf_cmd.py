"""``railmbs ground-frf``: the ground's FRF and properties from two simultaneous records.

``railmbs ground-frf near.csv far.csv --distances 8 24 -o out/`` reads the input (near) and
output (far) records (CSV with a ``time`` column or ``--fs``; WAV; .npy), and writes
``frf.csv`` (|H|^2 = S_yy/S_xx, H1, H2, coherence), ``phase_velocity.csv``, ``summary.json``
(Rayleigh speed, spreading exponent, damping ratio, shear-wave speed and modulus with standard
errors, warnings) and the figures of the paper's Fig. 3.1 (time histories, PSDs, FRF).
"""
from __future__ import annotations

import argparse
import warnings
from pathlib import Path

import numpy as np

from railmbs_cli.common import Subparsers


def add_parser(sub: Subparsers) -> None:
    """Register the ``ground-frf`` sub-command."""
    p = sub.add_parser(
        "ground-frf", help="ground FRF, Rayleigh speed and damping from two records (Fig. 3.1)",
        description="Welch spectra (one window and segment for all), |H|^2 = S_yy/S_xx, H1, H2, "
        "coherence; Rayleigh-wave speed from the cross-spectrum phase; spreading exponent and "
        "damping ratio from the amplitude decay r^-n exp(-alpha r) (Bornitz).",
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
                   help="state the geometric spreading exponent (0.5 point source); "
                   "default: fitted")
    p.add_argument("--estimator", choices=("H1", "H2", "paper"), default="H1",
                   help="amplitude estimator for the attenuation fit")
    p.add_argument("--density", type=float, default=1850.0,
                   help="assumed soil density for the shear modulus [kg/m^3]")
    p.add_argument("--poisson", type=float, default=0.33,
                   help="assumed Poisson ratio for c_s = c_R / (c_R/c_s) [-]")
    p.add_argument("--kr-min", type=float, default=2.0,
                   help="warn where k_R r1 is below this in the band [-]")
    p.add_argument("-o", "--out", type=Path, default=Path("out") / "ground-frf",
                   help="output directory")
    p.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    p.set_defaults(func=run)


def _column(text: str | None) -> str | int | None:
    if text is None:
        return None
    return int(text) if text.lstrip("-").isdigit() else text


def run(args: argparse.Namespace) -> int:
    """Estimate, fit and write; prints the fitted properties."""
    from frequency.ground import files
    from frequency.ground.experimental import (
        check_distances,
        cross_spectra,
        fit_attenuation,
        fit_rayleigh_speed,
        frf_estimates,
        soil_from_fits,
    )
    from frequency.ground.records import read_record

    check_distances(*args.distances)
    col = _column(args.column)
    x = read_record(args.near, fs=args.fs, column=col, scale=args.scale)
    y = read_record(args.far, fs=args.fs, column=col, scale=args.scale)
    dist = tuple(args.distances)
    cs = cross_spectra(x, y, resolution_hz=args.resolution, window=args.window,
                       overlap=args.overlap)
    est = frf_estimates(cs)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        ray = fit_rayleigh_speed(cs, dist, args.fmin, args.fmax, args.coherence_min, args.kr_min)
        att = fit_attenuation(cs, dist, ray, args.spreading, args.fmin, args.fmax,
                              args.coherence_min, args.estimator, args.kr_min)
    notes = sorted({str(w.message) for w in caught})
    soil = soil_from_fits(ray, att, args.density, args.poisson)

    out = args.out
    out.mkdir(parents=True, exist_ok=True)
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
                  "averages": cs.n_averages, "resolution_hz": x.fs / cs.nperseg},
        "rayleigh": ray.summary(),
        "attenuation": att.summary(),
        "attenuation_alpha_per_m_at_band_centre": att.alpha(0.5 * (att.f_lo + att.f_hi)),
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
            gp.save(gp.frf_figure(est, (ray.f_lo, ray.f_hi)), out / "frf.png"),
        ]
    for note in notes:
        print(f"warning: {note}")
    print(f"Rayleigh speed c_R = {ray.speed:.4g} +- {ray.speed_std:.2g} m/s "
          f"({ray.f_lo:g}-{ray.f_hi:g} Hz)")
    n_txt = "fitted" if att.n_fitted else "stated"
    print(f"spreading n = {att.n:.3g} +- {att.n_std:.2g} ({n_txt}); damping ratio zeta = "
          f"{att.damping_ratio:.4g} +- {att.damping_ratio_std:.2g}")
    print(f"c_s = {soil['shear_wave_speed']:.4g} m/s (nu = {args.poisson:g}), G = "
          f"{soil['shear_modulus'] / 1e6:.4g} MPa (rho = {args.density:g} kg/m^3)")
    print(f"written {len(written)} files to {out}/")
    return 0 if np.isfinite(ray.speed) else 2
