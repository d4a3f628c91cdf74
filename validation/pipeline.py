"""``railmbs validate``: run the ensembles, compare them with eq. 2.10, write the report.

The acceptance case (the default) is the one-axle vehicle on the continuous support of the
bundled ``one_axle_uic60`` scenario with linear contact, followed by the same train on the
discrete support (``validation.discrete_passages`` passages, judged against the moving periodic
model of :mod:`validation.periodic` with linear contact). For each case:

1. the passage plan of the time-domain model gives the time step and the evaluation window
   (no Exudyn needed); the ensemble is sized from the equivalent bandwidth of the eq. 2.10 PSD of
   Q so that a correct model's Q passes its interval test with probability ``power`` (the rule
   of :mod:`validation.policy`; unless ``passages`` is set);
2. the passages run in parallel (:func:`validation.ensemble.run_ensemble`), each written to disk
   as it finishes (a rerun resumes);
3. the frequency-domain FRFs are built on the FFT grid of the records
   (:func:`validation.prediction.build_prediction`: standing, and for the continuous support the
   moving load and the standing infinite track) and the comparisons of :mod:`validation.compare`
   are made; the reference for the pass/fail decision is the moving-load prediction on
   continuous support and the moving periodic model on discrete support (the time-domain wheel
   moves), eq. 2.10 beside them;
4. :mod:`validation.policy` gives every quantity its status and the acceptance verdict (PASS,
   FAIL or UNRESOLVED) from its tolerance table and the ``[validation]`` settings.
"""
from __future__ import annotations

import dataclasses
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import frequency
from frequency import outputs
from frequency.status import status
from validation import discrete_standing as standing
from validation import linearity as lin_study
from validation import numerics as num_study
from validation import policy, report
from validation.cases import run_case
from validation.ensemble import make_executor
from validation.passages import PassageFunction, check_engine, td_passage
from validation.records import WHEEL_QUANTITIES, PassageRecord
from validation.summary import ValidationResult, summarise_case
from validation.versions import software_versions
from validation.windows import window_plan

if TYPE_CHECKING:
    from frequency.scenario import Scenario

__all__ = ["ACCEPTANCE_SCENARIO", "validate", "validate_linearity"]

#: bundled scenario of the acceptance case
ACCEPTANCE_SCENARIO = "one_axle_uic60"


def validate(scenario: Scenario | None = None, outdir: str | Path = "validation-out", *,
             overrides: list[str] | None = None, support: str = "both",
             passages: int | None = None, discrete_passages: int | None = None,
             kind: str = "process", workers: int | None = None, scheduler: str | None = None,
             passage_fn: PassageFunction = td_passage, progress: bool = True,
             figures: bool = True, scenario_path: str | None = None, linearity: bool = False,
             numerics: bool = False) -> ValidationResult:
    """Run the validation of a scenario (default: the acceptance case) and write the report.

    Parameters
    ----------
    scenario : Scenario, optional
        Validated scenario (default: ``one_axle_uic60`` with its ``[validation]`` settings).
    outdir : path
        Output directory (``validation.json``, ``report.md``, ``report.html``, PNGs, passages).
    overrides : list of str, optional
        ``path=value`` overrides used when loading the default scenario.
    support : {"both", "continuous", "discrete", "scenario"}
        Cases: the scenario's support, the continuous one and/or the discrete one.
    passages, discrete_passages : int, optional
        Ensemble sizes (default: sized; ``validation.discrete_passages``).
    kind, workers, scheduler
        Executor (:func:`validation.ensemble.make_executor`).
    passage_fn : callable
        Passage function ``fn(scenario, index, seed, contact=, defects=) -> PassageRecord``
        (default the Exudyn model; tests pass a stand-in here).
    progress : bool
        Progress bars.
    figures : bool
        Write the PNG figures.
    scenario_path : str, optional
        Where the scenario came from (for the report).
    linearity : bool
        Also run the linearity study (:mod:`validation.linearity`) into the same report, with the
        validity map.
    numerics : bool
        Also run the numerical sensitivity study (:mod:`validation.numerics`).

    Returns
    -------
    ValidationResult
        The run's results (``to_dict()``: the content of ``validation.json``).
    """
    t0 = time.perf_counter()
    check_engine(passage_fn)
    scenario, scenario_path, out = _prepare(scenario, overrides, scenario_path, outdir)
    vs = scenario.validation
    phases: dict[str, float] = {"prepare": time.perf_counter() - t0}
    cases = []
    if support in ("both", "continuous"):
        cases.append(("continuous", _with_support(scenario, "continuous"), passages))
    if support in ("both", "discrete"):
        nd = discrete_passages if discrete_passages is not None else vs.discrete_passages
        if nd and nd > 0:
            cases.append(("discrete", _with_support(scenario, "discrete"), nd))
    if support == "scenario":
        cases.append((scenario.track.support, scenario, passages))
    results = {}
    raw = {}
    verdicts = {}
    # the family: every under-wheel quantity of every judged case (continuous support; discrete
    # support with linear contact), weighted (policy.quantity_weight)
    weights = [policy.quantity_weight(sc) for _, sc, _ in cases
               if policy.is_judged(sc, vs.contact) for _ in WHEEL_QUANTITIES]
    rules = {name: policy.Rule.from_settings(vs, policy.family_tests(
        weights or [1.0] * len(WHEEL_QUANTITIES), policy.quantity_weight(sc)))
        for name, sc, _ in cases}
    rule = rules[cases[0][0]] if cases else policy.Rule.from_settings(vs, len(WHEEL_QUANTITIES))
    warnings: list[str] = []
    t_ex = time.perf_counter()
    with make_executor(kind, workers, scheduler) as (ex, label):
        phases["executor start"] = time.perf_counter() - t_ex
        for name, sc, n in cases:
            t_case = time.perf_counter()
            window = None
            if passage_fn is td_passage:
                status(f"{name}: planning the passages (time step, track, window)", progress)
                window = window_plan(sc, vs.contact)
            rule_c = rules[name]
            case = run_case(name, sc, out, contact=vs.contact, passages=n, executor=ex,
                            passage_fn=passage_fn, progress=progress, window=window, rule=rule_c)
            case.ensemble = dataclasses.replace(case.ensemble, executor=label)
            raw[name] = case
            v = policy.judge_case(case, rule_c)
            judged = policy.is_judged(sc, vs.contact)
            if judged:
                verdicts[name] = v
            results[name] = summarise_case(case, rule_c, v)
            warnings += results[name].warnings(rule_c, judged)
            phases[f"{name} passages"] = case.ensemble.wall_s
            phases[f"{name} prediction and comparison"] = case.compare_wall_s
            phases[f"{name} other (window, sizing, verdicts)"] = max(
                0.0, time.perf_counter() - t_case - case.ensemble.wall_s - case.compare_wall_s)
        t_lin = time.perf_counter()
        lin = None
        if linearity:
            lin = lin_study.run_linearity(scenario, out, executor=ex, passage_fn=passage_fn,
                                          progress=progress)
            lin.executor = label
        num = None
        if numerics:
            num = num_study.run_numerics(_with_support(scenario, "continuous")
                                         if support != "scenario" else scenario, out,
                                         executor=ex, passage_fn=passage_fn, progress=progress)
        if linearity or numerics:
            phases["linearity and numerics studies"] = time.perf_counter() - t_lin
    std = None
    if any(sc.track.support == "discrete" for _, sc, _ in cases):  # FD only (a few seconds)
        status("discrete support: standing-load error against the moving model", progress)
        std = standing.run_standing_error(scenario, standing.study_speeds(scenario, linearity))
        phases["standing-load error (FD)"] = std.wall_s
    t_rep = time.perf_counter()
    result = ValidationResult(
        provenance=outputs.provenance(scenario, overrides, scenario_path),
        scenario=_scenario_info(scenario, scenario_path), software=software_versions(),
        cases=results, acceptance=policy.acceptance(
            verdicts, rule, {c: rules[c].test_confidence for c in verdicts})
        if verdicts else None,
        acceptance_case=scenario.name == ACCEPTANCE_SCENARIO, warnings=warnings,
        wall_s=time.perf_counter() - t0, created_utc=_now_utc(), numerics=num, linearity=lin,
        standing_error=std)
    lin_figs = []
    if lin is not None and figures:
        lin_figs = report.write_linearity_figures(lin.to_dict(), out)
    for w in warnings:
        print(f"warning: {w}", file=sys.stderr)
    d = result.to_dict()
    report.write(d, {n: c.to_dict() for n, c in raw.items()}, out, figures=figures,
                 linearity_figs=lin_figs, started=t0, progress=progress)
    result.wall_s = float(d["wall_s"])  # one wall time: the report's and the JSON's
    phases["report and figures"] = result.wall_s - (t_rep - t0)  # until the wall time is taken
    result.phases_s = phases
    result.passage_split_s = {name: passage_split(c.records) for name, c in raw.items()}
    result.write_json(out / "validation.json")
    return result


def passage_split(records: Sequence[PassageRecord]) -> dict[str, float]:
    """Wall seconds of a case's computed passages summed over the workers, by phase [s].

    ``integration`` (Exudyn's time stepping), ``static`` (static equilibrium) and ``outside``
    (the rest of each passage: plan and roughness, model build, recording); reused passages
    (from the store) count as they were computed. Empty for passage functions that do not
    report them.
    """
    keys = ("wall_passage", "wall_dynamic", "wall_static")
    if not records or any(r.info.get(k) is None for r in records for k in keys):
        return {}
    t, d, s_ = (float(sum(float(r.info[k]) for r in records)) for k in keys)
    return {"passages": float(len(records)), "total": t, "integration": d, "static": s_,
            "outside": t - d - s_}


def validate_linearity(scenario: Scenario | None = None,
                       outdir: str | Path = "validation-linearity", *,
                       overrides: list[str] | None = None,
                       kind: str = "process", workers: int | None = None,
                       scheduler: str | None = None, passage_fn: PassageFunction = td_passage,
                       progress: bool = True, figures: bool = True,
                       speeds: Sequence[float] | None = None,
                       scales: Sequence[float] | None = None,
                       passages: int | None = None, flat: bool = True,
                       scenario_path: str | None = None) -> ValidationResult:
    """Run the linearity study (:mod:`validation.linearity`) and write its report.

    Parameters are those of :func:`validate`; ``speeds`` [m/s], ``scales`` [-] and ``passages``
    [-] override the ``[validation]`` section, ``flat`` adds the wheel-flat runs.

    Returns
    -------
    ValidationResult
        No cases, no acceptance; the study in ``linearity``.
    """
    t0 = time.perf_counter()
    check_engine(passage_fn)
    scenario, scenario_path, out = _prepare(scenario, overrides, scenario_path, outdir)
    with make_executor(kind, workers, scheduler) as (ex, label):
        lin = lin_study.run_linearity(scenario, out, executor=ex, passage_fn=passage_fn,
                                      progress=progress, speeds=speeds, scales=scales,
                                      passages=passages, flat=flat)
    lin.executor = label
    std = None  # discrete support: the standing-load error at the study's speeds (FD only)
    if scenario.track.support == "discrete":
        std = standing.run_standing_error(scenario, lin.speeds)
    result = ValidationResult(
        provenance=outputs.provenance(scenario, overrides, scenario_path),
        scenario=_scenario_info(scenario, scenario_path), software=software_versions(),
        cases={}, acceptance=None, acceptance_case=scenario.name == ACCEPTANCE_SCENARIO,
        warnings=None, wall_s=0.0, created_utc=_now_utc(), linearity=lin, standing_error=std)
    figs = report.write_linearity_figures(lin.to_dict(), out) if figures else []
    d = result.to_dict()
    report.write(d, {}, out, figures=figures, linearity_figs=figs, started=t0, progress=progress)
    result.wall_s = float(d["wall_s"])
    result.write_json(out / "validation.json")
    return result


def _now_utc() -> str:
    return time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())


def _prepare(scenario: Scenario | None, overrides: list[str] | None, scenario_path: str | None,
             outdir: str | Path) -> tuple[Scenario, str | None, Path]:
    """Default (acceptance) scenario if none is given, and the output directory."""
    if scenario is None:
        scenario = frequency.load_scenario(ACCEPTANCE_SCENARIO, overrides=overrides)
        scenario_path = scenario_path or ACCEPTANCE_SCENARIO
    out = Path(outdir)
    out.mkdir(parents=True, exist_ok=True)
    return scenario, scenario_path, out


def _scenario_info(scenario: Scenario, source: str | None) -> dict:
    """Scenario identification for the report: name, source, speed, the whole scenario."""
    return {"name": scenario.name, "source": source, "speed_m_per_s": scenario.speed_ms,
            "validation": scenario.validation.model_dump(mode="json"),
            "scenario": scenario.model_dump(mode="json")}


def _with_support(scenario: Scenario, support: str) -> Scenario:
    tr = scenario.track.model_copy(update={"support": support})
    return scenario.model_copy(update={"track": tr})
