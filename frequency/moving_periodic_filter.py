"""Per-wheel sideband transfers of the moving periodic model: the time-periodic filter.

:func:`frequency.moving_periodic.sideband_transfers` gives the response at f to the roughness at
f + m v/d common to all wheels with the coherence of eq. 2.12 (wheel k sees the leading wheel's
roughness a_k/v later). A time-domain passage starts from rest with every wheel's roughness faded
in at the same time, so over the first a_k/v the wheels do not see delayed copies of one record;
filtering each wheel's own roughness record needs the response to the roughness at one wheel
alone. This module gives it from the public operators of :mod:`frequency.moving_periodic`:

    u_X(f; m, k) = T_X^(0) H^-1(f) e_(m, k),

H the Hill matrix blockdiag_n(alpha_w(Omega_n) + diag(1/k_lin)) + A(Omega) of
:func:`frequency.moving_periodic.hill_operator` (the wheel blocks as
:func:`frequency.coupling.wheel_contact_compliance` of :func:`frequency.vehicle.wheel_receptance`,
the same :func:`frequency.moving_periodic.hill_matrix`), T_X^(0) the
row block n = 0 of the output operator, e_(m, k) the unit roughness at wheel k, sideband m. The
coherent transfers are sum_k u_X(f; m, k) exp(-i (w + m w_s) a_k / v) (:func:`coherent`).

A passage's response is then Y_X(f) = sum_{m, k} u_X(f; m, k) R_k(f + m v/d), R_k the spectrum of
wheel k's roughness record.

References
----------
.. [1] Richards, J. A. (1983). Analysis of Periodically Time-Varying Systems. Springer.
"""
from __future__ import annotations

import numpy as np

from frequency import moving_periodic as mp

__all__ = ["wheel_transfers", "coherent"]


def wheel_transfers(sy: mp.MovingSystem, f_hz: np.ndarray, nharm: int,
                    outputs: tuple[str, ...], chunk: int = 32,
                    table: mp.TransferTable | None = None) -> dict[str, np.ndarray]:
    """u_X(f; m, k): output at f under each wheel per unit roughness at wheel k, f + m v/d.

    Parameters
    ----------
    sy : MovingSystem
        The moving system (:func:`frequency.moving_periodic.moving_system`).
    f_hz : array_like (nf,)
        Output frequencies [Hz] (> 0).
    nharm : int
        Truncation N.
    outputs : tuple of str
        Quantities of :data:`frequency.moving_periodic.OUTPUTS`.
    chunk : int
        Frequencies per operator evaluation.
    table : TransferTable, optional
        Tabulated sleeper transfers (default: built when more than 16 frequencies).

    Returns
    -------
    dict
        name -> (nf, p, p, 2N+1) [unit/m]: output wheel, input wheel, sideband m = -N..N.
    """
    f = np.atleast_1d(np.asarray(f_hz, dtype=float))
    om = 2.0 * np.pi * f
    N = int(nharm)
    n = np.arange(-N, N + 1)
    p = sy.positions.size
    nh = n.size
    res: dict[str, list[np.ndarray]] = {o: [] for o in outputs}
    for w, ops, H in mp.hill_systems(sy, om, N, outputs, table=table, chunk=chunk):
        X = np.linalg.inv(H)  # columns (m, k), n-major as the rows
        for o, u in mp.hill_outputs(sy, w, ops, X, N, outputs).items():
            # (nc, p_out, nh * p_in) -> (nc, p_out, p_in, nh)
            res[o].append(np.moveaxis(u.reshape(w.size, p, nh, p), 2, 3))
    return {o: np.concatenate(v, axis=0) for o, v in res.items()}


def coherent(sy: mp.MovingSystem, f_hz: np.ndarray, u: np.ndarray,
             speed: float | None = None) -> np.ndarray:
    """Coherent transfers sum_k u(f; m, k) exp(-i (w + m w_s) a_k / c), (nf, p, 2N+1).

    ``u`` from :func:`wheel_transfers` (nf, p, p, 2N+1); c the roughness speed (default v):
    :func:`frequency.moving_periodic.sideband_transfers`' u_X(f; m).
    """
    c = sy.speed if speed is None else float(speed)
    N = (u.shape[-1] - 1) // 2
    Wm = 2.0 * np.pi * np.asarray(f_hz, dtype=float)[:, None] + np.arange(-N, N + 1) * sy.passing
    rho = np.exp(-1j * Wm[:, None, :] * sy.behind[None, :, None] / c)  # (nf, p_in, nh)
    return np.einsum("fjkm,fkm->fjm", u, rho)
