"""Reference tests of the coupled model :mod:`frequency.model` and of :mod:`frequency.roughness`.

References written here:

* SDOF random response: a wheel on a contact spring over a rigid rail, suspended from a fixed
  (very heavy) bogie by a damped primary; closed-form FRFs of Q and z, sigma by quadrature and
  (for z) by the white-noise formula sigma^2 = S0 k_H^2 / (4 K c);
* the full coupled Q FRF of a one-axle vehicle on a continuous track with rigid sleepers,
  against the vehicle chain + the infinite Rayleigh beam closed form + the pad/sleeper series
  written here; its peak is the P2 resonance (also estimated crudely from Hetenyi's stiffness);
* two wheels over one delayed sinusoid, superposed in the time domain (numpy), against the
  model's PSD matrix construction; the opposite coherence sign gives a different answer;
* the roughness variance integral of eq. 2.8 in closed form (0.65 mm), temporal/spatial
  conversion S_t(f) = S(f/c)/c per Hz and a sampled profile's Welch PSD.
"""
from __future__ import annotations

import copy

import numpy as np
import pytest
import scipy.integrate
import scipy.signal

from frequency import load_scenario, scenario_from_dict
from frequency import model as fmodel
from frequency import roughness as frough
from frequency.scenario import default_scenario_path, read_toml

BASE = read_toml(default_scenario_path())


def _scenario(**sections):
    data = copy.deepcopy(BASE)
    for path, value in sections.items():
        cur = data
        keys = path.split("__")
        for k in keys[:-1]:
            cur = cur[k]
        cur[keys[-1]] = value
    return scenario_from_dict(data)


# --------------------------------------------------------------------------------- SDOF
MW, KH, KP, CP = 1000.0, 1.5e9, 2.0e6, 2.45e5   # zeta ~ 0.1 at ~195 Hz
S0, SPEED = 1.0e-8, 20.0                        # white spatial PSD [m^2/(cycle/m)], [m/s]


def _sdof_scenario():
    return _scenario(
        speed_kmh=None, speed=SPEED,
        vehicle={"type": "one_axle", "body_mass": 1.0, "bogie_mass": 1.0e12, "axle_mass": MW,
                 "secondary": {"stiffness": 1.0, "damping": 0.0},
                 "primary": {"stiffness": KP, "damping": CP}},
        contact={"linear_stiffness": KH},
        track__rail__youngs_modulus=2.1e20, track__rail__mass_per_length=1e-3,
        track__rail__modes=16,
        track__railpad={"stiffness": 1e15},
        track__sleeper={"model": "rigid", "spacing": 0.6, "mass": 1e-3},
        track__ballast={"stiffness": 1e15},
        roughness={"wavelength_min": 0.01, "wavelength_max": 30.0,
                   "components": [{"kind": "power_law", "A": S0, "exponent": 0.0,
                                   "reference": 1.0}]},
        frequency={"min_hz": 0.5, "max_hz": 2000.0, "count": 4000, "spacing": "log"},
    )


def _sdof_frf(f):
    w = 2 * np.pi * np.asarray(f)
    Dw = KP + 1j * w * CP - MW * w**2
    HQ = KH * Dw / (KH + Dw)      # Q per roughness (compression per upward roughness)
    Hz = -KH / (KH + Dw)          # wheel moves up (negative) over a bump
    return HQ, Hz


def test_sdof_random_response():
    """Wheel on contact spring over a rigid rail: FRFs, PSDs and sigma vs the SDOF closed form."""
    res = fmodel.solve(_sdof_scenario())
    f = res.f_hz
    assert np.max(np.abs(res.receptance_rail)) * KH < 1e-5  # the rail is rigid indeed
    HQ, Hz = _sdof_frf(f)
    np.testing.assert_allclose(res.quantities["Q"].frf[:, 0, 0], HQ, rtol=1e-4)
    np.testing.assert_allclose(res.quantities["z"].frf[:, 0, 0], Hz, rtol=1e-4)
    St = np.where((f >= SPEED / 30.0) & (f <= SPEED / 0.01), S0 / SPEED, 0.0)
    np.testing.assert_allclose(res.roughness_psd, St, rtol=1e-12)
    np.testing.assert_allclose(res.quantities["Q"].psd[:, 0], St * np.abs(HQ) ** 2, rtol=2e-4)
    # sigma: quadrature of the closed form over the roughness band inside the axis
    lo, hi = SPEED / 30.0, 2000.0
    pts = [195.0]
    for name, H in (("Q", lambda x: _sdof_frf(x)[0]), ("z", lambda x: _sdof_frf(x)[1])):
        var = scipy.integrate.quad(lambda x: S0 / SPEED * abs(H(x)) ** 2, lo, hi, points=pts,
                                   limit=400, epsrel=1e-10)[0]
        assert abs(res.quantities[name].sigma[0] / np.sqrt(var) - 1) < 1e-3, name
    # white-noise closed form for z (infinite band; the band edges change it by < 0.2 %)
    K = KH + KP
    var_z = S0 / SPEED * KH**2 / (4 * K * CP)
    assert abs(res.quantities["z"].sigma[0] / np.sqrt(var_z) - 1) < 2e-3


# --------------------------------------------------------------------------------- P2
EI, MU1, RHOI = 2.1e11 * 3.6e-5, 65.0, 7850.0 * 3.6e-5
KPAD, CPAD = 2.17e8 * 0.6, 3.7e4 * 0.6          # per rail seat
MS, KB, CB = 145.0, 6.4e7, 3.0e4                # rigid half sleeper, ballast per seat
MC1, MB1, MA1 = 23500.0 / 4, 4750.0 / 2, 1250.0  # one-axle share of the E 699
KS1, CS1, KP1, CP1 = 7.266e5 / 2, 7.37e4 / 2, 9.5e6, 3.68e4


def _p2_scenario(count=1200, fmin=20.0, fmax=200.0):
    return _scenario(
        vehicle={"type": "one_axle", "body_mass": MC1, "bogie_mass": MB1, "axle_mass": MA1,
                 "secondary": {"stiffness": KS1, "damping": CS1},
                 "primary": {"stiffness": KP1, "damping": CP1}},
        track__sleeper={"model": "rigid", "spacing": 0.6, "mass": MS},
        track__ballast={"stiffness": KB, "damping": CB},
        frequency={"min_hz": fmin, "max_hz": fmax, "count": count},
    )


def _infinite_beam_w0(w, kf):
    s = kf - MU1 * w**2
    p = np.roots([EI, -RHOI * w**2, s]).astype(complex)
    r = np.sqrt(p)
    r = np.where(r.imag < 0, -r, r)
    return (1j / (2 * r[0]) - 1j / (2 * r[1])) / (EI * (p[0] - p[1]))


def _p2_reference(f):
    out = []
    for w in 2 * np.pi * np.asarray(f):
        kp = KPAD + 1j * w * CPAD
        sl = KB + 1j * w * CB - MS * w**2
        kf = kp * sl / (kp + sl) / 0.6               # per metre of rail
        ar = _infinite_beam_w0(w, kf)
        ks, kq = KS1 + 1j * w * CS1, KP1 + 1j * w * CP1
        zc = ks * (-MC1 * w**2) / (ks - MC1 * w**2)
        zb = -MB1 * w**2 + zc
        aw = 1.0 / (-MA1 * w**2 + kq * zb / (kq + zb))
        out.append(1.0 / (aw + ar + 1.0 / 1.5e9))
    return np.array(out)


def test_coupled_force_frf_against_closed_form():
    """One-axle vehicle on rigid sleepers, continuous support: the whole Q/r FRF.

    Reference: vehicle chain + infinite Rayleigh beam on the pad/sleeper/ballast series
    (all closed form here) + contact spring. Measured max deviation 1.0e-3 of the peak over
    20-400 Hz (the finite L = 12.12 m hinged rail vs the infinite beam); peak at 186 Hz.
    """
    res = fmodel.solve(_p2_scenario(count=600, fmin=20.0, fmax=400.0))
    f = res.f_hz
    H = res.quantities["Q"].frf[:, 0, 0]
    ref = _p2_reference(f)
    assert np.max(np.abs(H - ref)) / np.max(np.abs(ref)) < 2e-3
    assert abs(f[np.argmax(np.abs(H))] - f[np.argmax(np.abs(ref))]) <= 2 * (f[1] - f[0])


def test_chained_frfs_rigid_sleeper():
    """Eq. 2.9 chains against the component laws written here (continuous support).

    Q1 = k_pad* (v1 - v2) per seat, Q2 = (k_b + i w c_b) v2, z = -alpha_wheel Q, a = -w^2 v,
    and the wheel-rail contact law Q = k_H (z - v1 + r).
    """
    res = fmodel.solve(_p2_scenario(count=200, fmin=1.0, fmax=500.0))
    w = 2 * np.pi * res.f_hz
    q = {n: res.quantities[n].frf[:, 0, 0] for n in res.quantities}
    assert "M2_seat" not in q and "M2_centre" not in q   # absent for a rigid sleeper
    kp = KPAD + 1j * w * CPAD
    np.testing.assert_allclose(q["Q1"], kp * (q["v1"] - q["v2"]), rtol=1e-6)
    np.testing.assert_allclose(q["Q2"], (KB + 1j * w * CB) * q["v2"], rtol=1e-9)
    # rigid sleeper dynamics: Q1 - Q2 = -MS w^2 v2 (inertia of the sleeper)
    np.testing.assert_allclose(q["Q1"] - q["Q2"], -MS * w**2 * q["v2"], rtol=1e-6)
    np.testing.assert_allclose(q["Q"], 1.5e9 * (q["z"] - q["v1"] + 1.0), rtol=1e-8)
    for a, v in (("a1", "v1"), ("a2", "v2"), ("az", "z")):
        np.testing.assert_allclose(q[a], -(w**2) * q[v], rtol=1e-12)


def test_force_frf_peaks_at_p2_resonance():
    """Default track (Ritz sleeper, continuous), E 699 one-axle share.

    Independent estimate of P2: the unsprung mass alone (no suspension) on the track's point
    receptance, the latter from the infinite Rayleigh beam closed form on the foundation
    k1*/(1 + k1* d W2) (W2 of the Ritz sleeper, verified in test_sleeper_reference): peak of
    |1 / (-1/(m_u w^2) + alpha_track + 1/k_H)| and root of m_u w^2 = Re K_track(w).
    Measured (0.25 Hz grid): model peak 93.75 Hz, estimate peak 93.25 Hz, root 90.75 Hz;
    Hetenyi's static stiffness would give 47 Hz: the sleeper with its ballast mass layer
    (690 kg per seat) is past its own 48 Hz resonance there and stiffens the track.
    """
    from frequency import sleeper as fsl

    sc = _scenario(
        vehicle={"type": "one_axle", "body_mass": MC1, "bogie_mass": MB1, "axle_mass": MA1,
                 "secondary": {"stiffness": KS1, "damping": CS1},
                 "primary": {"stiffness": KP1, "damping": CP1}},
        frequency={"min_hz": 20.0, "max_hz": 400.0, "count": 1521},
    )
    res = fmodel.solve(sc)
    f = res.f_hz
    om = 2 * np.pi * f
    H = res.quantities["Q"].frf[:, 0, 0]
    f_model = f[np.argmax(np.abs(H))]
    W2 = fsl.sleeper_frf(sc.track, om, 24).W2
    kp = (2.17e8 + 1j * om * 3.7e4)  # per metre of rail
    kf = kp / (1 + kp * 0.6 * W2)
    ar = np.array([_infinite_beam_w0(w, k) for w, k in zip(om, kf)])
    est = 1.0 / (-1.0 / (MA1 * om**2) + ar + 1 / 1.5e9)
    f_est = f[np.argmax(np.abs(est))]
    assert abs(f_model / f_est - 1) < 0.01, (f_model, f_est)
    g = MA1 * om**2 - (1.0 / (ar + 1 / 1.5e9)).real
    roots = f[np.where(np.diff(np.sign(g)))[0]]
    assert np.min(np.abs(roots / f_model - 1)) < 0.05, (roots, f_model)
    assert np.abs(H).max() > 5 * np.abs(H[0])


# --------------------------------------------------------------------------------- two wheels
AXLE_BASE = 2.5


def _two_wheel_scenario():
    return _scenario(
        vehicle={"type": "two_axle", "body_mass": 8000.0, "body_pitch_inertia": 6.0e3,
                 "axle_mass": 900.0, "axle_base": AXLE_BASE,
                 "primary": {"stiffness": 1.2e6, "damping": 2.0e4}},
        frequency={"min_hz": 2.0, "max_hz": 300.0, "count": 300},
    )


def _time_domain_amplitudes(H, w, tau):
    """Amplitude of Q_i(t) = sum_j response to r_j(t) = sin(w (t - tau_j)), sampled in time."""
    t = np.linspace(0.0, 2 * np.pi / w, 4001)
    Q = np.zeros((H.shape[0], t.size))
    for j in range(H.shape[1]):
        for i in range(H.shape[0]):
            # steady response of output i to the sinusoid at input j: |H| sin(w(t-tau)+arg H)
            Q[i] += np.abs(H[i, j]) * np.sin(w * (t - tau[j]) + np.angle(H[i, j]))
    return 0.5 * (Q.max(axis=1) - Q.min(axis=1))


def test_two_wheel_delayed_sinusoid_fixes_coherence_sign():
    """Time-domain superposition of delayed sinusoids vs the model's PSD matrix (sign of 2.12)."""
    sc = _two_wheel_scenario()
    res = fmodel.solve(sc)
    c = sc.speed_ms
    a = res.wheel_positions
    assert np.allclose(a, [0.0, AXLE_BASE])
    f, om = res.f_hz, 2 * np.pi * res.f_hz
    H = res.quantities["Q"].frf
    S = res.roughness_psd
    # the model's PSD matrix construction (2.10-2.12) with R_jk = exp(-i w (a_j - a_k)/c)
    R = np.exp(-1j * om[:, None, None] * (a[None, :, None] - a[None, None, :]) / c)
    SQ = np.einsum("fij,fjk,flk->fil", H, S[:, None, None] * R, H.conj())
    np.testing.assert_allclose(np.real(np.diagonal(SQ, axis1=1, axis2=2)),
                               res.quantities["Q"].psd, rtol=1e-9, atol=0)
    # the paper's printed sign R_ij = exp(+i w (a_i - a_j)/c) = R^T
    unit = np.einsum("fij,fjk,flk->fil", H, R, H.conj())       # per unit roughness PSD
    unit_w = np.einsum("fij,fkj,flk->fil", H, R, H.conj())
    good = np.real(np.diagonal(unit, axis1=1, axis2=2))
    bad = np.real(np.diagonal(unit_w, axis1=1, axis2=2))
    rel = np.abs(np.sqrt(bad) - np.sqrt(good)) / np.sqrt(good)
    k = int(np.argmax(rel.max(axis=1)))   # the frequency where the two signs differ most
    assert rel[k].max() > 0.2, rel[k]
    tau = a / c
    for idx in (k, len(f) // 7, len(f) // 2):
        amp = _time_domain_amplitudes(H[idx], om[idx], tau)
        np.testing.assert_allclose(amp, np.sqrt(good[idx]), rtol=1e-5)
        np.testing.assert_allclose(amp, np.abs(res.quantities["Q"].phasor[idx]), rtol=1e-5)
    amp = _time_domain_amplitudes(H[k], om[k], tau)
    assert np.max(np.abs(amp - np.sqrt(bad[k])) / amp) > 0.2
    # sigma is the integral of the one-sided PSD over the band (converged quadrature): the
    # trapezoid over this axis approximates it
    np.testing.assert_allclose(res.quantities["Q"].sigma,
                               np.sqrt(np.trapezoid(res.quantities["Q"].psd, f, axis=0)),
                               rtol=0.02)


def test_two_wheel_phase_half_and_full_period():
    """At f = c/(2a) the two wheels see opposite roughness, at f = c/a the same (model phasor).

    The sum Q1 + Q2 (total dynamic load on the vehicle) is then the anti-phase / in-phase sum
    of the FRF matrix; for the anti-phase case the vehicle's bounce is not excited.
    """
    c = 76.0 / 3.6
    f_anti, f_same = c / (2 * AXLE_BASE), c / AXLE_BASE
    sc = _scenario(
        vehicle=_two_wheel_scenario().vehicle.model_dump(),
        frequency={"min_hz": f_anti, "max_hz": f_same, "count": 8},
    )
    res = fmodel.solve(sc)
    H = res.quantities["Q"].frf
    u = res.quantities["Q"].phasor
    np.testing.assert_allclose(u[0], H[0] @ np.array([1.0, -1.0]), rtol=1e-9)
    np.testing.assert_allclose(u[-1], H[-1] @ np.array([1.0, 1.0]), rtol=1e-9)
    # anti-phase: symmetric vehicle, symmetric track -> Q2 = -Q1 (no net bounce excitation)
    assert abs(u[0].sum()) < 1e-6 * np.abs(u[0]).max()
    assert abs(u[-1].sum()) > 1.0 * np.abs(u[-1]).max()


# --------------------------------------------------------------------------------- roughness
def test_default_roughness_sigma_is_065_mm():
    """Eq. 2.8 integrated in closed form over 0.1-30 m: sigma = 0.65 mm."""
    sc = load_scenario()
    A, a, F0 = 9.527e-6, 2.101, 0.04
    F1, F2 = 1 / 30.0, 1 / 0.1
    var = A * F0**a * (F1 ** (1 - a) - F2 ** (1 - a)) / (a - 1)
    assert abs(np.sqrt(var) - 0.65e-3) < 0.005e-3
    assert abs(frough.profile_variance(sc.roughness) / var - 1) < 1e-4
    # pointwise eq. 2.8 and the band limits
    F = np.array([0.02, 1 / 30.0, 0.04, 1.0, 10.0, 11.0])
    S = frough.spatial_psd(sc.roughness, F)
    expect = np.where((F >= F1) & (F <= F2), A * (F / F0) ** (-a), 0.0)
    np.testing.assert_allclose(S, expect, rtol=1e-12)


def test_temporal_spatial_conversion():
    """S_t(f) = S(f/c)/c per Hz, variance invariant, used as such by the model."""
    sc = load_scenario()
    c = sc.speed_ms
    f = np.geomspace(c / 30.0, c / 0.1, 20001)
    St = frough.temporal_psd(sc.roughness, f, c)
    np.testing.assert_allclose(St, 9.527e-6 * (f / c / 0.04) ** -2.101 / c, rtol=1e-12)
    # the variance is invariant (int S_t df = int S dF)
    assert abs(np.trapezoid(St, f) / frough.profile_variance(sc.roughness) - 1) < 1e-4
    # the solved model uses the same temporal PSD
    res = fmodel.solve(load_scenario(overrides=["frequency.count=64"]))
    np.testing.assert_allclose(res.roughness_psd,
                               frough.temporal_psd(sc.roughness, res.f_hz, c), rtol=1e-12)


def test_angular_power_law_conversion():
    """S(F) = 2 pi S(Omega = 2 pi F) for a PSD given per rad/m (variance invariance)."""
    sc = load_scenario(overrides=["roughness.components.0.axis=angular"])
    F = np.array([0.05, 0.5, 5.0])
    S = frough.spatial_psd(sc.roughness, F)
    np.testing.assert_allclose(S, 2 * np.pi * 9.527e-6 * (2 * np.pi * F / 0.04) ** -2.101,
                               rtol=1e-12)


def test_sampled_profile_has_the_temporal_psd():
    """A generated profile, run over at speed c, has the Welch one-sided PSD S(f/c)/c per Hz."""
    sc = load_scenario(overrides=["roughness.wavelength_max=5.0"])
    c = sc.speed_ms
    dx = 0.02
    prof = frough.generate_profile(sc.roughness, 4000.0, dx, np.random.default_rng(7))
    fs = c / dx
    f, P = scipy.signal.welch(prof.z, fs=fs, nperseg=4096)
    band = (f > 2 * c / 5.0) & (f < 0.5 * c / 0.1)
    ratio = P[band] / frough.temporal_psd(sc.roughness, f[band], c)
    assert abs(np.median(ratio) - 1) < 0.1
    assert abs(np.std(prof.z) / np.sqrt(frough.profile_variance(sc.roughness)) - 1) < 0.1


@pytest.mark.parametrize("support", ["continuous", "discrete"])
def test_coupled_system_is_passive_and_reciprocal(support):
    """Coupled Q = H r is passive and reciprocal (default 4-wheel vehicle).

    H is a dynamic stiffness, so (H - H^H)/(2i) >= 0 (power into the system >= 0 for any
    imposed roughness vector), and H = H^T.
    """
    res = fmodel.solve(load_scenario(overrides=[f"track.support={support}",
                                                "frequency.count=96",
                                                "track.discrete.wheel_offset=0.23"]))
    H = res.quantities["Q"].frf
    for Hf in H:
        scale = np.abs(Hf).max()
        assert np.max(np.abs(Hf - Hf.T)) < 1e-8 * scale
        assert np.linalg.eigvalsh((Hf - Hf.conj().T) / 2j).min() >= -1e-9 * scale
