"""Statistics helpers of validation/ against closed forms and Monte-Carlo coverage."""
import numpy as np
import pytest
import scipy.signal

from validation import statistics as st

FS = 1000.0
DT = 1.0 / FS


def _process(rng, shape):
    """Gaussian records through a resonant 2nd-order filter; returns records and exact PSD."""
    f0, zeta = 80.0, 0.1
    b, a = scipy.signal.iirpeak(f0, 1 / (2 * zeta), fs=FS)
    x = scipy.signal.lfilter(b, a, rng.standard_normal(shape[:-1] + (shape[-1] + 2000,)), axis=-1)
    x = x[..., 2000:]
    f, h = scipy.signal.freqz(b, a, worN=8192, fs=FS)
    S = 2.0 * DT * np.abs(h) ** 2  # one-sided PSD of filtered unit white noise [1/Hz]
    return x, f, S


def test_equivalent_bandwidth_of_a_flat_band():
    """Equivalent bandwidth of a flat band."""
    f = np.linspace(0, 100, 1001)
    S = np.where((f >= 20) & (f <= 60), 3.0, 0.0)
    assert st.equivalent_bandwidth(f, S) == pytest.approx(40.0, rel=0.01)


def test_satterthwaite_interval_covers_95_percent():
    """Satterthwaite interval covers 95 percent."""
    rng = np.random.default_rng(1)
    M, N, n = 400, 10, 2048
    x, f, S = _process(rng, (M, N, n))
    true = np.sqrt(np.trapezoid(S, f))
    var = x.var(axis=-1)
    hit = 0
    for j in range(M):
        e = st.ensemble_sigma(var[j])
        hit += e.low <= true <= e.high
    assert 0.92 <= hit / M <= 0.98


def test_bandwidth_interval_covers_95_percent():
    """Bandwidth interval covers 95 percent."""
    rng = np.random.default_rng(2)
    M, N, n = 400, 4, 2048
    x, f, S = _process(rng, (M, N, n))
    true = np.sqrt(np.trapezoid(S, f))
    Be = st.equivalent_bandwidth(f, S)
    var = x.var(axis=-1)
    hits = [st.ensemble_sigma(var[j], bandwidth=Be, duration=n * DT).low <= true
            <= st.ensemble_sigma(var[j], bandwidth=Be, duration=n * DT).high for j in range(M)]
    assert 0.92 <= np.mean(hits) <= 0.98


def test_variance_of_variance_matches_bandwidth_formula():
    """Variance of variance matches bandwidth formula."""
    rng = np.random.default_rng(3)
    x, f, S = _process(rng, (3000, 2048))
    Be = st.equivalent_bandwidth(f, S)
    rel = x.var(axis=-1).std() / x.var(axis=-1).mean()
    assert rel == pytest.approx(1 / np.sqrt(Be * 2048 * DT), rel=0.08)


def test_required_duration_gives_target_width():
    """Required duration gives target width."""
    T = st.required_duration(0.015, 40.0)
    assert st.relative_halfwidth(2 * 40.0 * T) == pytest.approx(0.015, rel=1e-6)
    assert T == pytest.approx(1.959964**2 / (4 * 0.015**2 * 40.0), rel=0.01)


def test_welch_dof_closed_form():
    """Welch dof closed form."""
    # no overlap: exactly 2 K; Hann with 50 % overlap: rho = 1/6 for large segments
    assert st.welch_dof(256, 0, 7) == pytest.approx(14.0)
    K = 200
    expect = 2 * K / (1 + 2 * (1 - 1 / K) * (1 / 6) ** 2)
    assert st.welch_dof(4096, 2048, K) == pytest.approx(expect, rel=2e-3)


def test_welch_band_coverage_and_expectation():
    """Welch band coverage and expectation."""
    rng = np.random.default_rng(4)
    n, N, nper = 4096, 6, 512
    x, f, S = _process(rng, (N, n))
    W = st.ensemble_welch(list(x), FS, nper)
    Se = st.expected_welch(f, S, W.f_hz, FS, nper)
    lo, hi = st.chi2_band(Se, W.dof)
    band = (W.f_hz > 5) & (W.f_hz < 400)
    inside = (W.psd[band, 0] >= lo[band]) & (W.psd[band, 0] <= hi[band])
    assert 0.9 <= inside.mean() <= 0.99
    # the mean over many ensembles converges to the leakage-corrected expectation
    xm, _, _ = _process(rng, (200, n))
    Wm = st.ensemble_welch(list(xm), FS, nper)
    ratio = Wm.psd[band, 0] / Se[band]
    lo, hi = st.chi2_band(np.ones(1), Wm.dof, 0.999)
    assert abs(ratio.mean() - 1) < 0.005
    assert np.mean((ratio >= lo) & (ratio <= hi)) > 0.98


def test_mean_removal_weight_monte_carlo():
    """Mean removal weight monte carlo."""
    rng = np.random.default_rng(5)
    n = 256
    x, f, S = _process(rng, (4000, n))
    expect = np.trapezoid(S * st.mean_removal_weight(f, n, DT), f)
    assert x.var(axis=-1).mean() == pytest.approx(expect, rel=0.02)


def test_gaussian_loss_and_shape_statistics():
    """Gaussian loss and shape statistics."""
    assert st.gaussian_loss_fraction(1.0, 1.0) == pytest.approx(0.158655, rel=1e-5)
    rng = np.random.default_rng(6)
    g = rng.standard_normal((200000, 1))
    assert abs(st.skewness(g)[0]) < 0.02
    assert 4.0 < st.peak_factor(g)[0] < 5.5


def test_control_variate_covers_continuous_records():
    """Monte Carlo: the control-variate interval of filtered random-phase line profiles.

    Synthetic continuous-support records: a profile of lines off the window's grid (random
    phases, as generated), through a filter u1 (the "frequency domain", x) and through a filter
    u2 = u1 (1 + 4 % ripple) plus white noise (the "time domain", y). E x is known exactly
    (:func:`validation.statistics.expected_line_variance` with the mean-removal weight), E y
    too; the interval of 8 passages covers sqrt(E y) at its level and is far narrower than the
    plain interval.
    """
    rng = np.random.default_rng(7)
    dt, n, K, N, R, conf = 1e-3, 2000, 600, 8, 250, 0.95
    # five lines per 1/T bin (a profile period longer than the window), off the bin grid [Hz]
    f = (np.arange(1, K + 1) + 0.37) * 0.1
    P = 1e-8 / (1.0 + (f / 15.0) ** 2)
    g1 = 1.0 / np.abs(1.0 - (f / 40.0) ** 2 + 0.3j * f / 40.0) ** 2
    g2 = g1 * (1.0 + 0.04 * np.sin(f / 7.0))
    w = st.mean_removal_weight(f, n, dt)
    mu_x = float(st.expected_line_variance(P, g1[:, None], w)[0])
    s_noise = 0.05 * np.sqrt(mu_x)
    mu_y = float(st.expected_line_variance(P, g2[:, None], w)[0]) + s_noise**2 * (1 - 1 / n)
    t = dt * np.arange(n)
    C, S = np.cos(2 * np.pi * t[:, None] * f), np.sin(2 * np.pi * t[:, None] * f)
    phi = rng.uniform(0, 2 * np.pi, (K, R * N))
    a1, a2 = np.sqrt(2 * P * g1)[:, None], np.sqrt(2 * P * g2)[:, None]
    x_rec = C @ (a1 * np.cos(phi)) - S @ (a1 * np.sin(phi))
    y_rec = C @ (a2 * np.cos(phi)) - S @ (a2 * np.sin(phi)) \
        + s_noise * rng.standard_normal((n, R * N))
    x = x_rec.var(axis=0).reshape(R, N)
    y = y_rec.var(axis=0).reshape(R, N)
    assert x.mean() == pytest.approx(mu_x, rel=0.01)  # the expectation is exact
    cover, width, plain = 0, [], []
    for i in range(R):
        e = st.control_variate_sigma(y[i], x[i], mu_x, conf)
        cover += e["low"] ** 2 <= mu_y <= e["high"] ** 2
        width.append((e["high"] - e["low"]) / e["sigma"])
        p = st.ensemble_sigma(y[i], conf)
        plain.append((p.high - p.low) / p.sigma)
    assert 0.91 <= cover / R <= 0.98
    assert np.median(width) < 0.2 * np.median(plain)
