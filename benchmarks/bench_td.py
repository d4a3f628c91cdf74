"""Benchmark of the time-domain Exudyn model (issue 3, item 8).

Prints, for each case, the number of ODE2 coordinates (DOF), steps, simulated seconds per wall
second with the moving non-linear Hertz contact, and the same mesh with the contact replaced by
fixed wheel springs (Exudyn's floor for that mesh), plus Newton iterations and Jacobian updates per
step:

(a) the one-axle vehicle of ``scenarios/one_axle_uic60.toml`` on 20 m and 30 m of discretely
    supported track (UIC60, rigid monoblock sleepers),
(b) the 10-DOF vehicle (four axles, two bogies) of the default scenario on 60 m (R65, SB8 Ritz
    sleepers with n + 1 = 4 generalised coordinates each),

all with h = 1e-4 s, non-linear Hertz contact, ``support = "discrete"``, default numerical
settings otherwise (mesh: 20 elements per bending wavelength at f_max, 0.1 m here;
``--element-length 0.2`` gives the mesh of the default before issue 11 for comparison).
``--profile`` adds a cProfile of case (b) (where the wall time goes: Exudyn's solver vs the
Python user functions).

Model and floor are run interleaved (same machine load), best of ``--repeat``; the rates are
given per wall second and per process CPU second (steadier on a shared machine), with the load
average.

Run: ``python benchmarks/bench_td.py [--profile] [--repeat 2] [--cases b]``.
"""
from __future__ import annotations

import argparse
import copy
import cProfile
import io
import os
import pstats
import sys

from frequency.scenario import bundled_dir, default_scenario_path, read_toml, scenario_from_dict

def case(vehicle: str, length: float, element_length: float | None = None):
    """Scenario of a benchmark case: discrete support, track of ``length`` [m].

    ``element_length`` [m] replaces the default mesh rule (e.g. 0.2 m, the default before
    issue 11, to measure the cost of the new default).
    """
    if vehicle == "one_axle":
        d = copy.deepcopy(read_toml(bundled_dir() / "one_axle_uic60.toml"))
        l_veh = 0.0
    else:
        d = copy.deepcopy(read_toml(default_scenario_path()))
        l_veh = d["vehicle"]["bogie_base"] + d["vehicle"]["axle_base"]
    d["track"]["support"] = "discrete"
    ez, margin, settle = 3.0, 2.0, 2.0
    run = length - 2 * (ez + margin) - l_veh
    d["simulation"] = {
        "time_step": 1e-4, "contact": "hertz", "track_length": length, "end_zone_length": ez,
        "end_margin": margin, "settle_length": settle, "evaluation_length": run - settle,
    }
    if element_length is not None:
        d["simulation"]["element_length"] = float(element_length)
    return scenario_from_dict(d, source=f"bench {vehicle} {length} m")


def _run(sc, plan, floor: bool) -> dict:
    from railmbs.simulate import run_passage

    r = run_passage(sc, plan, floor=floor, record=False)
    bm = r["model"]
    return {
        "dof": bm.n_coords, "steps": r["steps"], "wall": r["wall_dynamic"],
        "cpu": r.get("cpu_dynamic", float("nan")),
        "its": r["newton_iterations"] / r["steps"],
        "jac": (bm.contact.calls_jac / r["steps"]) if bm.contact else 0.0,
    }


def measure(sc, repeat: int) -> tuple[dict, dict, float]:
    """Model and floor, interleaved, ``repeat`` times each (no output recording).

    Returns the best (smallest wall and, separately, smallest CPU time) of the model and of the
    floor, and the simulated time [s]. Interleaving puts both under the same machine load.
    """
    from railmbs.plan import make_plan

    plan = make_plan(sc)
    best: dict[bool, dict] = {}
    for _ in range(repeat):
        for floor in (False, True):
            r = _run(sc, plan, floor)
            b = best.setdefault(floor, dict(r))
            b["wall"] = min(b["wall"], r["wall"])
            b["cpu"] = min(b["cpu"], r["cpu"])
    for b in best.values():
        b["le"] = plan.le
    return best[False], best[True], plan.end_time


def main(argv=None) -> int:
    """Run the benchmark cases and print the table."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--profile", action="store_true", help="cProfile case (b)")
    ap.add_argument("--repeat", type=int, default=2, help="runs per case (best is kept)")
    ap.add_argument("--element-length", type=float, default=None,
                    help="rail element length [m] instead of the default mesh rule")
    ap.add_argument("--cases", default="a20,a30,b",
                    help="comma-separated subset of a20, a30, b (default: all)")
    args = ap.parse_args(argv)
    cases = [("a20", "(a) one-axle, 20 m", "one_axle", 20.0),
             ("a30", "(a) one-axle, 30 m", "one_axle", 30.0),
             ("b", "(b) 10-DOF, 60 m", "four_axle_bogie", 60.0)]
    chosen = set(args.cases.split(","))
    print(f"simulated s per wall s (wall) and per process CPU s (cpu), best of {args.repeat}, "
          f"model and floor interleaved; load average {os.getloadavg()[0]:.1f}")
    print(f"{'case':20s} {'l_e m':>6s} {'DOF':>5s} {'steps':>6s} {'sim s':>6s} "
          f"{'wall':>6s} {'cpu':>6s} {'floor w':>7s} {'floor c':>7s} {'ratio w':>7s} "
          f"{'ratio c':>7s} {'Newton/st':>9s} {'Jac/st':>6s} {'load':>5s}")
    for key, label, veh, L in cases:
        if key not in chosen:
            continue
        sc = case(veh, L, args.element_length)
        c, f, sim = measure(sc, args.repeat)
        rw, rc, fw, fc = sim / c["wall"], sim / c["cpu"], sim / f["wall"], sim / f["cpu"]
        print(f"{label:20s} {c['le']:6.3f} {c['dof']:5d} {c['steps']:6d} {sim:6.3f} "
              f"{rw:6.3f} {rc:6.3f} {fw:7.3f} {fc:7.3f} {rw / fw:7.2f} {rc / fc:7.2f} "
              f"{c['its']:9.2f} {c['jac']:6.3f} {os.getloadavg()[0]:5.1f}")
        sys.stdout.flush()
    print("issue 16 target 2: case (b) >= 1.0 simulated s per wall s")
    if args.profile:
        from railmbs.plan import make_plan
        from railmbs.simulate import run_passage

        sc = case("four_axle_bogie", 60.0, args.element_length)
        plan = make_plan(sc)
        pr = cProfile.Profile()
        pr.enable()
        run_passage(sc, plan, record=True)
        pr.disable()
        s = io.StringIO()
        pstats.Stats(pr, stream=s).sort_stats("tottime").print_stats(10)
        print(s.getvalue())
    return 0


if __name__ == "__main__":
    sys.exit(main())
