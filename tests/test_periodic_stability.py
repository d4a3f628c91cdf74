"""Parametric instability by Hill's determinant (issue 17), against Floquet multipliers.

Reference: the damped Mathieu oscillator M x'' + c x' + k0 (1 + eps cos(ws t)) x = 0, i.e. a mass
on a spring whose compliance is periodic in the moving frame (the rail harmonics of a static
periodic spring are the Fourier coefficients of 1/k(t), independent of W). Its Floquet
multipliers are computed by integrating one period (scipy solve_ivp), independently of Hill's
method; the verdict must be "unstable" inside the principal zone and "stable" outside.
"""
from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from frequency import periodic as per

M, K0, C = 1.0, 1.0, 0.04  # omega0 = 1 rad/s, zeta = 0.02


def _growth_rate(eps: float, ws: float) -> float:
    """Largest Floquet growth rate [1/s] of the damped Mathieu equation (monodromy matrix)."""
    T = 2 * np.pi / ws

    def rhs(t: float, y: np.ndarray) -> np.ndarray:
        return np.array([y[1], -(C * y[1] + K0 * (1 + eps * np.cos(ws * t)) * y[0]) / M])

    cols = [solve_ivp(rhs, (0, T), e, rtol=1e-11, atol=1e-13).y[:, -1] for e in np.eye(2)]
    mu = np.linalg.eigvals(np.array(cols).T)
    return float(np.log(np.max(np.abs(mu))) / T)


def _verdict(eps: float, ws: float) -> per.StabilityResult:
    t = np.linspace(0, 2 * np.pi, 256, endpoint=False)
    cj = np.fft.fft(1.0 / (K0 * (1 + eps * np.cos(t)))) / t.size  # compliance harmonics

    def rail(W: np.ndarray, nh: int) -> np.ndarray:
        j = np.arange(-2 * nh, 2 * nh + 1)
        return np.broadcast_to(cj[j % t.size].real, (W.size, j.size)).astype(complex)

    def wheel(W: np.ndarray) -> np.ndarray:
        return 1.0 / (-M * W**2 + 1j * C * W)

    # speed / spacing only set ws = 2 pi v / d
    return per.hill_stability(rail, wheel, speed=ws / (2 * np.pi), spacing=1.0, nharm=4)


@pytest.mark.parametrize("eps, ws", [(0.3, 2.0), (0.3, 2.1), (0.05, 2.0), (0.3, 3.0), (0.3, 2.3),
                                     (0.6, 1.0)])
def test_hill_verdict_matches_floquet_multipliers(eps: float, ws: float) -> None:
    sigma = _growth_rate(eps, ws)
    res = _verdict(eps, ws)
    assert not res.warnings, res.warnings
    assert res.unstable == (sigma > res.growth_threshold), (sigma, res)
    # both outcomes occur in this set (principal zone at ws = 2 omega0, eps > 4 zeta)
    assert (sigma > 0.01) or (sigma < 0)


@pytest.mark.slow
def test_bundled_track_with_unsprung_mass_is_stable_at_40_ms() -> None:
    """600 kg on the Hertz spring over the one-axle UIC60 discrete track at 40 m/s is stable.

    No growing Floquet exponent above 1e-3 ws (165 s under load; a spurious zero would fail it).
    """
    from test_periodic_reference import _track

    pt = per.periodic_track(_track())
    res = per.wheel_stability(pt, 40.0, lambda W: -1.0 / (600.0 * W**2), 1.0 / 1.4e9, nharm=1)
    assert not res.warnings, res.warnings
    assert not res.unstable and res.zeros == 0
