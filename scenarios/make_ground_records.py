"""Synthesise the bundled sample records of ``railmbs ground-frf`` from the half-space model.

``python scenarios/make_ground_records.py`` (or ``python -m railmbs_scenarios.make_ground_records``
after an install) rewrites ``ground_near_8m.csv`` and ``ground_far_24m.csv`` beside this file: the
vertical surface acceleration at 8 m and 24 m from one vertical point load on a homogeneous
viscoelastic half-space (:func:`frequency.ground.halfspace.surface_green`; Lamb 1904), driven by a
seeded band-limited random force, with independent white noise on both channels. The true soil
values are written in each file's ``#`` header, so that ``railmbs ground-frf`` on them can be
checked against what went in.

The receptance is evaluated on a 0.5 Hz grid; its Rayleigh-wave phase ``exp(-i w r / c_R)`` is
taken out before a cubic spline to the FFT bins and put back after it (the remaining envelope
varies slowly with frequency).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
from scipy.interpolate import CubicSpline

#: the true soil of the samples (the bundled default scenario's [ground] soil)
SHEAR_WAVE_SPEED = 180.0  # m/s
POISSON_RATIO = 0.33  # -
DENSITY = 1850.0  # kg/m^3
DAMPING_RATIO = 0.03  # -, mu* = mu (1 + 2 i zeta)
DISTANCES = (8.0, 24.0)  # m
FS = 400.0  # Hz
DURATION = 40.0  # s
BAND = (2.0, 160.0)  # Hz, band of the random force
NOISE = 0.01  # std of the white noise on each channel / std of the near record [-]
SEED = 20261218
FILES = ("ground_near_8m.csv", "ground_far_24m.csv")


def synthesise() -> tuple[np.ndarray, list[np.ndarray], float]:
    """Time [s], the two acceleration records [m/s^2] and the half-space c_R [m/s]."""
    from frequency.ground.halfspace import Soil, surface_green

    soil = Soil(SHEAR_WAVE_SPEED, DENSITY, poisson_ratio=POISSON_RATIO,
                shear_damping=DAMPING_RATIO, compression_damping=DAMPING_RATIO)
    c_r = soil.rayleigh_speed
    f_grid = np.arange(BAND[0] - 1.0, BAND[1] + 2.0, 0.5)
    green = surface_green(soil, f_grid, list(DISTANCES))  # (nf, 2) [m/N]
    rng = np.random.default_rng(np.random.SeedSequence(SEED))
    n = int(round(FS * DURATION))
    f = np.fft.rfftfreq(n, 1.0 / FS)
    inband = (f >= BAND[0]) & (f <= BAND[1])
    force = np.zeros(f.size, dtype=complex)  # spectrum of the random force [N]
    force[inband] = 1e4 * (rng.normal(size=inband.sum()) + 1j * rng.normal(size=inband.sum()))
    records = []
    for j, r in enumerate(DISTANCES):
        env = green[:, j] * np.exp(2j * np.pi * f_grid * r / c_r)
        re, im = CubicSpline(f_grid, env.real), CubicSpline(f_grid, env.imag)
        g = np.zeros(f.size, dtype=complex)
        fi = f[inband]
        g[inband] = (re(fi) + 1j * im(fi)) * np.exp(-2j * np.pi * fi * r / c_r)
        records.append(np.fft.irfft(force * g * (2j * np.pi * f) ** 2, n))
    scale = NOISE * records[0].std()
    records = [x + rng.normal(size=n) * scale for x in records]
    return np.arange(n) / FS, records, c_r


def write(folder: Path | None = None) -> list[Path]:
    """Write the two CSV files (``time``, ``acceleration``) with the true soil in the header."""
    out = Path(folder) if folder is not None else Path(__file__).parent
    t, records, c_r = synthesise()
    paths = []
    for name, r, x in zip(FILES, DISTANCES, records):
        header = (
            f"# railmbs ground-frf sample record: vertical surface acceleration [m/s^2] at "
            f"r = {r:g} m from a vertical point load\n"
            f"# synthesised by make_ground_records.py from frequency.ground.halfspace."
            f"surface_green (homogeneous half-space, Lamb 1904)\n"
            f"# true soil: shear_wave_speed = {SHEAR_WAVE_SPEED:g} m/s, poisson_ratio = "
            f"{POISSON_RATIO:g}, density = {DENSITY:g} kg/m^3, damping_ratio = "
            f"{DAMPING_RATIO:g}, rayleigh_speed = {c_r:.2f} m/s\n"
            f"# fs = {FS:g} Hz, {DURATION:g} s, force band {BAND[0]:g}-{BAND[1]:g} Hz, "
            f"white noise {100 * NOISE:g} % of the near record's rms, seed {SEED}\n"
            "time,acceleration\n")
        body = "\n".join(f"{ti:.4f},{xi:.5e}" for ti, xi in zip(t, x))
        p = out / name
        p.write_text(header + body + "\n")
        paths.append(p)
    return paths


if __name__ == "__main__":  # pragma: no cover
    for path in write():
        print(f"written {path}")
