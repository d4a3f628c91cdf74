"""Static state of the time-domain model: deflection vs closed form, wheel loads = weight share."""
from __future__ import annotations

import exudyn  # noqa: F401  (a missing Exudyn must fail these tests, not skip them)
import numpy as np
import pytest

from frequency.vehicle import static_wheel_loads
from railmbs.plan import make_plan
from railmbs.simulate import run_passage
from railmbs.track_assembly import static_foundation_stiffness
from td_helpers import one_axle


def _static(sc):
    plan = make_plan(sc)
    run = run_passage(sc, plan, record=True, n_steps=2)
    rec = run["recorder"]
    return plan, run, rec


def _winkler_deflection(sc, Q):
    """Infinite Euler beam on a Winkler foundation: w0 = Q beta / (2 k) [m] (Hetenyi 1946)."""
    k = static_foundation_stiffness(sc)
    EI = sc.track.rail.youngs_modulus * sc.track.rail.second_moment
    beta = (k / (4.0 * EI)) ** 0.25
    return Q * beta / (2.0 * k)


def _deflection_ratio(support):
    """Static rail deflection under the wheel over the Winkler closed form [-]."""
    sc = one_axle(support=support)
    plan, run, rec = _static(sc)
    idx, Nsh = run["model"].track.shape(plan.x0)
    v1 = float(run["q_static"][run["model"].n_vehicle + idx[0]] @ Nsh[0])
    return v1 / _winkler_deflection(sc, plan.static_loads[0])


def test_static_deflection_continuous_matches_winkler_beam():
    assert abs(_deflection_ratio("continuous") - 1.0) < 5e-3


@pytest.mark.parametrize("epw,tol_q1", [(10, 0.008), (20, 0.002)])
def test_static_moment_and_pad_force_continuous_match_winkler_beam(epw, tol_q1):
    """Under-wheel M1 = Q / (4 beta) and Q1 = d k w0 of the infinite Winkler beam.

    Measured: M1 -0.007 % / -0.0002 %, Q1 +0.47 % / +0.05 % at l_e = 0.20 / 0.10 m (the sleeper
    layer's nodal projection undone and interpolated cubically; linear between the nodes it was
    +1.3 % at the same wheel position).
    """
    from railmbs.simulate import _outputs

    sc = one_axle(f"simulation.elements_per_wavelength={epw}")
    plan, run, rec = _static(sc)
    wheel, _ = _outputs(plan, run)
    k = static_foundation_stiffness(sc)
    EI = sc.track.rail.youngs_modulus * sc.track.rail.second_moment
    beta = (k / (4.0 * EI)) ** 0.25
    Q = plan.static_loads[0]
    assert wheel["M1"][0, 0] / (Q / (4.0 * beta)) == pytest.approx(1.0, abs=1e-3)
    Q1 = wheel["Q1"][0, 0]
    assert Q1 / (sc.track.sleeper.spacing * k * _winkler_deflection(sc, Q)) == pytest.approx(
        1.0, abs=tol_q1)
    assert abs(wheel["a2"][0, 0]) < 1e-9


def test_static_deflection_discrete_close_to_smeared_support():
    # discrete pads every 0.6 m vs the smeared foundation: the known difference is a few per cent
    assert abs(_deflection_ratio("discrete") - 1.0) < 0.06


@pytest.mark.parametrize("name", ["one_axle_uic60", "two_axle_uic60", "skoda_e699_r65_sb8"])
def test_static_wheel_loads_equal_weight_share(name):
    from frequency.scenario import load_scenario

    sc = load_scenario(name, ["simulation.evaluation_length=1.0", "simulation.settle_length=1.0",
                              "track.support=\"discrete\""])
    plan = make_plan(sc, contact="hertz")
    run = run_passage(sc, plan, record=True, n_steps=2)
    rec = run["recorder"]
    from railmbs.simulate import _outputs

    wheel, _ = _outputs(plan, run)
    Q0 = wheel["Q"][0]
    share = static_wheel_loads(sc)
    np.testing.assert_allclose(Q0, share, rtol=1e-6)
    # and the weight share itself: total weight / wheels for a symmetric vehicle
    vm = plan.vehicle
    assert abs(Q0.sum() - vm.gravity_load.sum()) < 1e-6 * vm.gravity_load.sum()
    assert rec.nt >= 3


def test_seed_sequence_accepted_and_int_path_unchanged():
    """An int n and SeedSequence(n) give the same profile; a spawned child another one."""
    sc = one_axle()
    p_int = make_plan(sc, seed=11)
    p_ss = make_plan(sc, seed=np.random.SeedSequence(11))
    np.testing.assert_array_equal(p_int.rail_profile_z, p_ss.rail_profile_z)
    assert p_int.seed == 11 and isinstance(p_int.seed, int)
    kid = np.random.SeedSequence(11).spawn(2)[1]
    p_kid = make_plan(sc, seed=kid)
    p_kid2 = make_plan(sc, seed=np.random.SeedSequence(11, spawn_key=(1,)))
    np.testing.assert_array_equal(p_kid.rail_profile_z, p_kid2.rail_profile_z)
    assert not np.allclose(p_kid.rail_profile_z, p_int.rail_profile_z)


def test_reused_model_gives_the_passages_of_fresh_builds():
    """A worker's model reused across passages is bit for bit a fresh build.

    New roughness, reset state: every recorded row of two seeds, and again after another case
    was built in between.
    """
    from railmbs import model as rmodel

    sc = one_axle(support="discrete")
    nst = 60

    def rows(seed, reuse, contact="hertz"):
        plan = make_plan(sc, seed=seed, contact=contact)
        run = run_passage(sc, plan, n_steps=nst, reuse_model=reuse)
        rec = run["recorder"]
        return run["q_static"], rec.Rq[:nst], rec.Rv[:nst], rec.Ra[:nst]

    fresh = {s: rows(s, False) for s in (3, 4)}
    rmodel._CACHE.clear()
    first = rows(3, True)
    bm = rmodel._CACHE[0][1]
    second = rows(4, True)
    assert rmodel._CACHE[0][1] is bm  # the same Exudyn system, not rebuilt
    for got, ref in ((first, fresh[3]), (second, fresh[4])):
        for a, b in zip(got, ref):
            np.testing.assert_array_equal(a, b)
    rows(4, True, contact="linear")  # another case: rebuilt
    assert rmodel._CACHE[0][1] is not bm
    again = rows(3, True)
    for a, b in zip(again, fresh[3]):
        np.testing.assert_array_equal(a, b)
