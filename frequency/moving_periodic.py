"""Vehicle moving over the periodic (discretely supported) track: harmonic balance (Hill).

The wheels of a vehicle or train run at speed v over the rail on identical supports every d
(:class:`frequency.periodic.PeriodicTrack`), coupled to the rail by the constant linear contact
stiffness k_lin of :func:`frequency.contact.linear_stiffnesses` (the time domain's linear contact
F = Q0 + k_lin (p - p0)). The system is time-periodic with period d/v, so a roughness component
at Omega excites the sidebands Omega_n = Omega + n w_s, w_s = 2 pi v/d, and the static wheel loads
moving over the sleepers excite the lines n w_s (the deterministic part).

Hill system
-----------
Wheel k at x_k + v t (x_k along the track, positive in the direction of travel, measured from a
sleeper; x_k = x_1 - a_k) carries the dynamic contact force sum_m q_{k,m} exp(i Omega_m t). The
rail deflection at wheel j, harmonic n, is sum_{k,m} A_{(j,n),(k,m)}(Omega) q_{k,m} with
A_{(j,n),(k,m)} = alpha_{jk,n-m}(Omega_m) (:func:`frequency.periodic.wheel_harmonics`). With the
wavenumber kappa of the fixed-frame frequency w_f = Omega + kappa v and beta_n = kappa - 2 pi n/d,
the Fourier-transform solution of :mod:`frequency.periodic` is separable:

    A = 1/(2 pi) int dkappa [ delta_nm e^{-i beta_n (x_j - x_k)} G(beta_n)
                              - C(kappa) e^{-i beta_n x_j} G(beta_n) e^{i beta_m x_k} G(beta_m) ],

G(k) = 1/D(k, w_f) the free rail (:func:`frequency.bay.beam_stiffness`), C = K_s/(d + K_s S)
(:func:`frequency.bay.periodic_flexibility`, K_s the rail-seat impedance), all at w_f. With
e^{-i beta_n x_j} e^{i beta_m x_k} = ph_nj conj(ph_mk) e^{-i kappa (x_j - x_k)},
ph_nj = e^{2 pi i n x_j / d}, every element is a phase times a wavenumber sum over one of the
distinct wheel distances x_j - x_k: per frequency, the kernels C G(beta_n) G(beta_m) (and the
free rail's G(beta_n)) at the quadrature nodes of :func:`wavenumber_nodes`, multiplied in one
matrix product by the frequency-independent matrix e^{-i kappa (x_j - x_k)}. The contact
equation q/k_lin = z - v1 + r with z = -alpha_w q (:func:`frequency.vehicle.wheel_receptance`)
gives the Hill system

    [ blockdiag_n(alpha_w(Omega_n) + diag(1/k_lin)) + A(Omega) ] q = r,

truncated to n = -N..N (the products include every rail harmonic |n - m| <= 2N exactly).

Quantities under the moving wheel
---------------------------------
As the time domain defines them (``docs/time_domain.md``): ``v1`` the rail deflection, ``M1`` the
bending moment (G -> E I beta^2 G), ``Q1``, ``v2``, ``Q2``, ``a2`` linear between the two
sleepers around the wheel. The railpad force at sleeper s is R_s = K_s w(s d); interpolated
under the wheel with the hat function of the bay, whose Fourier transform is
d sinc^2(beta d/2), the under-wheel value is the v1 row with e^{-i beta_n x_j} G(beta_n)
replaced by d sinc^2(beta_n d/2) e^{-i beta_n x_j}, times the sleeper transfer at w_f (1, W2,
Q2/Q1, -w_f^2 W2: ``a2`` is the interpolated acceleration of the two sleepers, not the second
derivative of the interpolated v2). ``Q`` is the contact force, ``z`` = -alpha_w Q the wheel,
``a1`` = -w^2 v1 and ``az`` = -w^2 z the second derivatives of the under-wheel records.

Cyclostationary output
----------------------
The roughness r_k(w) = exp(-i w a_k/v) r(w) (eq. 2.12's coherence). An output at w receives the
roughness at w + m w_s through column m of the inverse Hill matrix at the base w; those
components are uncorrelated, so the period-averaged one-sided PSD is

    S_X(f) = sum_m |T_X^(0) H^-1 (e_m x rho_m)|^2 S_r(|f + m v/d|),

with T_X^(0) the row block n = 0 of the output operator. sigma^2 = int S_X df over the band of
:func:`frequency.model.sigma_quadrature`. The deterministic part is the base Omega = 0 with
q_0 = the static wheel loads (the vehicles are statically determinate: the mean contact forces
are the static loads whatever the rail does) and the harmonics n != 0 solved from the rows n != 0;
every quantity has the lines X_n at n v/d, amplitude 2 |X_n| (n >= 1) and mean X_0.

Truncation N: :func:`converged_nharm` raises N by 1 until the PSDs of Q and v1 at check
frequencies change by less than ``tol`` of their peak (continuous part), or the lines up to the
harmonic asked for change by less than ``tol`` of the largest line (deterministic part).

References
----------
.. [1] Sheng, X., Jones, C. J. C. & Thompson, D. J. (2005). Responses of infinite periodic
       structures to moving or stationary harmonic loads. J. Sound Vib. 282, 125-149.
.. [2] Nordborg, A. (2002). Wheel/rail noise generation due to nonlinear effects and parametric
       excitation. J. Acoust. Soc. Am. 111, 1772-1781 (moving wheel on the periodic track).
.. [3] Richards, J. A. (1983). Analysis of Periodically Time-Varying Systems. Springer
       (harmonic balance, Hill's method; cyclostationary spectra).
"""
from __future__ import annotations

import functools
import time
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from frequency import coupling as _coupling
from frequency import bay as _bay
from frequency import contact as _contact
from frequency import model as _model
from frequency import periodic as _per
from frequency import quadrature as _quad
from frequency import roughness as _rough
from frequency import vehicle as _vehicle
from frequency import outputs as _outputs
from frequency.quantities import psd_unit, unit, wheel_column

__all__ = [
    "MovingSystem", "moving_system", "wavenumber_nodes", "TransferTable", "hill_operator",
    "hill_matrix", "hill_outputs", "transfer_setup", "hill_systems", "sideband_transfers",
    "period_averaged_psd", "LineResult", "lines", "ContinuousResult", "continuous",
    "converged_nharm", "MovingPeriodicResult", "solve_moving", "sideband_response", "OUTPUTS",
]

#: quantities of the moving periodic model (names and units of :mod:`frequency.quantities`)
OUTPUTS = ("Q", "v1", "M1", "Q1", "v2", "Q2", "a2", "z", "a1", "az")
_SUPPORT = ("Q1", "v2", "Q2", "a2")
_RAIL = ("v1", "M1")


@dataclass(frozen=True)
class MovingSystem:
    """Vehicle (or train) on the periodic track at speed v.

    Attributes
    ----------
    track : PeriodicTrack
        The discretely supported rail.
    vehicle : VehicleMatrices
        Vehicle or train matrices (:func:`frequency.vehicle.train_matrices`).
    speed : float
        Train speed v [m/s] (> 0).
    positions : ndarray (p,)
        Wheel positions x_k along the track at t = 0 [m], from a sleeper, leading wheel first.
    k_lin : ndarray (p,)
        Linear contact stiffness per wheel [N/m].
    static_loads : ndarray (p,)
        Static wheel loads [N].
    """

    track: _per.PeriodicTrack
    vehicle: Any
    speed: float
    positions: np.ndarray
    k_lin: np.ndarray
    static_loads: np.ndarray

    @property
    def passing(self) -> float:
        """Sleeper-passing angular frequency w_s = 2 pi v/d [rad/s]."""
        return 2.0 * np.pi * self.speed / self.track.spacing

    @property
    def behind(self) -> np.ndarray:
        """Distance a_k of each wheel behind the leading wheel [m]."""
        return self.positions[0] - self.positions


def moving_system(scenario: Any, speed: float | None = None,
                  sleeper_modes: int | None = None) -> MovingSystem:
    """The scenario's vehicles on its discrete support (``track.discrete.wheel_offset``).

    Parameters
    ----------
    scenario : Scenario
        Validated scenario (any ``track.support``: the discrete support data are used).
    speed : float, optional
        Speed [m/s] (default the scenario's).
    sleeper_modes : int, optional
        Sine terms of a Ritz sleeper (:func:`frequency.periodic.periodic_track`).
    """
    vm = _vehicle.train_matrices(scenario)
    loads = _vehicle.contact_static_loads(scenario, vm)
    k_lin = _contact.linear_stiffnesses(scenario.contact, loads)
    v = float(scenario.speed_ms if speed is None else speed)
    if not v > 0.0:
        raise ValueError(f"speed = {v} m/s: the moving periodic model needs a speed > 0 m/s")
    x = scenario.track.discrete.wheel_offset - vm.wheel_positions
    return MovingSystem(_per.periodic_track(scenario.track, sleeper_modes), vm, v, x, k_lin,
                        _vehicle.static_wheel_loads(vm))


# ------------------------------------------------------------------------------ operators
def _sinc2(x: np.ndarray) -> np.ndarray:
    """(sin x / x)^2."""
    return np.sinc(x / np.pi) ** 2


def _tail_v1(pt: _per.PeriodicTrack, speed: float, kend: float) -> float:
    """Free-rail tail beyond the cut-off at zero offset, 1/(3 pi EIe K^3) [m/N] (as periodic)."""
    b = pt.beam
    return 1.0 / (3.0 * np.pi * (b.EI - b.rhoI * speed**2) * kend**3)


def _tail_m1(pt: _per.PeriodicTrack, speed: float, kend: float) -> float:
    b = pt.beam
    return b.EI / (np.pi * (b.EI - b.rhoI * speed**2) * kend)


#: fine panel of :func:`wavenumber_nodes` relative to the characteristic wavenumber k_c [-]
PANEL_PER_KC = 0.1
#: geometric tail panels per side of :func:`wavenumber_nodes` [-]
TAIL_PANELS = 24


def wavenumber_nodes(sy: MovingSystem, omega_max: float, nharm: int, panel: float | None = None,
          order: int = 8) -> tuple[np.ndarray, np.ndarray, float]:
    """Composite Gauss-Legendre nodes in kappa for the operators of this module.

    The layout of :func:`frequency.periodic.quadrature` (fine panels up to
    K1 = 6 k_c + 2 pi N/d, geometric panels to 40 K1, analytic tail beyond) with a fine panel
    of 0.1 k_c (the integrands here are smooth away from the damped Bloch-wave poles: against
    0.02 k_c the responses change by <= 2e-5 for the E 699 case, 0.25 k_c gives 2e-3) and
    ``TAIL_PANELS`` geometric panels per side. Returns nodes, weights and the cut-off [rad/m].
    """
    kc, K1 = _per.wavenumber_scales(sy.track, omega_max, sy.speed, nharm)
    h = panel if panel is not None else PANEL_PER_KC * kc
    fine = np.linspace(-K1, K1, int(np.ceil(2 * K1 / h)) + 1)
    tail = np.geomspace(K1, 40.0 * K1, TAIL_PANELS + 1)[1:]
    e = np.concatenate([-tail[::-1], fine, tail])
    xg, wg = np.polynomial.legendre.leggauss(order)
    a, c = e[:-1, None], e[1:, None]
    return ((0.5 * (c - a) * xg + 0.5 * (a + c)).ravel(), (0.5 * (c - a) * wg).ravel(),
            float(e[-1]))


class TransferTable:
    """Rail-seat impedance K_s, W2 and Q2/Q1 of the sleeper tabulated for fast evaluation.

    The operators need these fixed-frame transfers at every node and base frequency
    (w_f = Omega + kappa v, 10^6-10^7 values); the exact modal sums
    (:class:`frequency.moving_load.ModalSleeper`) cost a division per sleeper pole and value.
    Here they are evaluated exactly on a uniform grid over [-w_max, w_max] with a step of a
    tenth of the smallest modal damping |Re lambda| (cubic spline; relative error measured
    against the exact sums at the grid mid-points, :attr:`error`).

    Parameters
    ----------
    track : PeriodicTrack
        The periodic track.
    omega_max : float
        Largest |w_f| tabulated [rad/s]; beyond it the exact sums are used.
    max_points : int
        Most grid points (the step grows beyond it).

    Attributes
    ----------
    points : int
        Grid points of the table.
    step : float
        Grid step [rad/s].
    error : float
        Largest relative error at the grid mid-points [-] (a property, measured on first use).
    """

    def __init__(self, track: _per.PeriodicTrack, omega_max: float,
                 max_points: int = 2_000_000) -> None:
        from scipy.interpolate import CubicSpline

        self.track = track
        lam = track.foundation.sleeper.lam
        step = 0.1 * float(np.min(np.abs(lam.real))) if lam.size else omega_max / 1e3
        wm = float(omega_max)
        step = max(step, 2.0 * wm / max_points)
        npts = int(np.ceil(2.0 * wm / step)) + 1
        self.w0, self.step = -wm, 2.0 * wm / (npts - 1)
        self.wmax = wm
        grid = np.linspace(-wm, wm, npts)
        vals = self._exact(grid)
        sp = CubicSpline(grid, vals, axis=0)
        # the 4 polynomial coefficients of the 3 complex values per interval, as 6 reals
        self._c = np.ascontiguousarray(sp.c).view(np.float64)  # (4, n-1, 6)
        self.points = npts

    @functools.cached_property
    def error(self) -> float:
        """Largest relative error at the grid mid-points [-] (measured when first asked for)."""
        grid = np.linspace(-self.wmax, self.wmax, self.points)
        mid = 0.5 * (grid[:-1] + grid[1:])
        ex = self._exact(mid)
        return float(np.max(np.abs(self(mid) - ex) / np.max(np.abs(ex), axis=0)))

    def _exact(self, w: np.ndarray) -> np.ndarray:
        sl = self.track.foundation.sleeper
        W2, ground = sl.transfers(w)
        # the rail-seat impedance of PeriodicTrack.seat_impedance, from the same W2
        K = self.track.foundation.transfer("Q1", w, W2=W2)
        return np.stack([K, W2, ground], axis=-1)

    def __call__(self, w: np.ndarray) -> np.ndarray:
        """K_s, W2, Q2/Q1 at ``w`` [rad/s], shape w.shape + (3,)."""
        return self.parts(w).view(np.complex128).reshape(np.shape(w) + (3,))

    def parts(self, w: np.ndarray) -> np.ndarray:
        """Real and imaginary parts of K_s, W2, Q2/Q1 at ``w`` [rad/s], shape w.shape + (6,).

        The values of :meth:`__call__` as reals (for the real arithmetic of
        :func:`_operators_centre`).
        """
        w = np.asarray(w, dtype=float)
        i = np.clip(((w - self.w0) / self.step).astype(np.int64), 0, self._c.shape[1] - 1)
        t = (w - (self.w0 + i * self.step)).reshape(-1, 1)
        i = i.ravel()
        out = np.take(self._c[0], i, axis=0)  # Horner on the real and imaginary parts
        for k in (1, 2, 3):
            out *= t
            out += np.take(self._c[k], i, axis=0)
        out = out.reshape(w.shape + (6,))
        far = np.abs(w) > self.wmax
        if np.any(far):
            out[far] = self._exact(w[far]).view(np.float64).reshape(-1, 6)
        return out


def hill_operator(sy: MovingSystem, omega: np.ndarray, nharm: int,
                  outputs: tuple[str, ...] = (), rows: str = "centre",
                  panel: float | None = None, nodes: tuple[np.ndarray, np.ndarray, float]
                  | None = None, table: TransferTable | None = None) -> dict[str, np.ndarray]:
    """Rail operator A(Omega) and the output operators of the wheels' force harmonics.

    Parameters
    ----------
    sy : MovingSystem
        The moving system.
    omega : array_like (nb,)
        Base frequencies Omega [rad/s] (any sign).
    nharm : int
        Truncation N: harmonics n, m = -N..N.
    outputs : tuple of str
        Any of ``M1``, ``Q1``, ``v2``, ``Q2``, ``a2`` besides the rail deflection ``v1`` (always).
    rows : ``"centre"`` or ``"all"``
        Output operators for the row block n = 0 only (continuous part) or for every n.
    panel : float, optional
        Fine wavenumber panel [rad/m] of :func:`wavenumber_nodes`.
    nodes : tuple, optional
        Nodes, weights and cut-off of a quadrature (default: built for the largest frequency).
    table : TransferTable, optional
        Tabulated sleeper transfers (default: the exact modal sums).

    Returns
    -------
    dict
        ``v1``: A, shape (nb, M, M), M = (2N+1) p, index n-major ((n + N) p + j); every output
        X: (nb, M or p, M) [unit/N] per force harmonic q_{k,m}.
    """
    om = np.atleast_1d(np.asarray(omega, dtype=float))
    pt, v = sy.track, sy.speed
    p = sy.positions.size
    M = (2 * nharm + 1) * p
    if nodes is None:
        nodes = wavenumber_nodes(sy, float(np.max(np.abs(om))) + nharm * sy.passing, nharm,
                                   panel)
    kend = nodes[2]
    if rows == "centre":
        out = _operators_centre(sy, om, nharm, outputs, nodes, table)
    else:
        out = _operators_all_rows(sy, om, nharm, outputs, nodes, table)
    res = {name: np.concatenate(parts, axis=0) for name, parts in out.items()}
    # analytic tails of the free rail at zero offset (diagonal elements of the diagonal blocks)
    for name, tail in (("v1", _tail_v1(pt, v, kend)), ("M1", _tail_m1(pt, v, kend))):
        if name in res:
            a = res[name]
            if a.shape[1] == M:
                idx = np.arange(M)
                a[:, idx, idx] += tail
            else:
                idx = np.arange(p)
                a[:, idx, nharm * p + idx] += tail
    return res


def _seat_kernels(pt: _per.PeriodicTrack, omf: np.ndarray, kap: np.ndarray, wq: np.ndarray,
                  out: Any, table: TransferTable | None
                  ) -> tuple[np.ndarray, np.ndarray | None, np.ndarray | None, np.ndarray]:
    """Seat impedance K, sleeper transfers W2, Gr and C(kappa) times the quadrature weight.

    At the fixed-frame frequencies ``omf`` (nc, nk) [rad/s], from ``table`` when given; W2 and
    Gr are None unless ``out`` names an output that needs them; C = K / (d + K S) with the
    periodic flexibility S, times ``wq``.
    """
    W2: np.ndarray | None
    Gr: np.ndarray | None
    if table is not None:
        tab = table(omf)
        K, W2, Gr = tab[..., 0], tab[..., 1], tab[..., 2]
    else:
        K = pt.seat_impedance(omf)
        W2 = pt.foundation.sleeper.W2(omf) if {"v2", "a2"} & set(out) else None
        Gr = pt.foundation.sleeper.ground(omf) if "Q2" in out else None
    d = pt.spacing
    S = _bay.periodic_flexibility(pt.beam, omf, kap[None, :], d)
    return K, W2, Gr, K / (d + K * S) * wq


def _seat_planes(pt: _per.PeriodicTrack, omf: np.ndarray, kap: np.ndarray, out: Any,
                 table: TransferTable | None) -> dict[str, np.ndarray]:
    """The complex factors of :func:`_operators_centre` as real and imaginary planes.

    At the fixed-frame frequencies ``omf`` (nc, nk) [rad/s]: C = K / (d + K S) (``C``, as
    :func:`_seat_kernels`) and, for the support outputs, C times their sleeper transfer
    (``v2``: W2 for v2 and a2, ``Q2``: Q2/Q1), each shape (2, nc, nk): real and imaginary part.
    The lattice sum S is real for real w_f and kappa, so the complex arithmetic is written out
    on the planes (no mixed real-complex products).
    """
    d = pt.spacing
    W2p: tuple[np.ndarray, np.ndarray] | None
    Grp: tuple[np.ndarray, np.ndarray] | None
    if table is not None:
        tp = table.parts(omf)  # (nc, nk, 6)
        Kr, Ki = tp[..., 0], tp[..., 1]
        W2p, Grp = (tp[..., 2], tp[..., 3]), (tp[..., 4], tp[..., 5])
    else:
        K = pt.seat_impedance(omf)
        Kr, Ki = K.real, K.imag
        W2c = pt.foundation.sleeper.W2(omf) if {"v2", "a2"} & set(out) else None
        Grc = pt.foundation.sleeper.ground(omf) if "Q2" in out else None
        W2p = None if W2c is None else (W2c.real, W2c.imag)
        Grp = None if Grc is None else (Grc.real, Grc.imag)
    S = _bay.periodic_flexibility(pt.beam, omf, kap[None, :], d)
    u = Kr * S
    u += d
    v = Ki * S  # d + K S = u + i v
    den = u * u
    den += v * v
    np.divide(1.0, den, out=den)  # 1 / |d + K S|^2
    C = np.empty((2,) + omf.shape)
    np.multiply(Kr, u, out=C[0])
    C[0] += Ki * v
    np.multiply(Ki, u, out=C[1])
    C[1] -= Kr * v
    C *= den[None]
    res = {"C": C}

    def times(F: tuple[np.ndarray, np.ndarray]) -> np.ndarray:  # C F on planes
        z = np.empty_like(C)
        np.multiply(C[0], F[0], out=z[0])
        z[0] -= C[1] * F[1]
        np.multiply(C[0], F[1], out=z[1])
        z[1] += C[1] * F[0]
        return z

    if W2p is not None and {"v2", "a2"} & set(out):
        res["v2"] = times(W2p)
    if Grp is not None and "Q2" in out:
        res["Q2"] = times(Grp)
    return res


def _operators_centre(sy: MovingSystem, om: np.ndarray, nharm: int, outputs: tuple[str, ...],
                      nodes: tuple[np.ndarray, np.ndarray, float], table: TransferTable | None
                      ) -> dict[str, list[np.ndarray]]:
    """Operator blocks of :func:`hill_operator` (output rows n = 0) by distinct-distance sums.

    The kernels C G(beta_n) G(beta_m) (v1), C tau_0 G(beta_0) G(beta_m) (M1) and
    C hat_0 T_X G(beta_m) (support outputs), and the free rail's, summed over the nodes with
    the frequency-independent e^{-i kappa u} = cos(kappa |u|) - i sgn(u) sin(kappa |u|) over
    the distinct wheel distances u = x_j - x_k. Per frequency the kernels are real functions
    of (n, kappa, w_f) (G) times the complex C, C W2 or C Q2/Q1 of w_f: they are held as real
    and imaginary planes, and every factor of kappa alone (the weight, tau_0, hat_0, and the
    kappa and kappa^2 of -w_f^2 = -(Omega + kappa v)^2 for a2) is folded into the real
    frequency-independent matrices of the products: M1 takes the v1 kernels, a2 the v2 ones,
    the free rail is G itself. The sums of every frequency are gathered into the operator
    blocks at the end with the signs and the phases ph_nj conj(ph_mk).
    """
    pt, v, x = sy.track, sy.speed, sy.positions
    d, b = pt.spacing, pt.beam
    n = np.arange(-nharm, nharm + 1)
    nh, p = n.size, x.size
    M = nh * p
    c0 = nharm  # row harmonic of the outputs (n = 0)
    kap, wk, kend = nodes
    nk = kap.size
    beta = kap[None, :] - 2.0 * np.pi * n[:, None] / d  # (nh, nk)
    wq = wk / (2.0 * np.pi)
    hat0 = d * _sinc2(0.5 * d * beta[c0])  # (nk,)
    tau0 = b.EI * beta[c0] ** 2  # moment per deflection of the free-rail wave n = 0
    ph = np.exp(2j * np.pi * n[:, None] * x[None, :] / d)  # (nh, p)
    dist = x[:, None] - x[None, :]
    au, ainv = np.unique(np.round(np.abs(dist), 12), return_inverse=True)
    ainv = ainv.reshape(p, p)
    sgn = np.sign(np.round(dist, 12))
    na = au.size
    # weighted cos and sin of kappa |u| over the distinct distances, frequency-independent
    Bw = wq[:, None] * np.concatenate([np.cos(kap[:, None] * au[None, :]),
                                       np.sin(kap[:, None] * au[None, :])], axis=1)  # (nk, 2na)
    B1 = np.concatenate([Bw, tau0[:, None] * Bw], axis=1)  # v1 and M1: (nk, 4 na)
    Bh = hat0[:, None] * Bw
    B4 = np.concatenate([kap[:, None] * Bh, (kap**2)[:, None] * Bh], axis=1)  # a2
    names = ("v1",) + tuple(o for o in outputs if o != "v1")
    iu, ju = np.triu_indices(nh)
    npair = iu.size
    pair = np.zeros((nh, nh), dtype=np.int64)
    pair[iu, ju] = pair[ju, iu] = np.arange(npair)
    # support kernel groups G_m F, F = C W2 (v2, a2), C (Q1), C Q2/Q1 (Q2); v2 first (a2)
    sup = [g for g, need in (("v2", {"v2", "a2"}), ("Q1", {"Q1"}), ("Q2", {"Q2"}))
           if need & set(names)]
    gidx = {g: i for i, g in enumerate(sup)}
    ns = 2 * nh * len(sup)  # support planes: per group nh real, nh imaginary
    has_a2 = "a2" in names
    # row layout of the sums per frequency: R1 = v1 kernels @ B1 (2 npair, 4 na),
    # R2 = G @ B1 (nh, 4 na), R3 = support @ Bh (ns, 2 na), R4 = v2 kernels @ B4 (2 nh, 4 na)
    o2 = 2 * npair * 4 * na
    o3 = o2 + nh * 4 * na
    o4 = o3 + ns * 2 * na
    o5 = o4 + (2 * nh * 4 * na if has_a2 else 0)
    Rall = np.zeros((om.size, o5 + 1))  # every frequency's sums, and a zero
    # frequencies per kernel chunk: its planes stay in the L2 cache for the product; the
    # sleeper and lattice factors are evaluated on a few such chunks at once
    kchunk = max(1, int(6e4 // (nk * (2 * npair + ns))))
    chunk = kchunk * max(1, int(2e4 // (kchunk * nk)))
    PA = np.empty((2, npair, kchunk, nk))
    PS = np.empty((len(sup), 2, nh, kchunk, nk))
    gg = np.empty((npair, kchunk, nk))
    for s0 in range(0, om.size, chunk):
        omf = om[s0:s0 + chunk, None] + kap[None, :] * v  # (nc, nk)
        F = _seat_planes(pt, omf, kap, names, table)
        G = _bay.beam_stiffness(b, beta[:, None, :], omf[None])  # (nh, nc, nk), real
        np.divide(1.0, G, out=G)
        for k0 in range(0, omf.shape[0], kchunk):
            sl = slice(k0, k0 + kchunk)
            Gc = G[:, sl]
            nc = Gc.shape[1]
            g = gg[:, :nc]
            o = 0
            for n1 in range(nh):  # G_n G_m, n <= m
                np.multiply(Gc[n1], Gc[n1:], out=g[o:o + nh - n1])
                o += nh - n1
            C = F["C"]
            Pa = PA[:, :, :nc]
            np.multiply(g, C[0, sl], out=Pa[0])
            np.multiply(g, C[1, sl], out=Pa[1])
            Ps = PS[:, :, :, :nc]
            for gi, gname in enumerate(sup):
                fac = F["C" if gname == "Q1" else gname]
                np.multiply(Gc, fac[0, sl], out=Ps[gi, 0])
                np.multiply(Gc, fac[1, sl], out=Ps[gi, 1])
            rows = Rall[s0 + k0:s0 + k0 + nc]
            if nc == 1:  # the products straight into the row
                r = rows[0]
                np.matmul(Pa.reshape(-1, nk), B1, out=r[:o2].reshape(2 * npair, 4 * na))
                np.matmul(Gc.reshape(nh, nk), B1, out=r[o2:o3].reshape(nh, 4 * na))
                if ns:
                    np.matmul(Ps.reshape(ns, nk), Bh, out=r[o3:o4].reshape(ns, 2 * na))
                if has_a2:
                    np.matmul(Ps[0].reshape(2 * nh, nk), B4,
                              out=r[o4:o5].reshape(2 * nh, 4 * na))
                continue
            rows[:, :o2] = np.matmul(Pa.reshape(2 * npair, nc, nk), B1).transpose(
                1, 0, 2).reshape(nc, -1)
            rows[:, o2:o3] = np.matmul(Gc, B1).transpose(1, 0, 2).reshape(nc, -1)
            if ns:
                rows[:, o3:o4] = np.matmul(Ps.reshape(ns, nc, nk), Bh).transpose(
                    1, 0, 2).reshape(nc, -1)
            if has_a2:
                rows[:, o4:o5] = np.matmul(Ps[0].reshape(2 * nh, nc, nk), B4).transpose(
                    1, 0, 2).reshape(nc, -1)
    zero = o5

    def gather(terms: list[tuple[float, np.ndarray, np.ndarray]], reps: int) -> np.ndarray:
        """Sum of coef (Pr + i Pi) e^{-i kappa u} over (coef, real, imag cos-column) terms.

        ``real``, ``imag``: index of the cos column of the real and imaginary plane of each
        element, ``reps`` row blocks of (m, j, k) (the sin column na further on; the zero
        column for a real plane).
        """
        sg = np.tile(sgn.ravel(), reps * nh)
        acc = np.zeros((om.size, sg.size), dtype=complex)
        for coef, ir, ii in terms:
            si = np.where(ii == zero, zero, ii + na)
            sr = np.where(ir == zero, zero, ir + na)
            re = Rall[:, ir] + Rall[:, si] * sg
            im = Rall[:, ii] - Rall[:, sr] * sg
            acc += coef * (re + 1j * im)
        return acc

    out: dict[str, list[np.ndarray]] = {}
    res: dict[str, np.ndarray] = {}
    a_b = np.broadcast_to(ainv.ravel()[None, :], (nh, p * p))  # (m, j k) index helpers
    mm = np.broadcast_to(np.arange(nh)[:, None], (nh, p * p))
    zc = np.full((nh, p * p), zero)
    for name in names:
        rws = list(range(nh)) if name == "v1" else [c0]
        # index arrays of all blocks (row n, column m, j k) at once: (nr, nh, p p)
        rr = np.array(rws)[:, None, None]
        if name in _RAIL:
            bs = 0 if name == "v1" else 2 * na  # the tau_0 columns of B1 for M1
            q = pair[rr, mm[None]]
            ir = q * 4 * na + bs + a_b[None]
            terms = [(-1.0, ir, ir + npair * 4 * na)]
            # free rail (real plane G_n) on the diagonal blocks, the zero column elsewhere
            diag = rr == mm[None]
            fr = np.where(diag, o2 + rr * 4 * na + bs + a_b[None], zero)
            terms.append((1.0, fr, np.broadcast_to(zc[None], fr.shape)))
            val = gather([(c, i.ravel(), j.ravel()) for c, i, j in terms], rr.size)
        else:
            gi = gidx["v2" if name == "a2" else name]
            pr = (gi * 2 * nh + mm)[None] + 0 * rr
            pi = pr + nh
            ir0 = o3 + pr * 2 * na + a_b[None]
            ii0 = o3 + pi * 2 * na + a_b[None]
            val = gather([(1.0, ir0.ravel(), ii0.ravel())], 1)
            if name == "a2":  # -(Omega^2 X0 + 2 Omega v X1 + v^2 X2) of the v2 kernels
                ir1 = (o4 + pr * 4 * na + a_b[None]).ravel()
                ii1 = (o4 + pi * 4 * na + a_b[None]).ravel()
                X1 = gather([(1.0, ir1, ii1)], 1)
                X2 = gather([(1.0, ir1 + 2 * na, ii1 + 2 * na)], 1)
                w = om[:, None]
                val = -((w * w) * val + (2.0 * v) * w * X1 + v * v * X2)
        # (f, row n, m, j, k) -> (f, n j, m k) with the phases ph_nj conj(ph_mk)
        bl = val.reshape(om.size, len(rws), nh, p, p).transpose(0, 1, 3, 2, 4)
        phase = ph[rws][:, :, None, None] * np.conj(ph)[None, None, :, :]
        res[name] = (bl * phase[None]).reshape(om.size, len(rws) * p, M)
    for name in names:
        out[name] = [res[name]]
    return out


def _operators_all_rows(sy: MovingSystem, om: np.ndarray, nharm: int,
                        outputs: tuple[str, ...], nodes: tuple[np.ndarray, np.ndarray, float],
                        table: TransferTable | None) -> dict[str, list[np.ndarray]]:
    """Operator blocks of :func:`hill_operator` for every row block n, as products U C W^T.

    With many harmonics in the rows the (M, nk) x (nk, M) products per frequency cost fewer
    operations than the distinct-distance kernels of :func:`_operators_centre`.
    """
    pt, v, x = sy.track, sy.speed, sy.positions
    d, b = pt.spacing, pt.beam
    n = np.arange(-nharm, nharm + 1)
    nh, p = n.size, x.size
    M = nh * p
    rows = "all"
    kap, wk, kend = nodes
    nk = kap.size
    beta = kap[None, :] - 2.0 * np.pi * n[:, None] / d  # (nh, nk)
    E = np.exp(-1j * beta[:, None, :] * x[None, :, None])  # (nh, p, nk): e^{-i beta_n x_j}
    Ec = np.conj(E)
    wq = wk / (2.0 * np.pi)
    cen = rows == "centre"
    out: dict[str, list[np.ndarray]] = {name: [] for name in ("v1",) + tuple(outputs)}
    chunk = max(1, int(2e6 // (nk * nh)))
    hat = d * _sinc2(0.5 * d * beta)  # (nh, nk)
    cblk = slice(nharm * p, (nharm + 1) * p)  # row block n = 0
    for s0 in range(0, om.size, chunk):
        omf = om[s0:s0 + chunk, None] + kap[None, :] * v  # (nc, nk)
        nc = omf.shape[0]
        K, W2, Gr, Cw = _seat_kernels(pt, omf, kap, wq, out, table)
        G = 1.0 / _bay.beam_stiffness(b, beta[None], omf[:, None, :])  # (nc, nh, nk)
        # columns (k, m): C e^{i beta_m x_k} G(beta_m)
        CW = np.swapaxes((G[:, :, None, :] * Ec[None]).reshape(nc, M, nk) * Cw[:, None, :], 1, 2)
        hU = (hat[:, None, :] * E).reshape(M, nk)
        if cen:
            hU = hU[cblk]
        for name in out:
            if name in _RAIL:
                tau = np.ones_like(beta) if name == "v1" else b.EI * beta**2  # (nh, nk)
                Gt = G * tau[None]
                full = name == "v1" or not cen
                if full:
                    U = (Gt[:, :, None, :] * E[None]).reshape(nc, M, nk)
                else:  # row block n = 0 only
                    U = Gt[:, nharm, None, :] * E[None, nharm]
                a = -np.matmul(U, CW)
                for i in (range(nh) if full else [nharm]):  # free rail: diagonal in n
                    free = np.matmul((Gt[:, i] * wq)[:, None, :] * E[None, i],
                                     np.swapaxes(Ec[None, i], 1, 2))  # (nc, p, p)
                    r0 = i * p if full else 0
                    a[:, r0:r0 + p, i * p:(i + 1) * p] += free
                out[name].append(a)
            else:
                tr = {"Q1": None, "v2": W2, "Q2": Gr,
                      "a2": None if W2 is None else -(omf**2) * W2}[name]
                Zr = hU if tr is None else hU[None] * tr[:, None, :]  # transfer on the rows
                out[name].append(np.matmul(Zr, CW))
    return out


def _wheel_blocks(sy: MovingSystem, omega_n: np.ndarray) -> np.ndarray:
    """alpha_w(Omega_n) + diag(1/k_lin), shape omega_n.shape + (p, p) [m/N].

    The free vehicle is singular at 0 Hz: sideband frequencies within 1e-6 w_s of 0 are moved
    to that distance (the wheel then carries no force at that sideband: its receptance there,
    about 1/(omega^2 m) > 1e3 m/N, exceeds the track's by more than 1e10). Closer, the dynamic
    stiffness of the free vehicle is singular in double precision (1e-9 w_s failed at 5 m/s).
    """
    w = np.asarray(omega_n, dtype=float)
    tiny = 1e-6 * max(sy.passing, 1.0)
    w = np.where(np.abs(w) < tiny, np.where(w < 0, -tiny, tiny), w)
    aw = _vehicle.wheel_receptance(sy.vehicle, w.ravel())
    aw = _coupling.wheel_contact_compliance(aw, sy.k_lin)
    return aw.reshape(w.shape + aw.shape[1:])


def hill_matrix(sy: MovingSystem, A: np.ndarray, omega: np.ndarray, nharm: int) -> np.ndarray:
    """Hill matrix blockdiag_n(alpha_w(Omega_n) + diag(1/k_lin)) + A(Omega), shape (nb, M, M) [m/N].

    ``A`` the track block of :func:`hill_operator` (its ``v1`` rows, all harmonics), ``omega``
    (nb,) [rad/s], Omega_n = Omega + n w_s, n = -N..N.
    """
    n = np.arange(-nharm, nharm + 1)
    p = sy.positions.size
    Wn = omega[:, None] + n[None, :] * sy.passing
    Y = _wheel_blocks(sy, Wn)  # (nb, nh, p, p)
    H = A.copy()
    for i in range(n.size):
        H[:, i * p:(i + 1) * p, i * p:(i + 1) * p] += Y[:, i]
    return H


# ------------------------------------------------------------------------- deterministic
@dataclass(frozen=True)
class LineResult:
    """Lines of the static wheel loads moving over the sleepers (smooth rail).

    Attributes
    ----------
    n : ndarray (2N+1,)
        Harmonic numbers; harmonic n is at n v/d [Hz].
    harmonics : dict
        name -> complex X_n, shape (2N+1, p) [unit]: X(t) = sum_n X_n exp(i n w_s t) under
        wheel j (forces include the static part, ``Q`` the contact force); ``z`` and ``az``
        without the mean (the free vehicle's mean position is not defined by the track).
    nharm : int
        Truncation N.
    nodes : int
        Wavenumber quadrature nodes.
    """

    n: np.ndarray
    harmonics: dict[str, np.ndarray]
    nharm: int
    nodes: int

    def amplitudes(self, name: str, upto: int | None = None) -> np.ndarray:
        """Line amplitudes 2 |X_n|, n = 1..upto (default N), shape (upto, p) [unit]."""
        N = self.nharm
        upto = N if upto is None else min(int(upto), N)
        return 2.0 * np.abs(self.harmonics[name][N + 1:N + 1 + upto])

    def mean(self, name: str) -> np.ndarray:
        """Mean X_0 over a sleeper period, (p,) [unit]."""
        return np.real(self.harmonics[name][self.nharm])


def lines(sy: MovingSystem, nharm: int, outputs: tuple[str, ...] = OUTPUTS,
          panel: float | None = None) -> LineResult:
    """Deterministic part: every quantity's lines at n v/d under every wheel.

    The force harmonics q_{k,n}, n != 0, solve the rows n != 0 of the Hill system at Omega = 0
    with q_{k,0} = the static wheel loads on the right-hand side.
    """
    N = int(nharm)
    p = sy.positions.size
    nh = 2 * N + 1
    sup = tuple(o for o in outputs if o in _SUPPORT + ("M1",))
    ops = hill_operator(sy, np.array([0.0]), N, sup, rows="all", panel=panel)
    n_nodes = wavenumber_nodes(sy, N * sy.passing, N, panel)[0].size
    A = ops["v1"]
    H = hill_matrix(sy, A, np.array([0.0]), N)[0]
    c0 = slice(N * p, (N + 1) * p)
    keep = np.r_[0:N * p, (N + 1) * p:nh * p]
    q = np.zeros(nh * p, dtype=complex)
    q[c0] = sy.static_loads
    rhs = -H[np.ix_(keep, np.arange(N * p, (N + 1) * p))] @ sy.static_loads
    q[keep] = np.linalg.solve(H[np.ix_(keep, keep)], rhs)
    n = np.arange(-N, N + 1)
    wn = n * sy.passing
    har: dict[str, np.ndarray] = {}
    v1 = (A[0] @ q).reshape(nh, p)
    Q = q.reshape(nh, p)
    # wheel displacement z_n = -alpha_w(n w_s) Q_n, n != 0 (the mean is not defined: free vehicle)
    z = np.zeros((nh, p), dtype=complex)
    off = np.r_[0:N, N + 1:nh]
    z[off] = -np.einsum("nij,nj->ni", _vehicle.wheel_receptance(sy.vehicle, wn[off]), Q[off])
    for name in outputs:
        if name == "Q":
            har[name] = Q
        elif name == "v1":
            har[name] = v1
        elif name == "a1":
            har[name] = -(wn**2)[:, None] * v1
        elif name == "z":
            har[name] = z
        elif name == "az":
            har[name] = -(wn**2)[:, None] * z
        else:
            har[name] = (ops[name][0] @ q).reshape(nh, p)
    return LineResult(n=n, harmonics=har, nharm=N, nodes=n_nodes)


# ---------------------------------------------------------------------------- continuous
@dataclass(frozen=True)
class ContinuousResult:
    """Period-averaged response to the roughness (continuous part).

    Attributes
    ----------
    f_hz : ndarray (nf,)
        Output frequencies [Hz].
    psd : dict
        name -> one-sided PSD averaged over a sleeper period, (nf, p) [unit^2/Hz].
    frf : dict
        name -> response at f to the roughness at f + m v/d, (nf, p, 2N+1) [unit/m] (column N:
        the direct FRF from the common roughness with the coherence of eq. 2.12).
    nharm : int
        Truncation N.
    """

    f_hz: np.ndarray
    psd: dict[str, np.ndarray]
    frf: dict[str, np.ndarray]
    nharm: int


def hill_outputs(sy: MovingSystem, omega: np.ndarray, ops: dict[str, np.ndarray],
                 X: np.ndarray, nharm: int, outputs: tuple[str, ...]) -> dict[str, np.ndarray]:
    """Outputs at harmonic n = 0 of a solved Hill system, for any right-hand sides.

    ``X`` (nb, (2N+1) p, r): the wheel forces of r right-hand sides (:func:`hill_matrix`
    solved), ``ops`` the centre-row operators of :func:`hill_operator` at ``omega`` (nb,)
    [rad/s]. Q is the n = 0 force block, v1 = A X, a1 = -w^2 v1, z = -alpha_w Q (az = -w^2 z),
    the other quantities their operator times X. Returns name -> (nb, p, r).
    """
    p = sy.positions.size
    Q = X[:, nharm * p:(nharm + 1) * p]
    v1 = np.matmul(ops["v1"][:, nharm * p:(nharm + 1) * p], X)
    w2 = (omega**2)[:, None, None]
    res: dict[str, np.ndarray] = {}
    for o in outputs:
        if o == "Q":
            res[o] = Q
        elif o in ("v1", "a1"):
            res[o] = v1 if o == "v1" else -w2 * v1
        elif o in ("z", "az"):
            aw = _vehicle.wheel_receptance(sy.vehicle, np.where(omega == 0, 1e-9, omega))
            z = -np.matmul(aw, Q)
            res[o] = z if o == "z" else -w2 * z
        else:
            res[o] = np.matmul(ops[o], X)
    return res


def transfer_setup(sy: MovingSystem, om: np.ndarray, nharm: int, outputs: tuple[str, ...],
                   panel: float | None = None, table: TransferTable | None = None
                   ) -> tuple[tuple[str, ...], tuple[np.ndarray, np.ndarray, float],
                              TransferTable | None]:
    """What the transfers at ``om`` [rad/s] share: operator outputs, nodes, sleeper table.

    The outputs that need their own operator rows, the wavenumber nodes up to
    max |om| + N w_s, and the sleeper table (built when none is given and there are more than
    16 frequencies).
    """
    extra = tuple(o for o in outputs if o in _SUPPORT + ("M1",))
    kn = wavenumber_nodes(sy, float(np.max(np.abs(om))) + nharm * sy.passing, nharm, panel)
    if table is None and om.size > 16:
        table = TransferTable(sy.track, float(np.max(np.abs(om))) + kn[2] * sy.speed)
    return extra, kn, table



def hill_systems(sy: MovingSystem, om: np.ndarray, nharm: int, outputs: tuple[str, ...],
                 panel: float | None = None, table: TransferTable | None = None,
                 chunk: int = 256) -> Iterator[tuple[np.ndarray, dict[str, np.ndarray],
                                                     np.ndarray]]:
    """The Hill systems at ``om`` [rad/s], chunk by chunk: (w, operators, H) per chunk.

    :func:`transfer_setup` once, then for each chunk of at most ``chunk`` frequencies the
    centre-row operators of :func:`hill_operator` and the Hill matrix H of
    :func:`hill_matrix`: what :func:`sideband_transfers` (H solved for the coherent roughness)
    and :func:`frequency.moving_periodic_filter.wheel_transfers` (H inverted, per wheel) share.
    """
    extra, kn, table = transfer_setup(sy, om, nharm, outputs, panel, table)
    for s0 in range(0, om.size, chunk):
        w = om[s0:s0 + chunk]
        ops = hill_operator(sy, w, nharm, extra, rows="centre", nodes=kn, table=table)
        yield w, ops, hill_matrix(sy, ops["v1"], w, nharm)

def sideband_transfers(sy: MovingSystem, f_hz: np.ndarray, nharm: int, outputs: tuple[str, ...],
               panel: float | None, chunk: int = 256, table: TransferTable | None = None,
               coherence_speed: float | None = None) -> dict[str, np.ndarray]:
    """u_X(f; m): output at f per unit roughness at f + m v/d, (nf, p, 2N+1).

    More than 16 frequencies: the sleeper transfers from a :class:`TransferTable`.
    ``coherence_speed``: speed of the roughness coherence exp(-i w a_k / c) (default v; a
    standing model at c uses a vanishing v and c).
    """
    coh = sy.speed if coherence_speed is None else float(coherence_speed)
    f = np.atleast_1d(np.asarray(f_hz, dtype=float))
    om = 2.0 * np.pi * f
    N = int(nharm)
    n = np.arange(-N, N + 1)
    p = sy.positions.size
    nh = n.size
    a = sy.behind
    res: dict[str, list[np.ndarray]] = {o: [] for o in outputs}
    for w, ops, H in hill_systems(sy, om, N, outputs, panel, table, chunk):
        Wm = w[:, None] + n[None, :] * sy.passing  # (nc, nh)
        rho = np.exp(-1j * Wm[:, :, None] * a[None, None, :] / coh)  # (nc, nh, p)
        R = np.zeros((w.size, nh * p, nh), dtype=complex)
        for i in range(nh):
            R[:, i * p:(i + 1) * p, i] = rho[:, i]
        X = np.linalg.solve(H, R)  # (nc, M, nh)
        for o, u in hill_outputs(sy, w, ops, X, N, outputs).items():
            res[o].append(u)
    return {o: np.concatenate(v, axis=0) for o, v in res.items()}


def sideband_response(sy: MovingSystem, omega: np.ndarray, nharm: int,
                      outputs: tuple[str, ...] = ("Q", "v1"), panel: float | None = None
                      ) -> dict[str, np.ndarray]:
    """Response at every sideband to the roughness exp(i Omega t) at the leading wheel.

    Wheel k sees exp(i Omega (t - a_k/v)) (eq. 2.12); the wheels stand at ``sy.positions`` at
    t = 0. A real roughness A sin(Omega t) gives X(t) = Im(A exp(i Omega t) sum_n X_n
    exp(i n w_s t)) on top of the lines of :func:`lines`.

    Returns
    -------
    dict
        name -> X_n, shape (nb, 2N+1, p) [unit/m], harmonic n at Omega + n w_s, for ``Q``,
        ``v1``, ``M1``, ``Q1``, ``v2``, ``Q2``, ``a2``.
    """
    om = np.atleast_1d(np.asarray(omega, dtype=float))
    N = int(nharm)
    p = sy.positions.size
    nh = 2 * N + 1
    extra = tuple(o for o in outputs if o in _SUPPORT + ("M1",))
    ops = hill_operator(sy, om, N, extra, rows="all", panel=panel)
    H = hill_matrix(sy, ops["v1"], om, N)
    rhs = np.zeros((om.size, nh * p), dtype=complex)
    rhs[:, N * p:(N + 1) * p] = _coupling.roughness_phasors(om / (2.0 * np.pi), sy.behind,
                                                            sy.speed)
    q = np.linalg.solve(H, rhs[..., None])[..., 0]
    out = {}
    for o in outputs:
        x = q if o == "Q" else np.einsum("bij,bj->bi", ops[o], q)
        out[o] = x.reshape(om.size, nh, p)
    return out


def period_averaged_psd(sy: MovingSystem, roughness: Any, f: np.ndarray, u: dict[str, np.ndarray],
         nharm: int, roughness_speed: float | None = None) -> dict[str, np.ndarray]:
    """Period-averaged PSDs sum_m |u_X(f; m)|^2 S_r(|f + m v/d|) [unit^2/Hz].

    ``roughness_speed``: speed c of the temporal roughness PSD (default v).
    """
    c = sy.speed if roughness_speed is None else float(roughness_speed)
    n = np.arange(-nharm, nharm + 1)
    fin = np.abs(f[:, None] + n[None, :] * sy.speed / sy.track.spacing)  # (nf, nh)
    Sr = _rough.temporal_psd(roughness, fin.ravel(), c).reshape(fin.shape)
    return {o: np.einsum("fpm,fm->fp", np.abs(x) ** 2, Sr) for o, x in u.items()}


def continuous(sy: MovingSystem, roughness: Any, f_hz: np.ndarray, nharm: int,
               outputs: tuple[str, ...] = OUTPUTS, panel: float | None = None,
               table: TransferTable | None = None) -> ContinuousResult:
    """Period-averaged PSDs of every quantity under every wheel (continuous part).

    Parameters
    ----------
    sy : MovingSystem
        The moving system.
    roughness : Roughness
        Scenario roughness (one-sided spatial PSD, :func:`frequency.roughness.temporal_psd`).
    f_hz : array_like (nf,)
        Output frequencies [Hz] (> 0).
    nharm : int
        Truncation N.
    outputs : tuple of str
        Quantities (:data:`OUTPUTS`).
    panel : float, optional
        Fine wavenumber panel [rad/m].
    table : TransferTable, optional
        Tabulated sleeper transfers (default: built when more than 16 frequencies).
    """
    f = np.atleast_1d(np.asarray(f_hz, dtype=float))
    u = sideband_transfers(sy, f, nharm, outputs, panel, table=table)
    return ContinuousResult(f_hz=f, psd=period_averaged_psd(sy, roughness, f, u, nharm), frf=u,
                            nharm=nharm)


def converged_nharm(sy: MovingSystem, check: np.ndarray | None = None, tol: float = 1e-3,
                    start: int = 1, max_nharm: int = 12, lines_upto: int | None = None,
                    panel: float | None = None) -> tuple[int, float]:
    """Smallest truncation N whose result changes by less than ``tol`` going to N + 1.

    Parameters
    ----------
    sy : MovingSystem
        The moving system.
    check : array_like, optional
        Check frequencies [Hz] of the continuous part: the response |u_Q|, |u_v1| to the roughness
        at each sideband, relative to its peak over the check frequencies.
    lines_upto : int, optional
        Instead, the lines of Q and v1 up to this harmonic, each relative to itself.
    tol : float
        Relative change accepted [-].
    start, max_nharm : int
        First and largest N tried.

    Returns
    -------
    (N, change)
        The truncation and the last change measured (> tol if ``max_nharm`` was reached).
    """
    def measure(N: int) -> np.ndarray:
        if lines_upto is not None:
            r = lines(sy, N, ("Q", "v1"), panel)
            k = min(lines_upto, N)
            parts = []
            for o in ("Q", "v1"):
                x = r.harmonics[o][r.nharm + 1:r.nharm + 1 + k]
                # each line relative to itself (floor 1e-6 of the largest)
                parts.append((x / np.maximum(np.abs(x), 1e-6 * np.max(np.abs(x)))).ravel())
            return np.concatenate(parts)
        u = sideband_transfers(sy, np.asarray(check, dtype=float), N, ("Q", "v1"), panel)
        # compare the sidebands m = -N..N common to both truncations (padded to max_nharm)
        out = []
        for o in ("Q", "v1"):
            x = u[o]
            pad = np.zeros(x.shape[:2] + (2 * max_nharm + 3,), dtype=complex)
            c = max_nharm + 1
            pad[..., c - N:c + N + 1] = x
            out.append((pad / np.max(np.abs(x))).ravel())
        return np.concatenate(out)

    N = max(int(start), 1 if lines_upto is None else int(lines_upto))
    prev = measure(N)
    change = np.inf
    while N < max_nharm:
        cur = measure(N + 1)
        if prev.size == cur.size:
            change = float(np.max(np.abs(cur - prev)))
        else:
            m = min(prev.size, cur.size)
            change = float(np.max(np.abs(cur[:m] - prev[:m])))
        if change < tol:
            return N, change
        N, prev = N + 1, cur
    return N, change


# ---------------------------------------------------------------------------- top level
@dataclass(frozen=True)
class MovingPeriodicResult:
    """The moving periodic model of a scenario: continuous part and lines apart.

    Attributes
    ----------
    f_hz : ndarray (nf,)
        Output grid [Hz].
    speed : float
        v [m/s].
    wheel_positions : ndarray (p,)
        a_k behind the leading wheel [m].
    positions : ndarray (p,)
        x_k along the track from a sleeper at t = 0 [m].
    continuous : ContinuousResult
        Period-averaged PSDs.
    sigma : dict
        name -> sigma of the continuous part over the band [unit], (p,).
    lines : LineResult
        Sleeper-passing lines of every quantity.
    nharm : int
        Truncation of the continuous part.
    nharm_lines : int
        Truncation of the lines.
    quadrature : dict
        Wavenumber quadrature (nodes, panel, cut-off) and the sigma quadrature (band, points,
        converged).
    warnings : list of str
        Truncations or quadratures not converged.
    solve_seconds : float
        Wall time [s].
    """

    f_hz: np.ndarray
    speed: float
    wheel_positions: np.ndarray
    positions: np.ndarray
    continuous: ContinuousResult
    sigma: dict[str, np.ndarray]
    lines: LineResult
    nharm: int
    nharm_lines: int
    quadrature: dict[str, Any]
    warnings: list[str] = field(default_factory=list)
    solve_seconds: float = 0.0

    def psd(self, name: str) -> np.ndarray:
        """Period-averaged one-sided PSD of the continuous part, (nf, p) [unit^2/Hz]."""
        return self.continuous.psd[name]

    def summary(self) -> dict[str, Any]:
        """JSON-ready digest: N, quadrature, sigmas and the first lines of every quantity."""
        out: dict[str, Any] = {
            "model": "moving_periodic", "speed_ms": self.speed, "nharm": self.nharm,
            "nharm_lines": self.nharm_lines, "quadrature": self.quadrature,
            "warnings": list(self.warnings), "solve_seconds": self.solve_seconds,
            "sigma": {k: v.tolist() for k, v in self.sigma.items()},
            "units": {k: unit(k) for k in self.sigma},
        }
        up = min(6, self.lines.nharm)
        out["lines"] = {k: self.lines.amplitudes(k, up).T.tolist() for k in self.lines.harmonics}
        out["line_hz"] = [float(k * self.speed / self.track_spacing()) for k in range(1, up + 1)]
        return out

    def write(self, outdir: str | Path, provenance: dict[str, Any] | None = None
              ) -> list[Path]:
        """Write ``moving_periodic.json`` (:meth:`summary`) and ``moving_periodic_psd.csv``.

        The CSV holds ``f [Hz]`` and the period-averaged PSD of every quantity under every
        wheel, columns ``<name>_w<j> [unit^2/Hz]`` (:func:`frequency.quantities.wheel_column`);
        the JSON opens with ``provenance`` (:func:`frequency.outputs.provenance`) and lists the
        files.
        """
        out = Path(outdir)
        out.mkdir(parents=True, exist_ok=True)
        names = list(self.continuous.psd)
        cols: dict[str, np.ndarray] = {"f [Hz]": self.f_hz}
        for n in names:
            psd = np.asarray(self.continuous.psd[n]).reshape(self.f_hz.size, -1)
            for j in range(psd.shape[1]):
                cols[wheel_column(n, j + 1, psd_unit(unit(n)))] = psd[:, j]
        csv = _outputs.write_csv(out / "moving_periodic_psd.csv", cols)
        js = out / "moving_periodic.json"
        summary = {**(provenance or {}), **self.summary(),
                   "files": _outputs.describe_files([csv, js])}
        _outputs.write_json(js, summary)
        return [js, csv]

    def track_spacing(self) -> float:
        """Sleeper spacing d [m]."""
        return float(self.quadrature["spacing_m"])


def solve_moving(scenario: Any, nharm: int | None = None, nharm_lines: int | None = None,
                 f_hz: np.ndarray | None = None, outputs: tuple[str, ...] = OUTPUTS,
                 tol: float = 1e-3, panel: float | None = None,
                 sigma_rtol: float = 1e-3, speed: float | None = None) -> MovingPeriodicResult:
    """Solve the moving periodic model of a scenario on its discrete support.

    Parameters
    ----------
    scenario : Scenario
        Validated scenario.
    nharm, nharm_lines : int, optional
        Truncations of the continuous part and of the lines (default: :func:`converged_nharm`
        to ``tol``; the lines to their 6th harmonic).
    f_hz : array_like, optional
        Output grid [Hz] (default :func:`frequency.model.frequency_axis`).
    outputs : tuple of str
        Quantities.
    tol : float
        Truncation tolerance [-].
    panel : float, optional
        Fine wavenumber panel [rad/m] (default of :func:`frequency.periodic.quadrature`).
    sigma_rtol : float
        Relative tolerance of the sigma quadrature [-].
    speed : float, optional
        Speed [m/s] (default the scenario's).
    """
    t0 = time.perf_counter()
    sy = moving_system(scenario, speed)
    f = _model.frequency_axis(scenario) if f_hz is None else np.asarray(f_hz, dtype=float)
    warnings: list[str] = []
    lo, hi = _model.frequency_range(scenario)
    if nharm is None:
        check = np.geomspace(max(lo, 1.0), hi, 12)
        nharm, ch = converged_nharm(sy, check, tol, panel=panel)
        if ch > tol:
            warnings.append(f"continuous part: truncation N = {nharm} changes the response by "
                            f"{ch:.1e} (> {tol:g})")
    if nharm_lines is None:
        nharm_lines, ch = converged_nharm(sy, tol=tol, lines_upto=6, max_nharm=16, panel=panel)
        if ch > tol:
            warnings.append(f"lines: truncation N = {nharm_lines} changes the lines by {ch:.1e}")
    band = _quad.roughness_band(scenario.roughness, sy.speed, lo, hi)
    om_top = 2 * np.pi * max(float(np.max(f)), band.hi_hz) + nharm * sy.passing
    table = TransferTable(sy.track, om_top + wavenumber_nodes(sy, om_top, nharm, panel)[2]
                          * sy.speed)
    cont = continuous(sy, scenario.roughness, f, nharm, outputs, panel, table)
    names = list(outputs)
    p = sy.positions.size

    def evaluate(fq: np.ndarray) -> np.ndarray:
        u = sideband_transfers(sy, fq, nharm, outputs, panel, table=table)
        ps = period_averaged_psd(sy, scenario.roughness, fq, u, nharm)
        return np.concatenate([ps[o] for o in names], axis=1)

    integ = _coupling.band_variances(evaluate, band, len(names) * p, rtol=sigma_rtol,
                                     max_points=20000)
    if not integ.converged:
        warnings.append("sigma quadrature not converged to the tolerance")
    var = integ.value.reshape(len(names), p)
    sigma = {o: np.sqrt(var[k]) for k, o in enumerate(names)}
    ln = lines(sy, nharm_lines, outputs, panel)
    om_max = 2 * np.pi * float(np.max(f)) + nharm * sy.passing
    kap, _, kend = wavenumber_nodes(sy, om_max, nharm, panel)
    kc, _ = _per.wavenumber_scales(sy.track, om_max, sy.speed, nharm)
    quad = {"wavenumber_nodes": int(kap.size), "cutoff_rad_m": kend,
            "panel_rad_m": panel if panel is not None else PANEL_PER_KC * kc,
            "tail_panels_per_side": TAIL_PANELS, "gauss_order": 8,
            "sigma_band_hz": [band.lo_hz, band.hi_hz],
            "sigma_points": integ.points, "sigma_converged": bool(integ.converged),
            "sigma_rtol": sigma_rtol, "spacing_m": sy.track.spacing, "tolerance_nharm": tol}
    return MovingPeriodicResult(f_hz=f, speed=sy.speed, wheel_positions=sy.behind,
                                positions=sy.positions, continuous=cont, sigma=sigma, lines=ln,
                                nharm=int(nharm), nharm_lines=int(nharm_lines), quadrature=quad,
                                warnings=warnings, solve_seconds=time.perf_counter() - t0)
