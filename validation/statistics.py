"""Confidence intervals of standard deviations and PSD estimates, and ensemble sizing.

Closed forms used (Gaussian, stationary records; Bendat & Piersol [1], ch. 8; Percival &
Walden [2], ch. 6):

* Variance of a record of length T of a process with one-sided PSD S(f):
  Var[s^2] = (1/T) int S^2 df, so s^2/sigma^2 ~ chi^2_nu / nu with nu = 2 B_e T and the
  equivalent bandwidth B_e = (int S df)^2 / int S^2 df [Hz].
* Ensemble of N independent passages: the mean of the passage variances, with a chi-square
  interval whose degrees of freedom are estimated from the scatter of the passage variances
  (Satterthwaite [3]): nu = 2 N mean(s^2)^2 / var(s^2). This is model-free (it also holds for
  the non-Gaussian records of the Hertz contact).
* Control variate (Lavenberg & Welch [4], :func:`control_variate_sigma`): the passage variances
  y_i regressed on the variances x_i of the same passages' roughness through the frequency-domain
  filter, whose mean :func:`expected_line_variance` is known exactly from the profile's lines.
* Welch estimate with K segments (window w, step S) per record: nu = 2 K / (1 + 2 sum_j (1 - j/K)
  rho_j^2), rho_j = sum w_n w_{n+jS} / sum w_n^2 [2, eq. 292b]; N independent records add their
  degrees of freedom. The (1 - alpha) band of an estimate around its expectation S_e is
  S_e chi^2_{nu, alpha/2} / nu <= S_hat <= S_e chi^2_{nu, 1-alpha/2} / nu.
* Expected Welch estimate of a process of PSD S: E[S_hat(f_k)] = (1 / (f_s sum w^2))
  int S(|f|) |W(f_k - f)|^2 df, with W the window's transform (leakage included), so the
  comparison with a model PSD is made like with like.

References
----------
.. [1] Bendat, J. S. & Piersol, A. G. (2010). Random Data: Analysis and Measurement Procedures,
       4th ed., Wiley, sections 8.2 and 8.5.
.. [2] Percival, D. B. & Walden, A. T. (1993). Spectral Analysis for Physical Applications,
       Cambridge University Press, section 6.17.
.. [3] Satterthwaite, F. E. (1946). An approximate distribution of estimates of variance
       components. Biometrics Bulletin 2, 110-114.
.. [4] Lavenberg, S. S. & Welch, P. D. (1981). A perspective on the use of control variables to
       increase the efficiency of Monte Carlo simulations. Management Science 27, 322-335.
"""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike
import scipy.signal
import scipy.stats

from frequency.contact import gaussian_loss_fraction

__all__ = [
    "SigmaEstimate", "equivalent_bandwidth", "chi2_sigma_interval", "ensemble_sigma",
    "required_duration", "relative_halfwidth", "welch_dof", "WelchEstimate", "ensemble_welch",
    "chi2_band", "expected_welch", "mean_removal_weight", "gaussian_loss_fraction",
    "peak_factor", "skewness", "control_variate_sigma", "expected_line_variance",
    "control_variate_dof", "student_factor", "control_variate_passages", "CORRELATION_FLOOR",
]


@dataclass(frozen=True)
class SigmaEstimate:
    """Standard deviation estimate with a confidence interval.

    Attributes
    ----------
    sigma, low, high : float
        Estimate and interval [unit of the record].
    dof : float
        Degrees of freedom of the chi-square interval [-].
    confidence : float
        Confidence level [-].
    method : str
        ``satterthwaite`` (ensemble scatter) or ``bandwidth`` (2 B_e T).
    """

    sigma: float
    low: float
    high: float
    dof: float
    confidence: float
    method: str


def equivalent_bandwidth(f_hz: ArrayLike, S: ArrayLike) -> float:
    """Equivalent bandwidth B_e = (int S df)^2 / int S^2 df [Hz] of a one-sided PSD."""
    f_hz = np.asarray(f_hz, dtype=float)
    S = np.asarray(S, dtype=float)
    return float(np.trapezoid(S, f_hz) ** 2 / np.trapezoid(S**2, f_hz))


def chi2_sigma_interval(sigma: float, dof: float, confidence: float = 0.95
                        ) -> tuple[float, float]:
    """Interval of sigma from a variance estimate with ``dof`` chi-square degrees of freedom.

    Returns ``(low, high)`` with sigma^2 dof / chi2_{1-a/2} <= sigma_true^2 <= ... / chi2_{a/2}.
    """
    a = 1.0 - confidence
    lo = np.sqrt(dof / scipy.stats.chi2.ppf(1 - a / 2, dof)) * sigma
    hi = np.sqrt(dof / scipy.stats.chi2.ppf(a / 2, dof)) * sigma
    return float(lo), float(hi)


def ensemble_sigma(variances: ArrayLike, confidence: float = 0.95, bandwidth: float | None = None,
                   duration: float | None = None) -> SigmaEstimate:
    """Ensemble standard deviation from the passage variances, with a confidence interval.

    Parameters
    ----------
    variances : array_like (N,)
        Variance of each passage over its window (equal windows) [unit^2].
    confidence : float
        Confidence level [-].
    bandwidth, duration : float, optional
        Equivalent bandwidth B_e [Hz] and window length T [s]: with them (or with fewer than
        five passages) the interval uses nu = 2 B_e N T instead of the passage scatter.

    Returns
    -------
    SigmaEstimate
    """
    v = np.asarray(variances, dtype=float)
    n = v.size
    m = float(v.mean())
    sigma = np.sqrt(m)
    if bandwidth is not None and duration is not None:
        dof, method = 2.0 * bandwidth * duration * n, "bandwidth"
    elif n >= 5 and np.var(v, ddof=1) > 0:
        dof, method = 2.0 * n * m**2 / np.var(v, ddof=1), "satterthwaite"
    else:
        raise ValueError("an interval needs >= 5 passages, or bandwidth [Hz] and duration [s]")
    lo, hi = chi2_sigma_interval(sigma, dof, confidence)
    return SigmaEstimate(float(sigma), lo, hi, float(dof), confidence, method)


def relative_halfwidth(dof: float, confidence: float = 0.95) -> float:
    """Half width of the sigma interval relative to sigma for ``dof`` degrees of freedom [-]."""
    lo, hi = chi2_sigma_interval(1.0, dof, confidence)
    return 0.5 * (hi - lo)


def required_duration(target: float, bandwidth: float, confidence: float = 0.95) -> float:
    """Total record length [s] giving a sigma interval of +-``target`` (relative) [s].

    Solves relative_halfwidth(2 B_e T) = target; for large nu this is
    T = z^2 / (4 target^2 B_e).
    """
    z = scipy.stats.norm.ppf(0.5 + confidence / 2)
    T = z**2 / (4.0 * target**2 * bandwidth)
    for _ in range(30):  # refine with the exact chi-square width
        r = relative_halfwidth(2.0 * bandwidth * T, confidence)
        T *= (r / target) ** 2
    return float(T)


def welch_dof(nperseg: int, noverlap: int, nseg: int, window: str = "hann") -> float:
    """Equivalent degrees of freedom of a Welch estimate with ``nseg`` overlapping segments."""
    w = scipy.signal.get_window(window, nperseg)
    step = nperseg - noverlap
    s = 0.0
    for j in range(1, nseg):
        shift = j * step
        if shift >= nperseg:
            break
        rho = np.dot(w[:-shift], w[shift:]) / np.dot(w, w)
        s += (1.0 - j / nseg) * rho**2
    return 2.0 * nseg / (1.0 + 2.0 * s)


@dataclass(frozen=True)
class WelchEstimate:
    """Ensemble Welch PSD.

    Attributes
    ----------
    f_hz : ndarray (nb,)
        Bin frequencies [Hz].
    psd : ndarray (nb, p)
        Mean one-sided PSD over all segments of all records [unit^2/Hz].
    dof : float
        Equivalent chi-square degrees of freedom per bin [-].
    nperseg, noverlap, records, segments_per_record : int
        Welch settings and counts.
    window : str
        Window name (the same for every record).
    fs : float
        Sampling frequency [Hz].
    """

    f_hz: np.ndarray
    psd: np.ndarray
    dof: float
    nperseg: int
    noverlap: int
    records: int
    segments_per_record: int
    window: str
    fs: float


def ensemble_welch(records: Sequence[ArrayLike], fs: float, nperseg: int, window: str = "hann",
                   noverlap: int | None = None) -> WelchEstimate:
    """Welch PSD averaged over independent records of equal length (one window for all).

    Parameters
    ----------
    records : sequence of ndarray (n,) or (n, p)
        Records (mean removed per segment by ``detrend="constant"``).
    fs : float
        Sampling frequency [Hz].
    nperseg : int
        Segment length [samples].
    window : str
        scipy window name.
    noverlap : int, optional
        Overlap [samples], default half a segment.
    """
    noverlap = nperseg // 2 if noverlap is None else int(noverlap)
    acc: np.ndarray | None = None
    for x in records:
        f, S = scipy.signal.welch(np.asarray(x, dtype=float), fs=fs, window=window,
                                  nperseg=nperseg, noverlap=noverlap, detrend="constant", axis=0)
        acc = S if acc is None else acc + S
    if acc is None:
        raise ValueError("ensemble_welch needs at least one record")
    n_rec = len(records)
    n = np.asarray(records[0]).shape[0]
    K = 1 + (n - nperseg) // (nperseg - noverlap)
    psd = acc / n_rec
    if psd.ndim == 1:
        psd = psd[:, None]
    return WelchEstimate(f, psd, n_rec * welch_dof(nperseg, noverlap, K, window), nperseg,
                         noverlap, n_rec, K, window, fs)


def chi2_band(expected: ArrayLike, dof: float, confidence: float = 0.95
              ) -> tuple[np.ndarray, np.ndarray]:
    """(low, high) band of a PSD estimate with ``dof`` degrees of freedom around ``expected``."""
    a = 1.0 - confidence
    e = np.asarray(expected, dtype=float)
    return (e * scipy.stats.chi2.ppf(a / 2, dof) / dof,
            e * scipy.stats.chi2.ppf(1 - a / 2, dof) / dof)


def expected_welch(f_model: ArrayLike, S_model: ArrayLike, f_bins: ArrayLike, fs: float,
                   nperseg: int, window: str = "hann",
                   pad: int = 16) -> np.ndarray:
    """Expectation of a Welch estimate of a process with one-sided PSD ``S_model``.

    E[S_hat(f_k)] = (1/(f_s sum w^2)) int S(|f|) |W(f_k - f)|^2 df, evaluated on a grid ``pad``
    times finer than the bins (the model PSD is interpolated linearly onto it, zero outside
    its range).

    Parameters
    ----------
    f_model : ndarray (nm,)
        Increasing model frequencies [Hz].
    S_model : ndarray (nm,) or (nm, p)
        One-sided model PSD [unit^2/Hz].
    f_bins : ndarray (nb,)
        Welch bin frequencies [Hz].
    fs, nperseg, window
        Sampling frequency [Hz], segment length [samples] and window of the Welch estimate, as
        for :func:`ensemble_welch`.
    pad : int
        Refinement of the integration grid [-].
    """
    w = scipy.signal.get_window(window, nperseg)
    nfft = pad * nperseg
    W2 = np.abs(np.fft.fft(w, nfft)) ** 2  # |W(m fs / nfft)|^2, m = 0..nfft-1 (periodic in fs)
    df = fs / nfft
    f_model = np.asarray(f_model, dtype=float)
    S_model = np.asarray(S_model, dtype=float)
    one = S_model.ndim == 1
    Sm = S_model[:, None] if one else S_model
    fmax = f_model[-1]
    # symmetric grid -F..F covering the model range
    m = np.arange(-int(np.ceil(fmax / df)), int(np.ceil(fmax / df)) + 1)
    fg = m * df
    Sg = np.stack([np.interp(np.abs(fg), f_model, Sm[:, j], left=0.0, right=0.0)
                   for j in range(Sm.shape[1])], axis=1)
    out = np.empty((np.size(f_bins), Sm.shape[1]))
    norm = df / (fs * np.dot(w, w))
    for i, fk in enumerate(np.asarray(f_bins, dtype=float)):
        k = int(round(fk / df))
        idx = np.mod(k - m, nfft)
        out[i] = norm * (W2[idx] @ Sg)
    return out[:, 0] if one else out


def mean_removal_weight(f_hz: ArrayLike, n: int, dt: float) -> np.ndarray:
    """Fraction of the power at f kept by the variance of an n-sample record about its mean.

    E[(1/n) sum (x_i - xbar)^2] = int S(f) (1 - |D_n(f)|^2) df with the Dirichlet kernel
    D_n(f) = sin(pi f n dt) / (n sin(pi f dt)) [-].
    """
    f = np.asarray(f_hz, dtype=float)
    x = np.pi * f * dt
    with np.errstate(invalid="ignore", divide="ignore"):
        D = np.where(np.abs(np.sin(x)) < 1e-300, 1.0, np.sin(n * x) / (n * np.sin(x)))
    return 1.0 - D**2


def peak_factor(x: ArrayLike) -> np.ndarray:
    """Largest |x - mean| over the standard deviation, per column [-]."""
    x = np.asarray(x, dtype=float)
    d = x - x.mean(axis=0)
    return np.max(np.abs(d), axis=0) / d.std(axis=0)


def skewness(x: ArrayLike) -> np.ndarray:
    """Sample skewness per column [-]."""
    return scipy.stats.skew(np.asarray(x, dtype=float), axis=0)


def student_factor(passages: int, confidence: float) -> float:
    """(z / t_{N-2})^2 at the two-sided ``confidence``: Student's width with N - 2 dof [-]."""
    q = 0.5 + 0.5 * confidence
    return float((scipy.stats.norm.ppf(q) / scipy.stats.t.ppf(q, int(passages) - 2)) ** 2)


def expected_line_variance(powers: ArrayLike, gain2: ArrayLike, weight: ArrayLike) -> np.ndarray:
    """Expected window variance of a filtered sum of random-phase lines [unit^2].

    A generated profile is a sum of lines of powers P_k with independent uniform phases
    (:class:`frequency.roughness.ProfileLines`), so the window variance about the window mean of
    its response through a filter of power gain |u(f_k)|^2 has the expectation
    sum_k P_k |u(f_k)|^2 w(f_k), w the mean-removal weight (:func:`mean_removal_weight`, times
    any band limit): the cross terms of two lines vanish with their random phases, and the
    window mean of each takes |D_n(f_k)|^2 of its power. This is the known mean of the control
    variate of :func:`control_variate_sigma`.

    Parameters
    ----------
    powers : array_like (n,)
        Line powers P_k [m^2].
    gain2 : array_like (n, p)
        |u(f_k)|^2 per output [unit^2/m^2].
    weight : array_like (n,)
        w(f_k) [-].

    Returns
    -------
    ndarray (p,)
    """
    P = np.asarray(powers, dtype=float)
    return np.sum(P[:, None] * np.asarray(gain2, dtype=float)
                  * np.asarray(weight, dtype=float)[:, None], axis=0)


#: least correlation assumed between a passage's window variance and that of its roughness
#: through the frequency-domain filter when no ensemble has measured it (sizing; measured
#: 0.9999 and above) [-]
CORRELATION_FLOOR = 0.999


def control_variate_passages(dof: float, dof_per_passage: float, correlation: float,
                             confidence: float, limit: int) -> int:
    """Least N >= 3 whose control-variate estimate has ``dof`` degrees of freedom [-].

    :func:`control_variate_dof` (N, nu_1, rho) >= ``dof``; ``limit`` + 1 when even ``limit``
    passages do not reach it.
    """
    for n in range(3, int(limit) + 1):
        if control_variate_dof(n, dof_per_passage, correlation, confidence) >= dof:
            return n
    return int(limit) + 1


def control_variate_dof(passages: int, dof_per_passage: float, correlation: float,
                        confidence: float) -> float:
    """Expected degrees of freedom of :func:`control_variate_sigma` for N passages [-].

    The passage variances y_i carry nu_1 = ``dof_per_passage`` degrees of freedom each
    (2 B_e T), Var y = 2 sigma^4 / nu_1; regressed on a control variate of correlation rho the
    residual variance is (1 - rho^2) Var y, so the estimate's variance is about
    (1 - rho^2) 2 sigma^4 / (nu_1 N) and its Satterthwaite degrees of freedom
    N nu_1 / (1 - rho^2), times the Student factor (z / t_{N-2})^2 the interval applies.
    """
    n = int(passages)
    if n < 3:
        return 0.0
    return float(n * dof_per_passage / max(1.0 - correlation**2, 1e-12)
                 * student_factor(n, confidence))


def control_variate_sigma(y: np.ndarray, x: np.ndarray, mu_x: float, confidence: float
                          ) -> dict[str, float]:
    """Ensemble sigma of variances ``y`` with the control variate ``x`` of known mean ``mu_x``.

    theta = mean(y) - b (mean(x) - mu_x), b the least-squares slope of y on x (Lavenberg &
    Welch 1981); its variance s^2 (1/N + (mean(x) - mu_x)^2 / sum (x - mean(x))^2), s^2 the
    residual variance with N - 2 degrees of freedom. The degrees of freedom handed to the
    chi-square interval of sqrt(theta) (:func:`chi2_sigma_interval`, as
    the sigma test of :mod:`validation.policy` rebuilds it) are Satterthwaite's
    2 theta^2 / var(theta) times (z / t_{N-2})^2 at ``confidence``, so that the (then nearly
    normal) interval is as wide as Student's interval with N - 2 degrees of freedom.

    Parameters
    ----------
    y : array_like (N,)
        Window variances of the time-domain passages [unit^2].
    x : array_like (N,)
        Window variances of the same passages through the frequency-domain filter [unit^2].
    mu_x : float
        Expected value of x (:meth:`validation.prediction.FDPrediction.line_variance`,
        :meth:`validation.periodic.PeriodicPrediction.line_variance`) [unit^2].
    confidence : float
        Level of the interval (the per-test level of the rule) [-].

    Returns
    -------
    dict
        ``sigma``, ``low``, ``high``, ``dof``, ``slope``, ``correlation``, ``sigma_plain``
        (sqrt of mean(y)), ``mean_ratio`` mean(x)/mu_x.
    """
    y = np.asarray(y, dtype=float)
    x = np.asarray(x, dtype=float)
    n = y.size
    if n < 3:
        raise ValueError(f"the control-variate interval needs >= 3 passages, got {n}")
    xm, ym = float(x.mean()), float(y.mean())
    sxx = float(np.sum((x - xm) ** 2))
    b = float(np.sum((x - xm) * (y - ym)) / sxx) if sxx > 0 else 0.0
    theta = ym - b * (xm - mu_x)
    res = y - ym - b * (x - xm)
    s2 = float(np.sum(res**2) / (n - 2))
    var = s2 * (1.0 / n + ((xm - mu_x) ** 2 / sxx if sxx > 0 else 0.0))
    student = student_factor(n, confidence)
    dof = 2.0 * theta**2 / var * student if var > 0 else 1e12
    dof = float(min(dof, 1e12))
    sig = float(np.sqrt(max(theta, 0.0)))
    lo, hi = chi2_sigma_interval(sig, dof, confidence)
    corr = float(np.corrcoef(x, y)[0, 1]) if sxx > 0 and np.var(y) > 0 else float("nan")
    return {"sigma": sig, "low": float(lo), "high": float(hi), "dof": dof, "slope": b,
            "correlation": corr, "sigma_plain": float(np.sqrt(ym)), "mean_ratio": xm / mu_x}
