"""Roughness of the running surface: spatial PSDs (eq. 2.7-2.8), temporal PSDs, profiles.

All PSDs are one-sided. Spatial PSDs are per cycle/m: S(F) [m^2/(cycle/m)], F = 1/wavelength
[cycle/m]; the variance of the profile is the integral of S(F) dF. A PSD given per rad/m,
S(Omega) with Omega = 2 pi F, converts as S(F) = 2 pi S(Omega = 2 pi F). At speed c [m/s] the
temporal PSD seen by a wheel is S_t(f) = S(F = f/c) / c [m^2/Hz] (divide by 2 pi per rad/s).

Components of a scenario's ``[roughness]`` (rail and wheel roughness) are independent and their
PSDs add; everything outside [1/wavelength_max, 1/wavelength_min] is zero.

References
----------
.. [1] The paper, eq. 2.8 and the CSD Prelouc - Recany spectrum S(F) = 9.527 (F/0.04)^-2.101
       mm^2/(cycle/m).
.. [2] Hamid, A. & Yang, T.-L. (1981); Garg, V. K. & Dukkipati, R. V. (1984). Dynamics of
       Railway Vehicle Systems, Academic Press: FRA track classes 1-6,
       S(Omega) = k A_v Omega_c^2 / (Omega^2 (Omega^2 + Omega_c^2)) [cm^2/(rad/m)], k = 0.25.
.. [3] Zhai, W. (2020). Vehicle-Track Coupled Dynamics, Springer, section 3.2: German
       low/high disturbance spectra S(Omega) = A_v Omega_c^2 / ((Omega^2 + Omega_r^2)
       (Omega^2 + Omega_c^2)) [m^2/(rad/m)].
.. [4] Shinozuka, M. & Deodatis, G. (1991). Simulation of stochastic processes by spectral
       representation. Applied Mechanics Reviews 44, 191-204.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

if TYPE_CHECKING:
    from frequency.scenario import FRASpectrum, GermanSpectrum, PowerLaw, Roughness

__all__ = [
    "spatial_psd", "temporal_psd", "Profile", "generate_profile", "profile_variance", "bin_power",
    "ProfileLines", "profile_lines", "profile_step",
]

#: FRA classes: A_v [cm^2 rad/m] of the vertical profile, ref. [2]; Omega_c = 0.8245 rad/m for all
#: classes (the class-dependent Omega_s of the tables belongs to the alignment spectrum)
FRA_CLASSES = {1: 1.2107, 2: 1.0181, 3: 0.6816, 4: 0.5376, 5: 0.2095, 6: 0.0339}
FRA_OMEGA_C = 0.8245
#: German spectra: A_v [m rad] for low/high disturbance; Omega_c, Omega_r [rad/m], ref. [3]
GERMAN = {"low": 4.032e-7, "high": 1.080e-6}
GERMAN_OMEGA_C = 0.8246
GERMAN_OMEGA_R = 0.0206


def _component_psd(comp: PowerLaw | FRASpectrum | GermanSpectrum, F: np.ndarray) -> np.ndarray:
    """One component's S(F) [m^2/(cycle/m)] at F [cycle/m] (F > 0)."""
    if comp.kind == "power_law":
        if comp.axis == "cyclic":
            return comp.A * (F / comp.reference) ** (-comp.exponent)
        om = 2.0 * np.pi * F
        return 2.0 * np.pi * comp.A * (om / comp.reference) ** (-comp.exponent)
    om = 2.0 * np.pi * F
    if comp.kind == "fra":
        A_v, om_c = FRA_CLASSES[comp.track_class], FRA_OMEGA_C
        s_om = 0.25 * A_v * 1e-4 * om_c**2 / (om**2 * (om**2 + om_c**2))  # cm^2 -> m^2
    else:  # german
        A_v = GERMAN[comp.level]
        s_om = A_v * GERMAN_OMEGA_C**2 / (
            (om**2 + GERMAN_OMEGA_R**2) * (om**2 + GERMAN_OMEGA_C**2)
        )
    return 2.0 * np.pi * s_om


def spatial_psd(roughness: Roughness, F: ArrayLike) -> np.ndarray:
    """One-sided spatial PSD S(F) [m^2/(cycle/m)] of a ``[roughness]`` section.

    Parameters
    ----------
    roughness : Roughness
        Scenario section (components, wavelength band, amplitude scale).
    F : array_like
        Spatial frequencies [cycle/m]; zero or negative values give 0.
    """
    F = np.asarray(F, dtype=float)
    out = np.zeros_like(F)
    band = (F >= 1.0 / roughness.wavelength_max) & (F <= 1.0 / roughness.wavelength_min)
    Fb = F[band]
    for comp in roughness.components:
        out[band] += _component_psd(comp, Fb)
    return out * roughness.amplitude_scale**2


def temporal_psd(roughness: Roughness, f_hz: ArrayLike, speed: float) -> np.ndarray:
    """One-sided temporal PSD S_t(f) = S(f/c)/c [m^2/Hz] seen by a wheel at speed c [m/s]."""
    f = np.asarray(f_hz, dtype=float)
    return spatial_psd(roughness, f / speed) / speed


def profile_variance(roughness: Roughness, n: int = 20001) -> float:
    """Variance of the band-limited profile, integral of S(F) dF [m^2] (log-spaced quadrature)."""
    F = np.geomspace(1.0 / roughness.wavelength_max, 1.0 / roughness.wavelength_min, n)
    return float(np.trapezoid(spatial_psd(roughness, F), F))


def bin_power(roughness: Roughness, F: np.ndarray, dF: float) -> np.ndarray:
    """Integral of S over each FFT bin [F - dF/2, F + dF/2] clipped to the wavelength band.

    8-point Gauss-Legendre on the clipped interval: exact to ~1e-8 for the smooth spectra used,
    including the partial bins at the band edges.
    """
    lo, hi = 1.0 / roughness.wavelength_max, 1.0 / roughness.wavelength_min
    a = np.clip(F - 0.5 * dF, lo, hi)
    b = np.clip(F + 0.5 * dF, lo, hi)
    xg, wg = np.polynomial.legendre.leggauss(8)
    pts = 0.5 * (a + b)[:, None] + 0.5 * (b - a)[:, None] * xg[None, :]
    return 0.5 * (b - a) * (spatial_psd(roughness, pts) @ wg)


#: samples per shortest wavelength of the profiles of time-domain passages [-], and their largest
#: step [m] (:func:`profile_step`)
SAMPLES_PER_WAVELENGTH_MIN = 16.0
MAX_PROFILE_STEP = 0.01


def profile_step(roughness: Roughness) -> float:
    """Sampling step of generated profiles, min(wavelength_min / 16, 0.01 m) [m]."""
    return min(roughness.wavelength_min / SAMPLES_PER_WAVELENGTH_MIN, MAX_PROFILE_STEP)


@dataclass(frozen=True)
class ProfileLines:
    """Spectral lines of :func:`generate_profile`: F_k = k dF, k = 0..n/2, dF = 1/(n dx).

    Attributes
    ----------
    n : int
        FFT length, a power of two with n dx >= the period (:func:`profile_lines`) [-].
    dx : float
        Sampling step [m].
    """

    n: int
    dx: float

    @property
    def dF(self) -> float:
        """Line spacing 1/(n dx) [cycle/m]."""
        return 1.0 / (self.n * self.dx)

    @property
    def F(self) -> np.ndarray:
        """Line frequencies k dF, k = 0..n/2 [cycle/m]."""
        return np.arange(self.n // 2 + 1) * self.dF

    def powers(self, roughness: Roughness) -> np.ndarray:
        """Power P_k of every line, S integrated over its bin within the band [m^2]."""
        return bin_power(roughness, self.F, self.dF)


def profile_lines(roughness: Roughness, length: float, dx: float) -> ProfileLines:
    """Lines of a generated profile over ``length`` [m] with step ``dx`` [m].

    The period is T = max(length, 4 wavelength_max), so that the longest wavelengths of the
    band are resolved; n = 2^ceil(log2(T/dx + 1)).
    """
    period = max(length, 4.0 * roughness.wavelength_max)
    return ProfileLines(int(2 ** np.ceil(np.log2(period / dx + 1))), float(dx))


@dataclass(frozen=True)
class Profile:
    """A sampled roughness profile r(x), positive upward.

    Attributes
    ----------
    x : ndarray
        Track coordinate [m], uniform step.
    z : ndarray
        Roughness height [m].
    lines : ProfileLines, optional
        The spectral lines it was generated from (:func:`generate_profile`).
    """

    x: np.ndarray
    z: np.ndarray
    lines: ProfileLines | None = None

    @property
    def dx(self) -> float:
        """Sampling step [m]."""
        return float(self.x[1] - self.x[0])

    def at(self, x: float | np.ndarray) -> np.ndarray:
        """Roughness at coordinates ``x`` [m] (linear interpolation; 0 outside)."""
        return np.interp(x, self.x, self.z, left=0.0, right=0.0)


def generate_profile(roughness: Roughness, length: float, dx: float, rng: np.random.Generator,
                     start: float = 0.0) -> Profile:
    """Random band-limited profile with the scenario's PSD (spectral representation [4]).

    The profile is the real part of an FFT with amplitudes sqrt(2 P_k), P_k the integral of S over
    the bin [F_k - dF/2, F_k + dF/2] (so that steep spectra and the band edges keep the exact
    variance, unlike the point value S(F_k) dF), and independent uniform phases, on the lines
    of :func:`profile_lines` (period T >= max(length, 4 wavelength_max)); it is Gaussian for
    many components, its variance is the integral of S over the band, and the same ``rng``
    state gives the same profile.

    Parameters
    ----------
    roughness : Roughness
        Scenario section.
    length : float
        Length of track to cover [m].
    dx : float
        Sampling step [m]; must resolve the shortest wavelength (dx <= wavelength_min / 4);
        time-domain passages use :func:`profile_step`.
    rng : numpy.random.Generator
        Seeded generator (e.g. ``np.random.default_rng(SeedSequence(seed))``).
    start : float, optional
        Track coordinate of the first sample [m].
    """
    if not (np.isfinite(length) and length > 0):
        raise ValueError(f"profile length must be > 0 [m], got {length!r}")
    if not (np.isfinite(dx) and 0 < dx <= roughness.wavelength_min / 4.0):
        raise ValueError(
            f"profile step dx = {dx!r} m must be in (0, wavelength_min/4 = "
            f"{roughness.wavelength_min / 4.0:g}] [m]"
        )
    lines = profile_lines(roughness, length, dx)
    n = lines.n
    amp = np.sqrt(2.0 * lines.powers(roughness))
    amp[0] = 0.0
    phase = rng.uniform(0.0, 2.0 * np.pi, amp.size)
    spec = amp * np.exp(1j * phase) * (n / 2.0)
    z = np.fft.irfft(spec, n)
    m = int(np.ceil(length / dx)) + 1
    x = start + dx * np.arange(m)
    return Profile(x=x, z=z[:m].copy(), lines=lines)
