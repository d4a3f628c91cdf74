"""Typed validation results: statuses, warnings and their JSON form (no ensembles run)."""
from __future__ import annotations

import pytest

from validation import policy
from validation.cases import EnsembleStats
from validation.sizing import Sizing
from validation.summary import CaseSummary, QuantitySummary, ValidationResult

RULE = policy.Rule(0.95, 8, 0.9, 0.9)


def _quantity(sigma_td: float, dof: float, informative: bool = False) -> QuantitySummary:
    v = policy.judge_quantity("Q", sigma_td, dof, 1.0, 0.0, 1.0, RULE, 10)
    return QuantitySummary(
        name="Q", unit="N", verdict=v, informative=informative, sigma_measure="window",
        sigma_fd_eq210_axis=1.0, ci_method="chi2", ci_low_stated_level=v.sigma.ci_low,
        ci_high_stated_level=v.sigma.ci_high, rms_difference=0.0, rms_difference_no_lines=None,
        same_realisation_sigma_ratio=1.0, psd_fraction_in_band=1.0,
        psd_fraction_in_band_all_bins=1.0, psd_line_bins=0, psd_bins=10,
        generator_sigma_factor=1.0, psd_fraction_tolerance=RULE.psd_fraction)


def _case(q: QuantitySummary, sizing: Sizing | None = None, passages: int = 10) -> CaseSummary:
    stats = EnsembleStats(passages, passages, 0, {}, 1.0, "serial", "store")
    return CaseSummary(
        name="continuous", support="continuous", sleeper_model="rigid", contact="linear",
        speed_m_per_s=20.0, reference="moving", kinds=["moving"], passages=passages,
        ensemble=stats, sizing=sizing, window_s=1.0, time_step_s=1e-3,
        record_total_s=float(passages), band_hz=[1.0, 100.0], welch={}, passing_lines_hz=[],
        quantities={"Q": q})


def test_quantity_status_and_interval():
    """Statuses pass, fail, unresolved from the verdict; informative on an unjudged case."""
    ok, bad, open_ = _quantity(1.0, 1e6), _quantity(1.2, 1e6), _quantity(1.0, 2e3)
    assert (ok.status, bad.status, open_.status) == ("pass", "fail", "unresolved")
    info = _quantity(1.0, 1e6, informative=True)
    d = info.to_dict()
    assert info.status == "informative" and d["status_if_judged"] == "pass" and not d["pass"]
    assert ok.to_dict()["pass"] and "status_if_judged" not in ok.to_dict()
    # relative half width of the chi-square interval: (hi - lo) / (2 sigma_td)
    sg = open_.verdict.sigma
    assert open_.ci_halfwidth_rel == pytest.approx((sg.ci_high - sg.ci_low) / 2 / sg.sigma_td)
    assert open_.to_dict()["tolerance"]["psd_fraction"] == RULE.psd_fraction


def test_case_warnings_capped_and_unresolved():
    """A capped ensemble and an unresolvable quantity warn; an unjudged case only on the cap."""
    capped = Sizing(30.0, 1e4, 170.0, 1.0, 170, 100, True, RULE.test_confidence, 0.02, 0.6)
    c = _case(_quantity(1.0, 2e3), capped)
    w = c.warnings(RULE, judged=True)
    assert len(w) == 2
    assert "capped at validation.max_passages = 100" in w[0] and "170 passages" in w[0]
    assert w[1].startswith("continuous/Q: 10 passages resolve sigma_Q")
    assert len(c.warnings(RULE, judged=False)) == 1
    assert _case(_quantity(1.0, 1e6)).warnings(RULE, judged=True) == []


def test_result_json_without_and_with_acceptance():
    """No judged case: ``evaluated`` false; with one, the verdict and its rule."""
    c = _case(_quantity(1.0, 1e6))
    r = ValidationResult({"name": "x"}, {}, {"continuous": c}, None, False, [], 1.0, "t")
    assert r.to_dict()["acceptance"] == {"evaluated": False}
    acc = policy.acceptance({"continuous": {"Q": c.quantities["Q"].verdict}}, RULE)
    r.acceptance = acc
    d = r.to_dict()["acceptance"]
    assert d["evaluated"] and d["verdict"] == "PASS" and d["pass"]
    assert d["criteria"] == {"continuous/Q": "pass"} and d["load_motion_effect_Q"] is None
    assert d["rule"]["per_test_confidence"] == pytest.approx(RULE.test_confidence)
    assert r.to_dict()["cases"]["continuous"]["quantities"]["Q"]["status"] == "pass"
