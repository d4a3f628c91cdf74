"""Subsonic moving point load on the elastic half-space (Eason 1965) against a closed form.

Steady state in the frame of the load (``X = x - v t``), elastic soil, ``v < c_R``. The 2-D
Fourier kernel of the surface displacement at ``w = k v`` is homogeneous of degree -1 in
``kappa``: ``H(kappa, kappa m) = h(m) / kappa`` with ``m = v cos(theta)`` the trace speed along
the wave vector at angle ``theta`` to the track. Written in polar wavenumbers, the inverse
transform ``(1/4 pi^2) int h(theta) int_0^inf exp(-i kappa s) d kappa d theta``
(``s = X cos theta + y sin theta``) keeps only ``pi delta(s)`` (``h`` is even under
``theta -> theta + pi``, the principal value cancels), so that

    w(X, y) = P h(v |y| / r) / (2 pi r),   r = sqrt(X^2 + y^2),
    h(m) = -(m / c_s)^2 a_p / (mu R),   R = (2 - m^2/c_s^2)^2 - 4 a_p a_s,
    a_j = sqrt(1 - m^2 / c_j^2),

the surface field of Eason's (1965) subsonic solution: symmetric fore and aft, the static
Boussinesq value ``(1 - nu) / (2 pi mu r)`` along the line of motion (``m = 0``) and at
``v -> 0``, growing sideways with the speed. ``h`` is evaluated here from the Rayleigh function
itself (not the rationalised polynomial of the production kernel); the production code
(:func:`frequency.ground.moving.quasi_static_passage`, wavenumber integrals and the FFT over
a periodic window) is compared through the surface velocity, the image sum of the periodic
window included.

Eason, G. (1965). The stresses produced in a semi-infinite solid by a moving surface force.
Int. J. Eng. Sci. 2, 581-609.
"""
from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from frequency.ground import moving as mv
from frequency.ground.halfspace import Soil

SOIL = Soil(shear_wave_speed=180.0, density=1850.0, poisson_ratio=0.33, shear_damping=0.0,
            compression_damping=0.0)


def _h(m: np.ndarray, soil: Soil) -> np.ndarray:
    """Elastic half-space: kappa H(kappa, kappa m) from the Rayleigh function [m^2/N]."""
    ms2 = (m / soil.shear_wave_speed) ** 2
    a_p = np.sqrt(1 - (m / soil.cp) ** 2)
    a_s = np.sqrt(1 - ms2)
    r = (2 - ms2) ** 2 - 4 * a_p * a_s
    static = (1 - soil.nu) / soil.mu
    with np.errstate(invalid="ignore", divide="ignore"):
        h = -ms2 * a_p / (soil.mu * r)
    return np.where(np.abs(m) < 1e-6 * soil.shear_wave_speed, static, h)


def eason_displacement(x: np.ndarray, y: float, v: float, soil: Soil) -> np.ndarray:
    """Steady-state vertical surface displacement per unit moving load [m/N]."""
    r = np.hypot(x, y)
    return _h(v * abs(y) / r, soil) / (2 * np.pi * r)


def test_closed_form_limits():
    """Limits: v -> 0 and the line of motion give Boussinesq; sideways it grows with v."""
    bous = (1 - SOIL.nu) / (2 * np.pi * SOIL.mu * 10.0)
    assert eason_displacement(np.array([0.0]), 10.0, 1e-3, SOIL)[0] == pytest.approx(bous, 1e-9)
    assert eason_displacement(np.array([10.0]), 1e-9, 150.0, SOIL)[0] == pytest.approx(bous,
                                                                                       1e-9)
    side = [eason_displacement(np.array([0.0]), 10.0, f * SOIL.rayleigh_speed, SOIL)[0] / bous
            for f in (0.3, 0.5, 0.8, 0.95)]
    assert np.all(np.diff(side) > 0) and side[0] > 1.0


@pytest.mark.parametrize("fraction", [0.3, 0.5, 0.8])
def test_moving_point_load_against_eason(fraction):
    """quasi_static_passage (no track, zeta = 0) against the closed form, velocity histories."""
    v = fraction * SOIL.rayleigh_speed
    p, y = 1.0e5, np.array([5.0, 10.0])
    qs = mv.quasi_static_passage(None, SOIL, [p], [0.0], v, y, f_max=6.0 * v / y[0])
    period = qs.t.size * (qs.t[1] - qs.t[0])
    t = qs.t[None, :] + period * np.arange(-300, 301)[:, None]
    err = []
    for j, yj in enumerate(y):
        dt = 1e-4 * yj / v      # d/dt of the closed form by central differences
        up = eason_displacement(v * (t + dt), yj, v, SOIL)
        dn = eason_displacement(v * (t - dt), yj, v, SOIL)
        ref = p * ((up - dn) / (2 * dt)).sum(axis=0)    # symmetric in X
        err.append(np.abs(qs.velocity[:, j] - ref).max() / np.abs(ref).max())
        # the field is not the static one carried along (the sideways growth is resolved)
        bous = p * (1 - SOIL.nu) / (2 * np.pi * SOIL.mu) * (
            (1 / np.hypot(v * (t + dt), yj) - 1 / np.hypot(v * (t - dt), yj)) / (2 * dt)
        ).sum(axis=0)
        assert np.abs(bous - ref).max() / np.abs(ref).max() > 0.02 * fraction
    assert max(err) < 4e-3, err    # measured 1.4e-3, 2.5e-3 (0.3 c_R) .. 5.3e-4, 8.9e-4 (0.8)


def test_eason_with_small_damping_tends_to_the_elastic_field():
    """With zeta = 1e-3 at 0.5 c_R: close to the elastic closed form (continuity in zeta)."""
    soil = dataclasses.replace(SOIL, shear_damping=1e-3, compression_damping=1e-3)
    v, p, y = 0.5 * SOIL.rayleigh_speed, 1.0e5, np.array([8.0])
    qs = mv.quasi_static_passage(None, soil, [p], [0.0], v, y, f_max=6.0 * v / y[0])
    period = qs.t.size * (qs.t[1] - qs.t[0])
    t = qs.t[None, :] + period * np.arange(-300, 301)[:, None]
    dt = 1e-4 * y[0] / v
    ref = p * ((eason_displacement(v * (t + dt), y[0], v, SOIL)
                 - eason_displacement(v * (t - dt), y[0], v, SOIL)) / (2 * dt)).sum(axis=0)
    assert np.abs(qs.velocity[:, 0] - ref).max() / np.abs(ref).max() < 1e-2
