"""Moving-load receptance (frequency/moving_load.py): limits and an independent evaluation."""
import numpy as np
import pytest

import frequency
from frequency import moving_load as ml
from frequency import rail as rail_mod
from frequency import sleeper as sleeper_mod


@pytest.fixture(scope="module")
def scen():
    """Scen."""
    return frequency.load_scenario()


@pytest.fixture(scope="module")
def rigid():
    """Rigid."""
    return frequency.load_scenario(overrides=[
        'track.sleeper.model="rigid"', "track.sleeper.mass=150.0",
        "track.sleeper.ballast_mass=100.0"])


OM = 2 * np.pi * np.array([1.0, 20.0, 45.0, 60.0, 100.0, 300.0, 800.0])


def test_modal_sleeper_matches_direct_solve(scen):
    """Modal sleeper matches direct solve."""
    fd = ml.continuous_foundation(scen.track, 12)
    direct = sleeper_mod.sleeper_frf(scen.track, OM, 12)
    assert np.allclose(fd.sleeper.W2(OM), direct.W2, rtol=1e-10)
    assert np.allclose(fd.sleeper.ground(OM), direct.ground, rtol=1e-10)
    # a real system: negative frequencies give the conjugate
    assert np.allclose(fd.sleeper.W2(-OM), np.conj(direct.W2), rtol=1e-10)


def test_standing_load_is_the_long_finite_beam(scen):
    """At v = 0 the wavenumber integral equals the Ritz hinged beam of frequency/ with L = 40 m."""
    tr = scen.track
    fd = ml.continuous_foundation(tr, 12)
    a0 = ml.moving_receptance(tr.rail, fd.kf, OM, 0.0)
    kf = fd.kf(OM)
    fin = rail_mod.rail_continuous(tr.rail, 40.0, 2000, np.array([0.0]), OM, kf, fd.spacing * kf)
    assert np.allclose(a0, fin.receptance[:, 0, 0], rtol=1e-5)
    m0 = ml.moving_receptance(tr.rail, fd.kf, OM, 0.0, moment=True)
    assert np.allclose(m0, fin.moment[:, 0, 0], rtol=2e-3)


def test_small_speed_tends_to_standing(scen):
    """Small speed tends to standing."""
    tr = scen.track
    fd = ml.continuous_foundation(tr, 12)
    a0 = ml.moving_receptance(tr.rail, fd.kf, OM, 0.0)
    a1 = ml.moving_receptance(tr.rail, fd.kf, OM, 1e-3)
    assert np.max(np.abs(a1 / a0 - 1)) < 1e-5


@pytest.mark.parametrize("v", [0.0, 20.0, 60.0, 200.0])
def test_against_residues_rigid_sleeper_layer(rigid, v):
    """Independent evaluation: residue theorem on the rational integrand (rigid sleeper layer)."""
    tr = rigid.track
    fd = ml.continuous_foundation(tr)
    d = tr.sleeper.spacing
    r = sleeper_mod.ritz_matrices(tr)
    kp, cp = tr.railpad.per_seat(d)
    a = ml.moving_receptance(tr.rail, fd.kf, OM, v)
    ref = ml.moving_receptance_residues(tr.rail, OM, v, kp / d, cp / d, r.K[0, 0] / d,
                                        r.C[0, 0] / d, r.M[0, 0] / d)
    assert np.max(np.abs(a / ref - 1)) < 1e-6


@pytest.mark.parametrize("v", [0.0, 30.0, 100.0])
def test_against_residues_kelvin(scen, v):
    """Against residues kelvin."""
    tr = scen.track
    d = tr.sleeper.spacing
    kp, cp = tr.railpad.per_seat(d)
    a = ml.moving_receptance(tr.rail, lambda w: kp / d + 1j * w * cp / d, OM, v)
    ref = ml.moving_receptance_residues(tr.rail, OM, v, kp / d, cp / d)
    assert np.max(np.abs(a / ref - 1)) < 1e-6


def test_euler_winkler_closed_form(scen):
    """Static Euler beam on Winkler: w(0) = 1/(8 E I beta^3), beta = (k / 4 E I)^(1/4)."""
    rail = scen.track.rail.model_copy(update={"beam": "euler"})
    k = 1e8
    a = ml.moving_receptance(rail, lambda w: np.full(np.shape(w), k, dtype=complex),
                             np.array([0.0]), 0.0)
    EI = rail.youngs_modulus * rail.second_moment
    beta = (k / (4 * EI)) ** 0.25
    assert a[0] == pytest.approx(1.0 / (8 * EI * beta**3), rel=1e-9)


def test_coupled_standing_matches_frequency_solve():
    """Standing (v = 0) coupled force FRF of the infinite beam vs eq. 2.6 (one wheel)."""
    f = np.array([10.0, 40.0, 80.0, 150.0, 300.0])
    sc = frequency.load_scenario("one_axle_uic60", overrides=[
        "frequency.min_hz=10.0", "frequency.max_hz=300.0", "frequency.count=59"])
    H = ml.coupled_frf(sc, f, 0.0, outputs=("Q", "v1"))
    res = frequency.solve(sc)
    i = [int(np.argmin(np.abs(res.f_hz - x))) for x in f]
    assert np.allclose(H["Q"][:, 0, 0], res.quantity("Q").frf[i, 0, 0], rtol=0.02)
    assert np.allclose(H["v1"][:, 0, 0], res.quantity("v1").frf[i, 0, 0], rtol=0.02)


def test_load_motion_effect_is_a_few_percent(scen):
    """Skoda track (sleeper mass layer) at 20 m/s: moving load lowers sigma_Q by a few %."""
    sc = frequency.load_scenario()
    eff = ml.load_motion_effect(sc, np.linspace(2, 250, 120), speeds=[20.0], outputs=("Q",))
    r = eff[20.0]["Q"]["sigma_ratio"]
    assert 0.9 < r < 0.995


def test_moving_sleeper_acceleration_output(scen):
    """a2 at the wheel: -w^2 v2 for a standing load; with the load moving, the fixed-frame w."""
    f = OM / (2 * np.pi)
    tr0 = ml.moving_track_frf(scen, f, 0.0, outputs=("v2", "a2"))
    assert np.allclose(tr0.outputs["a2"], -(OM**2)[:, None, None] * tr0.outputs["v2"],
                       rtol=1e-10)
    trv = ml.moving_track_frf(scen, f, 30.0, outputs=("v2", "a2"))
    # moving: not -W^2 v2, since wavenumber k is seen at w = W + k v in the fixed frame
    # (measured 1.22 at 20 Hz, 30 m/s)
    r = trv.outputs["a2"][:, 0, 0] / (-(OM**2) * trv.outputs["v2"][:, 0, 0])
    assert np.all(np.isfinite(r)) and 1.1 < abs(r[1]) < 1.4


def test_prediction_sigma_is_the_band_quadrature():
    """FDPrediction.sigma integrates over the roughness band exactly (issue 10).

    A unit FRF gives the closed-form profile variance of the power law, whatever the FFT grid;
    the trapezoid over the grid lines was 2.4 % off (half a line of PSD past the band edge).
    """
    import frequency
    from frequency import roughness as frough
    from validation.prediction import FDPrediction

    sc = frequency.load_scenario("skoda_e699_r65_sb8")
    r, c = sc.roughness, sc.speed_ms
    comp = r.components[0]
    a, A, Fr = comp.exponent, comp.A, comp.reference
    F1, F2 = 1.0 / r.wavelength_max, 1.0 / r.wavelength_min
    exact = A * Fr**a * (F1 ** (1 - a) - F2 ** (1 - a)) / (a - 1)
    for df in (1 / 16.384, 0.0173):
        f = df * np.arange(1, int(500 / df) + 1)
        S = frough.temporal_psd(r, f, c)
        pred = FDPrediction(dt=1e-3, n_fft=2 * f.size, f_hz=f, speed=c,
                            wheel_positions=np.zeros(1),
                            frf={"standing": {"Q": np.ones((f.size, 1, 1), complex)}},
                            roughness_psd=S, sigma_eq210={}, scenario=sc)
        assert pred.sigma("standing", "Q")[0] == pytest.approx(np.sqrt(exact), rel=1e-5)
        # a smooth weight w = f / 10 Hz: int S_t w df in closed form as well
        wtd = pred.sigma("standing", "Q", weight=lambda x: x / 10.0)[0]
        lo, hi = c * F1, c * F2
        k = A * Fr**a * c ** (a - 1)  # S_t(f) = k f^-a
        v = k / 10.0 * (hi ** (2 - a) - lo ** (2 - a)) / (2 - a)
        assert wtd == pytest.approx(np.sqrt(v), rel=1e-5)
