"""Rail: hinged Rayleigh (or Euler) beam of length 2L by the Ritz method (section 2.1.2).

The rail occupies -L <= x <= L, hinged at both ends (w = w'' = 0). Ritz basis: all sine modes
phi_n(x) = sin(k_n (x + L)), k_n = n pi / (2L), n = 1..N (the paper keeps only the odd ones,
which represent a load at x = 0 only; loads off the centre need them all). Equation of motion,
consistent form of eq. 2.3 with exp(+i w t):

    E1 I1 w'''' + I1 rho1 w^2 w'' - mu1 w^2 w + k_f(w) w = sum_j Q_j delta(x - x_j)

(the paper prints ``- I1 rho1 w^2 W1''``: rotary inertia lowers the dynamic stiffness, its sign is a
slip), where for a **continuous support** k_f is the foundation per metre of rail

    k_f = k1* / (1 + k1* d W2),   k1* = k1 + i w b1 per metre of rail,

k1*, b1 the railpad per metre of rail in series with the sleeper receptance W2 per rail-seat force
and d the sleeper spacing (the paper's printed ``W2^-1``, the missing d and b1 written outside the
series are slips). For continuous support the sine modes decouple and the receptance is a modal
sum. For a **discrete support** the sleepers are point impedances
K_s = k* / (1 + k* W2) (k* = k + i w b per rail seat) at x_s; the Ritz solution with N modes is
obtained exactly and cheaply by the Woodbury identity (receptance coupling of the free beam with
the supports), with no loop over frequencies.

Both use a static correction of the truncated modes (residual flexibility): the modal sums are
written as the exact static Green's function of the hinged beam (closed form) plus the modal sum of
the difference between dynamic and static modal receptances, which decays like k_n^-6 (deflection)
and k_n^-4 (moment) instead of k_n^-4 and k_n^-2. The rail bending moment under a load, which
converges slowly in plain Ritz, is thus converged with a modest N.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from frequency import bay as _bay
from frequency import coupling as _coupling

if TYPE_CHECKING:
    from frequency.scenario import Rail

if TYPE_CHECKING:
    from frequency.scenario import Rail

__all__ = [
    "RailFRF", "rail_continuous", "rail_continuous_field", "rail_discrete", "bending_wavenumber",
    "sleeper_positions",
]


@dataclass(frozen=True)
class RailFRF:
    """Rail responses at the wheel positions per unit contact force at each wheel.

    Attributes
    ----------
    receptance : ndarray (nf, p, p)
        Rail deflection at wheel i per unit force at wheel j [m/N].
    moment : ndarray (nf, p, p)
        Rail bending moment at wheel i per unit force at wheel j [N m/N] (sagging positive).
    seat_force : ndarray (nf, p, p)
        Railpad force (per rail seat) under wheel i per unit force at wheel j [N/N].
    modes : int
        Number N of sine modes.
    support_forces : ndarray (nf, ns, p) or None
        Discrete support only: railpad force at every sleeper per unit force at wheel j [N/N]
        (the sleepers at ``support_positions``); None for a continuous support.
    support_positions : ndarray (ns,) or None
        Sleeper positions on the beam of ``support_forces`` [m].
    """

    receptance: np.ndarray
    moment: np.ndarray
    seat_force: np.ndarray
    modes: int
    support_forces: np.ndarray | None = None
    support_positions: np.ndarray | None = None

    def respond(self, h: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Deflection, railpad force and moment at the wheels under the contact forces ``h``.

        ``h`` (nf, p) [N]; returns (v1, Q1, M1), each (nf, p) [m, N, N m]: the FRF matrices
        applied to ``h`` (the exact discrete track solves its chain for ``h`` instead:
        :meth:`frequency.discrete_track.ChainOperator.respond`).
        """
        return (_coupling.apply_frf(self.receptance, h), _coupling.apply_frf(self.seat_force, h),
                _coupling.apply_frf(self.moment, h))


def bending_wavenumber(rail: Rail, omega: float) -> float:
    """Free bending wavenumber (mu1 w^2 / E1 I1)^(1/4) of the rail [rad/m]."""
    return float(_bay.free_wavenumber(rail.youngs_modulus * rail.second_moment,
                                      rail.mass_per_length, omega))


def _rotary(rail: Rail) -> float:
    return rail.density * rail.second_moment if rail.beam == "rayleigh" else 0.0


def _static_greens(xa: np.ndarray, xb: np.ndarray, L: float,
                   EI: float) -> tuple[np.ndarray, np.ndarray]:
    """Static Green's functions of the hinged beam on [-L, L].

    Returns deflection G4 [m/N] and moment G2 [N m/N] at xa (rows) due to a unit load at xb.
    """
    ell = 2.0 * L
    a = (np.asarray(xa) + L)[:, None]
    b = (np.asarray(xb) + L)[None, :]
    lo, hi = np.minimum(a, b), np.maximum(a, b)
    g4 = lo * (ell - hi) * (ell**2 - lo**2 - (ell - hi) ** 2) / (6.0 * EI * ell)
    g2 = lo * (ell - hi) / ell
    return g4, g2


def _modes(L: float, N: int, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    k = np.arange(1, N + 1) * np.pi / (2.0 * L)
    return k, np.sin(np.outer(np.asarray(x) + L, k))  # (npts, N)


def _modal_sum(dh: np.ndarray, Pa: np.ndarray, Pb: np.ndarray) -> np.ndarray:
    """sum_n Pa[a, n] dh[f, n] Pb[b, n] as one (real) matrix product, shape (nf, na, nb)."""
    outer = (Pa[:, None, :] * Pb[None, :, :]).reshape(-1, Pa.shape[1]).T  # (N, na*nb)
    if np.iscomplexobj(dh):
        res = (dh.real @ outer) + 1j * (dh.imag @ outer)
    else:
        res = dh @ outer
    return res.reshape(dh.shape[0], Pa.shape[0], Pb.shape[0])


def _corrected_sums(h: np.ndarray, k: np.ndarray, EI: float, Pa: np.ndarray, Pb: np.ndarray,
                    L: float, g4: np.ndarray,
                    g2: np.ndarray | None) -> tuple[np.ndarray, np.ndarray | None]:
    """Deflection and moment receptances from modal receptances h (nf, N) with static correction.

    h_n = 1 / D_n is the modal receptance (mode normalised with int phi^2 = L); the static modal
    receptance is 1 / (EI k_n^4). ``g2 = None`` skips the moment (returned as None).
    """
    dh = (h - 1.0 / (EI * k**4)) / L  # (nf, N)
    W = g4[None] + _modal_sum(dh, Pa, Pb)
    M = None if g2 is None else g2[None] + EI * _modal_sum(dh * k**2, Pa, Pb)
    return W, M


def _supported_modal_stiffness(rail: Rail, k: np.ndarray, omega: np.ndarray,
                               k_found: np.ndarray) -> np.ndarray:
    """Modal dynamic stiffness E I k^4 - rho I w^2 k^2 - mu w^2 + k_f of the supported rail."""
    EI = rail.youngs_modulus * rail.second_moment
    w2 = np.asarray(omega)[:, None] ** 2
    return EI * k**4 - _rotary(rail) * w2 * k**2 - rail.mass_per_length * w2 + k_found[:, None]


def rail_continuous(rail: Rail, L: float, N: int, x: np.ndarray, omega: np.ndarray,
                    k_found: np.ndarray, seat_per_length: np.ndarray) -> RailFRF:
    """Rail on a continuous support: modal sums with static correction.

    Parameters
    ----------
    rail : Rail
        Scenario rail section.
    L : float
        Half length [m].
    N : int
        Number of sine modes.
    x : ndarray (p,)
        Wheel positions on the beam [m].
    omega : ndarray (nf,)
        Angular frequencies [rad/s].
    k_found : ndarray (nf,)
        Complex foundation stiffness per metre of rail k_f(w) [N/m^2].
    seat_per_length : ndarray (nf,)
        Railpad force per rail seat per unit rail deflection, d * k_f [N/m].
    """
    EI = rail.youngs_modulus * rail.second_moment
    k, P = _modes(L, N, x)
    D = _supported_modal_stiffness(rail, k, omega, k_found)
    g4, g2 = _static_greens(x, x, L, EI)
    W, M = _corrected_sums(1.0 / D, k, EI, P, P, L, g4, g2)
    assert M is not None  # g2 given
    return RailFRF(W, M, seat_per_length[:, None, None] * W, N)


def rail_continuous_field(rail: Rail, L: float, N: int, x_field: np.ndarray, x_load: np.ndarray,
                          omega: np.ndarray, k_found: np.ndarray) -> np.ndarray:
    """Deflection line of the rail on a continuous support: W(x_field) per unit force at x_load.

    The same modal sum with static correction as :func:`rail_continuous` (which is the special
    case ``x_field = x_load``), evaluated between two different sets of points.

    Parameters
    ----------
    rail : Rail
        Scenario rail section.
    L : float
        Half length [m].
    N : int
        Number of sine modes.
    x_field : ndarray (na,)
        Points where the deflection is wanted [m].
    x_load : ndarray (nb,)
        Load (wheel) positions [m].
    omega : ndarray (nf,)
        Angular frequencies [rad/s].
    k_found : ndarray (nf,)
        Complex foundation stiffness per metre of rail k_f(w) [N/m^2].

    Returns
    -------
    ndarray (nf, na, nb), complex
        Receptance [m/N]; ``k_found * W`` is the foundation force per metre of rail [N/m per N].
    """
    EI = rail.youngs_modulus * rail.second_moment
    xa = np.asarray(x_field, dtype=float)
    xb = np.asarray(x_load, dtype=float)
    k, Pa = _modes(L, N, xa)
    _, Pb = _modes(L, N, xb)
    D = _supported_modal_stiffness(rail, k, omega, k_found)
    g4, _ = _static_greens(xa, xb, L, EI)
    W, _ = _corrected_sums(1.0 / D, k, EI, Pa, Pb, L, g4, None)
    return W


def sleeper_positions(L: float, spacing: float, x_first_wheel: float, offset: float) -> np.ndarray:
    """Sleeper positions on [-L, L] [m]: one ``offset`` [m] behind the first wheel, every d."""
    x0 = x_first_wheel - offset
    j = np.arange(np.ceil((-L - x0) / spacing), np.floor((L - x0) / spacing) + 1)
    xs = x0 + j * spacing
    return xs[(xs > -L + 1e-9) & (xs < L - 1e-9)]


def rail_discrete(rail: Rail, L: float, N: int, x: np.ndarray, omega: np.ndarray,
                  K_support: np.ndarray, xs: np.ndarray) -> RailFRF:
    """Rail on discrete supports (point impedances at the sleepers), Ritz by Woodbury identity.

    Parameters
    ----------
    rail, L, N, x, omega
        As in :func:`rail_continuous`.
    K_support : ndarray (nf,)
        Complex support impedance per rail seat, pad in series with the sleeper [N/m].
    xs : ndarray (ns,)
        Sleeper positions [m].

    Notes
    -----
    With free-beam modal receptances h_n = 1/(E I k_n^4 - rho I w^2 k_n^2 - mu w^2) (real),
    W0 = G4 + Phi diag(h - h_static) Phi^T / L; the supported beam is
    W = W0_xx - W0_xs C^-1 W0_sx with C = diag(1/K_s) + W0_ss, and the railpad forces at the
    sleepers per unit load are F_s = C^-1 W0_sx. The railpad force "under" a wheel between two
    sleepers is interpolated linearly between them (as for the moving load in the time domain).
    """
    omega = np.asarray(omega, dtype=float)
    # frequency blocks bound the memory of the (nf, ns, ns) system to ~32 MB
    block = max(1, int(2**21 // max(xs.size**2, 1)))
    if omega.size > block:
        parts = [rail_discrete(rail, L, N, x, omega[i:i + block], K_support[i:i + block], xs)
                 for i in range(0, omega.size, block)]
        r, m, sf, fs = (np.concatenate([getattr(p, a) for p in parts])
                        for a in ("receptance", "moment", "seat_force", "support_forces"))
        return RailFRF(r, m, sf, N, fs, xs)
    EI = rail.youngs_modulus * rail.second_moment
    k, Px = _modes(L, N, x)
    _, Ps = _modes(L, N, xs)
    w2 = omega[:, None] ** 2
    D0 = EI * k**4 - _rotary(rail) * w2 * k**2 - rail.mass_per_length * w2
    # a frequency (almost) on an undamped free-beam mode makes h_n huge and the Woodbury
    # difference loses precision; there D_n gets a loss factor of 1e-9 (|h_n| <= 1e9 h_static),
    # which changes the supported-beam result by < 1e-7 and keeps it accurate
    stat = EI * k**4
    near = np.abs(D0) < _NEAR_MODE * stat
    h = 1.0 / (D0 + 1j * _NEAR_MODE * stat * near) if near.any() else 1.0 / D0
    g4xx, g2xx = _static_greens(x, x, L, EI)
    g4sx, _ = _static_greens(xs, x, L, EI)
    g4ss, _ = _static_greens(xs, xs, L, EI)
    _, g2xs = _static_greens(x, xs, L, EI)
    dh = (h - 1.0 / (EI * k**4)) / L  # real (nf, N)
    Wxx, Mxx = _corrected_sums(h, k, EI, Px, Px, L, g4xx, g2xx)
    assert Mxx is not None  # g2 given
    Wsx = g4sx[None] + _modal_sum(dh, Ps, Px)
    Wxs = np.swapaxes(Wsx, 1, 2)
    Mxs = g2xs[None] + EI * _modal_sum(dh * k**2, Px, Ps)
    C = (g4ss[None] + _modal_sum(dh, Ps, Ps)).astype(complex)
    idx = np.arange(xs.size)
    C[:, idx, idx] += (1.0 / K_support)[:, None]
    F = np.linalg.solve(C, Wsx.astype(complex))  # (nf, ns, p): pad forces per unit load
    W = Wxx - Wxs @ F
    M = Mxx - Mxs @ F
    seat = np.matmul(interp_matrix(x, xs), F)  # (p, ns) @ (nf, ns, p): einsum is ~10x slower
    return RailFRF(W, M, seat, N, F, xs)


_NEAR_MODE = 1e-9


def interp_matrix(x: np.ndarray, xs: np.ndarray) -> np.ndarray:
    """Linear interpolation weights (p, ns) from sleeper values to the positions x."""
    out = np.zeros((x.size, xs.size))
    for i, xi in enumerate(x):  # p wheels, not a frequency loop
        j = int(np.clip(np.searchsorted(xs, xi) - 1, 0, xs.size - 2))
        t = (xi - xs[j]) / (xs[j + 1] - xs[j])
        t = min(max(t, 0.0), 1.0)
        out[i, j] += 1.0 - t
        out[i, j + 1] += t
    return out
