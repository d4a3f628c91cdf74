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

Run: ``python benchmarks/bench_td.py [--profile] [--repeat 2]``.
"""
from __future__ import annotations

import argparse
import copy
import cProfile
import io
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


def measure(sc, floor: bool, repeat: int) -> dict:
    """Best of ``repeat`` runs of the passage (no output recording); returns figures."""
    from railmbs.plan import make_plan
    from railmbs.simulate import run_passage

    plan = make_plan(sc)
    best = None
    for _ in range(repeat):
        r = run_passage(sc, plan, floor=floor, record=False)
        if best is None or r["wall_dynamic"] < best["wall_dynamic"]:
            best = r
    bm = best["model"]
    return {
        "dof": bm.n_coords, "steps": best["steps"], "sim": plan.end_time, "le": plan.le,
        "rate": plan.end_time / best["wall_dynamic"], "wall": best["wall_dynamic"],
        "its": best["newton_iterations"] / best["steps"],
        "jac": (bm.contact.calls_jac / best["steps"]) if bm.contact else 0.0,
    }


def main(argv=None) -> int:
    """Run the benchmark cases and print the table."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--profile", action="store_true", help="cProfile case (b)")
    ap.add_argument("--repeat", type=int, default=2, help="runs per case (best is kept)")
    ap.add_argument("--element-length", type=float, default=None,
                    help="rail element length [m] instead of the default mesh rule")
    args = ap.parse_args(argv)
    cases = [("(a) one-axle, 20 m", "one_axle", 20.0), ("(a) one-axle, 30 m", "one_axle", 30.0),
             ("(b) 10-DOF, 60 m", "four_axle_bogie", 60.0)]
    print(f"{'case':22s} {'l_e m':>6s} {'DOF':>5s} {'steps':>6s} {'sim s':>6s} "
          f"{'sim s/wall s':>12s} "
          f"{'floor':>7s} {'ratio':>6s} {'Newton/step':>11s} {'Jac/step':>8s}")
    for label, veh, L in cases:
        sc = case(veh, L, args.element_length)
        c = measure(sc, False, args.repeat)
        f = measure(sc, True, args.repeat)
        print(f"{label:22s} {c['le']:6.3f} {c['dof']:5d} {c['steps']:6d} {c['sim']:6.3f} "
              f"{c['rate']:12.3f} "
              f"{f['rate']:7.3f} {c['rate'] / f['rate']:6.2f} {c['its']:11.2f} {c['jac']:8.3f}")
        sys.stdout.flush()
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
