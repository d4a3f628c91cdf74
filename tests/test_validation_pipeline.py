"""railmbs validate end to end: stand-in passages (fast) and the reduced real acceptance case."""
import functools
import json
import sys
from pathlib import Path

import numpy as np
import pytest

import frequency
from frequency.outputs import SCHEMA_VERSION, loads_strict
from railmbs_cli.main import main
from validation import pipeline
from validation.sizing import size_ensemble
from validation.windows import Window

sys.path.insert(0, str(Path(__file__).parent))
from html_check import check_rendered, check_report_html  # noqa: E402
from standin import standin_moving, standin_passage  # noqa: E402


def test_pipeline_with_standin_writes_report(tmp_path):
    """Sized or fixed ensembles, report files, per-quantity entries with tolerances."""
    pipeline.validate(None, tmp_path, passages=8, discrete_passages=4, kind="serial",
                      passage_fn=standin_passage, progress=False)
    for f in ("validation.json", "report.md", "report.html", "psd_continuous.png",
              "time_continuous.png", "sigma_continuous.png", "psd_discrete.png"):
        assert (tmp_path / f).is_file(), f
    # strict JSON (no bare Infinity) with the provenance of every summary
    js = loads_strict((tmp_path / "validation.json").read_text())
    assert js["schema_version"] == SCHEMA_VERSION and js["code_version"]
    assert js["resolved_scenario"]["name"] == "one_axle_uic60" and js["overrides"] == []
    q = js["cases"]["continuous"]["quantities"]["Q"]
    for key in ("sigma_fd", "sigma_td", "ci_low", "ci_high", "ratio", "rms_difference",
                "tolerance", "pass"):
        assert key in q
    assert q["rms_difference_standing"] < 1e-6  # the stand-in is the standing-load FD model
    assert q["rms_difference"] < 0.02
    assert js["cases"]["continuous"]["reference"] == "moving"
    assert abs(js["cases"]["continuous"]["load_motion_effect"]["Q"]) < 0.01
    assert "sleeper_passing" in js["cases"]["discrete"]
    assert js["software"]["numpy"]
    assert "<table>" in (tmp_path / "report.html").read_text()
    # self-contained: the six figures embedded (PNG), the verdict first, provenance, no "issue 4"
    page = check_report_html(tmp_path / "report.html", min_images=6)
    verdict = page["ids"]["verdict"]
    assert verdict.startswith("acceptance: ") and js["acceptance"]["verdict"] in verdict
    text = page["text"]
    assert text.index(verdict) < text.index("continuous support (")
    assert "issue 4" not in text and "Provenance" in text and "code version" in text
    # one wall time: the report states the one of validation.json
    from frequency.formatting import fmt_seconds

    assert f"wall time {fmt_seconds(js['wall_s'])}" in (tmp_path / "report.md").read_text()
    check_rendered(tmp_path / "report.html", "validate_report", tmp_path, verdict)
    # the wall time by phase: every phase present, their sum within the total
    ph = js["phases_s"]
    for key in ("prepare", "executor start", "continuous passages",
                "continuous prediction and comparison", "discrete passages",
                "report and figures"):
        assert ph[key] >= 0.0, key
    assert sum(ph.values()) <= js["wall_s"] * (1 + 1e-9)
    assert js["passage_split_s"]["continuous"] == {}  # the stand-in reports no solver times


def test_passage_split_sums_the_phases():
    """Integration, static and outside add up to the passages' wall time; missing -> empty."""
    from validation.records import PassageRecord

    def rec(total, dyn, sta):
        r = PassageRecord.__new__(PassageRecord)
        r.info = {"wall_passage": total, "wall_dynamic": dyn, "wall_static": sta}
        return r

    sp = pipeline.passage_split([rec(1.0, 0.6, 0.1), rec(2.0, 1.5, 0.2)])
    assert sp == pytest.approx({"passages": 2.0, "total": 3.0, "integration": 2.1,
                                "static": 0.3, "outside": 0.6})
    bad = rec(1.0, 0.6, 0.1)
    del bad.info["wall_static"]
    assert pipeline.passage_split([bad]) == {}
    assert pipeline.passage_split([]) == {}


def test_api_verdict_with_few_passages_is_unresolved(tmp_path):
    """2 passages of a correct stand-in cannot resolve sigma_Q to 3 %: UNRESOLVED.

    (Too few for the control variate: the plain interval, 2 B_e N T degrees of freedom.)
    """
    s = pipeline.validate(None, tmp_path, passages=2, support="continuous", kind="serial",
                          passage_fn=standin_moving, progress=False, figures=False)
    assert s.acceptance is not None and s.acceptance.verdict == "UNRESOLVED"
    assert "continuous/Q" in s.acceptance.unresolved
    js = json.loads((tmp_path / "validation.json").read_text())
    assert js["acceptance"]["verdict"] == "UNRESOLVED"
    q = s.cases["continuous"].quantities["Q"]
    assert js["cases"]["continuous"]["quantities"]["Q"]["sigma_td"] == pytest.approx(q.sigma_td)
    assert js["cases"]["continuous"]["quantities"]["Q"]["status"] == q.status == "unresolved"


def test_cli_validate_and_linearity_with_standin(tmp_path, capsys, monkeypatch):
    """The sub-command (acceptance and linearity study) through railmbs_cli.main.

    The stand-in passages enter through the Python API (the pipeline's ``passage_fn``).
    """
    monkeypatch.setattr(pipeline, "validate",
                        functools.partial(pipeline.validate, passage_fn=standin_moving))
    monkeypatch.setattr(pipeline, "validate_linearity",
                        functools.partial(pipeline.validate_linearity,
                                          passage_fn=standin_passage))
    rc = main(["validate", "-o", str(tmp_path / "a"), "--passages", "2", "--support",
               "continuous", "--executor", "serial", "--no-progress"])
    # 2 passages (the plain interval, too few for the control variate) cannot resolve sigma_Q
    # to 3 %: the verdict says so, exit code 3
    printed = capsys.readouterr().out
    assert "acceptance: UNRESOLVED" in printed
    assert "  phases: prepare " in printed and "continuous passages " in printed
    assert rc == 3
    rc = main(["validate", "--study", "linearity", "-o", str(tmp_path / "l"), "--speeds", "20",
               "--scales", "1", "16", "--passages", "2", "--executor", "serial", "--no-progress"])
    assert rc == 0
    js = json.loads((tmp_path / "l" / "validation.json").read_text())
    lin = js["linearity"]
    assert (tmp_path / "l" / "validity_map.png").is_file()
    assert lin["hertz_over_linear"][0][0] == pytest.approx(1.0, abs=1e-9)  # no loss at x1
    assert lin["loss_fraction"][0][1] > 0.0  # x16: contact lost (the stand-in clips Q at 0)
    assert lin["hertz_over_linear"][0][1] < 1.0


def test_sizing_targets_the_halfwidth():
    """With validation.target_halfwidth set, the ensemble is sized for that interval.

    +-1.5 % at the per-test level: the least N whose control-variate interval (at the assumed
    correlation floor) is that narrow; capped at max_passages.
    """
    from validation import statistics as st

    sc = frequency.load_scenario("one_axle_uic60", ["validation.target_halfwidth=0.015",
                                                    "validation.min_passages=3",
                                                    "validation.max_passages=1000"])
    win = Window(dt=1e-4, n_samples=12001, n_window=10001, window_s=1.0001)
    s = size_ensemble(sc, win, sc.validation)
    assert 20 < s.bandwidth_hz < 60
    assert s.per_test_confidence == pytest.approx(1 - 0.05 / 8)
    assert s.expected_halfwidth <= 0.015
    wider = st.control_variate_dof(s.passages - 1, s.dof_per_passage, s.assumed_correlation,
                                   s.per_test_confidence)
    assert st.relative_halfwidth(wider, s.per_test_confidence) > 0.015
    assert not s.capped
    tight = sc.validation.model_copy(update={"max_passages": 20, "target_halfwidth": 0.002})
    capped = size_ensemble(sc, win, tight)
    assert capped.capped and capped.passages == 20


def test_reduced_acceptance_case_with_exudyn(tmp_path):
    """Reduced acceptance case (real time-domain model, 8 passages, continuous, linear)."""
    pytest.importorskip("exudyn")
    s = pipeline.validate(None, tmp_path, support="continuous", passages=8, progress=False,
                          figures=False).to_dict()
    c = s["cases"]["continuous"]
    q = c["quantities"]["Q"]
    assert q["rms_difference"] < 0.02
    # the control-variate interval (+-0.05 % here) may exclude sigma_FD (measured TD/FD
    # 1.0022 on 8 passages) and still lie in the +-3 % band: pass
    assert q["ci_method"] == "control_variate" and q["status"] == "pass"
    assert abs(q["ratio"] - 1) < 0.01
    assert q["psd_fraction_in_band"] >= 0.9
    assert c["quantities"]["v1"]["rms_difference"] < 0.02
    # under-wheel support quantities at the contact point (measured earlier, 32 passages: Q1 rms
    # 4.5 %, 0.8 % without the v/l_e lines; M1 rms 0.8 %; a2 rms 1.8 %); by the control variate
    # 8 passages resolve every sigma (main job: all pass, TD/FD 1.0012-1.0029)
    q1 = c["quantities"]["Q1"]
    assert q1["status"] != "fail" and q1["rms_difference_no_lines"] < 0.02
    assert q1["rms_difference"] < 0.07
    for n, tol in (("M1", 0.02), ("a2", 0.03), ("v2", 0.03), ("Q2", 0.03)):
        assert c["quantities"][n]["rms_difference"] < tol, n
        assert c["quantities"][n]["status"] != "fail", n
    assert s["acceptance"]["verdict"] == "PASS"
    assert c["control_variate"]["control_variate"]["Q"][0]["correlation"] > 0.999
    assert c["control_variate"]["plain"]["Q"][0]["ci_method"] == "satterthwaite"
    assert not s["acceptance"]["failed"]
    assert abs(c["load_motion_effect"]["Q"]) < 0.01
    assert not c["ensemble"]["failed"]
    assert np.isfinite(c["quantities"]["z"]["sigma_td"])


def test_validation_section_fields_state_units():
    """Every [validation] field's description ends with its unit in brackets."""
    import re

    from frequency.scenario.validation import ValidationSection

    for name, f in ValidationSection.model_fields.items():
        assert re.search(r"\[[^\]]+\]$", f.description or ""), name


def test_numerics_study_runs_every_variant(tmp_path):
    """The numerical sensitivity study reruns the same seeds with one setting refined."""
    from validation import numerics

    sc = frequency.load_scenario("one_axle_uic60")
    var = numerics.variants(sc)
    assert var["time step / 2"][0].simulation.time_step == pytest.approx(
        var["baseline"][0].simulation.time_step / 2)
    out = numerics.run_numerics(sc, tmp_path, executor=None, passage_fn=standin_passage,
                                passages=1, progress=False)
    assert set(out.variants) == set(var)
    assert all(v.quantities["Q"].rms_difference < 0.02 for v in out.variants.values())
