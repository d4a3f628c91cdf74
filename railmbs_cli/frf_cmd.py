"""``railmbs frf``: frequency-domain solution of a scenario (FRFs, PSDs, sigmas, figures)."""
from __future__ import annotations

import argparse
import sys

from railmbs_cli.common import Subparsers, add_scenario_args, out_dir


def add_parser(sub: Subparsers) -> None:
    """Register the ``frf`` sub-command."""
    p = sub.add_parser(
        "frf", help="frequency-domain train-track solution (eq. 2.6-2.12)",
        description="Solve the frequency-domain model: FRFs, PSDs and standard deviations of every "
        "track quantity under every wheel; writes summary.json, psd.csv, receptance.csv, "
        "results.nc and PNG figures.",
    )
    add_scenario_args(p, "frf")
    p.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Solve and write the results; prints a table of sigmas."""
    from frequency import load_scenario, solve

    sc = load_scenario(args.scenario, args.overrides)
    out = out_dir(args, sc.name, "frf")
    res = solve(sc)
    for w in res.warnings:
        print(f"railmbs frf: warning: {w}", file=sys.stderr)
    res.write(out, figures=not args.no_figures)
    exact = sc.track.support == "discrete" and sc.track.discrete.method == "exact"
    rail = "exact (bays)" if exact else res.modes["rail"]
    print(f"scenario {sc.name}: {sc.track.support} support, {sc.speed_ms * 3.6:.1f} km/h, "
          f"{res.n_wheels} wheels, modes rail {rail} sleeper {res.modes['sleeper']}, "
          f"solved in {res.solve_seconds * 1e3:.0f} ms")
    print(f"{'quantity':<10} {'unit':<6} " + " ".join(f"{'w' + str(i + 1):>11}"
                                                 for i in range(res.n_wheels)))
    for name in res.names:
        q = res.quantity(name)
        print(f"{name:<10} {q.unit:<6} " + " ".join(f"{v:11.4g}" for v in q.sigma))
    d = res.design_forces()
    print("design force Q_static + %g sigma_Q [kN]: " % d["k_sigma"]
          + ", ".join(f"{v / 1e3:.1f}" for v in d["design_force_N"]))
    quad = res.quadrature
    if quad is not None:
        print(f"sigmas: converged quadrature over {quad.band_hz[0]:.4g}..{quad.band_hz[1]:.4g} "
              f"Hz, {quad.points} points, estimated error < {quad.max_sigma_relative_error:.1g} "
              f"(independent of the {res.f_hz.size}-point output grid)")
    print(f"written to {out}/")
    return 0
