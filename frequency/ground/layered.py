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

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike
from scipy import special

from frequency.ground.halfspace import Soil, _gauss, _nu, surface_green

__all__ = ["Layer", "surface_kernel", "layered_surface_green", "LayeredGreenTable"]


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
    nup, nus = _nu(k * k - kp2), _nu(k * k - ks2)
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
    g, w = _gauss(n_gl)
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
                     accuracy: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """Real-axis Gauss nodes for damped soils [rad/m].

    Geometric panels (width zeta x) where the poles and branch points lie, uniform panels of
    width <= min(4 / r_max, 0.5 / h_1) elsewhere; 12 Gauss points per panel.
    """
    soils = [lay.soil for lay in layers] + [halfspace]
    zeta = min(min(s.shear_damping, s.compression_damping) for s in soils)
    c_p_max = max(s.cp for s in soils)
    c_s_min = min(s.shear_wave_speed for s in soils)
    h1 = layers[0].thickness
    wmax = min(4.0 / r_max, 0.5 / h1) / accuracy
    xa = 0.9 * omega / c_p_max
    xb = 1.25 * omega / (0.85 * c_s_min)
    ratio = 1 + zeta / accuracy
    geo = xa * ratio ** np.arange(int(np.ceil(np.log(xb / xa) / np.log(ratio))) + 1)
    geo = geo[np.concatenate([[True], np.diff(geo) < wmax])]
    edges = np.concatenate([np.linspace(0, xa, max(2, int(np.ceil(xa / wmax)) + 1))[:-1],
                            geo])
    # fill any gap wider than wmax, then the uniform tail to xb + 20 / h1
    tail = np.arange(edges[-1], max(xb, edges[-1]) + 20.0 / h1 + wmax, wmax)
    edges = np.unique(np.concatenate([edges, tail]))
    gaps = np.ceil(np.diff(edges) / wmax).astype(int)
    edges = np.concatenate([np.linspace(a, b, n + 1)[:-1] for a, b, n in
                            zip(edges[:-1], edges[1:], gaps)] + [edges[-1:]])
    g, w = _gauss(12)
    lo, hi = edges[:-1, None], edges[1:, None]
    return (lo + (hi - lo) * (g + 1) / 2).ravel(), ((hi - lo) / 2 * w).ravel()


class LayeredGreenTable:
    """Layered-soil receptance at many (f, r) by per-frequency spline tables in r [m/N].

    ``G = G_top + dG``: ``G_top`` is the half-space of the top layer (a
    :class:`~frequency.ground.halfspace.GreenInterpolator`, exact to 1e-5), ``dG`` the layering
    correction integrated along the **real** wavenumber axis (fast real J0; requires damping
    ratios >= 0.005 in every material, so that the poles lie off the axis) on an r grid of
    spacing lambda_s/12 and splined (about 1e-4). Checked against
    :func:`layered_surface_green` (lifted path).

    Parameters
    ----------
    layers : list of Layer
    halfspace : Soil
    f_hz : array_like (nf,)
        The frequencies that will be requested [Hz].
    r_min, r_max : float
        Distance range needed [m].
    """

    def __init__(self, layers: list[Layer], halfspace: Soil, f_hz: ArrayLike, r_min: float,
                 r_max: float):
        from scipy.interpolate import CubicSpline

        from frequency.ground.halfspace import GreenInterpolator

        if not layers:
            raise ValueError("LayeredGreenTable needs at least one layer")
        soils = [lay.soil for lay in layers] + [halfspace]
        if min(min(s.shear_damping, s.compression_damping) for s in soils) < 0.005:
            raise ValueError("layered soil in the passage computation needs damping ratios "
                             ">= 0.005 in every layer and the half-space [-]")
        self.f_hz = np.asarray(f_hz, dtype=float)
        top = layers[0].soil
        c_min = min(s.shear_wave_speed for s in soils)
        r_lo, r_hi = 0.9 * r_min, 1.02 * r_max
        self._top = GreenInterpolator(top, a0_max=2 * np.pi * self.f_hz.max() * r_hi
                                      / top.shear_wave_speed)
        self._splines = []
        for fi in self.f_hz:
            omega = 2 * np.pi * fi
            dr = min(c_min / fi / 12, (r_hi - r_lo) / 24)
            rg = np.arange(r_lo, r_hi + dr, dr)
            k, dk = _real_axis_nodes(omega, layers, halfspace, r_hi)
            rem = (surface_kernel(k, layers, halfspace, omega)
                   - surface_kernel(k, [], top, omega)) * k * dk
            j0 = special.j0(np.outer(rg, k))
            dg = j0 @ rem.real + 1j * (j0 @ rem.imag)
            self._splines.append(CubicSpline(rg, np.column_stack([dg.real, dg.imag])))
        self._r_range = (r_lo, r_hi)

    def __call__(self, f_hz: ArrayLike, r: ArrayLike) -> np.ndarray:
        """Receptance [m/N] broadcast over ``f_hz`` (values of the table) and ``r``."""
        f, rr = np.broadcast_arrays(np.asarray(f_hz, dtype=float), np.asarray(r, dtype=float))
        if rr.min() < self._r_range[0] or rr.max() > self._r_range[1]:
            raise ValueError(f"distances {rr.min():.4g}..{rr.max():.4g} m outside the table "
                             f"{self._r_range[0]:.4g}..{self._r_range[1]:.4g} m")
        idx = np.searchsorted(self.f_hz, f)
        idx = np.clip(idx, 0, self.f_hz.size - 1)
        if not np.allclose(self.f_hz[idx], f, rtol=1e-12, atol=0):
            raise ValueError("LayeredGreenTable: frequency not in the table")
        out = self._top(f, rr).astype(complex)
        for i in np.unique(idx):
            sel = idx == i
            v = self._splines[i](rr[sel])
            out[sel] += v[..., 0] + 1j * v[..., 1]
        return out
