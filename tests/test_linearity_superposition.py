"""Linearity study: Hertz against linear contact on the real time-domain model.

The linear passage at roughness factor s is s Q(1) + (1 - s) Q(0) with Q(0) the roughness-free
(rail-node passing, v/l_e) response; scaling Q(1) alone scaled that part too and left a
Hertz-linear difference of (1 - s) x 34.8 N rms at 10 m/s (+3.4 % on sigma_Q at x0.25) that did
not shrink with the amplitude. Hertz and linear contact agree to second order in the amplitude.
"""
import numpy as np
import pytest

import frequency
from validation.ensemble import make_executor
from validation.linearity import run_linearity, without_roughness


def test_hertz_linear_difference_shrinks_with_amplitude(tmp_path):
    """Same-profile Hertz and linear passages agree; the study's ratio is ~1 at small factors."""
    pytest.importorskip("exudyn")
    from railmbs.simulate import simulate

    sc = frequency.load_scenario("one_axle_uic60", overrides=["speed=10"])
    # direct: the roughness-free passages coincide (no start or node-passing offset between laws)
    q = {law: simulate(without_roughness(sc), seed=0, contact=law, progress=False)
         for law in ("hertz", "linear")}
    w = q["hertz"].window
    d0 = q["hertz"].wheel["Q"][w, 0] - q["linear"].wheel["Q"][w, 0]
    assert np.sqrt(np.mean(d0**2)) < 0.05  # measured 0.003 N (node passing alone before issue
    # 11: 34.8 N rms)
    with make_executor("serial", None, None) as (ex, _):
        lin = run_linearity(sc, tmp_path, executor=ex, progress=False, speeds=[10.0],
                            scales=[0.25, 1.0], passages=1, flat=False)
    dev = np.abs(np.array(lin.grids["hertz_over_linear"][0]) - 1.0)
    # measured 8.1e-6 at x0.25, 5.2e-5 at x1 (before: +3.4e-2 at x0.25): the share of sigma_Q
    # grows with the amplitude, as a second-order difference in Q must
    assert dev[0] < 0.003 and dev[1] < 0.003
    assert dev[0] < dev[1]
    # the roughness-free passage: 34.8 N rms (the v/l_e line) until issue 11 removed it (element's
    # local compliance at the contact, 20 elements per wavelength): measured 0.13 N
    assert lin.node_passing_sigma[0] < 0.5
    assert abs(lin.grids["linear_over_fd"][0][0] - lin.grids["linear_over_fd"][0][1]) < 1e-6
