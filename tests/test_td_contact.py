"""Non-linear contact, defects and bad parameters (issue 3, items 2 and 7).

Loss of contact under a wheel flat or large roughness, the linear option, clear errors.
"""
from __future__ import annotations

import exudyn  # noqa: F401  (a missing Exudyn must fail these tests, not skip them)
import numpy as np
import pytest

from frequency.defects import (DefectError, dipped_joint_profile, flat_depth, parse_defect,
                               wheel_flat_profile)
from railmbs.plan import PlanError, make_plan
from railmbs.simulate import simulate
from td_helpers import one_axle


def test_wheel_flat_gives_loss_of_contact_and_solver_survives():
    sc = one_axle(support="discrete", eval_len=4.0)
    r = simulate(sc, defects=[{"kind": "wheel_flat", "length": 0.06}], progress=False)
    cs = r.contact_statistics()
    Q = r.wheel["Q"]
    assert np.all(np.isfinite(Q))
    assert cs["loss_fraction"][0] > 0.0
    assert cs["Q_min"][0] == 0.0  # Hertz: no tension
    assert cs["Q_max"][0] > 2.0 * r.static_loads[0]  # impact after the flat
    # one impact per revolution of the wheel (radius 0.46 m): count separate loss episodes
    lost = (Q[:, 0] <= 0.0).astype(int)
    starts = np.count_nonzero(np.diff(lost) == 1)
    revolutions = r.info["speed"] * r.t[-1] / (2 * np.pi * 0.46)
    assert abs(starts - revolutions) <= 1.0


def test_large_roughness_gives_loss_of_contact():
    sc = one_axle("roughness.amplitude_scale=30.0", support="discrete", eval_len=4.0)
    r = simulate(sc, seed=2, progress=False)
    assert np.all(np.isfinite(r.wheel["Q"]))
    assert r.contact_statistics()["loss_fraction"][0] > 0.0


def test_linear_contact_may_go_into_tension():
    sc = one_axle("roughness.amplitude_scale=30.0", support="discrete", eval_len=4.0)
    r = simulate(sc, seed=2, contact="linear", progress=False)
    assert r.contact_statistics()["Q_min"][0] < 0.0


def test_step_too_coarse_for_contact_is_a_clear_error():
    sc = one_axle("simulation.time_step=2e-3")
    with pytest.raises(PlanError, match="too coarse for the contact"):
        make_plan(sc)


def test_track_shorter_than_vehicle_plus_run_is_a_clear_error():
    sc = one_axle("simulation.track_length=10.0")
    with pytest.raises(PlanError, match="track length 10 m is shorter than needed"):
        make_plan(sc)


def test_flat_longer_than_wheel_allows_is_a_clear_error():
    sc = one_axle()
    with pytest.raises(PlanError, match="wheel flat length 1 m is impossible"):
        make_plan(sc, defects=[{"kind": "wheel_flat", "length": 1.0}])
    with pytest.raises(PlanError, match="only 1 wheel$"):
        make_plan(sc, defects=[{"kind": "wheel_flat", "length": 0.05, "wheel": 3}])
    with pytest.raises(PlanError, match="beyond the run"):
        make_plan(sc, defects=[{"kind": "dipped_joint", "depth": 1e-3, "length": 1.0,
                                "position": 500.0}])
    with pytest.raises(PlanError, match="length"):
        make_plan(sc, defects=[{"kind": "wheel_flat", "length": -1.0}])


def test_errors_are_value_errors_with_one_line_causes():
    for exc in (PlanError("x"), DefectError("x")):
        assert isinstance(exc, ValueError)
    sc = one_axle("simulation.track_length=10.0")
    try:
        make_plan(sc)
    except ValueError as exc:
        assert "\n" not in str(exc)


def test_defect_profiles_and_parsing():
    R, L = 0.46, 0.05
    d0 = flat_depth(L, R)  # new flat: the chord's sagitta
    assert abs(d0 - L * L / (8 * R)) < 1e-3 * d0
    d = L * L / (16 * R)  # rounded flat of the same length
    s = np.linspace(0, 2 * 2 * np.pi * R, 20001)
    z = wheel_flat_profile(s, L, R, phase=0.3)
    assert abs(z.min() + d) < 1e-3 * d and z.max() == 0.0
    # periodic with the circumference
    zc = wheel_flat_profile(s + 2 * np.pi * R, L, R, phase=0.3)
    np.testing.assert_allclose(z, zc, atol=1e-12)
    zchord = wheel_flat_profile(s, L, R, phase=0.3, shape="chord")
    assert abs(zchord.min() + d0) < 1e-9
    x = np.linspace(0, 10, 1001)
    dj = dipped_joint_profile(x, 2e-3, 1.0, 5.0)
    assert dj.min() == -2e-3 and dj[0] == 0.0
    assert parse_defect("wheel_flat:length=0.05,wheel=2") == {"kind": "wheel_flat",
                                                              "length": 0.05, "wheel": 2}
    assert parse_defect("dipped_joint:depth=0.002,length=1,position=8")["position"] == 8.0
    for bad in ("flat:length=1", "wheel_flat:size=1", "wheel_flat:length=abc"):
        with pytest.raises(DefectError):
            parse_defect(bad)


def test_dipped_joint_raises_force_at_the_joint():
    sc = one_axle("simulation.roughness_source=\"none\"", support="discrete", eval_len=4.0)
    r = simulate(sc, defects=[{"kind": "dipped_joint", "depth": 2e-3, "length": 1.0,
                               "position": 4.0}], progress=False)
    Q = r.wheel["Q"][:, 0]
    s = r.wheel_x[:, 0] - r.x_lead0
    i = int(np.argmax(Q))
    assert 4.0 <= s[i] < 5.0  # P1/P2 peaks just after the kink
    assert Q.max() > 1.2 * r.static_loads[0]


def test_contact_object_follows_the_wheels_with_three_nodes_each():
    """Sliding contact object: each wheel's element and next node, padded when wheels share."""
    from types import SimpleNamespace

    from railmbs.contact import MovingContact

    le = 0.2
    plan = SimpleNamespace(x0=np.array([3.05, 2.95, 1.0]), speed=10.0, kH=np.ones(3),
                           k_lin=np.ones(3), static_loads=np.ones(3), p_static=np.ones(3),
                           contact="hertz", r_table=np.zeros((4, 3)), h=1e-4)
    track = SimpleNamespace(le=le, phi=0.0, x_nodes=le * np.arange(41))
    c = MovingContact(plan, track, np.array([0, 1, 2]), n_vehicle=3)
    assert c.n == 3 + 18 and len(c.nodes) == 9 and len(set(c.nodes)) == 9
    c.moving = True
    for t in (0.0, 0.0013, 0.004, 0.01, 0.05, 0.1, 0.2):
        c.follow(t)
        assert c.nodes == sorted(c.nodes) and len(set(c.nodes)) == 9
        for x in plan.x0 + plan.speed * t:
            e = min(int(x / le), 39)
            for k in (e, e + 1):  # element under the wheel: consecutive local coordinates
                assert c.loc[k] == c.loc[e] + 2 * (k - e)
            if e + 2 <= 40:
                assert c.loc[e + 2] == c.loc[e] + 4
    assert not c.follow(0.2)  # unchanged nodes: nothing to do
