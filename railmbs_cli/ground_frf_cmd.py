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

from typing import TYPE_CHECKING

from frequency import outputs

from railmbs_cli.common import EXIT_OK, Subparsers, ensure_out_dir

if TYPE_CHECKING:
    from frequency.scenario.ground import FitAssumptionsSection
    from frequency.scenario import Scenario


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
                   help="soil density for the shear modulus, without --scenario (default: "
                   "that of frequency.scenario.ground.FitAssumptionsSection, a medium-dense "
                   "sandy loam) [kg/m^3]")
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


def _soil_assumptions(
        args: argparse.Namespace) -> tuple[FitAssumptionsSection, str, list[str], Scenario | None]:
    """Density [kg/m^3] and Poisson ratio [-] (None: fitted) of the fit, their source, notes.

    The fourth item is the resolved scenario when ``--scenario`` gave them (recorded in the
    summary's provenance), else None.

    The options map onto the keys of :class:`~frequency.scenario.ground.FitAssumptionsSection`
    (its defaults when not given); ``--scenario`` takes them from the scenario's ``[ground]``.
    """
    # imported here: every command's parser is built at each start (railmbs_cli.main)
    from frequency import load_scenario
    from frequency.ground.estimation import check_density, check_poisson_ratio, fit_assumptions
    from frequency.scenario.ground import FitAssumptionsSection

    if args.scenario is None:
        if args.overrides:
            raise GroundFrfInputError("--set needs --scenario")
        notes = []
        if args.density is None:
            default = FitAssumptionsSection.model_fields["density"].default
            notes.append(
                f"assumed soil density {default:g} kg/m^3 for G = rho c_s^2 (give "
                "--density or --scenario)"
            )
        else:
            check_density(float(args.density))
        if args.poisson is not None:
            check_poisson_ratio(float(args.poisson))
        given = {k: float(v) for k, v in (("density", args.density),
                                          ("poisson_ratio", args.poisson)) if v is not None}
        fit = FitAssumptionsSection(**given)
        return fit, "options" if fit.poisson_ratio is not None else \
            "options; Poisson ratio fitted", notes, None
    if args.density is not None or args.poisson is not None:
        raise GroundFrfInputError(
            "--density/--poisson and --scenario both given: the scenario's [ground] section "
            "sets them (change it with --set ground.density=...)"
        )
    sc = load_scenario(args.scenario, args.overrides)
    if sc.ground is None:
        raise GroundFrfInputError(f"scenario {sc.name} has no [ground] section")
    return (*fit_assumptions(sc.ground, sc.name), sc)


def run(args: argparse.Namespace) -> int:
    """Estimate, fit and write; prints the fitted properties."""
    from frequency.ground.estimation import (
        check_distances,
        estimate_soil,
        frf_estimates,
        soil_moduli,
    )
    from frequency.ground.measurements import read_record, resolve_record_path
    from railmbs_cli.tables import ground_frf_lines

    check_distances(*args.distances)
    fit, source, notes, scenario = _soil_assumptions(args)
    rho, nu = fit.density, fit.poisson_ratio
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
    cs, att, gr = res.spectra, res.bornitz, res.green
    moduli = soil_moduli(gr, rho)
    written = res.write(out, x, y, dist, args.unit, args.overlap, rho, source, notes,
                        provenance=outputs.provenance(scenario, args.overrides, args.scenario))
    if not args.no_figures:
        from frequency.ground import plotting as gp  # matplotlib only when figures are drawn

        labels = (f"near {dist[0]:g} m", f"far {dist[1]:g} m")
        written += [
            gp.save(gp.records_figure(x, y, labels, args.unit), out / "records.png"),
            gp.save(gp.record_psd_figure(cs, labels, f"({args.unit})^2/Hz"), out / "psd.png"),
            gp.save(gp.frf_figure(frf_estimates(cs), (gr.f_lo, gr.f_hi)), out / "frf.png"),
        ]
    for note in notes:
        print(f"warning: {note}", file=sys.stderr)
    print(ground_frf_lines(gr, att, moduli, rho, source, args.estimator))
    print(f"written {len(written)} files to {out}/")
    return EXIT_OK
