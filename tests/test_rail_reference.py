"""Reference tests of :mod:`frequency.rail` against solutions derived here, independently.

References used (all written in this file, none calls the Ritz code):

* infinite Euler / Rayleigh beam on a continuous complex foundation, closed form by residues
  (checked against direct quadrature of the wavenumber integral);
* Hetenyi's static beam on elastic foundation, w(0) = F beta / (2 k), M(0) = F / (4 beta);
* an exact dynamic solution of the hinged Rayleigh beam on point spring-dampers (piecewise
  exponential/trigonometric solution, continuity and jump conditions at every node);
* plain Ritz with the paper's 16 odd modes and no static correction (eq. 2.3 as printed).

Conventions (docs/conventions.md): w downward, exp(+i w t), so that EI w'''' + rho I w^2 w'' -
mu w^2 w + k_f w = F delta(x - x0) and receptances of passive systems have Im <= 0.
"""
from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest
import scipy.integrate

from frequency import load_scenario
from frequency import model as fmodel
from frequency import rail as frail

# R65 rail (Table 2.1)
E1, I1, MU1, RHO1 = 2.1e11, 3.6e-5, 65.0, 7850.0
EI = E1 * I1


def _rail(beam: str = "rayleigh"):
    return SimpleNamespace(youngs_modulus=E1, second_moment=I1, mass_per_length=MU1,
                           density=RHO1, beam=beam)


def _rhoI(beam: str) -> float:
    return RHO1 * I1 if beam == "rayleigh" else 0.0


# ----------------------------------------------------------------- infinite beam, closed form
def _roots(omega: float, kf: complex, beam: str):
    """r1, r2 (Im r > 0): q^2 roots of EI p^2 - rhoI w^2 p + (kf - mu w^2) = 0."""
    s = kf - MU1 * omega**2
    p = np.roots([EI, -_rhoI(beam) * omega**2, s]).astype(complex)
    r = np.sqrt(p)
    r = np.where(r.imag < 0, -r, r)
    return p, r


def infinite_receptance(x, omega: float, kf: complex, beam: str = "euler"):
    """W(x) of the infinite beam on foundation kf [N/m^2] for a unit load at 0 [m/N]."""
    p, r = _roots(omega, kf, beam)
    ax = np.abs(np.asarray(x, dtype=float))
    return (1j * np.exp(1j * r[0] * ax) / (2 * r[0])
            - 1j * np.exp(1j * r[1] * ax) / (2 * r[1])) / (EI * (p[0] - p[1]))


def infinite_moment0(omega: float, kf: complex, beam: str = "euler"):
    """Bending moment -EI w''(0) under the unit load: i / (2 (r1 + r2)) [N m/N]."""
    _, r = _roots(omega, kf, beam)
    return 1j / (2.0 * (r[0] + r[1]))


def _quad_receptance(x: float, omega: float, kf: complex, beam: str) -> complex:
    """(1/pi) int_0^inf cos(q x) / (EI q^4 - rhoI w^2 q^2 + kf - mu w^2) dq by quadrature."""
    def g(q):
        return 1.0 / (EI * q**4 - _rhoI(beam) * omega**2 * q**2 + kf - MU1 * omega**2)

    out = 0.0 + 0.0j
    edges = [0.0, 1.0, 2.0, 3.0, 4.0, 6.0, 10.0, 20.0, 60.0, 400.0]
    for part in (np.real, np.imag):
        v = 0.0
        for a, b in zip(edges, edges[1:]):
            if x == 0.0:
                v += scipy.integrate.quad(lambda q: part(g(q)), a, b, limit=400,
                                          epsabs=0, epsrel=1e-12)[0]
            else:
                v += scipy.integrate.quad(lambda q: part(g(q)), a, b, weight="cos", wvar=x,
                                          limit=400, epsabs=0, epsrel=1e-12)[0]
        # tail beyond q = 400 rad/m: |g| < 1 / (EI q^4), integral < 1e-10 of the total
        out += v if part is np.real else 1j * v
    return out / np.pi


@pytest.mark.parametrize("beam", ["euler", "rayleigh"])
@pytest.mark.parametrize("f_hz,x", [(0.0, 0.0), (80.0, 0.0), (300.0, 0.0), (300.0, 1.3),
                                    (700.0, 0.8)])
def test_closed_form_matches_wavenumber_quadrature(beam, f_hz, x):
    """The residue closed form equals the wavenumber integral by quadrature (1e-6)."""
    w = 2 * np.pi * f_hz
    kf = 1.0e8 + 1j * w * 6.0e4 + 2.0e7j
    ref = _quad_receptance(x, w, kf, beam)
    got = infinite_receptance(x, w, kf, beam)
    assert abs(got - ref) <= 1e-6 * abs(ref)


def test_static_beam_on_elastic_foundation():
    """At omega = 0: Hetenyi's w(0) = F beta/(2k), M(0) = F/(4 beta), w(x) shape."""
    k = 1.0e8
    beta = (k / (4 * EI)) ** 0.25
    x = np.array([0.0, 0.3, 0.9, 1.7, 2.6, -1.1])
    ref_w = beta / (2 * k) * np.exp(-beta * np.abs(x)) * (np.cos(beta * x)
                                                          + np.sin(beta * np.abs(x)))
    # infinite-beam closed form reproduces Hetenyi
    assert np.allclose(infinite_receptance(x, 0.0, k), ref_w, rtol=1e-10, atol=0)
    assert abs(infinite_moment0(0.0, k) - 1 / (4 * beta)) < 1e-10 / beta
    # the Ritz rail, hinged at +-12 m, 400 modes, at omega = 0 (decay length 1/beta ~ 0.74 m)
    om = np.zeros(1)
    kf = np.full(1, k, dtype=complex)
    for beam in ("euler", "rayleigh"):
        r = frail.rail_continuous(_rail(beam), 12.0, 400, x, om, kf, 0.6 * kf)
        W = r.receptance[0]
        assert np.allclose(W[0], ref_w, rtol=1e-6, atol=1e-6 * ref_w[0])
        assert abs(r.moment[0, 0, 0] - 1 / (4 * beta)) < 1e-5 / (4 * beta)
        # every point as load point: translation invariance of the (effectively) infinite beam
        assert np.allclose(np.diag(W), ref_w[0], rtol=1e-6)
        # railpad force per seat = d * k_f * w
        assert np.allclose(r.seat_force[0], 0.6 * k * W, rtol=1e-12)


def test_static_discrete_tends_to_hetenyi():
    """At omega = 0 on discrete supports K = k d, load mid-bay: -> Hetenyi as d -> 0.

    Measured w(0) / (F beta / 2k) - 1 = 7.4e-3, 4.0e-4, 4.6e-6 and M(0) 4 beta / F - 1 =
    6.3e-2, 1.4e-2, 1.5e-3 for d = 0.6, 0.3, 0.1 m.
    """
    k = 1.0e8
    beta = (k / (4 * EI)) ** 0.25
    ew, em = [], []
    for d in (0.6, 0.3, 0.1):
        xs = frail.sleeper_positions(12.0, d, 0.0, d / 2)
        r = frail.rail_discrete(_rail("euler"), 12.0, 600, np.zeros(1), np.zeros(1),
                                np.full(1, k * d, dtype=complex), xs)
        ew.append(abs(r.receptance[0, 0, 0] / (beta / (2 * k)) - 1))
        em.append(abs(r.moment[0, 0, 0] * 4 * beta - 1))
    assert ew[0] > ew[1] > ew[2] and em[0] > em[1] > em[2]
    assert ew[2] < 1e-4 and em[2] < 3e-3 and ew[0] < 0.02


# damped foundation: viscous (railpad-like) plus hysteretic part
def _kf(w):
    return 1.0e8 * (1 + 0.1j) + 1j * w * 5.0e4


FREQS = np.array([0.0, 30.0, 120.0, 250.0, 400.0, 500.0])
XPTS = np.array([-0.7, 0.4, 2.1])  # off-centre load / receiver points


def _continuous_error(beam: str, L: float, N: int) -> tuple[float, float]:
    """Max relative errors (receptance matrix, moment under load) of the Ritz rail vs infinite."""
    om = 2 * np.pi * FREQS
    kf = _kf(om)
    r = frail.rail_continuous(_rail(beam), L, N, XPTS, om, kf, 0.6 * kf)
    ew = em = 0.0
    for i, w in enumerate(om):
        ref = infinite_receptance(XPTS[:, None] - XPTS[None, :], w, kf[i], beam)
        ew = max(ew, np.max(np.abs(r.receptance[i] - ref)) / np.abs(ref[0, 0]))
        m0 = infinite_moment0(w, kf[i], beam)
        em = max(em, np.max(np.abs(np.diag(r.moment[i]) - m0)) / abs(m0))
    return ew, em


@pytest.mark.parametrize("beam", ["euler", "rayleigh"])
def test_continuous_converges_to_infinite_beam(beam):
    """Error vs the infinite beam falls as L and N grow (end reflections decay with L).

    Measured max error over 0-500 Hz and the three points (relative to |W(0)|), Euler and
    Rayleigh alike: L = 3, 6, 12, 18, 24 m -> 0.51, 0.15, 0.011, 7.5e-4, 5.5e-5; the error is
    largest at 500 Hz (least decay of the propagating wave); the moment under the load alike.
    """
    errs = []
    for L in (3.0, 6.0, 12.0, 18.0, 24.0):
        N = int(np.ceil(2 * L / np.pi * 40.0))  # modes up to k = 40 rad/m (~13 x k_bending)
        errs.append(_continuous_error(beam, L, N))
    ew = [e[0] for e in errs]
    em = [e[1] for e in errs]
    assert all(a > b for a, b in zip(ew, ew[1:])), ew
    assert all(a > b for a, b in zip(em, em[1:])), em
    assert ew[2] < 0.015 and ew[3] < 1e-3 and ew[4] < 1e-4, ew
    assert em[2] < 0.015 and em[3] < 1e-3 and em[4] < 1e-4, em
    # too few modes is visibly wrong: modes only up to ~1.2 x the bending wavenumber at 500 Hz
    bad = _continuous_error(beam, 24.0, int(2 * 24.0 / np.pi * 3.6))
    assert bad[0] > 1e-2


def test_rayleigh_differs_from_euler():
    """The rotary inertia matters at high frequency; the Ritz code follows the closed form."""
    w = 2 * np.pi * 500.0
    kf = _kf(w)
    a = infinite_receptance(0.0, w, kf, "euler")
    b = infinite_receptance(0.0, w, kf, "rayleigh")
    assert abs(a - b) / abs(a) > 2e-3
    r = frail.rail_continuous(_rail("rayleigh"), 24.0, 800, np.zeros(1), np.array([w]),
                              np.array([kf]), np.array([kf]))
    assert abs(r.receptance[0, 0, 0] - b) < 0.1 * abs(a - b)


# ----------------------------------------------------------------- discrete support, exact
def exact_discrete(beam: str, L: float, xs: np.ndarray, Ks: complex, xw: np.ndarray,
                   omega: float):
    """Exact hinged Rayleigh beam on [-L, L] on point spring-dampers Ks at xs, loads at xw.

    Piecewise solution of EI w'''' + rhoI w^2 w'' - mu w^2 w = 0 between nodes (bounded local
    basis e^{-a s}, e^{-a (h-s)}, cos b s, sin b s), w, w', w'' continuous and
    EI [w'''] = F - Ks w at every node, w = w'' = 0 at the ends.

    Returns W (p, p) deflections, M (p, p) moments -EI w'' at xw, Fs (ns, p) spring forces.
    """
    rhoI = _rhoI(beam)
    A2 = rhoI * omega**2
    disc = np.sqrt(A2**2 + 4 * EI * MU1 * omega**2)
    a = np.sqrt((-A2 + disc) / (2 * EI))
    b = np.sqrt((A2 + disc) / (2 * EI))
    nodes = np.unique(np.round(np.concatenate([[-L, L], xs, xw]), 12))
    ne = nodes.size - 1
    h = np.diff(nodes)

    def D(s, he):  # rows: derivative order 0..3; columns: the 4 basis functions
        e1, e2 = np.exp(-a * s), np.exp(-a * (he - s))
        c, sn = np.cos(b * s), np.sin(b * s)
        return np.array([
            [e1, e2, c, sn],
            [-a * e1, a * e2, -b * sn, b * c],
            [a**2 * e1, a**2 * e2, -b**2 * c, -b**2 * sn],
            [-a**3 * e1, a**3 * e2, b**3 * sn, -b**3 * c],
        ])

    n = 4 * ne
    A = np.zeros((n, n), dtype=complex)
    rhs = np.zeros((n, xw.size), dtype=complex)
    row = 0
    d0 = D(0.0, h[0])
    A[row, 0:4] = d0[0]; A[row + 1, 0:4] = d0[2]; row += 2  # noqa: E702
    dl = D(h[-1], h[-1])
    A[row, n - 4:] = dl[0]; A[row + 1, n - 4:] = dl[2]; row += 2  # noqa: E702
    is_sleeper = np.isin(np.round(nodes, 12), np.round(xs, 12))
    wheel_index = {round(float(v), 12): j for j, v in enumerate(xw)}
    for k in range(1, ne):
        L_ = D(h[k - 1], h[k - 1])
        R_ = D(0.0, h[k])
        cl, cr = slice(4 * (k - 1), 4 * k), slice(4 * k, 4 * k + 4)
        for order in range(3):
            A[row, cl] = L_[order]
            A[row, cr] = -R_[order]
            row += 1
        A[row, cr] = EI * R_[3]
        A[row, cl] = -EI * L_[3]
        if is_sleeper[k]:
            A[row, cl] += Ks * L_[0]
        j = wheel_index.get(round(float(nodes[k]), 12))
        if j is not None:
            rhs[row, j] = 1.0
        row += 1
    c = np.linalg.solve(A, rhs)

    def at(xq, order):
        k = int(np.clip(np.searchsorted(nodes, xq, side="right") - 1, 0, ne - 1))
        return D(xq - nodes[k], h[k])[order] @ c[4 * k:4 * k + 4]

    W = np.array([at(xi, 0) for xi in xw])
    M = np.array([-EI * at(xi, 2) for xi in xw])
    Fs = np.array([Ks * at(si, 0) for si in xs])
    return W, M, Fs


def _interp(x, xs, vals):
    j = np.searchsorted(xs, x) - 1
    t = (x - xs[j]) / (xs[j + 1] - xs[j])
    return (1 - t) * vals[j] + t * vals[j + 1]


D_SPACING = 0.6
L_DISC = 9.3
XW = np.array([-1.23, 0.17, 1.57, 2.97])  # off-centre, between sleepers, asymmetric


def _support(w):
    """Railpad in series with a rigid sleeper on ballast, per rail seat [N/m]."""
    kp = 1.3e8 + 1j * w * 2.2e4
    ks = 6.4e7 + 1j * w * 3.0e4 - 150.0 * w**2
    return kp * ks / (kp + ks)


def _pinned_pinned_hz(beam):
    """Pinned-pinned frequency of one bay (k = pi/d) of the (Rayleigh) beam [Hz]."""
    k = np.pi / D_SPACING
    return np.sqrt(EI * k**4 / (MU1 + _rhoI(beam) * k**2)) / (2 * np.pi)


@pytest.mark.parametrize("beam", ["euler", "rayleigh"])
def test_discrete_matches_exact_solution(beam):
    """Ritz/Woodbury discrete rail vs the exact supported beam, incl. near pinned-pinned."""
    fpp = _pinned_pinned_hz(beam)
    # measured max errors with N = 600: deflection 1e-10, moment 4e-8 of the peak
    freqs = np.array([5.0, 60.0, 180.0, 450.0, 0.97 * fpp, 0.997 * fpp, 1.003 * fpp, 1.03 * fpp])
    om = 2 * np.pi * freqs
    xs = frail.sleeper_positions(L_DISC, D_SPACING, XW[0], 0.21)
    Ks = _support(om)
    r = frail.rail_discrete(_rail(beam), L_DISC, 600, XW, om, Ks, xs)
    for i, w in enumerate(om):
        W, M, Fs = exact_discrete(beam, L_DISC, xs, Ks[i], XW, w)
        scale_w = np.max(np.abs(np.diag(W)))
        assert np.max(np.abs(r.receptance[i] - W)) < 2e-4 * scale_w, freqs[i]
        scale_m = np.max(np.abs(np.diag(M)))
        assert np.max(np.abs(r.moment[i] - M)) < 2e-3 * scale_m, freqs[i]
        seat = np.array([[_interp(XW[a], xs, Fs[:, b]) for b in range(XW.size)]
                         for a in range(XW.size)])
        assert np.max(np.abs(r.seat_force[i] - seat)) < 2e-4 * np.max(np.abs(seat)), freqs[i]


def test_discrete_at_exact_free_beam_resonance():
    """Exact coincidence of a frequency with a free hinged-beam mode.

    Mode n = 2L/d = 31 of the free beam at the pinned-pinned frequency: the Woodbury coupling of
    the undamped free beam lost all precision there (0.6 %) before near-mode regularisation.
    """
    fpp = _pinned_pinned_hz("euler")  # = free mode 31 of the 2L = 31 d beam, exactly
    om = np.array([2 * np.pi * fpp])
    xs = frail.sleeper_positions(L_DISC, D_SPACING, XW[0], 0.21)
    r = frail.rail_discrete(_rail("euler"), L_DISC, 600, XW, om, _support(om), xs)
    W, _, _ = exact_discrete("euler", L_DISC, xs, _support(om)[0], XW, om[0])
    assert np.max(np.abs(r.receptance[0] - W)) < 1e-6 * np.max(np.abs(W))


def test_exact_discrete_reference_sanity():
    """The reference itself: reciprocal, and a stiff-support limit equals a pinned bay."""
    w = 2 * np.pi * 300.0
    xs = frail.sleeper_positions(L_DISC, D_SPACING, XW[0], 0.21)
    W, _, _ = exact_discrete("rayleigh", L_DISC, xs, _support(w), XW, w)
    assert np.allclose(W, W.T, rtol=1e-9, atol=1e-9 * np.abs(W).max())
    # rigid supports, static: midspan load in a long pinned chain; deflection between 0 and the
    # simply supported bay value d^3/(48 EI) (continuity over supports stiffens)
    W0, _, _ = exact_discrete("euler", L_DISC, xs, 1e14, np.array([xs[8] + 0.3]), 1e-3)
    assert 0.3 * D_SPACING**3 / (48 * EI) < W0[0, 0].real < D_SPACING**3 / (48 * EI)


def test_discrete_reciprocity_and_passivity_via_model():
    """Reciprocity and passivity of the rail (and the coupled force FRF) on discrete support.

    Goes through the model's own code path (scenario, sleeper in series, sleeper placement
    with an off-centre wheel offset, `auto` modes), four wheels of the default vehicle.
    """
    sc = load_scenario(overrides=["track.support=discrete", "track.discrete.wheel_offset=0.17",
                                  "track.rail.modes=200", "track.sleeper.modes=12",
                                  "frequency.count=64", "frequency.max_hz=1500.0"])
    res = fmodel.solve(sc)
    W = res.receptance_rail
    scale = np.abs(W).max(axis=(1, 2))[:, None, None]
    assert np.max(np.abs(W - np.swapaxes(W, 1, 2)) / scale) < 1e-10
    H = res.quantities["Q"].frf
    assert np.max(np.abs(H - np.swapaxes(H, 1, 2)) / np.abs(H).max()) < 1e-8
    rng = np.random.default_rng(1)
    for Wf in W:
        herm = (Wf - Wf.conj().T) / 2j  # -(dissipated power) form
        assert np.linalg.eigvalsh(herm).max() <= 1e-12 * np.abs(Wf).max()
        F = rng.normal(size=(8, 4)) + 1j * rng.normal(size=(8, 4))
        power = -np.einsum("ki,ij,kj->k", F.conj(), Wf, F).imag  # ~ 2/w * dissipated power
        assert np.all(power >= -1e-12 * np.abs(Wf).max() * np.sum(np.abs(F) ** 2, axis=1))


def test_discrete_reciprocity_direct():
    """Ritz discrete rail, asymmetric wheel set, rotary inertia, between and on sleepers."""
    om = 2 * np.pi * np.array([40.0, 333.0, 1100.0])
    x = np.array([-2.05, 0.0, 0.61, 3.3])
    xs = frail.sleeper_positions(10.0, D_SPACING, x[0], 0.05)
    r = frail.rail_discrete(_rail("rayleigh"), 10.0, 300, x, om, _support(om), xs)
    for A in (r.receptance,):
        assert np.max(np.abs(A - np.swapaxes(A, 1, 2))) < 1e-10 * np.abs(A).max()
    # and reciprocity is a property of the solution: re-ordering the wheels permutes W
    perm = np.array([2, 0, 3, 1])
    r2 = frail.rail_discrete(_rail("rayleigh"), 10.0, 300, x[perm], om, _support(om), xs)
    assert np.allclose(r2.receptance, r.receptance[:, perm][:, :, perm], rtol=1e-9, atol=0)


# ----------------------------------------------------------------- mode convergence
def _default_kf(sc, omega):
    """Foundation per metre of rail of the default scenario (pad in series with the sleeper)."""
    from frequency import sleeper as fsl

    tr = sc.track
    W2 = fsl.sleeper_frf(tr, omega, 24).W2
    d = tr.sleeper.spacing
    kp, cp = tr.railpad.per_seat(d)
    kstar = (kp + 1j * omega * cp) / d
    return kstar / (1 + kstar * d * W2)


def test_paper_16_odd_modes_are_10_percent_off_at_500hz():
    """Plain Ritz (eq. 2.3) with the paper's 16 odd modes, L = 12.12 m, no static correction.

    Measured (default track): |W16 - W| / |W| = 0.9 %, 3.1 %, 9.6 % at 50, 200, 500 Hz for the
    rail point receptance; the bending moment under the load is 63 % off at 500 Hz.
    """
    sc = load_scenario()
    L = 12.12
    om = 2 * np.pi * np.array([50.0, 500.0])
    kf = _default_kf(sc, om)
    n = 2 * np.arange(1, 17) - 1
    k = n * np.pi / (2 * L)
    phi0 = np.sin(k * L)  # at x = 0
    rhoI = RHO1 * I1
    Dn = EI * k**4 - rhoI * om[:, None] ** 2 * k**2 - MU1 * om[:, None] ** 2 + kf[:, None]
    W16 = np.sum(phi0**2 / (L * Dn), axis=1)
    rail = sc.track.rail
    conv = frail.rail_continuous(rail, L, 4000, np.zeros(1), om, kf, kf).receptance[:, 0, 0]
    # the converged finite beam is the infinite beam here (decay length << L with damping)
    assert abs(conv[1] - infinite_receptance(0.0, om[1], kf[1], "rayleigh")) < 0.01 * abs(conv[1])
    err = np.abs(W16 - conv) / np.abs(conv)
    assert 0.07 < err[1] < 0.13, err
    assert err[0] < err[1]
    M16 = np.sum(EI * k**2 * phi0**2 / (L * Dn), axis=1)
    Mc = frail.rail_continuous(rail, L, 4000, np.zeros(1), om, kf, kf).moment[:, 0, 0]
    assert abs(M16[1] - Mc[1]) / abs(Mc[1]) > 0.3


@pytest.mark.parametrize("support", ["continuous", "discrete"])
def test_auto_modes_reach_tolerance(support):
    """`auto` rail modes: receptance and moment under each wheel within 1 % of a 4x reference."""
    sc = load_scenario(overrides=[f"track.support={support}", "frequency.count=128",
                                  "track.discrete.wheel_offset=0.3",
                                  'track.discrete.method="ritz"'])
    res = fmodel.solve(sc)
    N = res.modes["rail"]
    f = res.f_hz
    sl = res.sleeper
    x = res.beam_positions
    _, ref = fmodel.track_receptances(sc, f, x, res.half_length, 4 * N, sl)
    _, got = fmodel.track_receptances(sc, f, x, res.half_length, N, sl)
    np.testing.assert_allclose(got.receptance, res.receptance_rail, rtol=1e-12)
    for name in ("receptance", "moment", "seat_force"):
        a, b = getattr(got, name), getattr(ref, name)
        rel = np.max(np.abs(a - b)) / np.max(np.abs(b))
        assert rel < sc.track.rail.tolerance, (name, rel)
    # at 500 Hz specifically, under every wheel (pointwise, not relative to the peak)
    i = np.argmin(np.abs(f - 500.0))
    for name in ("receptance", "moment"):
        a, b = np.diagonal(getattr(got, name)[i]), np.diagonal(getattr(ref, name)[i])
        assert np.max(np.abs(a - b) / np.abs(b)) < 0.01, name


def test_default_track_half_length_cut():
    """The default track's own foundation (pad in series with the Ritz sleeper), outer wheel.

    The worst frequency is near 291 Hz, where the sleeper's bending resonance softens the
    foundation and the rail waves decay slowly. Measured error of the point receptance at the
    outer wheel (6.55 m from the centre) vs the infinite beam: L = 18.67 m (`auto` for the
    E 699: 12.12 m beyond the outer wheels) 4.9 %, L = 30 m 0.39 %, L = 60 m 5e-6.
    """
    sc = load_scenario()
    f = np.linspace(270.0, 310.0, 41)
    om = 2 * np.pi * f
    kf = _default_kf(sc, om)
    x = np.array([6.55, 3.75, -3.75, -6.55])
    ref = np.array([infinite_receptance(0.0, w, k, "rayleigh") for w, k in zip(om, kf)])
    errs = []
    for L in (18.67, 30.0, 60.0):
        r = frail.rail_continuous(sc.track.rail, L, int(2 * L / np.pi * 30), x, om, kf, kf)
        errs.append(np.max(np.abs(r.receptance[:, 0, 0] - ref) / np.abs(ref)))
    assert 0.02 < errs[0] < 0.06 and errs[1] < 0.01 and errs[2] < 1e-4, errs


def test_model_discrete_pipeline_against_exact():
    """Model's discrete-support rail receptance vs the exact supported beam.

    Default scenario, wheel 0.17 m past a sleeper; supports placed here: sleepers every d
    from 0.17 m behind the leading wheel (beam coordinate x1 = a4/2), each the railpad in
    series with the
    sleeper receptance W2. Measured max deviation (200 modes, 20-1000 Hz): deflection 2.5e-5,
    moment 5.5e-4 of the point values; sleepers 0.17 m *ahead* of the wheel instead: 2.7 %.
    """
    sc = load_scenario(overrides=["track.support=discrete", "track.discrete.wheel_offset=0.17",
                                  "track.rail.modes=200", "frequency.min_hz=20.0",
                                  "frequency.max_hz=1000.0", "frequency.count=8"])
    res = fmodel.solve(sc)
    a = res.wheel_positions
    xw = a[-1] / 2 - a
    np.testing.assert_allclose(res.beam_positions, xw, atol=1e-12)
    L = res.half_length
    d = 0.6
    j = np.arange(-200, 201)
    xs = xw[0] - 0.17 + j * d
    xs = xs[(xs > -L) & (xs < L)]
    om = 2 * np.pi * res.f_hz
    kp = 2.17e8 * d + 1j * om * 3.7e4 * d
    Ks = kp / (1 + kp * res.sleeper.W2)
    for i, w in enumerate(om):
        W, M, _ = exact_discrete("rayleigh", L, xs, Ks[i], xw, w)
        err = np.max(np.abs(res.receptance_rail[i] - W)) / np.max(np.abs(np.diag(W)))
        assert err < 1e-3, (res.f_hz[i], err)
        errm = np.max(np.abs(res.quantities["M1"].frf[i] @ np.linalg.inv(
            res.quantities["Q"].frf[i]) - M)) / np.max(np.abs(np.diag(M)))
        assert errm < 1e-2, (res.f_hz[i], errm)
