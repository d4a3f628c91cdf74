"""``railmbs sweep``: frequency-domain parameter sweep (sigmas and design forces per case)."""
from __future__ import annotations

import argparse
import json
import sys
import time

from railmbs_cli.common import Subparsers, add_scenario_args, out_dir


def add_parser(sub: Subparsers) -> None:
    """Register the ``sweep`` sub-command."""
    p = sub.add_parser(
        "sweep", help="parameter sweep of the frequency-domain model",
        description="Vary scenario keys ([sweep.parameters] in the file, or --param) and write "
        "the sigma of every quantity under every wheel per case: sweep.csv, sweep.nc, PNGs, "
        "summary.json (versions, warnings of every case).",
    )
    add_scenario_args(p, "sweep")
    p.add_argument("--param", action="append", default=[], metavar="PATH=VALUES",
                   help="swept key: path=v1,v2,... or path=start:stop:count (repeatable)")
    p.add_argument("--mode", choices=["grid", "zip"], default=None,
                   help="grid (all combinations, default) or zip")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run the sweep and write its files."""
    from frequency.formatting import fmt_seconds
    from frequency.scenario import apply_overrides, read_toml, resolve_scenario_path
    from frequency.sweep import parse_param, run_sweep, write_sweep
    from railmbs_cli.tables import sweep_table as console_table

    t0 = time.perf_counter()
    path = resolve_scenario_path(args.scenario)
    data = apply_overrides(read_toml(path), args.overrides)
    params = dict(parse_param(t) for t in args.param) or None
    out = out_dir(args, str(data.get("name", "scenario")), "sweep")
    ds = run_sweep(data, params, args.mode, progress=True, source=str(path),
                   overrides=args.overrides)
    summary = json.loads(ds.attrs["summary_json"])
    for case in summary["cases"]:
        label = ", ".join(f"{k}={v!r}" for k, v in case["assignment"].items())
        for w in case["warnings"]:
            print(f"railmbs sweep: warning: case {case['case']} ({label}): {w}", file=sys.stderr)
    write_sweep(ds, out)
    print(console_table(ds))
    print(f"wall time {fmt_seconds(time.perf_counter() - t0)}; written to {out}/")
    return 0
