"""Sigmas from a converged quadrature, independent of the output grid (issue 10, part 1).

Reference: the same model (the same rail and sleeper modes, fixed) written on 32768 log-spaced
frequencies over the roughness band and integrated by the trapezoidal rule, a second method
written for the test (converged to ~1e-7 here; the old sigmas, the trapezoid over the 2048-point
linear output grid, were 0.4-61 % off it).
"""
import json

import numpy as np
import pytest
import scipy.integrate

import frequency
from frequency import roughness as frough
from frequency.outputs import SCHEMA_VERSION

SCENARIOS = ["skoda_e699_r65_sb8", "two_axle_uic60", "one_axle_uic60", "train_e699_wagons"]
MAX_HZ = [200.0, 500.0, 2000.0, 5000.0]
#: the default suite: the one-axle vehicle at every max_hz (reference ~1-2 s each) and the
#: default scenario at its own max_hz (~5 s); everything else is ``slow``
DEFAULT = {("one_axle_uic60", m) for m in MAX_HZ} | {("skoda_e699_r65_sb8", 500.0)}


def _dense_log_sigmas(name: str, max_hz: float, res) -> dict[str, np.ndarray]:
    """Sigmas of the same model on 32768 log-spaced frequencies over the band (trapezoid)."""
    lo, hi = res.quadrature.band_hz
    ov = [f"frequency.max_hz={max_hz}", f"frequency.min_hz={lo}", f"frequency.max_hz={hi}",
          "frequency.count=32768", 'frequency.spacing="log"']
    if res.modes["rail"] > 0:  # a Ritz rail: the same modes (the exact discrete track has none)
        ov.append(f"track.rail.modes={res.modes['rail']}")
    if res.scenario.track.sleeper.model == "ritz_beam":
        ov.append(f"track.sleeper.modes={res.modes['sleeper']}")
    ref = frequency.solve(frequency.load_scenario(name, ov))
    return {n: np.sqrt(np.trapezoid(ref.quantity(n).psd, ref.f_hz, axis=0)) for n in ref.names}


CASES = [pytest.param(n, m, marks=() if (n, m) in DEFAULT else pytest.mark.slow,
                      id=f"{n}-{m:g}Hz") for n in SCENARIOS for m in MAX_HZ]


@pytest.mark.parametrize(("name", "max_hz"), CASES)
def test_every_sigma_within_0p2_percent_of_dense_log_reference(name, max_hz):
    """Every sigma of every quantity under every wheel within 0.2 % of the 32768-point reference."""
    res = frequency.solve(frequency.load_scenario(name, [f"frequency.max_hz={max_hz}"]))
    ref = _dense_log_sigmas(name, max_hz, res)
    for n in res.names:
        dev = np.abs(res.sigma(n) / ref[n] - 1.0)
        assert np.all(dev < 2e-3), (n, dev.max())  # measured <= 2e-7 (before: up to 61 %)
    assert res.quadrature.converged
    assert res.quadrature.max_sigma_relative_error < 1e-4


def test_band_is_roughness_band_within_frequency_range():
    """Band = [c/wavelength_max, c/wavelength_min] intersected with [min_hz, max_hz]."""
    from frequency import quadrature as fq

    sc = frequency.load_scenario("two_axle_uic60")  # 80 km/h, wavelengths 0.05-30 m
    c = sc.speed_ms
    b = fq.roughness_band(sc.roughness, c, 0.5, 500.0)
    assert (b.lo_hz, b.hi_hz) == pytest.approx((c / 30.0, c / 0.05))
    assert not b.runs_past_range
    b = fq.roughness_band(sc.roughness, c, 1.0, 200.0)
    assert (b.lo_hz, b.hi_hz) == pytest.approx((1.0, 200.0)) and b.runs_past_range
    b = fq.roughness_band(sc.roughness, c, 600.0, 900.0)
    assert b.empty
    res = frequency.solve(frequency.load_scenario("two_axle_uic60", ["frequency.max_hz=200"]))
    assert res.quadrature.band_hz == pytest.approx((c / 30.0, 200.0))


def test_adaptive_rule_against_closed_forms():
    """A resonance (zeta = 0.5 %), a power law and an interference pattern, against quad."""
    from frequency import quadrature as fq

    f0, zeta, a, c = 60.0, 0.005, 13.1, 21.1

    def ev(f):
        return np.stack([1.0 / ((f**2 - f0**2) ** 2 + (2 * zeta * f0 * f) ** 2),
                         f**-2.101, np.cos(np.pi * f * a / c) ** 2 * f**-2], axis=1)

    r = fq.integrate_band(ev, 0.7, 211.0, 3, max_width_hz=c / (4 * a))
    ref = [scipy.integrate.quad(lambda x, i=i: ev(np.array([x]))[0, i], 0.7, 211.0,
                                points=[f0] if i == 0 else None, limit=4000,
                                epsabs=0, epsrel=1e-12)[0] for i in range(3)]
    ref[1] = (0.7**-1.101 - 211.0**-1.101) / 1.101  # closed form of the power law
    np.testing.assert_allclose(r.value, ref, rtol=1e-6)
    assert r.converged and np.all(r.error <= 2e-5 * r.value)
    # the estimate is an honest bound: a 10x looser tolerance is still within its estimate
    loose = fq.integrate_band(ev, 0.7, 211.0, 3, max_width_hz=c / (4 * a), rtol=2e-4)
    assert np.all(np.abs(loose.value - ref) <= np.maximum(loose.error, 1e-12 * loose.value))
    assert loose.points < r.points


def test_band_edges_need_no_grid_line():
    """The roughness variance through the quadrature equals the profile variance.

    The band edges are the integration limits: no grid line is needed at the PSD's jumps.
    """
    from frequency import quadrature as fq

    sc = frequency.load_scenario("one_axle_uic60")
    band = fq.roughness_band(sc.roughness, sc.speed_ms, 0.5, 500.0)
    r = fq.integrate_band(lambda f: frough.temporal_psd(sc.roughness, f, sc.speed_ms)[:, None],
                          band.lo_hz, band.hi_hz, 1)
    assert r.value[0] == pytest.approx(frough.profile_variance(sc.roughness, 200001), rel=1e-6)


def test_sigmas_do_not_depend_on_the_output_grid():
    """Linear 2048, log 64 and an explicit list of 3 frequencies give the same sigmas."""
    base = frequency.solve(frequency.load_scenario("skoda_e699_r65_sb8"))
    log = frequency.solve(frequency.load_scenario(
        "skoda_e699_r65_sb8", ['frequency.spacing="log"', "frequency.count=64"]))
    lst = frequency.solve(frequency.load_scenario(
        "skoda_e699_r65_sb8", ['frequency.spacing="list"', "frequency.frequencies=[0.5, 30, 500]"]))
    assert lst.f_hz.tolist() == [0.5, 30.0, 500.0]
    assert lst.quantity("Q").psd.shape == (3, 4)
    for n in base.names:
        np.testing.assert_allclose(log.sigma(n), base.sigma(n), rtol=1e-12)
        np.testing.assert_allclose(lst.sigma(n), base.sigma(n), rtol=1e-12)
    # the FRFs at a given frequency do not depend on the grid either (to rounding: BLAS blocks
    # of another size, amplified by the cancellation of the static correction in M1)
    i = int(np.argmin(np.abs(base.f_hz - 30.0)))
    one = frequency.solve(frequency.load_scenario(
        "skoda_e699_r65_sb8", [f"frequency.frequencies=[0.5, {float(base.f_hz[i])!r}, 500]",
                           'frequency.spacing="list"']))
    ref = base.quantity("M1").frf[i]
    np.testing.assert_allclose(one.quantity("M1").frf[1], ref, rtol=0,
                               atol=1e-9 * np.max(np.abs(ref)))


def test_summary_states_band_points_error_and_versions(tmp_path):
    """summary.json: schema_version, code_version, band, points, error estimate, warnings."""
    res = frequency.solve(frequency.load_scenario("one_axle_uic60", ["frequency.count=64"]))
    res.write(tmp_path, figures=False)
    s = json.loads((tmp_path / "summary.json").read_text())
    assert s["schema_version"] == SCHEMA_VERSION
    assert s["code_version"].startswith("0.")
    q = s["sigma_quadrature"]
    assert q["band_Hz"] == pytest.approx([20.0 / 30.0, 200.0])
    assert q["points"] > 64 and q["converged"] is True
    assert 0 <= q["sigma_relative_error_estimate_max"] < 1e-4
    assert s["warnings"] == []
    assert s["output_grid"] == {"spacing": "linear", "range_Hz": [0.5, 500.0], "count": 64}
    assert s["modes_convergence"]["rail"]["converged"] is True
