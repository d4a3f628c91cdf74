"""Vehicles moving over the periodic track: harmonic balance (issue 18, frequency/moving_periodic).

References, each independent of the separable operator of the module:

* the cross harmonics alpha_{jk,n-m}(Omega + m w_s) of :func:`frequency.periodic.wheel_harmonics`
  (Fourier-transform method per shifted frequency, tested against a time-marching FE code in
  ``test_periodic_timemarching.py``);
* v -> 0: the standing discrete model of :func:`frequency.model.solve` (modal finite rail on
  discrete sleepers) at the wheel's position, reached as the sum of the sideband responses;
* the Exudyn time-domain model (``railmbs``, linear contact, smooth rail): the sleeper-passing
  lines of the contact force.
"""
from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from frequency import load_scenario, model
from frequency import moving_periodic as mp
from frequency import periodic as per

D = 0.6  # sleeper spacing of one_axle_uic60 [m]


def _discrete(*over: str):
    return load_scenario("one_axle_uic60", ['track.support="discrete"', *over])


def test_operator_blocks_are_the_cross_harmonics_of_the_periodic_track():
    """A_{(j,n),(k,m)}(W) = alpha_{jk,n-m}(W + m w_s) for two wheels 2.5 m apart.

    Measured: v1, Q1 within 1e-6 of the largest harmonic; M1 within 3e-4 (its free-rail
    integrand decays like k^-2: the cut-offs of the two evaluations differ).
    """
    sy = mp.moving_system(_discrete("track.discrete.wheel_offset=0.13"), 20.0)
    sy = dataclasses.replace(sy, positions=np.array([0.13, 0.13 - 2.5]),
                             k_lin=np.repeat(sy.k_lin, 2),
                             static_loads=np.repeat(sy.static_loads, 2))
    N, p = 1, 2
    W = np.array([2 * np.pi * 37.0])
    ops = mp.hill_operator(sy, W, N, ("M1", "Q1"), rows="all")
    tol = {"v1": 1e-5, "Q1": 1e-5, "M1": 1e-3}
    wh = per.wheel_harmonics(sy.track, W + np.arange(-N, N + 1) * sy.passing, 20.0, 2 * N,
                             sy.positions, outputs=("v1", "M1", "Q1"))
    for m in range(-N, N + 1):
        for name, t in tol.items():
            ref = wh[name][m + N]
            for n in range(-N, N + 1):
                blk = ops[name][0][(n + N) * p:(n + N + 1) * p, (m + N) * p:(m + N + 1) * p]
                err = np.max(np.abs(blk - ref[:, :, n - m + 2 * N])) / np.max(np.abs(ref))
                assert err < t, (name, m, n, err)


@pytest.mark.parametrize("x0,names,N,tol", [
    (0.0, ("Q", "v1"), 4, 1e-3),
    (0.17, ("Q", "v1", "Q1", "v2", "Q2", "a2", "M1"), 8, 2e-3),
])
def test_slow_limit_is_the_standing_discrete_model_at_the_wheel_position(x0, names, N, tol):
    """Slow limit, v = 0.02 m/s: sum_m u_X(f; m) equals the standing FRF of frequency.model at x0.

    Measured (N = 8, x0 = 0.17 m, 20-400 Hz): Q, v1 <= 7e-4; Q1, v2, Q2, a2 <= 4e-4; M1 <= 3e-3
    at 400 Hz. Over a sleeper (x0 = 0) the interpolated support quantities have a kink in x0, so
    their Fourier series converge slowly there (Q1 4.5e-3 at N = 8): only Q and v1 are checked.
    """
    sc = _discrete(f"track.discrete.wheel_offset={x0}",
                   "frequency.frequencies=[20, 60, 105, 240, 400]",
                   'frequency.spacing="list"')
    fd = model.solve(sc)
    sy = mp.moving_system(sc, 0.02)
    u = mp.sideband_transfers(sy, fd.f_hz, N, names, None)
    for name in names:
        s = u[name][:, 0, :].sum(axis=1)
        ref = fd.quantities[name].frf[:, 0, 0]
        err = np.max(np.abs(s / ref - 1))
        assert err < (4e-3 if name == "M1" else tol), (name, err)
    # the test can fail: the sidebands (the position in the bay) matter by more than tol
    q = names[-1] if len(names) > 2 else "v1"
    assert np.max(np.abs(u[q][:, 0, N] / u[q][:, 0, :].sum(axis=1) - 1)) > 5 * tol


def test_truncation_rule_converges_and_the_sidebands_matter():
    """converged_nharm: one more harmonic changes lines (and the continuous response) < tol.

    Measured at 40 m/s: lines N = 6 (1st-6th Q line within 1e-4 of N = 10); continuous part
    N = 2 at tol 1e-3 (the first sideband of Q is 1-5 % of the carrier).
    """
    sy = mp.moving_system(_discrete(), 40.0)
    N, ch = mp.converged_nharm(sy, tol=1e-3, lines_upto=4, max_nharm=14)
    assert ch < 1e-3
    a = mp.lines(sy, N, ("Q",)).amplitudes("Q", 4)
    b = mp.lines(sy, N + 4, ("Q",)).amplitudes("Q", 4)
    np.testing.assert_allclose(a, b, rtol=2e-3)
    assert not np.allclose(mp.lines(sy, 2, ("Q",)).amplitudes("Q", 2), b[:2], rtol=1e-4)
    check = np.array([30.0, 120.0, 330.0])
    Nc, chc = mp.converged_nharm(sy, check, tol=1e-3)
    assert chc < 1e-3 and 1 <= Nc <= 6
    u = mp.sideband_transfers(sy, check, Nc + 2, ("Q",), None)["Q"][:, 0]
    side = np.abs(u[:, Nc + 2 + 1]) / np.abs(u[:, Nc + 2])
    assert np.max(side) > 1e-3  # the sidebands are there (a standing model would miss them)


def test_static_loads_moving_over_sleepers_lines():
    """Lines of Q at 20 m/s: the mean is the static load; v1's mean sum_m alpha_{-m}(m w_s) Q_m.

    Against the converged time-domain run (l_e 0.05 m, h 2e-5 s, 8 m settle, linear contact):
    147.2216, 29.3381, 3.0432, 1.2439 N; this model 147.2191, 29.341, 3.0451, 1.2454 N.
    """
    sy = mp.moving_system(_discrete(), 20.0)
    r = mp.lines(sy, 8)
    np.testing.assert_allclose(r.mean("Q"), sy.static_loads, rtol=1e-12)
    np.testing.assert_allclose(r.amplitudes("Q", 4)[:, 0], [147.2216, 29.3381, 3.0432, 1.2439],
                               rtol=3e-3)
    for name in mp.OUTPUTS:
        assert np.all(np.isfinite(r.harmonics[name]))
    # v1: the moving constant load of frequency.periodic plus the lines' own deflection
    h = per.harmonics(sy.track, r.n * sy.passing, 20.0, 8).outputs["v1"]  # (m, n)
    q = r.harmonics["Q"][:, 0]
    ref = sum(h[m + 8, 8 - m] * q[m + 8] for m in r.n)
    np.testing.assert_allclose(r.mean("v1")[0], np.real(ref), rtol=1e-5)


# --------------------------------------------------------------- against the time domain
def _td_lines(v: float, eval_len: float, settle: float, *over: str) -> np.ndarray:
    from railmbs.results import passing_lines
    from railmbs.simulate import simulate
    from td_helpers import one_axle

    sc = one_axle('simulation.roughness_source="none"', f"speed={v}",
                  f"simulation.settle_length={settle}", *over, support="discrete",
                  eval_len=eval_len)
    res = simulate(sc, contact="linear", progress=False)
    w = res.window
    return passing_lines(res.t[w], res.wheel["Q"][w, 0], v / D, 4)


def test_time_domain_lines_default_mesh_20ms():
    """Default TD mesh (l_e 0.10 m, h 1e-4 s), 20 m/s: lines 1-4 of Q within 3 % of the model.

    The settle length is 6 m: with 2 m the start transient still moves the 2nd-4th lines by
    0.4-2 % (the converged run of docs/time_domain.md, 29.21 / 3.097 / 1.222 N, had 2 m).
    """
    pytest.importorskip("exudyn")
    model_lines = mp.lines(mp.moving_system(_discrete(), 20.0), 8, ("Q",)).amplitudes("Q", 4)[:, 0]
    td = _td_lines(20.0, 3.0, 6.0)
    np.testing.assert_allclose(td, model_lines, rtol=0.03)


@pytest.mark.slow
@pytest.mark.parametrize("v,eval_len,settle", [(20.0, 6.0, 6.0), (40.0, 12.0, 8.0)])
def test_time_domain_lines_converged_mesh(v, eval_len, settle):
    """Converged TD (l_e 0.05 m, h 2e-5 s): lines 1-4 within 3 % (measured <= 1.2e-3)."""
    pytest.importorskip("exudyn")
    model_lines = mp.lines(mp.moving_system(_discrete(), v), 8, ("Q",)).amplitudes("Q", 4)[:, 0]
    td = _td_lines(v, eval_len, settle, "simulation.element_length=0.05",
                   "simulation.time_step=2e-5")
    np.testing.assert_allclose(td, model_lines, rtol=0.03)
    np.testing.assert_allclose(td, model_lines, rtol=3e-3)  # what was measured, with margin


def test_sinusoidal_roughness_sidebands_match_time_domain():
    """One wheel, roughness 10 um at 0.35 m, 20 m/s (57.1 Hz): carrier and sidebands n = -2..2.

    Against the Exudyn passage (default mesh, linear contact, 6 m settle) fitted jointly with
    the sleeper-passing lines: Q, Q1, M1 complex amplitudes (phase included: the wheel starts
    over a sleeper in both). Measured: carrier 8e-4; sidebands -1, +1 5e-3, 8e-4 (Q); Q1 and M1
    at -2..2 within 2 %. Sidebands below 1e-4 of the carrier are not compared (Q at n = -2,
    9.5 Hz, is 3e-6 of it and lost in the start transient of the vehicle).
    """
    pytest.importorskip("exudyn")
    from railmbs.simulate import simulate
    from td_helpers import one_axle

    v, lam, amp = 20.0, 0.35, 1e-5
    sc = one_axle('simulation.roughness_source="sine"', f"simulation.sine_wavelength={lam}",
                  f"simulation.sine_amplitude={amp}", f"speed={v}",
                  "simulation.settle_length=6.0", support="discrete", eval_len=6.0)
    res = simulate(sc, contact="linear", progress=False)
    w = res.window
    t = res.t[w]
    Om, ws = 2 * np.pi * v / lam, 2 * np.pi * v / D
    freqs = np.concatenate([np.arange(1, 9) * ws, Om + np.arange(-3, 4) * ws])
    B = np.column_stack([np.ones_like(t)] + [f(x * t) for x in freqs for f in (np.cos, np.sin)])
    sy = mp.moving_system(_discrete(), v)
    X = mp.sideband_response(sy, np.array([Om]), 4, ("Q", "Q1", "M1"))
    for name in ("Q", "Q1", "M1"):
        c = np.linalg.lstsq(B, res.wheel[name][w, 0], rcond=None)[0][17:]
        td = c[0::2] + 1j * c[1::2]  # cos + i sin coefficients of Omega + n w_s, n = -3..3
        m = amp * X[name][0, 1:8, 0]
        ref = np.imag(m) + 1j * np.real(m)  # Im(m e^{i W t}) = Im m cos + Re m sin
        err = np.abs(td - ref) / np.abs(ref)
        assert err[3] < 3e-3, (name, err)
        big = np.abs(ref) > 1e-4 * np.abs(ref[3])  # Q at -2: 9.5 Hz, 3e-6 of the carrier
        big[[0, 6]] = False
        assert big.sum() >= 3 and np.all(err[big] < 0.03), (name, err)


def test_frf_scenario_switch_writes_the_moving_model(tmp_path, capsys):
    """`railmbs frf` with track.discrete.moving: moving_periodic.json and _psd.csv, N stated."""
    import json

    from railmbs_cli.main import main

    out = tmp_path / "frf"
    rc = main(["frf", "one_axle_uic60", "-o", str(out), "--no-figures",
               "--set", 'track.support="discrete"', "--set", "track.discrete.moving=true",
               "--set", "frequency.max_hz=80", "--set", "frequency.count=16"])
    assert rc == 0
    js = json.loads((out / "moving_periodic.json").read_text())
    assert js["model"] == "moving_periodic" and js["nharm"] >= 1
    assert js["quadrature"]["wavenumber_nodes"] > 100 and js["quadrature"]["sigma_converged"]
    # the lines do not depend on the output grid: the 20 m/s lines of the test above
    np.testing.assert_allclose(js["lines"]["Q"][0][:2], [147.2216, 29.3381], rtol=3e-3)
    psd = np.loadtxt(out / "moving_periodic_psd.csv", delimiter=",", skiprows=1)
    assert psd.shape == (16, 1 + len(js["sigma"]))
    assert "moving over the sleepers" in capsys.readouterr().out
    # without the switch nothing is written
    rc = main(["frf", "one_axle_uic60", "-o", str(tmp_path / "b"), "--no-figures",
               "--set", 'track.support="discrete"', "--set", "frequency.count=16"])
    assert rc == 0 and not (tmp_path / "b" / "moving_periodic.json").exists()


@pytest.mark.slow
def test_two_axle_lines_converged_time_domain():
    """Two-axle UIC60 (wheels 9 m apart, both mid-span), 20 m/s, converged TD, lines n = 1..4.

    Measured: Q -2e-4, 7e-4, -4.6e-3, 9.3e-3 (both wheels); Q1, M1, v2, Q2, a2 <= 1e-4.
    """
    pytest.importorskip("exudyn")
    from railmbs.results import passing_lines
    from railmbs.simulate import simulate

    v = 20.0
    sc = load_scenario("two_axle_uic60", [
        'track.support="discrete"', 'simulation.roughness_source="none"', "speed_kmh=72.0",
        "simulation.evaluation_length=6.0", "simulation.settle_length=6.0",
        "simulation.end_zone_length=4.0", "simulation.end_margin=3.0",
        "simulation.element_length=0.05", "simulation.time_step=2e-5"])
    res = simulate(sc, contact="linear", progress=False)
    w = res.window
    r = mp.lines(mp.moving_system(sc, v), 8)
    for name, tol in (("Q", 0.03), ("Q1", 1e-3), ("M1", 1e-3), ("Q2", 1e-3), ("a2", 1e-3)):
        td = passing_lines(res.t[w], res.wheel[name][w], v / D, 4)
        np.testing.assert_allclose(td, r.amplitudes(name, 4), rtol=tol, err_msg=name)


def test_lines_at_low_speed_do_not_hit_the_free_vehicle_singularity():
    """At 5 m/s the n = 0 sideband (0 Hz, where the free vehicle is singular) failed to solve.

    The lines must be finite there and lie between those at 4.9 and 5.1 m/s (smooth in speed:
    no resonance of the one-axle vehicle on this track near 8.3 Hz passing frequency), and the
    mean contact force stays the static load.
    """
    amp = {}
    for v in (4.9, 5.0, 5.1):
        sy = mp.moving_system(_discrete(), v)
        r = mp.lines(sy, 6)
        amp[v] = r.amplitudes("Q", 3)[:, 0]
        np.testing.assert_allclose(r.mean("Q"), sy.static_loads, rtol=1e-12)
    assert np.all(np.isfinite(amp[5.0]))
    lo, hi = np.minimum(amp[4.9], amp[5.1]), np.maximum(amp[4.9], amp[5.1])
    assert np.all((amp[5.0] >= lo * 0.999) & (amp[5.0] <= hi * 1.001)), amp
