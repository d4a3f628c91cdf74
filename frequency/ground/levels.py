"""Vibration levels engineers report: rms, one-third-octave band levels, DIN 4150-2 KB value.

All inputs are one-sided PSDs per Hz (``docs/conventions.md``). Levels in decibels use the
reference values of ISO 1683:2015:

* velocity ``v0 = 1e-9 m/s`` (``L_v = 20 log10(v_rms / v0)`` dB re 1 nm/s),
* acceleration ``a0 = 1e-6 m/s^2`` (dB re 1 um/s^2),
* displacement ``d0 = 1e-12 m``.

(Older practice, e.g. DIN 45669 and many US reports, uses 5e-8 m/s or 1e-6 in/s for velocity:
always state the reference with the number.)

One-third-octave bands are the base-10 bands of IEC 61260-1:2014: exact mid-band frequencies
``f_m = 1000 * 10^(n/10)`` Hz and band edges ``f_m * 10^(+-1/20)``; the band power is the exact
integral of the linearly interpolated PSD between the edges (an ideal band filter).

The frequency-weighted value is the **DIN 4150-2:1999 KB weighting** of vibration velocity (a
first-order high pass at f0 = 5.6 Hz, ``|H_KB(f)| = 1 / sqrt(1 + (f0/f)^2)``); from a PSD the
weighted rms ``KB_eff`` over the analysed (stationary) interval is returned. DIN 4150-2 assesses
``KB_F,max`` (running rms with a 0.125 s time constant), which needs a time history; for a
stationary passage ``KB_F,max`` is typically 1.2-1.5 times ``KB_eff`` (crest of the running rms).
"""
from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

__all__ = [
    "V_REF",
    "A_REF",
    "D_REF",
    "KB_F0",
    "rms",
    "derivative_psds",
    "third_octave_bands",
    "band_powers",
    "third_octave_levels",
    "level_db",
    "kb_weighting",
    "kb_eff",
    "KB_TAU",
    "kb_response",
    "running_rms",
    "kb_f_max",
]

V_REF = 1e-9
"""Reference velocity of ISO 1683:2015 [m/s]."""
A_REF = 1e-6
"""Reference acceleration of ISO 1683:2015 [m/s^2]."""
D_REF = 1e-12
"""Reference displacement of ISO 1683:2015 [m]."""
KB_F0 = 5.6
"""Corner frequency of the DIN 4150-2 KB weighting [Hz]."""
KB_TAU = 0.125
"""Time constant of the running rms KB_F(t) of DIN 4150-2 ("fast") [s]."""


def _check(f_hz: ArrayLike, psd: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    f = np.asarray(f_hz, dtype=float)
    s = np.asarray(psd, dtype=float)
    if f.ndim != 1 or f.size < 2 or np.any(np.diff(f) <= 0):
        raise ValueError("f_hz must be a strictly increasing 1-D axis with >= 2 points [Hz]")
    if s.shape[0] != f.size:
        raise ValueError(f"psd has {s.shape[0]} rows but f_hz has {f.size} points")
    if np.any(~np.isfinite(s)) or np.any(s < 0):
        raise ValueError("a PSD must be finite and >= 0 [unit^2/Hz]")
    return f, s


def rms(f_hz: ArrayLike, psd: ArrayLike) -> np.ndarray:
    """Root-mean-square value sqrt(int S(f) df) over the given axis (trapezoidal rule).

    Parameters
    ----------
    f_hz : array_like, shape (nf,)
        Frequencies [Hz].
    psd : array_like, shape (nf, ...)
        One-sided PSD per Hz [unit^2/Hz].

    Returns
    -------
    ndarray, shape (...)
        rms value [unit].
    """
    f, s = _check(f_hz, psd)
    return np.sqrt(np.trapezoid(s, f, axis=0))


def derivative_psds(f_hz: ArrayLike, psd_displacement: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """Velocity and acceleration PSDs from a displacement PSD: w^2 S_w, w^4 S_w.

    Returns
    -------
    (ndarray, ndarray)
        S_v [m^2/s^2/Hz], S_a [m^2/s^4/Hz], shapes as ``psd_displacement``.
    """
    f, s = _check(f_hz, psd_displacement)
    w2 = ((2 * np.pi * f) ** 2).reshape((-1,) + (1,) * (s.ndim - 1))
    return w2 * s, w2 * w2 * s


def third_octave_bands(f_lo: float, f_hi: float) -> dict[str, np.ndarray]:
    """Base-10 one-third-octave bands (IEC 61260-1) whose edges lie within [f_lo, f_hi].

    Returns
    -------
    dict
        ``centre`` exact mid-band [Hz], ``nominal`` rounded label [Hz], ``lower``, ``upper`` [Hz].
    """
    n = np.arange(np.ceil(10 * np.log10(f_lo / 1000) + 0.5),
                  np.floor(10 * np.log10(f_hi / 1000) - 0.5) + 1)
    fm = 1000 * 10 ** (n / 10)
    mant = np.array([1.0, 1.25, 1.6, 2.0, 2.5, 3.15, 4.0, 5.0, 6.3, 8.0])
    ni = n.astype(int)
    nominal = mant[ni % 10] * 10.0 ** (3 + ni // 10)
    return {"centre": fm, "nominal": nominal, "lower": fm * 10 ** (-0.05),
            "upper": fm * 10 ** 0.05}


def _cumulative_at(f: np.ndarray, s: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Exact integral from f[0] to x of the piecewise-linear PSD (rows of s)."""
    cum = np.concatenate([np.zeros((1,) + s.shape[1:]),
                          np.cumsum(0.5 * (s[1:] + s[:-1]) * np.diff(f).reshape(
                              (-1,) + (1,) * (s.ndim - 1)), axis=0)])
    k = np.clip(np.searchsorted(f, x, side="right") - 1, 0, f.size - 2)
    d = (x - f[k]).reshape((-1,) + (1,) * (s.ndim - 1))
    h = (f[k + 1] - f[k]).reshape(d.shape)
    return cum[k] + s[k] * d + (s[k + 1] - s[k]) * d * d / (2 * h)


def band_powers(f_hz: ArrayLike, psd: ArrayLike, lower: ArrayLike, upper: ArrayLike) -> np.ndarray:
    """Mean-square value in each band [lower, upper]: exact integral of the interpolated PSD.

    Bands not fully inside the frequency axis give NaN.

    Returns
    -------
    ndarray, shape (nbands, ...)
        Band mean-square values [unit^2].
    """
    f, s = _check(f_hz, psd)
    lo, hi = np.asarray(lower, float), np.asarray(upper, float)
    out = _cumulative_at(f, s, hi) - _cumulative_at(f, s, lo)
    inside = (lo >= f[0] * (1 - 1e-12)) & (hi <= f[-1] * (1 + 1e-12))
    out[~inside] = np.nan
    return out


def level_db(value_rms: ArrayLike, reference: float) -> np.ndarray:
    """Level 20 log10(value_rms / reference) [dB re reference] (-inf for zero)."""
    with np.errstate(divide="ignore"):
        return 20 * np.log10(np.asarray(value_rms, dtype=float) / reference)


def third_octave_levels(f_hz: ArrayLike, psd: ArrayLike, reference: float,
                        f_lo: float | None = None, f_hi: float | None = None
                        ) -> dict[str, np.ndarray]:
    """One-third-octave band levels of a PSD [dB re ``reference``].

    Parameters
    ----------
    f_hz : array_like, shape (nf,)
        Frequencies [Hz].
    psd : array_like, shape (nf, ...)
        One-sided PSD per Hz [unit^2/Hz].
    reference : float
        Reference value, e.g. :data:`V_REF` = 1e-9 m/s (ISO 1683) [unit].
    f_lo, f_hi : float, optional
        Range for the bands [Hz] (default: the PSD axis).

    Returns
    -------
    dict
        Band dict of :func:`third_octave_bands` plus ``rms`` [unit] and ``level`` [dB].
    """
    f = np.asarray(f_hz, dtype=float)
    bands = third_octave_bands(f[0] if f_lo is None else f_lo, f[-1] if f_hi is None else f_hi)
    ms = band_powers(f, psd, bands["lower"], bands["upper"])
    bands["rms"] = np.sqrt(ms)
    bands["level"] = level_db(bands["rms"], reference)
    return bands


def kb_weighting(f_hz: ArrayLike) -> np.ndarray:
    """Magnitude of the DIN 4150-2 KB weighting of velocity, 1 / sqrt(1 + (5.6 Hz / f)^2) [-].

    References
    ----------
    DIN 4150-2:1999, Erschuetterungen im Bauwesen - Teil 2: Einwirkungen auf Menschen in
    Gebaeuden, Anhang: Frequenzbewertung KB.
    """
    f = np.asarray(f_hz, dtype=float)
    return 1.0 / np.sqrt(1.0 + (KB_F0 / f) ** 2)


def kb_eff(f_hz: ArrayLike, psd_velocity: ArrayLike) -> np.ndarray:
    """KB-weighted rms velocity (DIN 4150-2) from a velocity PSD [m/s].

    Returns
    -------
    ndarray, shape (...)
        ``sqrt(int |H_KB|^2 S_v df)`` [m/s]; DIN 4150-2 tables use mm/s (multiply by 1e3).
    """
    f, s = _check(f_hz, psd_velocity)
    h2 = (kb_weighting(f) ** 2).reshape((-1,) + (1,) * (s.ndim - 1))
    return rms(f, h2 * s)


def kb_response(f_hz: ArrayLike) -> np.ndarray:
    """Complex KB filter, the first-order high pass ``i f / (i f + f0)`` (f0 = 5.6 Hz) [-].

    Its magnitude is :func:`kb_weighting`; applied to a velocity spectrum (exp(+i w t)) before
    the inverse FFT it gives the KB-weighted time history KB(t) of DIN 4150-2:1999.
    """
    f = np.asarray(f_hz, dtype=float)
    return 1j * f / (1j * f + KB_F0)


def running_rms(x: ArrayLike, dt: float, tau: float = KB_TAU) -> np.ndarray:
    """Exponential running rms ``sqrt((1/tau) int_{-inf}^t x^2(s) exp(-(t - s)/tau) ds``.

    Discretised as the exact recursion of a sample-and-hold input,
    ``m_n = a m_{n-1} + (1 - a) x_n^2`` with ``a = exp(-dt / tau)``, along axis 0.

    Parameters
    ----------
    x : array_like (nt, ...)
        Time history, e.g. KB(t) [m/s].
    dt : float
        Sampling interval [s].
    tau : float
        Time constant [s] (DIN 4150-2: 0.125 s).

    Returns
    -------
    ndarray (nt, ...)
        KB_F(t) [unit of x].
    """
    from scipy.signal import lfilter

    if not (dt > 0 and tau > 0):
        raise ValueError(f"dt and tau must be > 0 [s], got {dt}, {tau}")
    a = np.exp(-dt / tau)
    return np.sqrt(lfilter([1 - a], [1.0, -a], np.asarray(x, dtype=float) ** 2, axis=0))


def kb_f_max(kb_history: ArrayLike, dt: float, tau: float = KB_TAU) -> np.ndarray:
    """KB_F,max of DIN 4150-2: the largest running rms (tau = 0.125 s) of KB(t) [m/s].

    Parameters
    ----------
    kb_history : array_like (nt, ...)
        KB-weighted velocity time history [m/s] (:func:`kb_response` applied to velocity).
    dt : float
        Sampling interval [s].
    """
    return running_rms(kb_history, dt, tau).max(axis=0)
