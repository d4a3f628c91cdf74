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

Soil properties
---------------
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
fitting band has ``k_R r1`` below ``kr_min``.

References
----------
Bendat, J. S., Piersol, A. G. (2010). Random Data, 4th ed. Wiley.
Bornitz, G. (1931). Ueber die Ausbreitung der von Grosskolbenmaschinen erzeugten
  Bodenschwingungen in die Tiefe. Springer, Berlin.
"""
from __future__ import annotations

import warnings
from dataclasses import asdict, dataclass

import numpy as np
from numpy.typing import ArrayLike
from scipy import signal

from frequency.ground.halfspace import rayleigh_speed_ratio
from frequency.ground.records import Record, RecordError, check_pair

__all__ = [
    "GroundWarning",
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
    """

    f_hz: np.ndarray
    sxx: np.ndarray
    syy: np.ndarray
    sxy: np.ndarray
    n_averages: int
    nperseg: int
    window: str
    fs: float

    def delay_bias(self, delay_s: float) -> float:
        """Time-delay bias factor of the cross-spectrum magnitude for a delay [-].

        A wave reaching y a time ``tau`` after x shares only part of each windowed segment:
        ``|S_xy|`` is reduced by ``b = sum w[k] w[k + m] / sum w[k]^2`` with ``m = tau fs``
        (Bendat & Piersol 2010, sec. 9.1.4); H1 and the coherence are biased low by ``b`` and
        ``b^2``. The Rayleigh-wave delay ``(r2 - r1)/c_R`` fixes ``b``.
        """
        w = signal.get_window(self.window, self.nperseg)
        m = int(round(abs(delay_s) * self.fs))
        if m >= self.nperseg:
            return 0.0
        return float(np.sum(w[: self.nperseg - m] * w[m:]) / np.sum(w * w))


def cross_spectra(
    x: Record,
    y: Record,
    resolution_hz: float | None = None,
    nperseg: int | None = None,
    window: str = "hann",
    overlap: float = 0.5,
    min_averages: int = 8,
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
    if nperseg is None:
        df = 0.5 if resolution_hz is None else float(resolution_hz)
        if not df > 0:
            raise RecordError(f"resolution must be > 0 [Hz], got {df}")
        nperseg = int(round(fs / df))
    if not (0 <= overlap < 1):
        raise RecordError(f"overlap must be in [0, 1), got {overlap}")
    noverlap = int(round(overlap * nperseg))
    n = x.data.size
    nseg = 0 if n < nperseg else 1 + (n - nperseg) // (nperseg - noverlap)
    if nseg < min_averages:
        need = nperseg + (min_averages - 1) * (nperseg - noverlap)
        raise RecordError(
            f"records too short for the requested resolution {fs / nperseg:.4g} Hz: "
            f"{n} samples give {nseg} Welch segments of {nperseg}, need {min_averages} "
            f"({need} samples = {need / fs:.4g} s); coarsen the resolution or record longer"
        )
    f, sxx = signal.welch(x.data, fs=fs, window=window, nperseg=nperseg, noverlap=noverlap,
                          detrend="constant")
    _, syy = signal.welch(y.data, fs=fs, window=window, nperseg=nperseg, noverlap=noverlap,
                          detrend="constant")
    _, sxy = signal.csd(x.data, y.data, fs=fs, window=window, nperseg=nperseg, noverlap=noverlap,
                        detrend="constant")
    return CrossSpectra(f, sxx, syy, sxy, nseg, nperseg, window, float(fs))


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


def _band(f: np.ndarray, coh: np.ndarray, fmin: float | None, fmax: float | None,
          coh_min: float) -> np.ndarray:
    """Indices of the longest contiguous run with coherence >= coh_min in [fmin, fmax]."""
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
    idx = _band(cs.f_hz, est.coherence, fmin, fmax, coherence_min)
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
        Amplitude estimator used ("H1", "H2" or "paper" = sqrt(S_yy/S_xx)).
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

    def alpha(self, f_hz: ArrayLike) -> np.ndarray:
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
    estimator: str = "H1",
    kr_min: float = 2.0,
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
    estimator : {"H1", "H2", "paper"}
        Amplitude |H1|, |H2| or sqrt(S_yy/S_xx).

    Returns
    -------
    AttenuationFit
    """
    r1, r2 = map(float, distances)
    check_distances(r1, r2)
    est = frf_estimates(cs)
    idx = _band(cs.f_hz, est.coherence, fmin, fmax, coherence_min)
    f = cs.f_hz[idx]
    amp = {"H1": np.abs(est.h1), "H2": np.abs(est.h2), "paper": np.sqrt(est.h2_paper)}
    if estimator not in amp:
        raise ValueError(f"estimator must be H1, H2 or paper, got {estimator!r}")
    # remove the time-delay bias of the Welch cross-spectrum (H1 low, H2 high by b)
    bias = cs.delay_bias((r2 - r1) / rayleigh.speed)
    corr = {"H1": 1 / bias, "H2": bias, "paper": 1.0}[estimator]
    y = np.log(amp[estimator][idx] * corr)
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
