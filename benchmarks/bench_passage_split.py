"""Wall time of one time-domain passage by phase: plan, build, static, integration, outputs.

Runs ``--passages`` passages of a scenario (default the acceptance case ``one_axle_uic60``,
linear contact, as ``railmbs validate`` runs them) in this process, after one warm-up passage
(imports), and prints per passage the wall seconds of each phase of
:func:`railmbs.simulate.simulate`: the plan (roughness profile and tables,
:func:`railmbs.plan.make_plan`), the model build (track matrices, static guess, Exudyn objects,
:func:`railmbs.model.build_model`), Exudyn's static solve, the time integration, and the
recording (:func:`railmbs.simulate._outputs` plus the passage record), the process CPU time of
the integration (steadier than wall time on a shared machine), with the load average (timings on
a loaded machine are slower; the shares are more telling). Reported, never asserted.

Run: ``python benchmarks/bench_passage_split.py [--passages 2] [--scenario NAME] [--steps N]
[--set KEY=VALUE ...]``
"""
from __future__ import annotations

import argparse
import importlib
import os
import time


def main(argv: list[str] | None = None) -> int:
    """Time the phases of each passage and print them; returns 0."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--passages", type=int, default=2)
    ap.add_argument("--scenario", default="one_axle_uic60")
    ap.add_argument("--contact", default="linear")
    ap.add_argument("--set", dest="overrides", action="append", default=[],
                    metavar="KEY=VALUE", help="scenario override (repeatable)")
    ap.add_argument("--steps", type=int, default=None,
                    help="integrate only this many steps (default: the whole passage)")
    args = ap.parse_args(argv)

    import frequency
    import railmbs.model as rmodel
    from railmbs.plan import make_plan

    sim = importlib.import_module("railmbs.simulate")
    sc = frequency.load_scenario(args.scenario, args.overrides)
    built: dict[str, float] = {}
    build = rmodel.build_model

    def timed_build(*a, **k):
        t0 = time.perf_counter()
        bm = build(*a, **k)
        built["build"] = time.perf_counter() - t0
        return bm

    rmodel.build_model = timed_build  # run_passage imports it from the module at call time
    print(f"{'seed':>4} {'plan':>7} {'build':>7} {'static':>7} {'integr.':>8} {'outputs':>8} "
          f"{'total':>8} {'outside %':>9} {'steps':>6} {'cpu int.':>8} {'load':>5}")
    try:
        for seed in range(-1, args.passages):
            t0 = time.perf_counter()
            plan = make_plan(sc, seed=max(seed, 0), contact=args.contact)
            t_plan = time.perf_counter() - t0
            t1 = time.perf_counter()
            run = sim.run_passage(sc, plan, n_steps=args.steps)
            t_run = time.perf_counter() - t1
            t2 = time.perf_counter()
            sim._outputs(plan, run)
            t_out = time.perf_counter() - t2
            if seed < 0:
                continue  # warm-up: imports and caches
            total = t_plan + t_run + t_out
            other = t_run - run["wall_dynamic"]
            print(f"{seed:>4} {t_plan:7.3f} {built['build']:7.3f} {run['wall_static']:7.3f} "
                  f"{run['wall_dynamic']:8.3f} {t_out:8.3f} {total:8.3f} "
                  f"{100 * (total - run['wall_dynamic']) / total:9.1f} {run['steps']:>6} "
                  f"{run.get('cpu_dynamic', float('nan')):8.3f} "
                  f"{os.getloadavg()[0]:5.1f}  (build+assemble+static+setup {other:.3f} s)",
                  flush=True)
    finally:
        rmodel.build_model = build
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
