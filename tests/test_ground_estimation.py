"""Analytic-experimental path on synthetic records and bad-record errors.

The records are an analytic Rayleigh-wave field generated here, independently of the project's
half-space code: a band-limited random source spectrum S(w) propagated as
``S(w) r^-n exp(-zeta w r / c_R) exp(-i w r / c_R)`` (exp(+i w t), numpy's inverse FFT) to the
two distances, with white noise added at a stated signal-to-noise ratio.
"""
from __future__ import annotations

import warnings

import numpy as np
import pytest

from frequency.ground.estimation import (
    GroundWarning,
    cross_spectra,
    fit_attenuation,
    fit_rayleigh_speed,
    frf_estimates,
    soil_from_fits,
)
from frequency.ground.measurements import Record, RecordError, read_record

C_R, ZETA, N_SPREAD = 180.0, 0.03, 0.5
R1, R2 = 8.0, 24.0
FS, T = 1000.0, 200.0


def rayleigh_field(distances, snr_db, seed=1, fs=FS, duration=T, band=(4.0, 120.0)):
    """Synthetic records of an analytic Rayleigh wave (see module docstring)."""
    rng = np.random.default_rng(seed)
    n = int(fs * duration)
    f = np.fft.rfftfreq(n, 1 / fs)
    src = rng.normal(size=f.size) + 1j * rng.normal(size=f.size)
    src[(f < band[0]) | (f > band[1])] = 0.0
    w = 2 * np.pi * f
    out = []
    for r in distances:
        spec = src * r ** -N_SPREAD * np.exp(-ZETA * w * r / C_R) * np.exp(-1j * w * r / C_R)
        x = np.fft.irfft(spec, n)
        noise = rng.normal(size=n) * x.std() * 10 ** (-snr_db / 20)
        out.append(Record(x + noise, fs, f"r={r}"))
    return out


@pytest.fixture(scope="module")
def records():
    """Synthetic near and far records, SNR 20 dB."""
    return rayleigh_field([R1, R2], snr_db=20.0)


def test_fits_recover_speed_damping_spreading(records):
    """Rayleigh speed, damping ratio and spreading exponent within 5 %."""
    x, y = records
    cs = cross_spectra(x, y, resolution_hz=0.5)
    with warnings.catch_warnings():
        warnings.simplefilter("error", GroundWarning)
        ray = fit_rayleigh_speed(cs, (R1, R2), fmin=8.0, fmax=100.0)
        att = fit_attenuation(cs, (R1, R2), ray, fmin=8.0, fmax=100.0)
    assert ray.speed == pytest.approx(C_R, rel=0.05)
    assert att.damping_ratio == pytest.approx(ZETA, rel=0.05)
    assert att.n == pytest.approx(N_SPREAD, rel=0.05)
    # the stated uncertainties are consistent with the actual errors (within 4 sigma)
    assert abs(ray.speed - C_R) < 4 * ray.speed_std + 1e-9
    assert abs(att.damping_ratio - ZETA) < 4 * att.damping_ratio_std + 0.002
    # stated n: fit of zeta alone
    att2 = fit_attenuation(cs, (R1, R2), ray, n=0.5, fmin=8.0, fmax=100.0)
    assert att2.damping_ratio == pytest.approx(ZETA, rel=0.05)
    assert not att2.n_fitted and att2.n_std == 0.0
    soil = soil_from_fits(ray, att, density=1800.0, poisson_ratio=0.25)
    assert soil["shear_wave_speed"] == pytest.approx(C_R / 0.91940, rel=0.05)
    assert soil["shear_modulus"] == pytest.approx(1800.0 * (C_R / 0.91940) ** 2, rel=0.1)


def test_estimators_and_paper_bias_under_output_noise():
    """H1 unbiased, S_yy/S_xx biased up by 1 + N/S under output noise."""
    # clean input, noisy output: H1 unbiased, S_yy/S_xx biased up by 1 + noise/signal
    x, y = rayleigh_field([R1, R2], snr_db=200.0, seed=3)
    rng = np.random.default_rng(7)
    noise = rng.normal(size=y.data.size) * y.data.std() * 10 ** (-6 / 20)  # SNR 6 dB
    yn = Record(y.data + noise, y.fs, "noisy")
    cs = cross_spectra(x, yn, resolution_hz=0.5)
    est = frf_estimates(cs)
    f = cs.f_hz
    band = (f > 10) & (f < 60)
    w = 2 * np.pi * f[band]
    true = (R1 / R2) ** N_SPREAD * np.exp(-ZETA * w * (R2 - R1) / C_R)
    # H1 is low only by the Welch time-delay bias (0.5 Hz: 2 s segments, delay 0.089 s)
    b = cs.delay_bias((R2 - R1) / C_R)
    assert 0.9 < b < 0.99
    h1_err = np.median(np.abs(est.h1[band]) / (b * true)) - 1
    assert abs(h1_err) < 0.01
    # identity |H|^2_paper = |H1| |H2| = |H1|^2 / gamma^2 and the upward bias
    assert np.allclose(est.h2_paper[band], np.abs(est.h1[band]) * np.abs(est.h2[band]))
    assert np.allclose(est.h2_paper[band], np.abs(est.h1[band]) ** 2 / est.coherence[band])
    bias = est.h2_paper[band] / true**2  # no delay bias: auto-spectra only
    snr_f = cs.syy[band] - noise.var() * 2 / FS  # signal part of S_yy (white noise PSD 2 var/fs)
    expected = 1 + (noise.var() * 2 / FS) / snr_f
    assert np.median(bias / expected) == pytest.approx(1.0, abs=0.05)
    assert np.median(bias) > 1.03 and bias[-5:].mean() > 1.1  # grows where the signal is weak


def test_near_field_warning():
    """k_R r1 small in the band issues a GroundWarning."""
    x, y = rayleigh_field([2.0, 6.0], snr_db=30.0, duration=60.0)
    cs = cross_spectra(x, y, resolution_hz=0.5)
    with pytest.warns(GroundWarning, match="k_R r1"):
        fit_rayleigh_speed(cs, (2.0, 6.0), fmin=5.0, fmax=100.0)


def test_bad_records():
    """Different lengths or rates, NaN, too short, bad distances: clear errors."""
    fs = 500.0
    a = Record(np.random.default_rng(0).normal(size=5000), fs, "a")
    with pytest.raises(RecordError, match="different lengths"):
        cross_spectra(a, Record(a.data[:-10], fs, "b"))
    with pytest.raises(RecordError, match="different sampling rates"):
        cross_spectra(a, Record(a.data, 400.0, "b"))
    bad = a.data.copy()
    bad[17] = np.nan
    with pytest.raises(RecordError, match="NaN"):
        cross_spectra(a, Record(bad, fs, "b"))
    with pytest.raises(RecordError, match="too short for the requested resolution"):
        cross_spectra(a, a, resolution_hz=0.05)
    cs = cross_spectra(a, a, resolution_hz=2.0)
    for dist in ((24.0, 8.0), (8.0, 8.0), (-1.0, 8.0)):
        with pytest.raises(RecordError, match="distances"):
            fit_rayleigh_speed(cs, dist)


def test_read_formats(tmp_path):
    """CSV with and without time column, .npy, WAV; reader errors."""
    rng = np.random.default_rng(2)
    data = rng.normal(size=1000)
    t = np.arange(data.size) / 250.0
    p = tmp_path / "r.csv"
    np.savetxt(p, np.column_stack([t, data]), delimiter=",", header="time,acc", comments="")
    rec = read_record(p)
    assert rec.fs == pytest.approx(250.0) and np.allclose(rec.data, data)
    with pytest.raises(RecordError, match="time column gives"):
        read_record(p, fs=200.0)
    p2 = tmp_path / "nt.csv"
    np.savetxt(p2, data[:, None], delimiter=",", header="acc", comments="")
    with pytest.raises(RecordError, match="give the sampling rate"):
        read_record(p2)
    assert read_record(p2, fs=250.0).fs == 250.0
    p3 = tmp_path / "x.npy"
    np.save(p3, data)
    assert np.allclose(read_record(p3, fs=100.0).data, data)
    from scipy.io import wavfile

    p4 = tmp_path / "x.wav"
    wavfile.write(p4, 800, (data / 8 * 32767).astype(np.int16))
    rec = read_record(p4, scale=8.0)
    assert rec.fs == 800 and np.allclose(rec.data, data, atol=1e-3)
    tt = t.copy()
    tt[5] = tt[4]
    p5 = tmp_path / "bad.csv"
    np.savetxt(p5, np.column_stack([tt, data]), delimiter=",", header="time,acc", comments="")
    with pytest.raises(RecordError, match="not strictly increasing"):
        read_record(p5)
    dn = data.copy()
    dn[3] = np.nan
    p6 = tmp_path / "nan.npy"
    np.save(p6, dn)
    with pytest.raises(RecordError, match="NaN"):
        read_record(p6, fs=100.0)
    with pytest.raises(RecordError, match="not found"):
        read_record(tmp_path / "missing.csv")
    with pytest.raises(RecordError, match="unknown record format"):
        (tmp_path / "a.xyz").write_text("1")
        read_record(tmp_path / "a.xyz")
