"""``railmbs frf``: frequency-domain solution of a scenario (FRFs, PSDs, sigmas, figures)."""
from __future__ import annotations

import argparse
import sys
from typing import Any

from railmbs_cli.common import Subparsers, add_scenario_args, out_dir


def add_parser(sub: Subparsers) -> None:
    """Register the ``frf`` sub-command."""
    p = sub.add_parser(
        "frf", help="frequency-domain train-track solution (eq. 2.6-2.12)",
        description="Solve the frequency-domain model: FRFs, PSDs and standard deviations of every "
        "track quantity under every wheel; writes summary.json, psd.csv, receptance.csv, "
        "results.nc, PNG figures and report.html (self-contained, figures embedded) with "
        "report.md.",
    )
    add_scenario_args(p, "frf")
    p.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Solve and write the results; prints a table of sigmas."""
    from frequency import frf_report, load_scenario, solve
    from frequency.formatting import fmt_number, fmt_seconds, plural
    from railmbs_cli.tables import frf_table

    sc = load_scenario(args.scenario, args.overrides)
    out = out_dir(args, sc.name, "frf")
    res = solve(sc)
    for w in res.warnings:
        print(f"railmbs frf: warning: {w}", file=sys.stderr)
    written = res.write(out, figures=not args.no_figures)
    written += frf_report.write(res, out, written, source=args.scenario or sc.name,
                                overrides=args.overrides)
    exact = sc.track.support == "discrete" and sc.track.discrete.method == "exact"
    rail = "exact (bays)" if exact else res.modes["rail"]
    print(f"scenario {sc.name}: {sc.track.support} support, "
          f"{fmt_number(sc.speed_ms * 3.6, 'km/h')}, {plural(res.n_wheels, 'wheel')}, "
          f"modes rail {rail} sleeper {res.modes['sleeper']}, "
          f"solved in {fmt_seconds(res.solve_seconds)}")
    print(frf_table(res))
    quad = res.quadrature
    if quad is not None:
        print(f"sigmas: converged quadrature over {fmt_number(quad.band_hz[0])}.."
              f"{fmt_number(quad.band_hz[1], 'Hz')}, {quad.points} points, estimated error < "
              f"{quad.max_sigma_relative_error:.1g} (independent of the {res.f_hz.size}-point "
              "output grid)")
    if sc.track.support == "discrete" and sc.track.discrete.moving:
        _moving(sc, out)
    print(f"written to {out}/ (report.html: the report with its figures)")
    return 0


def _moving(sc: Any, out: Any) -> None:
    """``track.discrete.moving``: vehicles moving over the sleepers (frequency.moving_periodic)."""
    from frequency import outputs
    from frequency.moving_periodic import solve_moving

    mres = solve_moving(sc)
    for w in mres.warnings:
        print(f"railmbs frf: warning: moving periodic model: {w}", file=sys.stderr)
    mres.write(out, provenance=outputs.provenance(sc))
    print(f"moving over the sleepers (harmonic balance, N = {mres.nharm}, lines N = "
          f"{mres.nharm_lines}, {mres.solve_seconds:.1f} s): continuous part sigma / first "
          f"sleeper-passing lines at {sc.speed_ms / sc.track.sleeper.spacing:.4g} Hz x n")
    up = min(4, mres.lines.nharm)
    for name in mres.sigma:
        lines = mres.lines.amplitudes(name, up)[:, 0]
        print(f"{name:<10} sigma " + " ".join(f"{v:11.4g}" for v in mres.sigma[name])
              + "  lines(w1) " + " ".join(f"{v:.4g}" for v in lines))
