"""Moving load on the discretely supported rail: time-marching reference (issue 17).

An independent solution written for this test (not the Exudyn model): Hermite-cubic Rayleigh-beam
finite elements of a long hinged rail on pad / rigid sleeper mass / ballast at every sleeper,
Newmark average-acceleration time stepping (sparse LU factorised once), the load distributed to
the element nodes by the shape functions at its current position. The rail deflection under the
load is fitted over an integer number of bays in the steady state by least squares with the lines
W + 2 pi n v/d; amplitudes and phases are compared with :func:`frequency.periodic.harmonics`.
"""
from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from frequency import periodic as per

from test_periodic_reference import _track


def _hermite(xi: float, h: float) -> np.ndarray:
    """Cubic Hermite shape functions at xi in [0, 1] for dofs [w1, theta1, w2, theta2]."""
    return np.array([1 - 3 * xi**2 + 2 * xi**3, h * (xi - 2 * xi**2 + xi**3),
                     3 * xi**2 - 2 * xi**3, h * (-xi**2 + xi**3)])


def _time_march(track, speed: float, Omega: float, bays: int = 60, per_bay: int = 6,
                start_bay: int = 10, window: tuple[int, int] = (24, 40),
                steps_per_bay: int = 150) -> tuple[np.ndarray, np.ndarray]:
    """Rail deflection under the unit load P cos(W t) moving at ``speed``; returns t, w."""
    rail = track.rail
    EI = rail.youngs_modulus * rail.second_moment
    m = rail.mass_per_length
    rhoI = rail.density * rail.second_moment if rail.beam == "rayleigh" else 0.0
    d = track.sleeper.spacing
    kp, cp = track.railpad.per_seat(d)
    kb, cb = track.ballast.per_seat(d)
    ms = track.sleeper.rigid_mass
    ne = bays * per_bay
    h = d / per_bay
    nr = 2 * (ne + 1)
    ns = bays + 1
    n = nr + ns
    a, b = h, h * h
    ke = EI / h**3 * np.array([[12, 6 * a, -12, 6 * a], [6 * a, 4 * b, -6 * a, 2 * b],
                               [-12, -6 * a, 12, -6 * a], [6 * a, 2 * b, -6 * a, 4 * b]])
    me = m * h / 420.0 * np.array([[156, 22 * a, 54, -13 * a], [22 * a, 4 * b, 13 * a, -3 * b],
                                   [54, 13 * a, 156, -22 * a], [-13 * a, -3 * b, -22 * a, 4 * b]])
    me += rhoI / (30.0 * h) * np.array([[36, 3 * a, -36, 3 * a], [3 * a, 4 * b, -3 * a, -b],
                                        [-36, -3 * a, 36, -3 * a], [3 * a, -b, -3 * a, 4 * b]])
    rows, cols, kv, mv = [], [], [], []
    for e in range(ne):
        dofs = np.arange(2 * e, 2 * e + 4)
        rows.append(np.repeat(dofs, 4))
        cols.append(np.tile(dofs, 4))
        kv.append(ke.ravel())
        mv.append(me.ravel())
    r = np.concatenate(rows)
    c = np.concatenate(cols)
    K = sp.coo_matrix((np.concatenate(kv), (r, c)), shape=(n, n)).tolil()
    M = sp.coo_matrix((np.concatenate(mv), (r, c)), shape=(n, n)).tolil()
    C = sp.lil_matrix((n, n))
    for s in range(ns):
        i, j = 2 * s * per_bay, nr + s  # rail node over sleeper s, sleeper dof
        for mat, val in ((K, kp), (C, cp)):
            mat[i, i] += val
            mat[j, j] += val
            mat[i, j] -= val
            mat[j, i] -= val
        K[j, j] += kb
        C[j, j] += cb
        M[j, j] += ms
    free = np.setdiff1d(np.arange(n), [0, nr - 2])  # hinged ends: w = 0
    K, M, C = (X.tocsc()[free][:, free] for X in (K, M, C))
    dt = d / speed / steps_per_bay
    beta, gamma = 0.25, 0.5
    A = (K + gamma / (beta * dt) * C + 1.0 / (beta * dt**2) * M).tocsc()
    lu = spla.splu(A)
    pos = np.full(n, -1)
    pos[free] = np.arange(free.size)

    def load(t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        x = (start_bay * d) + speed * t
        e = min(int(x // h), ne - 1)
        N = _hermite(x / h - e, h)
        idx = pos[2 * e:2 * e + 4]
        f = np.zeros(free.size)
        ok = idx >= 0
        f[idx[ok]] = N[ok] * np.cos(Omega * t)
        return f, idx, N

    t_end = (window[1] - start_bay) * d / speed
    nt = int(round(t_end / dt))
    f0, _, _ = load(0.0)
    u = spla.spsolve(K, f0) if Omega == 0.0 else np.zeros(free.size)
    v = np.zeros(free.size)
    acc = spla.spsolve(M.tocsc(), f0 - K @ u)
    t0_rec = (window[0] - start_bay) * d / speed
    ts, ws = [], []
    c1, c2, c3 = 1.0 / (beta * dt**2), 1.0 / (beta * dt), 1.0 / (2 * beta) - 1.0
    d1, d2, d3 = gamma / (beta * dt), gamma / beta - 1.0, dt * (gamma / (2 * beta) - 1.0)
    for k in range(1, nt + 1):
        t = k * dt
        f, idx, N = load(t)
        rhs = f + M @ (c1 * u + c2 * v + c3 * acc) + C @ (d1 * u + d2 * v + d3 * acc)
        un = lu.solve(rhs)
        an = c1 * (un - u) - c2 * v - c3 * acc
        v = v + dt * ((1 - gamma) * acc + gamma * an)
        u, acc = un, an
        if t >= t0_rec - 1e-12:
            ue = np.where(idx >= 0, u[np.maximum(idx, 0)], 0.0)
            ts.append(t)
            ws.append(float(N @ ue))
    return np.array(ts), np.array(ws)


def _fit_lines(t: np.ndarray, w: np.ndarray, Omega: float, ws: float, nharm: int) -> np.ndarray:
    """Least-squares alpha_n of w = Re(e^{i W t} sum_n alpha_n e^{i n ws t}), n = -N..N."""
    n = np.arange(-nharm, nharm + 1)
    om = Omega + n * ws
    if Omega == 0.0:  # real response: alpha_{-n} = conj(alpha_n); fit n >= 0
        pos = n[n >= 0]
        B = np.hstack([np.cos(np.outer(t, pos * ws)), -np.sin(np.outer(t, pos[1:] * ws))])
        coef = np.linalg.lstsq(B, w, rcond=None)[0]
        al = coef[:pos.size].astype(complex)
        al[1:] = 0.5 * (al[1:] + 1j * coef[pos.size:])
        return np.concatenate([np.conj(al[:0:-1]), al])
    B = np.hstack([np.cos(np.outer(t, om)), -np.sin(np.outer(t, om))])
    coef = np.linalg.lstsq(B, w, rcond=None)[0]
    return coef[:n.size] + 1j * coef[n.size:]


def _compare(speed: float, Omega: float, nharm: int, **kw: float) -> tuple[np.ndarray, np.ndarray]:
    tr = _track()
    t, w = _time_march(tr, speed, Omega, **kw)
    ws = 2 * np.pi * speed / tr.sleeper.spacing
    fit = _fit_lines(t, w, Omega, ws, nharm)
    h = per.harmonics(per.periodic_track(tr), np.array([Omega]), speed, nharm).outputs["v1"][0]
    return fit, h


def test_moving_constant_load_time_marching() -> None:
    """Omega = 0, v = 20 m/s: static mean and the sleeper-passing lines n = 1, 2."""
    fit, h = _compare(20.0, 0.0, 3)
    assert abs(fit[3] / h[3] - 1) < 2e-4  # mean deflection (measured 4e-5)
    for n in (1, 2):  # amplitude and phase of the sleeper-passing lines (measured 2e-6, 1e-5)
        assert abs(fit[3 + n] / h[3 + n] - 1) < 1e-3, (n, fit[3 + n], h[3 + n])
    assert abs(h[4]) > 3e-3 * abs(h[3])  # the lines exist (the test can fail)


def test_moving_harmonic_load_time_marching() -> None:
    """Omega = 2 pi 47 Hz, v = 20 m/s: the carrier and the sidebands n = -1, +1."""
    fit, h = _compare(20.0, 2 * np.pi * 47.0, 2)
    assert abs(fit[2] / h[2] - 1) < 1e-3  # measured 1.0e-4
    for n in (-1, 1):  # measured 6e-5, 5e-5; the sidebands are 0.3 % of the carrier
        assert abs(fit[2 + n] / h[2 + n] - 1) < 2e-3, (n, fit[2 + n], h[2 + n])
    assert abs(h[3]) > 2e-3 * abs(h[2])


@pytest.mark.slow
def test_moving_harmonic_load_time_marching_fast_high_frequency() -> None:
    """Omega = 2 pi 230 Hz (above the track resonance), v = 50 m/s, finer steps, 90 bays."""
    fit, h = _compare(50.0, 2 * np.pi * 230.0, 2, bays=90, start_bay=15, window=(40, 70),
                      steps_per_bay=200, per_bay=8)
    assert abs(fit[2] / h[2] - 1) < 3e-3  # measured 6e-4
    for n in (-2, -1, 1, 2):  # measured 2.6e-3, 5e-4, 1.0e-3, 3.4e-3
        assert abs(fit[2 + n] / h[2 + n] - 1) < 1e-2, (n, fit[2 + n], h[2 + n])
