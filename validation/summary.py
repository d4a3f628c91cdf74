"""Typed results of ``railmbs validate``: per quantity, per case and of the whole run.

Built from a compared :class:`validation.cases.CaseRun` and its verdicts
(:func:`validation.policy.judge_case`); each type's ``to_dict()`` is its JSON-ready form (the
content of ``validation.json`` and what :mod:`validation.report` reads).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from frequency import outputs
from validation import cases, policy
from validation.records import WHEEL_QUANTITIES

if TYPE_CHECKING:
    from validation.cases import CaseRun, EnsembleStats
    from validation.discrete_standing import StandingErrorStudy
    from validation.linearity import LinearityStudy
    from validation.numerics import NumericsStudy
    from validation.sizing import Sizing

__all__ = ["BandSigma", "QuantitySummary", "CaseSummary", "ValidationResult", "summarise_case"]


@dataclass(frozen=True)
class BandSigma:
    """Sigma over the PSD band of a ``band = "resolved"`` quantity, beside the window's.

    Attributes
    ----------
    band_hz : list of float
        Band [Hz].
    sigma_fd_window, sigma_td_window, ci_low_window, ci_high_window : float
        Whole-window sigma (FD, TD) and the TD interval [unit].
    ratio_window : float
        sigma_TD / sigma_FD over the window [-].
    variance_share_fd : float
        Share of the FD variance inside the band [-].
    """

    band_hz: list[float]
    sigma_fd_window: float
    sigma_td_window: float
    ci_low_window: float
    ci_high_window: float
    ratio_window: float
    variance_share_fd: float


@dataclass(frozen=True)
class QuantitySummary:
    """Comparison and status of one quantity of a case.

    Attributes
    ----------
    name, unit : str
        Quantity and its SI unit.
    verdict : policy.QuantityVerdict
        Checks, interval test and tolerances (:func:`validation.policy.judge_case`).
    informative : bool
        The case is not judged (Hertz contact on discrete support): :attr:`status` is
        ``informative``.
    sigma_measure : str
        ``window`` or ``band``.
    sigma_fd_eq210_axis : float
        Eq. 2.10 sigma on the axis of the leading wheel [unit].
    ci_method : str
        Interval method of the ensemble sigma.
    ci_low_stated_level, ci_high_stated_level : float
        Interval at the ``[validation]`` confidence (not the per-test level) [unit].
    rms_difference, rms_difference_no_lines : float
        Same-realisation normalised rms difference, with and without the passing lines [-].
    same_realisation_sigma_ratio : float
        sigma_TD / sigma_FD of passage 0 [-].
    psd_fraction_in_band, psd_fraction_in_band_all_bins : float
        Fraction of Welch bins inside the chi-square band (judged bins, all bins) [-].
    psd_line_bins, psd_bins : int
        Bins on passing lines and all bins [-].
    generator_sigma_factor : float
        sigma factor of the roughness generator's finite profile [-].
    psd_fraction_tolerance : float
        Least fraction of bins in band of the rule [-].
    band : BandSigma or None
        The band measure's window values.
    sigma_fd_by_kind, rms_difference_by_kind : dict
        The other prediction kinds' sigma [unit] and rms difference [-].
    """

    name: str
    unit: str
    verdict: policy.QuantityVerdict
    informative: bool
    sigma_measure: str
    sigma_fd_eq210_axis: float
    ci_method: str
    ci_low_stated_level: float
    ci_high_stated_level: float
    rms_difference: float
    rms_difference_no_lines: float | None
    same_realisation_sigma_ratio: float
    psd_fraction_in_band: float
    psd_fraction_in_band_all_bins: float
    psd_line_bins: int
    psd_bins: int
    generator_sigma_factor: float
    psd_fraction_tolerance: float
    band: BandSigma | None = None
    sigma_fd_by_kind: dict[str, float] = field(default_factory=dict)
    rms_difference_by_kind: dict[str, float] = field(default_factory=dict)

    @property
    def status(self) -> str:
        """``pass``, ``fail``, ``unresolved``, or ``informative`` on an unjudged case."""
        return "informative" if self.informative else self.verdict.status

    @property
    def sigma_fd(self) -> float:
        """Frequency-domain sigma of the reference prediction [unit]."""
        return self.verdict.sigma.sigma_fd

    @property
    def sigma_td(self) -> float:
        """Ensemble sigma of the time-domain records [unit]."""
        return self.verdict.sigma.sigma_td

    @property
    def ci_low(self) -> float:
        """Lower end of the interval of sigma_TD at the per-test level [unit]."""
        return self.verdict.sigma.ci_low

    @property
    def ci_high(self) -> float:
        """Upper end of the interval of sigma_TD at the per-test level [unit]."""
        return self.verdict.sigma.ci_high

    @property
    def ci_level(self) -> float:
        """Per-test level of the interval [-]."""
        return self.verdict.sigma.confidence

    @property
    def ratio(self) -> float:
        """sigma_TD / sigma_FD [-]."""
        return self.verdict.sigma.ratio

    @property
    def ci_halfwidth_rel(self) -> float:
        """Half width of the interval relative to sigma_TD [-]."""
        sg = self.verdict.sigma
        return 0.5 * (sg.ci_high - sg.ci_low) / sg.sigma_td

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready entry of the quantity in ``validation.json``."""
        v, sg = self.verdict, self.verdict.sigma
        out: dict[str, Any] = {
            "unit": self.unit, "sigma_measure": self.sigma_measure,
            "sigma_fd": sg.sigma_fd, "sigma_fd_eq210_axis": self.sigma_fd_eq210_axis,
            "sigma_td": sg.sigma_td, "ci_low": sg.ci_low, "ci_high": sg.ci_high,
            "ci_level": sg.confidence, "ci_method": self.ci_method, "dof": sg.dof,
            "ci_halfwidth_rel": self.ci_halfwidth_rel,
            "ci_low_stated_level": self.ci_low_stated_level,
            "ci_high_stated_level": self.ci_high_stated_level,
            "ratio": sg.ratio, "in_ci": sg.fd_in_ci,
            "rms_difference": self.rms_difference,
            "rms_difference_no_lines": self.rms_difference_no_lines,
            "rms_difference_judged": v.rms,
            "same_realisation_sigma_ratio": self.same_realisation_sigma_ratio,
            "psd_fraction_in_band": self.psd_fraction_in_band,
            "psd_fraction_in_band_all_bins": self.psd_fraction_in_band_all_bins,
            "psd_line_bins": self.psd_line_bins, "psd_bins": self.psd_bins,
            "generator_sigma_factor": self.generator_sigma_factor,
            "tolerance": {"rms": v.tolerance.rms, "sigma": v.tolerance.sigma,
                          "psd_fraction": self.psd_fraction_tolerance, "band": v.tolerance.band,
                          "reason": v.tolerance.reason},
            "checks": dict(v.checks),
            "passages_to_resolve": v.passages_to_resolve,
            "pass": self.status == "pass",
            "status": self.status,
        }
        if self.band is not None:
            b = self.band
            out.update({"sigma_band_hz": b.band_hz, "sigma_fd_window": b.sigma_fd_window,
                        "sigma_td_window": b.sigma_td_window, "ci_low_window": b.ci_low_window,
                        "ci_high_window": b.ci_high_window, "ratio_window": b.ratio_window,
                        "band_variance_share_fd": b.variance_share_fd})
        if self.informative:
            out["status_if_judged"] = v.status
        for kind, s in self.sigma_fd_by_kind.items():
            out[f"sigma_fd_{kind}"] = s
            out[f"rms_difference_{kind}"] = self.rms_difference_by_kind[kind]
        return out


@dataclass
class CaseSummary:
    """Summary of one case: the ensemble, the comparison settings and every quantity.

    Attributes
    ----------
    name, support, sleeper_model, contact, reference : str
        Case label, track support, sleeper model, contact law, reference prediction kind.
    speed_m_per_s : float
        Train speed [m/s].
    kinds : list of str
        Prediction kinds compared.
    passages : int
        Finished passages [-].
    ensemble : EnsembleStats
        Bookkeeping of the run.
    sizing : Sizing or None
        Ensemble sizing.
    window_s, time_step_s, record_total_s : float
        Window of one passage, time step, total record [s].
    band_hz : list of float
        PSD band [Hz].
    welch : dict
        Welch settings (``window``, ``nperseg``, ``noverlap``, ``fs_hz``).
    passing_lines_hz : list of float
        The first passing lines [Hz].
    quantities : dict
        Quantity -> :class:`QuantitySummary`.
    load_motion_effect, finite_track_effect : dict or None
        Quantity -> relative sigma change by the load's motion and by the finite track [-].
    sleeper_passing : dict or None
        :func:`validation.compare.sleeper_passing` (discrete support).
    discrete_lines : dict or None
        :func:`validation.discrete.compare_lines` (discrete support, linear contact).
    periodic : dict or None
        Discrete support: how the moving periodic reference was compared
        (:attr:`validation.cases.CaseRun.periodic`: whole-bay window, truncation N, the
        deterministic part removed, control-variate sigmas, the contact law's treatment).
    control_variate : dict or None
        Continuous support: the control-variate sigmas
        (:attr:`validation.cases.CaseRun.control_variate`: method, expected filtered variances,
        estimates, slopes, correlations and the plain intervals under ``plain``).
    wall_per_passage_s : float or None
        Mean wall time of a passage [s].
    """

    name: str
    support: str
    sleeper_model: str
    contact: str
    speed_m_per_s: float
    reference: str
    kinds: list[str]
    passages: int
    ensemble: EnsembleStats
    sizing: Sizing | None
    window_s: float
    time_step_s: float
    record_total_s: float
    band_hz: list[float]
    welch: dict[str, Any]
    passing_lines_hz: list[float]
    quantities: dict[str, QuantitySummary]
    load_motion_effect: dict[str, float] | None = None
    finite_track_effect: dict[str, float] | None = None
    sleeper_passing: dict[str, Any] | None = None
    discrete_lines: dict[str, Any] | None = None
    periodic: dict[str, Any] | None = None
    control_variate: dict[str, Any] | None = None
    wall_per_passage_s: float | None = None

    @property
    def sleeper_passing_hz(self) -> float | None:
        """Sleeper-passing frequency v/d [Hz] (discrete support)."""
        return None if self.sleeper_passing is None else float(self.sleeper_passing["f_pass_hz"])

    def sleeper_passing_share(self, name: str) -> float | None:
        """Share of the variance of quantity ``name`` at the sleeper-passing lines [-]."""
        if self.sleeper_passing is None:
            return None
        return float(self.sleeper_passing["quantities"][name]["share"])

    def warnings(self, rule: policy.Rule, judged: bool) -> list[str]:
        """Warnings of the case: a capped ensemble, quantities the ensemble cannot resolve."""
        out = []
        sz = self.sizing
        if sz is not None and sz.capped:
            out.append(f"{self.name}: {rule.primary} needs {sz.passages_needed} passages to pass "
                       f"with probability {rule.power:g} if the model is right; capped at "
                       f"validation.max_passages = {sz.passages} (expected "
                       f"{sz.expected_pass_probability:.2f})")
        if judged:
            for n, q in self.quantities.items():
                need = q.verdict.passages_to_resolve
                if need is not None and need > self.passages:
                    out.append(f"{self.name}/{n}: {self.passages} passages resolve sigma_{n} to "
                               f"+-{100 * q.ci_halfwidth_rel:.2g} % against a "
                               f"{100 * q.verdict.tolerance.sigma:.2g} % tolerance; about {need} "
                               f"passages would resolve it (status {q.status})")
        return out

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready entry of the case in ``validation.json``."""
        out: dict[str, Any] = {
            "support": self.support, "sleeper_model": self.sleeper_model,
            "contact": self.contact, "speed_m_per_s": self.speed_m_per_s,
            "reference": self.reference, "kinds": self.kinds,
            "passages": self.passages, "ensemble": self.ensemble.to_dict(),
            "sizing": None if self.sizing is None else self.sizing.to_dict(),
            "window_s": self.window_s, "time_step_s": self.time_step_s,
            "record_total_s": self.record_total_s,
            "band_hz": self.band_hz, "welch": self.welch,
            "passing_lines_hz": self.passing_lines_hz,
            "quantities": {n: q.to_dict() for n, q in self.quantities.items()},
        }
        out.update(cases.optional_fields(
            self, ("load_motion_effect", "finite_track_effect", *cases.OPTIONAL_CASE_FIELDS,
                   "wall_per_passage_s")))
        return out


def summarise_case(case: CaseRun, rule: policy.Rule | None = None,
                   verdicts: dict[str, policy.QuantityVerdict] | None = None) -> CaseSummary:
    """Summary of a compared case: per quantity sigma_fd, sigma_td, CI, ratio, rms, status.

    Parameters
    ----------
    case : CaseRun
        Result of :func:`validation.cases.run_case` with the comparison.
    rule : policy.Rule, optional
        Default: the case's own quantities as the family.
    verdicts : dict, optional
        :func:`validation.policy.judge_case` of the case under ``rule`` (computed if not given).
    """
    sc = case.scenario
    ref = case.reference
    pred = case.pred
    if ref is None or pred is None:
        raise TypeError(f"case {case.name}: run without the frequency-domain comparison")
    discrete = not policy.is_judged(sc, case.contact)
    if rule is None:
        rule = policy.Rule.from_settings(sc.validation, len(case.stat[ref]["quantities"]))
    verdicts = verdicts or policy.judge_case(case, rule)
    q = {}
    for n, st_ref in case.stat[ref]["quantities"].items():
        w0 = st_ref["per_wheel"][0]
        det = case.det[ref][n]
        band = None
        if w0["measure"] == "band":
            ww = w0["window"]
            band = BandSigma(list(w0["band_hz"]), ww["sigma_fd"], ww["sigma_td"], ww["ci_low"],
                             ww["ci_high"], ww["ratio"], (w0["sigma_fd"] / ww["sigma_fd"]) ** 2)
        others = [k for k in pred.kinds if k != ref]
        q[n] = QuantitySummary(
            name=n, unit=WHEEL_QUANTITIES[n], verdict=verdicts[n], informative=discrete,
            sigma_measure=w0["measure"], sigma_fd_eq210_axis=float(pred.sigma_eq210[n][0]),
            ci_method=w0["ci_method"], ci_low_stated_level=w0["ci_low"],
            ci_high_stated_level=w0["ci_high"], rms_difference=det["rms_difference"],
            rms_difference_no_lines=det["rms_difference_no_lines"],
            same_realisation_sigma_ratio=det["sigma_td"][0] / det["sigma_fd"][0],
            psd_fraction_in_band=st_ref["psd"]["fraction_in_band"],
            psd_fraction_in_band_all_bins=st_ref["psd"]["fraction_in_band_all_bins"],
            psd_line_bins=st_ref["psd"]["line_bins"], psd_bins=st_ref["psd"]["bins"],
            generator_sigma_factor=case.generator_factor[n],
            psd_fraction_tolerance=rule.psd_fraction, band=band,
            sigma_fd_by_kind={k: case.stat[k]["quantities"][n]["per_wheel"][0]["sigma_fd"]
                              for k in others},
            rms_difference_by_kind={k: case.det[k][n]["rms_difference"] for k in others})
    rec0 = case.records[0]
    out = CaseSummary(
        name=case.name, support=sc.track.support, sleeper_model=sc.track.sleeper.model,
        contact=case.contact, speed_m_per_s=pred.speed, reference=ref, kinds=pred.kinds,
        passages=len(case.records), ensemble=case.ensemble, sizing=case.sizing,
        window_s=rec0.duration, time_step_s=rec0.dt,
        record_total_s=rec0.duration * len(case.records),
        band_hz=case.stat[ref]["band_hz"], welch=case.stat[ref]["welch"],
        passing_lines_hz=case.lines_hz[:8], quantities=q,
        sleeper_passing=case.sleeper_passing, discrete_lines=case.discrete_lines,
        periodic=case.periodic, control_variate=case.control_variate)
    if "moving" in pred.kinds and not discrete:
        out.load_motion_effect = {
            n: e.sigma_fd / e.sigma_fd_by_kind["standing_infinite"] - 1.0 for n, e in q.items()}
        out.finite_track_effect = {
            n: e.sigma_fd_by_kind["standing_infinite"] / e.sigma_fd_by_kind["standing"] - 1.0
            for n, e in q.items()}
    td_wall = [float(w) for r in case.records if (w := r.info.get("wall_passage"))]
    if td_wall:
        out.wall_per_passage_s = float(np.mean(td_wall))
    return out


@dataclass
class ValidationResult:
    """Everything a ``railmbs validate`` run found (the content of ``validation.json``).

    Attributes
    ----------
    scenario : dict
        Scenario identification (name, source, speed, ``[validation]``, the whole scenario).
    software : dict
        Versions (:func:`validation.versions.software_versions`).
    cases : dict
        Case label -> :class:`CaseSummary`.
    acceptance : policy.Acceptance or None
        Verdict over the judged cases (None: no judged case).
    acceptance_case : bool
        Whether the scenario is the bundled acceptance scenario.
    warnings : list of str or None
        Warnings of the cases (None: a study without acceptance ensembles).
    wall_s : float
        Wall time of the run [s].
    created_utc : str
        ISO 8601 time stamp.
    numerics : NumericsStudy or None
        The numerical sensitivity study.
    linearity : LinearityStudy or None
        The linearity study.
    provenance : dict
        :func:`frequency.outputs.provenance` (schema version, code version, command line,
        resolved scenario, overrides), first in ``validation.json``.
    phases_s : dict
        Wall time of the run by phase [s] (:func:`validation.pipeline.validate`).
    passage_split_s : dict
        Case -> :func:`validation.pipeline.passage_split` of its passages [s].
    standing_error : StandingErrorStudy or None
        Error of eq. 2.10's standing load on discrete support against the moving periodic
        model (:mod:`validation.discrete_standing`; runs with a discrete-support case).
    """

    scenario: dict[str, Any]
    software: dict[str, str | None]
    cases: dict[str, CaseSummary]
    acceptance: policy.Acceptance | None
    acceptance_case: bool
    warnings: list[str] | None
    wall_s: float
    created_utc: str
    numerics: NumericsStudy | None = None
    linearity: LinearityStudy | None = None
    provenance: dict[str, Any] = field(default_factory=dict)
    phases_s: dict[str, float] = field(default_factory=dict)
    passage_split_s: dict[str, dict[str, float]] = field(default_factory=dict)
    standing_error: StandingErrorStudy | None = None

    def acceptance_dict(self) -> dict[str, Any]:
        """The ``acceptance`` entry of ``validation.json``."""
        if self.acceptance is None:
            return {"evaluated": False}
        c0 = self.cases.get("continuous", next(iter(self.cases.values())))
        lme = (c0.load_motion_effect or {}).get("Q")
        return {"evaluated": True, "acceptance_case": self.acceptance_case,
                **self.acceptance.to_dict(), "load_motion_effect_Q": lme}

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready content of ``validation.json`` (what :mod:`validation.report` reads)."""
        out: dict[str, Any] = {**self.provenance,
                               "scenario": self.scenario, "software": self.software,
                               "cases": {n: c.to_dict() for n, c in self.cases.items()},
                               "acceptance": self.acceptance_dict()}
        if self.warnings is not None:
            out["warnings"] = self.warnings
        out.update({"wall_s": self.wall_s, "created_utc": self.created_utc})
        if self.numerics is not None:
            out["numerics"] = self.numerics.to_dict()
        if self.linearity is not None:
            out["linearity"] = self.linearity.to_dict()
        if self.standing_error is not None:
            out["standing_error"] = self.standing_error.to_dict()
        if self.phases_s:
            out["phases_s"] = self.phases_s
            out["passage_split_s"] = self.passage_split_s
        return out

    def write_json(self, path: Path) -> Path:
        """Write :meth:`to_dict` as indented JSON to ``path``; returns it."""
        return outputs.write_json(path, self.to_dict())
