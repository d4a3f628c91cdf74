"""``railmbs sweep``: parameter sweeps of the frequency-domain model or of time-domain runs."""
from __future__ import annotations

import argparse
import contextlib
import json
import sys
import time
from collections.abc import Iterator
from typing import Any

from railmbs_cli.common import Subparsers, add_scenario_args, int_at_least, out_dir


class ExecutorOptionError(ValueError):
    """An option that does not fit the others (``--scheduler`` without Dask, ...)."""


def add_parser(sub: Subparsers) -> None:
    """Register the ``sweep`` sub-command."""
    p = sub.add_parser(
        "sweep", help="parameter sweep of the frequency-domain model or of time-domain runs",
        description="Vary scenario keys ([sweep.parameters] in the file, or --param) and write "
        "the sigma of every quantity under every wheel per case: sweep.csv, sweep.nc, PNGs, "
        "summary.json (versions, warnings of every case). Each case runs the frequency-domain "
        "model (--run frf, default), time-domain passages (--run simulate) or the same passages "
        "with Hertz and linearised contact on the same profiles (--run linearity; "
        "sweep.passages per case, seeded from sweep.seed); time-domain cases are written to "
        "OUTDIR/points/ as they finish, and a rerun computes only the missing ones. The cases "
        "are solved one after the other (--executor serial, default), by a process pool "
        "(--executor process --workers N) or by Dask (--executor dask: a local cluster of N "
        "workers, or the running cluster at --scheduler ADDRESS); the files are the same "
        "whichever solves them.",
    )
    add_scenario_args(p, "sweep")
    p.add_argument("--param", action="append", default=[], metavar="PATH=VALUES",
                   help="swept key: path=v1,v2,... or path=start:stop:count (repeatable)")
    p.add_argument("--mode", choices=["grid", "zip"], default=None,
                   help="grid (all combinations, default) or zip")
    p.add_argument("--run", choices=("frf", "simulate", "linearity"), default=None,
                   help="what each case runs (default: sweep.run of the scenario, else frf): "
                   "frf (frequency domain), simulate (time-domain passages), linearity "
                   "(Hertz against linear contact)")
    p.add_argument("--passages", type=int_at_least(1), default=None, metavar="N",
                   help="time-domain passages per case (default: sweep.passages, else 1)")
    p.add_argument("--executor", choices=("serial", "process", "dask"), default=None,
                   help="who solves the cases: serial (default, in this process), process "
                   "(process pool) or dask (LocalCluster, or the cluster at --scheduler)")
    p.add_argument("--workers", type=int_at_least(1), default=None, metavar="N",
                   help="workers of the process pool or the local Dask cluster (default: CPUs; "
                   "unused by serial and --scheduler)")
    p.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="address of a running Dask scheduler (tcp://host:8786); Dask only "
                   "(implies --executor dask)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run the sweep and write its files."""
    from frequency.formatting import fmt_seconds, plural
    from frequency.scenario import (
        apply_overrides,
        read_toml,
        resolve_scenario_path,
        scenario_from_dict,
    )
    from frequency.sweep import parse_param, run_sweep, write_sweep
    from railmbs_cli.tables import sweep_table as console_table

    t0 = time.perf_counter()
    kind = executor_kind(args.executor, args.scheduler)
    path = resolve_scenario_path(args.scenario)
    overrides = list(args.overrides)
    if args.run is not None:
        overrides.append(f'sweep.run="{args.run}"')
    if args.passages is not None:
        overrides.append(f"sweep.passages={args.passages}")
    data = apply_overrides(read_toml(path), overrides)
    params = dict(parse_param(t) for t in args.param) or None
    run_kind = scenario_from_dict(data).sweep.run  # validated before any output folder
    if run_kind == "frf" and args.passages is not None:
        raise ExecutorOptionError(f"--passages {args.passages}: time-domain cases only (--run "
                                  "simulate or linearity); sweep.run is frf")
    out = out_dir(args, str(data.get("name", "scenario")), "sweep")
    td_note = ""
    with sweep_executor(kind, args.workers, args.scheduler) as executor:
        if run_kind == "frf":
            ds = run_sweep(data, params, args.mode, progress=True, source=str(path),
                           overrides=overrides, executor=executor)
        else:
            from validation.sweep import run_td_sweep

            td = run_td_sweep(data, out, params, args.mode, executor=executor, progress=True,
                              source=str(path), overrides=overrides,
                              executor_label=executor_label(kind, args.workers, args.scheduler))
            ds = td.dataset
            td_note = (f"{plural(len(td.computed), 'case')} computed, {len(td.reused)} reused "
                       f"from {out}/points/; ")
            for i, err in td.failed.items():
                print(f"railmbs sweep: warning: case {i} failed (NaN in the files; a rerun "
                      f"computes it again): {err}", file=sys.stderr)
    summary = json.loads(ds.attrs["summary_json"])
    for case in summary["cases"]:
        label = ", ".join(f"{k}={v!r}" for k, v in case["assignment"].items())
        for w in case.get("warnings", []):
            print(f"railmbs sweep: warning: case {case['case']} ({label}): {w}", file=sys.stderr)
    write_sweep(ds, out)
    print(console_table(ds))
    print(f"{td_note}wall time {fmt_seconds(time.perf_counter() - t0)}; written to {out}/")
    return 0


def executor_label(kind: str, workers: int | None, scheduler: str | None) -> str:
    """``serial``, ``process:N``, ``dask-local:N`` or ``dask:ADDRESS`` (``summary.json``)."""
    import os

    n = workers or os.cpu_count() or 1
    if scheduler:
        return f"dask:{scheduler}"
    return {"serial": "serial", "process": f"process:{n}", "dask": f"dask-local:{n}"}[kind]


def executor_kind(executor: str | None, scheduler: str | None) -> str:
    """The executor kind of ``--executor`` and ``--scheduler``: serial unless told otherwise.

    Raises
    ------
    ExecutorOptionError
        ``--scheduler`` with ``--executor serial`` or ``process``.
    """
    if scheduler is not None:
        if executor not in (None, "dask"):
            raise ExecutorOptionError(f"--scheduler {scheduler}: Dask only, not with "
                                      f"--executor {executor} (use --executor dask)")
        return "dask"
    return executor or "serial"


@contextlib.contextmanager
def sweep_executor(kind: str, workers: int | None, scheduler: str | None) -> Iterator[Any]:
    """The executor of the sweep's cases, as a context manager.

    ``None`` for serial (today's in-process loop, numbers unchanged), else the executor of
    :func:`validation.ensemble.make_executor` (process pool with spawn and one BLAS thread per
    worker, Dask LocalCluster, or a client of the scheduler at ``scheduler``). The CLI builds
    it: ``frequency`` never imports ``validation``.

    Parameters
    ----------
    kind : {"serial", "process", "dask"}
        From :func:`executor_kind`.
    workers : int, optional
        Workers of the pool or local cluster (default: the number of CPUs).
    scheduler : str, optional
        Address of a running Dask scheduler.
    """
    if kind == "serial":
        yield None
        return
    from validation.ensemble import make_executor

    with make_executor(kind, workers, scheduler) as (executor, _label):
        yield executor
