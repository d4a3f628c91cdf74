"""``railmbs validate``: time-domain ensembles against eq. 2.10, and the linearity study."""
from __future__ import annotations

import argparse
import shutil
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Any

from railmbs_cli.common import (
    EXIT_BAD_INPUT,
    EXIT_FAIL,
    EXIT_OK,
    EXIT_UNRESOLVED,
    Subparsers,
    int_at_least,
    out_dir,
    positive_float,
)

if TYPE_CHECKING:
    pass


def _standing_lines(s: dict[str, Any]) -> list[str]:
    """Per speed: the range of eq. 2.10's standing-load sigma error against the moving model."""
    std = s.get("standing_error")
    if not std:
        return []
    out = ["standing load on discrete support against the moving periodic model (sigma, "
           "leading wheel; lowest .. highest error over the quantities):"]
    for v in std["speeds"]:
        c = std["cases"][f"{v:g}"]
        parts = []
        for k, label in (("sleeper", "over a sleeper"), ("midspan", "mid-span"),
                         ("bay_average", "bay average")):
            lo = min(c, key=lambda n: c[n][f"error_{k}"])
            hi = max(c, key=lambda n: c[n][f"error_{k}"])
            parts.append(f"{label} {lo} {100 * c[lo][f'error_{k}']:+.2f} % .. "
                         f"{hi} {100 * c[hi][f'error_{k}']:+.2f} %")
        out.append(f"  {v:g} m/s: " + "; ".join(parts))
    return out


def _moving_lines(s: dict[str, Any]) -> list[str]:
    """Discrete support: per speed the static load over the bay and Hertz against the model."""
    lin = s["linearity"]
    out = []
    for i, m in enumerate(lin.get("moving") or []):
        q = m["static_load"]
        r = ", ".join(f"x{x:g} {lin['hertz_over_moving'][i][j]:.3f}"
                      for j, x in enumerate(lin["scales"]))
        out.append(f"  {m['speed']:g} m/s, against the moving periodic model: static Q "
                   f"+-{100 * q['variation']:.2g} % over the bay (Hertz stiffness at Q0 "
                   f"{q['k_lin'] / 1e9:.4g} MN/mm, bay mean / k_lin - 1 = "
                   f"{q['k_hertz_mean_over_k_lin'] - 1:.1e}); lines TD/model "
                   f"{m['td_lines_over_moving']:.3f}; sigma_Q Hertz/moving {r}")
    return out


def add_parser(sub: Subparsers) -> None:
    """Register the ``validate`` sub-command."""
    p = sub.add_parser(
        "validate", help="validate the time-domain model against eq. 2.10 (ensembles, report)",
        description="Run a seeded ensemble of time-domain passages in parallel, compare it with "
        "the frequency-domain prediction (same realisation and statistically) and write "
        "validation.json, report.md, report.html and PNG figures. Without SCENARIO: the "
        "acceptance case (one-axle vehicle, one_axle_uic60, linear contact, continuous and "
        "discrete support). With a discrete-support case (and the linearity study on discrete "
        "support) the report also gives the error of eq. 2.10's standing load against the "
        "moving periodic model (frequency domain only; validation.standing_speeds). Finished "
        "passages are kept under OUT/passages/ and reused when the command is run again (an "
        "interrupted run resumes).",
    )
    p.add_argument("scenario", nargs="?", default=None,
                   help="scenario TOML file or bundled name (default: the acceptance case "
                   "one_axle_uic60)")
    p.add_argument("--set", dest="overrides", action="append", default=[],
                   metavar="PATH=VALUE", help="override a scenario field (repeatable)")
    p.add_argument("-o", "--out", default=None, type=Path,
                   help="output directory (default: out/<scenario>-validate)")
    p.add_argument("--study", choices=("acceptance", "linearity", "numerics", "all"),
                   default="acceptance",
                   help="acceptance ensembles (default); the Hertz/linear linearity study with "
                   "its validity map; acceptance plus the numerical sensitivity study (time step, "
                   "element length, track length, end zones); or all of them in one report")
    p.add_argument("--support", choices=("both", "continuous", "discrete", "scenario"),
                   default=None, help="cases to run (default: both for the acceptance case, "
                   "the scenario's own support when SCENARIO is given); with --study linearity "
                   "the one support of the study (continuous, discrete or the scenario's; "
                   "discrete: against the moving periodic model)")
    p.add_argument("--passages", type=int_at_least(2), default=None,
                   help="passages of the main ensemble (default: sized for +-1.5 %% on sigma_Q)")
    p.add_argument("--discrete-passages", type=int_at_least(2), default=None,
                   help="passages of the discrete-support case (default: "
                   "validation.discrete_passages)")
    p.add_argument("--executor", choices=("process", "dask", "serial"), default="process",
                   help="process pool (default), Dask LocalCluster, or serial")
    p.add_argument("--workers", type=int_at_least(1), default=None,
                   help="number of workers (default: CPUs)")
    p.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="address of a running Dask scheduler (tcp://host:8786)")
    p.add_argument("--speeds", type=positive_float("m/s"), nargs="+", default=None,
                   help="linearity study speeds [m/s]")
    p.add_argument("--scales", type=positive_float(), nargs="+", default=None,
                   help="linearity study roughness amplitude factors [-]")
    p.add_argument("--no-flat", action="store_true", help="linearity study without wheel flat")
    p.add_argument("--fresh", action="store_true",
                   help="delete the passages of earlier runs in OUT/passages first")
    p.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    p.add_argument("--no-progress", action="store_true", help="no progress bars")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run the validation; exit code 0 on PASS (or nothing to judge), 1 on FAIL, 3 UNRESOLVED."""
    # imported here: every command's parser is built at each start (railmbs_cli.main)
    import frequency
    from railmbs_cli import tables
    from validation import pipeline
    from validation.report import verdict_line

    name = args.scenario or pipeline.ACCEPTANCE_SCENARIO
    sc = frequency.load_scenario(name, args.overrides)
    suffix = "linearity" if args.study == "linearity" else "validate"
    out = out_dir(args, sc.name, suffix)
    if args.fresh and (out / "passages").is_dir():
        shutil.rmtree(out / "passages")
    kw: dict[str, Any] = dict(kind=args.executor, workers=args.workers, scheduler=args.scheduler,
                              progress=not args.no_progress, figures=not args.no_figures,
                              scenario_path=name)
    if args.study == "linearity":
        if args.support == "both":
            print("railmbs validate: --support both: the linearity study runs on one support "
                  "(continuous, discrete or scenario)", file=sys.stderr)
            return EXIT_BAD_INPUT
        if args.support in ("continuous", "discrete"):
            sc = sc.model_copy(update={"track": sc.track.model_copy(
                update={"support": args.support})})
        s = pipeline.validate_linearity(sc, out, speeds=args.speeds, scales=args.scales,
                                        passages=args.passages, flat=not args.no_flat, **kw)
        d = s.to_dict()  # the tables read the JSON-ready form (validation.json's content)
        print(tables.linearity_lines(d))
        for line in _moving_lines(d) + _standing_lines(d):
            print(line)
        print(tables.wall_line(s.wall_s, out))
        return EXIT_OK
    support = args.support or ("both" if args.scenario is None else "scenario")
    s = pipeline.validate(sc, out, support=support, passages=args.passages,
                          discrete_passages=args.discrete_passages,
                          linearity=args.study == "all",
                          numerics=args.study in ("numerics", "all"), **kw)
    d = s.to_dict()  # the tables read the JSON-ready form (validation.json's content)
    print(tables.validate_tables(d))
    for line in _standing_lines(d):
        print(line)
    print(tables.wall_line(s.wall_s, out))
    _print_phases(d)
    acc = s.acceptance
    if acc is None:
        return EXIT_OK
    print(verdict_line(d))
    return {"PASS": EXIT_OK, "FAIL": EXIT_FAIL}.get(acc.verdict, EXIT_UNRESOLVED)


def _print_phases(s: dict[str, Any]) -> None:
    """The wall time by phase and, per case, the passages' time by phase (summed over workers)."""
    phases = s.get("phases_s", {})
    if phases:
        print("  phases: " + ", ".join(f"{k} {v:.1f} s" for k, v in phases.items()))
    for name, sp in s.get("passage_split_s", {}).items():
        if sp:
            n = sp["passages"]
            print(f"  {name} passages, summed over workers: {sp['total']:.1f} s = integration "
                  f"{sp['integration']:.1f} + static {sp['static']:.1f} + outside (plan, build, "
                  f"recording) {sp['outside']:.1f} s; per passage {sp['total'] / n:.2f} s "
                  f"({100 * sp['outside'] / max(sp['total'], 1e-12):.0f} % outside integration)")
