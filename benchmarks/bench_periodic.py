"""Benchmark: moving harmonic load on the discretely supported rail (frequency/periodic.py).

Prints, for the bundled one-axle track on discrete support, the wall time of
:func:`frequency.periodic.harmonics` per frequency and per sideband for several truncations N
(best of ``--repeat``), the number of wavenumber nodes, the size of the first sideband relative
to the carrier, the cost of the Floquet transfer-matrix check per frequency and of one Hill
determinant (wheel stability). Speed is reported, never asserted; the machine's load average is
printed with the figures.

Run: ``python benchmarks/bench_periodic.py [--repeat 3] [--nf 64] [--speed 40]``
"""
from __future__ import annotations

import argparse
import os
import time
from typing import Callable

import numpy as np

from frequency import load_scenario
from frequency import periodic as per


def _best(fn: Callable[[], object], repeat: int) -> float:
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def main() -> None:
    """Time the harmonics and print the cost per frequency and per sideband."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--nf", type=int, default=64, help="frequencies 10..1000 Hz")
    ap.add_argument("--speed", type=float, default=40.0, help="[m/s]")
    args = ap.parse_args()
    sc = load_scenario("one_axle_uic60", ['track.support="discrete"'])
    pt = per.periodic_track(sc.track)
    om = 2 * np.pi * np.geomspace(10.0, 1000.0, args.nf)
    v = args.speed
    print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores; v = {v} m/s, "
          f"{args.nf} frequencies 10..1000 Hz, d = {pt.spacing} m")
    print(f"{'N':>3} {'outputs':<12} {'nodes':>7} {'best [s]':>9} {'ms/freq':>8} "
          f"{'ms/freq/sideband':>16} {'|a1/a0| max':>11}")
    for N in (1, 3, 6):
        for outs in (("v1",), ("v1", "M1", "Q1", "v2", "Q2")):
            res: dict[str, per.MovingHarmonics] = {}

            def run(N: int = N, outs: tuple[str, ...] = outs) -> None:
                res["h"] = per.harmonics(pt, om, v, N, 0.0, outputs=outs, check=False)
            t = _best(run, args.repeat)
            h = res["h"]
            a = h.outputs["v1"]
            side = float(np.max(np.abs(a[:, N + 1]) / np.abs(a[:, N])))
            print(f"{N:>3} {'+'.join(outs) if len(outs) < 3 else 'all five':<12} {h.nodes:>7} "
                  f"{t:>9.3f} {1e3 * t / om.size:>8.2f} "
                  f"{1e3 * t / om.size / (2 * N + 1):>16.3f} {side:>11.2e}")
    om3 = om[:: max(1, om.size // 3)][:3]
    t = _best(lambda: per.harmonics_tm(pt, om3, v, 3), 1)
    print(f"Floquet transfer-matrix check (N = 3): {1e3 * t / om3.size:.0f} ms per frequency")
    nh = 2
    W = np.linspace(-100.0, 100.0, 8) - 1j

    def hill() -> None:
        per.hill_matrix(lambda x: per.harmonics(pt, x, v, 2 * nh, check=False).outputs["v1"],
                        lambda x: -1.0 / (600.0 * x**2), W, v, pt.spacing, nh, 1 / 1.4e9)
    t = _best(hill, 1)
    print(f"Hill matrix (nharm = {nh}, {2 * nh + 1} shifted frequencies, 600 kg wheel): "
          f"{1e3 * t / W.size:.0f} ms per determinant")


if __name__ == "__main__":
    main()
