"""``railmbs validate``: time-domain ensembles against eq. 2.10, and the linearity study."""
from __future__ import annotations

import argparse
import importlib
import shutil
from collections.abc import Callable
from pathlib import Path
from typing import Any

from railmbs_cli.common import Subparsers, int_at_least, out_dir, positive_float


def add_parser(sub: Subparsers) -> None:
    """Register the ``validate`` sub-command."""
    p = sub.add_parser(
        "validate", help="validate the time-domain model against eq. 2.10 (ensembles, report)",
        description="Run a seeded ensemble of time-domain passages in parallel, compare it with "
        "the frequency-domain prediction (same realisation and statistically) and write "
        "validation.json, report.md, report.html and PNG figures. Without SCENARIO: the "
        "acceptance case (one-axle vehicle, one_axle_uic60, linear contact, continuous and "
        "discrete support). Finished passages are kept under OUT/passages/ and reused when the "
        "command is run again (an interrupted run resumes).",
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
                   "the scenario's own support when SCENARIO is given)")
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
    p.add_argument("--passage-function", default=None, metavar="MODULE:FUNCTION",
                   help=argparse.SUPPRESS)
    p.set_defaults(func=run)


def _passage_fn(spec: str | None) -> Callable[..., Any]:
    from validation.passages import td_passage

    if not spec:
        return td_passage
    mod, _, name = spec.partition(":")
    return getattr(importlib.import_module(mod), name)


def run(args: argparse.Namespace) -> int:
    """Run the validation; exit code 0 on PASS (or nothing to judge), 1 on FAIL, 3 UNRESOLVED."""
    import frequency
    from validation import pipeline

    name = args.scenario or pipeline.ACCEPTANCE_SCENARIO
    sc = frequency.load_scenario(name, args.overrides)
    suffix = "linearity" if args.study == "linearity" else "validate"
    out = out_dir(args, sc.name, suffix)
    if args.fresh and (out / "passages").is_dir():
        shutil.rmtree(out / "passages")
    kw = dict(kind=args.executor, workers=args.workers, scheduler=args.scheduler,
              passage_fn=_passage_fn(args.passage_function), progress=not args.no_progress,
              figures=not args.no_figures, scenario_path=name)
    if args.study == "linearity":
        s = pipeline.validate_linearity(sc, out, speeds=args.speeds, scales=args.scales,
                                        passages=args.passages, flat=not args.no_flat, **kw)
        lin = s["linearity"]
        print(f"linearity study: {len(lin['speeds'])} speeds x {len(lin['scales'])} factors, "
              f"{lin['passages']} paired passages each, {s['wall_s']:.0f} s")
        for i, v in enumerate(lin["speeds"]):
            ok = [f"x{x:g}" for x, good in zip(lin["scales"], lin["valid"][i]) if good]
            print(f"  {v:g} m/s: linear within {100 * lin['tolerance']:g} % for "
                  f"{', '.join(ok) or 'none'}")
        print(f"written to {out}/")
        return 0
    support = args.support or ("both" if args.scenario is None else "scenario")
    s = pipeline.validate(sc, out, support=support, passages=args.passages,
                          discrete_passages=args.discrete_passages,
                          linearity=args.study == "all",
                          numerics=args.study in ("numerics", "all"), **kw)
    for cname, c in s["cases"].items():
        print(f"{cname} support ({c['reference']} load reference), {c['passages']} passages, "
              f"{c['record_total_s']:.4g} s of record:")
        lvl = f"{100 * next(iter(c['quantities'].values()))['ci_level']:.3g}% CI"
        print(f"  {'qty':<4} {'sigma_FD':>11} {'sigma_TD':>11} {lvl:>23} {'ratio':>7} "
              f"{'rms diff':>8} {'PSD in':>7}  status")
        for n, q in c["quantities"].items():
            print(f"  {n:<4} {q['sigma_fd']:11.4g} {q['sigma_td']:11.4g} "
                  f"{q['ci_low']:11.4g}-{q['ci_high']:<11.4g} {q['ratio']:7.4f} "
                  f"{100 * q['rms_difference']:7.2f}% {100 * q['psd_fraction_in_band']:6.0f}%  "
                  f"{q['status']}")
        if "load_motion_effect" in c:
            print(f"  load-motion effect on sigma_Q: {100 * c['load_motion_effect']['Q']:+.2f} %")
        if "sleeper_passing" in c:
            sp = c["sleeper_passing"]
            print(f"  sleeper passing {sp['f_pass_hz']:.4g} Hz: share of var(Q) "
                  f"{100 * sp['quantities']['Q']['share']:.2f} %")
    for label, v in s.get("numerics", {}).get("variants", {}).items():
        if "quantities" in v:
            q = v["quantities"]["Q"]
            print(f"  numerics {label:<20} rms diff Q {100 * q['rms_difference']:.2f} %, "
                  f"sigma ratio {q['sigma_ratio']:.4f}")
    acc = s["acceptance"]
    print(f"wall time {s['wall_s']:.0f} s; written to {out}/")
    _print_phases(s)
    if acc.get("evaluated"):
        what = "acceptance" if acc.get("acceptance_case", True) else "acceptance rule"
        extra = ""
        if acc["failed"]:
            extra += " failed: " + ", ".join(acc["failed"])
        if acc["unresolved"]:
            extra += " unresolved: " + ", ".join(
                f"{k} (~{acc['resolve_passages'].get(k)} passages)" for k in acc["unresolved"])
        print(f"{what}: {acc['verdict']}{extra}")
        return {"PASS": 0, "FAIL": 1}.get(acc["verdict"], 3)
    return 0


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
