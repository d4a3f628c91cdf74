"""Layered soil: horizontal viscoelastic layers over a half-space (vertical surface point load).

Wavenumber kernel (global-matrix method with normalised exponentials)
-------------------------------------------------------------------
In each layer the P-SV field for the Hankel-transformed displacement-stress vector
``y = [U_r, U_z, T_rz, S_zz]`` (``u_r = U_r J1(kr)``, ``u_z = U_z J0(kr)``, likewise the stresses;
z positive downward, displacements along the load positive) is a sum of four partial waves
``exp(s z)`` with ``s = -nu_p, -nu_s`` (down-going) and ``+nu_p, +nu_s`` (up-going). From the
Helmholtz potentials ``phi = Phi(z) J0``, ``chi = X(z) J0`` (``u = grad phi + curl curl chi e_z``)::

    P wave:  [-k,  s,  -2 k mu s,        mu (2k^2 - k_s^2)]  exp(s z)
    S wave:  [-s,  k,  -mu (2k^2 - k_s^2), 2 mu k s        ]  exp(s z)   (scaled by 1/k)

The plain P and S columns become parallel as ``k -> inf``; the pairs are therefore combined
into ``S_d + P_d`` and ``S_u - P_u``, evaluated without cancellation (:func:`_waves`).
Down-going waves are normalised at the top and up-going waves at the bottom of their layer, so
that only decaying exponentials ``exp(-nu h)`` appear (unconditionally stable; Kausel & Roesset
1981 obtain the same stability with stiffness matrices). The half-space below carries down-going
waves only. Continuity of ``y`` at the interfaces and the surface tractions ``T_rz = 0``,
``S_zz = -P/(2 pi)`` (point load, Hankel transform of ``P delta(r)/(2 pi r)``) form one linear
system per wavenumber, solved batched with ``numpy.linalg.solve``; ``w(r) = int U_z J0(kr) k dk``.

Wavenumber integration
----------------------
The kernel of the half-space made of the **top layer** alone is subtracted and its Green's
function added back from :func:`frequency.ground.halfspace.surface_green` (accurate to 1e-8):
the remainder decays like ``exp(-2 k h_1)`` beyond the poles. The remainder is integrated along
a path lifted into ``Im k > 0`` by ``delta sin(pi x / x1)`` on ``0 < x < x1`` (above every
surface-wave pole and branch cut, which lie on or below the real axis for ``exp(+i w t)``;
Cauchy's theorem makes the lift exact), then along the real axis, so elastic and damped layers
are treated alike. ``delta = min(1 / r_max, 0.2 x1)`` bounds the growth ``exp(delta r)`` of J0.

Damping: damping ratios, ``mu* = mu (1 + 2 i zeta)`` as in :mod:`.halfspace`.

References
----------
Kausel, E., Roesset, J. M. (1981). Stiffness matrices for layered soils. Bull. Seismol. Soc.
  Am. 71, 1743-1761.
Haskell, N. A. (1953). The dispersion of surface waves on multilayered media. Bull. Seismol.
  Soc. Am. 43, 17-34.
"""
from __future__ import annotations

import warnings
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike
from scipy import special

from frequency.ground.halfspace import (
    GreenInterpolator,
    Soil,
    gauss_legendre,
    outgoing_sqrt,
    surface_green,
)

__all__ = ["Layer", "LayeredSoil", "surface_kernel", "fourier_kernel", "layered_surface_green",
           "LayeredGreenTable"]


@dataclass(frozen=True)
class Layer:
    """A horizontal soil layer.

    Parameters
    ----------
    thickness : float
        Layer thickness h [m].
    soil : Soil
        Its material (speeds [m/s], density [kg/m^3], damping ratios [-]).
    """

    thickness: float
    soil: Soil

    def __post_init__(self) -> None:
        if not (np.isfinite(self.thickness) and self.thickness > 0):
            raise ValueError(f"layer thickness must be > 0 [m], got {self.thickness}")


@dataclass(frozen=True)
class LayeredSoil:
    """Layers over a half-space, as the moving-load model (:mod:`.moving`) sees a soil.

    The speeds and damping ratios that set its wavenumber nodes are the extremes over the
    materials: ``shear_wave_speed`` and ``rayleigh_speed`` the slowest (the largest
    wavenumbers of the surface waves, and the speed below which the elastic kernel along
    ``w = k v`` is real), ``fastest_rayleigh_speed`` the fastest (the smallest pole
    wavenumbers), the damping ratios the smallest (the poles closest to the real axis).

    Parameters
    ----------
    layers : tuple of Layer
        From the surface down (at least one).
    halfspace : Soil
        The underlying half-space.
    """

    layers: tuple[Layer, ...]
    halfspace: Soil

    def __post_init__(self) -> None:
        if not self.layers:
            raise ValueError("LayeredSoil needs at least one layer")

    @property
    def materials(self) -> list[Soil]:
        """The layers' and the half-space's materials, top down."""
        return [lay.soil for lay in self.layers] + [self.halfspace]

    @property
    def top(self) -> Soil:
        """The top layer's material (the kernel's static asymptote at large wavenumber)."""
        return self.layers[0].soil

    @property
    def shear_wave_speed(self) -> float:
        """Slowest shear-wave speed [m/s]."""
        return min(s.shear_wave_speed for s in self.materials)

    @property
    def rayleigh_speed(self) -> float:
        """Slowest Rayleigh-wave speed of the materials [m/s]."""
        return min(s.rayleigh_speed for s in self.materials)

    @property
    def fastest_rayleigh_speed(self) -> float:
        """Fastest Rayleigh-wave speed of the materials [m/s]."""
        return max(s.rayleigh_speed for s in self.materials)

    @property
    def shear_damping(self) -> float:
        """Smallest shear damping ratio [-]."""
        return min(s.shear_damping for s in self.materials)

    @property
    def compression_damping(self) -> float:
        """Smallest compression damping ratio [-]."""
        return min(s.compression_damping for s in self.materials)

    def elastic(self) -> LayeredSoil:
        """The same stack with every damping ratio zero."""
        import dataclasses

        def el(s: Soil) -> Soil:
            return dataclasses.replace(s, shear_damping=0.0, compression_damping=0.0)

        return LayeredSoil(tuple(Layer(lay.thickness, el(lay.soil)) for lay in self.layers),
                           el(self.halfspace))


def fourier_kernel(soil: LayeredSoil, kappa2: ArrayLike, omega: ArrayLike) -> np.ndarray:
    """2-D Fourier transform of the layered soil's vertical surface receptance [m^3/N].

    ``H(kappa, w) = 2 pi U_z(kappa, |w|)`` (:func:`surface_kernel`), conjugated for ``w < 0``
    (the damping sign(w) convention of :mod:`.moving`: a real response, dissipation at both
    signs); ``w = 0`` takes the elastic moduli at ``|w| = 1e-9`` rad/s (the static limit is
    continuous).

    Parameters
    ----------
    soil : LayeredSoil
    kappa2 : array_like (..., n)
        Squared horizontal wavenumbers > 0 [rad^2/m^2].
    omega : array_like
        Circular frequencies of any sign, broadcast with ``kappa2`` and constant along its
        last axis (one frequency per row) [rad/s].

    Returns
    -------
    ndarray complex, the broadcast shape
    """
    u = np.asarray(kappa2, dtype=float)
    om = np.asarray(omega, dtype=float)
    shape = np.broadcast_shapes(u.shape, om.shape)
    ub = np.broadcast_to(u, shape).reshape(-1, shape[-1] if shape else 1)
    ob = np.broadcast_to(om, shape).reshape(-1, shape[-1] if shape else 1)
    out = np.empty(ub.shape, dtype=complex)
    elastic = soil.elastic()
    for i in range(ub.shape[0]):
        w = float(ob[i, 0])
        if np.any(ob[i] != w):
            raise ValueError("fourier_kernel: omega must be constant along the last axis")
        st = elastic if w == 0 else soil
        h = 2 * np.pi * surface_kernel(np.sqrt(ub[i]), list(st.layers), st.halfspace,
                                       max(abs(w), 1e-9))
        out[i] = np.conj(h) if w < 0 else h
    return out.reshape(shape)


def _moduli(soil: Soil, omega: float) -> tuple[complex, complex, complex]:
    """Complex mu*, k_s*^2, k_p*^2 [Pa, 1/m^2, 1/m^2]."""
    mu = soil.mu_complex
    m = soil.density * soil.cp**2 * (1 + 2j * soil.compression_damping)
    return mu, soil.density * omega**2 / mu, soil.density * omega**2 / m


def _waves(k: np.ndarray, soil: Soil, omega: float, scale: float) -> tuple[np.ndarray, ...]:
    """Partial waves of a layer, in a basis free of cancellation at large k.

    Returns ``(pd, spd, pu, spu, nup, nus)``: the P waves ``pd`` (down, s = -nu_p), ``pu`` (up)
    and the combinations ``spd = S_d + P_d``, ``spu = S_u - P_u``, which are O(k_s^2 / k) and are
    evaluated with ``k - nu = k*^2 / (k + nu)`` (the plain P and S columns become parallel as
    k -> inf and would lose (k / k_s)^2 digits). Stress rows are divided by ``scale`` [Pa].
    """
    mu, ks2, kp2 = _moduli(soil, omega)
    nup, nus = outgoing_sqrt(k * k - kp2), outgoing_sqrt(k * k - ks2)
    m = mu / scale
    t = m * (2 * k * k - ks2)
    ap, as_ = kp2 / (k + nup), ks2 / (k + nus)
    pd = np.stack([-k, -nup, 2 * k * m * nup, t], axis=-1)
    pu = np.stack([-k, nup, -2 * k * m * nup, t], axis=-1)
    tau = m * (ks2 - 2 * k * ap)
    sig = m * (2 * k * as_ - ks2)
    spd = np.stack([-as_, ap, tau, sig], axis=-1)
    spu = np.stack([as_, ap, tau, -sig], axis=-1)
    return pd, spd, pu, spu, nup, nus


def _layer_matrices(k: np.ndarray, lay: Layer, omega: float, scale: float
                    ) -> tuple[np.ndarray, np.ndarray]:
    """Top and bottom (..., 4, 4) matrices of a layer: columns [P_d, S_d+P_d, P_u, S_u-P_u]."""
    pd, spd, pu, spu, nup, nus = _waves(k, lay.soil, omega, scale)
    h = lay.thickness
    ep, es = np.exp(-nup * h), np.exp(-nus * h)
    # e_p - e_s without cancellation: e_s * expm1((nu_s - nu_p) h), nu_s - nu_p = (k_p^2 -
    # k_s^2) / (nu_s + nu_p)
    _, ks2, kp2 = _moduli(lay.soil, omega)
    d = es * np.expm1((kp2 - ks2) / (nus + nup) * h)
    ep, es, d = ep[..., None], es[..., None], d[..., None]
    top = np.stack([pd, spd, pu * ep, spu * es - pu * d], axis=-1)
    bot = np.stack([pd * ep, spd * es + pd * d, pu, spu], axis=-1)
    return top, bot


def surface_kernel(k: ArrayLike, layers: list[Layer], halfspace: Soil, omega: float) -> np.ndarray:
    """Hankel-domain vertical surface displacement U_z(k) per unit point load [m/N * m^2].

    ``w(r) = int_0^inf U_z(k) J0(k r) k dk``; for an empty ``layers`` list this is the
    half-space kernel ``-(1/(2 pi mu*)) k_s*^2 nu_p / F(k)``.

    Parameters
    ----------
    k : array_like (nk,)
        Wavenumbers, real or complex (Im k >= 0 on a lifted path) [rad/m].
    layers : list of Layer
        From the surface down (may be empty).
    halfspace : Soil
        The underlying half-space.
    omega : float
        Circular frequency > 0 [rad/s].

    Returns
    -------
    ndarray (nk,) complex
    """
    k = np.asarray(k, dtype=complex)
    scale = (layers[0].soil if layers else halfspace).mu
    nl = len(layers)
    n = 4 * nl + 2
    mat = np.zeros(k.shape + (n, n), dtype=complex)
    top_cols: np.ndarray  # the first layer's top, or the half-space's without layers
    for i, lay in enumerate(layers):
        top, bot = _layer_matrices(k, lay, omega, scale)
        c0 = 4 * i
        if i == 0:
            mat[..., 0:2, 0:4] = top[..., 2:4, :]
            top_cols = top
        else:
            mat[..., 2 + 4 * (i - 1):2 + 4 * i, c0:c0 + 4] = -top
        mat[..., 2 + 4 * i:6 + 4 * i, c0:c0 + 4] = bot
    pd, spd, _, _, _, _ = _waves(k, halfspace, omega, scale)
    hs = np.stack([pd, spd], axis=-1)
    if nl == 0:
        mat[..., 0:2, 0:2] = hs[..., 2:4, :]
        top_cols = hs
    else:
        mat[..., 2 + 4 * (nl - 1):2 + 4 * nl, 4 * nl:4 * nl + 2] = -hs
    rhs = np.zeros(k.shape + (n,), dtype=complex)
    rhs[..., 1] = -1.0 / (2 * np.pi * scale)
    amp = np.linalg.solve(mat, rhs[..., None])[..., 0]
    width = 4 if nl else 2
    return np.einsum("...j,...j->...", top_cols[..., 1, :], amp[..., :width])


def _path(x1: float, delta: float, x_max: float, panel: float, n_gl: int = 16
          ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Nodes k and weights dk on the lifted path 0 -> x1 (sine bump) -> x_max (real)."""
    g, w = gauss_legendre(n_gl)
    edges = np.unique(np.concatenate([np.linspace(0, x1, max(2, int(np.ceil(x1 / panel)) + 1)),
                                      np.arange(x1, x_max + panel, panel)]))
    lo, hi = edges[:-1, None], edges[1:, None]
    x = (lo + (hi - lo) * (g + 1) / 2).ravel()
    wx = ((hi - lo) / 2 * w).ravel()
    lift = x < x1
    k = x.astype(complex)
    k[lift] += 1j * delta * np.sin(np.pi * x[lift] / x1)
    dk = wx.astype(complex)
    dk[lift] *= 1 + 1j * delta * np.pi / x1 * np.cos(np.pi * x[lift] / x1)
    return k, dk, lift


def layered_surface_green(layers: list[Layer], halfspace: Soil, f_hz: ArrayLike, r: ArrayLike,
                          accuracy: float = 1.0) -> np.ndarray:
    """Vertical surface receptance of layered soil for a vertical point load [m/N].

    Parameters
    ----------
    layers : list of Layer
        Layers from the surface down (empty: the homogeneous half-space).
    halfspace : Soil
        The underlying half-space.
    f_hz : array_like (nf,)
        Frequencies > 0 [Hz].
    r : array_like (nr,)
        Distances > 0 [m].
    accuracy : float
        Scale of the node density [-].

    Returns
    -------
    ndarray (nf, nr) complex
        ``w / P`` [m/N], positive along the load, exp(+i w t).

    Notes
    -----
    One wavenumber problem per frequency (a loop over frequencies, vectorised over the
    wavenumbers and distances inside). Cost grows with f * r_max.
    """
    f = np.atleast_1d(np.asarray(f_hz, dtype=float))
    rr = np.atleast_1d(np.asarray(r, dtype=float))
    if np.any(f <= 0) or np.any(rr <= 0):
        raise ValueError("frequencies [Hz] and distances [m] must be > 0")
    top = layers[0].soil if layers else halfspace
    out = surface_green(top, f, rr)
    if not layers:
        return out
    c_min = min([lay.soil.shear_wave_speed for lay in layers] + [halfspace.shear_wave_speed])
    h1 = layers[0].thickness
    r_max = float(rr.max())
    for i, fi in enumerate(f):
        omega = 2 * np.pi * fi
        x1 = 1.6 * omega / (0.85 * c_min)  # beyond every pole and branch point
        delta = min(1.0 / r_max, 0.2 * x1)
        panel = min(delta, 2.0 / r_max, 0.5 / h1, x1 / 8) / accuracy
        k, dk, lift = _path(x1, delta, x1 + 20.0 / h1, panel)
        rem = (surface_kernel(k, layers, halfspace, omega)
               - surface_kernel(k, [], top, omega)) * k * dk
        # complex J0 (AMOS) on the lifted part, the fast real J0 on the real axis
        out[i] += special.jv(0, np.outer(rr, k[lift])) @ rem[lift]
        j0 = special.j0(np.outer(rr, k[~lift].real))
        out[i] += j0 @ rem[~lift].real + 1j * (j0 @ rem[~lift].imag)
    return out


def _real_axis_nodes(omega: float, layers: list[Layer], halfspace: Soil, r_max: float,
                     accuracy: float = 1.0, n_pole: int = 12, n_uniform: int = 12,
                     uniform_scale: float = 1.0, tail: float = 20.0
                     ) -> tuple[np.ndarray, np.ndarray]:
    """Real-axis Gauss nodes and weights for damped soils [rad/m].

    Between ``0.9 omega / c_p,max`` and ``1.25 omega / (0.85 c_s,min)`` (the poles and branch
    points) geometric panels of width ``zeta x / accuracy`` (at most ``w``) with ``n_pole``
    Gauss points; below and above it uniform panels of width ``uniform_scale * w`` with
    ``n_uniform`` points, to ``tail / h_1`` beyond the pole region (the remainder decays like
    ``exp(-2 k h_1)``); ``w = min(4 / r_max, 0.5 / h_1) / accuracy``.
    """
    soils = [lay.soil for lay in layers] + [halfspace]
    zeta = min(min(s.shear_damping, s.compression_damping) for s in soils)
    c_p_max = max(s.cp for s in soils)
    c_s_min = min(s.shear_wave_speed for s in soils)
    h1 = layers[0].thickness
    wmax = min(4.0 / r_max, 0.5 / h1) / accuracy
    wu = wmax * uniform_scale
    xa = 0.9 * omega / c_p_max
    xb = 1.25 * omega / (0.85 * c_s_min)
    ratio = 1 + zeta / accuracy
    geo = xa * ratio ** np.arange(int(np.ceil(np.log(xb / xa) / np.log(ratio))) + 1)
    geo = _fill(geo, wmax)
    low = np.linspace(0, xa, max(2, int(np.ceil(xa / wu)) + 1))
    high = _fill(np.array([geo[-1], geo[-1] + tail / h1]), wu)
    k_p, w_p = _panels(geo, n_pole)
    k_l, w_l = _panels(low, n_uniform)
    k_h, w_h = _panels(high, n_uniform)
    return np.concatenate([k_l, k_p, k_h]), np.concatenate([w_l, w_p, w_h])


def _fill(edges: np.ndarray, width: float) -> np.ndarray:
    """Panel edges with every gap wider than ``width`` split evenly [rad/m]."""
    gaps = np.ceil(np.diff(edges) / width).astype(int)
    sub = np.arange(gaps.sum()) - np.repeat(np.cumsum(gaps) - gaps, gaps)  # 0..n-1 per gap
    return np.append(np.repeat(edges[:-1], gaps)
                     + sub * np.repeat(np.diff(edges) / gaps, gaps), edges[-1])


def _panels(edges: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Gauss-Legendre nodes and weights of ``n`` points on each panel between ``edges``."""
    g, w = gauss_legendre(n)
    lo, hi = edges[:-1, None], edges[1:, None]
    return (lo + (hi - lo) * (g + 1) / 2).ravel(), ((hi - lo) / 2 * w).ravel()


def _chebyshev_matrix(degree: int) -> tuple[np.ndarray, np.ndarray]:
    """Chebyshev-Lobatto points on [-1, 1] and the matrix from values there to coefficients.

    Returns ``(x, m)`` with ``x_j = -cos(pi j / p)``, ``j = 0..p`` (ascending), and ``m`` such
    that ``c = m @ v`` are the coefficients of the interpolant ``sum_n c_n T_n(x)`` of the values
    ``v`` at ``x`` (Trefethen 2013, ch. 3).
    """
    x = -np.cos(np.pi * np.arange(degree + 1) / degree)
    return x, np.linalg.inv(np.polynomial.chebyshev.chebvander(x, degree))


def _chebyshev_values(c: np.ndarray, x: np.ndarray, panel: np.ndarray) -> np.ndarray:
    """Chebyshev series ``sum_n c[n, panel_j] T_n(x_j)`` -> (nx,) complex.

    ``c`` (p+1, npanels) complex coefficients, ``x`` (nx,) in [-1, 1], ``panel`` (nx,) indices.
    The real matrix ``T_n(x_j)`` (three-term recurrence) is multiplied by each panel's
    coefficients (BLAS), the points sorted by panel: no complex arithmetic per term.
    """
    order = np.argsort(panel, kind="stable")
    xs = x[order]
    t = np.empty((c.shape[0], xs.size))
    t[0] = 1.0
    if c.shape[0] > 1:
        t[1] = xs
    x2 = 2 * xs
    for n in range(2, c.shape[0]):
        np.multiply(x2, t[n - 1], out=t[n])
        t[n] -= t[n - 2]
    ps, start = np.unique(panel[order], return_index=True)
    stop = np.append(start[1:], xs.size)
    ri = np.column_stack([c.real, c.imag])  # (p+1, 2 npanels)
    npan = c.shape[1]
    out = np.empty(x.size, dtype=complex)
    for p_, a, b in zip(ps, start, stop):
        v = ri[:, [p_, npan + p_]].T @ t[:, a:b]
        out[order[a:b]] = v[0] + 1j * v[1]
    return out


def _j0_sums(r: np.ndarray, k: np.ndarray, w: np.ndarray, block: int = 2**22) -> np.ndarray:
    """Hankel sums ``sum_j J0(k_j r_i) w_j`` -> (nr, m), in blocks of ``block`` J0 values.

    ``r`` (nr,) [m], ``k`` (nk,) real [rad/m], ``w`` (nk, m); the blocks bound the memory.
    """
    out = np.empty((r.size, w.shape[1]))
    step = max(1, block // k.size)
    for i in range(0, r.size, step):
        out[i:i + step] = special.j0(np.outer(r[i:i + step], k)) @ w
    return out


#: largest Chebyshev degree of the panels of :class:`LayeredGreenTable` [-]
_TABLE_DEGREE = 32


def _panel_argument(tol: float, degree: int = _TABLE_DEGREE) -> float:
    """A priori half-width K [rad] of a panel, in radians of the demodulated phase.

    ``exp(i K x)`` on [-1, 1] has the Chebyshev coefficients ``2 i^n J_n(K)`` (Trefethen 2013,
    ch. 4): K is the largest argument with ``2 (|J_{p-1}(K)| + |J_p(K)|) <= 100 tol``. The
    factor 100 is calibrated (the band edge omega / (0.9 c_min) is conservative and the waves
    near it carry a fraction of the field): at tol = 1e-6 few panels are bisected.
    """
    k = np.linspace(1.0, degree, 10 * degree)
    tail = 2 * (np.abs(special.jv(degree - 1, k)) + np.abs(special.jv(degree, k)))
    return float(k[tail <= 100 * tol].max(initial=1.0))


#: the table's real-axis quadrature (measured error <= 5e-8 of max(|G|, |G_top|))
_TABLE_NODES: dict[str, Any] = {"accuracy": 0.5, "tail": 10.0, "n_uniform": 24,
                                  "uniform_scale": 3.0}
#: panel bisections allowed below the a priori width (then 33 nodes on about 0.18 shear wavelength)
_TABLE_MAX_SPLITS = 6


class LayeredGreenTable:
    """Layered-soil receptance at many (f, r) by per-frequency Chebyshev tables in r [m/N].

    ``G = G_top + dG``: ``G_top`` is the half-space of the top layer (a
    :class:`~frequency.ground.halfspace.GreenInterpolator`), ``dG`` the layering correction,
    integrated along the **real** wavenumber axis (fast real J0; requires damping ratios >= 0.005
    in every material, so that the poles lie off the axis). Per frequency, ``dG`` is sampled at
    the Chebyshev-Lobatto points of panels in r, and the demodulated ``dG exp(i k_c r)`` is
    interpolated by its degree-32 Chebyshev series on each panel; ``k_c = omega / (1.8 c_min)``
    is the middle of the band 0 .. omega / (0.9 c_min) holding the wavenumbers of the guided and
    body waves, so the interpolated function oscillates at half the rate of ``dG``.

    Error control: the a priori panel width ``2 K / k_c`` follows from ``tol``
    (:func:`_panel_argument`; K = 19.8 rad at 1e-6, about 11 shear wavelengths of the slowest
    material); a panel whose last two Chebyshev coefficients exceed ``tol * s`` is bisected (at
    most 6 times), ``s`` being the smallest ``max(|G|, |G_top|)`` on its nodes. The error is so
    measured relative to ``max(|G|, |G_top|)``: the pointwise relative error wherever
    ``|G| >= |G_top|``, and relative to the top layer's half-space field near an interference
    minimum of ``G``, where ``|G| << |G_top|`` and a pointwise relative error is ill-posed (the
    table's error is an absolute error in ``dG``, and ``|dG| ~ |G_top|`` there).

    Parameters
    ----------
    layers : list of Layer
        Layers from the surface down (at least one).
    halfspace : Soil
        The underlying half-space.
    f_hz : array_like (nf,)
        The frequencies that will be requested [Hz].
    r_min, r_max : float
        Distance range needed [m]; the table covers ``0.9 r_min .. 1.02 r_max``.
    tol : float
        Interpolation tolerance relative to ``max(|G|, |G_top|)`` [-].

    Attributes
    ----------
    error_estimate : ndarray (nf,)
        Largest a posteriori interpolation error estimate per frequency, relative to
        ``max(|G|, |G_top|)`` [-] (<= ``tol`` unless the bisection limit or the rounding floor
        of the wavenumber sums was reached).
    samples : ndarray (nf,)
        Distances at which ``dG`` was evaluated per frequency (rejected panels included) [-].

    Warns
    -----
    UserWarning
        When the bisection limit or the rounding floor of the wavenumber sums leaves
        ``error_estimate`` above ``tol``.

    Notes
    -----
    Measured against :func:`layered_surface_green` (lifted path) at off-grid distances, 1-250 Hz,
    1-64 m, three soils: see ``docs/ground.md`` and ``tests/test_ground_layered.py``. The error
    then includes the real-axis quadrature (about 5e-8) and the ``GreenInterpolator`` of the
    top half-space (1e-7, up to 1e-4 of very small values far out).

    References
    ----------
    Trefethen, L. N. (2013). Approximation Theory and Approximation Practice. SIAM, ch. 3-4
    (Chebyshev interpolation; coefficient decay as error estimate).
    """

    def __init__(self, layers: list[Layer], halfspace: Soil, f_hz: ArrayLike, r_min: float,
                 r_max: float, tol: float = 1e-6) -> None:
        if not layers:
            raise ValueError("LayeredGreenTable needs at least one layer")
        if not tol > 0:
            raise ValueError(f"LayeredGreenTable tol must be > 0 [-], got {tol}")
        soils = [lay.soil for lay in layers] + [halfspace]
        if min(min(s.shear_damping, s.compression_damping) for s in soils) < 0.005:
            raise ValueError("layered soil in the passage computation needs damping ratios "
                             ">= 0.005 in every layer and the half-space [-]")
        self.f_hz = np.atleast_1d(np.asarray(f_hz, dtype=float))
        if np.any(self.f_hz <= 0) or np.any(np.diff(self.f_hz) <= 0):
            raise ValueError("LayeredGreenTable frequencies [Hz] must be > 0 and increasing")
        self.tol = float(tol)
        r_lo, r_hi = 0.9 * r_min, 1.02 * r_max
        self._r_range = (r_lo, r_hi)
        self._top = GreenInterpolator(layers[0].soil, a0_max=2 * np.pi * self.f_hz.max() * r_hi
                                      / layers[0].soil.shear_wave_speed)
        c_min = min(s.shear_wave_speed for s in soils)
        self._kc = 2 * np.pi * self.f_hz / (1.8 * c_min)
        self._edges: list[np.ndarray] = []
        self._coef: list[np.ndarray] = []
        self.error_estimate = np.zeros(self.f_hz.size)
        self.samples = np.zeros(self.f_hz.size, dtype=int)
        k_half = _panel_argument(self.tol)
        for i, fi in enumerate(self.f_hz):
            edges, coef, est, n = self._row(layers, halfspace, fi, self._kc[i],
                                            2 * k_half / self._kc[i])
            self._edges.append(edges)
            self._coef.append(coef)
            self.error_estimate[i], self.samples[i] = est, n
        worst = int(np.argmax(self.error_estimate))
        if self.error_estimate[worst] > self.tol:
            warnings.warn(
                f"layered soil table: interpolation error estimate "
                f"{self.error_estimate[worst]:.1e} (relative to max(|G|, |G_top|)) above the "
                f"tolerance {self.tol:.0e} at {self.f_hz[worst]:g} Hz: bisection limit or "
                "rounding floor of the wavenumber sums reached", UserWarning, stacklevel=2)

    def _row(self, layers: list[Layer], halfspace: Soil, f_hz: float, kc: float,
             width: float) -> tuple[np.ndarray, np.ndarray, float, int]:
        """One frequency's panels: edges (np+1,) [m], coefficients (<= p+1, np), error, samples."""
        omega = 2 * np.pi * f_hz
        r_lo, r_hi = self._r_range
        k, dk = _real_axis_nodes(omega, layers, halfspace, r_hi, **_TABLE_NODES)
        rem = (surface_kernel(k, layers, halfspace, omega)
               - surface_kernel(k, [], layers[0].soil, omega)) * k * dk
        rem2 = np.column_stack([rem.real, rem.imag])
        noise = 100 * np.finfo(float).eps * np.abs(rem).sum()  # rounding floor of the J0 sums
        x, to_coef = _chebyshev_matrix(_TABLE_DEGREE)
        e = np.linspace(r_lo, r_hi, int(np.ceil((r_hi - r_lo) / width)) + 1)
        a, b = e[:-1], e[1:]
        kept_a, kept_c, kept_s, est_max, n = [], [], [], 0.0, 0
        for depth in range(_TABLE_MAX_SPLITS + 1):
            rr = 0.5 * (a + b)[:, None] + 0.5 * (b - a)[:, None] * x
            v = _j0_sums(rr.ravel(), k, rem2)
            n += rr.size
            dg = (v[:, 0] + 1j * v[:, 1]).reshape(rr.shape)
            gt = self._top(f_hz, rr)
            scale = np.maximum(np.abs(gt), np.abs(gt + dg)).min(axis=1)
            c = (dg * np.exp(1j * kc * rr)) @ to_coef.T
            tail = np.abs(c[:, -1]) + np.abs(c[:, -2])
            ok = (tail <= np.maximum(self.tol * scale, noise)) | (depth == _TABLE_MAX_SPLITS)
            kept_a.append(a[ok])
            kept_c.append(c[ok])
            kept_s.append(scale[ok])
            if ok.any():
                est_max = max(est_max, float((tail[ok] / scale[ok]).max()))
            mid = 0.5 * (a + b)
            a, b = np.concatenate([a[~ok], mid[~ok]]), np.concatenate([mid[~ok], b[~ok]])
            if a.size == 0:
                break
        lo = np.concatenate(kept_a)
        order = np.argsort(lo)
        coef = np.concatenate(kept_c)[order].T
        # drop the trailing coefficients below 0.1 tol s / (p + 1) on every panel (together
        # < 0.1 tol s; cheaper evaluation)
        big = np.abs(coef) > np.concatenate(kept_s)[order] * 0.1 * self.tol / (_TABLE_DEGREE + 1)
        length = max(2, int(np.flatnonzero(big.any(axis=1)).max(initial=0)) + 1)
        return np.append(lo[order], r_hi), coef[:length], est_max, n

    def __call__(self, f_hz: ArrayLike, r: ArrayLike) -> np.ndarray:
        """Receptance [m/N] broadcast over ``f_hz`` (values of the table) and ``r`` [m]."""
        f0, r0 = np.asarray(f_hz, dtype=float), np.asarray(r, dtype=float)
        f, rr = np.broadcast_arrays(f0, r0)
        if rr.min() < self._r_range[0] or rr.max() > self._r_range[1]:
            raise ValueError(f"distances {rr.min():.4g}..{rr.max():.4g} m outside the table "
                             f"{self._r_range[0]:.4g}..{self._r_range[1]:.4g} m")
        idx = np.clip(np.searchsorted(self.f_hz, f0.ravel()), 0, self.f_hz.size - 1)
        if not np.allclose(self.f_hz[idx], f0.ravel(), rtol=1e-12, atol=0):
            raise ValueError("LayeredGreenTable: frequency not in the table")
        out = self._top(f, rr).astype(complex)
        if f0.size * r0.size == rr.size and f0.ndim == r0.ndim and r0.size > 1:
            # outer form (frequencies along some axes, distances along the others, as
            # footprint_green asks): one row per frequency, no sorting of the points
            fa, ra = np.broadcast_to(f0, f0.shape), np.broadcast_to(r0, r0.shape)
            f_ax = tuple(a for a in range(f0.ndim) if f0.shape[a] > 1)
            if not any(r0.shape[a] > 1 for a in f_ax):
                of = np.moveaxis(out, f_ax, tuple(range(len(f_ax)))).reshape(f0.size, -1)
                fr = np.moveaxis(fa, f_ax, tuple(range(len(f_ax)))).reshape(f0.size, -1)[:, 0]
                r_row = np.moveaxis(ra, f_ax, tuple(range(len(f_ax)))).reshape(-1)
                idx = np.clip(np.searchsorted(self.f_hz, fr), 0, self.f_hz.size - 1)
                for row, i in enumerate(idx):
                    of[row] += self._delta(i, r_row)
                return np.moveaxis(of.reshape(np.moveaxis(out, f_ax, tuple(
                    range(len(f_ax)))).shape), tuple(range(len(f_ax))), f_ax)
        out = out.ravel()
        idx = np.clip(np.searchsorted(self.f_hz, f.ravel()), 0, self.f_hz.size - 1)
        r_flat = rr.ravel()
        order = np.argsort(idx, kind="stable")
        rows, start = np.unique(idx[order], return_index=True)
        for i, sel in zip(rows, np.split(order, start[1:])):
            out[sel] += self._delta(i, r_flat[sel])
        return out.reshape(rr.shape)

    def _delta(self, i: int, r: np.ndarray) -> np.ndarray:
        """The layering correction dG of table row ``i`` at distances ``r`` (nr,) [m/N]."""
        e = self._edges[i]
        j = np.clip(np.searchsorted(e, r, side="right") - 1, 0, e.size - 2)
        x = (2 * r - e[j] - e[j + 1]) / (e[j + 1] - e[j])
        return _chebyshev_values(self._coef[i], x, j) * np.exp(-1j * self._kc[i] * r)
