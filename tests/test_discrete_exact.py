"""The exact discrete-support rail (``track.discrete.method = "exact"``, frequency.discrete_track).

References: the static closed form (hinged-beam Green's function coupled with the supports by
the Woodbury identity, exact at w = 0), the Ritz solution with many modes (which converges to the
same hinged, discretely supported rail), and the solve of the paper's Ritz model at tolerance
1e-5 (Q, v1, v2 within 1e-4, moments within 1e-3).
"""
from __future__ import annotations

import numpy as np
import pytest

import frequency
from frequency import bay
from frequency import discrete_track as dt
from frequency import model as fmodel
from frequency import rail as frail
from frequency import sleeper as fsleeper
from frequency.scenario import ScenarioError

L = 9.0
D = 0.6


def _track(name: str = "one_axle_uic60", *over: str):
    return frequency.load_scenario(name, ['track.support="discrete"', *over])


def _setup(om: np.ndarray, x: np.ndarray, name: str = "one_axle_uic60", *over: str):
    sc = _track(name, *over)
    tr = sc.track
    sl = fsleeper.sleeper_frf(tr, om, None)
    ks = fmodel.support_stiffness(sc, om, sl)
    xs = frail.sleeper_positions(L, D, x[0], 0.17)
    return tr.rail, ks, xs


def _rel(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.max(np.abs(a - b)) / np.max(np.abs(b)))


def test_static_closed_form():
    """Static: deflection, moment and pad forces equal the closed form.

    At w = 0, the exact static coupling of the Green's function of the hinged beam with the
    supports (no modes).
    """
    om = np.zeros(1)
    x = np.array([-1.3, 0.05, 2.2])
    rail, ks, xs = _setup(np.array([1e-9]), x)
    ks = ks.real
    EI = rail.youngs_modulus * rail.second_moment
    g4xx, g2xx = frail._static_greens(x, x, L, EI)
    g4sx, _ = frail._static_greens(xs, x, L, EI)
    g4ss, _ = frail._static_greens(xs, xs, L, EI)
    _, g2xs = frail._static_greens(x, xs, L, EI)
    F = np.linalg.solve(np.eye(xs.size) / ks[0] + g4ss, g4sx)
    got = dt.rail_discrete_exact(rail, L, x, om, ks, xs)
    np.testing.assert_allclose(got.receptance[0], g4xx - g4sx.T @ F, rtol=1e-9)
    np.testing.assert_allclose(got.moment[0], g2xx - g2xs @ F, rtol=1e-8, atol=1e-10)
    np.testing.assert_allclose(got.support_forces[0], F, rtol=1e-9, atol=1e-12)


@pytest.mark.parametrize("beam", ["euler", "rayleigh"])
def test_converged_ritz(beam):
    """The exact solution is the limit of the Ritz one: 1200 modes agree to 1e-7 (moments 1e-5).

    Up to 3 kHz, past the clamped-clamped frequency of a bay (sub-bays).
    """
    om = 2 * np.pi * np.array([3.0, 80.0, 420.0, 1100.0, 3000.0])
    x = np.array([-0.4, 0.0, 1.93])
    rail, ks, xs = _setup(om, x, "one_axle_uic60", f'track.rail.beam="{beam}"')
    ref = frail.rail_discrete(rail, L, 1200, x, om, ks, xs)
    for sf in (True, False):
        got = dt.rail_discrete_exact(rail, L, x, om, ks, xs, support_forces=sf)
        assert _rel(got.receptance, ref.receptance) < 1e-7
        assert _rel(got.seat_force, ref.seat_force) < 1e-7
        assert _rel(got.moment, ref.moment) < 1e-5
        assert got.modes == 0
    assert _rel(got.support_forces if sf else
                dt.rail_discrete_exact(rail, L, x, om, ks, xs).support_forces,
                ref.support_forces) < 1e-7


def test_sub_bays_only_past_the_clamped_frequency():
    """Bays are split only where their first clamped-clamped frequency comes within 2x."""
    rail = _track().track.rail
    b = bay.beam_section(rail)
    x, xs = np.array([0.0]), np.arange(-8.4, 8.5, D)
    assert dt.bay_chain(L, x, xs, dt._max_bay_length(b, 2 * np.pi * 500)).nodes.size == \
        dt.bay_chain(L, x, xs).nodes.size
    lmax = dt._max_bay_length(b, 2 * np.pi * 3000)
    assert lmax < D
    # the sub-bay's clamped-clamped frequency (det of the condensed 2x2 stiffness -> inf there)
    # lies above twice 3 kHz: |K| is finite and smooth up to 2 x 3 kHz
    om = 2 * np.pi * np.linspace(100.0, 6000.0, 400)
    K = bay.dynamic_stiffness(b, om, lmax)
    assert np.all(np.isfinite(K)) and np.max(np.abs(K)) < 1e3 * np.max(np.abs(K[0]))


def test_companion_exponential_matches_taylor():
    """The Cayley-Hamilton exponential equals the matrix Taylor one (real and complex w)."""
    b = bay.beam_section(_track().track.rail)
    for om in (2 * np.pi * np.linspace(0.0, 4000.0, 101),
               2 * np.pi * np.linspace(1.0, 900.0, 37) * (1 + 0.03j)):
        A = bay.state_matrix(b, om, 0.6)
        E = bay._expm_companion(A[..., 3, 0], A[..., 3, 2])
        ref = bay._expm(A)
        assert _rel(E, ref) < 1e-12


@pytest.mark.parametrize("name,over", [
    ("two_axle_uic60", ("track.discrete.wheel_offset=0.3",)),
    pytest.param("skoda_e699_r65_sb8", ("track.discrete.wheel_offset=0.11",),
                 marks=pytest.mark.slow),
])
def test_solve_against_ritz(name, over):
    """Whole solve, exact against the paper's Ritz model at tolerance 1e-5.

    FRFs (relative to the peak) and sigmas of Q, v1, v2 within 1e-4, moments within 1e-3.
    """
    base = ['track.support="discrete"', "frequency.count=96", "frequency.max_hz=500", *over]
    ex = frequency.solve(frequency.load_scenario(name, base + ['track.discrete.method="exact"']))
    rz = frequency.solve(frequency.load_scenario(
        name, base + ['track.discrete.method="ritz"', "track.rail.tolerance=1e-5"]))
    assert ex.modes["rail"] == 0 and rz.modes["rail"] > 0
    for q, tol in (("Q", 1e-4), ("v1", 1e-4), ("v2", 1e-4), ("Q1", 1e-4), ("M1", 1e-3),
                   ("M2_seat", 1e-3)):
        if q not in rz.quantities:
            continue
        assert _rel(ex.quantities[q].frf, rz.quantities[q].frf) < tol, q
        np.testing.assert_allclose(ex.sigma(q), rz.sigma(q), rtol=tol, err_msg=q)
    assert not any("rail Ritz modes" in w for w in ex.warnings)


def test_method_key_is_checked():
    """A bad method names the key and the allowed values."""
    with pytest.raises(ScenarioError, match="track.discrete.method"):
        _track("one_axle_uic60", 'track.discrete.method="woodbury"')
