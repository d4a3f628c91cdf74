"""Track-to-ground transfer with synthetic force spectra, footprint averaging, levels."""
from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from frequency.ground.footprint import footprint_green, gauss_rectangle
from frequency.ground.halfspace import GreenInterpolator, Soil
from frequency.ground.levels import (
    KB_F0,
    V_REF,
    band_powers,
    kb_eff,
    kb_weighting,
    level_db,
    rms,
    third_octave_bands,
    third_octave_levels,
)
from frequency.ground.track_to_ground import (
    RAIL_SEATS,
    passage_positions,
    passage_psd,
    predict,
    psd_from_sleeper_displacement,
    sleeper_to_surface_frf,
    source_sleepers,
)
from frequency.scenario.ground import GroundSection

SOIL = Soil(160.0, 1800.0, poisson_ratio=0.3, shear_damping=0.03, compression_damping=0.03)


# ------------------------------------------------------------------------------- footprint
def _corner_integral(a, b):
    """int_0^a int_0^b dx dy / sqrt(x^2 + y^2) (closed form)."""
    return a * np.arcsinh(b / a) + b * np.arcsinh(a / b)


def test_footprint_static_against_closed_form_rectangle():
    """Footprint quadrature vs the closed-form static rectangle (Love 1929)."""
    # static (Boussinesq) displacement outside a uniformly loaded rectangle, by superposition
    # of corner rectangles (Love 1929): the footprint quadrature must reproduce it
    length, width = 2.6, 0.3
    c = (1 - SOIL.nu) / (2 * np.pi * SOIL.mu)

    def static(f, r):
        return c / r + 0 * f

    for xs, yr in ((0.0, 3.0), (1.2, 2.0), (-4.0, 8.0)):
        got = footprint_green(static, [1.0], [xs], [yr], length, width, k_max=20.0)[0, 0, 0]
        # receiver at (0, yr); rectangle x in xs +- width/2, y in +- length/2 (receiver outside)
        x1, x2 = xs - width / 2, xs + width / 2
        y1, y2 = yr - length / 2, yr + length / 2

        def signed(x, y):
            return np.sign(x) * np.sign(y) * _corner_integral(abs(x), abs(y)) if x and y else 0.0

        total = signed(x2, y2) - signed(x1, y2) - signed(x2, y1) + signed(x1, y1)
        exact = c * total / (length * width)
        assert got.real == pytest.approx(exact, rel=1e-6)


def test_footprint_tends_to_point_load_and_converges():
    """Small footprint = point load; Gauss order converged; receiver inside rejected."""
    table = GreenInterpolator(SOIL, a0_max=2 * np.pi * 100 * 30 / 160)
    f = np.array([5.0, 40.0, 100.0])
    small = footprint_green(table, f, [0.0], [20.0], 1e-3, 1e-3, k_max=4.0)[:, 0, 0]
    assert np.allclose(small, table(f, 20.0), rtol=1e-5)
    k = 2 * np.pi * 100 / 160
    g1 = footprint_green(table, f, [0.0, 3.0], [6.0], 2.6, 0.26, k_max=k)
    g2 = footprint_green(table, f, [0.0, 3.0], [6.0], 2.6, 0.26, k_max=3 * k)
    assert np.max(np.abs(g1 - g2) / np.abs(g2)) < 1e-4
    with pytest.raises(ValueError, match="outside the sleeper footprint"):
        footprint_green(table, f, [0.0], [1.0], 2.6, 0.26, k_max=k)
    x, y, w = gauss_rectangle(2.0, 0.5, 3, 2)
    assert w.sum() == pytest.approx(1.0) and np.abs(x).max() < 0.25 and np.abs(y).max() < 1.0


# ---------------------------------------------------------------------------- line of sources
def _brute_force(gfun, f, a, u, s_r, spacing, positions, y):
    """Explicit loops: average over positions of S_r |sum_i g(x_i) u_i|^2."""
    out = np.zeros((f.size, y.size))
    for s in positions:
        acc = np.zeros((f.size, y.size), dtype=complex)
        for i, ai in enumerate(a):
            xk = spacing * np.rint((s - ai) / spacing)
            acc += gfun(xk)[:, :] * u[:, i][:, None]
        out += s_r[:, None] * np.abs(acc) ** 2
    return out / len(positions)


def test_passage_psd_matches_explicit_sum_and_correlation_options():
    """Vectorised passage sum vs explicit loops; coherent and incoherent wheels."""
    rng = np.random.default_rng(0)
    f = np.linspace(2.0, 80.0, 12)
    y = np.array([5.0, 12.0])
    a = np.array([0.0, 2.8, 10.3, 13.1])
    spacing = 0.6
    u = rng.normal(size=(f.size, a.size)) + 1j * rng.normal(size=(f.size, a.size))
    s_r = rng.uniform(0.5, 2.0, f.size)
    s_ff = s_r[:, None, None] * u[:, :, None] * np.conj(u[:, None, :])  # E[F_i conj F_j]
    pos = passage_positions(a, spacing, margin=1.2)
    xk, idx = source_sleepers(a, pos, spacing)
    table = GreenInterpolator(SOIL, a0_max=2 * np.pi * 80 * 25 / 160)
    gfp = footprint_green(table, f, xk, y, 2.6, 0.26, k_max=2 * np.pi * 80 / 160)

    def gfun(x):
        return gfp[:, int(np.argmin(np.abs(xk - x))), :]

    ref = _brute_force(gfun, f, a, u, s_r, spacing, pos, y)
    got = passage_psd(gfp, idx, s_ff, "cross_spectral")
    assert np.allclose(got, ref, rtol=1e-10)
    inc = passage_psd(gfp, idx, s_ff, "incoherent")
    ref_inc = sum(_brute_force(gfun, f, a[i:i + 1], u[:, i:i + 1], s_r, spacing, pos, y)
                  for i in range(a.size))
    assert np.allclose(inc, ref_inc, rtol=1e-10)
    # two coherent equal wheels on one sleeper: 4x one wheel; incoherent: 2x
    a2 = np.array([0.0, 0.0])
    pos2 = passage_positions(a2, spacing)
    xk2, idx2 = source_sleepers(a2, pos2, spacing)
    g2 = footprint_green(table, f, xk2, y, 2.6, 0.26, k_max=2 * np.pi * 80 / 160)
    one = np.ones((f.size, 1, 1))
    both = np.ones((f.size, 2, 2))
    single = passage_psd(g2, idx2[:, :1], one)
    assert np.allclose(passage_psd(g2, idx2, both), 4 * single)
    assert np.allclose(passage_psd(g2, idx2, both, "incoherent"), 2 * single)
    with pytest.raises(ValueError, match="correlation"):
        passage_psd(g2, idx2, both, "partial")


def test_eq31_equals_force_form():
    """|H|^2 S_v2 (eq. 3.1) equals |2 G|^2 S_Q2."""
    # synthetic support: Q2 = K_b v2 with K_b = k + i w c per half sleeper
    f = np.linspace(1.0, 200.0, 50)
    w = 2 * np.pi * f
    kb = 4.94e7 * 1.3 + 1j * w * 2.3e4 * 1.3
    v2 = 1e-4 / (1 + 1j * f / 30.0)            # v2 per unit roughness [m/m]
    q2 = kb * v2
    s_r = 1e-7 / f**2
    table = GreenInterpolator(SOIL, a0_max=2 * np.pi * 200 * 26 / 160)
    gfp = footprint_green(table, f, [0.0], [8.0, 24.0], 2.6, 0.26, k_max=2 * np.pi * 200 / 160)
    h = sleeper_to_surface_frf(gfp[:, 0, :], q2, v2)
    s_eq31 = psd_from_sleeper_displacement(h, np.abs(v2) ** 2 * s_r)
    s_force = np.abs(RAIL_SEATS * gfp[:, 0, :]) ** 2 * (np.abs(q2) ** 2 * s_r)[:, None]
    assert np.allclose(s_eq31, s_force, rtol=1e-12)
    # and the passage form for one wheel standing on its sleeper reduces to the same
    idx = np.zeros((1, 1), dtype=int)
    s_ff = RAIL_SEATS**2 * (np.abs(q2) ** 2 * s_r)[:, None, None]
    assert np.allclose(passage_psd(gfp, idx, s_ff), s_force, rtol=1e-12)


def _fake_result(f, a, spacing=0.6):
    rng = np.random.default_rng(4)
    w = 2 * np.pi * f
    kb = 6e7 + 1j * w * 3e4
    v2 = (1e-3 / (1 + 1j * f / 40.0))[:, None] * np.exp(-1j * w[:, None] * a[None, :] / 20.0)
    v2 = v2 * (1 + 0.1 * rng.normal(size=a.size))[None, :]
    q2 = kb[:, None] * v2
    s_r = 1e-6 / (1 + f) ** 2

    def quantity(name):
        ph = {"Q2": q2, "v2": v2}[name]
        return SimpleNamespace(phasor=ph, psd=s_r[:, None] * np.abs(ph) ** 2)

    def psd_matrix(name):
        ph = quantity(name).phasor
        return s_r[:, None, None] * ph[:, :, None] * np.conj(ph[:, None, :])

    return SimpleNamespace(f_hz=f, wheel_positions=a, sleeper_spacing=spacing, speed=20.0,
                           quantity=quantity, psd_matrix=psd_matrix, roughness_psd=s_r)


def test_predict_with_synthetic_result():
    """predict() on a synthetic result: derivatives, decay, eq. 3.1 column."""
    f = np.linspace(0.5, 300.0, 300)
    res = _fake_result(f, np.array([0.0, 2.8, 10.3, 13.1]))
    g = GroundSection(shear_wave_speed=160.0, poisson_ratio=0.3, density=1800.0,
                      distances=[6.0, 12.0, 30.0], max_hz=200.0,
                      source_model="single_sleeper_eq31", footprint_pressure="uniform")
    p = predict(res, g, sleeper_length=2.6)
    assert p.f_hz[0] >= 1.0 and p.f_hz[-1] <= 200.0
    w2 = (2 * np.pi * p.f_hz[:, None]) ** 2
    assert np.allclose(p.psd_v, w2 * p.psd_w) and np.allclose(p.psd_a, w2**2 * p.psd_w)
    v = p.rms()["velocity"]
    assert np.all(np.diff(v) < 0)  # decays with distance
    assert np.all(p.rms()["kb_eff"] <= v)
    # eq. 3.1 with the leading wheel's v2 equals |2 G|^2 S_Q2 of that wheel
    sq2 = res.quantity("Q2").psd[(f >= 1.0) & (f <= 200.0), 0]
    assert np.allclose(p.psd_w_eq31, np.abs(2 * p.green_footprint) ** 2 * sq2[:, None])
    bands = p.third_octaves()["velocity"]
    assert bands["level"].shape == (bands["centre"].size, 3)


# ---------------------------------------------------------------------------------- levels
def test_levels_against_closed_forms():
    """rms, band powers, band labels, levels and KB against closed forms."""
    f = np.linspace(1.0, 300.0, 3000)
    s0 = 2e-12
    s = np.full_like(f, s0)
    assert rms(f, s) == pytest.approx(np.sqrt(s0 * 299.0))
    assert level_db(1e-3, V_REF) == pytest.approx(120.0)
    b = third_octave_bands(1.0, 300.0)
    assert np.allclose(b["nominal"][:12],
                       [1.25, 1.6, 2.0, 2.5, 3.15, 4.0, 5.0, 6.3, 8.0, 10.0, 12.5, 16.0])
    assert b["nominal"][-1] == 250.0 and np.allclose(b["centre"] / b["nominal"], 1, atol=0.03)
    assert np.allclose(b["upper"] / b["lower"], 10 ** 0.1)
    bp = band_powers(f, s, b["lower"], b["upper"])
    assert np.allclose(bp, s0 * (b["upper"] - b["lower"]))
    # a narrow peak at 50 Hz lies entirely in the 50 Hz band
    peak = np.exp(-0.5 * ((f - 50.0) / 0.5) ** 2)
    lv = third_octave_levels(f, peak, 1.0)
    i50 = int(np.argmin(np.abs(lv["centre"] - 50.0)))
    assert lv["rms"][i50] ** 2 == pytest.approx(np.trapezoid(peak, f), rel=1e-6)
    # KB weighting: -3 dB at 5.6 Hz, and the weighted rms of a flat PSD in closed form
    assert kb_weighting(KB_F0) == pytest.approx(2 ** -0.5)
    exact = s0 * ((300 - 1) - KB_F0 * (np.arctan(300 / KB_F0) - np.arctan(1 / KB_F0)))
    assert kb_eff(f, s) == pytest.approx(np.sqrt(exact), rel=1e-6)
    with pytest.raises(ValueError, match="finite"):
        rms(f, -s)
