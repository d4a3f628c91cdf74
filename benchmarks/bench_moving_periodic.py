"""Benchmark: the moving periodic model of the default scenario (frequency/moving_periodic.py).

The default scenario (``skoda_e699_r65_sb8``: 10-DOF E 699, four wheels) on discrete support,
the 2048 output frequencies of its ``[frequency]`` grid: the continuous part (period-averaged
PSDs of every quantity under every wheel) at the truncation N of the convergence rule, timed on
one core (BLAS threads set to 1 before numpy is imported), best of ``--repeat``; wall and CPU
time with the load average, the phases of one run (sleeper table, operators, Hill solution,
PSD), the truncation rule's own cost, and the lines. Writes
``summary.json`` (N, wavenumber quadrature, sleeper table, timings) to ``-o``. Speed is
reported, never asserted (goal: under 1 s on one idle core).

Run: ``python benchmarks/bench_moving_periodic.py [-o out/bench_moving_periodic] [--repeat 3]``
"""
from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import json  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

from frequency import load_scenario, model  # noqa: E402
from frequency import moving_periodic as mp  # noqa: E402
from frequency import periodic as per  # noqa: E402


def _phases(sy: mp.MovingSystem, roughness: object, f: np.ndarray, N: int) -> dict[str, float]:
    """Wall time of the continuous part's phases, one run: the steps of mp.sideband_transfers.

    ``sleeper_table`` the TransferTable, ``operators`` the centre-row operators
    (mp.hill_operator: sleeper transfers, lattice sum, kernels, products), ``hill_solve`` the
    Hill matrices, their solution and the outputs, ``psd`` the period averages.
    """
    om = 2 * np.pi * f
    t0 = time.perf_counter()
    extra, kn, table = mp.transfer_setup(sy, om, N, mp.OUTPUTS)
    t_table = time.perf_counter() - t0
    n = np.arange(-N, N + 1)
    p = sy.positions.size
    t_ops = t_hill = t_psd = 0.0
    for s0 in range(0, om.size, 256):  # the chunks of mp.sideband_transfers
        w = om[s0:s0 + 256]
        t1 = time.perf_counter()
        ops = mp.hill_operator(sy, w, N, extra, rows="centre", nodes=kn, table=table)
        t2 = time.perf_counter()
        H = mp.hill_matrix(sy, ops["v1"], w, N)
        rho = np.exp(-1j * (w[:, None] + n[None, :] * sy.passing)[:, :, None]
                     * sy.behind[None, None, :] / sy.speed)
        R = np.zeros((w.size, n.size * p, n.size), dtype=complex)
        for i in range(n.size):
            R[:, i * p:(i + 1) * p, i] = rho[:, i]
        u = mp.hill_outputs(sy, w, ops, np.linalg.solve(H, R), N, mp.OUTPUTS)
        t3 = time.perf_counter()
        mp.period_averaged_psd(sy, roughness, f[s0:s0 + 256], u, N)
        t4 = time.perf_counter()
        t_ops, t_hill, t_psd = t_ops + t2 - t1, t_hill + t3 - t2, t_psd + t4 - t3
    return {"sleeper_table": t_table, "operators": t_ops, "hill_solve": t_hill, "psd": t_psd}


def main() -> None:
    """Time the continuous part on 2048 frequencies and write summary.json."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("-o", "--out", default="out/bench_moving_periodic")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--scenario", default="skoda_e699_r65_sb8")
    args = ap.parse_args()
    sc = load_scenario(args.scenario, ['track.support="discrete"'])
    sy = mp.moving_system(sc)
    f = model.frequency_axis(sc)
    lo, hi = model.frequency_range(sc)
    t0 = time.perf_counter()
    N, change = mp.converged_nharm(sy, np.geomspace(max(lo, 1.0), hi, 12), 1e-3)
    t_rule = time.perf_counter() - t0
    best_wall, best_cpu = np.inf, np.inf
    res = None
    for _ in range(args.repeat):
        w0, c0 = time.perf_counter(), time.process_time()
        res = mp.continuous(sy, sc.roughness, f, N)
        best_wall = min(best_wall, time.perf_counter() - w0)
        best_cpu = min(best_cpu, time.process_time() - c0)
    load = os.getloadavg()
    assert res is not None
    phases = _phases(sy, sc.roughness, f, N)
    om_max = 2 * np.pi * float(f.max()) + N * sy.passing
    kap, _, kend = mp.wavenumber_nodes(sy, om_max, N)
    kc, K1 = per.wavenumber_scales(sy.track, om_max, sy.speed, N)
    table = mp.TransferTable(sy.track, om_max + kend * sy.speed)
    w0 = time.perf_counter()
    Nl, _ = mp.converged_nharm(sy, tol=1e-3, lines_upto=6, max_nharm=16)
    ln = mp.lines(sy, Nl)
    t_lines = time.perf_counter() - w0
    summary = {
        "scenario": args.scenario, "support": "discrete", "speed_ms": sy.speed,
        "wheels": int(sy.positions.size), "vehicle_dof": int(sy.vehicle.n_dof),
        "frequencies": int(f.size), "f_range_hz": [float(f.min()), float(f.max())],
        "nharm": int(N), "nharm_rule": "N raised until N+1 changes |u_Q|, |u_v1| at 12 check "
        "frequencies by < 1e-3 of their peak", "nharm_change": change,
        "hill_size": int((2 * N + 1) * sy.positions.size),
        "quadrature": {"wavenumber_nodes": int(kap.size), "gauss_order": 8,
                       "fine_panel_rad_m": mp.PANEL_PER_KC * kc, "fine_range_rad_m": K1,
                       "tail_panels_per_side": mp.TAIL_PANELS, "cutoff_rad_m": kend,
                       "sleeper_table_points": int(table.points),
                       "sleeper_table_step_rad_s": table.step,
                       "sleeper_table_error": table.error},
        "continuous_wall_s": best_wall, "continuous_cpu_s": best_cpu, "phases_s": phases,
        "truncation_rule_s": t_rule, "lines_nharm": int(Nl), "lines_s": t_lines,
        "lines_Q_N": ln.amplitudes("Q", 4).T.tolist(),
        "load_average": list(load), "cores": os.cpu_count(), "goal_s": 1.0,
    }
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "summary.json").write_text(json.dumps(summary, indent=2))
    print(f"load average {load[0]:.1f} {load[1]:.1f} {load[2]:.1f} on {os.cpu_count()} cores "
          f"(BLAS threads {os.environ['OPENBLAS_NUM_THREADS']})")
    print(f"{args.scenario} discrete, v = {sy.speed:.2f} m/s, {sy.positions.size} wheels, "
          f"{f.size} frequencies: N = {N} (Hill size {(2 * N + 1) * sy.positions.size}), "
          f"{kap.size} wavenumber nodes")
    print(f"continuous part: {best_wall:.2f} s wall, {best_cpu:.2f} s CPU (best of "
          f"{args.repeat}; goal 1 s); truncation rule {t_rule:.2f} s; lines (N = {Nl}) "
          f"{t_lines:.2f} s")
    print("phases (one run): " + ", ".join(f"{k} {v:.2f} s" for k, v in phases.items()))
    print(f"summary: {out / 'summary.json'}")


if __name__ == "__main__":
    main()
