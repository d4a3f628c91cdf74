"""``railmbs validate``: run the ensembles, compare them with eq. 2.10, write the report.

The acceptance case (the default) is the one-axle vehicle on the continuous support of the
bundled ``one_axle_uic60`` scenario with linear contact, followed by the same train on the
discrete support (sleeper passing quantified). For each case:

1. the passage plan of the time-domain model gives the time step and the evaluation window
   (no Exudyn needed); the ensemble is sized from the equivalent bandwidth of the eq. 2.10 PSD of
   Q so that a correct model's Q passes its interval test with probability ``power`` (the rule
   of :mod:`validation.policy`; unless ``passages`` is set);
2. the passages run in parallel (:func:`validation.ensemble.run_ensemble`), each written to disk
   as it finishes (a rerun resumes);
3. the frequency-domain FRFs are built on the FFT grid of the records
   (:func:`validation.prediction.build_prediction`: standing, and for the continuous support the
   moving load and the standing infinite track) and the comparisons of :mod:`validation.compare`
   are made; the reference for the pass/fail decision is the moving-load prediction where it
   exists (the time-domain wheel moves), else eq. 2.10;
4. :mod:`validation.policy` gives every quantity its status and the acceptance verdict (PASS,
   FAIL or UNRESOLVED) from its tolerance table and the ``[validation]`` settings.
"""
from __future__ import annotations

import dataclasses
import functools
import json
import platform
import sys
import time
from collections.abc import Callable, Sequence
from concurrent.futures import Executor
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from validation import compare as cmp
from validation import policy
from validation import statistics as st
from validation.ensemble import EnsembleStore, make_executor, run_ensemble
from validation.passages import PassageFunction, td_passage
from validation.prediction import build_prediction, generator_variance_factor
from railmbs.results import _jsonable
from validation.records import WHEEL_QUANTITIES, PassageRecord

if TYPE_CHECKING:
    from frequency.scenario import Scenario
    from frequency.sections.validation import ValidationSection
    from validation.prediction import FDPrediction

__all__ = ["ACCEPTANCE_SCENARIO", "software_versions", "window_plan", "size_ensemble",
           "run_case", "judge_case", "validate", "validate_linearity", "case_summary"]

#: bundled scenario of the acceptance case
ACCEPTANCE_SCENARIO = "one_axle_uic60"


def software_versions() -> dict:
    """Versions of Python and the libraries used [-]."""
    import importlib.metadata as md

    out: dict[str, str | None] = {"python": platform.python_version(),
                                  "platform": platform.platform()}
    for pkg in ("railmbs", "numpy", "scipy", "exudyn", "dask", "distributed", "matplotlib",
                "pydantic", "xarray"):
        try:
            out[pkg] = md.version(pkg)
        except md.PackageNotFoundError:
            out[pkg] = None
    return out


def window_plan(scenario: Scenario, contact: str = "linear") -> dict:
    """Time step and evaluation window of the scenario's passages (:mod:`railmbs.plan`).

    Returns ``dt`` [s], ``n_samples`` and ``n_window`` [-], ``window_s`` [s].
    """
    from railmbs.plan import make_plan

    plan = make_plan(scenario, seed=0, contact=contact)
    t = plan.t
    nw = int(np.count_nonzero(t >= plan.t_eval - 1e-9 * plan.h))
    return {"dt": float(plan.h), "n_samples": int(t.size), "n_window": nw,
            "window_s": nw * float(plan.h), "element_length": float(plan.le)}


def size_ensemble(scenario: Scenario, window: dict, vs: ValidationSection,
                  rule: policy.Rule | None = None) -> dict:
    """Number of passages with which a correct model's primary quantity passes (the rule).

    The equivalent bandwidth B_e of the eq. 2.10 PSD of Q (weighted by the window's mean
    removal) gives nu = 2 B_e N T_window degrees of freedom for N passages; N is the least with
    :func:`validation.policy.pass_probability` (nu) >= ``vs.power`` at the rule's per-test level
    (or, with ``vs.target_halfwidth`` set, the least giving that interval half width), clipped to
    [min_passages, max_passages].

    Parameters
    ----------
    scenario : Scenario
        Scenario of the passages.
    window : dict
        ``dt`` [s], ``n_window`` [-], ``window_s`` [s] (:func:`window_plan`).
    vs : ValidationSection
        ``[validation]`` settings.
    rule : policy.Rule, optional
        Default: the family of all under-wheel quantities of one case.

    Returns
    -------
    dict
        ``bandwidth_hz``, ``required_dof``, ``required_record_s``, ``window_s``,
        ``passages_needed``, ``passages``, ``expected_halfwidth`` (at the per-test level),
        ``expected_pass_probability``, ``capped``.
    """
    import frequency

    rule = rule or policy.Rule.from_settings(vs, len(WHEEL_QUANTITIES))
    tol = policy.TOLERANCES[rule.primary].sigma
    res = frequency.solve(scenario)
    w = st.mean_removal_weight(res.f_hz, window["n_window"], window["dt"])
    S = res.quantity(rule.primary).psd[:, 0] * w
    Be = st.equivalent_bandwidth(res.f_hz, S)
    if vs.target_halfwidth is not None:
        nu = 2.0 * Be * st.required_duration(vs.target_halfwidth, Be, rule.test_confidence)
    else:
        nu = policy.dof_for_power(tol, rule.test_confidence, rule.power)
    n = policy.passages_for(nu, Be, window["window_s"])
    n_used = int(min(max(n, vs.min_passages), vs.max_passages))
    dof = 2 * Be * n_used * window["window_s"]
    return {"bandwidth_hz": Be, "required_dof": nu, "required_record_s": nu / (2.0 * Be),
            "window_s": window["window_s"], "passages_needed": n, "passages": n_used,
            "capped": n > vs.max_passages, "per_test_confidence": rule.test_confidence,
            "expected_halfwidth": st.relative_halfwidth(dof, rule.test_confidence),
            "expected_pass_probability": policy.pass_probability(dof, tol,
                                                                 rule.test_confidence)}


def _engine_label(fn: Callable[..., PassageRecord]) -> str:
    """``module.name`` of a passage function; a ``functools.partial`` adds its keywords."""
    if isinstance(fn, functools.partial):
        kw = ", ".join(f"{k}={v!r}" for k, v in sorted(fn.keywords.items()))
        return f"{_engine_label(fn.func)}({kw})"
    return f"{fn.__module__}.{fn.__qualname__}"


def _description(scenario: Scenario, contact: str, defects: Sequence[dict[str, Any]] | None,
                 engine: str) -> dict:
    return {"scenario": scenario.model_dump(mode="json"), "contact": contact,
            "defects": defects, "engine": engine}


def run_case(name: str, scenario: Scenario, outdir: Path, *, contact: str = "linear",
             defects: Sequence[dict[str, Any]] | None = None, passages: int | None = None,
             executor: Executor | None = None, passage_fn: PassageFunction = td_passage,
             progress: bool = True, window: dict | None = None,
             names: Sequence[str] | None = None, prediction: bool = True,
             rule: policy.Rule | None = None, pred: FDPrediction | None = None) -> dict:
    """Run (or resume) one ensemble and compare it with the frequency domain.

    Parameters
    ----------
    name : str
        Case label (directory ``outdir/passages/name``).
    scenario : Scenario
        Scenario of the passages.
    outdir : Path
        Output directory.
    contact : {"linear", "hertz"}
        Contact law.
    defects : list, optional
        Defect mappings for the passages.
    passages : int, optional
        Number of passages (default: sized, :func:`size_ensemble`).
    executor : Executor, optional
        Shared executor.
    passage_fn : callable
        ``fn(scenario, index, seed, contact=, defects=) -> PassageRecord``.
    progress : bool
        Progress bar.
    window : dict, optional
        Result of :func:`window_plan` (else from a pilot passage).
    names : sequence of str, optional
        Quantities compared (default all under-wheel records).
    prediction : bool
        Build the frequency-domain prediction and the comparisons.
    rule : policy.Rule, optional
        Rule the ensemble is sized for (default: one case of ``names``).
    pred : FDPrediction, optional
        Prediction on the records' grid to reuse (:func:`validation.prediction.build_prediction`
        of the same scenario, step and length; its kinds are the kinds compared).

    Returns
    -------
    dict
        ``records``, ``pred``, ``sizing``, ``ensemble``, ``det`` (per kind), ``stat`` (per kind),
        ``reference`` and, for the discrete support, ``sleeper_passing``.
    """
    vs = scenario.validation
    names = list(names or WHEEL_QUANTITIES)
    engine = _engine_label(passage_fn)
    store = EnsembleStore(Path(outdir) / "passages" / name,
                          _description(scenario, contact, defects, engine))
    task = functools.partial(passage_fn, scenario, contact=contact, defects=defects)
    sizing = None
    given = passages if passages is not None else vs.passages
    if given is None:
        if window is None:
            pilot = store.done()
            if not pilot:
                run_ensemble(task, 1, vs.seed, store, kind="serial", progress=False)
            rec0 = store.load([0])[0]
            window = {"dt": rec0.dt, "n_samples": rec0.t.size,
                      "n_window": int(np.count_nonzero(rec0.window)),
                      "window_s": rec0.duration}
        sizing = size_ensemble(scenario, window, vs,
                               rule or policy.Rule.from_settings(vs, len(names)))
        n = sizing["passages"]
    else:
        n = int(given)
    t0 = time.perf_counter()
    ens = run_ensemble(task, n, vs.seed, store, executor=executor, progress=progress,
                       desc=f"{name} passages")
    out: dict[str, Any]  # the case: records, prediction, comparisons
    out = {"name": name, "scenario": scenario, "contact": contact, "defects": defects,
           "records": ens.records, "sizing": sizing,
           "ensemble": {"passages": n, "computed": len(ens.computed), "reused": len(ens.reused),
                        "failed": ens.failed, "wall_s": time.perf_counter() - t0,
                        "executor": ens.executor, "store": str(store.root)}}
    if not ens.records:
        raise RuntimeError(f"case {name}: every passage failed: "
                           f"{next(iter(ens.failed.values()), '?')}")
    if not prediction:
        return out
    t1 = time.perf_counter()
    recs = ens.records
    # moving-load FRFs also for the discrete support (smeared continuous track, informative)
    if pred is None:
        pred = build_prediction(scenario, recs[0].dt, recs[0].t.size, pad_time=vs.pad_time,
                                moving=True)
    out["pred"] = pred
    ref = "moving" if scenario.track.support == "continuous" else "standing"
    out["reference"] = ref
    d = scenario.track.sleeper.spacing
    lines = cmp.discretisation_lines(scenario, pred.speed, recs[0].info.get("element_length"),
                                     pred.f_hz[-1])
    out["lines_hz"] = lines
    seg = int(round(vs.segment_duration / recs[0].dt)) if vs.segment_duration else None
    out["det"], out["stat"] = {}, {}
    for kind in pred.kinds:
        out["det"][kind] = cmp.deterministic(recs, pred, kind, names, lines_hz=lines)
        out["stat"][kind] = cmp.statistical(recs, pred, kind, names, vs.confidence, seg,
                                            lines_hz=lines)
    if scenario.track.support == "discrete":
        out["sleeper_passing"] = cmp.sleeper_passing(recs, pred, ref, names, d, segment=seg)
    n_win = int(np.count_nonzero(recs[0].window))
    weight = functools.partial(st.mean_removal_weight, n=n_win, dt=recs[0].dt)
    length = pred.speed * recs[0].t[-1] + float(pred.wheel_positions[-1]) + 2.0
    period = max(length, 4.0 * scenario.roughness.wavelength_max)
    dx = min(scenario.roughness.wavelength_min / 16.0, 0.01)
    out["generator_factor"] = {
        n: float(np.sqrt(generator_variance_factor(pred, ref, n, period, dx, weight)[0]))
        for n in names}
    out["compare_wall_s"] = time.perf_counter() - t1
    return out


def _judged(scenario: Scenario) -> bool:
    """Whether a case's statuses enter the verdict (continuous support: eq. 2.10 applies)."""
    return scenario.track.support == "continuous"


def judge_case(case: dict, rule: policy.Rule) -> dict[str, policy.QuantityVerdict]:
    """Status of every quantity of a case by the rule (:mod:`validation.policy`).

    The leading wheel's sigma (for ``band = "resolved"`` quantities over the PSD band), the
    same-realisation rms difference (support quantities Q1, Q2, v2: without the passing lines,
    their time-domain output being interpolated between lumped supports) and the PSD fraction
    in band. On the discrete support the sigma tolerance is widened to
    :data:`validation.policy.DISCRETE_SIGMA_TOL` (the statuses are informative there).
    """
    ref = case["reference"]
    discrete = not _judged(case["scenario"])
    n_pass = len(case["records"])
    out = {}
    for n, st_ref in case["stat"][ref]["quantities"].items():
        w0 = st_ref["per_wheel"][0]
        det = case["det"][ref][n]
        tol = policy.TOLERANCES[n]
        if discrete:
            tol = dataclasses.replace(tol, sigma=max(tol.sigma, policy.DISCRETE_SIGMA_TOL))
        rms_used = det["rms_difference"]
        if n in policy.LINE_JUDGED and det["rms_difference_no_lines"] is not None:
            rms_used = det["rms_difference_no_lines"]
        out[n] = policy.judge_quantity(n, w0["sigma_td"], w0["dof"], w0["sigma_fd"], rms_used,
                                       st_ref["psd"]["fraction_in_band"], rule, n_pass,
                                       tolerance=tol)
    return out


def case_summary(case: dict, rule: policy.Rule | None = None,
                 verdicts: dict[str, policy.QuantityVerdict] | None = None) -> dict:
    """JSON-ready summary of a case: per quantity sigma_fd, sigma_td, CI, ratio, rms, status.

    Parameters
    ----------
    case : dict
        Result of :func:`run_case`.
    rule : policy.Rule, optional
        Default: the case's own quantities as the family.
    verdicts : dict, optional
        :func:`judge_case` of the case under ``rule`` (computed if not given).
    """
    sc = case["scenario"]
    ref = case["reference"]
    pred = case["pred"]
    discrete = not _judged(sc)
    if rule is None:
        rule = policy.Rule.from_settings(sc.validation, len(case["stat"][ref]["quantities"]))
    verdicts = verdicts or judge_case(case, rule)
    q = {}
    for n, st_ref in case["stat"][ref]["quantities"].items():
        w0 = st_ref["per_wheel"][0]
        det = case["det"][ref][n]
        v = verdicts[n]
        sg = v.sigma
        status = "informative" if discrete else v.status
        entry = {
            "unit": WHEEL_QUANTITIES[n],
            "sigma_measure": w0["measure"],
            "sigma_fd": sg.sigma_fd,
            "sigma_fd_eq210_axis": float(pred.sigma_eq210[n][0]),
            "sigma_td": sg.sigma_td, "ci_low": sg.ci_low, "ci_high": sg.ci_high,
            "ci_level": sg.confidence, "ci_method": w0["ci_method"], "dof": sg.dof,
            "ci_halfwidth_rel": 0.5 * (sg.ci_high - sg.ci_low) / sg.sigma_td,
            "ci_low_stated_level": w0["ci_low"], "ci_high_stated_level": w0["ci_high"],
            "ratio": sg.ratio, "in_ci": sg.fd_in_ci,
            "rms_difference": det["rms_difference"],
            "rms_difference_no_lines": det["rms_difference_no_lines"],
            "rms_difference_judged": v.rms,
            "same_realisation_sigma_ratio": det["sigma_td"][0] / det["sigma_fd"][0],
            "psd_fraction_in_band": st_ref["psd"]["fraction_in_band"],
            "psd_fraction_in_band_all_bins": st_ref["psd"]["fraction_in_band_all_bins"],
            "psd_line_bins": st_ref["psd"]["line_bins"],
            "psd_bins": st_ref["psd"]["bins"],
            "generator_sigma_factor": case["generator_factor"][n],
            "tolerance": {"rms": v.tolerance.rms, "sigma": v.tolerance.sigma,
                          "psd_fraction": rule.psd_fraction, "band": v.tolerance.band,
                          "reason": v.tolerance.reason},
            "checks": dict(v.checks),
            "passages_to_resolve": v.passages_to_resolve,
            "pass": status == "pass",
            "status": status,
        }
        if w0["measure"] == "band":
            ww = w0["window"]
            entry.update({"sigma_band_hz": list(w0["band_hz"]),
                          "sigma_fd_window": ww["sigma_fd"], "sigma_td_window": ww["sigma_td"],
                          "ci_low_window": ww["ci_low"], "ci_high_window": ww["ci_high"],
                          "ratio_window": ww["ratio"],
                          "band_variance_share_fd": (w0["sigma_fd"] / ww["sigma_fd"]) ** 2})
        if discrete:
            entry["status_if_judged"] = v.status
        for kind in pred.kinds:
            if kind == ref:
                continue
            entry[f"sigma_fd_{kind}"] = case["stat"][kind]["quantities"][n]["per_wheel"][0][
                "sigma_fd"]
            entry[f"rms_difference_{kind}"] = case["det"][kind][n]["rms_difference"]
        q[n] = entry
    out = {
        "support": sc.track.support, "sleeper_model": sc.track.sleeper.model,
        "contact": case["contact"], "speed_m_per_s": pred.speed,
        "reference": ref, "kinds": pred.kinds,
        "passages": len(case["records"]), "ensemble": case["ensemble"],
        "sizing": case["sizing"],
        "window_s": case["records"][0].duration, "time_step_s": case["records"][0].dt,
        "record_total_s": case["records"][0].duration * len(case["records"]),
        "band_hz": case["stat"][ref]["band_hz"], "welch": case["stat"][ref]["welch"],
        "passing_lines_hz": case["lines_hz"][:8],
        "quantities": q,
    }
    if "moving" in pred.kinds and not discrete:
        out["load_motion_effect"] = {
            n: q[n]["sigma_fd"] / q[n]["sigma_fd_standing_infinite"] - 1.0 for n in q}
        out["finite_track_effect"] = {
            n: q[n]["sigma_fd_standing_infinite"] / q[n]["sigma_fd_standing"] - 1.0 for n in q}
    if "sleeper_passing" in case:
        out["sleeper_passing"] = case["sleeper_passing"]
    td_wall = [r.info.get("wall_passage") for r in case["records"] if r.info.get("wall_passage")]
    if td_wall:
        out["wall_per_passage_s"] = float(np.mean(td_wall))
    return out


def validate(scenario: Scenario | None = None, outdir: str | Path = "validation-out", *,
             overrides: list[str] | None = None, support: str = "both",
             passages: int | None = None, discrete_passages: int | None = None,
             kind: str = "process", workers: int | None = None, scheduler: str | None = None,
             passage_fn: PassageFunction = td_passage, progress: bool = True,
             figures: bool = True, scenario_path: str | None = None, linearity: bool = False,
             numerics: bool = False) -> dict:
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
        Passage function (default the Exudyn model).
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
    dict
        The content of ``validation.json``.
    """
    t0 = time.perf_counter()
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
    # the family: every under-wheel quantity of every judged (continuous-support) case
    n_judged = sum(1 for _, sc, _ in cases if _judged(sc))
    rule = policy.Rule.from_settings(vs, max(n_judged, 1) * len(WHEEL_QUANTITIES))
    warnings: list[str] = []
    t_ex = time.perf_counter()
    with make_executor(kind, workers, scheduler) as (ex, label):
        phases["executor start"] = time.perf_counter() - t_ex
        for name, sc, n in cases:
            t_case = time.perf_counter()
            window = None
            if passage_fn is td_passage:
                window = window_plan(sc, vs.contact)
            case = run_case(name, sc, out, contact=vs.contact, passages=n, executor=ex,
                            passage_fn=passage_fn, progress=progress, window=window, rule=rule)
            raw[name] = case
            v = judge_case(case, rule)
            if _judged(sc):
                verdicts[name] = v
            results[name] = case_summary(case, rule, v)
            results[name]["ensemble"]["executor"] = label
            warnings += _case_warnings(name, results[name], rule, _judged(sc))
            phases[f"{name} passages"] = case["ensemble"]["wall_s"]
            phases[f"{name} prediction and comparison"] = case.get("compare_wall_s", 0.0)
            phases[f"{name} other (window, sizing, verdicts)"] = max(
                0.0, time.perf_counter() - t_case - case["ensemble"]["wall_s"]
                - case.get("compare_wall_s", 0.0))
        t_lin = time.perf_counter()
        lin = None
        if linearity:
            from validation import linearity as _lin

            lin = _lin.run_linearity(scenario, out, executor=ex, passage_fn=passage_fn,
                                     progress=progress)
            lin["executor"] = label
        num = None
        if numerics:
            from validation import numerics as _num

            num = _num.run_numerics(_with_support(scenario, "continuous")
                                    if support != "scenario" else scenario, out, executor=ex,
                                    passage_fn=passage_fn, progress=progress)
        if linearity or numerics:
            phases["linearity and numerics studies"] = time.perf_counter() - t_lin
    t_rep = time.perf_counter()
    summary: dict[str, Any] = {
        "scenario": _scenario_info(scenario, scenario_path),
        "software": software_versions(),
        "cases": results,
        "acceptance": _acceptance(verdicts, rule, results,
                                  scenario.name == ACCEPTANCE_SCENARIO),
        "warnings": warnings,
        "wall_s": time.perf_counter() - t0,
        "created_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
    }
    from validation import report

    if num is not None:
        summary["numerics"] = num
    lin_figs = []
    if lin is not None:
        summary["linearity"] = lin
        lin_figs = _linearity_figures(lin, out) if figures else []
    for w in warnings:
        print(f"warning: {w}", file=sys.stderr)
    report.write(summary, raw, out, figures=figures, linearity_figs=lin_figs)
    phases["report and figures"] = time.perf_counter() - t_rep
    summary["wall_s"] = time.perf_counter() - t0
    summary["phases_s"] = phases
    summary["passage_split_s"] = {name: passage_split(c["records"]) for name, c in raw.items()}
    (out / "validation.json").write_text(json.dumps(summary, indent=2, default=_jsonable))
    return summary


def passage_split(records: Sequence[PassageRecord]) -> dict[str, float]:
    """Wall seconds of a case's computed passages summed over the workers, by phase.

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


def _linearity_figures(lin: dict, out: Path) -> list[str]:
    """Validity map and linearity curves as PNGs; returns the file names."""
    import matplotlib.pyplot as plt

    from validation import plots

    names = []
    for fig, name in ((plots.validity_map(lin, lin["tolerance"]), "validity_map.png"),
                      (plots.linearity_curves(lin), "linearity.png")):
        fig.savefig(out / name, dpi=110)
        plt.close(fig)
        names.append(name)
    return names


def _prepare(scenario: Scenario | None, overrides: list[str] | None, scenario_path: str | None,
             outdir: str | Path) -> tuple[Scenario, str | None, Path]:
    """Default (acceptance) scenario if none is given, and the output directory."""
    import frequency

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


def _case_warnings(name: str, c: dict, rule: policy.Rule, judged: bool) -> list[str]:
    """Warnings of a case: a capped ensemble, quantities the ensemble cannot resolve."""
    out = []
    sz = c.get("sizing")
    if sz and sz["capped"]:
        out.append(f"{name}: {rule.primary} needs {sz['passages_needed']} passages to pass with "
                   f"probability {rule.power:g} if the model is right; capped at "
                   f"validation.max_passages = {sz['passages']} (expected "
                   f"{sz['expected_pass_probability']:.2f})")
    if judged:
        for n, q in c["quantities"].items():
            need = q["passages_to_resolve"]
            if need is not None and need > c["passages"]:
                out.append(f"{name}/{n}: {c['passages']} passages resolve sigma_{n} to "
                           f"+-{100 * q['ci_halfwidth_rel']:.2g} % against a "
                           f"{100 * q['tolerance']['sigma']:.2g} % tolerance; about {need} "
                           f"passages would resolve it (status {q['status']})")
    return out


def _acceptance(verdicts: dict[str, dict[str, policy.QuantityVerdict]], rule: policy.Rule,
                results: dict, acceptance_scenario: bool = True) -> dict:
    """Acceptance verdict of the judged cases by :func:`validation.policy.acceptance`.

    Evaluated for any scenario with a judged (continuous-support) case; ``acceptance_case``
    tells whether it is the bundled acceptance scenario.
    """
    if not verdicts:
        return {"evaluated": False}
    acc = policy.acceptance(verdicts, rule)
    crit = {f"{c}/{n}": v.status for c, q in verdicts.items() for n, v in q.items()}
    c0 = results.get("continuous", next(iter(results.values())))
    return {"evaluated": True, "acceptance_case": acceptance_scenario,
            "verdict": acc.verdict, "pass": acc.passed,
            "rule": {**dataclasses.asdict(rule), "per_test_confidence": rule.test_confidence,
                     "statement": rule.describe()},
            "failed": acc.failed, "unresolved": acc.unresolved, "primary": acc.primary,
            "resolve_passages": acc.resolve_passages, "criteria": crit,
            "load_motion_effect_Q": c0.get("load_motion_effect", {}).get("Q")}


def validate_linearity(scenario: Scenario | None = None,
                       outdir: str | Path = "validation-linearity", *,
                       overrides: list[str] | None = None,
                       kind: str = "process", workers: int | None = None,
                       scheduler: str | None = None, passage_fn: PassageFunction = td_passage,
                       progress: bool = True, figures: bool = True,
                       speeds: Sequence[float] | None = None,
                       scales: Sequence[float] | None = None,
                       passages: int | None = None, flat: bool = True,
                       scenario_path: str | None = None) -> dict:
    """Run the linearity study (:mod:`validation.linearity`) and write its report.

    Parameters are those of :func:`validate`; ``speeds`` [m/s], ``scales`` [-] and ``passages``
    [-] override the ``[validation]`` section, ``flat`` adds the wheel-flat runs.

    Returns
    -------
    dict
        The content of ``validation.json`` (key ``linearity``).
    """
    from validation import linearity, report

    t0 = time.perf_counter()
    scenario, scenario_path, out = _prepare(scenario, overrides, scenario_path, outdir)
    with make_executor(kind, workers, scheduler) as (ex, label):
        lin = linearity.run_linearity(scenario, out, executor=ex, passage_fn=passage_fn,
                                      progress=progress, speeds=speeds, scales=scales,
                                      passages=passages, flat=flat)
    lin["executor"] = label
    summary: dict[str, Any] = {
        "scenario": _scenario_info(scenario, scenario_path),
        "software": software_versions(), "cases": {}, "acceptance": {"evaluated": False},
        "linearity": lin,
        "created_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
    }
    figs = _linearity_figures(lin, out) if figures else []
    summary["wall_s"] = time.perf_counter() - t0
    report.write(summary, {}, out, figures=False, linearity_figs=figs)
    (out / "validation.json").write_text(json.dumps(summary, indent=2, default=_jsonable))
    return summary
