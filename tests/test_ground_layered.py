"""Layered soil (global-matrix kernel, lifted-path wavenumber integration) against limits."""
from __future__ import annotations

import numpy as np
import pytest

from frequency.ground.halfspace import Soil, surface_green
from frequency.ground.layered import Layer, layered_surface_green, surface_kernel

SOFT = Soil(120.0, 1800.0, poisson_ratio=0.33, shear_damping=0.03, compression_damping=0.03)
STIFF = Soil(250.0, 1950.0, poisson_ratio=0.3, shear_damping=0.02, compression_damping=0.02)


def _halfspace_kernel(k, soil, omega):
    """-(1/(2 pi mu*)) k_s^2 nu_p / F(k), written independently (Lamb 1904)."""
    mu = soil.mu_complex
    ks2 = soil.density * omega**2 / mu
    m_star = soil.density * soil.cp**2 * (1 + 2j * soil.compression_damping)
    kp2 = soil.density * omega**2 / m_star
    nup, nus = np.sqrt(k * k - kp2), np.sqrt(k * k - ks2)
    f = (2 * k * k - ks2) ** 2 - 4 * k * k * nup * nus
    return -(1 / (2 * np.pi * mu)) * ks2 * nup / f


def test_kernel_homogeneous_stack_equals_lamb_kernel():
    """Empty stack and stacks of identical layers reproduce the half-space kernel exactly."""
    omega = 2 * np.pi * 30.0
    k = np.array([0.01, 0.3, 1.0, 1.5, 3.0, 20.0, 300.0]) + 0j
    ref = _halfspace_kernel(k, SOFT, omega)
    for stack in ([], [Layer(2.0, SOFT)], [Layer(0.5, SOFT), Layer(7.0, SOFT)]):
        got = surface_kernel(k, stack, SOFT, omega)
        assert np.allclose(got, ref, rtol=1e-10, atol=0), stack
    g = layered_surface_green([Layer(3.0, SOFT)], SOFT, [5.0, 40.0], [4.0, 20.0])
    assert np.allclose(g, surface_green(SOFT, [5.0, 40.0], [4.0, 20.0]), rtol=1e-10)


def test_thin_layer_tends_to_underlying_halfspace():
    """A soft layer h << wavelength: error vs the stiff half-space falls linearly with h."""
    f, r = [3.0], [4.0, 12.0, 30.0]
    ref = surface_green(STIFF, f, r)
    e = [np.abs(layered_surface_green([Layer(h, SOFT)], STIFF, f, r) / ref - 1).max()
         for h in (0.4, 0.1)]
    assert e[1] < 5e-3, e  # measured 3.5e-3 at h = 0.1 m (k_s h = 0.016)
    assert 3.0 < e[0] / e[1] < 5.0, e  # first order in h


def test_thick_damped_layer_tends_to_top_halfspace():
    """Reflections from a deep interface die out (damping): the top half-space remains."""
    damped = Soil(120.0, 1800.0, poisson_ratio=0.33, shear_damping=0.05,
                  compression_damping=0.05)
    f, r = [20.0, 60.0], [4.0, 12.0, 30.0]
    ref = surface_green(damped, f, r)
    e40 = np.abs(layered_surface_green([Layer(40.0, damped)], STIFF, f, r) / ref - 1).max()
    e80 = np.abs(layered_surface_green([Layer(80.0, damped)], STIFF, f, r) / ref - 1).max()
    assert e80 < 2e-3 and e80 < e40 / 5, (e40, e80)


def test_bratislava_profile_converges_and_elastic_limit():
    """Sandy loam 3.5 m over gravel sand: node-count convergence; elastic = tiny-damping limit."""
    loam = Soil(180.0, 1850.0, poisson_ratio=0.33, shear_damping=0.03, compression_damping=0.03)
    gravel = Soil(300.0, 2000.0, poisson_ratio=0.3, shear_damping=0.02, compression_damping=0.02)
    f, r = [4.0, 25.0, 80.0], [8.0, 24.0]
    g1 = layered_surface_green([Layer(3.5, loam)], gravel, f, r)
    g2 = layered_surface_green([Layer(3.5, loam)], gravel, f, r, accuracy=2.0)
    assert np.max(np.abs(g1 - g2) / np.abs(g2)) < 1e-6
    # the stiffer substratum lowers the low-frequency response against the loam half-space
    assert np.abs(g1[0]).max() < np.abs(surface_green(loam, f, r)[0]).min()
    el = [Soil(180.0, 1850.0, poisson_ratio=0.33), Soil(300.0, 2000.0, poisson_ratio=0.3)]
    tiny = [Soil(180.0, 1850.0, poisson_ratio=0.33, shear_damping=1e-5,
                 compression_damping=1e-5),
            Soil(300.0, 2000.0, poisson_ratio=0.3, shear_damping=1e-5, compression_damping=1e-5)]
    ge = layered_surface_green([Layer(3.5, el[0])], el[1], f, r)
    gt = layered_surface_green([Layer(3.5, tiny[0])], tiny[1], f, r)
    assert np.all(np.isfinite(ge))
    assert np.max(np.abs(ge - gt) / np.abs(gt)) < 2e-3


def test_layer_errors():
    """Bad thickness or frequencies give clear errors."""
    with pytest.raises(ValueError, match="thickness"):
        Layer(0.0, SOFT)
    with pytest.raises(ValueError, match="> 0"):
        layered_surface_green([Layer(1.0, SOFT)], STIFF, [0.0], [5.0])


def test_real_axis_table_matches_lifted_path():
    """Passage table (real axis, damped poles, Chebyshev panels) vs the lifted-path integration."""
    from frequency.ground.layered import LayeredGreenTable

    loam = Soil(180.0, 1850.0, poisson_ratio=0.33, shear_damping=0.03, compression_damping=0.03)
    gravel = Soil(300.0, 2000.0, poisson_ratio=0.3, shear_damping=0.02, compression_damping=0.02)
    f = np.array([2.0, 8.0, 25.0, 80.0, 200.0])
    r = np.array([6.7, 11.3, 24.0, 29.5])
    ref = layered_surface_green([Layer(3.5, loam)], gravel, f, r)
    tab = LayeredGreenTable([Layer(3.5, loam)], gravel, f, r_min=6.0, r_max=30.0)
    err = np.abs(tab(f[:, None], r[None, :]) - ref) / np.abs(ref)
    assert err.max() < 1e-5, err.max()  # measured 9.7e-8 (the old cubic spline 1.1e-4)
    with pytest.raises(ValueError, match="outside the table"):
        tab(f[:1], [40.0])
    with pytest.raises(ValueError, match="damping ratios >= 0.005"):
        LayeredGreenTable([Layer(3.5, Soil(180.0, 1850.0, poisson_ratio=0.33))], gravel, f,
                          6.0, 30.0)


def test_ground_command_with_layers(tmp_path, capsys):
    """`railmbs ground` with [[ground.layers]]; bad layer input gives a one-line error."""
    import json

    from railmbs_cli.main import main

    layer = ("ground.layers=[{thickness=3.5, shear_wave_speed=180.0, poisson_ratio=0.33, "
             "density=1850.0, shear_damping=0.03, compression_damping=0.03}]")
    base = ["ground", "-o", str(tmp_path), "--no-figures", "--set", "frequency.count=256",
            "--set", "ground.max_hz=60.0", "--set", "ground.shear_wave_speed=300.0"]
    # the moving-load part on the layers: test_ground_moving_layered.py (slow)
    base.append("--no-moving")
    assert main(base + ["--set", layer]) == 0
    s = json.loads((tmp_path / "summary.json").read_text())
    assert s["assumptions"]["soil_model"] == "1 layer(s) over a half-space"
    assert 0 < s["assumptions"]["layered_table_error_estimate"] <= 1e-6
    assert s["warnings"] == []
    layered_v = s["rms"]["velocity_m_s"]
    assert main(base) == 0
    stiff_v = json.loads((tmp_path / "summary.json").read_text())["rms"]["velocity_m_s"]
    assert layered_v[0] > stiff_v[0]  # the soft top layer raises the response
    bad = layer.replace("poisson_ratio=0.33", "poisson_ratio=0.33, compression_wave_speed=400.0")
    capsys.readouterr()
    assert main(base + ["--set", bad]) == 2
    assert "ground.layers.0" in capsys.readouterr().err


def test_ground_command_warns_when_the_layered_table_misses_its_tolerance(tmp_path, capsys,
                                                                          monkeypatch):
    """Degree 4, panels far too wide, no bisection: the estimate exceeds tol and is reported."""
    import json

    import frequency.ground.layered as layered
    from railmbs_cli.main import main

    monkeypatch.setattr(layered, "_panel_argument", lambda tol: 200.0)
    monkeypatch.setattr(layered, "_TABLE_MAX_SPLITS", 0)
    monkeypatch.setattr(layered, "_TABLE_DEGREE", 4)
    layer = ("ground.layers=[{thickness=3.5, shear_wave_speed=180.0, poisson_ratio=0.33, "
             "density=1850.0, shear_damping=0.03, compression_damping=0.03}]")
    assert main(["ground", "-o", str(tmp_path), "--no-figures", "--set", "frequency.count=256",
                 "--set", "ground.max_hz=60.0", "--set", "ground.shear_wave_speed=300.0",
                 "--set", layer]) == 0
    s = json.loads((tmp_path / "summary.json").read_text())
    assert s["assumptions"]["layered_table_error_estimate"] > 1e-6
    assert any("interpolation error estimate" in w for w in s["warnings"])
    assert "warning: layered soil table: interpolation error estimate" in capsys.readouterr().err


LOAM = Soil(180.0, 1850.0, poisson_ratio=0.33, shear_damping=0.03, compression_damping=0.03)
GRAVEL = Soil(300.0, 2000.0, poisson_ratio=0.3, shear_damping=0.02, compression_damping=0.02)
CLAY = Soil(100.0, 1700.0, poisson_ratio=0.45, shear_damping=0.04, compression_damping=0.04)
MEDIUM = Soil(200.0, 1900.0, poisson_ratio=0.3, shear_damping=0.025, compression_damping=0.025)
ROCK = Soil(600.0, 2300.0, poisson_ratio=0.25, shear_damping=0.01, compression_damping=0.01)
# (layers, half-space, interference minima of |G| along r: (f [Hz], r [m]), |G| < 0.1 |G_top|)
TABLE_CASES = {
    "soft 3 m over stiff": ([Layer(3.0, SOFT)], STIFF, [(10.0, 28.36), (72.0, 50.68)]),
    "loam 3.5 m over gravel": ([Layer(3.5, LOAM)], GRAVEL, [(128.0, 36.23), (228.0, 27.76)]),
    "clay 2 m, medium 5 m over rock": ([Layer(2.0, CLAY), Layer(5.0, MEDIUM)], ROCK,
                                       [(48.0, 26.47), (76.0, 18.65)]),
}


@pytest.mark.parametrize("case", list(TABLE_CASES))
def test_layered_table_off_grid_against_lifted_path(case):
    """LayeredGreenTable over 1-250 Hz and its whole range 0.9-65.3 m, interference minima too.

    Reference: :func:`layered_surface_green` (lifted path, no interpolation). Metric
    ``|G_tab - G| / max(|G|, |G_top|)`` (``G_top``: the top layer as a half-space): the pointwise
    relative error where ``|G| >= |G_top|``, else relative to the field that cancels at an
    interference minimum. The old cubic spline (lambda_s/12 grid) gave 2.6e-3 to 7.2e-3 in this
    metric (at 3 Hz), 1.2e-3 to 3.0e-2 pointwise at the minima. Measured now: <= 6.8e-6, all of
    it from the top half-space's GreenInterpolator at 100-250 Hz beyond 45 m, values < 1.4e-6 of
    the row's largest (the Chebyshev part alone <= 7e-8); <= 1.8e-6 pointwise at the minima.
    """
    from frequency.ground.layered import LayeredGreenTable

    layers, hs, minima = TABLE_CASES[case]
    fm, rm = np.array(minima).T
    f = np.array([1.0, 3.0, 10.0, 30.0, 100.0, 250.0])
    tab = LayeredGreenTable(layers, hs, np.union1d(f, fm), r_min=1.0, r_max=64.0)
    rng = np.random.default_rng(21)
    r = np.sort(np.concatenate([rng.uniform(1.0, 64.0, 30), [0.9, 64 * 1.02]]))
    ref = layered_surface_green(layers, hs, f, r)
    top = surface_green(layers[0].soil, f, r)
    got = tab(f[:, None], r[None, :])
    err = np.abs(got - ref) / np.maximum(np.abs(ref), np.abs(top))
    assert err.max() < 3e-5, (err.max(), f[err.max(axis=1).argmax()])
    assert np.all(np.abs(got - ref) <= 1e-6 * np.abs(ref).max(axis=1, keepdims=True))
    ref_m = np.array([layered_surface_green(layers, hs, [a], [b])[0, 0] for a, b in minima])
    top_m = np.array([surface_green(layers[0].soil, [a], [b])[0, 0] for a, b in minima])
    assert np.all(np.abs(ref_m) < 0.1 * np.abs(top_m))  # the points do probe minima
    pointwise = np.abs(tab(fm, rm) - ref_m) / np.abs(ref_m)
    assert pointwise.max() < 1e-4, pointwise
    assert tab.error_estimate.max() <= tab.tol


def test_layered_table_tolerance_is_met_and_warned_when_not():
    """A looser tol gives fewer samples and still meets tol; an unreachable tol warns."""
    from frequency.ground.layered import LayeredGreenTable

    layers, hs, _ = TABLE_CASES["soft 3 m over stiff"]
    f = np.array([8.0, 60.0, 200.0])
    r = np.linspace(4.0, 32.0, 41) + 0.0137
    ref = layered_surface_green(layers, hs, f, r)
    scale = np.maximum(np.abs(ref), np.abs(surface_green(SOFT, f, r)))
    samples = []
    for tol in (1e-3, 1e-6):
        tab = LayeredGreenTable(layers, hs, f, 4.0, 32.0, tol=tol)
        err = np.abs(tab(f[:, None], r[None, :]) - ref) / scale
        assert err.max() <= tol and tab.error_estimate.max() <= tol, (tol, err.max())
        samples.append(tab.samples.sum())
    assert samples[0] < 0.8 * samples[1], samples
    # below the rounding floor of the wavenumber sums (1e-15 is reached: 2.3e-16 at 8 Hz)
    with pytest.warns(UserWarning, match="interpolation error estimate"):
        tab = LayeredGreenTable(layers, hs, f[:1], 4.0, 32.0, tol=1e-18)
    assert tab.error_estimate.max() > 1e-18
    with pytest.raises(ValueError, match="tol"):
        LayeredGreenTable(layers, hs, f, 4.0, 32.0, tol=0.0)
    with pytest.raises(ValueError, match="increasing"):
        LayeredGreenTable(layers, hs, f[::-1], 4.0, 32.0)


def test_layered_table_outer_form_equals_pointwise():
    """The per-frequency path for outer-product arguments equals the general sorted path.

    footprint_green asks in the outer form; same arithmetic, other ordering (1e-15).
    """
    from frequency.ground.layered import LayeredGreenTable

    layers, hs, _ = TABLE_CASES["loam 3.5 m over gravel"]
    f = np.array([3.0, 40.0, 150.0])
    tab = LayeredGreenTable(layers, hs, f, 5.0, 40.0)
    r = np.random.default_rng(3).uniform(5.0, 40.0, (4, 3, 5))
    outer = tab(f[:, None, None, None], r[None])
    fb, rb = np.broadcast_arrays(f[:, None, None, None], r[None])
    flat = tab(fb.ravel(), rb.ravel()).reshape(fb.shape)
    assert np.abs(outer - flat).max() <= 1e-15 * np.abs(flat).max()
    # frequencies along the last axis
    across = tab(f[None, :], r[:, 0, 0][:, None])
    assert np.abs(across - outer[:, :, 0, 0].T).max() <= 1e-15 * np.abs(across).max()
