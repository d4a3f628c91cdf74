"""The discrete-support comparison's band limit and end guard (``validation.periodic``).

Hand-computed references: the cosine taper over the last tenth of the band (1 below 0.9 f_top,
1/2 at 0.95 f_top, 0 at f_top), the guard 2.5/B; the steady state of the Hill system to one
sinusoid above the top of the band (:func:`frequency.moving_periodic.sideband_response`, a
different solve from the filter's transfers): its sidebands inside the band must come through
the time-periodic filter, as the passage sees them (the filter used to band-limit its input and
returned nothing there).
"""
import sys
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from validation import periodic
from validation.pipeline import _with_support
from validation.prediction import band_taper
from validation.records import PassageRecord

import frequency

sys.path.insert(0, str(Path(__file__).parent))
import periodic_helpers  # noqa: E402


def test_taper_within_the_band_even_where_the_roughness_reaches_past_it():
    """Taper over the last tenth with ``within``; the default leaves a brickwall.

    f = 1..500 Hz, roughness over the whole band (the two-axle wagon's at 40 m/s): within ->
    1 to 450 Hz, 1/2 at 475, 0 at 500; default -> ones to the top.
    """
    f = np.arange(1.0, 501.0)
    psd = np.ones_like(f)  # the roughness covers the whole band (and beyond)
    w = band_taper(f, psd, within=True)
    assert np.all(w[f <= 450.0] == 1.0)
    assert w[f == 475.0][0] == pytest.approx(0.5, abs=1e-12)
    assert w[-1] == pytest.approx(0.0, abs=1e-12)
    assert np.all(band_taper(f, psd) == 1.0)  # without: no taper at all
    low = np.where(f <= 200.0, 1.0, 0.0)  # roughness to 200 Hz: both start at 450 Hz
    assert np.array_equal(band_taper(f, low), band_taper(f, low, within=True))


def test_end_guard_is_two_and_a_half_taper_widths():
    """Guard 2.5/B: B = 50 Hz (500 Hz band) -> 0.05 s, B = 10 Hz -> 0.25 s; no taper refused."""
    for top, guard in ((500.0, 0.05), (100.0, 0.25)):
        f = np.arange(1.0, top + 1.0)
        w = band_taper(f, np.ones_like(f), within=True)
        pred = SimpleNamespace(f_hz=f, band_limit=lambda g, f=f, w=w: np.interp(g, f, w))
        assert periodic.end_guard(pred) == pytest.approx(guard, rel=1e-12)
    f = np.arange(1.0, 501.0)
    flat = SimpleNamespace(f_hz=f, band_limit=lambda g: np.ones_like(g))
    with pytest.raises(ValueError, match="no taper"):
        periodic.end_guard(flat)


def test_trim_end_cuts_records_and_predictions_alike():
    """1000 samples of 1e-3 s, guard 0.05 s -> 950 samples; a guard eating the window refused."""
    t = 1e-3 * np.arange(1000)
    rec = PassageRecord(index=0, seed=0, t=t, t_eval=0.5, wheel={"Q": np.arange(1000.0)[:, None]},
                        speed=20.0, wheel_positions=np.zeros(1), static_loads=np.ones(1),
                        info={})
    recs, fd = periodic.trim_end([rec], [{"Q": np.arange(1000.0)[:, None] * 2}], 0.05)
    assert recs[0].t.size == 950 and recs[0].wheel["Q"][-1, 0] == 949.0
    assert fd[0]["Q"].shape == (950, 1) and fd[0]["Q"][-1, 0] == 1898.0
    assert recs[0].t_eval == 0.5 and np.count_nonzero(recs[0].window) == 450
    with pytest.raises(ValueError, match="end guard 0.6 s"):
        periodic.trim_end([rec], [{}], 0.6)


@pytest.fixture(scope="module")
def small_pred():
    """One-axle, discrete, 40 m/s: the moving periodic model on a 4 s FFT grid to 300 Hz."""
    sc = _with_support(frequency.load_scenario("one_axle_uic60"), "discrete")
    sc = sc.model_copy(update={"speed": 40.0})
    return periodic_helpers.small_prediction(sc, ["Q", "Q1"], 360)


def test_roughness_above_the_band_comes_through_its_sidebands(small_pred):
    """Roughness above the band reaches the band's output through the sidebands, as in the TD.

    A sinusoid at f0 = f_out + v/d = 326 Hz, above the 300 Hz band (f_out a transfer-grid point
    near 260 Hz, below the taper): the filter's output = the Hill steady state's components at
    f0 + n v/d inside the band, times the band limit there, within 0.5 % over 1.5-2.5 s of the
    3 s record. The in-band part is 1.7 % (Q) and 6 % (Q1) of the direct response: with the input
    band-limited the filter returned nothing (error 1). Over 1.5-3 s the record's end rings back
    through the band limit (the direct response above the band): error 1.2 (Q), 0.26 (Q1), what
    :func:`validation.periodic.end_guard` cuts.
    """
    pred = small_pred
    fs = pred.passing_hz
    f_out = float(pred.f_grid[np.argmin(np.abs(pred.f_grid - 260.0))])
    f0 = f_out + fs
    assert f0 > pred.f_hz[-1] + 20.0
    A = 1e-4
    t, y, X, n = periodic_helpers.sinusoid_through_filter(pred, f0, ("Q", "Q1"), A)
    lim = pred.band_limit(np.abs(f0 + n * fs))
    inside = (t > 1.5) & (t < 2.5)
    to_end = t > 1.5
    for q in ("Q", "Q1"):
        comp = A * X[q][0, :, 0]
        assert np.abs(comp * lim).sum() > 0.01 * np.abs(comp).max(), q
        ref = np.imag(np.exp(2j * np.pi * f0 * t) * (np.exp(2j * np.pi * np.outer(t, n * fs))
                                                      @ (comp * lim)))

        def err(w, q=q, ref=ref):
            return np.sqrt(np.mean((y[q][w, 0] - ref[w]) ** 2) / np.mean(ref[w] ** 2))

        assert err(inside) < 5e-3, (q, err(inside))
        assert err(to_end) > 0.1, (q, err(to_end))
