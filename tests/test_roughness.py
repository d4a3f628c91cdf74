"""Roughness PSDs (eq. 2.8, named spectra), temporal conversion, and generated profiles."""
import numpy as np
import pytest
import scipy.signal

from frequency import roughness as rgh
from frequency.scenario import Roughness, load_scenario


def _rough(**kw):
    base = {"components": [{"kind": "power_law", "A": 9.527e-6, "exponent": 2.101,
                            "reference": 0.04}], "wavelength_min": 0.1, "wavelength_max": 30.0}
    base.update(kw)
    return Roughness.model_validate(base)


def test_paper_spectrum_sigma_is_0_65_mm():
    # closed form of int_{1/30}^{10} 9.527 (F/0.04)^-2.101 dF  [mm^2]
    a, A, F0 = 2.101, 9.527, 0.04
    var = A * F0**a * ((1 / 30) ** (1 - a) - 10 ** (1 - a)) / (a - 1)
    assert np.sqrt(var) == pytest.approx(0.650, abs=0.001)
    assert np.sqrt(rgh.profile_variance(_rough())) * 1e3 == pytest.approx(np.sqrt(var), rel=1e-4)


def test_angular_power_law_converts_with_2pi():
    cyc = _rough()
    # the same spectrum expressed per rad/m: S(Om) = S(F)/(2 pi), Om = 2 pi F
    a = 2.101
    ang = _rough(components=[{"kind": "power_law", "A": 9.527e-6 / (2 * np.pi), "exponent": a,
                              "reference": 2 * np.pi * 0.04, "axis": "angular"}])
    F = np.geomspace(0.05, 5, 20)
    np.testing.assert_allclose(rgh.spatial_psd(ang, F), rgh.spatial_psd(cyc, F), rtol=1e-12)


def test_german_spectrum_variance_against_arctan_closed_form():
    r = _rough(components=[{"kind": "german", "level": "high"}], wavelength_min=1.0,
               wavelength_max=50.0)
    Av, oc, orr = 1.080e-6, 0.8246, 0.0206

    def F1(om: float) -> float:
        return (oc**2 / (oc**2 - orr**2)) * (np.arctan(om / orr) / orr - np.arctan(om / oc) / oc)

    om_lo, om_hi = 2 * np.pi / 50.0, 2 * np.pi / 1.0
    var = Av * (F1(om_hi) - F1(om_lo))  # int S(Om) dOm over the band [m^2]
    assert rgh.profile_variance(r) == pytest.approx(var, rel=1e-4)


def test_fra_classes_are_ordered_and_band_limited():
    F = np.array([0.01, 0.1, 1.0, 2.0])
    vals = [rgh.spatial_psd(_rough(components=[{"kind": "fra", "track_class": c}],
                                   wavelength_min=0.6), F) for c in range(1, 7)]
    assert all(np.all(vals[i][1:3] > vals[i + 1][1:3]) for i in range(5))  # class 1 roughest
    assert np.all(np.array(vals)[:, [0, 3]] == 0.0)  # outside 0.6 - 30 m


def test_components_add_and_amplitude_scale_squares():
    one = _rough()
    two = _rough(components=[one.components[0].model_dump(), one.components[0].model_dump()],
                 amplitude_scale=2.0)
    F = np.geomspace(0.04, 9, 30)
    np.testing.assert_allclose(rgh.spatial_psd(two, F), 8 * rgh.spatial_psd(one, F))


def test_temporal_psd_preserves_variance():
    r, c = _rough(), 21.0
    f = np.geomspace(c / 30, c / 0.1, 40001)
    assert np.trapezoid(rgh.temporal_psd(r, f, c), f) == pytest.approx(
        rgh.profile_variance(r), rel=1e-4)


def test_generated_profile_matches_psd_and_variance():
    r = _rough(wavelength_min=0.2, wavelength_max=10.0)
    dx = 0.02
    ss = np.random.SeedSequence(2024)
    segs = []
    for child in ss.spawn(8):
        segs.append(rgh.generate_profile(r, 2000.0, dx, np.random.default_rng(child)).z)
    z = np.concatenate(segs)
    var_target = rgh.profile_variance(r)
    assert z.var() == pytest.approx(var_target, rel=0.05)
    F, P = scipy.signal.welch(z, fs=1.0 / dx, nperseg=4096)
    band = (F > 0.15) & (F < 4.0)
    ratio = P[band] / rgh.spatial_psd(r, F[band])
    assert np.median(ratio) == pytest.approx(1.0, abs=0.05)
    assert np.mean(np.abs(ratio - 1) < 0.3) > 0.9


def test_generated_profile_is_reproducible_and_checks_step():
    r = _rough()
    a = rgh.generate_profile(r, 100.0, 0.02, np.random.default_rng(np.random.SeedSequence(7)))
    b = rgh.generate_profile(r, 100.0, 0.02, np.random.default_rng(np.random.SeedSequence(7)))
    np.testing.assert_array_equal(a.z, b.z)
    assert a.at(a.x[10]) == pytest.approx(a.z[10])
    with pytest.raises(ValueError, match="wavelength_min"):
        rgh.generate_profile(r, 100.0, 0.05, np.random.default_rng(0))


def test_readme_api_example_runs(tmp_path):
    from frequency import solve

    sc = load_scenario("scenarios/skoda_e699_r65_sb8.toml",
                       overrides=["track.support=discrete", "frequency.count=128"])
    res = solve(sc)
    q = res.quantity("Q")
    assert q.frf.shape == (128, 4, 4) and q.psd.shape == (128, 4) and q.sigma.shape == (4,)
    assert res.receptance_sleeper().shape == (128,)
    res.write(tmp_path / "api", figures=False)
    assert (tmp_path / "api" / "results.nc").exists()


@pytest.mark.parametrize("name", ["skoda_e699_r65_sb8", "one_axle_uic60", "two_axle_uic60"])
def test_profile_amplitudes_carry_the_exact_band_variance(name):
    # the FFT line powers integrate S over each bin clipped to the band: their sum is the band
    # variance (a point rule S(F_k) dF was 1.2-1.4 % off for these steep spectra on 120 m)
    r = load_scenario(name).roughness
    n, dx = 2**14, 0.01
    dF = 1.0 / (n * dx)
    F = np.arange(n // 2 + 1) * dF
    total = rgh.bin_power(r, F, dF)[1:].sum()
    assert total == pytest.approx(rgh.profile_variance(r), rel=1e-6)
    point = (rgh.spatial_psd(r, F) * dF)[1:].sum()
    assert abs(point / rgh.profile_variance(r) - 1) > 5e-3  # the rule this replaced
