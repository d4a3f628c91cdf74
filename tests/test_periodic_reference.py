"""Moving harmonic load on the periodically supported rail (issue 17): bay stiffness, harmonics.

References: the static and consistent-mass beam matrices, a brute-force lattice sum, the existing
standing-load discrete model (:func:`frequency.rail.rail_discrete`, long hinged track), the
continuous moving-load model (:mod:`frequency.moving_load`), the Floquet transfer-matrix method
written independently of the Fourier-transform method, and the Mathieu equation.
"""
from __future__ import annotations

import copy

import numpy as np
import pytest

from frequency import bay, moving_load as ml, periodic as per, rail as _rail
from frequency import sleeper as _sleeper
from frequency import scenario as sc

BEAM = bay.BeamSection(EI=2.1e11 * 3.038e-5, rhoI=7850.0 * 3.038e-5, m=60.21)
D = 0.6


def _track(d: float = 0.6, scale_with_d: bool = False):
    """Discrete rigid-sleeper UIC60 track; ``scale_with_d``: pad, ballast, mass per metre fixed."""
    data = sc.read_toml(sc.resolve_scenario_path("scenarios/one_axle_uic60.toml"))
    data = copy.deepcopy(data)
    t = data["track"]
    t["support"] = "discrete"
    if scale_with_d:
        t["railpad"] = {"stiffness_per_length": 1.8e8 / 0.6, "damping_per_length": 5e4 / 0.6}
        t["ballast"] = {"stiffness_per_length": 8e7 / 0.6, "damping_per_length": 8e4 / 0.6}
        t["sleeper"]["mass"] = 140.0 * d / 0.6
    t["sleeper"]["spacing"] = d
    return sc.scenario_from_dict(data).track


# ----------------------------------------------------------------------------- bay stiffness
def _static_matrix(EI: float, L: float) -> np.ndarray:
    return EI / L**3 * np.array([[12, 6 * L, -12, 6 * L], [6 * L, 4 * L * L, -6 * L, 2 * L * L],
                                 [-12, -6 * L, 12, -6 * L], [6 * L, 2 * L * L, -6 * L, 4 * L * L]])


def _consistent_mass(m: float, rhoI: float, L: float) -> np.ndarray:
    a, b = L, L * L
    trans = m * L / 420.0 * np.array([[156, 22 * a, 54, -13 * a],
                                      [22 * a, 4 * b, 13 * a, -3 * b],
                                      [54, 13 * a, 156, -22 * a],
                                      [-13 * a, -3 * b, -22 * a, 4 * b]])
    rot = rhoI / (30.0 * L) * np.array([[36, 3 * a, -36, 3 * a], [3 * a, 4 * b, -3 * a, -b],
                                        [-36, -3 * a, 36, -3 * a], [3 * a, -b, -3 * a, 4 * b]])
    return trans + rot


def test_bay_stiffness_static_limit_and_consistent_mass() -> None:
    K0 = bay.dynamic_stiffness(BEAM, np.array([0.0]), D)[0]
    Ks = _static_matrix(BEAM.EI, D)
    assert np.max(np.abs(K0 - Ks)) < 1e-12 * np.max(np.abs(Ks))
    w = 1.0  # rad/s: d K_b/d(w^2) at 0 is minus the consistent mass matrix
    Kw = bay.dynamic_stiffness(BEAM, np.array([w]), D)[0]
    Mc = _consistent_mass(BEAM.m, BEAM.rhoI, D)
    assert np.max(np.abs((K0 - Kw) / w**2 - Mc)) < 1e-6 * np.max(np.abs(Mc))
    K = bay.dynamic_stiffness(BEAM, np.array([2e3, 9e3 + 40j]), D)
    assert np.max(np.abs(K - np.swapaxes(K, 1, 2))) < 1e-12 * np.max(np.abs(K))


def test_bay_stiffness_cantilever_natural_frequency() -> None:
    # Euler bay clamped at the right end, free at the left: det K_LL = 0 at the cantilever's
    # first natural frequency, beta L = 1.875104069 (Blevins, table 8-1)
    eb = bay.BeamSection(BEAM.EI, 0.0, BEAM.m)
    w1 = 1.875104069**2 / D**2 * np.sqrt(eb.EI / eb.m)
    dets = [np.linalg.det(bay.dynamic_stiffness(eb, np.array([w1 * f]), D)[0, :2, :2])
            for f in (0.999, 1.0, 1.001)]
    assert abs(dets[1]) < 1e-5 * abs(dets[0])
    assert np.sign(dets[0]) != np.sign(dets[2])


def test_periodic_flexibility_closed_form_vs_sum_and_bloch() -> None:
    om = np.array([0.0, 700.0, 3000.0, 2500.0 - 300j])[:, None]
    kap = np.array([0.3, 2.0, 7.0])[None, :]
    S = bay.periodic_flexibility(BEAM, om, kap, D)
    m = np.arange(-40000, 40001)
    brute = np.sum(1.0 / bay.beam_stiffness(BEAM, kap[..., None] + 2 * np.pi * m / D,
                                            om[..., None]), axis=-1)
    assert np.max(np.abs(S / brute - 1)) < 1e-9
    Kb = bay.dynamic_stiffness(BEAM, om[:, 0], D)
    A = bay.bloch_stiffness(Kb, np.exp(-1j * kap * D) * np.ones_like(om))
    assert np.max(np.abs(D * np.linalg.inv(A)[..., 0, 0] / S - 1)) < 1e-9


# ----------------------------------------------------------------------------- harmonics
@pytest.fixture(scope="module")
def pt() -> per.PeriodicTrack:
    return per.periodic_track(_track())


def test_standing_limit_matches_discrete_model(pt: per.PeriodicTrack) -> None:
    """Speed 0.2 m/s, N = 6: series -> standing receptance; alpha_0 -> bay mean; Parseval."""
    tr = _track()
    f = np.array([50.0, 300.0, 1000.0])
    om = 2 * np.pi * f
    N, v = 6, 0.2
    yg, wg = np.polynomial.legendre.leggauss(16)
    x0 = np.concatenate([[0.0, 0.5 * D], 0.5 * D * (yg + 1)])
    h = per.harmonics(pt, om, v, N, 0.0)
    # standing reference: hinged rail of 2 x 30 m, 1000 modes (2e-6 from 2 x 40 m, 2000 modes),
    # sleepers every d from the centre
    L = 30.0
    xs = np.arange(-49, 50) * D
    K = pt.seat_impedance(om)
    ref = _rail.rail_discrete(tr.rail, L, 1000, x0, om, K, xs)
    st = np.einsum("fii->fi", ref.receptance)
    series = np.einsum("fn,xn->fx", h.outputs["v1"], np.exp(2j * np.pi * np.outer(x0, h.n) / D))
    err = np.abs(series / st - 1)
    assert np.max(err[:, :2]) < 1e-4, err[:, :2]  # over a sleeper and mid-span
    mean = st[:, 2:] @ (0.5 * wg)
    assert np.max(np.abs(h.outputs["v1"][:, N] / mean - 1)) < 1e-4
    pars = np.sum(np.abs(h.outputs["v1"]) ** 2, axis=1)
    assert np.max(np.abs(pars / (np.abs(st[:, 2:]) ** 2 @ (0.5 * wg)) - 1)) < 2e-4
    # the harmonics matter: the standing receptance varies over the bay by > 1 %
    assert np.max(np.abs(st[:, 0] / st[:, 1] - 1)) > 1e-2
    # cross terms between co-moving points (0.2 and 2.9 m past a sleeper)
    xw = np.array([0.2, 2.9])
    refx = _rail.rail_discrete(tr.rail, L, 1000, xw, om, K, xs).receptance
    ch0 = per.wheel_harmonics(pt, om, 0.0, N, xw)["v1"]
    assert np.max(np.abs(ch0.sum(axis=-1) - refx) / np.abs(refx)) < 2e-5
    # at 0.2 m/s the cross terms 2.7 m apart carry the Doppler shift kappa v: 1.1e-3 at 1 kHz
    ch = per.wheel_harmonics(pt, om, v, N, xw)["v1"]
    assert np.max(np.abs(ch.sum(axis=-1) - refx) / np.abs(refx)) < 2e-3


def test_standing_limit_support_outputs(pt: per.PeriodicTrack) -> None:
    """Railpad force under the load (interpolated) and rail moment mid-bay, v -> 0."""
    tr = _track()
    om = 2 * np.pi * np.array([80.0, 400.0])
    x0 = np.array([0.18, 0.3])
    h = per.harmonics(pt, om, 0.2, 12, 0.0, outputs=("M1", "Q1"))
    xs = np.arange(-49, 50) * D
    ref = _rail.rail_discrete(tr.rail, 30.0, 1000, x0, om, pt.seat_impedance(om), xs)
    ph = np.exp(2j * np.pi * np.outer(x0, h.n) / D)
    for name, r in (("M1", ref.moment), ("Q1", ref.seat_force)):
        series = np.einsum("fn,xn->fx", h.outputs[name], ph)
        st = np.einsum("fii->fi", r)
        assert np.max(np.abs(series / st - 1)) < 2e-3, (name, series, st)
    # sleeper deflection and ballast force: standing chain v2 = W2 Q1, Q2 = (Q2/Q1) Q1 with the
    # Ritz/rigid sleeper FRF of frequency/sleeper.py (not the modal form used by periodic.py)
    sl = _sleeper.sleeper_frf(tr, om)
    h2 = per.harmonics(pt, om, 0.2, 12, 0.0, outputs=("v2", "Q2"))
    seat = np.einsum("fii->fi", ref.seat_force)
    for name, T in (("v2", sl.W2), ("Q2", sl.ground)):
        series = np.einsum("fn,xn->fx", h2.outputs[name], ph)
        assert np.max(np.abs(series / (T[:, None] * seat) - 1)) < 2e-3, name
    # field at a fixed sleeper: load over it (y = 0) and half a bay either side
    rho = per.support_force_kernel(pt, om, 0.2, np.array([0.0, 0.3, -0.3]))
    ref2 = _rail.rail_discrete(tr.rail, 30.0, 1000, np.array([0.0, 0.3]), om,
                               pt.seat_impedance(om), xs)
    assert np.max(np.abs(rho[:, 0] / ref2.seat_force[:, 0, 0] - 1)) < 1e-4
    mid = 0.5 * (rho[:, 1] + rho[:, 2])  # interpolated under a load at mid-span
    assert np.max(np.abs(mid / ref2.seat_force[:, 1, 1] - 1)) < 1e-4


def test_continuous_limit_small_spacing() -> None:
    """Spacing -> 0, k1, b1 per metre and d W2 fixed: alpha_0 -> moving_load, alpha_n -> 0."""
    om = 2 * np.pi * np.array([-200.0, 20.0, 150.0, 600.0])
    v = 30.0
    t0 = _track()
    fd = ml.continuous_foundation(t0)
    ref = ml.moving_receptance(t0.rail, fd.kf, om, v)
    errs = []
    for d in (0.15, 0.075):
        h = per.harmonics(per.periodic_track(_track(d, True)), om, v, 1)
        a = h.outputs["v1"]
        errs.append(np.max(np.abs(a[:, 1] / ref - 1)))
        assert np.max(np.abs(a[:, 2] / ref)) < 2e3 * d**4
    assert errs[1] < 3e-6
    assert 10 < errs[0] / errs[1] < 25  # the discreteness error falls like d^4


def test_transfer_matrix_method_and_symmetry(pt: per.PeriodicTrack) -> None:
    om = 2 * np.pi * np.array([-300.0, 300.0, 45.0])
    v = 30.0
    N = 3
    ft = per.harmonics(pt, om, v, N, 0.0).outputs["v1"]
    tm = per.harmonics_tm(pt, om, v, N, 0.0, steps=64)
    assert np.max(np.abs(tm - ft)) < 1e-5 * np.max(np.abs(ft))
    # alpha_n(-W) = conj(alpha_{-n}(W))
    assert np.max(np.abs(ft[0] - np.conj(ft[1, ::-1]))) < 1e-10 * np.max(np.abs(ft[1]))
    # the moving load differs from the standing one at this speed (the test can fail)
    st = per.harmonics(pt, om, 0.0, N, 0.0).outputs["v1"]
    assert np.max(np.abs(st - ft)) > 1e-3 * np.max(np.abs(ft))


def test_harmonics_checks_warn_when_doubtful(pt: per.PeriodicTrack) -> None:
    """The quadrature and truncation warnings: silent by default, raised on coarse settings."""
    om = 2 * np.pi * np.array([60.0, 900.0])
    good = per.harmonics(pt, om, 30.0, 4)
    assert good.warnings == []
    coarse = per.harmonics(pt, om, 30.0, 4, panel=2.0)
    assert any("quadrature" in w for w in coarse.warnings)
    short = per.harmonics(pt, om, 30.0, 1, outputs=("M1",))
    assert any("raise nharm" in w for w in short.warnings)
