"""``railmbs simulate``: one time-domain passage on Exudyn (moving non-linear Hertz contact)."""
from __future__ import annotations

import argparse
import sys

from railmbs_cli.common import Subparsers, add_scenario_args, int_at_least, out_dir


def add_parser(sub: Subparsers) -> None:
    """Register the ``simulate`` sub-command."""
    p = sub.add_parser(
        "simulate", help="time-domain passage on Exudyn (non-linear Hertz contact, defects)",
        description="Simulate one passage of the scenario's train over the FE track in Exudyn: "
        "static equilibrium, then the run over a seeded roughness profile (plus defects); writes "
        "passage.nc, wheels.csv, sleepers.csv, summary.json and PNG figures.",
    )
    add_scenario_args(p, "simulate")
    p.add_argument("--seed", type=int_at_least(0), default=None,
                   help="roughness seed (default: simulation.seed of the scenario)")
    p.add_argument("--contact", choices=("hertz", "linear"), default=None,
                   help="contact law (default: simulation.contact)")
    p.add_argument("--defect", dest="defects", action="append", default=None,
                   metavar="KIND:KEY=VALUE,...",
                   help="add a defect, e.g. wheel_flat:length=0.05 or "
                   "dipped_joint:depth=0.002,length=1.0,position=8 (repeatable; lengths in m)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Simulate, write the files and print the sigmas and contact statistics."""
    from frequency.defects import parse_defect
    from frequency.scenario import load_scenario
    from frequency.formatting import fmt_number, fmt_seconds
    from railmbs.simulate import simulate
    from railmbs_cli.tables import simulate_table

    sc = load_scenario(args.scenario, args.overrides)
    defects = None
    if args.defects:
        defects = list(sc.simulation.defects) + [parse_defect(d) for d in args.defects]
    out = out_dir(args, sc.name, "simulate")
    res = simulate(sc, seed=args.seed, contact=args.contact, defects=defects,
                   progress=not args.no_progress)
    res.save(out, figures=not args.no_figures)
    i = res.info
    for note in i.get("warnings", []):
        print(f"warning: {note}", file=sys.stderr)
    print(f"scenario {sc.name}: {i['support']} support, {fmt_number(i['speed'] * 3.6, 'km/h')}, "
          f"{i['contact']} contact, {i['dof']} DOF, {i['steps']} steps of {i['time_step']:g} s, "
          f"wall time {fmt_seconds(i['wall_dynamic'])} ({i['simulated_s_per_wall_s']:.2f} "
          "simulated s per wall s)")
    print(simulate_table(res))
    cs = res.contact_statistics()
    print("contact loss time fraction [-]: " + ", ".join(fmt_number(v) for v in cs["loss_fraction"])
          + "; Q min/max [kN]: " + ", ".join(f"{fmt_number(a / 1e3)}/{fmt_number(b / 1e3)}"
                                             for a, b in zip(cs["Q_min"], cs["Q_max"])))
    print(f"written to {out}/")
    return 0
