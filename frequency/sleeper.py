"""Sleeper models (section 2.1.1): Ritz Rayleigh beam on a Pasternak foundation, or rigid.

Ritz beam (eq. 2.1-2.2). Half a symmetric sleeper, 0 <= y <= l/2 (y = 0 the sleeper end, y = l/2
its centre), loaded by one rail-seat force at y_s = (l - e)/2. Basis (the paper's):
phi_0 = 1, phi_i = sin((2i-1) pi y / l), i = 1..n (symmetric about the centre, free ends). The weak
form, consistent with eq. 2.2, is

    (A phi_i, phi_j) = int_0^{l/2} [ E2 I2 phi_i'' phi_j'' + (c2 - I2 rho2 w^2) phi_i' phi_j'
                                     + (k2 - mu2 w^2 + i w b2) phi_i phi_j ] dy,
    mu2 = A2 rho2 + a h rho_b.

The paper prints ``-(-I2 rho2 w^2 + c2)`` and ``mu2 = A2 rho2 + a h rho2``: both are slips (the
Pasternak shear stiffens, rotary inertia softens, and the mass layer has the ballast density
rho_b); they vanish for c2 = 0, which is why the tests use c2 > 0. k2, b2 are per metre of sleeper
[N/m^2, N s/m^2], c2 is a force [N].

Rigid sleeper: the half sleeper of mass m, plus an optional participating ballast mass and, when
layer_width, layer_height, layer_density and length are given, the mass layer a h rho_b l/2, on the
ballast spring-damper per rail seat.

Outputs per unit rail-seat force Q1 [N]: sleeper deflection at the rail seat W2 [m/N], force into
the ground Q2/Q1 (the ballast springs and dampers, int (k2 + i w b2) v2 dy), bending moments
M = -E2 I2 v2'' at the rail seat and at the centre [N m/N] (``ritz_beam`` only).
"""
from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from frequency.results import ModeConvergence

if TYPE_CHECKING:
    from frequency.scenario import Track

__all__ = [
    "SleeperRitz", "ritz_matrices", "SleeperFRF", "sleeper_frf", "converged_sleeper_frf",
    "static_moments", "relative_change", "converged_sleeper_modes", "MAX_MODES",
    "ModalSleeper", "modal_sleeper",
]


@dataclass(frozen=True)
class SleeperRitz:
    """Ritz (or rigid, n = 1) matrices of a half sleeper, in generalised coordinates alpha.

    The dynamic stiffness is ``K + i w C - w^2 M``; W2 = seat @ inv(...) @ seat.

    Attributes
    ----------
    K, C, M : ndarray, shape (n, n)
        Stiffness [N/m], damping [N s/m] and mass [kg] (incl. rotary inertia) matrices.
    seat : ndarray, shape (n,)
        Basis functions at the rail seat (load vector and displacement read-out) [-].
    ground_force, ground_force_damping : ndarray, shape (n,)
        Ballast force per unit alpha: int k2 phi dy [N/m] and int b2 phi dy [N s/m].
    curvature_seat, curvature_centre : ndarray or None, shape (n,)
        phi'' at the rail seat and at the centre [1/m^2] (None for a rigid sleeper).
    bending_stiffness : float or None
        E2 I2 [N m^2].
    """

    K: np.ndarray
    C: np.ndarray
    M: np.ndarray
    seat: np.ndarray
    ground_force: np.ndarray
    ground_force_damping: np.ndarray
    curvature_seat: np.ndarray | None = None
    curvature_centre: np.ndarray | None = None
    bending_stiffness: float | None = None

    @property
    def n(self) -> int:
        """Number of generalised coordinates."""
        return self.K.shape[0]

    def static_receptance(self) -> float:
        """Static rail-seat receptance W2(0) = seat @ K^-1 @ seat [m/N]."""
        return float(self.seat @ np.linalg.solve(self.K, self.seat))


def _ballast_per_sleeper_length(track: Track) -> tuple[float, float]:
    """k2 [N/m^2] and b2 [N s/m^2] per metre of sleeper for the Ritz beam."""
    half = 0.5 * track.sleeper.beam.length
    k_seat, c_seat = track.ballast.per_seat(track.sleeper.spacing, half)
    return k_seat / half, c_seat / half


def ritz_matrices(track: Track, modes: int | None = None) -> SleeperRitz:
    """Ritz matrices of the half sleeper of a ``[track]`` section.

    Parameters
    ----------
    track : Track
        Scenario track section.
    modes : int, optional
        Number n of sine terms (plus the constant); default: the section's ``modes`` if an int,
        else 3 (the paper's n).
    """
    sl = track.sleeper
    if sl.model == "rigid":
        half = 0.5 * sl.length if sl.length else None
        k, c = track.ballast.per_seat(sl.spacing, half)
        one = np.ones(1)
        return SleeperRitz(
            K=np.array([[k]]), C=np.array([[c]]), M=np.array([[sl.rigid_mass]]),
            seat=one, ground_force=k * one, ground_force_damping=c * one,
        )
    n = modes if modes is not None else (sl.modes if isinstance(sl.modes, int) else 3)
    beam = sl.beam
    l, e = beam.length, beam.rail_seat_distance
    EI = beam.youngs_modulus * beam.second_moment
    rhoI = beam.density * beam.second_moment
    k2, b2 = _ballast_per_sleeper_length(track)
    c2 = sl.shear_stiffness
    mu2 = sl.mass_per_length
    # Gauss-Legendre on [0, l/2]: exact for these trigonometric products to machine precision
    xg, wg = _gauss(max(64, 8 * n))
    y = 0.25 * l * (xg + 1.0)
    wq = 0.25 * l * wg
    phi, d1, d2 = _basis(y, n, l)
    K = EI * (d2 * wq) @ d2.T + c2 * (d1 * wq) @ d1.T + k2 * (phi * wq) @ phi.T
    G = (d1 * wq) @ d1.T
    Mm = mu2 * (phi * wq) @ phi.T + rhoI * G
    C = b2 * (phi * wq) @ phi.T
    ys = np.array([0.5 * (l - e)])
    pc = np.array([0.5 * l])
    seat, _, curv_s = (a[:, 0] for a in _basis(ys, n, l))
    _, _, curv_c = (a[:, 0] for a in _basis(pc, n, l))
    integ = phi @ wq
    return SleeperRitz(K=K, C=C, M=Mm, seat=seat, ground_force=k2 * integ,
                       ground_force_damping=b2 * integ, curvature_seat=curv_s,
                       curvature_centre=curv_c, bending_stiffness=EI)


@functools.lru_cache(maxsize=16)
def _gauss(m: int) -> tuple[np.ndarray, np.ndarray]:
    """Gauss-Legendre nodes and weights on [-1, 1] (cached: they cost an eigenvalue problem)."""
    return np.polynomial.legendre.leggauss(m)


def _basis(y: np.ndarray, n: int, l: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """phi, phi', phi'' of the basis at points y: arrays of shape (n+1, len(y))."""
    i = np.arange(1, n + 1)[:, None]
    k = (2 * i - 1) * np.pi / l
    s, c = np.sin(k * y), np.cos(k * y)
    phi = np.vstack([np.ones_like(y)[None], s])
    d1 = np.vstack([np.zeros_like(y)[None], k * c])
    d2 = np.vstack([np.zeros_like(y)[None], -(k**2) * s])
    return phi, d1, d2


@dataclass(frozen=True)
class SleeperFRF:
    """Sleeper responses per unit rail-seat force, vectorised over frequency.

    Attributes
    ----------
    W2 : ndarray (nf,)
        Deflection at the rail seat [m/N].
    ground : ndarray (nf,)
        Force into the ground under the half sleeper, Q2/Q1 [-].
    moment_seat, moment_centre : ndarray (nf,) or None
        Bending moment at the rail seat and at the centre, M/Q1 [m] (sagging positive).
    modes : int
        Number of sine terms used (0 for the rigid sleeper).
    """

    W2: np.ndarray
    ground: np.ndarray
    moment_seat: np.ndarray | None
    moment_centre: np.ndarray | None
    modes: int


def sleeper_frf(track: Track, omega: np.ndarray, modes: int | None = None) -> SleeperFRF:
    """Half-sleeper FRFs per unit rail-seat force at angular frequencies ``omega`` [rad/s].

    Bending moments use a static correction (mode acceleration): the exact static moment of the
    beam on its Pasternak foundation (:func:`static_moments`) plus the Ritz difference between
    the dynamic and the static moment, which converges fast because the inertia and damping
    loads are smooth; the plain Ritz moment under a point load converges only like 1/n.
    """
    omega = np.asarray(omega, dtype=float)
    r, alpha = _seat_coordinates(track, modes, omega)
    W2 = alpha @ r.seat
    ground = alpha @ r.ground_force + 1j * omega * (alpha @ r.ground_force_damping)
    if r.curvature_seat is None:
        return SleeperFRF(W2, ground, None, None, 0)
    alpha0 = np.linalg.solve(r.K, r.seat)
    ms0, mc0 = static_moments(track)
    EI = r.bending_stiffness
    ms = ms0 - EI * ((alpha - alpha0) @ r.curvature_seat)
    mc = mc0 - EI * ((alpha - alpha0) @ r.curvature_centre)
    return SleeperFRF(W2, ground, ms, mc, r.n - 1)


#: largest condition number of the modal matrix for which :func:`_seat_coordinates` uses the
#: modal form (beyond it, the batched solve) [-]
_MODAL_COND = 1e10


def _first_order_modes(r: SleeperRitz) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """M^-1 and the eigen-decomposition (lam, V) of A = [[0, I], [-M^-1 K, -M^-1 C]]."""
    n = r.n
    Minv = np.linalg.inv(r.M)
    A = np.zeros((2 * n, 2 * n))
    A[:n, n:] = np.eye(n)
    A[n:, :n] = -Minv @ r.K
    A[n:, n:] = -Minv @ r.C
    lam, V = np.linalg.eig(A)
    return Minv, lam, V


@functools.lru_cache(maxsize=32)
def _modal_system(track: Track, modes: int | None
                  ) -> tuple[SleeperRitz, np.ndarray, np.ndarray, np.ndarray] | None:
    """Ritz matrices and the modal form of their first-order system (cached per track, n).

    x = [alpha, alpha'], x' = A x + [0, M^-1 f], A = V diag(lam) V^-1: alpha(w) =
    V_top diag(1 / (i w - lam)) (V^-1)_right M^-1 f. Returns (r, lam, V_top, R) with
    R = (V^-1)_right M^-1, or None when V is too ill-conditioned for the modal form.
    """
    r = ritz_matrices(track, modes)
    n = r.n
    Minv, lam, V = _first_order_modes(r)
    if not np.linalg.cond(V) < _MODAL_COND:
        return None
    return r, lam, V[:n], np.linalg.inv(V)[:, n:] @ Minv


def _seat_coordinates(track: Track, modes: int | None, omega: np.ndarray
                      ) -> tuple[SleeperRitz, np.ndarray]:
    """Ritz matrices and the coordinates alpha (nf, n) per unit rail-seat force.

    ``(K + i w C - w^2 M) alpha = seat`` solved through the modal form of
    :func:`_modal_system` (a few small matrix products per frequency instead of a
    factorisation) with one step of iterative refinement on the residual, which brings the
    modal form's rounding (of the order of cond(V) times the machine epsilon) down to that of a
    direct solve; the batched solve :func:`_ritz_coordinates` when the modal matrix is
    ill-conditioned.

    References: Golub, G. H. & Van Loan, C. F. (2013). Matrix Computations, 4th ed., section
    3.5.3 (iterative improvement).
    """
    ms = _modal_system(track, modes)
    if ms is None:
        r = ritz_matrices(track, modes)
        return r, _ritz_coordinates(r, omega)
    r, lam, Vt, R = ms
    g = 1.0 / (1j * omega[:, None] - lam[None, :])  # (nf, 2n)
    alpha = (g * (R @ r.seat)) @ Vt.T
    w = omega[:, None]
    res = r.seat - (alpha @ r.K + 1j * w * (alpha @ r.C) - w**2 * (alpha @ r.M))  # symmetric
    alpha = alpha + (g * (res @ R.T)) @ Vt.T
    static = omega == 0.0
    if np.any(static):  # the system is real at w = 0: drop the conjugate pairs' rounding
        alpha[static] = alpha[static].real
    return r, alpha


def _ritz_coordinates(r: SleeperRitz, omega: np.ndarray) -> np.ndarray:
    """Generalised coordinates alpha (nf, n) per unit rail-seat force.

    Solves ``(K + i w C - w^2 M) alpha = seat`` for every frequency (batched).
    """
    w = omega[:, None, None]
    D = r.K[None] + 1j * w * r.C[None] - w**2 * r.M[None]
    return np.linalg.solve(D, np.broadcast_to(r.seat, (w.shape[0], r.n))[..., None])[..., 0]


def ballast_pressure(track: Track, omega: np.ndarray, u: np.ndarray,
                     modes: int | None = None) -> np.ndarray:
    """Ballast force per metre of sleeper along the sleeper, per unit rail-seat force [1/m].

    The Ritz sleeper (eq. 2.1-2.2) loaded symmetrically at both rail seats (both rails in phase,
    as the per-rail track model assumes): ``p(u) = (k2 + i w b2) v2(u)`` with the deflected
    shape ``v2 = sum alpha_n phi_n``. Its integral over the half sleeper is the force into the
    ground Q2/Q1 of :func:`sleeper_frf` (``SleeperFRF.ground``). A rigid sleeper gives a uniform
    ``p = (Q2/Q1) / (l/2)``.

    Parameters
    ----------
    track : Track
        Scenario track section (``sleeper.length`` required).
    omega : ndarray (nf,)
        Angular frequencies [rad/s].
    u : ndarray (nu,)
        Positions along the sleeper from its centre, ``|u| <= l/2`` [m].
    modes : int, optional
        Number of sine terms, as in :func:`sleeper_frf` (use ``FrequencyResult.modes["sleeper"]``).

    Returns
    -------
    ndarray (nf, nu), complex
        Pressure line load per unit rail-seat force [N/m per N].
    """
    sl = track.sleeper
    if sl.length is None:
        raise ValueError("the ballast pressure along the sleeper needs track.sleeper.length [m]")
    omega = np.asarray(omega, dtype=float)
    l = sl.length
    u = np.asarray(u, dtype=float)
    if np.any(np.abs(u) > 0.5 * l * (1 + 1e-12)):
        raise ValueError(f"positions along the sleeper must satisfy |u| <= {0.5 * l:g} m")
    r = ritz_matrices(track, modes)
    alpha = _ritz_coordinates(r, omega)
    if sl.model == "rigid":
        g = alpha @ r.ground_force + 1j * omega * (alpha @ r.ground_force_damping)
        return np.broadcast_to((g / (0.5 * l))[:, None], (omega.size, u.size)).copy()
    k2, b2 = _ballast_per_sleeper_length(track)
    y = 0.5 * l - np.abs(u)                     # half-sleeper coordinate from the sleeper end
    phi, _, _ = _basis(y, r.n - 1, l)           # (n, nu)
    return (k2 + 1j * omega[:, None] * b2) * (alpha @ phi)


def static_moments(track: Track) -> tuple[float, float]:
    """Exact static bending moments [N m per N] of the half sleeper at the rail seat and centre.

    Solves E2 I2 w'''' - c2 w'' + k2 w = delta(y - y_s) on 0 <= y <= l/2 with the free-end
    conditions of the weak form (w'' = 0, E2 I2 w''' - c2 w' = 0 at y = 0) and symmetry at the
    centre (w' = w''' = 0), by transfer matrices of the first-order system (matrix exponential).
    """
    sl = track.sleeper
    beam = sl.beam
    k2, _ = _ballast_per_sleeper_length(track)
    return _static_moments(beam.youngs_modulus * beam.second_moment, k2, sl.shear_stiffness,
                           beam.length, beam.rail_seat_distance)


@functools.lru_cache(maxsize=64)
def _static_moments(EI: float, k2: float, c2: float, l: float, e: float) -> tuple[float, float]:
    import scipy.linalg

    ys = 0.5 * (l - e)
    A = np.zeros((4, 4))
    A[0, 1] = A[1, 2] = A[2, 3] = 1.0
    A[3, 2] = c2 / EI  # w'''' = (c2 w'' - k2 w) / EI
    A[3, 0] = -k2 / EI
    T1 = scipy.linalg.expm(A * ys)
    T2 = scipy.linalg.expm(A * (0.5 * l - ys))
    # state at y = 0: [w0, t0, 0, c2 t0 / EI] = P @ [w0, t0]
    P = np.array([[1.0, 0.0], [0.0, 1.0], [0.0, 0.0], [0.0, c2 / EI]])
    jump = np.array([0.0, 0.0, 0.0, 1.0 / EI])
    # end state = T2 (T1 P u + jump); w' and w''' must vanish at the centre
    Mend = (T2 @ T1 @ P)[[1, 3]]
    rhs = -(T2 @ jump)[[1, 3]]
    u = np.linalg.solve(Mend, rhs)
    s_seat = T1 @ P @ u
    s_end = T2 @ (s_seat + jump)
    return float(-EI * s_seat[2]), float(-EI * s_end[2])


#: largest number of sine terms ``modes = auto`` tries [-]
MAX_MODES = 192


def converged_sleeper_modes(track: Any, check: np.ndarray) -> tuple[SleeperFRF, ModeConvergence]:
    """Sleeper FRFs at the check frequencies and the convergence of the number of sine terms.

    ``modes = auto`` doubles n from 3 until every output (W2, ground force, moments) changes by
    less than ``tolerance`` relative to its peak over ``check`` (at most ``MAX_MODES``); a fixed
    ``modes`` is compared with twice as many terms (reported, not changed).

    Parameters
    ----------
    track : Track
        Scenario track section.
    check : ndarray
        Angular frequencies where convergence is checked [rad/s].

    Returns
    -------
    (SleeperFRF, ModeConvergence)
        FRFs at ``check`` with the chosen n, and n with its last relative change [-].
    """
    sl = track.sleeper
    if sl.model == "rigid":
        return sleeper_frf(track, check), ModeConvergence(0, 0.0, sl.tolerance, False)

    def change(cur: SleeperFRF, prev: SleeperFRF) -> float:
        pairs = [(cur.W2, prev.W2), (cur.ground, prev.ground),
                 (cur.moment_seat, prev.moment_seat), (cur.moment_centre, prev.moment_centre)]
        return max(relative_change(x, y) for x, y in pairs if x is not None and y is not None)

    if isinstance(sl.modes, int):
        prev = sleeper_frf(track, check, sl.modes)
        d = change(sleeper_frf(track, check, 2 * sl.modes), prev)
        return prev, ModeConvergence(sl.modes, d, sl.tolerance, False)
    n = 3
    prev = sleeper_frf(track, check, n)
    while True:
        n_new = 2 * n
        cur = sleeper_frf(track, check, n_new)
        d = change(cur, prev)
        n, prev = n_new, cur
        if d < sl.tolerance or n >= MAX_MODES:
            return prev, ModeConvergence(n, d, sl.tolerance, True)


def converged_sleeper_frf(track: Any, omega: np.ndarray, check: np.ndarray) -> SleeperFRF:
    """Sleeper FRFs with ``modes = auto``: terms added until every output changes < tolerance.

    Parameters
    ----------
    track : Track
        Scenario track section.
    omega : ndarray
        Angular frequencies of the result [rad/s].
    check : ndarray
        Angular frequencies where convergence is checked [rad/s].
    """
    sl = track.sleeper
    if sl.model == "rigid":
        return sleeper_frf(track, omega)
    if isinstance(sl.modes, int):
        return sleeper_frf(track, omega, sl.modes)
    _, conv = converged_sleeper_modes(track, check)
    return sleeper_frf(track, omega, conv.modes)


def relative_change(a: np.ndarray, b: np.ndarray) -> float:
    """Convergence measure of the auto mode counts [-].

    The largest change relative to each output's peak magnitude over the check frequencies.
    """
    return float(np.max(np.abs(a - b)) / max(np.max(np.abs(a)), 1e-300))


@dataclass(frozen=True)
class ModalSleeper:
    """Exact state-space modal form of the half-sleeper receptances.

    ``W2(w) = sum_r seat_res[r] / (i w - lam[r])`` [m/N] and
    ``ground(w) = sum_r (g_res[r] + i w gd_res[r]) / (i w - lam[r])`` [-] (Q2 per Q1).
    """

    lam: np.ndarray
    seat_res: np.ndarray
    g_res: np.ndarray
    gd_res: np.ndarray

    def W2(self, omega: np.ndarray) -> np.ndarray:
        """Rail-seat receptance W2 at angular frequencies ``omega`` [rad/s] (any sign) [m/N]."""
        s = 1j * np.asarray(omega)[..., None]
        return np.sum(self.seat_res / (s - self.lam), axis=-1)

    def ground(self, omega: np.ndarray) -> np.ndarray:
        """Force into the ground per rail-seat force Q2/Q1 at ``omega`` [rad/s] [-]."""
        s = 1j * np.asarray(omega)[..., None]
        return np.sum((self.g_res + s * self.gd_res) / (s - self.lam), axis=-1)

    def transfers(self, omega: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """W2 [m/N] and Q2/Q1 [-] at ``omega`` [rad/s] together: one 1 / (i w - lam) table.

        The sums of :meth:`W2` and :meth:`ground` as products with the residues (same values
        to rounding, a third of the divisions).
        """
        w = np.asarray(omega)
        s = 1j * w.reshape(-1, 1)
        g = 1.0 / (s - self.lam)
        W2 = g @ self.seat_res
        ground = g @ self.g_res + s[:, 0] * (g @ self.gd_res)
        return W2.reshape(w.shape), ground.reshape(w.shape)


def modal_sleeper(track: Track, modes: int | None = None) -> ModalSleeper:
    """State-space modal form of the Ritz (or rigid) sleeper of a ``[track]`` section.

    The Ritz matrices K, C, M of :func:`ritz_matrices` are put in first-order
    form x' = A x + b f with x = [alpha, alpha'], A = [[0, I], [-M^-1 K, -M^-1 C]]; with the
    eigen-decomposition A = V diag(lam) V^-1 the receptances are sums of first-order terms,
    exact at any real frequency.

    Parameters
    ----------
    track : Track
        Scenario track section.
    modes : int, optional
        Number of sine terms of the Ritz sleeper (default: the section's, else 3).
    """
    r = ritz_matrices(track, modes)
    n = r.n
    Minv, lam, V = _first_order_modes(r)
    Vi = np.linalg.inv(V)
    b = Vi[:, n:] @ (Minv @ r.seat)  # modal participation of a unit seat force
    Vq = V[:n]  # displacement part of the modes
    return ModalSleeper(lam=lam, seat_res=(r.seat @ Vq) * b, g_res=(r.ground_force @ Vq) * b,
                        gd_res=(r.ground_force_damping @ Vq) * b)
