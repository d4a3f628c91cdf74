"""Load spread over the sleeper footprint.

The force a sleeper transmits to the soil is spread over the rectangular footprint ``length``
(across the track, along the sleeper) x ``width`` (along the track): uniformly (the
flexible-footprint assumption), or, along the sleeper, with a frequency-dependent pressure
shape ``p(f, u)`` (the ballast pressure of the Ritz sleeper,
:func:`frequency.sleeper.ballast_pressure`), normalised to a unit total force. The surface
displacement at a receiver is the pressure-weighted footprint average of the point-load Green's
function (uniform pressure shown),

    G_fp(x_r, y_r) = (1 / A) int_A G(|(x_r, y_r) - (x', y')|) dA',

evaluated by a tensor Gauss-Legendre rule whose order follows the shortest shear wavelength on
the footprint. (A rigid sleeper would concentrate the contact pressure towards its edges; at
receivers a few footprint sizes away the difference is small, see Kausel 2006, ch. 12.)

Coordinates: ``x`` along the track (the sleeper centre at ``x_s``), ``y`` across it from the
track axis; receivers lie on the surface at ``(0, y_r)`` with ``y_r`` outside the footprint.
"""
from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import ArrayLike

__all__ = ["gauss_rectangle", "gauss_order", "footprint_green"]


def gauss_order(size: float, k_max: float, minimum: int = 2) -> int:
    """Gauss-Legendre order for a footprint side ``size`` [m] and wavenumber ``k_max`` [rad/m].

    ``n = max(minimum, ceil(0.5 k_max size + 2))`` (about 3 points per shear wavelength plus two),
    enough for a smooth oscillatory integrand [-].
    """
    return int(max(minimum, np.ceil(0.5 * k_max * size + 2)))


def gauss_rectangle(length: float, width: float, n_length: int,
                    n_width: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Gauss points of a centred rectangle with weights that sum to one.

    Parameters
    ----------
    length : float
        Side along ``y`` (across the track) [m].
    width : float
        Side along ``x`` (along the track) [m].
    n_length, n_width : int
        Gauss orders along each side [-].

    Returns
    -------
    (ndarray, ndarray, ndarray)
        ``x`` [m], ``y`` [m] and weights [-] of the n_length * n_width points.
    """
    if not (length > 0 and width > 0):
        raise ValueError(f"footprint length and width must be > 0 [m], got {length}, {width}")
    ty, wy = np.polynomial.legendre.leggauss(n_length)
    tx, wx = np.polynomial.legendre.leggauss(n_width)
    x = np.repeat(tx * width / 2, n_length)
    y = np.tile(ty * length / 2, n_width)
    w = np.repeat(wx / 2, n_length) * np.tile(wy / 2, n_width)
    return x, y, w


def footprint_green(green: Callable[..., np.ndarray], f_hz: ArrayLike, sleeper_x: ArrayLike,
                    receiver_y: ArrayLike, length: float, width: float, k_max: float,
                    pressure: Callable[[np.ndarray], np.ndarray] | None = None,
                    min_length_order: int = 2) -> np.ndarray:
    """Footprint-averaged receptance from sleepers at ``sleeper_x`` to receivers at ``receiver_y``.

    Parameters
    ----------
    green : callable
        ``green(f_hz, r)`` -> point-load receptance [m/N], broadcasting over its arguments
        (e.g. a :class:`~frequency.ground.halfspace.GreenInterpolator`).
    f_hz : array_like, shape (nf,)
        Frequencies [Hz].
    sleeper_x : array_like, shape (ns,)
        Sleeper-centre positions along the track relative to the receivers' cross-section [m].
    receiver_y : array_like, shape (nr,)
        Receiver distances from the track axis [m], each > length / 2.
    length, width : float
        Footprint dimensions across and along the track [m].
    k_max : float
        Largest shear wavenumber omega / c_s on the axis [rad/m] (sets the Gauss order).
    pressure : callable, optional
        ``pressure(u)`` -> (nf, nu) complex pressure shape along the sleeper at the positions
        ``u`` from its centre (|u| <= length / 2) [any unit]; normalised here so that the
        footprint carries a unit force at every frequency. Default: uniform.
    min_length_order : int
        Smallest Gauss order along the sleeper (raise it to resolve the pressure shape) [-].

    Returns
    -------
    ndarray of complex, shape (nf, ns, nr)
        Surface displacement per unit total sleeper force [m/N].

    Raises
    ------
    ValueError
        A receiver on or inside the footprint.
    """
    f = np.asarray(f_hz, dtype=float)
    xs = np.asarray(sleeper_x, dtype=float)
    yr = np.asarray(receiver_y, dtype=float)
    if np.any(yr <= length / 2):
        raise ValueError(
            f"receivers must lie outside the sleeper footprint: distances > {length / 2:g} m "
            f"(half the footprint length), got {yr.min():g} m"
        )
    gx, gy, gw = gauss_rectangle(length, width,
                                 gauss_order(length, k_max, max(2, min_length_order)),
                                 gauss_order(width, k_max))
    dx = xs[:, None, None] + gx[None, None, :]           # (ns, 1, ng)
    dy = yr[None, :, None] - gy[None, None, :]           # (1, nr, ng)
    r = np.sqrt(dx**2 + dy**2)                           # (ns, nr, ng)
    weights: np.ndarray = np.broadcast_to(gw, (f.size, gw.size))
    if pressure is not None:
        p = np.asarray(pressure(gy), dtype=complex)
        if p.shape != (f.size, gy.size):
            raise ValueError(f"pressure(u) must return shape {(f.size, gy.size)}, got {p.shape}")
        wp = gw[None, :] * p
        weights = wp / wp.sum(axis=1, keepdims=True)
    out = np.empty((f.size, xs.size, yr.size), dtype=complex)
    for i in range(0, f.size, 64):  # blocks bound memory; vectorised inside each block
        fb = f[i:i + 64]
        g = green(fb[:, None, None, None], r[None])     # (nb, ns, nr, ng)
        out[i:i + 64] = np.einsum("fsrg,fg->fsr", g, weights[i:i + 64])
    return out
