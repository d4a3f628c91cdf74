"""Converged quadrature of the output PSDs (sigma^2 = int S_q df, eq. 2.10).

The standard deviations of :func:`frequency.model.solve` do not depend on the grid on which PSDs
and FRFs are written: they are integrated over the band where the roughness has energy,

    f_lo = max(min_hz, c / wavelength_max),   f_hi = min(max_hz, c / wavelength_min),

(the union of the components' bands; every component of a ``[roughness]`` section shares the
section's wavelength band, :func:`frequency.roughness.spatial_psd`) by an adaptive rule on which
the model is evaluated at its own frequencies.

The rule: the integrand g(u) = S_q(e^u) e^u in u = ln f (a roughness PSD falling like f^-2 is then
smooth), on panels that start log-spaced (``PANELS_PER_DECADE``) and no wider than
c / (4 extent) in f (so that the wheel-spacing interference, of period c / (a_i - a_j), is
sampled from the start). On each panel Simpson's rule on 3 and on 5 points gives the Richardson
error estimate |S5 - S3| / 15 of S5; the panel's value is the extrapolated S5 + (S5 - S3) / 15.
The rule stops when, for every component (quantity and wheel), the summed estimate is below
``rtol`` times its integral; until then, every panel whose error exceeds an equal share of that
allowance (1 / number of panels) is halved. Every refinement evaluates the model once, vectorised
over all new frequencies.
Resonances (vehicle, wheel-rail, track) are found by the error estimate, not given.

References
----------
.. [1] Davis, P. J. & Rabinowitz, P. (1984). Methods of Numerical Integration, 2nd ed.,
       Academic Press, section 6.2 (adaptive Simpson with Richardson extrapolation).
"""
from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

__all__ = ["roughness_band", "BandIntegral", "integrate_band", "RTOL", "PANELS_PER_DECADE"]

#: relative tolerance on every sigma^2 (quantity, wheel) [-]: sigma to ~1e-5
RTOL = 2e-5
#: initial log-spaced panels per decade of the band [-]
PANELS_PER_DECADE = 24
#: most model evaluations of one integral [-]
MAX_POINTS = 400_000
#: the band edges are moved inward by this relative amount, so that the roughness PSD evaluated
#: at the edge is the in-band value (``spatial_psd`` is zero outside [1/wl_max, 1/wl_min]) [-]
_EDGE = 1e-12


@dataclass(frozen=True)
class RoughnessBand:
    """Temporal frequency band of the roughness seen at speed c [Hz].

    Attributes
    ----------
    roughness_lo_hz, roughness_hi_hz : float
        c / wavelength_max and c / wavelength_min [Hz].
    lo_hz, hi_hz : float
        The band intersected with the frequency range [min_hz, max_hz] [Hz]; equal when the
        intersection is empty.
    """

    roughness_lo_hz: float
    roughness_hi_hz: float
    lo_hz: float
    hi_hz: float

    @property
    def empty(self) -> bool:
        """True when the roughness band does not overlap the frequency range."""
        return not self.hi_hz > self.lo_hz

    @property
    def runs_past_range(self) -> bool:
        """True when part of the roughness band lies outside the frequency range."""
        return not (self.lo_hz <= self.roughness_lo_hz and self.hi_hz >= self.roughness_hi_hz)


def roughness_band(roughness: Any, speed: float, f_min: float, f_max: float) -> RoughnessBand:
    """Band of the roughness at speed ``speed`` [m/s] within [``f_min``, ``f_max``] [Hz].

    Parameters
    ----------
    roughness : Roughness
        Scenario section (its components share the wavelength band).
    speed : float
        Train speed c [m/s].
    f_min, f_max : float
        Frequency range of the model [Hz].

    Returns
    -------
    RoughnessBand
        c / wavelength_max .. c / wavelength_min and its intersection with the range [Hz].
    """
    r_lo = speed / roughness.wavelength_max
    r_hi = speed / roughness.wavelength_min
    lo, hi = max(f_min, r_lo), min(f_max, r_hi)
    if hi <= lo:
        lo = hi = min(max(lo, f_min), f_max)
    return RoughnessBand(float(r_lo), float(r_hi), float(lo), float(hi))


@dataclass(frozen=True)
class BandIntegral:
    """Integrals of PSDs over a band and how they were obtained.

    Attributes
    ----------
    value : ndarray (m,)
        int S df of every component [unit^2].
    error : ndarray (m,)
        Estimated absolute error of ``value`` (summed Richardson estimates) [unit^2].
    points : int
        Number of frequencies at which the model was evaluated [-].
    panels : int
        Number of panels of the final rule [-].
    converged : bool
        Whether every component met ``rtol`` within ``max_points``.
    lo_hz, hi_hz : float
        Integration band [Hz].
    """

    value: np.ndarray
    error: np.ndarray
    points: int
    panels: int
    converged: bool
    lo_hz: float
    hi_hz: float

    @property
    def relative_error(self) -> np.ndarray:
        """Estimated relative error of every integral [-] (0 where the integral is 0)."""
        with np.errstate(divide="ignore", invalid="ignore"):
            r = np.where(self.value > 0, self.error / self.value, 0.0)
        return r


def _initial_panels(lo: float, hi: float, max_width_hz: float | None,
                    per_decade: int) -> np.ndarray:
    """Panel edges in u = ln f: log-spaced, split further where wider than ``max_width_hz``."""
    n = max(4, int(np.ceil(per_decade * np.log10(hi / lo))))
    edges = np.geomspace(lo, hi, n + 1)
    if max_width_hz is not None and np.isfinite(max_width_hz) and max_width_hz > 0:
        k = np.maximum(1, np.ceil(np.diff(edges) / max_width_hz).astype(int))
        if np.any(k > 1):
            parts = [np.linspace(a, b, m + 1)[:-1] for a, b, m in zip(edges[:-1], edges[1:], k)]
            edges = np.concatenate(parts + [edges[-1:]])
    u = np.log(edges)
    u[0], u[-1] = np.log(lo), np.log(hi)
    return u


def integrate_band(evaluate: Callable[[np.ndarray], np.ndarray], lo_hz: float, hi_hz: float,
                   n_components: int, *, max_width_hz: float | None = None,
                   rtol: float = RTOL, per_decade: int = PANELS_PER_DECADE,
                   max_points: int = MAX_POINTS) -> BandIntegral:
    """Integrate non-negative PSDs over [``lo_hz``, ``hi_hz``] by the adaptive rule of the module.

    Parameters
    ----------
    evaluate : callable
        ``evaluate(f)`` with ``f`` (n,) [Hz] returns the PSDs (n, m) [unit^2/Hz].
    lo_hz, hi_hz : float
        Band [Hz]; an empty band (hi <= lo) gives zeros.
    n_components : int
        m, the number of PSDs returned by ``evaluate``.
    max_width_hz : float, optional
        Largest width of an initial panel [Hz] (c / (4 wheel extent) for the interference).
    rtol : float
        Relative tolerance on every integral [-].
    per_decade : int
        Initial panels per decade [-].
    max_points : int
        Most evaluations; beyond it the rule stops with ``converged = False``.

    Returns
    -------
    BandIntegral
        Integrals, error estimates, number of evaluations and panels.
    """
    m = int(n_components)
    if not hi_hz > lo_hz:
        z = np.zeros(m)
        return BandIntegral(z, z.copy(), 0, 0, True, float(lo_hz), float(hi_hz))
    lo_e, hi_e = lo_hz * (1.0 + _EDGE), hi_hz * (1.0 - _EDGE)
    u_edges = _initial_panels(lo_e, hi_e, max_width_hz, per_decade)
    width_total = u_edges[-1] - u_edges[0]

    def g(u: np.ndarray) -> np.ndarray:
        f = np.exp(u)
        return np.asarray(evaluate(f), dtype=float).reshape(u.size, m) * f[:, None]

    a, b = u_edges[:-1], u_edges[1:]
    # values at the 5 points a, a + h/4, a + h/2, a + 3h/4, b of every panel
    q = (np.arange(4) / 4.0)[None, :]
    pts = a[:, None] + (b - a)[:, None] * q  # (np, 4)
    gv = g(np.concatenate([pts.ravel(), u_edges[-1:]]))
    n_points = gv.shape[0]
    inner = gv[:-1].reshape(a.size, 4, m)
    G = np.concatenate([inner, np.concatenate([inner[1:, :1], gv[-1:][None]], axis=0)], axis=1)
    converged = True
    while True:
        h = b - a
        s3 = h[:, None] / 6.0 * (G[:, 0] + 4.0 * G[:, 2] + G[:, 4])
        s5 = h[:, None] / 12.0 * (G[:, 0] + 4.0 * G[:, 1] + 2.0 * G[:, 2] + 4.0 * G[:, 3]
                                  + G[:, 4])
        err = np.abs(s5 - s3) / 15.0
        val = s5 + (s5 - s3) / 15.0
        total = val.sum(axis=0)
        scale = rtol * np.where(total > 0, total, np.inf)
        norm = err / scale[None, :]  # error in units of each component's allowance
        if np.all(norm.sum(axis=0) <= 1.0):
            break
        # split the panels above an equal share of the allowance (a smooth integrand then
        # converges like h^4 everywhere, a kink or a jump by halving the panel that holds it)
        split = (norm.max(axis=1) > 1.0 / a.size) & (h > 1e-13 * width_total)
        if not split.any():
            converged = False
            break
        new_n = 4 * int(np.count_nonzero(split))
        if n_points + new_n > max_points:
            converged = False
            break
        keep = ~split
        a_s, b_s, G_s = a[split], b[split], G[split]
        mid = 0.5 * (a_s + b_s)
        # halves [a, mid], [mid, b]: new points at 1/8, 3/8, 5/8, 7/8 of the old panel
        eighth = (b_s - a_s)[:, None] * (np.array([1.0, 3.0, 5.0, 7.0]) / 8.0)[None, :]
        new_u = a_s[:, None] + eighth
        gn = g(new_u.ravel()).reshape(a_s.size, 4, m)
        n_points += new_n
        left = np.stack([G_s[:, 0], gn[:, 0], G_s[:, 1], gn[:, 1], G_s[:, 2]], axis=1)
        right = np.stack([G_s[:, 2], gn[:, 2], G_s[:, 3], gn[:, 3], G_s[:, 4]], axis=1)
        a = np.concatenate([a[keep], a_s, mid])
        b = np.concatenate([b[keep], mid, b_s])
        G = np.concatenate([G[keep], left, right], axis=0)
    done_val, done_err, n_done = total, err.sum(axis=0), int(a.size)
    return BandIntegral(done_val, done_err, int(n_points), n_done, converged,
                        float(lo_hz), float(hi_hz))
