"""`estimate_soil` on half-space records made without the project's code (issue 13).

The records come from :mod:`ground_synthetic` (tests/ground_synthetic.py): the exact
vertical-point-load response of a damped half-space by a lifted-path wavenumber integral
written for the tests, independent of ``frequency.ground``. Acceptance: zeta within 5 % and
inside its reported 95 % interval, c_R within 1 % and inside its interval, n inside its
interval. The far-field Bornitz fit that was the default fails these (zeta -6 % to -250 %).
"""
from __future__ import annotations

import warnings
from functools import lru_cache

import numpy as np
import pytest
from ground_synthetic import halfspace_records, lamb_w, rayleigh_ratio

from frequency.ground.estimation import (
    FitInputError,
    GroundWarning,
    cross_spectra,
    estimate_soil,
    fit_attenuation,
    fit_rayleigh_speed,
)
from frequency.ground.measurements import Record

SOILS = {  # c_s [m/s], nu [-], zeta [-]
    "soft": (100.0, 0.40, 0.05),
    "medium": (250.0, 1 / 3, 0.025),
    "stiff": (450.0, 0.25, 0.01),
}
PAIRS = {"8-24": (8.0, 24.0), "4-12": (4.0, 12.0)}
NOISE = {"low": 0.003, "high": 0.03}  # white-noise std on both records / near-record rms


@lru_cache(maxsize=16)
def _records(soil: str, pair: str, noise: str, seed: int = 11, duration: float = 120.0):
    cs, nu, zeta = SOILS[soil]
    (x, y), fs = halfspace_records(cs, nu, zeta, PAIRS[pair], NOISE[noise], seed=seed,
                                   duration=duration)
    return Record(x, fs, "near"), Record(y, fs, "far")


def _check(soil: str, pair: str, noise: str, fit_nu: bool = False) -> None:
    cs, nu, zeta = SOILS[soil]
    x, y = _records(soil, pair, noise)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", GroundWarning)
        res = estimate_soil(x, y, PAIRS[pair], None if fit_nu else nu)
    g = res.green
    assert g.poisson_fitted == fit_nu
    if fit_nu:
        assert g.poisson_ratio == pytest.approx(nu, abs=0.01)
        assert g.poisson_interval[0] <= nu <= g.poisson_interval[1]
        assert g.shear_wave_speed == pytest.approx(cs, rel=0.01)
    c_r = cs * rayleigh_ratio(nu)
    assert g.speed == pytest.approx(c_r, rel=0.01)
    assert g.speed_interval[0] <= c_r <= g.speed_interval[1]
    assert g.damping_ratio == pytest.approx(zeta, rel=0.05)
    assert g.damping_interval[0] <= zeta <= g.damping_interval[1]
    assert g.n_interval[0] <= 0.5 <= g.n_interval[1]
    assert g.level == 0.95 and g.uncertainty == "jackknife"
    assert g.chi2_dof < 3.0 and not any("do not fit" in w for w in res.warnings)


def test_generator_agrees_with_the_project_green_function():
    """The test's own wavenumber integral and the project's Green function agree (2 methods)."""
    from frequency.ground.halfspace import Soil, normalized_green

    a0 = np.array([0.3, 1.0, 4.0, 20.0, 90.0, 240.0])
    for nu, zeta in ((0.25, 0.01), (0.4, 0.05)):
        soil = Soil(100.0, 1900.0, poisson_ratio=nu, shear_damping=zeta,
                    compression_damping=zeta)
        ref = normalized_green(a0, *soil.ratios())
        assert np.max(np.abs(lamb_w(a0, nu, zeta) / ref - 1)) < 1e-5
    # and the static limit by itself: Boussinesq (1 - nu) / (2 pi) for mu r w / P
    assert lamb_w(np.array([0.01]), 0.25, 0.0)[0].real == pytest.approx(
        0.75 / (2 * np.pi), rel=1e-3)


@pytest.mark.parametrize("soil,pair,noise,fit_nu", [
    ("medium", "8-24", "low", False),    # the site and distances
    ("stiff", "4-12", "high", False),    # deepest near field (k_R r1 ~ 0.3), low zeta
    ("soft", "8-24", "high", True),      # Poisson ratio fitted as well
])
def test_half_space_soil_recovered(soil, pair, noise, fit_nu):
    """c_R within 1 %, zeta within 5 %, each inside its reported 95 % interval."""
    _check(soil, pair, noise, fit_nu)


@pytest.mark.slow
@pytest.mark.parametrize("soil", sorted(SOILS))
@pytest.mark.parametrize("pair", sorted(PAIRS))
@pytest.mark.parametrize("noise", sorted(NOISE))
@pytest.mark.parametrize("fit_nu", [False, True])
def test_half_space_soil_recovered_all(soil, pair, noise, fit_nu):
    """All 3 soils x 2 distance pairs x 2 noise levels, nu stated and fitted."""
    _check(soil, pair, noise, fit_nu)


def test_old_default_is_biased_on_the_same_records():
    """The far-field Bornitz fit (the old default) misses zeta by more than 5 % here."""
    cs, nu, zeta = SOILS["stiff"]
    x, y = _records("stiff", "4-12", "high")
    spec = cross_spectra(x, y, resolution_hz=0.5)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", GroundWarning)
        ray = fit_rayleigh_speed(spec, PAIRS["4-12"])
        att = fit_attenuation(spec, PAIRS["4-12"], ray, estimator="H1")
    assert abs(att.damping_ratio / zeta - 1) > 0.5


@pytest.mark.slow
def test_interval_coverage_over_seeds():
    """The 95 % intervals of zeta and n cover the truth in most of 12 independent records."""
    cs, nu, zeta = SOILS["medium"]
    hits_z = hits_n = 0
    for seed in range(12):
        x, y = _records("medium", "8-24", "high", seed=200 + seed, duration=60.0)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", GroundWarning)
            g = estimate_soil(x, y, PAIRS["8-24"], nu).green
        hits_z += g.damping_interval[0] <= zeta <= g.damping_interval[1]
        hits_n += g.n_interval[0] <= 0.5 <= g.n_interval[1]
    # binomial(12, 0.95): P(hits <= 9) = 2 %
    assert hits_z >= 10 and hits_n >= 10


def test_layered_soil_states_its_limits():
    """Soft layer over a stiff half-space: a warning that the half-space model does not hold."""
    from frequency.ground.halfspace import Soil
    from frequency.ground.layered import Layer, layered_surface_green
    from ground_synthetic import records_from_receptance

    top = dict(shear_wave_speed=150.0, density=1800.0, poisson_ratio=1 / 3,
               shear_damping=0.03, compression_damping=0.03)
    layer = Layer(thickness=3.0, soil=Soil(**top))
    base = Soil(400.0, 2000.0, poisson_ratio=0.3, shear_damping=0.02,
                compression_damping=0.02)
    f_grid = np.arange(4.0, 82.0, 1.0)
    g = layered_surface_green([layer], base, f_grid, [6.0, 18.0])
    cr = 150.0 * rayleigh_ratio(1 / 3)
    x, y = records_from_receptance(f_grid, [(g[:, 0], 6.0 / cr), (g[:, 1], 18.0 / cr)], cr,
                                   500.0, 60.0, 0.003, 5, (5.0, 80.0))
    with pytest.warns(GroundWarning, match="do not fit a homogeneous half-space"):
        res = estimate_soil(Record(x, 500.0, "near"), Record(y, 500.0, "far"), (6.0, 18.0),
                            1 / 3)
    assert res.green.chi2_dof > 3.0


def test_impossible_inputs_and_results():
    """Identical, swapped records and bad options: one-line FitInputError each."""
    x, y = _records("medium", "8-24", "high")
    d, nu = PAIRS["8-24"], 1 / 3
    cases = [
        ((x, x, d, nu), {}, "identical"),
        ((y, x, d, nu), {}, "not weaker than the near record"),
        ((x, Record(0.5 * x.data, x.fs, "copy"), d, nu), {}, "no measurable delay"),
        ((x, y, d, 0.5), {}, "Poisson ratio"),
        ((x, y, d, -1.0), {}, "Poisson ratio"),
        ((x, y, d, nu), {"n": -0.1}, "spreading exponent"),
        ((x, y, d, nu), {"fmax": 300.0}, "Nyquist"),
        ((x, y, d, nu), {"fmin": 50.0, "fmax": 40.0}, "below fmax"),
        ((x, y, d, nu), {"coherence_min": 0.0}, "coherence threshold"),
        ((x, y, d, nu), {"coherence_min": 1.2}, "coherence threshold"),
    ]
    for args, kw, msg in cases:
        with pytest.raises(FitInputError, match=msg):
            estimate_soil(*args, **kw)
