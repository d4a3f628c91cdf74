"""The analytic-experimental path: ground FRF and soil properties from two simultaneous records.

Spectra (Welch; Bendat & Piersol 2010, ch. 9)
--------------------------------------------
All auto- and cross-spectra use one window, one segment length and one overlap
(``scipy.signal.welch`` / ``scipy.signal.csd``). ``csd(x, y)`` is ``E[conj(X) Y]``, so with
``exp(+i w t)`` a wave reaching ``y`` a time ``tau`` after ``x`` gives ``arg S_xy = -w tau``.

Estimators, for an input ``x`` (near point) and an output ``y`` (far point):

* ``H1 = S_xy / S_xx`` - unbiased by noise on ``y``, biased low by noise on ``x``;
* ``H2 = S_yy / S_yx`` - unbiased by noise on ``x``, biased high by noise on ``y``;
* coherence ``gamma^2 = |S_xy|^2 / (S_xx S_yy) = H1 / H2``;
* the paper's ``|H|^2 = S_yy / S_xx`` (section 3.1, after eq. 3.1) equals ``|H1| |H2|`` =
  ``|H1|^2 / gamma^2``: with output noise ``n`` it is ``|H|^2 (1 + S_nn / S_yy,signal)``, an upward
  bias that does not shrink with averaging (only coherent signals make it unbiased).

Random errors with ``n_d`` averages: ``std(|H|)/|H| = std(phase) = sqrt(1 - gamma^2) /
(|gamma| sqrt(2 n_d))`` [rad].

Soil properties: the default (:func:`estimate_soil`)
----------------------------------------------------
The far record is pre-aligned on the Rayleigh delay (no time-delay bias), then c_R, the
damping ratio zeta, the far-field spreading exponent n and (unless stated) the Poisson ratio
are fitted to the measured FRF with the **ratio of the exact half-space Green's functions**
at the two distances (:func:`fit_green_ratio`), amplitude and phase, over the whole coherent
band, the Welch smoothing modelled to second order; uncertainties by a delete-a-group
jackknife over the Welch segments, with a systematic floor. Impossible inputs and results
raise :class:`FitInputError`. Derivation and measured accuracy: ``docs/ground.md``, section 4.

The paper's far-field forms (reported beside)
---------------------------------------------
* Rayleigh speed from the cross-spectrum phase over the distance ``dr = r2 - r1``: the phase is
  unwrapped over a contiguous coherent band, the integer ``2 pi`` ambiguity is fixed by the line
  through the origin, and ``phi = -2 pi f dr / c_R`` is fitted by coherence-weighted least squares.
* Attenuation from the amplitude decay (Bornitz 1931):
  ``|H(f)| = (r1/r2)^n exp(-alpha(f) (r2 - r1))`` with ``alpha = zeta_R w / c_R`` for hysteretic
  damping (damping ratio, ``mu* = mu (1 + 2 i zeta)``), i.e. ``ln|H| = -n ln(r2/r1) - b f``:
  ``n`` is fitted (intercept) or stated (0.5 for the Rayleigh wave of a point source, smaller for
  a line of incoherent sources, 0 for a coherent line), ``zeta_R`` follows from the slope. For
  ``zeta_p = zeta_s`` the Rayleigh-wave damping ratio equals ``zeta_s`` exactly.
* The Welch cross-spectrum of a delayed wave is biased low by the window overlap at the delay
  (time-delay bias, :meth:`CrossSpectra.delay_bias`); the attenuation fit divides it out.
* ``c_s = c_R / (c_R/c_s)(nu)`` for an assumed Poisson ratio, and ``G = rho c_s^2``.

These forms hold in the far field ``k_R r >> 1``; a :class:`GroundWarning` is issued where the
fitting band has ``k_R r1`` below ``kr_min``. On half-space records they miss zeta by -3 % to
-250 % (docs/ground.md, section 4.4).

References
----------
Bendat, J. S., Piersol, A. G. (2010). Random Data, 4th ed. Wiley.
Bornitz, G. (1931). Ueber die Ausbreitung der von Grosskolbenmaschinen erzeugten
  Bodenschwingungen in die Tiefe. Springer, Berlin.
Wicks, A. L., Vold, H. (1986). The Hs frequency response function estimator. Proc. 4th IMAC.
Efron, B., Tibshirani, R. J. (1993). An Introduction to the Bootstrap, ch. 11 (jackknife).
  Chapman & Hall.
"""
from __future__ import annotations

import warnings
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from scipy import signal

from frequency import outputs
from frequency.quantities import psd_unit
from frequency.ground import files
from frequency.ground.halfspace import Soil, normalized_green, rayleigh_speed_ratio
from frequency.ground.measurements import Record, RecordError, check_pair
from frequency.scenario.ground import FitAssumptionsSection

if TYPE_CHECKING:
    from frequency.scenario.ground import GroundSection

__all__ = [
    "GroundWarning",
    "FitInputError",
    "GroupSpectra",
    "ESTIMATORS",
    "frf_from_spectra",
    "check_band",
    "check_poisson_ratio",
    "check_density",
    "GreenRatioFit",
    "fit_green_ratio",
    "SoilEstimate",
    "estimate_soil",
    "SYSTEMATIC_FLOOR",
    "MAX_RAYLEIGH_SPEED",
    "welch_kernel_moment",
    "soil_moduli",
    "fit_assumptions",
    "CrossSpectra",
    "cross_spectra",
    "FrfEstimates",
    "frf_estimates",
    "RayleighFit",
    "fit_rayleigh_speed",
    "check_distances",
    "AttenuationFit",
    "fit_attenuation",
    "soil_from_fits",
]


class GroundWarning(UserWarning):
    """A fit outside its assumptions (e.g. k_R r >> 1 not satisfied)."""


class FitInputError(ValueError):
    """A fit option or a fitted result that is physically impossible (one-line cause)."""


@dataclass(frozen=True)
class CrossSpectra:
    """Welch auto/cross spectra of an input x and an output y (one window and segment).

    Attributes
    ----------
    f_hz : ndarray (nf,)
        Frequencies [Hz].
    sxx, syy : ndarray (nf,)
        One-sided auto-PSDs per Hz [unit^2/Hz].
    sxy : ndarray (nf,) complex
        One-sided cross-PSD E[conj(X) Y] per Hz [unit^2/Hz].
    n_averages : int
        Number of Welch segments [-].
    nperseg : int
        Segment length [samples].
    window : str
        Window name.
    fs : float
        Sampling rate [Hz].
    groups : GroupSpectra, optional
        The same spectra summed over contiguous groups of segments (delete-a-group jackknife
        of the fits); ``None`` when not computed.
    shift : int
        Samples by which y was advanced before the spectra (pre-alignment on an expected
        delay); ``sxy`` is restored to the unshifted records by ``exp(-i w shift / fs)`` [-].
    """

    f_hz: np.ndarray
    sxx: np.ndarray
    syy: np.ndarray
    sxy: np.ndarray
    n_averages: int
    nperseg: int
    window: str
    fs: float
    groups: "GroupSpectra | None" = None
    shift: int = 0

    def delay_bias(self, delay_s: float) -> float:
        """Time-delay bias factor of the cross-spectrum magnitude for a delay [-].

        A wave reaching y a time ``tau`` after x shares only part of each windowed segment:
        ``|S_xy|`` is reduced by ``b = sum w[k] w[k + m] / sum w[k]^2`` with ``m = tau fs``
        (Bendat & Piersol 2010, sec. 9.1.4); H1 and the coherence are biased low by ``b`` and
        ``b^2``. The Rayleigh-wave delay ``(r2 - r1)/c_R`` fixes ``b``. With records
        pre-aligned by ``shift`` samples only the remaining delay counts.
        """
        w = signal.get_window(self.window, self.nperseg)
        m = int(round(abs(delay_s * self.fs - self.shift)))
        if m >= self.nperseg:
            return 0.0
        return float(np.sum(w[: self.nperseg - m] * w[m:]) / np.sum(w * w))


@dataclass(frozen=True)
class GroupSpectra:
    """Welch spectra summed over contiguous groups of segments (for the jackknife).

    Attributes
    ----------
    sxx, syy : ndarray (ng, nf)
        Sums of the segments' one-sided periodograms per group [unit^2/Hz].
    sxy : ndarray (ng, nf) complex
        Sums of the segments' cross-periodograms conj(X) Y per group [unit^2/Hz].
    counts : ndarray (ng,)
        Segments per group [-]; ``sxx.sum(0) / counts.sum()`` equals the Welch estimate.
    """

    sxx: np.ndarray
    syy: np.ndarray
    sxy: np.ndarray
    counts: np.ndarray

    def leave_one_out(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Spectra (ng, nf) of the record without each group in turn [unit^2/Hz]."""
        m = (self.counts.sum() - self.counts)[:, None]
        return ((self.sxx.sum(0) - self.sxx) / m, (self.syy.sum(0) - self.syy) / m,
                (self.sxy.sum(0) - self.sxy) / m)


def _group_spectra(x: np.ndarray, y: np.ndarray, fs: float, window: str, nperseg: int,
                   noverlap: int, n_groups: int) -> GroupSpectra:
    """Per-group sums of the periodograms that ``scipy.signal.welch``/``csd`` average."""
    step = nperseg - noverlap
    win = signal.get_window(window, nperseg)
    scale = np.full(nperseg // 2 + 1, 2.0 / (fs * np.sum(win * win)))
    scale[0] /= 2
    if nperseg % 2 == 0:
        scale[-1] /= 2
    fx = np.lib.stride_tricks.sliding_window_view(x, nperseg)[::step]
    fy = np.lib.stride_tricks.sliding_window_view(y, nperseg)[::step]
    parts = np.array_split(np.arange(fx.shape[0]), min(n_groups, fx.shape[0]))
    out = np.zeros((3, len(parts), scale.size), dtype=complex)
    for g, idx in enumerate(parts):
        a = np.fft.rfft((fx[idx] - fx[idx].mean(axis=1, keepdims=True)) * win, axis=1)
        b = np.fft.rfft((fy[idx] - fy[idx].mean(axis=1, keepdims=True)) * win, axis=1)
        out[0, g] = np.sum(np.abs(a) ** 2, axis=0) * scale
        out[1, g] = np.sum(np.abs(b) ** 2, axis=0) * scale
        out[2, g] = np.sum(np.conj(a) * b, axis=0) * scale
    return GroupSpectra(out[0].real, out[1].real, out[2],
                        np.array([idx.size for idx in parts], dtype=float))


def cross_spectra(
    x: Record,
    y: Record,
    resolution_hz: float | None = None,
    nperseg: int | None = None,
    window: str = "hann",
    overlap: float = 0.5,
    min_averages: int = 8,
    jackknife_groups: int = 20,
    align_delay: float = 0.0,
) -> CrossSpectra:
    """Welch PSDs and cross-spectrum of two simultaneous records.

    Parameters
    ----------
    x, y : Record
        Input (near) and output (far) records; same rate and length.
    resolution_hz : float, optional
        Frequency resolution fs / nperseg [Hz] (alternative to ``nperseg``; default 0.5 Hz).
    nperseg : int, optional
        Segment length [samples].
    window : str
        Window for every spectrum (``scipy.signal.get_window`` name).
    overlap : float
        Segment overlap fraction in [0, 1) [-].
    min_averages : int
        Fewest segments accepted [-] (random error of the estimates ~ 1/sqrt(n_averages)).
    jackknife_groups : int
        Contiguous groups of segments kept for the jackknife uncertainty of the fits [-]
        (0: none).
    align_delay : float
        Expected delay of y behind x [s]: y is advanced by ``m = round(delay fs)`` samples
        (both records cut to ``n - m``) before the spectra and ``S_xy`` multiplied by
        ``exp(-i w m / fs)``, so that the segments share the same wave (no time-delay bias,
        Bendat & Piersol 2010, sec. 9.1.4) and the phase is that of the records as given.

    Returns
    -------
    CrossSpectra

    Raises
    ------
    RecordError
        Different rates or lengths, NaN, or records too short for the requested resolution.
    """
    check_pair(x, y)
    fs = x.fs
    shift = int(round(align_delay * fs)) if np.isfinite(align_delay) else 0
    if not 0 <= shift < x.data.size // 2:
        raise RecordError(f"alignment delay {align_delay} s must lie in [0, half the record "
                          f"length {x.duration / 2:.4g} s)")
    xd, yd = x.data[: x.data.size - shift], y.data[shift:]
    if nperseg is None:
        df = 0.5 if resolution_hz is None else float(resolution_hz)
        if not df > 0:
            raise RecordError(f"resolution must be > 0 [Hz], got {df}")
        nperseg = int(round(fs / df))
    if not (0 <= overlap < 1):
        raise RecordError(f"overlap must be in [0, 1), got {overlap}")
    noverlap = int(round(overlap * nperseg))
    n = xd.size
    nseg = 0 if n < nperseg else 1 + (n - nperseg) // (nperseg - noverlap)
    if nseg < min_averages:
        need = nperseg + (min_averages - 1) * (nperseg - noverlap)
        raise RecordError(
            f"records too short for the requested resolution {fs / nperseg:.4g} Hz: "
            f"{n} samples give {nseg} Welch segments of {nperseg}, need {min_averages} "
            f"({need} samples = {need / fs:.4g} s); coarsen the resolution or record longer"
        )
    f, sxx = signal.welch(xd, fs=fs, window=window, nperseg=nperseg, noverlap=noverlap,
                          detrend="constant")
    _, syy = signal.welch(yd, fs=fs, window=window, nperseg=nperseg, noverlap=noverlap,
                          detrend="constant")
    _, sxy = signal.csd(xd, yd, fs=fs, window=window, nperseg=nperseg, noverlap=noverlap,
                        detrend="constant")
    rot = np.exp(-2j * np.pi * f * shift / fs)
    sxy = sxy * rot
    groups = None
    if jackknife_groups > 0:
        groups = _group_spectra(xd, yd, fs, window, nperseg, noverlap, jackknife_groups)
        groups = GroupSpectra(groups.sxx, groups.syy, groups.sxy * rot, groups.counts)
    return CrossSpectra(f, sxx, syy, sxy, nseg, nperseg, window, float(fs), groups, shift)


@dataclass(frozen=True)
class FrfEstimates:
    """FRF estimators of y per unit x; see the module docstring for their biases.

    Attributes
    ----------
    f_hz : ndarray (nf,)
    h1, h2 : ndarray (nf,) complex
        H1 = S_xy/S_xx, H2 = S_yy/S_yx [-].
    coherence : ndarray (nf,)
        gamma^2 [-].
    h2_paper : ndarray (nf,)
        |H|^2 = S_yy/S_xx as the paper writes it [-].
    rel_std : ndarray (nf,)
        Random error of |H| and of the phase [-, rad].
    """

    f_hz: np.ndarray
    h1: np.ndarray
    h2: np.ndarray
    coherence: np.ndarray
    h2_paper: np.ndarray
    rel_std: np.ndarray


def frf_estimates(cs: CrossSpectra) -> FrfEstimates:
    """H1, H2, coherence and the paper's |H|^2 = S_yy/S_xx from cross-spectra.

    References
    ----------
    Bendat & Piersol (2010), sections 9.2-9.3 (estimators and their random errors).
    """
    with np.errstate(divide="ignore", invalid="ignore"):
        h1 = cs.sxy / cs.sxx
        h2 = cs.syy / np.conj(cs.sxy)
        coh = np.clip(np.abs(cs.sxy) ** 2 / (cs.sxx * cs.syy), 0.0, 1.0)
        hp = cs.syy / cs.sxx
        rel = np.sqrt((1 - coh) / (2 * cs.n_averages * coh))
    return FrfEstimates(cs.f_hz, h1, h2, coh, hp, rel)


def check_band(
    fs: float, fmin: float | None, fmax: float | None, coherence_min: float
) -> None:
    """Require 0 <= fmin < fmax <= fs/2 [Hz] and a coherence threshold in (0, 1] [-].

    Raises
    ------
    FitInputError
    """
    if fmin is not None and not (np.isfinite(fmin) and fmin >= 0):
        raise FitInputError(f"fmin must be finite and >= 0 [Hz], got {fmin}")
    if fmax is not None and not (np.isfinite(fmax) and 0 < fmax <= fs / 2):
        raise FitInputError(
            f"fmax = {fmax} Hz must lie in (0, {fs / 2:g}] Hz (the Nyquist frequency fs/2 of "
            f"records sampled at {fs:g} Hz)"
        )
    if fmin is not None and fmax is not None and not fmin < fmax:
        raise FitInputError(f"fmin = {fmin} Hz must be below fmax = {fmax} Hz")
    if not (np.isfinite(coherence_min) and 0 < coherence_min <= 1):
        raise FitInputError(f"coherence threshold must lie in (0, 1] [-], got {coherence_min}")


ESTIMATORS = ("Hv", "H1", "H2", "paper")


def frf_from_spectra(
    sxx: np.ndarray, syy: np.ndarray, sxy: np.ndarray, estimator: str = "Hv",
    noise_ratio: float = 1.0, delay_bias: float = 1.0,
) -> np.ndarray:
    """Complex FRF y/x from auto- and cross-spectra, corrected for the Welch delay bias [-].

    ``S_xy`` is first divided by the time-delay bias ``b`` (:meth:`CrossSpectra.delay_bias`).

    * ``"H1"`` = S_xy/S_xx: unbiased by noise on y, low by ``1 + N_x/S_x`` with noise on x;
    * ``"H2"`` = S_yy/S_yx: unbiased by noise on x, high by ``1 + N_y/S_y``;
    * ``"Hv"``: total least squares with the noise-PSD ratio ``lambda = N_y / N_x``
      (Wicks & Vold 1986, the "Hs" estimator): with ``a = lambda S_xx``,
      ``mu = (a + S_yy)/2 + sqrt(((a - S_yy)/2)^2 + lambda |S_xy|^2)`` (largest eigenvalue of
      the noise-whitened spectral matrix), ``H = lambda S_xy / (mu - S_yy)``; unbiased when the
      two noise PSDs are in the ratio lambda (1: identical sensors and noise floors);
      lambda -> inf gives H1, lambda -> 0 gives H2;
    * ``"paper"``: ``sqrt(S_yy/S_xx)`` with the phase of S_xy (section 3.1 of the paper; biased
      unless the two records have equal signal-to-noise ratios at every frequency).

    Parameters
    ----------
    sxx, syy : ndarray
        Auto-PSDs of x and y [unit^2/Hz].
    sxy : ndarray complex
        Cross-PSD E[conj(X) Y] [unit^2/Hz].
    estimator : {"Hv", "H1", "H2", "paper"}
    noise_ratio : float
        lambda = N_y/N_x > 0 for ``"Hv"`` [-].
    delay_bias : float
        b in (0, 1] [-].

    Returns
    -------
    ndarray complex
        H [-], the shape of the inputs.

    References
    ----------
    Wicks, A. L., Vold, H. (1986). The Hs frequency response function estimator. Proc. 4th
    IMAC, 897-899. Bendat & Piersol (2010), sec. 9.2.
    """
    if estimator not in ESTIMATORS:
        raise FitInputError(f"estimator must be one of {', '.join(ESTIMATORS)}, got "
                            f"{estimator!r}")
    if not (np.isfinite(noise_ratio) and noise_ratio > 0):
        raise FitInputError(f"noise ratio N_far/N_near must be finite and > 0 [-], got "
                            f"{noise_ratio}")
    if not 0 < delay_bias <= 1:
        raise FitInputError(f"delay bias must lie in (0, 1] [-], got {delay_bias}: the "
                            "delay exceeds the Welch segment (use a finer resolution)")
    c = sxy / delay_bias
    with np.errstate(divide="ignore", invalid="ignore"):
        if estimator == "H1":
            return c / sxx
        if estimator == "H2":
            return syy / np.conj(c)
        if estimator == "paper":
            return np.sqrt(syy / sxx) * np.exp(1j * np.angle(c))
        lam = float(noise_ratio)
        a = lam * sxx
        mu = 0.5 * (a + syy) + np.sqrt(0.25 * (a - syy) ** 2 + lam * np.abs(c) ** 2)
        return lam * c / (mu - syy)


def _band(
    f: np.ndarray, coh: np.ndarray, fmin: float | None, fmax: float | None, coh_min: float,
    fs: float | None = None,
) -> np.ndarray:
    """Indices of the longest contiguous run with coherence >= coh_min in [fmin, fmax]."""
    check_band(float(fs) if fs is not None else 2 * float(f[-1]), fmin, fmax, coh_min)
    ok = (f >= (fmin if fmin is not None else 0.0) * (1 - 1e-12))
    ok &= f <= (fmax if fmax is not None else np.inf)
    ok &= coh >= coh_min
    ok &= f > 0
    edges = np.diff(np.concatenate([[0], ok.astype(np.int8), [0]]))
    starts, stops = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)
    best = (0, 0)
    if starts.size:
        k = int(np.argmax(stops - starts))
        best = (int(starts[k]), int(stops[k]))
    if best[1] - best[0] < 5:
        raise RecordError(
            f"fewer than 5 coherent frequencies (coherence >= {coh_min}) in the band "
            f"[{fmin}, {fmax}] Hz: no fit possible"
        )
    return np.arange(*best)


@dataclass(frozen=True)
class RayleighFit:
    """Rayleigh-wave speed from the cross-spectrum phase.

    Attributes
    ----------
    speed, speed_std : float
        Fitted c_R and its standard error [m/s].
    f_lo, f_hi : float
        Band used [Hz].
    phase_velocity_f_hz, phase_velocity : ndarray
        Frequency-wise c(f) = -2 pi f dr / phi(f) over the band [Hz, m/s] (dispersion).
    kr_min : float
        Smallest k_R r1 in the band [-].
    """

    speed: float
    speed_std: float
    f_lo: float
    f_hi: float
    phase_velocity_f_hz: np.ndarray
    phase_velocity: np.ndarray
    kr_min: float

    def summary(self) -> dict:
        """JSON-ready scalars."""
        d = asdict(self)
        d.pop("phase_velocity_f_hz")
        d.pop("phase_velocity")
        return d


def check_distances(r1: float, r2: float) -> None:
    """Require finite distances 0 < r1 < r2 [m] (input nearer than output); RecordError else."""
    if not (np.isfinite(r1) and np.isfinite(r2) and r1 > 0):
        raise RecordError(f"distances must be finite and > 0 [m], got {r1}, {r2}")
    if not r2 > r1:
        raise RecordError(
            f"distances must increase from the input to the output record: got {r1} m then "
            f"{r2} m"
        )


def _kr_warn(kr: float, kr_min: float, what: str) -> None:
    if kr < kr_min:
        warnings.warn(
            f"{what}: k_R r1 = {kr:.3g} < {kr_min:g} at the low end of the band; the far-field "
            "forms (phase -k_R r, r^-n spreading) are approximate there", GroundWarning,
            stacklevel=3,
        )


def fit_rayleigh_speed(
    cs: CrossSpectra,
    distances: tuple[float, float],
    fmin: float | None = None,
    fmax: float | None = None,
    coherence_min: float = 0.8,
    kr_min: float = 2.0,
) -> RayleighFit:
    """Rayleigh-wave speed from the unwrapped, coherence-weighted cross-spectrum phase.

    Parameters
    ----------
    cs : CrossSpectra
        Spectra of the near (x) and far (y) records.
    distances : (float, float)
        Source distances r1 < r2 of the two records [m].
    fmin, fmax : float, optional
        Band limits [Hz]; the longest contiguous run with coherence >= ``coherence_min`` inside
        them is used.
    coherence_min : float
        Coherence threshold [-].
    kr_min : float
        Warn (:class:`GroundWarning`) when k_R r1 falls below it in the band [-].

    Returns
    -------
    RayleighFit

    Raises
    ------
    RecordError
        Non-increasing distances, no coherent band, or a resolution too coarse to unwrap.
    """
    r1, r2 = map(float, distances)
    check_distances(r1, r2)
    est = frf_estimates(cs)
    idx = _band(cs.f_hz, est.coherence, fmin, fmax, coherence_min, cs.fs)
    f = cs.f_hz[idx]
    phase = np.unwrap(np.angle(cs.sxy[idx]))
    sig = np.maximum(est.rel_std[idx], 1e-6)
    w = 1 / sig**2
    dr = r2 - r1
    # fix the 2 pi m ambiguity of the unwrapped phase with the line through the origin
    m = np.arange(-200, 201)[:, None]
    ph_all = phase[None, :] + 2 * np.pi * m                       # (nm, nf)
    slopes = (ph_all * (w * f)).sum(axis=1) / np.sum(w * f * f)
    resid = (w * (ph_all - slopes[:, None] * f) ** 2).sum(axis=1)
    resid[slopes >= 0] = np.inf
    if not np.isfinite(resid).any():
        raise RecordError("cross-spectrum phase does not decrease with frequency: the output "
                          "record does not lag the input (check the order near, far)")
    k = int(np.argmin(resid))
    res, s, ph = float(resid[k]), float(slopes[k]), ph_all[k]
    dof = max(f.size - 1, 1)
    s_std = np.sqrt(max(res / dof, 1.0) / np.sum(w * f * f))
    c = -2 * np.pi * dr / s
    # the phase step per bin must stay below pi for the unwrapping to be valid
    df = float(np.median(np.diff(f)))
    if df * dr / c > 0.5:
        raise RecordError(
            f"frequency resolution {df:.3g} Hz too coarse to unwrap a delay of {dr / c:.3g} s: "
            f"use a resolution below {0.5 * c / dr:.3g} Hz"
        )
    kr = 2 * np.pi * f[0] * r1 / c
    _kr_warn(kr, kr_min, "Rayleigh speed")
    with np.errstate(divide="ignore"):
        cf = -2 * np.pi * f * dr / ph
    return RayleighFit(float(c), float(c * s_std / abs(s)), float(f[0]), float(f[-1]), f, cf,
                       float(kr))


@dataclass(frozen=True)
class AttenuationFit:
    """Amplitude decay |H| = (r1/r2)^n exp(-alpha(f) dr), alpha = zeta w / c_R.

    Attributes
    ----------
    n, n_std : float
        Geometric spreading exponent (fitted, or stated with std 0) [-].
    n_fitted : bool
        Whether n was fitted.
    damping_ratio, damping_ratio_std : float
        Rayleigh-wave damping ratio zeta_R [-] (mu* = mu (1 + 2 i zeta)).
    alpha_per_hz : float
        alpha / f = 2 pi zeta / c_R [1/(m Hz)]; alpha(f) = alpha_per_hz * f [1/m].
    f_lo, f_hi : float
        Band used [Hz].
    estimator : str
        Amplitude estimator used ("Hv", "H1", "H2" or "paper" = sqrt(S_yy/S_xx)).
    """

    n: float
    n_std: float
    n_fitted: bool
    damping_ratio: float
    damping_ratio_std: float
    alpha_per_hz: float
    f_lo: float
    f_hi: float
    estimator: str

    def alpha(self, f_hz: float | np.ndarray) -> np.ndarray:
        """Bornitz attenuation coefficient alpha(f) [1/m]."""
        return self.alpha_per_hz * np.asarray(f_hz, dtype=float)

    def summary(self) -> dict:
        """JSON-ready scalars."""
        return asdict(self)


def fit_attenuation(
    cs: CrossSpectra,
    distances: tuple[float, float],
    rayleigh: RayleighFit,
    n: float | None = None,
    fmin: float | None = None,
    fmax: float | None = None,
    coherence_min: float = 0.8,
    estimator: str = "Hv",
    kr_min: float = 2.0,
    noise_ratio: float = 1.0,
) -> AttenuationFit:
    """Geometric spreading and material damping from the amplitude decay (Bornitz 1931).

    Fits ``ln|H(f)| = -n ln(r2/r1) - (2 pi zeta dr / c_R) f`` by weighted least squares
    (weights from the coherence), with ``n`` fitted or stated.

    Parameters
    ----------
    cs : CrossSpectra
    distances : (float, float)
        r1 < r2 [m].
    rayleigh : RayleighFit
        Rayleigh speed (enters zeta = alpha c_R / w, its uncertainty is propagated).
    n : float, optional
        Stated spreading exponent [-] (0.5 point source); ``None`` fits it.
    fmin, fmax, coherence_min, kr_min
        As :func:`fit_rayleigh_speed`.
    estimator : {"Hv", "H1", "H2", "paper"}
        Amplitude estimator, see :func:`frf_from_spectra` (corrected for the delay bias).
    noise_ratio : float
        Noise-PSD ratio N_far/N_near of the ``"Hv"`` estimator [-].

    Returns
    -------
    AttenuationFit
    """
    r1, r2 = map(float, distances)
    check_distances(r1, r2)
    est = frf_estimates(cs)
    idx = _band(cs.f_hz, est.coherence, fmin, fmax, coherence_min, cs.fs)
    f = cs.f_hz[idx]
    bias = cs.delay_bias((r2 - r1) / rayleigh.speed)
    h = frf_from_spectra(cs.sxx[idx], cs.syy[idx], cs.sxy[idx], estimator, noise_ratio, bias)
    y = np.log(np.abs(h))
    w = 1 / np.maximum(est.rel_std[idx], 1e-6) ** 2
    lr = np.log(r2 / r1)
    dr = r2 - r1
    if n is None:
        a_mat = np.column_stack([np.ones_like(f), f])
        sw = np.sqrt(w)
        coef, *_ = np.linalg.lstsq(a_mat * sw[:, None], y * sw, rcond=None)
        resid = y - a_mat @ coef
        dof = max(f.size - 2, 1)
        cov = np.linalg.inv((a_mat * w[:, None]).T @ a_mat) * max(
            float(np.sum(w * resid**2)) / dof, 1.0)
        a, b = coef
        n_val, n_std = -a / lr, np.sqrt(cov[0, 0]) / lr
        b_std = np.sqrt(cov[1, 1])
    else:
        yy = y + n * lr
        b = np.sum(w * f * yy) / np.sum(w * f * f)
        resid = yy - b * f
        dof = max(f.size - 1, 1)
        b_std = np.sqrt(max(float(np.sum(w * resid**2)) / dof, 1.0) / np.sum(w * f * f))
        n_val, n_std = float(n), 0.0
    c, c_std = rayleigh.speed, rayleigh.speed_std
    zeta = -b * c / (2 * np.pi * dr)
    zeta_std = np.hypot(b_std * c / (2 * np.pi * dr), b * c_std / (2 * np.pi * dr))
    _kr_warn(2 * np.pi * f[0] * r1 / c, kr_min, "attenuation")
    return AttenuationFit(float(n_val), float(n_std), n is None, float(zeta), float(zeta_std),
                          float(-b / dr), float(f[0]), float(f[-1]), estimator)


def soil_from_fits(
    rayleigh: RayleighFit, attenuation: AttenuationFit, density: float, poisson_ratio: float
) -> dict:
    """Shear-wave speed, shear modulus and damping ratio from the fitted Rayleigh wave.

    Parameters
    ----------
    rayleigh, attenuation : RayleighFit, AttenuationFit
    density : float
        Assumed soil density rho [kg/m^3].
    poisson_ratio : float
        Assumed Poisson ratio nu [-] (c_R/c_s depends weakly on it: 0.874-0.955 for 0-0.5).

    Returns
    -------
    dict
        ``shear_wave_speed`` [m/s], ``shear_modulus`` [Pa], their standard errors, and
        ``shear_damping`` [-] (= zeta_R, exact for zeta_p = zeta_s), with the assumptions.
    """
    check_density(density)
    check_poisson_ratio(poisson_ratio)
    ratio = rayleigh_speed_ratio(poisson_ratio)
    cs = rayleigh.speed / ratio
    cs_std = rayleigh.speed_std / ratio
    g = density * cs**2
    return {
        "assumed_density": density,
        "assumed_poisson_ratio": poisson_ratio,
        "rayleigh_to_shear_speed_ratio": ratio,
        "shear_wave_speed": cs,
        "shear_wave_speed_std": cs_std,
        "shear_modulus": g,
        "shear_modulus_std": 2 * g * cs_std / cs,
        "shear_damping": attenuation.damping_ratio,
        "shear_damping_std": attenuation.damping_ratio_std,
    }


# ------------------------------------------------------------------ half-space Green-ratio fit
@dataclass(frozen=True)
class GreenRatioFit:
    """Soil from the ratio of the exact half-space Green's functions at the two distances.

    Model ``H(f) = (r1/r2)^(n - 1/2) G(r2, f) / G(r1, f)`` with ``G`` the vertical surface
    receptance of a homogeneous half-space (:func:`~frequency.ground.halfspace.normalized_green`)
    for a Rayleigh speed c_R, a damping ratio zeta (= zeta_s = zeta_p) and the assumed Poisson
    ratio; ``n = 1/2`` is the point load itself (``n`` is the far-field spreading exponent).

    Attributes
    ----------
    speed, speed_std : float
        Elastic Rayleigh-wave speed c_R and its standard error [m/s].
    shear_wave_speed, shear_wave_speed_std : float
        c_s = c_R / (c_R/c_s)(nu) [m/s].
    damping_ratio, damping_ratio_std : float
        Hysteretic damping ratio zeta [-] (mu* = mu (1 + 2 i zeta)).
    n, n_std : float
        Far-field spreading exponent [-] (fitted, or stated with std 0).
    n_fitted : bool
        Whether n was fitted.
    level : float
        Confidence level of the intervals [-].
    speed_interval, damping_interval, n_interval : tuple of float
        Two-sided intervals at ``level`` (Student t with ``groups - 1`` degrees of freedom)
        [m/s], [-], [-].
    correlation_damping_n : float
        Correlation coefficient of the zeta and n estimates [-] (0 when n is stated).
    poisson_ratio : float
        Poisson ratio, stated or fitted [-].
    chi2_dof : float
        Weighted residual sum of squares per degree of freedom [-] (about 1 when the
        half-space model holds; the weights are the random errors of |H| and phase).
    uncertainty : str
        ``"jackknife"`` (delete-a-group over ``groups`` contiguous blocks of Welch segments) or
        ``"least-squares"`` (covariance scaled by chi2_dof, when no groups are kept); either
        with :data:`SYSTEMATIC_FLOOR` added in quadrature.
    groups : int
        Jackknife groups [-].
    f_lo, f_hi : float
        Band used [Hz].
    kr_min : float
        k_R r1 at the low end of the band [-].
    estimator : str
        FRF estimator (see :func:`frf_from_spectra`).
    noise_ratio : float
        N_far/N_near of the ``"Hv"`` estimator [-].
    poisson_ratio_std : float
        Standard error of a fitted Poisson ratio [-] (0 when stated).
    poisson_fitted : bool
        Whether nu was fitted.
    poisson_interval : tuple of float
        Interval of nu at ``level`` [-].
    """

    speed: float
    speed_std: float
    shear_wave_speed: float
    shear_wave_speed_std: float
    damping_ratio: float
    damping_ratio_std: float
    n: float
    n_std: float
    n_fitted: bool
    level: float
    speed_interval: tuple[float, float]
    damping_interval: tuple[float, float]
    n_interval: tuple[float, float]
    correlation_damping_n: float
    poisson_ratio: float
    chi2_dof: float
    uncertainty: str
    groups: int
    f_lo: float
    f_hi: float
    kr_min: float
    estimator: str
    noise_ratio: float
    poisson_ratio_std: float = 0.0
    poisson_fitted: bool = False
    poisson_interval: tuple[float, float] = (0.0, 0.0)

    def summary(self) -> dict[str, object]:
        """JSON-ready scalars."""
        d = asdict(self)
        for k in ("speed_interval", "damping_interval", "n_interval", "poisson_interval"):
            d[k] = list(d[k])
        return d


#: Largest credible Rayleigh-wave speed [m/s]: c_R < 0.955 c_s and c_s < 4000 m/s even in
#: unweathered granite or basalt (Richart, Hall & Woods 1970, ch. 6; Kramer 1996, ch. 6).
MAX_RAYLEIGH_SPEED = 5000.0

#: Systematic floor added in quadrature to the jackknife errors of :func:`fit_green_ratio`:
#: relative for c_R and zeta, absolute for n. Measured on records with 100 dB signal-to-noise
#: ratio (soft soil 8/24 m, 0.25-1 Hz resolution): errors 5e-6..8e-6, 4e-4..1.4e-3, 8e-4..3.7e-3.
SYSTEMATIC_FLOOR: dict[str, float] = {"speed": 1e-5, "damping_ratio": 2e-3, "n": 5e-3}


def check_poisson_ratio(nu: float) -> None:
    """Require a Poisson ratio in (-1, 0.5) [-]; FitInputError else."""
    if not (np.isfinite(nu) and -1.0 < nu < 0.5):
        raise FitInputError(f"Poisson ratio must lie in (-1, 0.5) [-], got {nu}")


def welch_kernel_moment(window: str, nperseg: int, fs: float) -> float:
    """Second moment m2 of the Welch spectral kernel |W(f)|^2 / int |W|^2 [Hz^2].

    By Parseval, ``int f^2 |W|^2 df / int |W|^2 df = int w'(t)^2 dt / (4 pi^2 int w^2 dt)``;
    1 / (3 T^2) for a Hann window of length T (kernel rms width 0.58 bins).
    """
    w = signal.get_window(window, nperseg)
    dw = np.diff(np.concatenate([[0.0], w, [0.0]])) * fs
    return float(np.sum(dw * dw) / fs / (4 * np.pi**2 * np.sum(w * w) / fs))


def _log_green_ratio(
    f: np.ndarray, r1: float, r2: float, c_r: float, zeta: float, nu: float, accuracy: float,
    m2: float = 0.0, shift_s: float = 0.0,
) -> np.ndarray:
    """Complex ln H of the half-space as a Welch estimate sees it, c_R elastic, zeta_s = zeta_p.

    With ``m2 = 0``: ln(G(r2)/G(r1)). Otherwise the expected Welch estimate for a smooth
    source spectrum, ``H_w = (N + m2 N''/2) / (D + m2 D''/2)`` with ``N = conj(G1) G2
    exp(i w shift)`` (the pre-aligned cross-spectrum) and ``D = |G1|^2``, second derivatives by
    differences over the (uniform) bins ``f`` extended by one bin each side; ``m2`` from
    :func:`welch_kernel_moment` [Hz^2], ``shift_s`` the pre-alignment [s].
    """
    soil = Soil(c_r / rayleigh_speed_ratio(nu), 1.0, poisson_ratio=nu, shear_damping=zeta,
                compression_damping=zeta)
    if m2 <= 0 or f.size < 3:
        a = 2 * np.pi * f / soil.shear_wave_speed
        w = normalized_green(np.concatenate([a * r1, a * r2]), *soil.ratios(),
                             accuracy=accuracy)
        return np.log(r1 / r2) + np.log(w[f.size:] / w[: f.size])
    df = float(f[1] - f[0])
    lo = [f[0] - df] if f[0] - df > 0 else []
    fe = np.concatenate([lo, f, [f[-1] + df]])
    a = 2 * np.pi * fe / soil.shear_wave_speed
    w = normalized_green(np.concatenate([a * r1, a * r2]), *soil.ratios(), accuracy=accuracy)
    g1, g2 = w[: fe.size] / r1, w[fe.size:] / r2
    num = np.conj(g1) * g2 * np.exp(2j * np.pi * fe * shift_s)
    den = np.abs(g1) ** 2
    d2n = np.zeros_like(num)
    d2d = np.zeros_like(den)
    d2n[1:-1] = (num[2:] - 2 * num[1:-1] + num[:-2]) / df**2
    d2d[1:-1] = (den[2:] - 2 * den[1:-1] + den[:-2]) / df**2
    if not lo:  # first bin without a left neighbour: its neighbour's curvature
        d2n[0], d2d[0] = d2n[1], d2d[1]
    hw = (num + 0.5 * m2 * d2n) / (den + 0.5 * m2 * d2d) * np.exp(-2j * np.pi * fe * shift_s)
    return np.log(hw[len(lo): len(lo) + f.size])


def fit_green_ratio(
    cs: CrossSpectra,
    distances: tuple[float, float],
    poisson_ratio: float | None,
    start: tuple[float, float],
    n: float | None = None,
    fmin: float | None = None,
    fmax: float | None = None,
    coherence_min: float = 0.8,
    estimator: str = "Hv",
    noise_ratio: float = 1.0,
    level: float = 0.95,
    accuracy: float = 0.5,
    smoothing: bool = True,
) -> GreenRatioFit:
    """Fit c_R, zeta (and n) to the measured FRF with the exact half-space Green's function.

    Minimises ``sum (ln|H_d| - ln|H_m|)^2 / s^2 + (arg(H_d / H_m))^2 / s^2`` over the coherent
    band, ``s = sqrt(1 - g^2) / (|g| sqrt(2 n_d))`` the random error of |H| and of the phase
    (Bendat & Piersol 2010, eq. 9.52), with ``scipy.optimize.least_squares`` from ``start``.
    Near field, body waves and the dispersion of the damped Rayleigh pole are in the model, so
    the whole coherent band is used; only the half-space itself (homogeneous, point source,
    zeta_p = zeta_s, the assumed nu) is assumed.

    Parameters
    ----------
    cs : CrossSpectra
        Spectra of the near (x) and far (y) records (with ``groups`` for the jackknife).
    distances : (float, float)
        Source distances r1 < r2 [m].
    poisson_ratio : float or None
        Stated Poisson ratio nu in (-1, 0.5) [-]; ``None`` fits it in [0, 0.49] (the near
        field determines it: measured chi2/dof 1.05 at the true nu = 1/3 against 3.8 at 0.33
        and 160 at 0.30, with 1 % noise at 8/24 m).
    start : (float, float)
        Starting c_R [m/s] (e.g. :func:`fit_rayleigh_speed`) and zeta [-].
    n : float, optional
        Stated far-field spreading exponent (0.5 the point load); ``None`` fits it.
    fmin, fmax, coherence_min
        As :func:`fit_rayleigh_speed`.
    estimator : str
        FRF estimator, :func:`frf_from_spectra` (default ``"Hv"``).
    noise_ratio : float
        N_far/N_near for ``"Hv"`` [-].
    level : float
        Confidence level of the reported intervals [-].
    accuracy : float
        Node-count scale of :func:`normalized_green` (0.5: about 1e-6 relative).
    smoothing : bool
        Model the Welch kernel's smoothing of H to second order (``_log_green_ratio``); the
        bias it removes grows with (resolution)^2 and with the curvature of H.

    Returns
    -------
    GreenRatioFit

    Raises
    ------
    FitInputError
        Bad options or a fit that does not converge.
    """
    from scipy import optimize, stats

    r1, r2 = map(float, distances)
    check_distances(r1, r2)
    if poisson_ratio is not None:
        check_poisson_ratio(poisson_ratio)
    if n is not None and not (np.isfinite(n) and n >= 0):
        raise FitInputError(f"spreading exponent n must be >= 0 [-], got {n}")
    if not 0 < level < 1:
        raise FitInputError(f"confidence level must lie in (0, 1), got {level}")
    est = frf_estimates(cs)
    idx = _band(cs.f_hz, est.coherence, fmin, fmax, coherence_min, cs.fs)
    f = cs.f_hz[idx]
    c0, z0 = float(start[0]), float(np.clip(start[1], 1e-3, 0.3))
    bias = cs.delay_bias((r2 - r1) / c0)
    m2 = welch_kernel_moment(cs.window, cs.nperseg, cs.fs) if smoothing else 0.0

    def data(sxx: np.ndarray, syy: np.ndarray, sxy: np.ndarray) -> np.ndarray:
        return frf_from_spectra(sxx, syy, sxy, estimator, noise_ratio, bias)

    hd = data(cs.sxx[idx], cs.syy[idx], cs.sxy[idx])
    sw = 1.0 / np.maximum(est.rel_std[idx], 1e-6)
    lr = np.log(r1 / r2)
    # parameters: c_R / c0, zeta, [n], [nu]
    names = ["speed", "damping_ratio"] + (["n"] if n is None else []) + (
        ["nu"] if poisson_ratio is None else [])
    k_n = names.index("n") if n is None else -1
    k_nu = names.index("nu") if poisson_ratio is None else -1
    n_stated = 0.5 if n is None else float(n)
    nu_stated = 0.3 if poisson_ratio is None else float(poisson_ratio)
    cache: dict[tuple[float, float, float], np.ndarray] = {}

    def model(p: np.ndarray) -> np.ndarray:
        nu = float(p[k_nu]) if k_nu >= 0 else nu_stated
        key = (float(p[0]), float(p[1]), nu)
        if key not in cache:
            cache[key] = _log_green_ratio(f, r1, r2, key[0] * c0, key[1], nu, accuracy, m2,
                                          cs.shift / cs.fs)
        return cache[key] + ((p[k_n] if k_n >= 0 else n_stated) - 0.5) * lr

    def resid(p: np.ndarray, h: np.ndarray = hd) -> np.ndarray:
        lm = model(p)
        return np.concatenate([(np.log(np.abs(h)) - lm.real) * sw,
                               np.angle(h * np.exp(-lm)) * sw])

    table = {"speed": (1.0, 0.7, 1.4, 0.01, 1e-5), "damping_ratio": (z0, 0.0, 0.45, 0.01, 1e-5),
             "n": (0.5, -np.inf, np.inf, 0.1, 1e-3), "nu": (0.3, 0.0, 0.49, 0.05, 1e-4)}
    p0, lo, hi, scale, steps = (np.array([table[k][i] for k in names]) for i in range(5))

    def jac(p: np.ndarray, h: np.ndarray = hd) -> np.ndarray:
        base = resid(p, h)
        cols = []
        for k in range(p.size):
            q = p.copy()
            q[k] += steps[k] if q[k] + steps[k] <= hi[k] else -steps[k]
            cols.append((resid(q, h) - base) / (q[k] - p[k]))
        return np.column_stack(cols)

    sol = optimize.least_squares(resid, p0, jac=jac, bounds=(lo, hi), x_scale=scale,
                                 xtol=1e-10, ftol=1e-12, gtol=1e-10)
    if not sol.success:
        raise FitInputError(f"half-space fit did not converge ({sol.message})")
    p = sol.x
    if sol.active_mask[0] != 0 or sol.active_mask[1] > 0:
        raise FitInputError(
            f"half-space fit stopped at a bound (c_R = {p[0] * c0:.4g} m/s of the start "
            f"{c0:.4g} m/s within x0.7..1.4, zeta = {p[1]:.3g} of 0..0.45): the records do not "
            "look like one surface wave on a half-space"
        )
    j = jac(p)
    dof = max(2 * f.size - p.size, 1)
    chi2 = float(np.sum(sol.fun**2)) / dof
    jinv = np.linalg.pinv(j)
    groups = cs.groups
    if groups is not None and groups.counts.size >= 3:
        sxx_b, syy_b, sxy_b = groups.leave_one_out()
        deltas = np.array([-jinv @ resid(p, data(a[idx], b[idx], c[idx]))
                           for a, b, c in zip(sxx_b, syy_b, sxy_b)])
        ng = deltas.shape[0]
        dd = deltas - deltas.mean(axis=0)
        cov = (ng - 1) / ng * dd.T @ dd
        method, tq = "jackknife", float(stats.t.ppf(0.5 + level / 2, ng - 1))
    else:
        ng = 0
        cov = np.linalg.inv(j.T @ j) * max(chi2, 1.0)
        method, tq = "least-squares", float(stats.norm.ppf(0.5 + level / 2))
    # floor of the spectral estimate itself (Welch leakage and smoothing beyond 2nd order),
    # measured on noise-free synthetic records (docs/ground.md, section 4.2)
    floor = {"speed": SYSTEMATIC_FLOOR["speed"], "damping_ratio":
             SYSTEMATIC_FLOOR["damping_ratio"] * p[1], "n": SYSTEMATIC_FLOOR["n"], "nu": 0.0}
    cov = cov + np.diag([floor[k] ** 2 for k in names])
    std = np.sqrt(np.diag(cov))
    c_r, c_std = float(p[0] * c0), float(std[0] * c0)
    zeta, z_std = float(p[1]), float(std[1])
    n_val, n_std = (float(p[k_n]), float(std[k_n])) if k_n >= 0 else (n_stated, 0.0)
    corr = float(cov[1, k_n] / (std[1] * std[k_n])) if k_n >= 0 and std[k_n] > 0 else 0.0
    nu_val = float(p[k_nu]) if k_nu >= 0 else nu_stated
    nu_std = float(std[k_nu]) if k_nu >= 0 else 0.0
    ratio = rayleigh_speed_ratio(nu_val)
    grad = np.zeros(p.size)
    grad[0] = c0 / ratio
    if k_nu >= 0:  # c_s = c_R / ratio(nu): d ratio / d nu by central difference
        h = 1e-5
        dr = (rayleigh_speed_ratio(nu_val + h) - rayleigh_speed_ratio(nu_val - h)) / (2 * h)
        grad[k_nu] = -c_r * dr / ratio**2
    cs_std = float(np.sqrt(grad @ cov @ grad))
    return GreenRatioFit(
        c_r, c_std, c_r / ratio, cs_std, zeta, z_std, n_val, n_std, k_n >= 0, level,
        (c_r - tq * c_std, c_r + tq * c_std), (zeta - tq * z_std, zeta + tq * z_std),
        (n_val - tq * n_std, n_val + tq * n_std), corr, nu_val, chi2, method, ng,
        float(f[0]), float(f[-1]), float(2 * np.pi * f[0] * r1 / c_r), estimator,
        float(noise_ratio), nu_std, k_nu >= 0, (nu_val - tq * nu_std, nu_val + tq * nu_std),
    )


@dataclass(frozen=True)
class SoilEstimate:
    """Everything :func:`estimate_soil` fitted from one pair of records.

    Attributes
    ----------
    spectra : CrossSpectra
        Spectra of the records pre-aligned on the Rayleigh delay.
    rayleigh : RayleighFit
        Far-field phase fit (start of the half-space fit; phase velocity c(f)).
    bornitz : AttenuationFit or None
        The paper's far-field form r^-n exp(-alpha r) (Bornitz 1931), reported beside the
        default; ``None`` when it gave a physically impossible n < 0 or zeta < 0 (warning).
    green : GreenRatioFit
        The default estimate (exact half-space Green's-function ratio).
    warnings : list of str
        Doubts about the result (also issued as :class:`GroundWarning`).
    """

    spectra: CrossSpectra
    rayleigh: RayleighFit
    bornitz: AttenuationFit | None
    green: GreenRatioFit
    warnings: list[str]

    def frf_table(self, unit: str) -> dict[str, np.ndarray]:
        """Columns of ``frf.csv``: auto-spectra [``unit``^2/Hz], FRF estimators, coherence."""
        cs, est = self.spectra, frf_estimates(self.spectra)
        u2 = psd_unit(unit)
        return {
            "f [Hz]": cs.f_hz,
            f"S_xx [{u2}]": cs.sxx,
            f"S_yy [{u2}]": cs.syy,
            "H2_paper_Syy_over_Sxx [-]": est.h2_paper,
            "H1_re [-]": est.h1.real, "H1_im [-]": est.h1.imag,
            "H2_re [-]": est.h2.real, "H2_im [-]": est.h2.imag,
            "coherence [-]": est.coherence,
            "rel_std [-]": est.rel_std,
        }

    def phase_velocity_table(self) -> dict[str, np.ndarray]:
        """Columns of ``phase_velocity.csv``: phase velocity c(f) of the far-field fit [m/s]."""
        ray = self.rayleigh
        return {"f [Hz]": ray.phase_velocity_f_hz, "phase_velocity [m/s]": ray.phase_velocity}

    def summary(self, x: Record, y: Record, distances: tuple[float, float], unit: str,
                overlap: float, density: float, source: str,
                notes: list[str]) -> dict[str, Any]:
        """Content of ``summary.json``: records, Welch settings, the fits, soil moduli.

        Parameters
        ----------
        x, y : Record
            Near and far records.
        distances : (float, float)
            Distances of the records [m].
        unit : str
            Unit of the records.
        overlap : float
            Welch segment overlap [-].
        density : float
            Soil density assumed for the shear modulus [kg/m^3].
        source : str
            Where the density and Poisson ratio came from.
        notes : list of str
            Warnings.
        """
        cs, gr, att = self.spectra, self.green, self.bornitz
        soil: dict[str, object] = dict(soil_moduli(gr, density))
        soil["assumptions_source"] = source
        return {
            "records": {"near": x.name, "far": y.name, "fs_hz": x.fs, "samples": x.data.size,
                        "duration_s": x.duration, "unit": unit},
            "distances_m": list(distances),
            "welch": {"window": cs.window, "nperseg": cs.nperseg, "overlap": overlap,
                      "averages": cs.n_averages, "resolution_hz": x.fs / cs.nperseg,
                      "far_record_advanced_samples": cs.shift},
            "units": {"speed": "m/s", "damping_ratio": "-", "n": "-", "f": "Hz",
                      "shear_modulus": "Pa", "density": "kg/m^3", "alpha_per_hz": "1/(m Hz)"},
            "estimate": gr.summary(),
            "rayleigh_phase_fit": self.rayleigh.summary(),
            "bornitz_far_field_fit": None if att is None else att.summary(),
            "soil": soil,
            "damping_convention": "damping ratio zeta: mu* = mu (1 + 2 i zeta); loss factor "
                                  "2 zeta",
            "warnings": notes,
        }

    def write(self, out: Path, x: Record, y: Record, distances: tuple[float, float],
              unit: str, overlap: float, density: float, source: str,
              notes: list[str], *, provenance: dict[str, Any] | None = None) -> list[Path]:
        """Write ``frf.csv``, ``phase_velocity.csv`` and ``summary.json`` into ``out``.

        Parameters are those of :meth:`summary`; ``provenance``
        (:func:`frequency.outputs.provenance`) opens ``summary.json``, which ends with the
        ``files`` list. Returns the paths.
        """
        written = [files.write_csv(out / "frf.csv", self.frf_table(unit)),
                   files.write_csv(out / "phase_velocity.csv", self.phase_velocity_table())]
        summary = {**(provenance or {}),
                   **self.summary(x, y, distances, unit, overlap, density, source, notes)}
        summary["files"] = outputs.describe_files(written + [out / "summary.json"])
        written.append(files.write_json(out / "summary.json", summary))
        return written


def estimate_soil(
    x: Record,
    y: Record,
    distances: tuple[float, float],
    poisson_ratio: float | None,
    n: float | None = None,
    fmin: float | None = None,
    fmax: float | None = None,
    coherence_min: float = 0.8,
    estimator: str = "Hv",
    noise_ratio: float = 1.0,
    resolution_hz: float = 0.5,
    window: str = "hann",
    overlap: float = 0.5,
    kr_min: float = 2.0,
    level: float = 0.95,
    chi2_max: float = 3.0,
) -> SoilEstimate:
    """Rayleigh speed, damping ratio and spreading from a near and a far record.

    Steps: (1) Welch spectra and the far-field phase fit give a first c_R; (2) the far record
    is advanced by the delay ``(r2 - r1)/c_R`` and the spectra recomputed (no time-delay bias);
    (3) phase fit again, Bornitz fit, and the default :func:`fit_green_ratio` with jackknife
    intervals; (4) physical checks.

    Parameters
    ----------
    x, y : Record
        Near and far records (same rate and length, any kinematic quantity, the same for both).
    distances : (float, float)
        r1 < r2 [m].
    poisson_ratio : float or None
        Stated Poisson ratio in (-1, 0.5) [-]; ``None`` fits it.
    n : float, optional
        Stated spreading exponent >= 0 [-]; ``None`` fits it.
    fmin, fmax : float, optional
        Band limits, 0 <= fmin < fmax <= fs/2 [Hz].
    coherence_min : float
        Coherence threshold in (0, 1] [-].
    estimator, noise_ratio
        FRF estimator and N_far/N_near, :func:`frf_from_spectra`.
    resolution_hz, window, overlap
        Welch settings, :func:`cross_spectra`.
    kr_min : float
        Warn when the Bornitz band reaches below k_R r1 = kr_min [-].
    level : float
        Confidence level of the intervals [-].
    chi2_max : float
        Warn when the half-space fit has chi2/dof above this [-].

    Returns
    -------
    SoilEstimate

    Raises
    ------
    FitInputError
        Bad options, identical records, a far record not weaker than the near one (swapped),
        no measurable delay (c_R above :data:`MAX_RAYLEIGH_SPEED`), or a fitted n < 0.
    RecordError
        Records that cannot be analysed (lengths, rates, too short, no coherent band).
    """
    r1, r2 = map(float, distances)
    check_distances(r1, r2)
    if poisson_ratio is not None:
        check_poisson_ratio(poisson_ratio)
    if n is not None and not (np.isfinite(n) and n >= 0):
        raise FitInputError(f"spreading exponent n must be >= 0 [-], got {n}")
    check_pair(x, y)
    check_band(x.fs, fmin, fmax, coherence_min)
    if np.array_equal(x.data, y.data):
        raise FitInputError(
            f"near and far records are identical ({x.name}, {y.name}): the same file twice? "
            "There is no delay or decay to fit"
        )
    notes: list[str] = []
    cs0 = cross_spectra(x, y, resolution_hz=resolution_hz, window=window, overlap=overlap,
                        jackknife_groups=0)
    # first pass: the delay lowers the coherence by b^2 before the alignment
    c0_min = 0.5 * coherence_min
    idx = _band(cs0.f_hz, frf_estimates(cs0).coherence, fmin, fmax, c0_min, cs0.fs)
    h0 = np.abs(frf_from_spectra(cs0.sxx[idx], cs0.syy[idx], cs0.sxy[idx], estimator,
                                 noise_ratio))
    med = float(np.median(h0))
    if not med < 1:
        raise FitInputError(
            f"the far record {y.name} is not weaker than the near record {x.name} over "
            f"{cs0.f_hz[idx[0]]:g}-{cs0.f_hz[idx[-1]]:g} Hz (median |H| = {med:.3g} >= 1): "
            "records swapped, or not the same wave"
        )
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", GroundWarning)
        ray0 = fit_rayleigh_speed(cs0, (r1, r2), fmin, fmax, c0_min, kr_min)
    if not (ray0.speed_std < ray0.speed / 3 and ray0.speed <= MAX_RAYLEIGH_SPEED):
        raise FitInputError(
            f"no measurable delay between the records: c_R = {ray0.speed:.3g} +- "
            f"{ray0.speed_std:.2g} m/s over {ray0.f_lo:g}-{ray0.f_hi:g} Hz (above "
            f"{MAX_RAYLEIGH_SPEED:g} m/s, faster than surface waves in any rock: a copy of one "
            "record?)"
        )
    cs = cross_spectra(x, y, resolution_hz=resolution_hz, window=window, overlap=overlap,
                       align_delay=(r2 - r1) / ray0.speed)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", GroundWarning)
        ray = fit_rayleigh_speed(cs, (r1, r2), fmin, fmax, coherence_min, kr_min)
        bornitz: AttenuationFit | None = fit_attenuation(
            cs, (r1, r2), ray, n, fmin, fmax, coherence_min, estimator, kr_min, noise_ratio)
    notes += [f"far-field fits (start, Bornitz): {w.message}" for w in caught]
    z_start = 0.02
    if bornitz is not None and (bornitz.damping_ratio < 0 or bornitz.n < 0):
        notes.append(
            f"the Bornitz fit gave a physically impossible n = {bornitz.n:.3g}, zeta = "
            f"{bornitz.damping_ratio:.3g}: not reported"
        )
        bornitz = None
    elif bornitz is not None:
        z_start = bornitz.damping_ratio
    green = fit_green_ratio(cs, (r1, r2), poisson_ratio, (ray.speed, z_start), n, fmin, fmax,
                            coherence_min, estimator, noise_ratio, level)
    if not green.speed <= MAX_RAYLEIGH_SPEED:
        raise FitInputError(
            f"fitted c_R = {green.speed:.4g} m/s exceeds {MAX_RAYLEIGH_SPEED:g} m/s, faster "
            "than surface waves in any rock: the records share no measurable delay"
        )
    if green.n_fitted and green.n_interval[1] < 0:
        raise FitInputError(
            f"fitted spreading exponent n = {green.n:.3g} +- {green.n_std:.2g} < 0: the far "
            "record decays less than a plane wave (different sensors, or not the same wave)"
        )
    if green.chi2_dof > chi2_max:
        notes.append(
            f"the records do not fit a homogeneous half-space (chi2/dof = {green.chi2_dof:.3g} "
            f"> {chi2_max:g}; phase velocity {np.min(ray.phase_velocity):.4g}-"
            f"{np.max(ray.phase_velocity):.4g} m/s over the band): a layered site, a source "
            "that is not a point"
            + (", or a wrong Poisson ratio (omit it to fit it)" if poisson_ratio is not None
               else "") + "; c_R, zeta and n are then effective values and the intervals "
            "cover the random errors only"
        )
    if green.damping_ratio <= 1e-9:
        notes.append("fitted damping ratio at its lower bound 0: the decay is within the "
                     "spreading alone; the upper interval limit bounds zeta")
    for note in notes:
        warnings.warn(note, GroundWarning, stacklevel=2)
    return SoilEstimate(cs, ray, bornitz, green, notes)


def soil_moduli(green: GreenRatioFit, density: float) -> dict[str, float]:
    """Shear-wave speed and shear modulus G = rho c_s^2 from the half-space fit.

    Parameters
    ----------
    green : GreenRatioFit
    density : float
        Soil density rho > 0 [kg/m^3].

    Returns
    -------
    dict
        ``shear_wave_speed`` [m/s], ``shear_modulus`` [Pa] and their standard errors,
        ``damping_ratio`` [-], the assumed density [kg/m^3] and Poisson ratio [-].
    """
    check_density(density)
    cs, cs_std = green.shear_wave_speed, green.shear_wave_speed_std
    g = density * cs**2
    return {
        "assumed_density": float(density),
        "assumed_poisson_ratio": green.poisson_ratio,
        "rayleigh_to_shear_speed_ratio": rayleigh_speed_ratio(green.poisson_ratio),
        "shear_wave_speed": cs,
        "shear_wave_speed_std": cs_std,
        "shear_modulus": g,
        "shear_modulus_std": 2 * g * cs_std / cs,
        "shear_damping": green.damping_ratio,
        "shear_damping_std": green.damping_ratio_std,
    }


def check_density(density: float) -> None:
    """Require a finite density > 0 [kg/m^3]; FitInputError else."""
    if not (np.isfinite(density) and density > 0):
        raise FitInputError(f"soil density must be finite and > 0 [kg/m^3], got {density}")


def fit_assumptions(ground: GroundSection, scenario_name: str
                    ) -> tuple[FitAssumptionsSection, str, list[str]]:
    """Density and Poisson ratio of a scenario's ``[ground]`` soil for the half-space fit.

    The top layer's when ``[[ground.layers]]`` are given (with a note); the Poisson ratio from
    the compression-wave speed when that is given (:class:`Soil`).

    Returns
    -------
    FitAssumptionsSection, str, list of str
        The assumptions, where they came from and notes.
    """
    mat = ground.layers[0] if ground.layers else ground
    soil = Soil(mat.shear_wave_speed, mat.density, poisson_ratio=mat.poisson_ratio,
                compression_wave_speed=mat.compression_wave_speed)
    where = "[[ground.layers]][0]" if ground.layers else "[ground]"
    notes = []
    if ground.layers:
        notes.append(f"scenario {scenario_name} has layers: density and Poisson ratio of the top "
                     "layer used for the half-space fit")
    return (FitAssumptionsSection(density=float(soil.density), poisson_ratio=float(soil.nu)),
            f"scenario {scenario_name} {where}", notes)
