"""Green's function of a homogeneous viscoelastic half-space (vertical surface load and response).

The vertical surface displacement ``w(r, omega)`` at distance ``r`` from a vertical harmonic point
load ``P exp(+i omega t)`` on the surface of a homogeneous half-space is (Lamb 1904; Kausel 2006)::

    w(r, omega) = -P / (2 pi mu*) * int_0^inf k_s*^2 nu_p / F(k) * J0(k r) k dk
    F(k) = (2 k^2 - k_s*^2)^2 - 4 k^2 nu_p nu_s,   nu_j = sqrt(k^2 - k_j*^2),  Re nu_j >= 0

with displacement positive in the direction of the load (downward, ``docs/conventions.md``).

Damping convention (**damping ratio**, not loss factor)
------------------------------------------------------
Material damping is hysteretic (frequency independent) and enters through complex moduli::

    mu*      = mu      (1 + 2 i zeta_s)       (shear)
    M*       = M       (1 + 2 i zeta_p)       (constrained modulus lambda + 2 mu)

``zeta`` is a **damping ratio**; the loss factor is ``eta = 2 zeta``. With ``exp(+i omega t)`` the
complex wavenumbers ``k_j* = omega / c_j*`` have ``Im k* < 0`` and outgoing waves decay as
``exp(-zeta omega r / c)`` (for small ``zeta``). Passing a loss factor where a damping ratio is
expected doubles the attenuation.

Numerical method
----------------
With the dimensionless wavenumber ``xi = k / k_s`` (``k_s = omega / c_s`` real) the response
depends on the single parameter ``a0 = omega r / c_s`` (for given Poisson ratio and damping
ratios), ``mu r w / P = W(a0)``. ``W`` is obtained by numerical Hankel-transform integration
along the real ``xi`` axis after subtracting, with their exact transforms,

* the Rayleigh pole ``xi_R`` (complex root of ``F``, found by Newton iteration from the elastic
  root) through ``B xi / (xi^2 - xi_R^2)`` whose transform is ``-i pi/2 H0^(2)(xi_R a0)``, plus two
  regularising terms that make the subtracted pole decay like ``xi^-5``;
* the static (Boussinesq) asymptote ``c_inf`` and the next term ``k2 / xi^2`` (transforms
  ``c_inf / a0`` and ``k2 exp(-a0)``), so that the remainder decays like ``xi^-4``; the
  oscillatory tail beyond the truncation ``xi_max`` is added by one integration by parts
  (``R(xi_max) int_{a0 xi_max}^inf J0(t) dt / a0``, ``scipy.special.itj0y0``).

The remainder is integrated by Gauss-Legendre panels; the panels adjacent to the branch points
``xi = Re(c_s*/c_p*)`` and ``xi = Re(c_s/c_s*)`` use the map ``xi = a + (b - a)(1 - cos t)/2``,
which turns the square-root branch behaviour into an analytic integrand. The number of nodes
per panel grows with ``a0`` to follow the oscillation of ``J0(xi a0)``. All ``a0`` of a block
share one node set and the integration is a matrix product (no Python loop over frequencies).

References
----------
Lamb, H. (1904). On the propagation of tremors over the surface of an elastic solid.
  Phil. Trans. R. Soc. A 203, 1-42.
Pekeris, C. L. (1955). The seismic surface pulse. Proc. Natl. Acad. Sci. USA 41, 469-480.
Kausel, E. (2006). Fundamental Solutions in Elastodynamics. Cambridge University Press.
Kausel, E. (2013). Lamb's problem at its simplest. Proc. R. Soc. A 469, 20120462.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property, lru_cache

import numpy as np
from numpy.typing import ArrayLike
from scipy import special
from scipy.interpolate import CubicSpline

__all__ = [
    "SoilError",
    "Soil",
    "rayleigh_speed_ratio",
    "rayleigh_root",
    "boussinesq",
    "normalized_green",
    "surface_green",
    "rayleigh_far_field",
    "GreenInterpolator",
    "outgoing_sqrt",
    "gauss_legendre",
]


class SoilError(ValueError):
    """Inconsistent soil parameters (one-line cause)."""


@dataclass(frozen=True)
class Soil:
    """Homogeneous viscoelastic soil (half-space) in SI units.

    Parameters
    ----------
    shear_wave_speed : float
        Elastic (real) shear-wave speed c_s [m/s].
    density : float
        Mass density rho [kg/m^3].
    poisson_ratio : float, optional
        Poisson ratio nu [-]; give exactly one of ``poisson_ratio`` or ``compression_wave_speed``.
    compression_wave_speed : float, optional
        Elastic compression-wave speed c_p [m/s].
    shear_damping : float
        Hysteretic **damping ratio** zeta_s [-]: mu* = mu (1 + 2 i zeta_s) (loss factor 2 zeta_s).
    compression_damping : float
        Hysteretic damping ratio zeta_p [-] of the constrained modulus M* = M (1 + 2 i zeta_p).
    """

    shear_wave_speed: float
    density: float
    poisson_ratio: float | None = None
    compression_wave_speed: float | None = None
    shear_damping: float = 0.0
    compression_damping: float = 0.0

    def __post_init__(self) -> None:
        if (self.poisson_ratio is None) == (self.compression_wave_speed is None):
            raise SoilError("give exactly one of poisson_ratio [-] or compression_wave_speed [m/s]")
        if not (self.shear_wave_speed > 0 and self.density > 0):
            raise SoilError("shear_wave_speed [m/s] and density [kg/m^3] must be > 0")
        if self.poisson_ratio is not None and not (-1.0 < self.poisson_ratio < 0.5):
            raise SoilError(f"poisson_ratio must lie in (-1, 0.5) [-], got {self.poisson_ratio}")
        if self.compression_wave_speed is not None and not (
            self.compression_wave_speed > self.shear_wave_speed * np.sqrt(4.0 / 3.0)
        ):
            raise SoilError(
                "compression_wave_speed [m/s] must exceed sqrt(4/3) shear_wave_speed "
                f"(Poisson ratio > -1); got c_p = {self.compression_wave_speed}, "
                f"c_s = {self.shear_wave_speed}"
            )
        for name in ("shear_damping", "compression_damping"):
            if not (0.0 <= getattr(self, name) < 0.5):
                raise SoilError(f"{name} is a damping ratio in [0, 0.5) [-]")

    @property
    def cp(self) -> float:
        """Elastic compression-wave speed c_p [m/s]."""
        if self.compression_wave_speed is not None:
            return float(self.compression_wave_speed)
        nu = self.poisson_ratio
        if nu is None:  # excluded by __post_init__ (exactly one of the two is given)
            raise SoilError("give exactly one of poisson_ratio [-] or compression_wave_speed [m/s]")
        return float(self.shear_wave_speed * np.sqrt((2 - 2 * nu) / (1 - 2 * nu)))

    @property
    def nu(self) -> float:
        """Poisson ratio nu [-]."""
        if self.poisson_ratio is not None:
            return float(self.poisson_ratio)
        cp = self.compression_wave_speed
        if cp is None:  # excluded by __post_init__ (exactly one of the two is given)
            raise SoilError("give exactly one of poisson_ratio [-] or compression_wave_speed [m/s]")
        q = (self.shear_wave_speed / cp) ** 2
        return float((1 - 2 * q) / (2 - 2 * q))

    @property
    def mu(self) -> float:
        """Elastic shear modulus mu = rho c_s^2 [Pa]."""
        return float(self.density * self.shear_wave_speed**2)

    @property
    def mu_complex(self) -> complex:
        """Complex shear modulus mu* = mu (1 + 2 i zeta_s) [Pa]."""
        return self.mu * (1 + 2j * self.shear_damping)

    @property
    def rayleigh_speed(self) -> float:
        """Elastic Rayleigh-wave speed c_R [m/s]."""
        return float(self.shear_wave_speed * rayleigh_speed_ratio(self.nu))

    def ratios(self) -> tuple[complex, complex]:
        """Squared dimensionless wavenumbers (hs2, hp2) = ((k_s*/k_s)^2, (k_p*/k_s)^2) [-]."""
        hs2 = 1.0 / (1 + 2j * self.shear_damping)
        hp2 = (self.shear_wave_speed / self.cp) ** 2 / (1 + 2j * self.compression_damping)
        return complex(hs2), complex(hp2)


# --------------------------------------------------------------------------- Rayleigh function
def rayleigh_speed_ratio(nu: float) -> float:
    """Elastic Rayleigh-wave speed ratio c_R / c_s for Poisson ratio ``nu``.

    Real root in (0, 1) of Rayleigh's cubic in ``x = (c_R/c_s)^2``,
    ``x^3 - 8 x^2 + (24 - 16 q) x - 16 (1 - q) = 0`` with ``q = (c_s/c_p)^2``.

    Parameters
    ----------
    nu : float
        Poisson ratio [-].

    Returns
    -------
    float
        c_R / c_s [-] (0.9194 for nu = 0.25).

    References
    ----------
    Rayleigh, Lord (1885). On waves propagated along the plane surface of an elastic solid.
    Proc. London Math. Soc. 17, 4-11.
    """
    q = (1 - 2 * nu) / (2 - 2 * nu)
    roots = np.roots([1.0, -8.0, 24.0 - 16.0 * q, -16.0 * (1 - q)])
    real = roots[(np.abs(roots.imag) < 1e-9) & (roots.real > 0) & (roots.real < 1)].real
    return float(np.sqrt(real.min()))


def outgoing_sqrt(z: ArrayLike) -> np.ndarray:
    """Square root with Re >= 0 and, on the cut, the outgoing branch +i sqrt(|z|) (exp(+i w t))."""
    z = np.asarray(z, dtype=complex)
    s = np.sqrt(z)
    cut = (z.imag == 0) & (z.real < 0)
    if np.any(cut):
        s = np.where(cut, 1j * np.sqrt(np.abs(z.real)), s)
    return s


def _rayleigh_f(xi: np.ndarray, hs2: complex, hp2: complex) -> np.ndarray:
    """Dimensionless Rayleigh function F(xi) = (2 xi^2 - hs2)^2 - 4 xi^2 nu_p nu_s [-]."""
    x2 = xi * xi
    return (2 * x2 - hs2) ** 2 - 4 * x2 * outgoing_sqrt(x2 - hp2) * outgoing_sqrt(x2 - hs2)


def _rayleigh_df(xi: complex, hs2: complex, hp2: complex) -> complex:
    """Derivative dF/dxi [-]."""
    x2 = xi * xi
    npp, nss = outgoing_sqrt(x2 - hp2), outgoing_sqrt(x2 - hs2)
    return (
        8 * xi * (2 * x2 - hs2)
        - 8 * xi * npp * nss
        - 4 * x2 * (xi * nss / npp + xi * npp / nss)
    )


def rayleigh_root(hs2: complex, hp2: complex) -> complex:
    """Rayleigh pole xi_R = k_R / k_s of the (visco)elastic half-space [-].

    Newton iteration on the complex Rayleigh function from the elastic root.

    Parameters
    ----------
    hs2, hp2 : complex
        Squared dimensionless shear and compression wavenumbers (see :meth:`Soil.ratios`).

    Returns
    -------
    complex
        xi_R with Re xi_R > Re sqrt(hs2) and Im xi_R <= 0 (exp(+i w t)).
    """
    q = float(np.real(hp2 / hs2))
    nu = (1 - 2 * q) / (2 - 2 * q)
    xi = complex(np.sqrt(hs2) / rayleigh_speed_ratio(nu))
    for _ in range(60):
        step = complex(_rayleigh_f(np.array([xi]), hs2, hp2)[0]) / _rayleigh_df(xi, hs2, hp2)
        xi -= step
        if abs(step) < 1e-15 * abs(xi):
            break
    return xi


# ------------------------------------------------------------------------------- kernels
@dataclass(frozen=True)
class _Kernel:
    """Wavenumber kernel K(xi) = hs2^2 nu_p xi / F(xi) and its subtracted parts."""

    hs2: complex
    hp2: complex

    @cached_property
    def xi_r(self) -> complex:
        return rayleigh_root(self.hs2, self.hp2)

    @cached_property
    def c_inf(self) -> complex:
        # K -> hs2^2 / (2 (hp2 - hs2)) as xi -> inf (static Boussinesq limit)
        return self.hs2**2 / (2 * (self.hp2 - self.hs2))

    @cached_property
    def residue(self) -> complex:
        xr = self.xi_r
        n = self.hs2**2 * outgoing_sqrt(np.array([xr * xr - self.hp2]))[0] * xr
        return complex(2 * n / _rayleigh_df(xr, self.hs2, self.hp2))

    @cached_property
    def k2(self) -> complex:
        # lim xi^2 (K - c_inf), from the rationalised Rayleigh function (no cancellation)
        # Richardson extrapolation of xi^2 (K - c_inf) = k2 + O(xi^-2) from xi = 1e3 and 2e3
        e1 = (self._k_large(1.0e3) - self.c_inf) * 1.0e6
        e2 = (self._k_large(2.0e3) - self.c_inf) * 4.0e6
        return complex((4 * e2 - e1) / 3)

    def _k_large(self, xi: float) -> complex:
        u, h, q = xi * xi, self.hs2, self.hp2
        npp, nss = outgoing_sqrt(np.array([u - q]))[0], outgoing_sqrt(np.array([u - h]))[0]
        num = 16 * (q - h) * u**3 + (24 * h**2 - 16 * q * h) * u**2 - 8 * h**3 * u + h**4
        den = (2 * u - h) ** 2 + 4 * u * npp * nss
        return complex(h**2 * npp * xi * den / num)

    def k(self, xi: np.ndarray) -> np.ndarray:
        return (self.hs2**2 * outgoing_sqrt(xi * xi - self.hp2) * xi
                / _rayleigh_f(xi, self.hs2, self.hp2))

    def remainder(self, xi: np.ndarray) -> np.ndarray:
        """K minus pole, static and 1/xi^2 parts: regular, O(xi^-4) [-]."""
        x2 = xi * xi
        xr2 = self.xi_r**2
        pole = self.residue * xi * (1 / (x2 - xr2) - 1 / (x2 + 1) - (xr2 + 1) / (x2 + 1) ** 2)
        return self.k(xi) - pole - self.c_inf - self.k2 * xi / (x2 + 1) ** 1.5

    def analytic(self, a0: np.ndarray) -> np.ndarray:
        """Exact Hankel transforms int_0^inf (subtracted parts) J0(xi a0) dxi [-]."""
        xr = self.xi_r
        pole = self.residue * (
            -0.5j * np.pi * special.hankel2(0, xr * a0)
            - special.k0(a0)
            - (xr * xr + 1) * a0 * special.k1(a0) / 2
        )
        return pole + self.c_inf / a0 + self.k2 * np.exp(-a0)


@lru_cache(maxsize=64)
def gauss_legendre(n: int) -> tuple[np.ndarray, np.ndarray]:
    """Gauss-Legendre nodes and weights on (-1, 1), cached (numpy's leggauss is O(n^3))."""
    return np.polynomial.legendre.leggauss(n)


def _panel_nodes(a: float, b: float, n: int, cosine: bool) -> tuple[np.ndarray, np.ndarray]:
    """Composite Gauss rule with about ``n`` nodes on (a, b), sub-panels of at most 48 nodes.

    With ``cosine`` the map xi = a + (b - a)(1 - cos t)/2, t in (0, pi), is applied first.
    """
    m = int(np.ceil(n / 48))
    x, w = gauss_legendre(int(np.ceil(n / m)))
    edges = np.linspace(0.0, 1.0, m + 1)
    lo, hi = edges[:-1, None], edges[1:, None]
    u = (lo + (hi - lo) * (x + 1) / 2).ravel()        # in (0, 1)
    wu = ((hi - lo) / 2 * w).ravel()
    if cosine:
        t = np.pi * u
        return a + (b - a) * (1 - np.cos(t)) / 2, wu * np.pi * (b - a) / 2 * np.sin(t)
    return a + (b - a) * u, wu * (b - a)


def _nodes(
    kern: _Kernel, a0min: float, a0max: float, accuracy: float
) -> tuple[np.ndarray, np.ndarray, float]:
    """Quadrature nodes, weights on (0, xi_max), and xi_max, for all a0 in [a0min, a0max].

    The truncation xi_max follows the smallest a0 (the O(xi^-4) tail matters most where J0
    oscillates least), the node density the largest a0.
    """
    bp = float(np.real(np.sqrt(kern.hp2)))
    bs = float(np.real(np.sqrt(kern.hs2)))
    xmax = max(12.0, min(60.0, 1500.0 / max(a0min, 1e-9)))
    base = int(np.ceil(40 * accuracy))
    per = 0.55 * accuracy  # extra nodes per radian of J0 phase
    pieces = [(0.0, bp, True), (bp, bs, True), (bs, 2.0, True)]
    edges = np.arange(2.0, xmax + 1e-9, 1.0)
    pieces += [(lo, hi, False) for lo, hi in zip(edges[:-1], edges[1:])]
    xs, ws = [], []
    for lo, hi, cosine in pieces:
        n = base + int(np.ceil(per * a0max * (hi - lo)))
        if cosine:
            n = int(1.5 * n)
        x, w = _panel_nodes(lo, hi, n, cosine)
        xs.append(x)
        ws.append(w)
    return np.concatenate(xs), np.concatenate(ws), float(edges[-1])


def normalized_green(
    a0: np.ndarray,
    hs2: complex,
    hp2: complex,
    accuracy: float = 1.0,
    block: int = 256,
) -> np.ndarray:
    """Dimensionless vertical surface Green's function W(a0) = mu r w / P [-].

    ``w`` is the vertical surface displacement (positive along the load) at distance ``r`` from
    a vertical harmonic point load ``P exp(+i omega t)``; ``mu`` is the **elastic** (real) shear
    modulus; ``a0 = omega r / c_s`` with the elastic shear-wave speed.

    Parameters
    ----------
    a0 : array_like
        Dimensionless distances a0 = omega r / c_s > 0 [-], any shape.
    hs2, hp2 : complex
        Squared dimensionless wavenumbers from :meth:`Soil.ratios` (encode nu, zeta_s, zeta_p).
    accuracy : float
        Scale of the node counts; 1 gives about 1e-8 relative error against Pekeris' exact
        solution (measured 3.2e-8 for a0 = 0.02..100).
    block : int
        Number of a0 values sharing one node set (memory vs. speed).

    Returns
    -------
    ndarray of complex
        W(a0), same shape as ``a0``.

    References
    ----------
    Lamb (1904); Kausel (2006), ch. 10 (vertical point load on a half-space).
    """
    a0 = np.asarray(a0, dtype=float)
    if np.any(~np.isfinite(a0)) or np.any(a0 <= 0):
        raise ValueError("a0 = omega r / c_s must be finite and > 0 [-]")
    kern = _Kernel(complex(hs2), complex(hp2))
    flat = a0.ravel()
    order = np.argsort(flat)
    out = np.empty(flat.size, dtype=complex)
    for start in range(0, flat.size, block):
        idx = order[start:start + block]
        a = flat[idx]
        xi, w, xmax = _nodes(kern, float(a.min()), float(a.max()), accuracy)
        rw = kern.remainder(xi) * w
        j0 = special.j0(np.outer(a, xi))
        integral = j0 @ rw.real + 1j * (j0 @ rw.imag)
        # oscillatory tail beyond xi_max, first term of integration by parts:
        # int_X^inf R J0(a xi) dxi ~ R(X) (1 - int_0^{aX} J0(t) dt) / a
        rx = kern.remainder(np.array([xmax]))[0]
        integral += rx * (1 - special.itj0y0(a * xmax)[0]) / a
        out[idx] = -(a / (2 * np.pi)) * (integral + kern.analytic(a))
    return out.reshape(a0.shape)


def _axes(soil: Soil, f_hz: ArrayLike, r: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    f = np.atleast_1d(np.asarray(f_hz, dtype=float))
    rr = np.atleast_1d(np.asarray(r, dtype=float))
    if np.any(f <= 0) or np.any(~np.isfinite(f)):
        raise ValueError("frequencies must be finite and > 0 [Hz] (use boussinesq for f = 0)")
    if np.any(rr <= 0) or np.any(~np.isfinite(rr)):
        raise ValueError("distances must be finite and > 0 [m]")
    return f, rr


def surface_green(soil: Soil, f_hz: ArrayLike, r: ArrayLike, accuracy: float = 1.0) -> np.ndarray:
    """Vertical surface receptance of the half-space for a vertical point load [m/N].

    Parameters
    ----------
    soil : Soil
        Soil properties (damping as damping ratios, see module docstring).
    f_hz : array_like, shape (nf,)
        Frequencies > 0 [Hz].
    r : array_like, shape (nr,)
        Horizontal source-receiver distances > 0 [m].
    accuracy : float
        Node-count scale, see :func:`normalized_green`.

    Returns
    -------
    ndarray of complex, shape (nf, nr)
        G(r, f) = w / P [m/N], ``w`` positive along the load, time factor exp(+i omega t).

    Notes
    -----
    Evaluated exactly at every (f, r); for many distances use :class:`GreenInterpolator`.
    """
    f, rr = _axes(soil, f_hz, r)
    a0 = 2 * np.pi * f[:, None] * rr[None, :] / soil.shear_wave_speed
    hs2, hp2 = soil.ratios()
    return normalized_green(a0, hs2, hp2, accuracy) / (soil.mu * rr[None, :])


def boussinesq(soil: Soil, r: ArrayLike) -> np.ndarray:
    """Static vertical surface displacement per unit point load, (1 - nu) / (2 pi mu r) [m/N].

    Uses the complex shear modulus (correspondence principle) when damping is given;
    Poisson ratio is that of the elastic moduli when zeta_s = zeta_p.

    References
    ----------
    Boussinesq, J. (1885). Application des potentiels a l'etude de l'equilibre et du mouvement
    des solides elastiques. Gauthier-Villars, Paris.
    """
    rr = np.asarray(r, dtype=float)
    hs2, hp2 = soil.ratios()
    return hs2**2 / (2 * (hs2 - hp2)) / (2 * np.pi * soil.mu * rr)


def rayleigh_far_field(soil: Soil, f_hz: ArrayLike, r: ArrayLike) -> np.ndarray:
    """Rayleigh-wave (pole) part of the surface receptance [m/N], the far field for k_R r >> 1.

    ``G_R = -(i / 4) B k_s / mu * H0^(2)(k_R r)`` with the residue ``B`` of the dimensionless
    kernel; body waves decay faster (like r^-2 at the surface), so ``G - G_R = O((k_s r)^-2)``
    relative to ``(k_s r)^-1/2``.

    Returns
    -------
    ndarray of complex, shape (nf, nr)
    """
    f, rr = _axes(soil, f_hz, r)
    hs2, hp2 = soil.ratios()
    kern = _Kernel(hs2, hp2)
    a0 = 2 * np.pi * f[:, None] * rr[None, :] / soil.shear_wave_speed
    w = -(a0 / (2 * np.pi)) * kern.residue * (-0.5j * np.pi) * special.hankel2(0, kern.xi_r * a0)
    return w / (soil.mu * rr[None, :])


class GreenInterpolator:
    """Surface receptance at many (f, r) pairs by spline interpolation in a0 [m/N].

    ``W(a0)`` is computed once on a grid of ``a0`` (spacing ``da0``) and interpolated after
    removing the Rayleigh phase ``exp(-i xi_R a0)`` (the smooth envelope is splined); the
    interpolation error is below about 1e-5 relative for the default grid where the Rayleigh
    wave dominates (up to 1e-3 of very small values, e.g. beyond 40 Rayleigh wavelengths with
    5 % damping).

    Parameters
    ----------
    soil : Soil
    a0_max : float
        Largest omega r / c_s needed [-].
    da0 : float
        Grid spacing in a0 [-].
    a0_min : float
        Smallest tabulated a0; smaller values are clamped to it (W(a0) - W(0) = O(a0)) [-].
    """

    def __init__(self, soil: Soil, a0_max: float, da0: float = 0.1, a0_min: float = 1e-4):
        self.soil = soil
        hs2, hp2 = soil.ratios()
        self._kern = _Kernel(hs2, hp2)
        low = np.geomspace(a0_min, 1.0, 80, endpoint=False)
        high = np.arange(1.0, max(a0_max, 1.0) + 2 * da0, da0)
        grid = np.concatenate([low, high])
        w = normalized_green(grid, hs2, hp2)
        env = w * np.exp(1j * self._kern.xi_r * grid)
        self._x = np.log(grid)
        self._env = CubicSpline(self._x, env)  # one complex spline (real and imaginary parts)
        self._a0_min, self._a0_max = a0_min, float(grid[-1])

    def normalized(self, a0: ArrayLike) -> np.ndarray:
        """W(a0) = mu r w / P [-] by interpolation."""
        a0 = np.asarray(a0, dtype=float)
        if np.any(a0 > self._a0_max * (1 + 1e-12)):
            raise ValueError(f"a0 = {a0.max():.4g} beyond the table (a0_max = {self._a0_max:.4g})")
        x = np.log(np.maximum(a0, self._a0_min))
        env = self._env(x)
        return env * np.exp(-1j * self._kern.xi_r * a0)

    def __call__(self, f_hz: ArrayLike, r: ArrayLike) -> np.ndarray:
        """Receptance G [m/N] broadcast over ``f_hz`` and ``r`` (any broadcastable shapes)."""
        f = np.asarray(f_hz, dtype=float)
        rr = np.asarray(r, dtype=float)
        a0 = 2 * np.pi * f * rr / self.soil.shear_wave_speed
        return self.normalized(a0) / (self.soil.mu * rr)
