"""Passages per minute of ``railmbs validate``: local process pool against a Dask LocalCluster.

Runs the same short ensemble of time-domain passages (acceptance scenario, linear contact,
continuous support) through each executor into a fresh temporary store and prints passages per
minute, wall time and the mean wall time of one passage. The Dask run also shows the overhead of
starting a cluster; ``--scheduler ADDRESS`` measures a running cluster instead.

Usage::

    python benchmarks/bench_validation.py [--passages 8] [--workers 2] [--scheduler ADDRESS]
        [--set KEY=VALUE ...]

``--set`` takes scenario overrides as ``railmbs --set`` does; issue 16's "69 passages per minute"
was measured on the mesh of that time, ``--set simulation.elements_per_wavelength=10`` (the
default became 20 with issue 11), which gives the like-for-like figure of the start-up work.
"""
from __future__ import annotations

import argparse
import functools
import os
import tempfile
import time
from pathlib import Path

import numpy as np


def _bench(label, scenario, n, kind, workers, scheduler, tmp):
    from validation.ensemble import EnsembleStore, make_executor, run_ensemble
    from validation.passages import td_passage

    task = functools.partial(td_passage, scenario, contact="linear")
    store = EnsembleStore(Path(tmp) / label, {"bench": label})
    t0 = time.perf_counter()
    with make_executor(kind, workers, scheduler) as (ex, name):
        t_up = time.perf_counter() - t0
        run = run_ensemble(task, n, 0, store, executor=ex, progress=False)
    wall = time.perf_counter() - t0
    per = np.mean([r.info.get("wall_passage", np.nan) for r in run.records])
    print(f"{label:<22} {name:<18} {n:>4} passages  {wall:7.1f} s  "
          f"{60 * n / wall:6.1f} passages/min  (executor start {t_up:4.1f} s, "
          f"one passage {per:4.2f} s, failed {len(run.failed)}, load {os.getloadavg()[0]:.2f})")
    return 60 * n / wall


def main(argv=None) -> int:
    """Run the benchmark; returns 0."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--passages", type=int, default=8)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--scheduler", default=None, help="address of a running Dask scheduler")
    ap.add_argument("--set", dest="overrides", action="append", default=[],
                    metavar="KEY=VALUE", help="scenario override (repeatable)")
    ap.add_argument("--skip", nargs="*", default=[], choices=["serial", "process", "dask"],
                    help="executors not to run")
    args = ap.parse_args(argv)

    import frequency

    sc = frequency.load_scenario("one_axle_uic60", args.overrides)
    if args.overrides:
        print("overrides:", " ".join(args.overrides))
    with tempfile.TemporaryDirectory() as tmp:
        if "serial" not in args.skip:
            _bench("serial (1 process)", sc, max(2, args.passages // 4), "serial", 1, None, tmp)
        if "process" not in args.skip:
            _bench("process pool", sc, args.passages, "process", args.workers, None, tmp)
        if "dask" not in args.skip:
            _bench("dask LocalCluster", sc, args.passages, "dask", args.workers, None, tmp)
        if args.scheduler:
            _bench("dask scheduler", sc, args.passages, "dask", None, args.scheduler, tmp)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
