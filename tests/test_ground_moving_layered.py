"""Moving loads on layered soil (frequency/ground/moving.py with a LayeredSoil) against references.

* layers that all equal the half-space reproduce the half-space's moving-load transfer;
* a moving harmonic point load as the Doppler superposition of the layered stationary Green's
  function (LayeredGreenTable, verified against the lifted-path integral in
  test_ground_layered.py);
* the critical speed of a soft layer over a stiffer half-space: the half-space of the layer's
  material for a thick layer, rising above it as the layer thins, below the layer's c_R while
  the line w = k v touches the dispersion curve there, and reported as not found when it does
  not (a thin layer).
"""
from __future__ import annotations

import warnings

import numpy as np
import pytest

from frequency import load_scenario
from frequency.ground import moving as mv
from frequency.ground.halfspace import Soil
from frequency.ground.layered import Layer, LayeredGreenTable, LayeredSoil

SOFT = Soil(150.0, 1800.0, poisson_ratio=0.33, shear_damping=0.05, compression_damping=0.05)
STIFF = Soil(300.0, 2000.0, poisson_ratio=0.3, shear_damping=0.05, compression_damping=0.05)
TRACK = mv.smeared_track(load_scenario("scenarios/skoda_e699_r65_sb8.toml", []).track)


def test_equal_layers_reproduce_the_halfspace():
    """Two layers of the half-space's material: receiver transfer and rail receptance equal."""
    stack = LayeredSoil((Layer(3.0, SOFT), Layer(2.0, SOFT)), SOFT)
    k = np.array([0.05, 0.3, 1.0, 3.0, 0.8])
    om = np.array([2.0, 30.0, 100.0, -200.0, 0.8 * 150.0])   # last: w = k v, v = 150 m/s
    y = [5.0, 12.0]
    got = mv.receiver_transfer(TRACK, stack, k, om, y)
    ref = mv.receiver_transfer(TRACK, SOFT, k, om, y)
    assert np.abs(got - ref).max() <= 1e-10 * np.abs(ref).max()
    alpha = mv.moving_rail_receptance(TRACK, stack, [0.0, 60.0], 40.0, k_max=8.0, nk=201)
    alpha_ref = mv.moving_rail_receptance(TRACK, SOFT, [0.0, 60.0], 40.0, k_max=8.0, nk=201)
    assert np.allclose(alpha, alpha_ref, rtol=1e-10)
    with pytest.raises(ValueError, match="at least one layer"):
        LayeredSoil((), SOFT)


def test_layered_moving_point_load_is_the_doppler_superposition():
    """u(w) = (1/v) int G_layered(x - xi, w) exp(-i (w - W) xi / v) d xi, soft 3 m over stiff."""
    stack = LayeredSoil((Layer(3.0, SOFT),), STIFF)
    v, big_omega, y = 30.0, 2 * np.pi * 15.0, 8.0
    f = np.array([11.0, 15.0, 19.0])
    om = 2 * np.pi * f
    k = (om - big_omega) / v
    prod = mv.strip_compliance(stack, k, om, [y], 0.0)[:, 0] / v
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)    # rounding floor far out (800 m)
        tab = LayeredGreenTable(list(stack.layers), STIFF, f, r_min=y, r_max=800.0)
    xi = np.linspace(0.0, 780.0, 78001)
    ref = np.array([2 * np.trapezoid(tab(fi, np.hypot(xi, y)) * np.cos(ki * xi), xi) / v
                    for fi, ki in zip(f, k)])
    err = np.abs(prod - ref) / np.abs(ref).max()
    assert err.max() < 1e-3, err          # measured 1.6e-4 .. 4.9e-4 (half-space: 1.1-3.2e-4)
    # the layering matters here: the half-space of the top layer differs by far more
    top = mv.strip_compliance(SOFT, k, om, [y], 0.0)[:, 0] / v
    assert (np.abs(top - ref) / np.abs(ref).max()).max() > 0.05
    neg = mv.strip_compliance(stack, k, -om, [y], 0.0)[:, 0] / v
    assert np.allclose(neg, np.conj(prod), rtol=1e-12)


def _crit(soil: Soil | LayeredSoil) -> dict[str, float]:
    return mv.critical_speed(TRACK, soil, k_range=(0.3, 6.0), nk=40)


def test_critical_speed_of_a_soft_layer_over_a_stiffer_halfspace():
    """Soft 150 m/s layer over 300 m/s: v_cr above the layer's half-space, below its c_R.

    Measured (the default scenario's track): 137.9 m/s on the half-space of the layer's
    material, 138.2 m/s under a 6 m layer, no touching below c_R = 139.8 m/s under a 3 m layer.
    """
    soft = _crit(SOFT)
    six = _crit(LayeredSoil((Layer(6.0, SOFT),), STIFF))
    three = _crit(LayeredSoil((Layer(3.0, SOFT),), STIFF))
    c_r = SOFT.rayleigh_speed
    assert soft["below_rayleigh"] and six["below_rayleigh"]
    assert six["rayleigh_speed_m_s"] == pytest.approx(c_r, rel=1e-12)
    assert soft["speed_m_s"] < six["speed_m_s"] < c_r
    assert not three["below_rayleigh"] and three["speed_m_s"] == pytest.approx(c_r, rel=1e-12)


@pytest.mark.slow
def test_critical_speed_of_a_thick_soft_layer_is_its_halfspace_value():
    """A 10 m layer (2 touching wavelengths): the layer's half-space value; 4.5 m in between."""
    soft = _crit(SOFT)
    ten = _crit(LayeredSoil((Layer(10.0, SOFT),), STIFF))
    mid = _crit(LayeredSoil((Layer(4.5, SOFT),), STIFF))
    six = _crit(LayeredSoil((Layer(6.0, SOFT),), STIFF))
    assert ten["speed_m_s"] == pytest.approx(soft["speed_m_s"], rel=3e-3)
    assert six["speed_m_s"] < mid["speed_m_s"] < SOFT.rayleigh_speed


@pytest.mark.slow
def test_ground_command_runs_the_moving_loads_on_the_layers(tmp_path):
    """`railmbs ground` with [[ground.layers]]: the moving-load part on the layered soil.

    Loam 180 m/s, 3.5 m over 300 m/s: the line touches below the layer's c_R (167.8 m/s),
    above the critical speed of the loam half-space (161.9 m/s); measured 163.5 m/s on the
    default band.
    """
    import json

    from railmbs_cli.main import main

    layer = ("ground.layers=[{thickness=3.5, shear_wave_speed=180.0, poisson_ratio=0.33, "
             "density=1850.0, shear_damping=0.03, compression_damping=0.03}]")
    assert main(["ground", "-o", str(tmp_path), "--no-figures", "--set", "frequency.count=256",
                 "--set", "ground.max_hz=60.0", "--set", "ground.shear_wave_speed=300.0",
                 "--set", layer]) == 0
    m = json.loads((tmp_path / "summary.json").read_text())["moving_loads"]
    assert m["model"].startswith("smeared track on the layered soil")
    assert m["critical_speed_below_rayleigh"]
    assert 161.9 < m["critical_speed_m_s"] < m["rayleigh_speed_m_s"]
