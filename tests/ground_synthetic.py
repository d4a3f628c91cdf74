"""Synthetic two-receiver records of a half-space, written for the tests only.

Independent of ``frequency.ground``: the vertical surface displacement of a homogeneous
viscoelastic half-space under a vertical harmonic point load ``P exp(+i w t)`` (Lamb 1904;
Kausel 2006, eq. for the vertical point load) is

    w(r, w) = -P / (2 pi mu*) int_0^inf k_s*^2 nu_p / F(k) J0(k r) k dk,
    F = (2 k^2 - k_s*^2)^2 - 4 k^2 nu_p nu_s,   nu_j = sqrt(k^2 - k_j*^2), Re nu_j >= 0,

with complex moduli ``mu* = mu (1 + 2 i zeta)``, ``M* = M (1 + 2 i zeta)``. Here it is evaluated
by a method of its own: the integration path is lifted into ``Im k > 0`` by
``delta sin(pi x / x1)`` over ``0 < x < x1`` (the Rayleigh pole and the branch points of a damped
soil lie below the real axis for ``exp(+i w t)``, so Cauchy's theorem makes the lift exact),
the static asymptote of the kernel is subtracted and added back in closed form
(``int_0^inf J0(k r) dk = 1/r``), and the rest is integrated with plain Gauss-Legendre nodes
up to a fixed cut-off. The records are the velocity responses to one band-limited random force
(spectrum by numpy's inverse FFT), with independent white noise on both channels.
"""
from __future__ import annotations

from functools import lru_cache

import numpy as np
from numpy.polynomial.legendre import leggauss
from scipy import special
from scipy.interpolate import CubicSpline


def rayleigh_ratio(nu: float) -> float:
    """c_R / c_s from Rayleigh's cubic in (c_R/c_s)^2 (Viktorov 1967) [-]."""
    q = (1 - 2 * nu) / (2 - 2 * nu)
    roots = np.roots([1.0, -8.0, 24.0 - 16.0 * q, -16.0 * (1 - q)])
    ok = roots[(abs(roots.imag) < 1e-10) & (roots.real > 0) & (roots.real < 1)].real
    return float(np.sqrt(ok.min()))


def _sqrt_out(z: np.ndarray) -> np.ndarray:
    s = np.sqrt(z.astype(complex))
    return np.where(s.real < 0, -s, s)


def _panels(lo: float, hi: float, width: float, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Composite Gauss-Legendre nodes and weights on (lo, hi), panels of at most ``width``."""
    m = max(1, int(np.ceil((hi - lo) / width)))
    t, wt = leggauss(n)
    edges = np.linspace(lo, hi, m + 1)
    half = np.diff(edges)[:, None] / 2
    x = (edges[:-1, None] + half * (t + 1)).ravel()
    return x, (half * wt).ravel()


def lamb_w(a0: np.ndarray, nu: float, zeta: float, xi_cut: float = 40.0) -> np.ndarray:
    """Dimensionless response mu r w / P at a0 = w r / c_s (mu, c_s elastic) [-].

    For an array of a0 > 0 (checked from 0.01 to 240).

    Tail beyond ``xi_cut`` by one integration by parts, ``R(X) (1 - int_0^{aX} J0) / a``.
    """
    hs2 = 1.0 / (1 + 2j * zeta)
    hp2 = hs2 * (1 - 2 * nu) / (2 - 2 * nu)

    def kern(xi: np.ndarray) -> np.ndarray:
        x2 = xi * xi
        npp, nss = _sqrt_out(x2 - hp2), _sqrt_out(x2 - hs2)
        return hs2**2 * npp * xi / ((2 * x2 - hs2) ** 2 - 4 * x2 * npp * nss)

    c_inf = hs2**2 / (2 * (hp2 - hs2))
    out = np.empty(np.size(a0), dtype=complex)
    x1 = 2.0
    for i, a in enumerate(np.atleast_1d(np.asarray(a0, dtype=float))):
        delta = min(0.3, 1.0 / a)
        x, wt = _panels(0.0, x1, min(0.02, 2.0 / a), 16)
        xi = x + 1j * delta * np.sin(np.pi * x / x1)
        dxi = (1 + 1j * delta * np.pi / x1 * np.cos(np.pi * x / x1)) * wt
        part1 = np.sum((kern(xi) - c_inf) * special.jv(0, xi * a) * dxi)
        x, wt = _panels(x1, xi_cut, min(1.0, 4 * np.pi / a), 20)
        part2 = np.sum((kern(x + 0j) - c_inf) * special.j0(x * a) * wt)
        r_cut = kern(np.array([xi_cut + 0j]))[0] - c_inf
        tail = r_cut * (1 - special.itj0y0(a * xi_cut)[0]) / a
        out[i] = -(a / (2 * np.pi)) * (part1 + part2 + tail + c_inf / a)
    return out


def halfspace_receptance(f_hz: np.ndarray, r: float, cs: float, rho: float, nu: float,
                         zeta: float) -> np.ndarray:
    """Vertical surface receptance w/P [m/N] at distance r on a frequency grid."""
    a0 = 2 * np.pi * f_hz * r / cs
    return lamb_w(a0, nu, zeta) / (rho * cs**2 * r)


def records_from_receptance(
    f_grid: np.ndarray, g_grid: list[np.ndarray], c_phase: float, fs: float, duration: float,
    noise: float, seed: int, band: tuple[float, float],
) -> list[np.ndarray]:
    """Velocity records for one random force through receptances tabulated on ``f_grid``.

    The envelope ``g exp(i w r / c_phase)`` is splined to the FFT bins (``r`` is folded into
    the stored grids by the caller through ``c_phase`` delays). ``noise`` is the std of the
    independent white noise on every channel as a fraction of the near record's rms.
    """
    rng = np.random.default_rng(seed)
    n = int(round(fs * duration))
    f = np.fft.rfftfreq(n, 1 / fs)
    src = rng.normal(size=f.size) + 1j * rng.normal(size=f.size)
    inband = (f >= band[0]) & (f <= band[1])
    src[~inband] = 0.0
    out = []
    for g, delay in g_grid:
        env = g * np.exp(1j * 2 * np.pi * f_grid * delay)
        re, im = CubicSpline(f_grid, env.real), CubicSpline(f_grid, env.imag)
        h = np.zeros(f.size, dtype=complex)
        fi = f[inband]
        h[inband] = (re(fi) + 1j * im(fi)) * np.exp(-1j * 2 * np.pi * fi * delay)
        out.append(np.fft.irfft(src * 2j * np.pi * f * h, n))
    scale = noise * out[0].std()
    return [x + rng.normal(size=n) * scale for x in out]


def halfspace_records(cs: float, nu: float, zeta: float, distances: tuple[float, float],
                      noise: float, seed: int = 1, fs: float = 500.0, duration: float = 200.0,
                      band: tuple[float, float] = (2.0, 160.0), rho: float = 1900.0,
                      ) -> tuple[list[np.ndarray], float]:
    """Near and far velocity records of a half-space point load, and the sampling rate."""
    f_grid, grids = _grids(cs, nu, zeta, tuple(distances), tuple(band), rho)
    cr = cs * rayleigh_ratio(nu)
    return records_from_receptance(f_grid, list(grids), cr, fs, duration, noise, seed,
                                   band), fs


@lru_cache(maxsize=32)
def _grids(cs: float, nu: float, zeta: float, distances: tuple[float, ...],
           band: tuple[float, float], rho: float,
           ) -> tuple[np.ndarray, tuple[tuple[np.ndarray, float], ...]]:
    """Receptances on a 0.5 Hz grid over the band and the elastic Rayleigh delays (cached)."""
    f_grid = np.arange(band[0] - 1.0, band[1] + 2.0, 0.5)
    cr = cs * rayleigh_ratio(nu)
    return f_grid, tuple((halfspace_receptance(f_grid, r, cs, rho, nu, zeta), r / cr)
                         for r in distances)
