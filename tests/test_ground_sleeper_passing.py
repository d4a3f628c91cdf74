"""Sleeper passing as a ground source (frequency/ground/sleeper_passing.py) against references.

* static equilibrium: the sleeper reactions of the discrete track model add up to the load;
* f << v/d: the direct sum over discrete sleepers equals the smeared moving load of moving.py
  (its strip kernel, the load spread by R(k)/d);
* the production form (Poisson, terms n != 0) equals the direct sum over discrete sleepers
  minus the direct sum over a grid 8 times finer (the smeared field) near v/d and 2 v/d;
* one sleeper with a narrow Gaussian influence line: G times the pulse spectrum (closed form);
* one axle over a long row: the spectrum's peaks lie at n v/d (low Mach number: within one
  bin) and always inside the Doppler band n v/d / (1 +- v/c_R).
"""
from __future__ import annotations

import csv
import json

import numpy as np
import pytest

from frequency import load_scenario, solve
from frequency.ground import moving as mv
from frequency.ground import sleeper_passing as sp
from frequency.ground.halfspace import GreenInterpolator, Soil
from railmbs_cli.main import main

SOIL = Soil(shear_wave_speed=180.0, density=1850.0, poisson_ratio=0.33, shear_damping=0.03,
            compression_damping=0.03)
D = 0.6


@pytest.fixture(scope="module")
def line() -> sp.InfluenceLine:
    sc = load_scenario("scenarios/one_axle_uic60.toml", ["track.support=discrete"])
    return sp.influence_line(solve(sc))


def test_influence_line_is_in_static_equilibrium(line):
    """Sum of the sleeper reactions = the load, for every load position in the bay (1e-6)."""
    assert np.max(np.abs(line.sums - 1.0)) < 1e-6
    assert abs(line.mean_integral() - 1.0) < 1e-6
    # the sleeper under the load carries a part only (the rail spreads it)
    assert 0.1 < line.r.max() < 0.9
    assert abs(line.spacing - D) < 1e-12


def _direct(line, v, y, f, step, reach=600.0):
    """Direct sum over |x| <= reach with a raised-cosine taper over the outer half.

    No end effects: the quasi-static field is evanescent along the track.
    """
    g = GreenInterpolator(SOIL, a0_max=2 * np.pi * f.max() * (reach + 1) * 1.01
                          / SOIL.shear_wave_speed)
    m = int(round(D / step))
    xk = np.arange(-round(reach / step), round(reach / step) + 1) * step
    u = np.clip(2 * np.abs(xk) / reach - 1, 0.0, 1.0)
    taper = 0.5 * (1 + np.cos(np.pi * u))
    return sp.direct_sum_spectrum(g, line, [1e5], [0.0], v, y, f, xk, taper / m)


def test_low_frequency_discrete_equals_smeared_moving_load(line):
    """At f <= v/(20 d) the discrete sleepers' field = moving.py's smeared moving load x R/d."""
    v, y = 40.0, np.array([4.0, 8.0])
    f = np.array([1.0, 2.0, 3.0])               # v/d = 66.7 Hz
    kap = 2 * np.pi * f / v
    disc = _direct(line, v, y, f, D)
    smeared = (sp.N_SEAT * 1e5 / v * (sp.reaction_spectrum(line, -kap) / D)[:, None]
               * mv.strip_compliance(SOIL, kap, 2 * np.pi * f, y, 0.0))
    err = np.abs(disc - smeared) / np.abs(smeared)
    assert err.max() < 1e-2, err


def test_poisson_form_equals_discrete_minus_smeared_direct_sums(line):
    """Production (terms n != 0) = direct sum over the sleepers - direct sum on d/8 (smeared)."""
    v, y = 40.0, np.array([8.0])
    f = np.array([60.0, 66.7, 72.0, 135.0])
    ref = _direct(line, v, y, f, D, 160.0) - _direct(line, v, y, f, D / 8, 160.0)
    prod = sp.sleeper_passing_spectrum(SOIL, line, [1e5], [0.0], v, y, f)
    err = np.abs(prod - ref) / np.abs(ref).max()
    assert err.max() < 2e-2, err


def test_single_sleeper_narrow_pulse_is_green_times_the_pulse_spectrum():
    """One sleeper, r a Gaussian of width 1 cm: u = 2 G(y, w) P d exp(-(w s / v)^2 / 2) / v."""
    s, v, P, y = 0.01, 30.0, 8e4, np.array([5.0, 12.0])
    xi = np.linspace(-0.2, 0.2, 4001)
    r = D * np.exp(-0.5 * (xi / s) ** 2) / (s * np.sqrt(2 * np.pi))
    narrow = sp.InfluenceLine(xi=xi, r=r, spacing=D, sums=np.ones(1))
    f = np.array([2.0, 20.0, 80.0, 200.0])
    g = GreenInterpolator(SOIL, a0_max=2 * np.pi * 200 * 13 / SOIL.shear_wave_speed)
    prod = sp.direct_sum_spectrum(g, narrow, [P], [0.0], v, y, f, [0.0])
    om = 2 * np.pi * f
    ref = 2 * g(f[:, None], y[None, :]) * P * D * np.exp(-0.5 * (om * s / v) ** 2)[:, None] / v
    assert np.max(np.abs(prod - ref) / np.abs(ref)) < 1e-6


@pytest.mark.parametrize("v", [2.0, 40.0])
def test_single_axle_spectrum_lines_at_the_sleeper_passing_frequencies(line, v):
    """One axle over a uniform row: the field sits at n v/d, Doppler-broadened.

    Static equilibrium for every load position, sum_k r(x_k - x) = 1, makes R(2 pi n/d) = 0
    (Poisson): the pulse spectrum of every sleeper vanishes at n v/d, so the line is a pair of
    side lobes around n v/d, inside the Doppler band n v/d / (1 -+ v/c_R) widened by the
    receiver's near-field wavenumber spread (|dk| ~ 1/y, |df| <= v/y). The half-way frequencies
    carry almost nothing where
    the Doppler bands do not overlap.
    """
    assert np.max(np.abs(sp.reaction_spectrum(line, 2 * np.pi * np.arange(1, 4) / D))) < 1e-6
    c_r, y = SOIL.rayleigh_speed, 6.0
    fs = v / D
    df = 0.005 * fs
    f = np.arange(0.5 * fs, 2.5 * fs, df)
    u = sp.sleeper_passing_spectrum(SOIL, line, [1e5], [0.0], v, [y], f)[:, 0]
    vel = np.abs(2j * np.pi * f * u)
    for n in (1, 2):
        spread = v / y
        lo, hi = n * fs / (1 + v / c_r) - spread, n * fs / (1 - v / c_r) + spread
        win = (f > (n - 0.5) * fs) & (f < (n + 0.5) * fs)
        peak = f[win][np.argmax(vel[win])]
        assert lo - df <= peak <= hi + df
        at_line = vel[np.argmin(np.abs(f - n * fs))]
        assert at_line < 0.1 * vel[win].max()
        if v / c_r < 0.1:            # the half-way frequency lies outside both Doppler bands
            mid = np.argmin(np.abs(f - (n + 0.5) * fs))
            assert vel[mid] < 0.01 * vel[win].max()


def test_ground_command_reports_sleeper_passing_on_discrete_support(tmp_path, capsys):
    """`railmbs ground` on discrete support reports the sleeper-passing part.

    In the console and summary.json, its third-octave maximum in the band of v/d, and the
    total at least the quasi-static part.
    """
    out = tmp_path / "g"
    code = main(["ground", "-o", str(out), "--set", "track.support=discrete",
                 "--set", "frequency.count=256", "--set", "ground.max_hz=50.0",
                 "--set", "ground.distances=[8.0, 16.0]", "--no-figures"])
    assert code == 0
    text = capsys.readouterr().out
    assert "sleeper_passing" in text and "f_s = v/d" in text
    mv_sum = json.loads((out / "summary.json").read_text())["moving_loads"]
    assert mv_sum["parts"] == ["quasi_static", "sleeper_passing", "dynamic", "total"]
    fs = mv_sum["sleeper_passing_frequency_hz"]
    assert abs(fs - 76.0 / 3.6 / D) < 1e-9
    rows = list(csv.DictReader((out / "moving_third_octave.csv").open()))
    fnom = np.array([float(r["f_nominal [Hz]"]) for r in rows])
    for dist in ("8m", "16m"):
        lv = np.array([float(r[f"Lv_sleeper_passing_{dist} [dB re 1e-9 m/s]"]) for r in rows])
        peak = fnom[np.argmax(lv)]
        assert peak * 2 ** (-1 / 6) <= fs * 1.15 and fs / 1.15 <= peak * 2 ** (1 / 6)
    tot, qs = (np.array(mv_sum[f"{p}_velocity_rms_m_s"]) for p in ("total", "quasi_static"))
    assert np.all(tot >= qs)
    # quasi-static (< 12 Hz here) and sleeper passing (near v/d) hardly overlap: their
    # coherent sum adds in power, and the dynamic part is uncorrelated
    kb2 = {p: np.square(mv_sum[f"{p}_kb_eff_mm_s"]) for p in mv_sum["parts"]}
    assert np.allclose(kb2["total"], kb2["quasi_static"] + kb2["sleeper_passing"]
                       + kb2["dynamic"], rtol=1e-3)


def test_influence_line_refuses_continuous_support():
    """The influence line needs discrete sleepers: a one-line ValueError otherwise."""
    res = solve(load_scenario("scenarios/one_axle_uic60.toml", []))
    with pytest.raises(ValueError, match="discrete support"):
        sp.influence_line(res)
