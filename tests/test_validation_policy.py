"""Pass/fail policy of the validation (issue 12): statuses, combination, sizing, verdicts.

The pure-policy tests check the interval test and the sizing against independent references
(scipy's chi-square quantiles, a Monte Carlo of chi-square variance estimates, the normal
approximation). The stand-in tests drive :func:`validation.pipeline.validate` with passages
that carry a bias or noise (``tests/standin.py``) and must produce ``fail``, ``unresolved`` and
an acceptance FAIL; a correct stand-in must PASS at the stated rate.
"""
import functools
import json
import math
import sys
from pathlib import Path

import numpy as np
import pytest
import scipy.stats

import frequency
from validation import cases, pipeline, policy
from validation.sizing import size_ensemble
from validation.windows import window_plan
from validation.windows import Window

sys.path.insert(0, str(Path(__file__).parent))
import standin  # noqa: E402

#: the stand-in imitating the reference (moving-load) prediction exactly
CORRECT = standin.standin_moving


@pytest.fixture
def cached(monkeypatch):
    """The cases' FD prediction memoised (it is the stand-in's own, built once)."""
    monkeypatch.setattr(cases, "build_prediction", standin.cached_prediction)


# ---------------------------------------------------------------- the interval test alone
def _ci(sigma, dof, conf):
    a = 1 - conf
    return (sigma * np.sqrt(dof / scipy.stats.chi2.ppf(1 - a / 2, dof)),
            sigma * np.sqrt(dof / scipy.stats.chi2.ppf(a / 2, dof)))


@pytest.mark.parametrize("sigma_td, dof, expect", [
    (1.000, 1e6, "pass"),        # CI +-0.27 % inside +-3 %
    (1.020, 1e5, "pass"),        # FD outside the CI but the CI inside the band: equivalent
    (1.050, 1e5, "fail"),        # CI wholly above the band
    (1.028, 2e4, "fail"),        # FD below the CI, CI across the upper edge
    (1.000, 2e3, "unresolved"),  # CI +-6 % contains FD and reaches across both edges
    (0.985, 8e3, "unresolved"),  # CI contains FD, reaches below 0.97
])
def test_sigma_test_statuses(sigma_td, dof, expect):
    """pass: CI inside (1 +- tol) sigma_FD; fail: sigma_FD outside the CI; else unresolved."""
    conf = 1 - 0.05 / 8
    t = policy.sigma_test(sigma_td, dof, 1.0, 0.03, conf)
    lo, hi = _ci(sigma_td, dof, conf)
    assert (t.ci_low, t.ci_high) == pytest.approx((lo, hi), rel=1e-12)
    assert t.status == expect
    assert t.fd_in_ci == (lo <= 1.0 <= hi)


def test_bonferroni_level_and_rule_from_settings():
    """Each of m intervals at 1 - alpha/m; the settings are the scenario's."""
    sc = frequency.load_scenario("one_axle_uic60", ["validation.confidence=0.9",
                                                    "validation.psd_fraction=0.8"])
    r = policy.Rule.from_settings(sc.validation, 8)
    assert r.test_confidence == pytest.approx(1 - 0.1 / 8)
    assert r.psd_fraction == 0.8 and r.power == sc.validation.power
    assert "Bonferroni" in r.describe()


def test_pass_probability_against_monte_carlo():
    """P(pass | correct) of the chi-square model against simulated variance estimates."""
    conf, tol = 1 - 0.05 / 8, 0.03
    rng = np.random.default_rng(np.random.SeedSequence(12))
    for dof in (4000.0, 10000.0, 20000.0):
        s = np.sqrt(rng.chisquare(dof, 20000) / dof)  # sigma_hat / sigma of a correct model
        lo, hi = _ci(s, dof, conf)
        mc = np.mean((lo >= 1 - tol) & (hi <= 1 + tol))
        p = policy.pass_probability(dof, tol, conf)
        assert p == pytest.approx(mc, abs=4 * np.sqrt(p * (1 - p) / s.size) + 1e-3), dof
        # a correct model fails (FD outside the CI) with probability 1 - conf
        assert np.mean((lo > 1) | (hi < 1)) == pytest.approx(1 - conf, abs=0.003)


def test_dof_for_power_solves_the_power_equation():
    """nu(power) exact, close to (z_a + z_p)^2 / (2 tol^2), and the sizing uses it."""
    conf, tol, power = 1 - 0.05 / 8, 0.03, 0.9
    nu = policy.dof_for_power(tol, conf, power)
    assert policy.pass_probability(nu, tol, conf) == pytest.approx(power, abs=1e-8)
    za, zp = scipy.stats.norm.ppf(0.5 + conf / 2), scipy.stats.norm.ppf(0.5 + power / 2)
    assert nu == pytest.approx((za + zp) ** 2 / (2 * tol**2), rel=0.03)
    sc = frequency.load_scenario("one_axle_uic60")
    win = Window(dt=1e-4, n_samples=12001, n_window=10001, window_s=1.0001)
    s = size_ensemble(sc, win, sc.validation)
    dof = lambda k: 2 * s.bandwidth_hz * k * win.window_s  # noqa: E731
    assert s.required_dof == pytest.approx(nu)
    n = s.plain_passages_needed  # the plain interval's need, the least such n
    assert policy.pass_probability(dof(n), tol, conf) >= power
    assert policy.pass_probability(dof(n - 1), tol, conf) < power
    # control variate at the correlation floor: N nu_1 / (1 - rho^2) (z / t_{N-2})^2, written
    # out here; the least such N, at least min_passages
    rho, zq = s.assumed_correlation, scipy.stats.norm.ppf(0.5 + conf / 2)
    cv = lambda k: dof(k) / (1 - rho**2) * (zq / scipy.stats.t.ppf(0.5 + conf / 2, k - 2)) ** 2  # noqa: E731
    assert cv(s.passages_needed) >= nu > cv(s.passages_needed - 1)
    assert s.passages == max(s.passages_needed, sc.validation.min_passages)
    assert s.passages < n / 10
    assert s.expected_pass_probability >= power


def _verdict(name, sigma_td, dof, rms=0.0, psd=1.0, rule=None):
    rule = rule or policy.Rule(0.95, 3, 0.9, 0.9)
    return policy.judge_quantity(name, sigma_td, dof, 1.0, rms, psd, rule, 100)


def test_acceptance_combination():
    """FAIL on any judged failure; UNRESOLVED while the primary is.

    Unresolved secondaries are listed with the passages that would resolve them.
    """
    rule = policy.Rule(0.95, 3, 0.9, 0.9)
    ok = _verdict("Q", 1.0, 1e6)
    z_open = _verdict("z", 1.0, 2e3)
    acc = policy.acceptance({"continuous": {"Q": ok, "z": z_open}}, rule)
    assert acc.verdict == "PASS" and acc.unresolved == ["continuous/z"]
    need = policy.dof_for_power(0.03, rule.test_confidence, 0.9) / (2e3 / 100)
    assert acc.resolve_passages["continuous/z"] == int(np.ceil(need))
    acc = policy.acceptance({"continuous": {"Q": _verdict("Q", 1.0, 2e3), "z": ok}}, rule)
    assert acc.verdict == "UNRESOLVED"
    bad_rms = _verdict("v1", 1.0, 1e6, rms=0.021)
    assert bad_rms.checks == {"sigma": "pass", "rms": "fail", "psd": "pass"}
    acc = policy.acceptance({"continuous": {"Q": ok, "v1": bad_rms}}, rule)
    assert acc.verdict == "FAIL" and acc.failed == ["continuous/v1"]
    bad_psd = _verdict("Q", 1.0, 1e6, psd=0.89)
    assert bad_psd.status == "fail"
    assert _verdict("Q", 1.0, 1e6, psd=0.89, rule=policy.Rule(0.95, 3, 0.9, 0.8)).status == "pass"


# ---------------------------------------------------------------- stand-in ensembles
def test_biased_and_noisy_standin_fail_the_acceptance(tmp_path, cached):
    """A 10 % gain on v1 and 5 % noise on M1 fail them, and the acceptance, with 8 passages.

    v1 fails its sigma (and rms) check, M1 its rms check (its sigma, 0.1 % high from the
    noise, passes): acceptance FAIL whatever Q. z is judged over the whole window by the
    control variate (its band-measured plain entry kept under ``band``) and passes.
    """
    fn = functools.partial(standin.standin_moving, bias={"v1": 0.10}, noise={"M1": 0.05})
    s = pipeline.validate(None, tmp_path, support="continuous", passages=8, kind="serial",
                          passage_fn=fn, progress=False, figures=False)
    c = s.cases["continuous"]
    q = c.quantities
    assert q["Q"].status == "pass"
    assert q["v1"].status == "fail" and q["v1"].verdict.checks["sigma"] == "fail"
    assert q["v1"].ratio == pytest.approx(1.10, abs=0.002)
    assert q["M1"].status == "fail"
    assert q["M1"].verdict.checks["rms"] == "fail" and q["M1"].verdict.checks["sigma"] == "pass"
    assert q["M1"].verdict.checks["psd"] == "pass"
    assert q["M1"].rms_difference == pytest.approx(0.05, rel=0.1)
    assert q["z"].sigma_measure == "window" and q["z"].status == "pass"
    acc = s.acceptance
    assert acc.verdict == "FAIL" and not acc.passed
    assert set(acc.failed) == {"continuous/v1", "continuous/M1"}
    md = (tmp_path / "report.md").read_text()
    assert "**acceptance: FAIL" in md
    assert "issue 4" not in md


@pytest.mark.parametrize("gain, verdict", [(0.0, "PASS"), (0.05, "FAIL"), (-0.04, "FAIL")])
def test_small_ensemble_tells_a_q_gain(tmp_path, cached, monkeypatch, gain, verdict):
    """8 passages, sigma by the control variate: a 4-5 % gain on Q FAILS, none PASSES.

    8 is the sized ensemble's floor (min_passages). The same-realisation rms check would
    catch the gain too; its tolerance is lifted here so
    that the sigma test alone decides.
    """
    t = policy.TOLERANCES["Q"]
    monkeypatch.setitem(policy.TOLERANCES, "Q", policy.Tolerance(1.0, t.sigma, t.reason, t.band))
    fn = functools.partial(standin.standin_moving, bias={"Q": gain})
    s = pipeline.validate(None, tmp_path, support="continuous", passages=8, kind="serial",
                          passage_fn=fn, progress=False, figures=False)
    q = s.cases["continuous"].quantities["Q"]
    assert s.acceptance.verdict == verdict, s.acceptance.failed
    assert q.verdict.checks["sigma"] == ("pass" if gain == 0 else "fail")
    assert q.ratio == pytest.approx(1 + gain, abs=0.002)
    js = json.loads((tmp_path / "validation.json").read_text())
    assert js["cases"]["continuous"]["quantities"]["Q"]["ci_method"] == "control_variate"


def test_few_passages_leave_the_verdict_unresolved(tmp_path, cached):
    """A correct stand-in with 2 passages cannot resolve sigma_Q to 3 %: UNRESOLVED.

    Too few for the control variate (>= 3): the plain interval. Not PASS, and with the number
    of passages that would resolve it: the control variate's (the a-priori sizing of the case
    needs 5 for Q; the plain chi-square interval would need ~150).
    """
    s = pipeline.validate(None, tmp_path, support="continuous", passages=2, kind="serial",
                          passage_fn=CORRECT, progress=False, figures=False)
    q = s.cases["continuous"].quantities["Q"]
    assert q.status == "unresolved" and q.verdict.sigma.fd_in_ci
    acc = s.acceptance
    assert acc.verdict == "UNRESOLVED" and not acc.passed and not acc.failed
    sc = frequency.load_scenario("one_axle_uic60")
    need = size_ensemble(sc, window_plan(sc), sc.validation).passages_needed
    assert 3 <= acc.resolve_passages["continuous/Q"] <= 2 * need


def test_psd_fraction_setting_drives_the_verdict(tmp_path, cached):
    """validation.psd_fraction changes both the statuses and the acceptance verdict."""
    s = pipeline.validate(None, tmp_path, overrides=["validation.psd_fraction=0.995"],
                          support="continuous", passages=40, kind="serial", passage_fn=CORRECT,
                          progress=False, figures=False)
    q = s.cases["continuous"].quantities["Q"]
    assert q.psd_fraction_in_band < 0.995
    assert q.verdict.checks["psd"] == "fail" and q.status == "fail"
    assert q.psd_fraction_tolerance == 0.995
    assert s.to_dict()["cases"]["continuous"]["quantities"]["Q"]["tolerance"]["psd_fraction"] \
        == 0.995
    assert s.acceptance.verdict == "FAIL"
    assert "continuous/Q" in s.acceptance.failed


def _rate(tmp_path, replicates, rule):
    """Verdicts of ``replicates`` independent sized ensembles of the correct stand-in."""
    from validation.ensemble import make_executor

    import dataclasses

    sc0 = frequency.load_scenario("one_axle_uic60")
    dt = 1 / 2000
    window = Window(dt=dt, n_samples=int(round((standin.STANDIN_SETTLE + 1.0) / dt)) + 1,
                    n_window=2001, window_s=2001 * dt)
    full = standin.cached_prediction(sc0, window.dt, window.n_samples, moving=True)
    pred = dataclasses.replace(full, frf={"moving": full.frf["moving"]})  # the reference only
    out = []
    with make_executor("serial") as (ex, _):
        for k in range(replicates):
            sc = sc0.model_copy(update={"validation": sc0.validation.model_copy(
                update={"seed": 1000 + k})})
            case = cases.run_case("continuous", sc, tmp_path / str(k), passage_fn=CORRECT,
                                  progress=False, rule=rule, window=window, executor=ex,
                                  pred=pred)
            out.append(policy.acceptance({"continuous": policy.judge_case(case, rule)}, rule))
    return out


def test_correct_standin_passes_at_the_stated_rate(tmp_path, cached, monkeypatch):
    """Sized ensembles of a correct model PASS at the stated rate.

    Stated: P(PASS) >= power - alpha (union bound), P(FAIL) <= alpha plus the PSD check's rate;
    here with every tolerance at 10 % so that an ensemble is ~15 passages (the table drives the
    sizing).
    """
    for n, t in policy.TOLERANCES.items():
        monkeypatch.setitem(policy.TOLERANCES, n, policy.Tolerance(0.1, 0.1, "test", t.band))
    rule = policy.Rule(0.95, 8, 0.9, 0.9)
    R = 20
    acc = _rate(tmp_path, R, rule)
    n_pass = sum(a.verdict == "PASS" for a in acc)
    n_fail = sum(a.verdict == "FAIL" for a in acc)
    stated = rule.power - (1 - rule.confidence)
    # one-sided binomial bounds at 0.1 %: the test fails if the rate is really below stated
    assert n_pass >= scipy.stats.binom.ppf(0.001, R, stated), [a.verdict for a in acc]
    assert n_fail <= scipy.stats.binom.isf(0.001, R, 0.10), [a.failed for a in acc]


@pytest.mark.slow
def test_correct_standin_pass_rate_with_the_real_table(tmp_path, cached):
    """As above with the real tolerance table (~158 passages per ensemble, 30 ensembles)."""
    rule = policy.Rule.from_settings(frequency.load_scenario("one_axle_uic60").validation, 8)
    R = 30
    acc = _rate(tmp_path, R, rule)
    verdicts = [a.verdict for a in acc]
    print("verdicts", {v: verdicts.count(v) for v in set(verdicts)},
          "failed", [a.failed for a in acc if a.failed])
    stated = rule.power - (1 - rule.confidence)
    assert verdicts.count("PASS") >= scipy.stats.binom.ppf(0.001, R, stated)
    assert verdicts.count("FAIL") <= scipy.stats.binom.isf(0.001, R, 0.10)


def test_passages_to_resolve_after_a_plain_interval_are_the_control_variates():
    """Below 3 passages: the passages to resolve are the control variate's, not chi-square's.

    The chi-square interval is used below 3 passages; what it tells the user to run is the
    number the control variate (used from 3 passages on) needs.

    Reference: the Satterthwaite degrees of freedom N nu_1 / (1 - rho^2) (z / t_{N-2})^2 of the
    control variate, written out here, at the correlation floor.
    """
    rule = policy.Rule.from_settings(frequency.load_scenario("one_axle_uic60").validation, 8)
    tol = policy.TOLERANCES["Q"]
    need = policy.dof_for_power(tol.sigma, rule.test_confidence, rule.power)
    nu1 = 70.0  # plain degrees of freedom per passage (2 B_e T)
    kw = dict(sigma_td=1.0, dof=2 * nu1, sigma_fd=1.0, rms=0.0, psd_fraction=1.0, rule=rule,
              passages=2)
    plain = policy.judge_quantity("Q", **kw)
    assert plain.passages_to_resolve == math.ceil(need / nu1)  # the chi-square count
    cv = policy.judge_quantity("Q", **kw, ci_method="chi2")
    z = scipy.stats.norm.ppf(0.5 + rule.test_confidence / 2)

    def dof(n):
        return n * nu1 / (1 - 0.999**2) * (z / scipy.stats.t.ppf(0.5 + rule.test_confidence / 2,
                                                                  n - 2))**2
    expected = next(n for n in range(3, 1000) if dof(n) >= need)
    assert cv.passages_to_resolve == expected
    assert 3 <= expected < plain.passages_to_resolve / 10
