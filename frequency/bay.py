"""Exact dynamic stiffness of one rail bay: the spectral element of the Euler/Rayleigh beam.

One bay is the rail between two neighbouring sleepers, 0 <= y <= d, free of load; the rail obeys
(exp(+i w t), as in :mod:`frequency.rail`)

    E I w'''' + rho I w^2 w'' - m w^2 w = 0.

With the state z = [w, w', w'', w'''] the equation is z' = A z, A a companion matrix, and the
bay's transfer matrix is T(y) = expm(A y) (exact; no shape-function approximation). The dynamic
stiffness relates the nodal displacements u = [w_L, theta_L, w_R, theta_R] (theta = w') to the
nodal forces f applied to the bay at its ends, f = K_b(w) u, by the weak form

    f = [ V(0), -E I w''(0), -V(d), E I w''(d) ],   V = E I w''' + rho I w^2 w'.

It tends to the static beam stiffness matrix as w -> 0 and its w^2 coefficient there is minus the
consistent mass matrix (the Euler-Bernoulli result of Paz / Banerjee; tested). ``expm`` is
evaluated by scaling and squaring of the Taylor series, batched over frequency, on the
dimensionless state [w, d w', d^2 w'', d^3 w''']: well conditioned at w -> 0, where the
exponential form sum a_r exp(-i k_r y) degenerates. :func:`stiffness_entries` evaluates every
bay length of a chain in one batch, entry by entry (frequency-last arrays, no small-matrix
products), the layout of the chain solver of :mod:`frequency.discrete_track`.

For the infinite periodic track (Floquet-Bloch waves u_{s+1} = lam u_s, lam = exp(-i kappa d)),
the bay stiffness condenses to the 2 x 2 Bloch stiffness at a node
A(lam) = K_LL + K_RR + lam K_LR + K_RL / lam (:func:`bloch_stiffness`); the free rail's nodal
receptance to Bloch point loads exp(-i kappa s d) is [A^-1]_00, which also has the closed form
(1/d) sum_m 1/D(kappa + 2 pi m / d, w) (:func:`periodic_flexibility`, Poisson summation).
Both are used by :mod:`frequency.periodic` and by the exact discrete track.

References
----------
.. [1] Banerjee, J. R. (1997). Dynamic stiffness formulation for structural elements: a general
       approach. Computers & Structures 63, 101-103.
.. [2] Mead, D. J. (1996). Wave propagation in continuous periodic structures: research
       contributions from Southampton, 1964-1995. J. Sound Vib. 190, 495-524.
.. [3] Sheng, X., Jones, C. J. C. & Thompson, D. J. (2005). Responses of infinite periodic
       structures to moving or stationary harmonic loads. J. Sound Vib. 282, 125-149.
"""
from __future__ import annotations

from dataclasses import dataclass
import math
from typing import Any

import numpy as np

__all__ = [
    "BeamSection", "beam_section", "state_matrix", "transfer_matrix", "dynamic_stiffness",
    "dynamic_stiffnesses", "stiffness_entries", "bloch_stiffness", "periodic_flexibility",
    "beam_stiffness", "free_wavenumber", "foundation_wavenumber",
]


@dataclass(frozen=True)
class BeamSection:
    """Bending properties of the rail.

    Attributes
    ----------
    EI : float
        Bending stiffness E I [N m^2].
    rhoI : float
        Rotary inertia rho I per metre [kg m] (0 for the Euler beam).
    m : float
        Mass per metre [kg/m].
    """

    EI: float
    rhoI: float
    m: float


def beam_section(rail: Any) -> BeamSection:
    """Bending properties of a scenario ``[track.rail]`` (``beam = "euler"``: no rotary inertia)."""
    rhoI = rail.density * rail.second_moment if rail.beam == "rayleigh" else 0.0
    return BeamSection(EI=rail.youngs_modulus * rail.second_moment, rhoI=float(rhoI),
                       m=float(rail.mass_per_length))


def free_wavenumber(EI: float, m: float, omega: Any) -> Any:
    """Free bending wavenumber of the Euler beam (m w^2 / E I)^(1/4) [rad/m].

    ``EI`` [N m^2], ``m`` [kg/m], ``omega`` [rad/s] (float or array); the bending wavelength is
    2 pi over it.
    """
    return (m * omega**2 / EI) ** 0.25


def foundation_wavenumber(EI: float, k: float) -> float:
    """Wavenumber (k / E I)^(1/4) of a beam on a foundation of stiffness k [N/m^2] [rad/m]."""
    return float((k / EI) ** 0.25)


def beam_stiffness(beam: BeamSection, k: np.ndarray, omega: np.ndarray) -> np.ndarray:
    """Free-rail dynamic stiffness D(k, w) = E I k^4 - rho I w^2 k^2 - m w^2 [N/m^2].

    For a wave exp(i(w t - k x)); ``k``, ``omega`` broadcast (real or complex).
    """
    w2 = np.asarray(omega) ** 2
    k2 = np.asarray(k) ** 2
    return beam.EI * k2 * k2 - w2 * (beam.rhoI * k2 + beam.m)  # fewest broadcast temporaries


def state_matrix(beam: BeamSection, omega: np.ndarray, length: float) -> np.ndarray:
    """Dimensionless state matrix A d of the bay, shape (nf, 4, 4).

    State [w, d w', d^2 w'', d^3 w''']; the last row is w'''' = (m w^2 w - rho I w^2 w'')/E I.
    """
    om = np.atleast_1d(np.asarray(omega))
    A = np.zeros(om.shape + (4, 4), dtype=complex if np.iscomplexobj(om) else float)
    A[..., 0, 1] = A[..., 1, 2] = A[..., 2, 3] = 1.0
    A[..., 3, 0] = beam.m * om**2 * length**4 / beam.EI
    A[..., 3, 2] = -beam.rhoI * om**2 * length**2 / beam.EI
    return A


def _expm(A: np.ndarray) -> np.ndarray:
    """Batched matrix exponential by scaling and squaring of the Taylor series (order 16).

    ``A`` (..., n, n); each matrix is scaled by 2^-s with ||A||_1 2^-s <= 1/2 (truncation error
    < 1e-19 relative), then squared s times. scipy.linalg.expm loops over a stack in Python.
    """
    norm = np.max(np.sum(np.abs(A), axis=-2), axis=-1)
    s = np.maximum(0, np.ceil(np.log2(np.maximum(norm, 1e-300) / 0.5))).astype(int)
    smax = int(s.max()) if s.size else 0
    X = A / (2.0 ** s)[..., None, None]
    eye = np.broadcast_to(np.eye(A.shape[-1]), A.shape)
    E = eye + X
    term = X
    for j in range(2, 17):
        term = term @ X / j
        E = E + term
    for i in range(smax):  # square those that still need it
        need = (s > i)[..., None, None]
        E = np.where(need, E @ E, E)
    return E


#: order K of the Taylor series of exp(Y): the even part C(Z) to Z^K, the odd part S(Z) to
#: Y Z^K (Z = Y^2, degrees 2 K and 2 K + 1 in Y); with Y scaled to a spectral radius <= 0.64,
#: the first term left out, Y^18 / 18!, is ~ 0.64^18 / 18! ~ 1e-19 of ||exp(Y)|| [-]
_EXPM_ORDER = 8


def _expm_coefficients(alpha: np.ndarray, beta: np.ndarray) -> tuple[np.ndarray, ...]:
    """Coefficients (c0, k1, k2, k3) of exp(X) = c0 I + k1 X + k2 X^2 + k3 X^3 (companion X).

    By Cayley-Hamilton, X^4 = alpha I + beta X^2: with Y = X / 2^s and Z = Y^2, every power
    series in Y is P(Z) + Y Q(Z) with P, Q in the two-dimensional algebra span(I, Z),
    Z^2 = a I + b Z (a = alpha 16^-s, b = beta 4^-s). The Taylor series of exp(Y) is summed
    in that form by Horner's rule in Z (even part C, odd part S, to Y^17), and the squarings
    exp(2 Y) = (C^2 + Z S^2) + Y (2 C S) act on four numbers per frequency instead of 4 x 4
    matrices, each only on the entries that still need it (about 10x faster than
    :func:`_expm`, the same to rounding; ``tests/test_discrete_exact.py``). ``s`` is the
    smallest with max(|a|^1/4, |b|^1/2) <= 1/2 (spectral radius of Y <= 0.64); k_j =
    c_j 2^-sj.
    """
    shape = np.broadcast(alpha, beta).shape
    alpha = np.broadcast_to(alpha, shape).ravel()
    beta = np.broadcast_to(beta, shape).ravel()
    # s = max(0, ceil(log2(2 max(|alpha|^1/4, |beta|^1/2)))); the scalings are powers of two
    rho4 = np.maximum(np.abs(alpha), np.abs(beta) ** 2)
    s = np.maximum(0.0, np.ceil(0.25 * np.log2(np.maximum(rho4, 1e-300)) + 1.0)).astype(int)
    sc = np.ldexp(1.0, -s)
    sc2 = sc * sc
    a = alpha * (sc2 * sc2)
    b = beta * sc2
    fact = [float(math.factorial(n)) for n in range(2 * _EXPM_ORDER + 2)]
    # C = c0 + c2 Z and S = c1 + c3 Z by Horner's rule, (u + v Z) Z + t = v a + t + (u + v b) Z
    c = []
    for odd in (0, 1):
        u0, v0 = 1.0 / fact[2 * _EXPM_ORDER - 2 + odd], 1.0 / fact[2 * _EXPM_ORDER + odd]
        u = v0 * a
        u += 1.0 / fact[2 * _EXPM_ORDER - 4 + odd]
        v = v0 * b
        v += u0
        for k in range(_EXPM_ORDER - 3, -1, -1):
            t = v * a
            t += 1.0 / fact[2 * k + odd]
            v *= b
            v += u
            u = t
        c += [u, v]
    c = [c[0], c[2], c[1], c[3]]
    flat = np.flatnonzero(s)
    for i in range(int(s.max()) if s.size else 0):  # square those that still need it
        if i:
            flat = flat[s[flat] > i]
        p0, q0, p1, q1 = (np.take(x, flat) for x in c)
        ai, bi = np.take(a, flat), np.take(b, flat)
        # P = p0 + p1 Z, Q = q0 + q1 Z (Z^2 = a + b Z): P^2 + Z Q^2 and 2 P Q, with
        # Q^2 = x0 + x1 Z and Z Q^2 = x1 a + (x0 + x1 b) Z
        pp1 = p1 * p1
        qq1 = q1 * q1
        x0 = q0 * q0 + qq1 * ai
        x1 = 2.0 * q0 * q1 + qq1 * bi
        p1q1 = p1 * q1
        new = (p0 * p0 + pp1 * ai + x1 * ai, 2.0 * (p0 * q0 + p1q1 * ai),
               2.0 * p0 * p1 + pp1 * bi + x0 + x1 * bi, 2.0 * (p0 * q1 + p1 * q0 + p1q1 * bi))
        for x, y in zip(c, new):
            np.put(x, flat, y)
    out = (c[0], c[1] * sc, c[2] * sc2, c[3] * (sc2 * sc))
    return tuple(x.reshape(shape) for x in out)


def _expm_entries(alpha: np.ndarray, beta: np.ndarray) -> list[list[np.ndarray]]:
    """exp(X) of the companion matrix X (last row [alpha, 0, beta, 0]) as 4 x 4 nested entries.

    The entries of X, X^2 and X^3 are written out from the companion structure (X^3 has the
    last row [alpha beta, 0, alpha + beta^2, 0]); each entry has the shape of ``alpha``.
    """
    c0, k1, k2, k3 = _expm_coefficients(alpha, beta)
    k3a = k3 * alpha
    k1b = k1 + k3 * beta
    k2a = k2 * alpha
    c0b = c0 + k2 * beta
    return [[c0, k1, k2, k3],
            [k3a, c0, k1b, k2],
            [k2a, k3a, c0b, k1b],
            [k1 * alpha + k3a * beta, k2a, k1 * beta + k3 * (alpha + beta * beta), c0b]]


def _expm_companion(alpha: np.ndarray, beta: np.ndarray) -> np.ndarray:
    """exp(X) of the bay's companion matrix X (last row [alpha, 0, beta, 0]), shape (..., 4, 4).

    :func:`_expm_coefficients` (the series on four numbers per frequency) and the written-out
    powers of :func:`_expm_entries`.
    """
    return np.moveaxis(np.array(_expm_entries(np.asarray(alpha), np.asarray(beta))),
                       (0, 1), (-2, -1))


def _transfer_entries(beam: BeamSection, om: np.ndarray, lengths: np.ndarray
                      ) -> list[list[np.ndarray]]:
    """Transfer matrices of bays of ``lengths`` (nl,) [m] at ``om`` (nf,): 4 x 4 entries (nl, nf).

    The dimensionless state matrix of :func:`state_matrix` has the last row [alpha, 0, beta, 0];
    every bay length and frequency is one element of the batched series; z_dimless = scale * z
    with scale = [1, l, l^2, l^3].
    """
    ell = np.asarray(lengths, dtype=float).reshape(-1, 1)
    w2 = om**2
    E = _expm_entries(beam.m * w2 * ell**4 / beam.EI, -beam.rhoI * w2 * ell**2 / beam.EI)
    scale = [np.ones_like(ell), ell, ell**2, ell**3]
    return [[E[i][j] * scale[j] / scale[i] for j in range(4)] for i in range(4)]


def transfer_matrix(beam: BeamSection, omega: np.ndarray, length: float) -> np.ndarray:
    """Transfer matrix T of a bay of ``length`` [m] on the physical state [w, w', w'', w'''].

    z(length) = T z(0); shape (nf, 4, 4); ``omega`` [rad/s] real or complex.
    """
    T = _transfer_entries(beam, np.atleast_1d(np.asarray(omega)), np.array([length]))
    return np.moveaxis(np.array(T)[:, :, 0], (0, 1), (-2, -1))


def stiffness_entries(beam: BeamSection, omega: np.ndarray, lengths: np.ndarray) -> np.ndarray:
    """Exact dynamic stiffnesses of bays of ``lengths`` (nl,) [m], entry-major (4, 4, nl, nf).

    :func:`dynamic_stiffness` of every length in one batch, each of the 16 entries a contiguous
    (nl, nf) array (the layout of the frequency-vectorised chain solver). With the transfer
    matrix T, P = T[:2, 2:] and A = -P^-1 T[:2, :2], the nodal displacements u map to the end
    states by E0 = [[I, 0], [A, P^-1]] and Ed = T E0; the forces on the bay are
    f = [V(0), -E I w''(0), -V(d), E I w''(d)], V = E I w''' + rho I w^2 w'.
    """
    om = np.atleast_1d(np.asarray(omega))
    T = _transfer_entries(beam, om, np.asarray(lengths, dtype=float))
    r = 1.0 / (T[0][2] * T[1][3] - T[0][3] * T[1][2])
    Pi = [[T[1][3] * r, -T[0][3] * r], [-T[1][2] * r, T[0][2] * r]]
    A = [[-(Pi[i][0] * T[0][j] + Pi[i][1] * T[1][j]) for j in range(2)] for i in range(2)]
    E0 = [A[0] + Pi[0], A[1] + Pi[1]]  # rows 2 and 3 of E0 (rows 0, 1: the identity)

    def ed(i: int) -> list[np.ndarray]:  # row i of Ed = T E0
        return [T[i][j] + T[i][2] * A[0][j] + T[i][3] * A[1][j] for j in range(2)] + \
               [T[i][2] * Pi[0][j] + T[i][3] * Pi[1][j] for j in range(2)]

    rot = beam.rhoI * om**2
    EI = beam.EI
    Ed1, Ed2, Ed3 = ed(1), ed(2), ed(3)
    K = np.empty((4, 4) + r.shape, dtype=r.dtype)
    for j in range(4):
        K[0, j] = EI * E0[1][j] + (rot if j == 1 else 0.0)
        K[1, j] = -EI * E0[0][j]
        K[2, j] = -(EI * Ed3[j] + rot * Ed1[j])
        K[3, j] = EI * Ed2[j]
    return K


def dynamic_stiffnesses(beam: BeamSection, omega: np.ndarray, lengths: np.ndarray) -> np.ndarray:
    """Exact dynamic stiffnesses of bays of several ``lengths`` (nl,) [m], shape (nl, nf, 4, 4).

    :func:`dynamic_stiffness` of every length, evaluated in one batch [N/m, N, N m].
    """
    return np.moveaxis(stiffness_entries(beam, omega, lengths), (0, 1), (-2, -1))


def dynamic_stiffness(beam: BeamSection, omega: np.ndarray, length: float) -> np.ndarray:
    """Exact dynamic stiffness K_b(w) of a bay, shape (nf, 4, 4) [N/m, N, N m].

    Parameters
    ----------
    beam : BeamSection
        Rail bending properties.
    omega : array_like (nf,)
        Angular frequencies [rad/s], real or complex.
    length : float
        Bay length (sleeper spacing) d [m].

    Returns
    -------
    ndarray
        f = K_b u with u = [w_L, theta_L, w_R, theta_R] [m, rad] and f the forces and moments
        applied to the bay at its ends [N, N m] (theta = dw/dx, moments conjugate to theta).
        Singular at the clamped-clamped natural frequencies of the bay (exactly, not
        approximately).
    """
    return dynamic_stiffnesses(beam, omega, np.array([length]))[0]


def bloch_stiffness(Kb: np.ndarray, lam: np.ndarray) -> np.ndarray:
    """Bloch stiffness A(lam) = K_LL + K_RR + lam K_LR + K_RL / lam at a node, (..., 2, 2).

    For the periodic chain of bays with nodal displacements u_s = lam^s u_0 the nodal forces at
    node 0 are A(lam) u_0. ``Kb`` (nf, 4, 4) broadcasts against ``lam`` (nf, ...) by a trailing
    2 x 2 block.
    """
    lam = np.asarray(lam)[..., None, None]
    shape = lam.shape[:-2]
    Kb = Kb.reshape(Kb.shape[:1] + (1,) * (len(shape) - 1) + (4, 4))
    return (Kb[..., :2, :2] + Kb[..., 2:, 2:] + lam * Kb[..., :2, 2:]
            + Kb[..., 2:, :2] / lam)


def _sum_inv_quadratic(p: np.ndarray, kappa: np.ndarray, d: float) -> np.ndarray:
    """sum_m 1/((kappa + 2 pi m/d)^2 - p) = (d/2) sin(a d) / (a (cos(a d) - cos(kappa d))).

    a = sqrt(p); the right-hand side is even in a, so the branch does not matter (entire in p
    away from the poles cos(a d) = cos(kappa d)).
    """
    a = np.sqrt(p.astype(complex))
    ad = a * d
    small = np.abs(ad) < 1e-4
    sinc = np.where(small, d * (1.0 - ad**2 / 6.0), np.sin(ad) / np.where(small, 1.0, a))
    return 0.5 * d * sinc / (np.cos(ad) - np.cos(kappa * d))


def periodic_flexibility(beam: BeamSection, omega: np.ndarray, kappa: np.ndarray,
                         d: float) -> np.ndarray:
    """Closed-form lattice sum S(kappa, w) = sum_m 1/D(kappa + 2 pi m/d, w) [m/N * m].

    (1/d) S is the nodal receptance of the free rail under the Bloch point loads
    exp(-i kappa s d) at the nodes s d [m/N]. With D = E I (k^2 - p)(k^2 - q), p and q the roots
    of E I s^2 - rho I w^2 s - m w^2 in s = k^2, partial fractions give
    S = (F(p) - F(q)) / (E I (p - q)), F(p) = sum_m 1/(kappa_m^2 - p) in closed form
    (:func:`_sum_inv_quadratic`). The divided difference loses about log10(1/|p - q| d^2) digits
    as w -> 0 (1e-10 relative at k d = 1e-3). ``omega`` and ``kappa`` broadcast.
    """
    om = np.asarray(omega)
    kap = np.asarray(kappa)
    if not (np.iscomplexobj(om) or np.iscomplexobj(kap)):
        return _periodic_flexibility_real(beam, om, kap, d)
    p, q = _roots(beam, om**2, complex_=True)
    Fp = _sum_inv_quadratic(np.broadcast_to(p, np.broadcast(p, kap).shape), kap, d)
    Fq = _sum_inv_quadratic(np.broadcast_to(q, np.broadcast(q, kap).shape), kap, d)
    return _divided_difference(beam, Fp, Fq, p, q, kap, d)


def _roots(beam: BeamSection, w2: np.ndarray, complex_: bool) -> tuple[np.ndarray, np.ndarray]:
    """Roots p, q in s = k^2 of E I s^2 - rho I w^2 s - m w^2 (``w2`` = w^2) [1/m^2]."""
    b = beam.rhoI * w2
    c = beam.m * w2
    arg = b * b + 4.0 * beam.EI * c
    disc = np.sqrt(arg.astype(complex) if complex_ else arg)
    return (b + disc) / (2.0 * beam.EI), (b - disc) / (2.0 * beam.EI)


def _divided_difference(beam: BeamSection, Fp: np.ndarray, Fq: np.ndarray, p: np.ndarray,
                        q: np.ndarray, kap: np.ndarray, d: float) -> np.ndarray:
    """S = (F(p) - F(q)) / (E I (p - q)), its static limit where p - q vanishes [m^2/N]."""
    pq = p - q
    tiny = np.abs(pq) * d**2 < 1e-12
    # static limit (w = 0): sum_m kappa_m^-4 = -dF/dp at p = 0 by the series of F
    out = (Fp - Fq) / (beam.EI * np.where(tiny, 1.0, pq))
    if np.any(tiny):
        kd = kap * d
        stat = d**4 * (2.0 + np.cos(kd)) / (12.0 * (1.0 - np.cos(kd)) ** 2) / beam.EI
        out = np.where(tiny, stat, out)
    return out


def _periodic_flexibility_real(beam: BeamSection, om: np.ndarray, kap: np.ndarray,
                               d: float) -> np.ndarray:
    """:func:`periodic_flexibility` for real ``omega`` and ``kappa``, in real arithmetic.

    For real w the roots are p >= 0 and q <= 0: with a = sqrt(p) and s = sqrt(-q),
    F(p) = (d/2) sin(a d) / (a (cos(a d) - cos(kappa d))) and
    F(q) = (d/2) sinh(s d) / (s (cosh(s d) - cos(kappa d))), the same expressions as the
    complex ones (sin(i s d) / (i s) = sinh(s d) / s, cos(i s d) = cosh(s d)); the functions
    of w alone are evaluated on the shape of ``omega``, before it is broadcast against ``kappa``.
    """
    p, q = _roots(beam, om**2, complex_=False)
    a = np.sqrt(p)
    s = np.sqrt(-q)
    ad, sd = a * d, s * d
    small_a, small_s = ad < 1e-4, sd < 1e-4  # a, s >= 0
    if np.any(small_a) or np.any(small_s):  # the series near w = 0
        sinc_a = np.where(small_a, d * (1.0 - ad**2 / 6.0),
                          np.sin(ad) / np.where(small_a, 1.0, a))
        sinc_s = np.where(small_s, d * (1.0 + sd**2 / 6.0),
                          np.sinh(sd) / np.where(small_s, 1.0, s))
    else:
        sinc_a, sinc_s = np.sin(ad) / a, np.sinh(sd) / s
    ck = np.cos(kap * d)
    Fp = 0.5 * d * sinc_a / (np.cos(ad) - ck)
    Fq = 0.5 * d * sinc_s / (np.cosh(sd) - ck)
    return _divided_difference(beam, Fp, Fq, p, q, kap, d)
