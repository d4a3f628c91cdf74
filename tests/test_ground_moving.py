"""Moving loads on the track and the half-space (frequency/ground/moving.py) against references.

* Doppler superposition of the verified stationary Green's function along the track;
* zeta -> 0, v -> 0: the quasi-static field is the static Boussinesq solution carried along;
* rigid soil: the moving-load receptance of frequency/moving_load.py (residue theorem);
* the critical speed of a beam on the half-space: Dieterman & Metrikine's (1996) equivalent
  stiffness evaluated here independently (scipy quad of the non-rationalised kernel, brentq);
* KB_F,max of DIN 4150-2 from a time history (running rms of a sinusoid).
"""
from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from scipy import integrate, optimize

from frequency.ground import moving as mv
from frequency.ground.halfspace import GreenInterpolator, Soil
from frequency.ground.levels import kb_f_max, kb_response, kb_weighting
from frequency.ground.moving_prediction import speed_warning

SOIL = Soil(shear_wave_speed=180.0, density=1850.0, poisson_ratio=0.33, shear_damping=0.03,
            compression_damping=0.03)


def test_harmonic_moving_point_load_is_the_doppler_superposition():
    """u(w) = (1/v) int G(x - xi, w) exp(-i (w - W) xi / v) d xi (stationary G, halfspace.py)."""
    v, big_omega, y = 30.0, 2 * np.pi * 15.0, 8.0
    f = np.array([11.0, 15.0, 19.0])
    om = 2 * np.pi * f
    k = (om - big_omega) / v
    prod = mv.strip_compliance(SOIL, k, om, [y], 0.0)[:, 0] / v
    xi = np.linspace(0.0, 800.0, 80001)
    ref = []
    for fi, ki in zip(f, k):
        g = GreenInterpolator(SOIL, a0_max=2 * np.pi * fi * 801 / SOIL.shear_wave_speed)
        ref.append(2 * np.trapezoid(g(fi, np.hypot(xi, y)) * np.cos(ki * xi), xi) / v)
    ref = np.array(ref)
    err = np.abs(prod - ref) / np.abs(ref).max()
    assert err.max() < 1e-3, err          # measured 1.1e-4 .. 3.2e-4
    # sign(omega) convention of the hysteretic damping: a real response
    neg = mv.strip_compliance(SOIL, k, -om, [y], 0.0)[:, 0] / v
    assert np.allclose(neg, np.conj(prod), rtol=1e-12)


def test_quasi_static_field_tends_to_boussinesq_carried_along():
    """Damping and v/c_s -> 0: surface velocity of a moving point load = d/dt Boussinesq."""
    soil = dataclasses.replace(SOIL, shear_damping=0.0, compression_damping=0.0)
    v, p, y = 2.0, 1.0e5, np.array([5.0, 10.0])
    qs = mv.quasi_static_passage(None, soil, [p], [0.0], v, y, f_max=4.0)
    period = qs.t.size * (qs.t[1] - qs.t[0])
    c = p * (1 - soil.nu) / (2 * np.pi * soil.mu)
    n = np.arange(-400, 401)[:, None, None]
    t = qs.t[None, :, None] + n * period
    ref = (-c * v**2 * t / (v**2 * t**2 + y[None, None, :] ** 2) ** 1.5).sum(axis=0)
    err = np.abs(qs.velocity - ref).max(axis=0) / np.abs(ref).max(axis=0)
    assert err.max() < 2e-3, err
    # and the moving field is not the static one when v is a fair fraction of c_R
    fast = mv.quasi_static_passage(None, soil, [p], [0.0], 120.0, y[:1], f_max=240.0)
    peak = np.abs(fast.velocity).max() / (c * 120.0 * 2 / (3 * np.sqrt(3) * y[0] ** 2))
    assert peak > 1.2


def test_hysteretic_quasi_static_limit_is_the_hilbert_closed_form():
    """Zeta > 0, v -> 0, mu* = mu (1 + 2 i zeta sign w): u = (u_el + 2 zeta H u_el)/(1 + 4 zeta^2).

    ``H`` the Hilbert transform (spectral factor -i sign w); for the Boussinesq pulse
    ``u_el = (c/v) / sqrt(t^2 + a^2)``, ``a = y / v``, ``H[u_el] = (c/v) (2/pi) asinh(t/a) /
    sqrt(t^2 + a^2)`` (Erdelyi et al. 1954, tables of integral transforms, checked by quad).
    """
    zeta, v, p, y = 0.05, 2.0, 1.0e5, np.array([6.0])
    soil = dataclasses.replace(SOIL, shear_damping=zeta, compression_damping=zeta)
    qs = mv.quasi_static_passage(None, soil, [p], [0.0], v, y, f_max=4.0)
    period = qs.t.size * (qs.t[1] - qs.t[0])
    c = p * (1 - soil.nu) / (2 * np.pi * soil.mu)
    a = y[0] / v
    t = qs.t[None, :] + period * np.arange(-400, 401)[:, None]
    r2 = t * t + a * a
    d_el = -t / r2**1.5
    d_hil = (2 / np.pi) * (1 / r2 - np.arcsinh(t / a) * t / r2**1.5)
    ref = (c / v) * ((d_el + 2 * zeta * d_hil) / (1 + 4 * zeta**2)).sum(axis=0)
    err = np.abs(qs.velocity[:, 0] - ref).max() / np.abs(ref).max()
    assert err < 3e-3, err
    # the odd (Hilbert) part is there: the elastic pulse alone misses it by ~2 zeta
    el = (c / v) * d_el.sum(axis=0)
    assert np.abs(qs.velocity[:, 0] - el).max() / np.abs(ref).max() > 0.05


def _track():
    return mv.SmearedTrack(EI=6.4e6, rhoI=0.24, m=60.0, k_pad=2.0e8, c_pad=3.0e4,
                           m_sleeper=240.0, k_ballast=9.0e7, c_ballast=6.0e4, half_width=1.3)


def test_rigid_soil_receptance_matches_moving_load_module():
    """Soil rigid: alpha_v of the smeared track = moving_receptance_residues (pad + ballast)."""
    from frequency.moving_load import moving_receptance_residues

    tr = _track()

    class Rail:  # the scenario's [track.rail] fields that moving_load reads
        youngs_modulus, second_moment, mass_per_length = 2.1e11, 6.4e6 / 2.1e11, 60.0
        density, beam = 0.24 / (6.4e6 / 2.1e11), "rayleigh"

    om = 2 * np.pi * np.array([4.0, 40.0, 90.0, 200.0])
    for v in (0.0, 30.0, 80.0):
        a = mv.moving_rail_receptance(tr, None, om, v)
        b = moving_receptance_residues(Rail, om, v, tr.k_pad, tr.c_pad, tr.k_ballast,
                                       tr.c_ballast, tr.m_sleeper)
        assert np.abs(a / b - 1).max() < 1e-5, (v, a, b)   # measured 1.4e-7


def _dm_compliance(soil: Soil, k: float, v: float, b: float) -> float:
    """Centre-line strip compliance for w = k v < k c_R: quad of -k_s^2 nu_p / (mu F)."""
    w = k * v
    ks2, kp2 = (w / soil.shear_wave_speed) ** 2, (w / soil.cp) ** 2

    def h(ky: float) -> float:
        u = k * k + ky * ky
        nup, nus = np.sqrt(u - kp2), np.sqrt(u - ks2)
        f = (2 * u - ks2) ** 2 - 4 * u * nup * nus
        return -ks2 * nup / (soil.mu * f) * np.sinc(ky * b / np.pi) / np.pi

    val, _ = integrate.quad(h, 0.0, np.inf, limit=400)
    return float(val)


def test_critical_speed_of_a_beam_on_the_half_space():
    """Dieterman & Metrikine (1996): E I k^4 - m k^2 v^2 + chi(k, k v) = 0, chi = 1 / C_0."""
    soil = Soil(shear_wave_speed=100.0, density=1800.0, poisson_ratio=0.3)
    beam_ei, beam_m, b = 2.0e8, 2.0e4, 1.5             # heavy embankment-like beam
    tr = mv.SmearedTrack(EI=beam_ei / 2, rhoI=0.0, m=beam_m / 2, k_pad=1e14, c_pad=0.0,
                         m_sleeper=0.0, k_ballast=1e14, c_ballast=0.0, half_width=b)
    got = mv.critical_speed(tr, soil, rtol=1e-4)
    cr = soil.rayleigh_speed

    def dmin(v: float) -> float:
        res = optimize.minimize_scalar(
            lambda lk: (beam_ei * np.exp(4 * lk) - beam_m * np.exp(2 * lk) * v * v
                        + 1.0 / _dm_compliance(soil, np.exp(lk), v, b)) / np.exp(lk),
            bounds=(np.log(0.02), np.log(12.0)), method="bounded")
        return float(res.fun)

    ref = optimize.brentq(dmin, 0.3 * cr, 0.999999 * cr, xtol=1e-3)
    assert got["speed_m_s"] == pytest.approx(ref, rel=3e-3)
    assert 0.5 * cr < got["speed_m_s"] < 0.97 * cr    # below c_R (measured 0.932 c_R)


def test_speed_warning_above_the_stated_fraction():
    assert speed_warning(0.71 * 100.0, 100.0) is not None
    assert speed_warning(0.69 * 100.0, 100.0) is None


def test_kb_f_max_of_a_sinusoid():
    """Running rms (tau = 0.125 s) of a steady sinusoid: (A^2/2)(1 + 1/|1 + 2 i w tau|) at most."""
    dt, f0, amp, tau = 1e-4, 20.0, 3.0, 0.125
    t = np.arange(0, 3.0, dt)
    x = amp * np.sin(2 * np.pi * f0 * t)
    ripple = 1 / np.sqrt(1 + (4 * np.pi * f0 * tau) ** 2)
    assert kb_f_max(x, dt) == pytest.approx(amp / np.sqrt(2) * np.sqrt(1 + ripple), rel=1e-3)
    assert kb_f_max(x, dt) > 1.01 * amp / np.sqrt(2)  # the ripple is there (3 % at 20 Hz)
    assert np.allclose(np.abs(kb_response([2.0, 5.6, 40.0])), kb_weighting([2.0, 5.6, 40.0]))
