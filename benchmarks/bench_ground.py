"""Benchmark: half-space Green's function at 64 frequencies x 10 distances (target < 2 s).

Run ``python benchmarks/bench_ground.py``; prints the wall time of
:func:`frequency.ground.halfspace.surface_green` (best of 3) and of building a
:class:`~frequency.ground.halfspace.GreenInterpolator` for the same range. With ``--layered``
it also times the layered-soil ground prediction of the default scenario (sandy loam 3.5 m over
gravel sand, the docs/ground.md example) over its ground band 1-250 Hz: wall and CPU time of
:func:`frequency.ground.track_to_ground.predict`, best of ``--repeat``, with the load average
(the machine may be shared). With ``--moving`` it times the moving-load prediction of the default
scenario (:func:`frequency.ground.moving_prediction.predict_moving`: quasi-static, dynamic and
total levels, critical speed) and prints its levels and the quasi-static amplification sweep.

Measured (issue 19, docs/ground.md): ``--layered`` 8.0 s CPU (11.6 s wall, load 0.2) before,
4.8-5.7 s CPU after (10-12 s wall at load 6-9); v_rms 3.5149, 1.6812, 1.0916 mm/s and the
table error estimate 9.3e-7 unchanged. ``--moving`` 9.4 s CPU (load 8.4).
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


def moving() -> None:
    """Time the moving-load prediction of the default scenario; print levels and the sweep."""
    from frequency import load_scenario, solve
    from frequency.ground import moving as mv
    from frequency.ground.moving_prediction import predict_moving
    from frequency.ground.track_to_ground import soil_from_section

    sc = load_scenario("scenarios/skoda_e699_r65_sb8.toml", [])
    res = solve(sc)
    load = os.getloadavg()[0]
    t0, c0 = time.perf_counter(), time.process_time()
    m = predict_moving(res, sc.ground, sc.track)
    print(f"moving-load prediction: {time.perf_counter() - t0:.2f} s wall, "
          f"{time.process_time() - c0:.2f} s CPU (load {load:.1f})")
    cr = m.critical
    print(f"critical speed {cr['speed_m_s']:.4g} m/s (c_R {cr['rayleigh_speed_m_s']:.4g} m/s, "
          f"k {cr['wavenumber_rad_m']:.3g} rad/m, {cr['frequency_hz']:.3g} Hz); train "
          f"{m.speed:.4g} m/s = {m.speed / cr['speed_m_s']:.3f} of it")
    for j, d in enumerate(m.distances):
        print(f"  {d:5g} m: " + "; ".join(
            f"{p} v_rms {m.v_rms[p][j] * 1e3:.4g} KB_eff {m.kb_eff[p][j] * 1e3:.4g} "
            f"KB_Fmax {m.kb_f_max[p][j] * 1e3:.4g} mm/s" for p in m.v_rms))
    speeds = np.array([0.5, 0.75, 0.9, 0.95]) * cr["speed_m_s"]
    t0 = time.perf_counter()
    amp = mv.quasi_static_amplification(mv.smeared_track(sc.track), soil_from_section(sc.ground),
                                        speeds)
    print("quasi-static amplification of the rail deflection: " + ", ".join(
        f"{a:.3f} at {s:.4g} m/s" for a, s in zip(amp, speeds))
        + f" ({time.perf_counter() - t0:.1f} s)")


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--layered", action="store_true", help="also time the layered prediction")
    ap.add_argument("--repeat", type=int, default=3, help="repetitions of the layered timing")
    ap.add_argument("--moving", action="store_true", help="also time the moving-load prediction")
    args = ap.parse_args()
    main()
    if args.layered:
        layered(args.repeat)
    if args.moving:
        moving()
