"""Shared pieces of the time-periodic filter tests: a small moving periodic prediction, a sinusoid.

Used by ``test_validation_periodic.py`` and ``test_validation_band_limit.py``.
"""
from __future__ import annotations

import numpy as np

from frequency import moving_periodic as mp
from frequency.roughness import temporal_psd
from validation import periodic
from validation.prediction import FDPrediction


def small_prediction(sc, names, grid):
    """The moving periodic model of ``sc`` on a 4 s FFT grid (dt 1/2000 s) to 300 Hz.

    ``grid``: transfer frequencies of :func:`validation.periodic.build_periodic`.
    """
    dt, n_fft = 1.0 / 2000, 8192
    df = 1.0 / (n_fft * dt)
    f = df * np.arange(1, int(300.0 / df) + 1)  # the FFT grid to 300 Hz
    base = FDPrediction(dt=dt, n_fft=n_fft, f_hz=f, speed=sc.speed_ms,
                        wheel_positions=np.zeros(1), frf={},
                        roughness_psd=temporal_psd(sc.roughness, f, sc.speed_ms),
                        sigma_eq210={}, scenario=sc)
    return periodic.build_periodic(base, sc, list(names), grid=grid)


def sinusoid_through_filter(pred, f0, names, amplitude=1e-4, n=6000):
    """A sinusoid at ``f0`` [Hz] ramped in over 0.3 s, through the filter and the Hill solve.

    Returns ``t`` (n,) [s], the filter's output ``y`` (name -> (n, 1)), the Hill steady state's
    harmonics ``X`` of :func:`frequency.moving_periodic.sideband_response` at f0 and the
    harmonic orders ``n`` = -N..N.
    """
    t = pred.dt * np.arange(n)
    r = (amplitude * np.sin(2 * np.pi * f0 * t) * np.clip(t / 0.3, 0, 1))[:, None]
    y = pred.predict(r, periodic.KIND, list(names))
    X = mp.sideband_response(pred.system, np.array([2 * np.pi * f0]), pred.nharm, tuple(names))
    return t, y, X, np.arange(-pred.nharm, pred.nharm + 1)
