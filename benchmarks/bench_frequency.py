"""Benchmark: full frequency-domain solve of the bundled scenarios at 2048 frequencies.

Prints, for continuous and discrete support, the wall time of ``frequency.solve`` (best of
``--repeat``), the mode counts chosen by ``modes = auto`` (converged to 1 % up to 500 Hz) and the
sigma of the wheel force. Speed is reported, never asserted.

Run: ``python benchmarks/bench_frequency.py [--repeat 5] [--scenario NAME ...]``
"""
from __future__ import annotations

import argparse
import time

from frequency import load_scenario, solve


def main() -> None:
    """Time the solve of each scenario and print the figures."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--scenario", nargs="*", default=["skoda_e699_r65_sb8", "one_axle_uic60",
                                                        "two_axle_uic60", "train_e699_wagons"])
    args = ap.parse_args()
    print(f"{'scenario':<22} {'support':<11} {'nf':>5} {'wheels':>6} {'rail N':>6} "
          f"{'sleeper n':>9} {'best [s]':>9} {'sigma_Q w1 [kN]':>15}")
    for name in args.scenario:
        for support in ("continuous", "discrete"):
            sc = load_scenario(name, [f'track.support="{support}"', "frequency.count=2048",
                                      "frequency.max_hz=500", "track.rail.tolerance=0.01"])
            best = float("inf")
            for _ in range(args.repeat):
                t0 = time.perf_counter()
                res = solve(sc)
                best = min(best, time.perf_counter() - t0)
            print(f"{name:<22} {support:<11} {res.f_hz.size:>5} {res.n_wheels:>6} "
                  f"{res.modes['rail']:>6} {res.modes['sleeper']:>9} {best:>9.3f} "
                  f"{res.sigma('Q')[0] / 1e3:>15.3f}")


if __name__ == "__main__":
    main()
