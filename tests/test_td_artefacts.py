"""Numerical artefacts of the time-domain model at default settings (issue 11).

* element-passing line: on a smooth rail every sleeper-passing line of Q above 1 % of the
  largest, up to 300 Hz, within 3 % of a step- and mesh-converged run (20 and 60 m/s, discrete
  support); continuous support free of the v/l_e line;
* the element's local compliance against closed forms (clamped Euler beam; shear limit);
* fixed-sleeper read-outs on continuous support against the Winkler beam;
* ``track.discrete.wheel_offset`` placed exactly;
* coarse or altered meshes refused or warned;
* Newton iterations on a smooth rail not above those with roughness.

Lines are measured as ``docs/time_domain.md`` describes (:func:`railmbs.results.passing_lines`:
all harmonics of v/d and a constant in one least-squares fit over whole sleeper periods).
"""
from __future__ import annotations

import exudyn  # noqa: F401  (a missing Exudyn must fail these tests, not skip them)
import numpy as np
import pytest

from railmbs.plan import PlanError, make_plan
from railmbs.results import passing_lines
from railmbs.simulate import simulate
from td_helpers import one_axle

D = 0.6  # sleeper spacing of one_axle_uic60 [m]


def _smooth(v: float, *over: str, support: str = "discrete", eval_len: float = 3.0):
    return one_axle('simulation.roughness_source="none"', f"speed={v}", *over,
                    support=support, eval_len=eval_len)


def _lines(res, v: float, n: int = 12) -> np.ndarray:
    w = res.window
    return passing_lines(res.t[w], res.wheel["Q"][w, 0], v / D, n)


# ------------------------------------------------------------------ local compliance (closed forms)
def test_local_compliance_euler_is_clamped_beam_point_load():
    """c(xi) = L^3 xi^3 (1 - xi)^3 / (3 EI) (clamped-clamped beam, Roark table 8.1 case 1d)."""
    from railmbs.rail_fe import RailProperties, local_compliance

    p = RailProperties(EI=6.38e6, m=60.0, rhoI=0.2, kGA=np.inf, beam="rayleigh")
    xi = np.array([0.0, 0.1, 0.3, 0.5, 0.8, 1.0])
    L = 0.2
    np.testing.assert_allclose(local_compliance(p, L, xi),
                               L**3 * xi**3 * (1 - xi) ** 3 / (3 * p.EI), rtol=1e-12, atol=0)


def test_local_compliance_timoshenko_tends_to_shear_beam_and_to_euler():
    """Shear-rigid limit: the Euler value; bending-rigid limit: two shear spans in parallel."""
    from railmbs.rail_fe import RailProperties, local_compliance

    L, xi = 0.2, np.array([0.2, 0.5, 0.7])
    stiff = RailProperties(EI=6.38e6, m=60.0, rhoI=0.2, kGA=1e19, beam="timoshenko")
    np.testing.assert_allclose(local_compliance(stiff, L, xi),
                               L**3 * xi**3 * (1 - xi) ** 3 / (3 * stiff.EI), rtol=1e-6)
    kGA = 2.5e8
    shear = RailProperties(EI=1e14, m=60.0, rhoI=0.2, kGA=kGA, beam="timoshenko")
    np.testing.assert_allclose(local_compliance(shear, L, xi), L * xi * (1 - xi) / kGA,
                               rtol=1e-6)


# ------------------------------------------------------------------ element-passing line (item 1)
def _converged(v: float, eval_len: float, le: float = 0.05, h: float = 2e-5):
    return simulate(_smooth(v, f"simulation.element_length={le}", f"simulation.time_step={h}",
                            eval_len=eval_len), progress=False)


@pytest.mark.parametrize("v,eval_len", [(20.0, 3.0), (60.0, 6.0)])
def test_smooth_rail_sleeper_lines_match_converged_run(v, eval_len):
    """Lines k v/d <= 300 Hz above 1 % of the largest: within 3 % of l_e = 0.05 m, h = 2e-5 s.

    Measured (one-axle UIC60, discrete): 3rd line at 20 m/s 3.096 N against 3.097 N converged
    (old default l_e = 0.2 m without the local compliance: 18.4 N), at 60 m/s 11.55 against
    11.53 N (old 5x); 4th line at 60 m/s -1.4 %.
    """
    res = simulate(_smooth(v, eval_len=eval_len), progress=False)
    ref = _converged(v, eval_len)
    n = int(300.0 // (v / D))
    a, b = _lines(res, v)[:n], _lines(ref, v)[:n]
    # above 1 % of the largest in either run (an inflated line counts too: without the local
    # compliance the 6th line at 20 m/s is 7.3 N against 0.63 N converged)
    big = (b > 0.01 * b.max()) | (a > 0.01 * a.max())
    assert big.sum() >= 3
    np.testing.assert_allclose(a[big], b[big], rtol=0.03)
    assert res.info["element_length"] == pytest.approx(0.1)  # the default mesh rule


@pytest.mark.slow
@pytest.mark.parametrize("v,eval_len", [(20.0, 3.0), (60.0, 6.0)])
def test_converged_reference_is_converged(v, eval_len):
    """The reference of the test above against l_e = 0.025 m, h = 5e-6 s: lines within 0.3 %."""
    a = _lines(_converged(v, eval_len), v)
    b = _lines(_converged(v, eval_len, le=0.025, h=5e-6), v)
    n = int(300.0 // (v / D))
    big = b[:n] > 0.01 * b.max()
    np.testing.assert_allclose(a[:n][big], b[:n][big], rtol=3e-3)


def test_continuous_support_free_of_element_passing_line():
    """Smooth rail, continuous support, 10 m/s: the v/l_e line gone.

    sigma(Q) was 34.8 N (the v/l_e line); now 0.13 N, the v/l_e line 0.17 N in amplitude
    (3e-6 of the static load).
    """
    v = 10.0
    res = simulate(_smooth(v, support="continuous"), progress=False)
    w = res.window
    le = res.info["element_length"]
    line = passing_lines(res.t[w], res.wheel["Q"][w, 0], v / le, 3)
    assert line[0] < 0.5, line
    assert res.sigma("Q")[0] < 0.5


# --------------------------------------------------------- fixed-sleeper read-outs (item 2)
def _winkler(sc, x: float):
    """Winkler-beam deflection per N of load at distance x [m/N] and foundation k [N/m^2].

    The static infinite Euler beam on a Winkler foundation (Hetenyi 1946).
    """
    from railmbs.track_assembly import static_foundation_stiffness

    k = static_foundation_stiffness(sc)
    EI = sc.track.rail.youngs_modulus * sc.track.rail.second_moment
    b = (k / (4.0 * EI)) ** 0.25
    bx = b * abs(x)
    return b / (2.0 * k) * np.exp(-bx) * (np.cos(bx) + np.sin(bx)), k


@pytest.mark.parametrize("over", [(), ("simulation.element_length=0.2",)])
def test_fixed_sleeper_readouts_continuous_match_winkler_beam(over):
    """Static Q1 = d k w(x), v2 = W2(0) Q1 at the recorded sleeper next to the wheel, within 0.5 %.

    Before (raw nodal values of the projected layer): v2 +1.2 %, Q1 -2.3..-2.8 % at 0.2 m.
    """
    from frequency.sleeper import ritz_matrices
    from railmbs.simulate import _outputs, run_passage

    sc = one_axle("simulation.recorded_sleepers=[0.0]", *over)
    plan = make_plan(sc)
    run = run_passage(sc, plan, record=True, n_steps=2)
    _, sleeper = _outputs(plan, run)
    x_rec = run["recorder"].rec_x[0]
    wq, k = _winkler(sc, x_rec - plan.x0[0])
    Q = plan.static_loads[0]
    Q1_ref = D * k * wq * Q
    rz = ritz_matrices(sc.track)
    W2 = float(rz.seat @ np.linalg.solve(rz.K, rz.seat))
    assert sleeper["Q1"][0, 0] / Q1_ref == pytest.approx(1.0, abs=5e-3)
    assert sleeper["v2"][0, 0] / (W2 * Q1_ref) == pytest.approx(1.0, abs=5e-3)


# ---------------------------------------------------------------- wheel_offset (item 3)
@pytest.mark.parametrize("name,over,offset", [
    ("one_axle", ("track.discrete.wheel_offset=0.15",), 0.15),
    ("one_axle", ("track.discrete.wheel_offset=0.0",), 0.0),
    ("two_axle_uic60", (), 0.3),
])
def test_wheel_offset_is_placed_exactly(name, over, offset):
    """The leading wheel starts ``wheel_offset`` past a sleeper (was snapped: 0.15 -> 0.2 m)."""
    from frequency.scenario import load_scenario
    from railmbs.track_assembly import build_track

    sc = (one_axle(*over, support="discrete") if name == "one_axle"
          else load_scenario(name, list(over)))
    plan = make_plan(sc)
    tr = build_track(sc, plan.rail, plan.track_length, plan.le, plan.end_zone,
                     plan.end_damping, plan.sleeper_shift)
    for x, a in zip(plan.x0, plan.a):
        behind = tr.seat_x[tr.seat_x <= x + 1e-9].max()
        assert x - behind == pytest.approx((offset - a) % D, abs=1e-9)
    assert tr.length >= plan.track_length - 1e-9


def test_sleeper_off_the_nodes_is_refused():
    """A sleeper position between rail nodes is refused, not snapped."""
    from railmbs.track_assembly import build_track

    sc = one_axle(support="discrete")
    plan = make_plan(sc)
    with pytest.raises(ValueError, match="track.discrete.wheel_offset"):
        build_track(sc, plan.rail, plan.track_length, plan.le, plan.end_zone, plan.end_damping,
                    plan.sleeper_shift + 0.03)


# ---------------------------------------------------------------- coarse meshes (item 4)
@pytest.mark.parametrize("support,le", [("continuous", 5.0), ("discrete", 5.0),
                                        ("discrete", 0.7)])
def test_too_coarse_element_length_is_refused(support, le):
    """Fewer than 4 elements per bending wavelength at f_max: PlanError naming the setting."""
    with pytest.raises(PlanError, match=rf"simulation.element_length = {le:g} m is too coarse"):
        make_plan(one_axle(f"simulation.element_length={le}", support=support))


def test_altered_or_coarse_element_length_warns_with_the_value_used():
    """A length altered to fit the spacing, or coarser than the rule: warnings with the values."""
    plan = make_plan(one_axle("simulation.element_length=0.25", support="discrete"))
    assert plan.le == pytest.approx(0.2)
    text = " | ".join(plan.warnings)
    assert "simulation.element_length = 0.25 m is not a divisor" in text
    assert "using 0.2 m" in text
    assert "coarser than the mesh rule" in text
    assert make_plan(one_axle(support="discrete")).warnings == []
    old_rule = make_plan(one_axle("simulation.elements_per_wavelength=10", support="discrete"))
    assert "simulation.elements_per_wavelength = 10 (l_e = 0.202 m)" in old_rule.warnings[0]
    assert make_plan(one_axle("simulation.element_length=0.1", support="discrete")).warnings == []


def test_cli_refuses_coarse_mesh_with_exit_code_2(capsys):
    """The CLI: one line naming the setting and value, exit code 2, no traceback."""
    from railmbs_cli.main import main

    code = main(["simulate", "one_axle_uic60", "--set", "simulation.element_length=5",
                 "--no-progress", "--no-figures"])
    err = capsys.readouterr().err
    assert code == 2
    assert "simulation.element_length = 5 m" in err
    assert "Traceback" not in err


# ---------------------------------------------------------------- Newton scaling (item 5)
def test_newton_smooth_rail_not_more_iterations_than_rough():
    """Newton iterations per step on a smooth rail not above those with roughness.

    Before: 1.73 vs 1.12 (relative criterion only, scaled by the step's roughness-dominated
    initial residual); now 1.00 vs 1.08 (absolute tolerance on the fixed scale of
    railmbs.model.newton_absolute_tolerance).
    """
    sc_s = one_axle('simulation.roughness_source="none"', support="discrete", eval_len=2.0)
    sc_r = one_axle(support="discrete", eval_len=2.0)
    its = []
    for sc in (sc_s, sc_r):
        r = simulate(sc, seed=3, progress=False)
        its.append(r.info["newton_iterations"] / r.info["steps"])
    assert its[0] <= its[1], its
    assert its[0] < 1.2, its


def test_newton_absolute_tolerance_keeps_smooth_lines():
    """Lines of a smooth passage at the default tolerance vs 1e-7: within 0.5 %.

    Measured <= 0.2 % for the lines above 1 % of the largest.
    """
    v = 20.0
    a = _lines(simulate(_smooth(v), progress=False), v)
    b = _lines(simulate(_smooth(v, "simulation.newton_tolerance=1e-7"), progress=False), v)
    big = b > 0.01 * b.max()
    np.testing.assert_allclose(a[big], b[big], rtol=5e-3)


def test_cli_warns_on_altered_mesh_on_stderr_and_in_summary(tmp_path, capsys):
    """A warned mesh: ``warning:`` line on stderr and ``run.warnings`` in summary.json, exit 0."""
    import json

    from railmbs_cli.main import main

    code = main(["simulate", "one_axle_uic60", "-o", str(tmp_path), "--no-progress",
                 "--no-figures", "--set", 'track.support="discrete"',
                 "--set", "simulation.element_length=0.25",
                 "--set", "simulation.evaluation_length=0.5",
                 "--set", "simulation.settle_length=1.0",
                 "--set", "simulation.end_zone_length=3.0", "--set", "simulation.end_margin=2.0"])
    err = capsys.readouterr().err
    assert code == 0
    assert "warning: simulation.element_length = 0.25 m is not a divisor" in err
    summ = json.loads((tmp_path / "summary.json").read_text())
    assert any("using 0.2 m" in w for w in summ["run"]["warnings"])
