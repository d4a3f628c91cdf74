"""Benchmark: half-space Green's function at 64 frequencies x 10 distances (target < 2 s).

Run ``python benchmarks/bench_ground.py``; prints the wall time of
:func:`frequency.ground.halfspace.surface_green` (best of 3) and of building a
:class:`~frequency.ground.halfspace.GreenInterpolator` for the same range. With ``--layered``
it also times the layered-soil ground prediction of the default scenario (sandy loam 3.5 m over
gravel sand, the docs/ground.md example) over its ground band 1-250 Hz: wall and CPU time of
:func:`frequency.ground.track_to_ground.predict`, best of ``--repeat``, with the load average
(the machine may be shared).
"""
from __future__ import annotations

import argparse
import os
import time

import numpy as np

from frequency.ground.halfspace import GreenInterpolator, Soil, surface_green


def main() -> None:
    """Time the Green's function for a sandy-loam half-space, 1-200 Hz, 2-60 m."""
    soil = Soil(shear_wave_speed=150.0, density=1800.0, poisson_ratio=1 / 3,
                shear_damping=0.03, compression_damping=0.03)
    f = np.linspace(1.0, 200.0, 64)
    r = np.linspace(2.0, 60.0, 10)
    best = np.inf
    for _ in range(3):
        t0 = time.perf_counter()
        surface_green(soil, f, r)
        best = min(best, time.perf_counter() - t0)
    print(f"surface_green: 64 frequencies x 10 distances in {best:.3f} s (target < 2 s)")
    t0 = time.perf_counter()
    GreenInterpolator(soil, a0_max=2 * np.pi * f.max() * r.max() / soil.shear_wave_speed)
    print(f"GreenInterpolator up to a0 = {2 * np.pi * 200 * 60 / 150:.0f}: "
          f"{time.perf_counter() - t0:.3f} s")


LAYER = ("ground.layers=[{thickness=3.5, shear_wave_speed=180.0, poisson_ratio=0.33, "
         "density=1850.0, shear_damping=0.03, compression_damping=0.03}]")


def layered(repeat: int) -> None:
    """Time the layered-soil prediction of the default scenario over its ground band."""
    from frequency import load_scenario, solve
    from frequency.ground.track_to_ground import predict

    sc = load_scenario("scenarios/skoda_e699_r65_sb8.toml",
                       [LAYER, "ground.shear_wave_speed=300", "ground.density=2000"])
    res = solve(sc)
    wall, cpu = np.inf, np.inf
    for _ in range(repeat):
        load = os.getloadavg()[0]
        t0, c0 = time.perf_counter(), time.process_time()
        pred = predict(res, sc.ground, sc.track.sleeper.length)
        wall = min(wall, time.perf_counter() - t0)
        cpu = min(cpu, time.process_time() - c0)
        print(f"  layered predict: {time.perf_counter() - t0:.2f} s wall (load {load:.1f})")
    v = pred.rms()["velocity"]
    print(f"layered prediction, {pred.f_hz.size} frequencies {pred.f_hz[0]:g}-{pred.f_hz[-1]:g} "
          f"Hz: best {wall:.2f} s wall, {cpu:.2f} s CPU; v_rms = "
          + ", ".join(f"{x * 1e3:.4f}" for x in v) + " mm/s at "
          + ", ".join(f"{d:g}" for d in pred.distances) + " m; table error estimate "
          f"{pred.info.get('layered_table_error_estimate', float('nan')):.1e}")


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--layered", action="store_true", help="also time the layered prediction")
    ap.add_argument("--repeat", type=int, default=3, help="repetitions of the layered timing")
    args = ap.parse_args()
    main()
    if args.layered:
        layered(args.repeat)
