"""Moving harmonic load on the periodically (discretely) supported infinite rail.

The rail (Euler or Rayleigh, :mod:`frequency.bay`) rests on identical supports at x_s = s d, each
the rail-seat impedance K_s(w) = k*/(1 + k* W2(w)) of the scenario (railpad in series with the
sleeper, every sleeper model, ballast: :meth:`frequency.foundation.ContinuousFoundation.transfer`
``"Q1"``, the same impedance as :func:`frequency.model.track_receptances` uses). A load
P exp(i W t) moves at speed v, at x_L(t) = x0 + v t. In the frame moving with the load the
response is periodic with period d/v; at a point xi ahead of the load

    w(x_L(t) + xi, t) = P exp(i W t) sum_n alpha_n(W; xi, x0) exp(i 2 pi n v t / d),

the n-th term at the fixed-frame frequency W + 2 pi n v/d. The load's phase over the sleepers
enters only as alpha_n(W; xi, x0) = exp(i 2 pi n x0/d) alpha_n(W; xi, 0); this module returns
alpha_n(W; xi) = alpha_n(W; xi, 0) (load over a sleeper at t = 0). For v -> 0,
sum_n alpha_n(W; 0) exp(i 2 pi n x0/d) is the standing-load receptance at x0.

Method: Fourier transform (Sheng, Jones & Thompson 2005)
-------------------------------------------------------
At fixed-frame frequency w the moving load is the travelling wave (P/v) exp(-i kappa (x - x0)),
kappa = (w - W)/v. The periodic track answers a Bloch wave: the support forces are
R_s = R_0 exp(-i kappa s d), and by Poisson summation the rail deflection is

    w(x, w) = (P/v) e^{i kappa x0} [e^{-i kappa x} G(kappa)
                                    - (r/d) sum_m e^{-i kappa_m x} G(kappa_m)],
    r = K_s G(kappa) d / (d + K_s S),  S(kappa, w) = sum_m G(kappa_m),  kappa_m = kappa + 2 pi m/d,

G = 1/D(k, w) the free rail (:func:`frequency.bay.beam_stiffness`), S in closed form
(:func:`frequency.bay.periodic_flexibility`). The support-force system is thus one scalar per
wavenumber (diagonal). Integrating over w = W + kappa v at the moving point gives

    alpha_n(W; xi) = 1/(2 pi) int dkappa e^{-i kappa xi} [ delta_n0 G(kappa)
                     - e^{i 2 pi n xi/d} K_s G(kappa) G(kappa - 2 pi n/d) / (d + K_s S) ],

all at w = W + kappa v. The real-axis poles of the undamped free rail cancel between the terms.
The railpad force at the sleeper at distance y behind the load is
R(t) = P exp(i W t) rho(x_L - x_s), rho(y) = 1/(2 pi) int e^{i kappa y} r dkappa; the sleeper
deflection and the ballast force multiply r by W2(w) and Q2/Q1(w).

Method: Floquet transfer matrix of one bay (Mead)
-------------------------------------------------
Independent evaluation of the same harmonics for the rail deflection (:func:`harmonics_tm`): the
homogeneous part of the Bloch response is propagated through one bay by the exact transfer matrix
(:func:`frequency.bay.transfer_matrix`) with the Bloch condition z(d+) = lam z(0+),
lam = exp(-i kappa d), and the shear jump -K_s w(0) at the support; its values on a grid over
the bay give the moving-point response as a function of the load's position in the bay, whose
Fourier coefficients are alpha_n. No lattice sum, no closed form.

Coupling and stability
----------------------
With several co-moving loads (wheels at x_j + v t), the response at wheel j to the load at wheel
k is sum_n alpha_{jk,n} exp(i (W + 2 pi n v/d) t), alpha_{jk,n} = exp(i 2 pi n x_k/d)
alpha_n(W; x_j - x_k) (:func:`wheel_harmonics`). A wheel of receptance alpha_w on a contact spring
k_H coupled to these harmonics is a time-periodic system; its Floquet exponents are the zeros of
the Hill determinant det[ (alpha_w(W_n) + 1/k_H) delta_nm + alpha_{n-m}(W_m) ] in the complex W
plane; :func:`hill_stability` counts those with growth rate above a threshold by the argument
principle over one period strip (parametric instability, Metrikine & Verichev).

References
----------
.. [1] Sheng, X., Jones, C. J. C. & Thompson, D. J. (2005). Responses of infinite periodic
       structures to moving or stationary harmonic loads. J. Sound Vib. 282, 125-149.
.. [2] Mead, D. J. (1970). Free wave propagation in periodically supported, infinite beams.
       J. Sound Vib. 11, 181-197.
.. [3] Belotserkovskiy, P. M. (1996). On the oscillations of infinite periodic beams subjected to
       a moving concentrated force. J. Sound Vib. 193, 705-712.
.. [4] Nordborg, A. (1998). Vertical rail vibrations: parametric excitation. Acta Acustica 84,
       289-300.
.. [5] Metrikine, A. V. & Verichev, S. N. (2001). Instability of vibration of a moving two-mass
       oscillator on a flexibly supported Timoshenko beam. Arch. Appl. Mech. 71, 613-624.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable

import numpy as np

from frequency import bay as _bay
from frequency import foundation as _foundation

__all__ = [
    "PeriodicTrack", "periodic_track", "quadrature", "MovingHarmonics", "harmonics",
    "harmonics_tm", "wheel_harmonics", "support_force_kernel", "StabilityResult",
    "hill_stability", "hill_matrix", "wheel_stability",
]


@dataclass(frozen=True)
class PeriodicTrack:
    """Rail on identical supports every ``spacing``.

    Attributes
    ----------
    beam : BeamSection
        Rail bending properties.
    spacing : float
        Sleeper spacing d [m].
    foundation : ContinuousFoundation
        Support impedances: ``transfer("Q1", w)`` is K_s(w) per rail seat [N/m],
        ``sleeper.W2`` [m/N] and ``sleeper.ground`` [-] per rail-seat force.
    """

    beam: _bay.BeamSection
    spacing: float
    foundation: _foundation.ContinuousFoundation

    def seat_impedance(self, omega: np.ndarray) -> np.ndarray:
        """Rail-seat impedance K_s(w) = k*/(1 + k* W2) [N/m], real or complex ``omega``."""
        return self.foundation.transfer("Q1", omega)


def periodic_track(track: Any, sleeper_modes: int | None = None) -> PeriodicTrack:
    """The discrete support of a scenario ``[track]`` section as a :class:`PeriodicTrack`.

    Parameters
    ----------
    track : Track
        Scenario track (rail, railpad, sleeper of either model, ballast, spacing).
    sleeper_modes : int, optional
        Sine terms of a Ritz sleeper (default: as
        :func:`frequency.foundation.continuous_foundation`).
    """
    return PeriodicTrack(beam=_bay.beam_section(track.rail), spacing=float(track.sleeper.spacing),
                         foundation=_foundation.continuous_foundation(track, sleeper_modes))


def quadrature(pt: PeriodicTrack, omega_max: float, speed: float, nharm: int,
               panel: float | None = None, order: int = 8
               ) -> tuple[np.ndarray, np.ndarray, float]:
    """Composite Gauss-Legendre nodes and weights in kappa on the whole real line.

    Fine panels of width ``panel`` [rad/m] (default min(0.1, 0.02 k_c)) up to
    K1 = 6 k_c + 2 pi nharm/d, where k_c is the largest of the free bending wavenumber at the
    largest fixed-frame frequency reached, the support wavenumber (K_s(0)/(d E I))^(1/4) and
    1 rad/m; geometric panels to 40 K1 beyond. Returns nodes, weights and the cut-off [rad/m].
    """
    kc, K1 = wavenumber_scales(pt, omega_max, speed, nharm)
    h = panel if panel is not None else min(0.1, 0.02 * kc)
    fine = np.linspace(-K1, K1, int(np.ceil(2 * K1 / h)) + 1)
    tail = np.geomspace(K1, 40.0 * K1, 120)[1:]
    e = np.concatenate([-tail[::-1], fine, tail])
    xg, wg = np.polynomial.legendre.leggauss(order)
    a, c = e[:-1, None], e[1:, None]
    k = (0.5 * (c - a) * xg + 0.5 * (a + c)).ravel()
    w = (0.5 * (c - a) * wg).ravel()
    return k, w, float(e[-1])


def wavenumber_scales(pt: PeriodicTrack, omega_max: float, speed: float, nharm: int
            ) -> tuple[float, float]:
    """Characteristic wavenumber k_c and fine-panel range K1 of :func:`quadrature` [rad/m]."""
    b = pt.beam
    ks = float(np.real(pt.seat_impedance(np.array([0.0])))[0]) / pt.spacing
    k_found = _bay.foundation_wavenumber(b.EI, max(ks, 1.0))
    shift = 2.0 * np.pi * nharm / pt.spacing
    kc = max(k_found, 1.0, _bay.free_wavenumber(b.EI, b.m, max(omega_max, 1.0)))
    for _ in range(2):  # the frequencies reached grow with the range: w = W + kappa v
        K1 = 6.0 * kc + shift
        kc = max(kc, _bay.free_wavenumber(b.EI, b.m, omega_max + abs(speed) * K1))
    return kc, 6.0 * kc + shift


@dataclass(frozen=True)
class MovingHarmonics:
    """Moving-frame harmonics of a co-moving output per unit load amplitude.

    Attributes
    ----------
    omega : ndarray (nf,)
        Load frequencies W [rad/s] (real or complex).
    speed : float
        Load speed v [m/s].
    n : ndarray (2N+1,)
        Harmonic numbers -N..N; harmonic n is at the fixed-frame frequency W + 2 pi n v/d.
    offsets : ndarray
        Response points xi ahead of the load [m].
    outputs : dict
        name -> ndarray (nf, 2N+1) + offsets.shape: ``v1`` rail deflection [m/N], ``M1`` rail
        bending moment [N m/N] (sagging positive), ``Q1`` railpad force under the point [N/N],
        ``v2`` sleeper deflection [m/N] and ``Q2`` force into the ground [N/N] under the point,
        interpolated linearly between the two neighbouring sleepers (as in
        :func:`frequency.rail.rail_discrete`). Load over a sleeper at t = 0.
    spacing : float
        Sleeper spacing d [m].
    nodes : int
        Number of wavenumber quadrature nodes.
    warnings : list of str
        Doubts found by the checks of :func:`harmonics` (quadrature, truncation).
    """

    omega: np.ndarray
    speed: float
    n: np.ndarray
    offsets: np.ndarray
    outputs: dict[str, np.ndarray]
    spacing: float
    nodes: int
    warnings: list[str] = field(default_factory=list)

    def sideband_frequencies(self) -> np.ndarray:
        """Fixed-frame frequencies W + 2 pi n v/d of the harmonics, (nf, 2N+1) [rad/s]."""
        return self.omega[:, None] + 2.0 * np.pi * self.n[None, :] * self.speed / self.spacing

    def at_phase(self, name: str, x0: float) -> np.ndarray:
        """Harmonics for the load at x0 [m] past a sleeper at t = 0: factor exp(i 2 pi n x0/d)."""
        ph = np.exp(2j * np.pi * self.n * x0 / self.spacing)
        a = self.outputs[name]
        return a * ph.reshape((1, -1) + (1,) * (a.ndim - 2))


_SUPPORT = ("Q1", "v2", "Q2")


def _support_transfer(pt: PeriodicTrack, name: str, om: np.ndarray) -> np.ndarray | float:
    if name == "Q1":
        return 1.0
    if name == "v2":
        return pt.foundation.sleeper.W2(om)
    return pt.foundation.sleeper.ground(om)


def _bay_points(d: float, m: int = 24) -> tuple[np.ndarray, np.ndarray]:
    """Gauss-Legendre points and weights on [0, d] (the under-point fields are smooth inside)."""
    xg, wg = np.polynomial.legendre.leggauss(m)
    return 0.5 * d * (xg + 1.0), 0.5 * d * wg


def harmonics(pt: PeriodicTrack, omega: np.ndarray, speed: float, nharm: int,
              offsets: np.ndarray | float = 0.0, outputs: tuple[str, ...] = ("v1",),
              panel: float | None = None, chunk: int | None = None,
              check: bool = True) -> MovingHarmonics:
    """Moving-load harmonics alpha_n(W; xi) by the Fourier-transform method, batched over W.

    Parameters
    ----------
    pt : PeriodicTrack
        The periodic track.
    omega : array_like (nf,)
        Load frequencies W [rad/s]; any sign; complex values (Im W < 0: growing load) give the
        analytic continuation used by :func:`hill_stability`.
    speed : float
        Load speed v [m/s] (0: standing load; alpha_n are then the Fourier coefficients of the
        standing receptance over the load position in the bay).
    nharm : int
        Harmonics n = -nharm..nharm.
    offsets : float or array_like
        Response points xi ahead of the load [m] (any shape).
    outputs : tuple of str
        Any of ``v1``, ``M1``, ``Q1``, ``v2``, ``Q2`` (see :class:`MovingHarmonics`).
    panel : float, optional
        Fine quadrature panel width [rad/m].
    chunk : int, optional
        Frequencies per block (memory); default from the problem size.
    check : bool
        Recompute the lowest and highest frequency with panels of half the width and warn if
        any output changes by more than 1e-6 of its largest harmonic; warn if an outer harmonic
        +-nharm exceeds 1e-3 of the largest (truncation).

    Returns
    -------
    MovingHarmonics
    """
    res = _harmonics(pt, omega, speed, nharm, offsets, outputs, panel, chunk)
    if not check:
        return res
    om = res.omega
    if om.size and np.all(np.isfinite(om)):
        idx = [int(np.argmin(np.abs(om))), int(np.argmax(np.abs(om)))]
        ends = om[idx]
        h = panel if panel is not None else _default_panel(pt, om, speed, nharm)
        fine = _harmonics(pt, ends, speed, nharm, offsets, outputs, 0.5 * h, chunk)
        for name, a in res.outputs.items():
            ref = fine.outputs[name]
            scale = np.max(np.abs(ref))
            change = float(np.max(np.abs(a[idx] - ref)) / scale) if scale > 0 else 0.0
            if change > 1e-6:
                res.warnings.append(f"{name}: wavenumber quadrature changes by {change:.1e} "
                                    f"with panels of half the width ({h:.3g} rad/m): give a "
                                    "smaller panel")
    for name, a in res.outputs.items():
        big = np.max(np.abs(a), axis=1)
        outer = np.maximum(np.abs(a[:, 0]), np.abs(a[:, -1]))
        ratio = float(np.max(outer / np.where(big > 0, big, 1.0)))
        if ratio > 1e-3:
            res.warnings.append(f"{name}: outer harmonics +-{nharm} are {ratio:.1e} of the "
                                "largest: raise nharm")
    return res


def _default_panel(pt: PeriodicTrack, omega: np.ndarray, speed: float, nharm: int) -> float:
    kc, _ = wavenumber_scales(pt, float(np.max(np.abs(np.real(omega)))), speed, nharm)
    return min(0.1, 0.02 * kc)


def _harmonics(pt: PeriodicTrack, omega: np.ndarray, speed: float, nharm: int,
               offsets: np.ndarray | float = 0.0, outputs: tuple[str, ...] = ("v1",),
               panel: float | None = None, chunk: int | None = None) -> MovingHarmonics:
    """The Fourier-transform method of :func:`harmonics`, without the checks."""
    om_in = np.atleast_1d(np.asarray(omega))
    xi = np.asarray(offsets, dtype=float)
    xshape, xi = xi.shape, xi.ravel()
    d = pt.spacing
    b = pt.beam
    n = np.arange(-nharm, nharm + 1)
    kap, wk, Kend = quadrature(pt, float(np.max(np.abs(om_in.real))), speed, nharm, panel)
    nk, nh, nx = kap.size, n.size, xi.size
    if chunk is None:
        chunk = max(1, int(3e6 // (nk * nh)))
    kn = kap[None, :] - 2.0 * np.pi * n[:, None] / d  # (nh, nk): kappa - 2 pi n/d
    phase = np.exp(-1j * np.outer(kap, xi)) * wk[:, None] / (2.0 * np.pi)  # (nk, nx)
    sideband = np.exp(2j * np.pi * np.outer(n, xi) / d)  # (nh, nx)
    yb, wb = _bay_points(d)
    sup = [s for s in outputs if s in _SUPPORT]
    if sup:
        # kernel rho(y) at y - xi and y - xi - d for the bay points y of the response point
        yy = np.concatenate([yb[:, None] - xi[None, :], yb[:, None] - xi[None, :] - d])
        ker = np.exp(1j * np.outer(kap, yy.ravel())) * wk[:, None] / (2.0 * np.pi)
        four = np.exp(-2j * np.pi * np.outer(yb, n) / d) * (wb / d)[:, None]  # (ny, nh)
    res: dict[str, list[np.ndarray]] = {name: [] for name in outputs}
    for s0 in range(0, om_in.size, chunk):
        om = om_in[s0:s0 + chunk, None] + kap[None, :] * speed  # (nc, nk)
        K = pt.seat_impedance(om)
        S = _bay.periodic_flexibility(b, om, kap[None, :], d)
        G0 = 1.0 / _bay.beam_stiffness(b, kap[None, :], om)
        common = K * G0 / (d + K * S)  # (nc, nk)
        for name in outputs:
            if name in ("v1", "M1"):
                Dn = _bay.beam_stiffness(b, kn[None], om[:, None, :])  # (nc, nh, nk)
                if name == "M1":
                    Dn /= b.EI * kn**2
                sec = np.einsum("cnk,kx->cnx", common[:, None, :] / Dn, phase)
                a = -sec * sideband[None]
                tau0 = 1.0 if name == "v1" else b.EI * kap**2
                a[:, nharm] += (tau0 * G0) @ phase
                res[name].append(a)
        if sup:
            for name in sup:
                r = d * common * _support_transfer(pt, name, om)
                rho = (r @ ker).reshape(r.shape[0], 2, yb.size, nx)
                t = (yb / d)[None, :, None]
                under = (1.0 - t) * rho[:, 0] + t * rho[:, 1]  # (nc, ny, nx)
                c = np.einsum("cyx,yn->cnx", under, four)
                res[name].append(c * sideband[None])
    out = {}
    EIe = b.EI - b.rhoI * speed**2
    at0 = np.isclose(xi, 0.0)
    for name, parts in res.items():
        a = np.concatenate(parts, axis=0)
        if name == "v1":  # analytic tail of the leading term 1/(EIe k^4) beyond the cut-off
            a[:, nharm, at0] += 1.0 / (3.0 * np.pi * EIe * Kend**3)
        elif name == "M1":
            a[:, nharm, at0] += b.EI / (np.pi * EIe * Kend)
        out[name] = a.reshape((om_in.size, nh) + xshape)
    return MovingHarmonics(omega=om_in, speed=float(speed), n=n, offsets=xi.reshape(xshape),
                           outputs=out, spacing=d, nodes=nk)


def support_force_kernel(pt: PeriodicTrack, omega: np.ndarray, speed: float, y: np.ndarray,
                         name: str = "Q1", panel: float | None = None) -> np.ndarray:
    """Field at a fixed sleeper: rho(W; y) per unit load [N/N, m/N or N/N], shape (nf, ny).

    The sleeper at x_s sees P exp(i W t) rho(x_L(t) - x_s): ``y`` [m] is the distance of the
    load past the sleeper (negative: the load still approaching). ``name``: ``Q1`` railpad force,
    ``v2`` sleeper deflection at the rail seat, ``Q2`` force into the ground.
    """
    om_in = np.atleast_1d(np.asarray(omega))
    y = np.asarray(y, dtype=float)
    d = pt.spacing
    kap, wk, _ = quadrature(pt, float(np.max(np.abs(om_in.real))), speed, 0, panel)
    om = om_in[:, None] + kap[None, :] * speed
    K = pt.seat_impedance(om)
    S = _bay.periodic_flexibility(pt.beam, om, kap[None, :], d)
    G0 = 1.0 / _bay.beam_stiffness(pt.beam, kap[None, :], om)
    r = d * K * G0 / (d + K * S) * _support_transfer(pt, name, om)
    return (r * wk / (2.0 * np.pi)) @ np.exp(1j * np.outer(kap, y))


def harmonics_tm(pt: PeriodicTrack, omega: np.ndarray, speed: float, nharm: int,
                 offset: float = 0.0, panel: float | None = None, steps: int = 64
                 ) -> np.ndarray:
    """Rail-deflection harmonics alpha_n(W; xi) by the Floquet transfer matrix of one bay.

    Independent of :func:`harmonics` but for the wavenumber quadrature and K_s: at each node
    kappa (w = W + kappa v) the homogeneous Bloch state z0 = z_h(0+) solves
    (I - T(d)/lam + (K_s/EI) e4 e1^T) z0 = -(K_s/EI) G(kappa) e4, lam = exp(-i kappa d);
    z_h(y_j) = T(d/steps)^j z0 on a uniform grid over the bay, and the moving-point response as a
    function of the point's position y in the bay,
    Phi(y) = 1/(2 pi) int e^{-i kappa xi} [G + e^{i kappa y} w_h(y)] dkappa, is expanded in
    Fourier series (trapezoidal rule on the periodic grid, error ~ steps^-4).

    Returns
    -------
    ndarray (nf, 2 nharm + 1)
        alpha_n [m/N], n = -nharm..nharm.
    """
    om_in = np.atleast_1d(np.asarray(omega))
    d = pt.spacing
    b = pt.beam
    n = np.arange(-nharm, nharm + 1)
    kap, wk, Kend = quadrature(pt, float(np.max(np.abs(om_in.real))), speed, nharm, panel)
    yj = np.arange(steps) * d / steps
    out = np.empty((om_in.size, n.size), dtype=complex)
    for i, W in enumerate(om_in):  # memory (nk, 4, 4) per frequency; the test's second method
        om = W + kap * speed
        K = pt.seat_impedance(om)
        G = 1.0 / _bay.beam_stiffness(b, kap, om)
        Td = _bay.transfer_matrix(b, om, d)
        Th = _bay.transfer_matrix(b, om, d / steps)
        lam = np.exp(-1j * kap * d)
        M = np.eye(4)[None] - Td / lam[:, None, None]
        M[:, 3, 0] += K / b.EI
        rhs = np.zeros((kap.size, 4), dtype=complex)
        rhs[:, 3] = -K / b.EI * G
        z = np.linalg.solve(M, rhs[..., None])[..., 0]
        wh = np.empty((kap.size, steps), dtype=complex)
        for j in range(steps):
            wh[:, j] = z[:, 0]
            z = np.einsum("kab,kb->ka", Th, z)
        integrand = (G[:, None] + np.exp(1j * np.outer(kap, yj)) * wh)
        phi = (wk * np.exp(-1j * kap * offset)) @ integrand / (2.0 * np.pi)  # (steps,)
        out[i] = phi @ np.exp(-2j * np.pi * np.outer(yj, n) / d) / steps
    out *= np.exp(2j * np.pi * n * offset / d)[None, :]
    if np.isclose(offset, 0.0):
        out[:, nharm] += 1.0 / (3.0 * np.pi * (b.EI - b.rhoI * speed**2) * Kend**3)
    return out


def wheel_harmonics(pt: PeriodicTrack, omega: np.ndarray, speed: float, nharm: int,
                    positions: np.ndarray, outputs: tuple[str, ...] = ("v1",),
                    panel: float | None = None) -> dict[str, np.ndarray]:
    """Cross harmonics alpha_{jk,n}(W) between co-moving load points (wheels).

    Parameters
    ----------
    positions : array_like (p,)
        Positions x_j of the load points at t = 0 along the track, positive in the direction of
        travel [m], measured from a sleeper (their phases over the sleepers are x_j mod d).
    pt, omega, speed, nharm, outputs, panel
        As in :func:`harmonics`.

    Returns
    -------
    dict
        name -> ndarray (nf, p, p, 2 nharm + 1): output at point j per unit load at point k,
        harmonic n, alpha_{jk,n} = exp(i 2 pi n x_k/d) alpha_n(W; x_j - x_k).
    """
    x = np.asarray(positions, dtype=float)
    xi = x[:, None] - x[None, :]
    h = harmonics(pt, omega, speed, nharm, xi, outputs, panel)
    ph = np.exp(2j * np.pi * np.outer(x, h.n) / pt.spacing)  # (p_k, nh)
    return {name: np.moveaxis(a, 1, -1) * ph[None, None, :, :]
            for name, a in h.outputs.items()}


# ------------------------------------------------------------------------------- stability
def hill_matrix(rail_harm: Callable[[np.ndarray], np.ndarray], wheel: Callable[[np.ndarray],
                np.ndarray], omega: np.ndarray, speed: float, spacing: float, nharm: int,
                compliance: float = 0.0) -> np.ndarray:
    """Truncated Hill matrix H_nm(W) = (alpha_w(W_n) + c) delta_nm + alpha_{n-m}(W_m).

    Parameters
    ----------
    rail_harm : callable
        W (nw,) -> rail harmonics alpha_j(W), (nw, 4 nharm + 1), j = -2 nharm..2 nharm, for the
        wheel's own phase.
    wheel : callable
        W (nw,) -> wheel receptance alpha_w(W) [m/N] (displacement per compressive contact force).
    omega : ndarray (nw,)
        Complex frequencies W [rad/s].
    speed, spacing : float
        v [m/s], d [m].
    nharm : int
        Harmonics n, m = -nharm..nharm.
    compliance : float
        Contact compliance 1/k_H [m/N].

    Returns
    -------
    ndarray (nw, 2 nharm + 1, 2 nharm + 1)
    """
    om = np.atleast_1d(np.asarray(omega, dtype=complex))
    n = np.arange(-nharm, nharm + 1)
    ws = 2.0 * np.pi * speed / spacing
    Wm = om[:, None] + n[None, :] * ws  # (nw, nm)
    A = rail_harm(Wm.ravel()).reshape(om.size, n.size, 4 * nharm + 1)  # alpha_j(W_m)
    j = n[:, None] - n[None, :] + 2 * nharm  # index of j = n - m
    H = np.take_along_axis(A[:, None, :, :], np.broadcast_to(j[None, :, :, None],
                                                             (om.size,) + j.shape + (1,)),
                           axis=-1)[..., 0]
    idx = np.arange(n.size)
    H[:, idx, idx] += wheel(Wm) + compliance
    return H


@dataclass(frozen=True)
class StabilityResult:
    """Parametric stability of a wheel on the periodic track (:func:`hill_stability`).

    Attributes
    ----------
    unstable : bool
        A Floquet exponent with growth rate above ``growth_threshold`` exists.
    zeros : int
        Zeros of the truncated Hill determinant in the period strip below Im W = -threshold.
    growth_threshold : float
        Growth rate resolved [1/s].
    nharm : int
        Truncation of the Hill matrix.
    warnings : list of str
        Doubts (winding not resolved, count changing with the truncation).
    """

    unstable: bool
    zeros: int
    growth_threshold: float
    nharm: int
    warnings: list[str]


def _edge_winding(f: Callable[[np.ndarray], np.ndarray], p0: complex, p1: complex,
                  points: int, max_points: int) -> tuple[float, float]:
    """Change of arg f / 2 pi along the segment p0 -> p1, bisecting steps > pi/4.

    Returns the winding contribution and the largest remaining phase step [rad].
    """
    s = np.linspace(0.0, 1.0, points)
    val = f(p0 + (p1 - p0) * s)
    while True:
        step = np.abs(np.angle(val[1:] / val[:-1]))
        bad = np.nonzero(step > 0.25 * np.pi)[0]
        if bad.size == 0 or s.size + bad.size > max_points:
            break
        mid = 0.5 * (s[bad] + s[bad + 1])
        vm = f(p0 + (p1 - p0) * mid)
        s = np.insert(s, bad + 1, mid)
        val = np.insert(val, bad + 1, vm)
    ph = np.angle(val[1:] / val[:-1])
    return float(np.sum(ph) / (2.0 * np.pi)), float(np.max(np.abs(ph)))


def hill_stability(rail_harm: Callable[[np.ndarray, int], np.ndarray],
                   wheel: Callable[[np.ndarray], np.ndarray], speed: float, spacing: float,
                   nharm: int, compliance: float = 0.0, growth_threshold: float | None = None,
                   depth: float | None = None, points: int = 64,
                   max_points: int = 4096) -> StabilityResult:
    """Count growing Floquet exponents of a wheel on the periodic track (Hill's method).

    The Hill determinant (:func:`hill_matrix`) is analytic below the real axis when track and
    wheel are stable on their own (their poles lie at Im W >= 0 for exp(i W t)); its zeros there
    are the growing solutions exp(i W t) sum_n Q_n exp(i n ws t), ws = 2 pi v/d. The zeros in one
    period strip -0.3 ws <= Re W < 0.7 ws with -depth < Im W < -growth_threshold are counted by the
    argument principle around that rectangle (edges sampled adaptively until no phase step
    exceeds pi/4). Each Floquet exponent has exactly one image in the strip. The count is
    repeated with nharm + 2 harmonics; a difference, or a winding that is not an integer, is
    reported in ``warnings``.

    Parameters
    ----------
    rail_harm : callable
        ``rail_harm(W, nh)``: rail harmonics alpha_j(W) [m/N] at the wheel's phase, shape
        (nw, 4 nh + 1), j = -2 nh..2 nh, for complex W (nw,) [rad/s]; e.g. ``lambda W, nh:
        harmonics(pt, W, v, 2 * nh).outputs["v1"]`` (offset 0).
    wheel : callable
        Wheel receptance alpha_w(W) [m/N], displacement per compressive contact force.
    speed, spacing : float
        v [m/s], d [m].
    nharm : int
        Hill truncation, harmonics -nharm..nharm.
    compliance : float
        Contact compliance 1/k_H [m/N].
    growth_threshold : float, optional
        Smallest growth rate counted [1/s] (default 1e-3 ws).
    depth : float, optional
        Largest growth rate counted [1/s] (default 4 ws).
    points, max_points : int
        Initial and largest number of samples per edge.

    Returns
    -------
    StabilityResult
    """
    ws = 2.0 * np.pi * speed / spacing
    eta = 1e-3 * ws if growth_threshold is None else float(growth_threshold)
    Y = 4.0 * ws if depth is None else float(depth)
    warnings: list[str] = []
    counts = []
    # the strip -0.3 ws <= Re W < 0.7 ws: parametric-resonance exponents lock to Re W = 0 or
    # ws/2 (mod ws), which must not fall on the sides
    a, b = -0.3 * ws, 0.7 * ws
    # counter-clockwise around the rectangle below the top edge Im W = -eta
    corners = [complex(a, -eta), complex(a, -Y), complex(b, -Y), complex(b, -eta),
               complex(a, -eta)]
    for nh in (nharm, nharm + 2):
        def phase(W: np.ndarray, nh: int = nh) -> np.ndarray:
            H = hill_matrix(lambda x: rail_harm(x, nh), wheel, W, speed, spacing, nh,
                            compliance)
            return np.linalg.slogdet(H)[0]
        total = 0.0
        for p0, p1 in zip(corners[:-1], corners[1:]):
            w, step = _edge_winding(phase, p0, p1, points, max_points)
            if step > 0.25 * np.pi:
                warnings.append(f"Hill determinant phase not resolved on an edge "
                                f"(step {step:.2f} rad, nharm = {nh})")
            total += w
        counts.append(int(round(total)))
        if abs(total - round(total)) > 0.05:
            warnings.append(f"winding number {total:.3f} is not an integer (nharm = {nh})")
    if counts[0] != counts[1]:
        warnings.append(f"zero count changes with the truncation: {counts[0]} (nharm = {nharm}) "
                        f"vs {counts[1]} (nharm = {nharm + 2})")
    zeros = counts[1]
    return StabilityResult(unstable=zeros > 0, zeros=zeros, growth_threshold=eta, nharm=nharm,
                           warnings=warnings)


def wheel_stability(pt: PeriodicTrack, speed: float, wheel: Callable[[np.ndarray], np.ndarray],
                    compliance: float = 0.0, nharm: int = 3, panel: float | None = None,
                    growth_threshold: float | None = None) -> StabilityResult:
    """Parametric stability of one wheel on the periodic track (:func:`hill_stability`).

    Parameters
    ----------
    pt : PeriodicTrack
        The periodic track.
    speed : float
        Train speed v [m/s].
    wheel : callable
        Wheel receptance alpha_w(W) [m/N] at complex W [rad/s] (e.g. an unsprung mass m:
        ``lambda W: -1 / (m * W**2)``).
    compliance : float
        Linearised contact compliance 1/k_H [m/N].
    nharm : int
        Hill truncation; the rail harmonics are computed to 2 nharm (+4 for the check).
    panel : float, optional
        Wavenumber panel width [rad/m].
    growth_threshold : float, optional
        Smallest growth rate counted [1/s].
    """
    def rail(W: np.ndarray, nh: int) -> np.ndarray:
        return harmonics(pt, W, speed, 2 * nh, 0.0, panel=panel, check=False).outputs["v1"]

    return hill_stability(rail, wheel, speed, pt.spacing, nharm, compliance, growth_threshold)
