"""The ground source: every sleeper loaded by every wheel (issue 20).

References written for the tests: Zimmermann's deflection line of an infinite beam on an elastic
foundation integrated over each bay in closed form; explicit loops over positions, sleepers and
wheels; a line of point sources from the half-space Green's function (no footprint, no
interpolation table).
"""
from __future__ import annotations

import json

import numpy as np
import pytest

from frequency import load_scenario, solve
from frequency.ground.footprint import footprint_green
from frequency.ground.halfspace import GreenInterpolator, surface_green
from frequency.ground.source import (
    rail_factor,
    receiver_transfer,
    sleeper_forces,
)
from frequency.ground.track_to_ground import passage_psd_transfer, predict, soil_from_section
from frequency.model import support_stiffness
from frequency.sleeper import ballast_pressure, sleeper_frf
from railmbs_cli.main import main

STATIC = ["frequency.min_hz=0.001", "frequency.max_hz=0.002", "frequency.count=8",
          "track.rail.modes=400"]


def _all(res):
    return np.ones(res.f_hz.size, dtype=bool)


@pytest.mark.parametrize("support", ["continuous", "discrete"])
def test_static_limit_sleeper_forces_sum_to_wheel_load(support):
    """At w -> 0 the ground forces of all sleepers add up to the contact force of each wheel."""
    res = solve(load_scenario(None, STATIC + [f'track.support="{support}"']))
    forces = sleeper_forces(res, _all(res), bay_positions=3)
    assert len(forces) == (3 if support == "continuous" else 1)
    for fc in forces:
        tot = fc.total()
        assert np.allclose(tot, 1.0, atol=1e-5), np.abs(tot - 1).max()
        # ... while the sleeper nearest to a wheel carries only a part of it (0.3-0.4 here)
        share = np.abs(fc.transfer[0]).max(axis=0)
        assert np.all((share > 0.25) & (share < 0.45)), share
    # the whole train: sum over sleepers and wheels of T_kj Q_j = sum of the wheel loads
    q = res.static_loads
    total = np.einsum("kj,j->", forces[0].transfer[0].real, q)
    assert total == pytest.approx(q.sum(), rel=1e-5)


def test_single_wheel_follows_zimmermann_deflection_line():
    """Continuous support, one wheel, static: bay forces = k int_bay w(x) dx of Zimmermann's line.

    w(x) = Q beta / (2 k) exp(-beta |x|) (cos beta x + sin beta |x|), beta = (k / 4 E I)^(1/4);
    int_0^X k w dx = (Q / 2) (1 - exp(-beta X) cos beta X) (Hetenyi 1946, ch. 2).
    """
    sc = load_scenario("one_axle_uic60", STATIC)
    res = solve(sc)
    omega = 2 * np.pi * res.f_hz[:1]
    sl = sleeper_frf(sc.track, omega)
    k = float(support_stiffness(sc, omega, sl)[0].real)
    beta = (k / (4 * sc.track.rail.youngs_modulus * sc.track.rail.second_moment)) ** 0.25
    d = sc.track.sleeper.spacing

    def cumulative(x):
        return np.sign(x) * 0.5 * (1 - np.exp(-beta * np.abs(x)) * np.cos(beta * np.abs(x)))

    for fc in sleeper_forces(res, _all(res), bay_positions=4):
        xk = fc.index * d - fc.offset          # sleeper centres relative to the wheel
        exact = cumulative(xk + d / 2) - cumulative(xk - d / 2)
        got = fc.transfer[0, :, 0]
        assert np.max(np.abs(got - exact)) < 1e-4 * exact.max()
        assert np.abs(got.imag).max() < 1e-4 * exact.max()


SMALL = ["frequency.count=160", "frequency.max_hz=60.0", "ground.max_hz=50.0",
         "ground.distances=[6.0, 20.0]"]


@pytest.fixture(scope="module")
def small():
    sc = load_scenario(None, SMALL)
    return sc, solve(sc)


def _explicit_passage(res, forces, green_of_xs, margin, band, correlation="cross_spectral"):
    """Explicit loops over bay positions, passage positions, sleepers, wheels and wheel pairs.

    ``green_of_xs(X)`` gives the receptance (nf, nX, nr) from sleepers at X along the track.
    """
    a = res.wheel_positions
    x = res.beam_positions
    d = res.sleeper_spacing
    s_qq = res.psd_matrix("Q")[band]
    acc, count = 0.0, 0
    for fc in forces:
        s_all = fc.offset + d * np.arange(-60, 60)
        for s in s_all[(s_all >= -margin - 1e-9) & (s_all <= a.max() + margin + 1e-9)]:
            count += 1
            # sleeper k on the beam at x[0] - offset + index d, along the track s + (xi - x[0])
            g = green_of_xs(np.array([s + (x[0] - fc.offset + j * d) - x[0] for j in fc.index]))
            h = []
            for i in range(a.size):
                hi = 0.0
                for k in range(fc.index.size):
                    hi = hi + g[:, k, :] * fc.transfer[:, k, i, None]
                h.append(hi)
            for i in range(a.size):
                for jw in range(a.size):
                    if correlation == "incoherent" and i != jw:
                        continue
                    acc = acc + np.real(h[i] * s_qq[:, i, jw, None] * np.conj(h[jw]))
    return acc / count


def _some(res, lo, hi, n):
    band = np.zeros(res.f_hz.size, dtype=bool)
    idx = np.flatnonzero((res.f_hz >= lo) & (res.f_hz <= hi))
    band[idx[np.linspace(0, idx.size - 1, n).astype(int)]] = True
    return band


def test_multi_wheel_cross_spectral_sum_matches_explicit_loop(small):
    """receiver_transfer + passage_psd_transfer (einsum) = explicit loops, both correlations."""
    sc, res = small
    band = _some(res, 5.0, 40.0, 10)
    f = res.f_hz[band]
    y = np.array([6.0, 20.0])
    forces = sleeper_forces(res, band, bay_positions=2)
    soil = soil_from_section(sc.ground)
    table = GreenInterpolator(soil, a0_max=2 * np.pi * 40 * 60 / soil.shear_wave_speed)
    k_max = 2 * np.pi * f[-1] / soil.shear_wave_speed
    d = res.sleeper_spacing
    margin = 0.7
    top = max(int(np.abs(fc.index).max()) for fc in forces) + 30
    gfp = footprint_green(table, f, d * np.arange(top), y, 2.6, 0.26, k_max)
    h, s_pos = receiver_transfer(gfp, forces, res.wheel_positions, d, margin)
    assert s_pos.min() >= -margin and s_pos.max() <= res.wheel_positions.max() + margin

    def green_of_xs(xt):
        return footprint_green(table, f, xt, y, 2.6, 0.26, k_max)

    for corr in ("cross_spectral", "incoherent"):
        got = passage_psd_transfer(h, res.psd_matrix("Q")[band], corr)
        ref = _explicit_passage(res, forces, green_of_xs, margin, band, corr)
        assert np.allclose(got, ref, rtol=1e-10, atol=0), corr


def test_far_field_equals_line_of_point_sources():
    """Small footprint, far receivers: predict() = a line of point sources at the sleepers.

    The reference sums the direct half-space Green's function (no footprint quadrature, no
    interpolation table) over every sleeper at every passage position.
    """
    over = ["frequency.count=200", "frequency.max_hz=40.0", "ground.min_hz=2.0",
            "ground.max_hz=30.0", "ground.distances=[40.0, 80.0]",
            "ground.footprint_length=0.05", "ground.footprint_width=0.05",
            'ground.footprint_pressure="uniform"', "ground.bay_positions=1"]
    sc = load_scenario(None, over)
    res = solve(sc)
    pred = predict(res, sc.ground)
    band = _some(res, 2.0, 30.0, 8)
    keep = np.isin(pred.f_hz, res.f_hz[band])
    soil = soil_from_section(sc.ground)
    forces = sleeper_forces(res, band, bay_positions=1)
    y = np.array([40.0, 80.0])
    f = res.f_hz[band]

    d = res.sleeper_spacing
    grid = d * np.arange(-80, 81)                      # every sleeper along the track
    r = np.hypot(grid[:, None], y[None, :])
    g_all = surface_green(soil, f, r.ravel()).reshape(f.size, *r.shape)

    def green_of_xs(xt):
        n = np.rint(xt / d).astype(int)
        assert np.allclose(n * d, xt, atol=1e-9)      # the sleepers lie on the track's grid
        return g_all[:, n + 80, :]

    ref = _explicit_passage(res, forces, green_of_xs, 0.0, band)
    assert keep.sum() == 8
    err = np.abs(pred.psd_w[keep] / (4 * ref) - 1)
    assert err.max() < 1e-3, err.max()


def test_rail_coherence_options_3db(small):
    """Incoherent rails are 3.01 dB below coherent; correlated gamma gives 10 log10(2/(1+g))."""
    sc, res = small
    base = predict(res, sc.ground)
    inc = predict(res, sc.ground.model_copy(update={"rails": "incoherent"}))
    cor = predict(res, sc.ground.model_copy(update={"rails": "correlated",
                                                    "rail_coherence": 0.5}))
    lv = {k: 10 * np.log10(p.psd_v) for k, p in (("c", base), ("i", inc), ("r", cor))}
    assert np.allclose(lv["c"] - lv["i"], 10 * np.log10(2.0), atol=1e-9)
    assert np.allclose(lv["c"] - lv["r"], 10 * np.log10(4.0 / 3.0), atol=1e-9)
    assert rail_factor("coherent") == 4.0 and rail_factor("correlated", 0.0) == 2.0
    with pytest.raises(ValueError, match="rail_coherence"):
        rail_factor("correlated", 1.5)
    with pytest.raises(ValueError, match="rails must be"):
        rail_factor("partial")
    # the spread source is several dB above the paper's single-sleeper form
    eq31 = predict(res, sc.ground.model_copy(update={"source_model": "single_sleeper_eq31"}))
    gain = 20 * np.log10(base.rms()["velocity"] / eq31.rms()["velocity"])
    assert np.all((gain > 5.0) & (gain < 12.0)), gain
    assert eq31.info["warnings"] and not base.info["warnings"]


def test_ritz_ballast_pressure_integrates_to_ground_force():
    """The Ritz ballast pressure integrates to Q2/Q1 over the half sleeper; rigid is uniform."""
    sc = load_scenario(None)
    tr = sc.track
    omega = 2 * np.pi * np.array([1.0, 60.0, 180.0])
    n = 12
    l = tr.sleeper.length
    u, w = np.polynomial.legendre.leggauss(96)
    u = 0.25 * l * (u + 1)                       # 0..l/2 from the centre
    p = ballast_pressure(tr, omega, u, n)
    assert np.allclose(p @ (0.25 * l * w), sleeper_frf(tr, omega, n).ground, rtol=1e-10)
    assert np.allclose(ballast_pressure(tr, omega, -u, n), p)          # symmetric
    # concentrated under the rail seat (u = e/2) rather than at the centre or the ends
    at = ballast_pressure(tr, omega[:1], np.array([0.0, tr.sleeper.rail_seat_distance / 2,
                                                   l / 2]), n)[0].real
    assert at[1] > at[0] and at[1] > at[2]
    rigid = load_scenario("one_axle_uic60", ["track.sleeper.length=2.6"]).track
    pr = ballast_pressure(rigid, omega, u)
    assert np.allclose(pr, pr[:, :1]) and np.allclose(pr[:, 0] * 1.3,
                                                      sleeper_frf(rigid, omega).ground)
    with pytest.raises(ValueError, match="positions along the sleeper"):
        ballast_pressure(tr, omega, np.array([2.0]), n)


def test_ground_command_source_keys(tmp_path, capsys):
    """[ground] source keys: one-line errors (exit 2); eq. 3.1 form warns on stderr and in JSON."""
    base = ["ground", "-o", str(tmp_path / "g"), "--no-figures", "--set", "frequency.count=128",
            "--set", "frequency.max_hz=40.0", "--set", "ground.max_hz=30.0"]
    bad = [('ground.source_model="paper"', "ground.source_model"),
           ('ground.rails="correlated"', "needs rail_coherence"),
           ("ground.rail_coherence=0.4", "used only with rails = 'correlated'"),
           ('ground.rails="correlated"', "rail_coherence"),
           ("ground.bay_positions=0", "ground.bay_positions"),
           ("ground.footprint_length=2.0", "set ground.footprint_pressure")]
    for setting, text in bad:
        extra = ["--set", "ground.rail_coherence=1.5"] if text == "rail_coherence" else []
        assert main(base + ["--set", setting] + extra) == 2, setting
        err = capsys.readouterr().err
        assert text in err and len(err.strip().splitlines()) == 1, err
    assert main(base + ["--set", 'ground.source_model="single_sleeper_eq31"']) == 0
    cap = capsys.readouterr()
    assert "warning: source_model = single_sleeper_eq31" in cap.err
    s = json.loads((tmp_path / "g" / "summary.json").read_text())
    assert s["warnings"] and s["assumptions"]["source_model"] == "single_sleeper_eq31"


def test_deflection_line_equals_track_receptance_at_the_wheels(small):
    """rail_continuous_field at the wheels = the track model's rail receptance (1e-12)."""
    from frequency.rail import rail_continuous_field

    sc, res = small
    omega = 2 * np.pi * res.f_hz
    kf = support_stiffness(sc, omega, res.sleeper)
    x = res.beam_positions
    w = rail_continuous_field(sc.track.rail, res.half_length, res.modes["rail"], x, x, omega, kf)
    assert np.allclose(w, res.receptance_rail, rtol=1e-12, atol=1e-12 * np.abs(w).max())
