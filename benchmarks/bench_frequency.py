"""Benchmark: full frequency-domain solve of the bundled scenarios at 2048 frequencies.

Prints, for continuous and discrete support (discrete: both ``track.discrete.method`` values,
the exact spectral bays and the paper's Ritz modes), the wall time of ``frequency.solve`` (best
of ``--repeat``), the CPU time of this process for the same run, the mode counts chosen by
``modes = auto`` (converged to 1 % up to 500 Hz; the exact method has none) and the sigma of the
wheel force, with the load average of the machine (timings on a loaded machine are slower; the
CPU time is less affected), on one core (BLAS threads set to 1 before numpy is imported,
unless the environment sets them). Speed is reported, never asserted.

Targets (issue 16, idle 2-core machine): discrete E 699 default <= 0.05 s, ten-wheel train
(``train_e699_wagons``) <= 0.3 s.

Measured (best of 5, load 0.8-1.0, before / after the second speed pass of issue 16 target 1, in
the same session): E 699 continuous 0.039 / 0.030 s, exact 0.064 / 0.054 s, Ritz 0.50 / 0.49 s;
one-axle 0.006 / 0.006, 0.011 / 0.010, 0.11 / 0.11 s; two-axle 0.019 / 0.018, 0.031 / 0.028,
0.42 / 0.41 s; ten-wheel train continuous 0.28 / 0.21 s, exact 0.47 / 0.28 s, Ritz 8.4 / 8.2 s.
Third pass (symmetric bay joins, the companion exponential by Horner's rule in X^2, the
block-Thomas pass fused with the elimination and fewer large fresh arrays, the chain operator
solved from the diagonal blocks at the wheels, the sleeper mode convergence cached per track),
best of 5, old / new alternated twice in one session, load 0.9-1.0: E 699 exact 0.053, 0.082 /
0.043, 0.046 s; ten-wheel train exact 0.267, 0.287 / 0.251, 0.264 s (continuous and Ritz
unchanged within the noise); the page faults on fresh arrays, a measurable part of these
solves on this VM, roughly halved (5400-8200 -> 1300-3100 per E 699 solve, with the heap state).

Run: ``python benchmarks/bench_frequency.py [--repeat 5] [--scenario NAME ...]``
"""
from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")  # one core: threaded BLAS only slows the small solves

import argparse  # noqa: E402
import time  # noqa: E402

from frequency import load_scenario, solve  # noqa: E402


def main() -> None:
    """Time the solve of each scenario and print the figures."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--scenario", nargs="*", default=["skoda_e699_r65_sb8", "one_axle_uic60",
                                                        "two_axle_uic60", "train_e699_wagons"])
    args = ap.parse_args()
    solve(load_scenario(args.scenario[0], ["frequency.count=16"]))  # imports, caches
    print(f"{'scenario':<22} {'support':<17} {'nf':>5} {'wheels':>6} {'rail N':>6} "
          f"{'sleeper n':>9} {'best [s]':>9} {'cpu [s]':>8} {'sigma_Q w1 [kN]':>15} "
          f"{'load 1 min':>10}")
    for name in args.scenario:
        for support, method in (("continuous", None), ("discrete", "exact"),
                                ("discrete", "ritz")):
            over = [f'track.support="{support}"', "frequency.count=2048",
                    "frequency.max_hz=500", "track.rail.tolerance=0.01"]
            if method:
                over.append(f'track.discrete.method="{method}"')
            sc = load_scenario(name, over)
            best, cpu = float("inf"), float("inf")
            for _ in range(args.repeat):
                t0, c0 = time.perf_counter(), time.process_time()
                res = solve(sc)
                best = min(best, time.perf_counter() - t0)
                cpu = min(cpu, time.process_time() - c0)
            label = support if method is None else f"{support} {method}"
            print(f"{name:<22} {label:<17} {res.f_hz.size:>5} {res.n_wheels:>6} "
                  f"{res.modes['rail']:>6} {res.modes['sleeper']:>9} {best:>9.3f} {cpu:>8.3f} "
                  f"{res.sigma('Q')[0] / 1e3:>15.3f} {os.getloadavg()[0]:>10.2f}", flush=True)


if __name__ == "__main__":
    main()
