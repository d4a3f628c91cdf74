"""Wheel-rail coupling (eq. 2.6) and the response statistics of the train (eq. 2.10-2.12).

The one place of these relations; :mod:`frequency.model` (finite rail),
:mod:`frequency.moving_load` (infinite track under moving loads), :mod:`frequency.results` and
:mod:`validation.prediction` call them, and so may any other track model that provides a rail
receptance matrix (e.g. an exact discrete-support solver).

Sign conventions (``docs/conventions.md``): displacements down, forces in compression, roughness
r up. With the wheel receptance alpha_w (displacement per downward force on the wheel), the rail
receptance alpha_r (rail displacement under wheel i per contact force at wheel j) and the
linearised contact springs k_lin, the contact force vector obeys Q / k_lin = z - v1 + r,
z = -alpha_w Q, v1 = alpha_r Q, hence (eq. 2.6 in physical receptances)

    Q = H r,    H = (alpha_w + alpha_r + diag(1 / k_lin))^-1       [N/m],

and any output q with a transfer T per contact force (eq. 2.9) has the FRF T H per roughness.
The paper's minus signs in (2.6) hold for its own sign of W_z (wheel receptance to the contact
force).

Statistics (exp(+i w t)). Wheel j runs a_j behind the leading wheel and sees r_j(w) =
exp(-i w a_j / c) r_1(w), the roughness phasors rho_j. The cross-PSD matrix of the roughness is
S_xi rho rho^H (rank one, eq. 2.11-2.12; the paper prints the opposite sign of the phase, which
belongs to the exp(-i w t) / conjugate-first convention), so the one-sided PSD of output q under
wheel i is (eq. 2.10) S_q,i = S_xi |u_i|^2 with u = (T H) rho, and sigma^2 = int S_q df over the
roughness band (:func:`variance_quadrature`).

References
----------
.. [1] The paper, eq. 2.6 (contact force), 2.9 (chained transfers), 2.10-2.12 (PSD matrices).
"""
from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from frequency import quadrature as _quad
from frequency import roughness as _rough

__all__ = [
    "wheel_contact_compliance",
    "band_variances",
    "contact_force_frf",
    "roughness_phasors",
    "apply_frf",
    "output_psd",
    "cross_psd",
    "variance_quadrature",
    "QUAD_CHUNK",
]

#: frequencies evaluated at once by :func:`variance_quadrature` (bounds memory for long trains)
QUAD_CHUNK = 4096


def contact_force_frf(alpha_w: np.ndarray, alpha_r: np.ndarray, k_lin: ArrayLike) -> np.ndarray:
    """Contact force per roughness, H = (alpha_w + alpha_r + diag(1/k_lin))^-1 (eq. 2.6).

    Parameters
    ----------
    alpha_w : ndarray, shape (nf, p, p), complex
        Wheel receptance: displacement of wheel i per unit downward force on wheel j [m/N]
        (:func:`frequency.vehicle.wheel_receptance`).
    alpha_r : ndarray, shape (nf, p, p), complex
        Rail receptance under the wheels: rail deflection (down) at wheel i per unit downward
        contact force at wheel j [m/N], from any track model (finite Ritz rail, moving load,
        exact discrete support, ...), at the same frequencies as ``alpha_w``.
    k_lin : array_like, shape (p,)
        Linearised contact stiffness of every wheel [N/m]
        (:func:`frequency.contact.linearise`).

    Returns
    -------
    ndarray, shape (nf, p, p), complex
        H_ij: contact force at wheel i (compression positive) per unit roughness (upward) at
        wheel j [N/m].
    """
    return np.linalg.inv(wheel_contact_compliance(alpha_w, k_lin) + alpha_r)


def wheel_contact_compliance(alpha_w: np.ndarray, k_lin: ArrayLike) -> np.ndarray:
    """The wheel side of eq. 2.6: alpha_w + diag(1/k_lin), shape (..., p, p) [m/N].

    The wheel receptance in series with the linearised contact springs; the rail receptance
    adds to it (:func:`contact_force_frf`; per sideband in :mod:`frequency.moving_periodic`).
    """
    k_lin = np.asarray(k_lin, dtype=float)
    return alpha_w + np.diag(1.0 / k_lin)


def roughness_phasors(f_hz: ArrayLike, wheel_positions: ArrayLike, speed: float) -> np.ndarray:
    """Roughness at every wheel per roughness at the leading one, rho_j = exp(-i w a_j / c).

    Parameters
    ----------
    f_hz : array_like, shape (nf,)
        Frequencies [Hz].
    wheel_positions : array_like, shape (p,)
        Distances a_j of the wheels behind the leading wheel [m].
    speed : float
        Train speed c [m/s].

    Returns
    -------
    ndarray, shape (nf, p), complex
        rho [-].
    """
    omega = 2.0 * np.pi * np.asarray(f_hz, dtype=float)
    a = np.asarray(wheel_positions, dtype=float)
    return np.exp(-1j * omega[:, None] * a[None, :] / speed)


def apply_frf(frf: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Per frequency the matrix-vector product sum_j frf_ij x_j, shape (nf, p).

    With ``x`` the roughness phasors this is the response u to the common roughness (eq. 2.10);
    with ``x`` the spectra of the roughness under each wheel, the spectra of the response.
    """
    return np.einsum("fij,fj->fi", frf, x)


def output_psd(roughness_psd: ArrayLike, u: np.ndarray) -> np.ndarray:
    """One-sided PSD under every wheel, S_xi |u_i|^2 (eq. 2.10), shape (nf, m) [unit^2/Hz].

    Parameters
    ----------
    roughness_psd : array_like, shape (nf,)
        Temporal roughness PSD S_xi at the wheels [m^2/Hz].
    u : ndarray, shape (nf, m), complex
        Response phasors per roughness [unit/m] (any number m of columns).
    """
    return np.asarray(roughness_psd)[:, None] * np.abs(u) ** 2


def cross_psd(roughness_psd: ArrayLike, u: np.ndarray) -> np.ndarray:
    """Cross-PSD matrix between wheels S_xi u u^H (eq. 2.10), shape (nf, p, p) [unit^2/Hz]."""
    return np.asarray(roughness_psd)[:, None, None] * u[:, :, None] * np.conj(u[:, None, :])


def variance_quadrature(roughness: Any, speed: float, f_range: tuple[float, float],
                        wheel_positions: ArrayLike,
                        phasors: Callable[[np.ndarray], np.ndarray], n_components: int,
                        weight: Callable[[np.ndarray], np.ndarray] | None = None,
                        rtol: float = _quad.RTOL, chunk: int = QUAD_CHUNK
                        ) -> tuple[_quad.RoughnessBand, _quad.BandIntegral]:
    """Variances int S_xi |u|^2 w df over the roughness band, by the converged quadrature.

    Parameters
    ----------
    roughness : Roughness
        Scenario ``[roughness]`` section.
    speed : float
        Train speed c [m/s].
    f_range : (float, float)
        Frequency range of the model [Hz]; the band is the roughness band within it.
    wheel_positions : array_like, shape (p,)
        a_j [m]; the train's extent bounds the panel width (c / (4 extent)), below the period
        of the interference of the wheels' phasors.
    phasors : callable
        ``phasors(f)`` -> (nf, n_components) response phasors u [unit/m] at any frequencies f.
    n_components : int
        Number of columns of ``phasors``.
    weight : callable, optional
        Band weight w(f) [-].
    rtol : float, optional
        Relative tolerance of every variance [-].
    chunk : int, optional
        Frequencies passed to ``phasors`` at once.

    Returns
    -------
    (RoughnessBand, BandIntegral)
        The band and the variances [unit^2] with their error estimates.
    """
    band = _quad.roughness_band(roughness, speed, *f_range)

    def evaluate(f: np.ndarray) -> np.ndarray:
        out = np.empty((f.size, n_components))
        for i0 in range(0, f.size, chunk):
            fs = f[i0:i0 + chunk]
            S = output_psd(_rough.temporal_psd(roughness, fs, speed), phasors(fs))
            if weight is not None:
                S = S * np.asarray(weight(fs), dtype=float)[:, None]
            out[i0:i0 + fs.size] = S
        return out

    a = np.asarray(wheel_positions, dtype=float)
    extent = float(a[-1] - a[0])
    width = speed / (4.0 * extent) if extent > 0 else None
    return band, band_variances(evaluate, band, n_components, rtol=rtol, max_width_hz=width)


def band_variances(psd: Callable[[np.ndarray], np.ndarray], band: _quad.RoughnessBand,
                   n_components: int, rtol: float = _quad.RTOL,
                   max_width_hz: float | None = None,
                   max_points: int = _quad.MAX_POINTS) -> _quad.BandIntegral:
    """sigma^2 = int S(f) df over the roughness band, by the converged quadrature (eq. 2.10).

    The one place where output PSDs become variances: :func:`variance_quadrature` (standing
    load), :mod:`frequency.moving_periodic` (period-averaged PSDs on the periodic track).

    Parameters
    ----------
    psd : callable
        ``psd(f)`` -> (nf, n_components) one-sided PSDs [unit^2/Hz] at any frequencies f [Hz].
    band : RoughnessBand
        :func:`frequency.quadrature.roughness_band`.
    n_components : int
        Number of columns of ``psd``.
    rtol : float, optional
        Relative tolerance of every variance [-].
    max_width_hz : float, optional
        Widest panel [Hz].
    max_points : int, optional
        Cap of the quadrature's evaluations [-].

    Returns
    -------
    BandIntegral
        The variances [unit^2] with their error estimates.
    """
    return _quad.integrate_band(psd, band.lo_hz, band.hi_hz, n_components,
                                max_width_hz=max_width_hz, rtol=rtol, max_points=max_points)
