"""One validation case: run (or resume) its ensemble and compare it with the frequency domain.

A case is one scenario (support, contact law, defects) run as a seeded ensemble of time-domain
passages (:func:`validation.ensemble.run_ensemble`, each passage written to disk as it finishes,
so that a rerun resumes), the frequency-domain FRFs on the FFT grid of the records
(:func:`validation.prediction.build_prediction`) and the comparisons of
:mod:`validation.compare`. The reference for the pass/fail decision is the moving-load
prediction on continuous support (the time-domain wheel moves) and the moving periodic model
on discrete support (:mod:`validation.periodic`: whole-bay windows, the ensemble-mean periodic part
removed, the sleeper-passing lines compared as lines by :mod:`validation.discrete`); eq. 2.10
(``standing``) is compared beside them, informative.
"""
from __future__ import annotations

import dataclasses
import functools
import time
from collections.abc import Callable, Sequence
from concurrent.futures import Executor
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from frequency.formatting import plural
from frequency.status import status
from validation import compare as cmp
from validation import policy
from validation import periodic as per
from validation import statistics as st
from validation.ensemble import EnsembleStore, run_ensemble
from validation.passages import PassageFunction, td_passage
from railmbs.plan import passage_profile_lines
from validation.discrete import TOLERANCE, compare_lines
from validation.prediction import FDPrediction, build_prediction, generator_variance_factor
from validation.records import WHEEL_QUANTITIES, PassageRecord
from validation.sizing import Sizing, size_ensemble
from validation.windows import Window

if TYPE_CHECKING:
    from frequency.scenario import Scenario

__all__ = ["EnsembleStats", "CaseRun", "run_case", "engine_label", "reference_kind",
           "reference_label", "REFERENCE_LABELS"]


@dataclass(frozen=True)
class EnsembleStats:
    """Bookkeeping of a case's ensemble run.

    Attributes
    ----------
    passages : int
        Passages asked for [-].
    computed, reused : int
        Passages computed in this run and reused from an earlier one [-].
    failed : dict
        Passage index -> error message.
    wall_s : float
        Wall time of the ensemble [s].
    executor : str
        Executor label.
    store : str
        Folder of the passage files.
    """

    passages: int
    computed: int
    reused: int
    failed: dict[int, str]
    wall_s: float
    executor: str
    store: str

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready mapping (the ``ensemble`` entry of a case in ``validation.json``)."""
        return dataclasses.asdict(self)


@dataclass
class CaseRun:
    """Records, prediction and comparisons of one case (:func:`run_case`).

    Attributes
    ----------
    name : str
        Case label.
    scenario : Scenario
        Scenario of the passages.
    contact : str
        Contact law.
    defects : list or None
        Defect mappings of the passages.
    records : list of PassageRecord
        Finished passages.
    sizing : Sizing or None
        Ensemble sizing (None when the number of passages was given).
    ensemble : EnsembleStats
        Bookkeeping of the run.
    pred : FDPrediction or None
        Frequency-domain prediction on the records' grid (None without comparison).
    reference : str or None
        Prediction kind the verdict is taken against (``moving`` or ``standing``).
    lines_hz : list of float
        Discretisation (passing) lines [Hz].
    det, stat : dict
        Prediction kind -> :func:`validation.compare.deterministic` /
        :func:`validation.compare.statistical` result.
    sleeper_passing : dict or None
        :func:`validation.compare.sleeper_passing` (discrete support).
    discrete_lines : dict or None
        :func:`validation.discrete.compare_lines`: the sleeper-passing lines of the ensemble mean
        against the moving periodic model (discrete support, linear contact).
    generator_factor : dict
        Quantity -> sigma factor of the roughness generator's finite profile [-].
    periodic : dict or None
        Discrete support: how the moving periodic reference was compared (whole-bay window,
        truncation, the deterministic part removed, the control-variate sigmas, the contact law's
        treatment).
    control_variate : dict or None
        Continuous support: the control-variate sigmas (method, expected filtered variances,
        per quantity and wheel the estimate, slope and correlation).
    compare_wall_s : float
        Wall time of the comparisons [s].
    """

    name: str
    scenario: Scenario
    contact: str
    defects: Sequence[dict[str, Any]] | None
    records: list[PassageRecord]
    sizing: Sizing | None
    ensemble: EnsembleStats
    pred: FDPrediction | None = None
    reference: str | None = None
    lines_hz: list[float] = field(default_factory=list)
    det: dict[str, dict[str, Any]] = field(default_factory=dict)
    stat: dict[str, dict[str, Any]] = field(default_factory=dict)
    sleeper_passing: dict[str, Any] | None = None
    discrete_lines: dict[str, Any] | None = None
    generator_factor: dict[str, float] = field(default_factory=dict)
    periodic: dict[str, Any] | None = None
    control_variate: dict[str, Any] | None = None
    compare_wall_s: float = 0.0

    @property
    def compared(self) -> FDPrediction:
        """The prediction, which a compared case has (TypeError otherwise)."""
        if self.pred is None or self.reference is None:
            raise TypeError(f"case {self.name}: run without the frequency-domain comparison")
        return self.pred

    def to_dict(self) -> dict[str, Any]:
        """The case as the string-keyed mapping :mod:`validation.report` reads."""
        out: dict[str, Any] = {
            "name": self.name, "scenario": self.scenario, "contact": self.contact,
            "defects": self.defects, "records": self.records,
            "sizing": None if self.sizing is None else self.sizing.to_dict(),
            "ensemble": self.ensemble.to_dict()}
        if self.pred is None:
            return out
        out.update({"pred": self.pred, "reference": self.reference, "lines_hz": self.lines_hz,
                    "det": self.det, "stat": self.stat})
        out.update(optional_fields(self, OPTIONAL_CASE_FIELDS))
        out.update({"generator_factor": self.generator_factor,
                    "compare_wall_s": self.compare_wall_s})
        return out


#: comparison fields a case has only for some supports or runs (left out of mappings when None)
OPTIONAL_CASE_FIELDS = ("sleeper_passing", "discrete_lines", "periodic", "control_variate")


def optional_fields(obj: Any, names: tuple[str, ...]) -> dict[str, Any]:
    """The attributes ``names`` of ``obj`` that are not None, as a mapping (for ``to_dict``)."""
    return {n: getattr(obj, n) for n in names if getattr(obj, n) is not None}


def engine_label(fn: Callable[..., PassageRecord]) -> str:
    """``module.name`` of a passage function; a ``functools.partial`` adds its keywords."""
    if isinstance(fn, functools.partial):
        kw = ", ".join(f"{k}={v!r}" for k, v in sorted(fn.keywords.items()))
        return f"{engine_label(fn.func)}({kw})"
    return f"{fn.__module__}.{fn.__qualname__}"


def reference_kind(scenario: Scenario) -> str:
    """Prediction the verdict is taken against: ``moving`` (continuous) or ``periodic`` (discrete).

    ``periodic`` is the moving periodic model (:mod:`validation.periodic`), linear contact.
    """
    return "moving" if scenario.track.support == "continuous" else per.KIND


#: what each prediction kind is, for tables and reports
REFERENCE_LABELS = {
    "moving": "moving-load prediction (continuous track)",
    "periodic": "moving periodic model (wheels moving over the sleepers)",
    "standing": "eq. 2.10 standing load",
}


def reference_label(kind: str) -> str:
    """Readable name of a prediction kind (:data:`REFERENCE_LABELS`; the kind itself otherwise)."""
    return REFERENCE_LABELS.get(kind, kind)


def _description(scenario: Scenario, contact: str, defects: Sequence[dict[str, Any]] | None,
                 engine: str) -> dict[str, Any]:
    return {"scenario": scenario.model_dump(mode="json"), "contact": contact,
            "defects": defects, "engine": engine}


def run_case(name: str, scenario: Scenario, outdir: Path, *, contact: str = "linear",
             defects: Sequence[dict[str, Any]] | None = None, passages: int | None = None,
             executor: Executor | None = None, passage_fn: PassageFunction = td_passage,
             progress: bool = True, window: Window | None = None,
             names: Sequence[str] | None = None, prediction: bool = True,
             rule: policy.Rule | None = None, pred: FDPrediction | None = None) -> CaseRun:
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
        Number of passages (default: sized, :func:`validation.sizing.size_ensemble`).
    executor : Executor, optional
        Shared executor.
    passage_fn : callable
        ``fn(scenario, index, seed, contact=, defects=) -> PassageRecord``.
    progress : bool
        Progress bar.
    window : Window, optional
        Time step and evaluation window (:func:`validation.windows.window_plan`; else from a
        pilot passage).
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
    CaseRun
        Records, sizing, ensemble bookkeeping and, with ``prediction``, the comparisons.
    """
    vs = scenario.validation
    names = list(names or WHEEL_QUANTITIES)
    engine = engine_label(passage_fn)
    store = EnsembleStore(Path(outdir) / "passages" / name,
                          _description(scenario, contact, defects, engine))
    task = functools.partial(passage_fn, scenario, contact=contact, defects=defects)
    sizing = None
    given = passages if passages is not None else vs.passages
    if given is None:
        if window is None:
            pilot = store.done()
            if not pilot:
                status(f"{name}: pilot passage for the ensemble size", progress)
                run_ensemble(task, 1, vs.seed, store, kind="serial", progress=False)
            window = Window.from_record(store.load([0])[0])
        sizing = size_ensemble(scenario, window, vs,
                               rule or policy.Rule.from_settings(vs, len(names)))
        n = sizing.passages
    else:
        n = int(given)
    t0 = time.perf_counter()
    ens = run_ensemble(task, n, vs.seed, store, executor=executor, progress=progress,
                       desc=f"{name} passages")
    stats = EnsembleStats(passages=n, computed=len(ens.computed), reused=len(ens.reused),
                          failed=ens.failed, wall_s=time.perf_counter() - t0,
                          executor=ens.executor, store=str(store.root))
    case = CaseRun(name, scenario, contact, defects, ens.records, sizing, stats)
    if not ens.records:
        raise RuntimeError(f"case {name}: every passage failed: "
                           f"{next(iter(ens.failed.values()), '?')}")
    if prediction:
        _compare(case, names, pred, progress, rule)
    return case


def _compare(case: CaseRun, names: list[str], pred: FDPrediction | None,
             progress: bool = True, rule: policy.Rule | None = None) -> None:
    """Fill the prediction and the comparisons of ``case`` (:mod:`validation.compare`)."""
    t1 = time.perf_counter()
    scenario, recs = case.scenario, case.records
    vs = scenario.validation
    discrete = scenario.track.support == "discrete"
    status(f"{case.name}: frequency-domain prediction on the records' time grid", progress)
    if pred is None:
        pred = build_prediction(scenario, recs[0].dt, recs[0].t.size, pad_time=vs.pad_time,
                                moving=not discrete)
    ref = reference_kind(scenario)
    case.reference = ref
    lines = cmp.discretisation_lines(scenario, pred.speed, recs[0].info.get("element_length"),
                                     pred.f_hz[-1])
    case.lines_hz = lines
    seg = int(round(vs.segment_duration / recs[0].dt)) if vs.segment_duration else None
    n_win = int(np.count_nonzero(recs[0].window))
    profile = passage_profile_lines(scenario, recs[0].dt)  # the lines the passages drew
    if discrete:
        if not isinstance(pred, per.PeriodicPrediction):
            status(f"{case.name}: moving periodic model (sideband transfers)", progress)
            pred = per.build_periodic(pred, scenario, names)
        case.pred = pred
        level = (rule or policy.Rule.from_settings(vs, len(names))).test_confidence
        case.periodic = _compare_periodic(case, pred, names, lines, seg, profile, level,
                                          progress)
    else:
        case.pred = pred
    status(f"{case.name}: comparing {plural(len(recs), 'passage')} with the prediction", progress)
    for kind in pred.kinds:
        if kind == per.KIND:
            continue  # compared on the random part (_compare_periodic)
        case.det[kind] = cmp.deterministic(recs, pred, kind, names, lines_hz=lines)
        case.stat[kind] = cmp.statistical(recs, pred, kind, names, vs.confidence, seg,
                                          lines_hz=lines)
    if not discrete:
        level = (rule or policy.Rule.from_settings(vs, len(names))).test_confidence
        case.control_variate = _compare_continuous(case, pred, ref, names, profile, level)
    if discrete:
        case.sleeper_passing = cmp.sleeper_passing(recs, pred, ref, names,
                                                   scenario.track.sleeper.spacing, segment=seg)
    status(f"{case.name}: roughness-generator factor of each quantity", progress)
    weight = functools.partial(st.mean_removal_weight, n=n_win, dt=recs[0].dt)
    if case.periodic is not None:
        pv = case.periodic
        case.generator_factor = {n: float(np.sqrt(pv["line_variance"][n][0]))
                                 / float(pv["sigma_fd_weighted"][n][0]) for n in names}
    else:
        case.generator_factor = {
            n: float(np.sqrt(generator_variance_factor(pred, ref, n, profile, weight)[0]))
            for n in names}
    case.compare_wall_s = time.perf_counter() - t1


def _compare_continuous(case: CaseRun, pred: FDPrediction, kind: str, names: list[str],
                        profile: Any, level: float) -> dict[str, Any]:
    """Continuous support: the sigmas of ``case.stat[kind]`` by the control variate.

    The same passages' roughness through the ``kind`` FRFs (:meth:`FDPrediction.predict`, the
    same-realisation prediction of :func:`validation.compare.deterministic`), its expected
    window variance from the profile's lines (:meth:`FDPrediction.line_variance`); returns the
    bookkeeping (``CaseRun.control_variate``).
    """
    recs = case.records
    n_win = int(np.count_nonzero(recs[0].window))
    weight = functools.partial(st.mean_removal_weight, n=n_win, dt=recs[0].dt)
    fd = [pred.predict(r.wheel["r"], kind, names) for r in recs]
    line_var = {n: pred.line_variance(n, profile, weight, kind).tolist() for n in names}
    cv = apply_control_variate(case.stat[kind], recs, fd, names, line_var, level)
    return {"method": CONTROL_VARIATE_NOTE if cv else
            "plain ensemble interval (fewer than 3 passages for the control variate)",
            "reference": kind, "line_variance": line_var, "control_variate": cv,
            "plain": plain_intervals(case.stat[kind], names)}


def plain_intervals(stat: dict[str, Any], names: Sequence[str]) -> dict[str, list[Any]]:
    """The plain ensemble intervals kept by :func:`apply_control_variate`, name -> per wheel."""
    return {n: [e.get("plain") for e in stat["quantities"][n]["per_wheel"]] for n in names}


def _compare_periodic(case: CaseRun, pred: per.PeriodicPrediction, names: list[str],
                      lines: list[float], seg: int | None, profile: Any, level: float,
                      progress: bool) -> dict[str, Any]:
    """Discrete support: the random part of whole-bay windows against the moving periodic model.

    Fills ``case.det`` and ``case.stat`` for :data:`validation.periodic.KIND` (the sigma of a
    ``window`` quantity by the control variate of the same passages through the time-periodic
    filter, its Student correction at the per-test ``level``) and returns the bookkeeping
    (``CaseRun.periodic``).
    """
    scenario, vs = case.scenario, case.scenario.validation
    d = float(scenario.track.sleeper.spacing)
    fp = pred.passing_hz
    kind = per.KIND
    status(f"{case.name}: {plural(len(case.records), 'passage')} through the time-periodic "
           "filter", progress)
    recs = per.low_pass(case.records, names, pred)
    fd = [pred.predict(r.wheel["r"], kind, names) for r in recs]
    guard = per.end_guard(pred)  # filtered on the whole records, compared short of their end
    v = scenario.speed_ms
    window_s = float(np.count_nonzero(recs[0].window) * recs[0].dt)
    if window_s <= guard + d / v:
        ev = scenario.simulation.evaluation_length
        raise ValueError(
            f"simulation.evaluation_length = {ev:g} m gives a {window_s:.3g} s window at "
            f"{v:g} m/s: the discrete-support comparison needs more than its end guard "
            f"{guard:.3g} s plus one bay {d / v:.3g} s, i.e. simulation.evaluation_length > "
            f"{v * (guard + d / v):.3g} m")
    recs, fd = per.trim_end(recs, fd, guard)
    recs, bays = per.whole_bay_records(recs, d)
    bays["end_guard_s"] = guard
    parts = per.deterministic_part(recs, names, fp, float(pred.f_hz[-1]), fd)
    rand = per.random_part(recs, parts)
    linear = case.records[0].info.get("contact", case.contact) == "linear"
    if linear:  # lines against the moving periodic model, same-realisation residue removed;
        # each line within 3 % or the quantity's same-realisation tolerance, whichever is larger
        # (the default mesh's a2 4th line at 40 m/s: -5.5 %)
        tols = {n: max(TOLERANCE, policy.TOLERANCES[n].rms) for n in names
                if n in policy.TOLERANCES}
        case.discrete_lines = compare_lines(recs, scenario, names, predicted=fd,
                                            tolerances=tols)
    case.det[kind] = cmp.deterministic(rand, pred, kind, names, lines_hz=lines, predicted=fd)
    stat = cmp.statistical(rand, pred, kind, names, vs.confidence, seg, lines_hz=lines)
    n_win = int(np.count_nonzero(rand[0].window))
    dt = rand[0].dt
    weight = functools.partial(st.mean_removal_weight, n=n_win, dt=dt)
    line_var: dict[str, list[float]] = {}
    sig_w: dict[str, list[float]] = {}
    for n in names:
        line_var[n] = pred.line_variance(n, profile, weight).tolist()
        sig_w[n] = pred.sigma(kind, n, weight).tolist()
    cv = apply_control_variate(stat, rand, fd, names, line_var, level)
    case.stat[kind] = stat
    return {
        "model": "moving_periodic", "nharm": pred.nharm, "transfer_grid": int(pred.f_grid.size)
        if pred.f_grid is not None else 0, "passing_hz": fp, **bays,
        "band_hz": [0.0, float(pred.f_hz[-1])],
        "band_limit": ("records, filter input and output and PSD band-limited by the "
                       "prediction's band taper, zero above the top of the grid"),
        "deterministic_part": (
            "periodic part of the ensemble mean of (record - the passage through the filter) "
            "over the window, removed from every passage: "
            + ("the bay average (every harmonic of v/d)"
               if abs(bays["samples_per_bay"] - round(bays["samples_per_bay"])) < 1e-6
               * bays["samples_per_bay"] else
               f"mean and harmonics n v/d, n = 1..{int(pred.f_hz[-1] // fp)}, fitted jointly")),
        "sigma_method": ("control variate: each passage's roughness through the time-periodic "
                         "filter, its expected window variance from the profile's lines"
                         if len(rand) >= 3 else "plain ensemble interval (fewer than 3 "
                         "passages for the control variate)"),
        "contact": ("linear: judged" if linear else
                    "hertz: informative against the linear moving periodic model (the static "
                    "load and the contact stiffness are those of the linearisation at the "
                    "static load; the verdict is taken for linear contact only)"),
        "judged": linear, "line_variance": line_var, "sigma_fd_weighted": sig_w,
        "control_variate": cv, "plain": plain_intervals(stat, names)}


#: what the control variate is, for the JSON and the reports
CONTROL_VARIATE_NOTE = (
    "control variate (Lavenberg & Welch 1981): each passage's window variance regressed on the "
    "window variance of the same passage's roughness through the frequency-domain filter, whose "
    "expectation is known exactly from the profile's lines; every quantity over the whole window "
    "(the band-measured entry kept under 'band'), the plain ensemble interval under 'plain'")


def apply_control_variate(stat: dict[str, Any], recs: Sequence[PassageRecord],
                          fd: Sequence[dict[str, np.ndarray]], names: Sequence[str],
                          line_var: dict[str, list[float]], level: float
                          ) -> dict[str, list[dict[str, float]]]:
    """Replace the sigma intervals of ``stat`` by the control-variate ones (both supports).

    Parameters
    ----------
    stat : dict
        :func:`validation.compare.statistical` of ``recs`` (changed in place): every quantity's
        per-wheel entry becomes the whole-window control-variate estimate
        (:func:`validation.statistics.control_variate_sigma` at the per-test ``level``); a
        band-measured entry is kept under ``band`` and the plain interval under ``plain``. The
        control variate takes out the passages' roughness scatter, which is why ``z`` is
        measured over the PSD band by the plain interval; with it every quantity is judged
        over the whole window.
    recs : sequence of PassageRecord
        The compared records.
    fd : sequence of dict
        Per passage, name -> its roughness through the reference filter (whole records).
    names : sequence of str
        Quantities.
    line_var : dict
        name -> expected window variance of the filtered roughness per wheel
        (:meth:`validation.prediction.FDPrediction.line_variance`) [unit^2].
    level : float
        Per-test confidence [-].

    Returns
    -------
    dict
        name -> per wheel the :func:`validation.statistics.control_variate_sigma` result
        (empty with fewer than 3 passages: the plain interval is kept).
    """
    cv: dict[str, list[dict[str, float]]] = {}
    if len(recs) < 3:
        return cv
    for n in names:
        entries = stat["quantities"][n]["per_wheel"]
        for i, e in enumerate(entries):
            if e["measure"] != "window":
                entries[i] = {**e["window"], "band": {k: v for k, v in e.items()
                                                      if k != "window"}}
        y = np.array([r.dynamic(n).var(axis=0) for r in recs])  # (N, p)
        x = np.array([(f[n][r.window] - f[n][r.window].mean(axis=0)).var(axis=0)
                      for f, r in zip(fd, recs)])
        mu = line_var[n]
        cv[n] = []
        for i, e in enumerate(entries):
            c = st.control_variate_sigma(y[:, i], x[:, i], float(mu[i]), level)
            cv[n].append(c)
            entries[i] = {**e, "plain": {k: e[k] for k in ("sigma_td", "ci_low", "ci_high",
                                                          "dof", "ci_method")},
                          "sigma_td": c["sigma"], "ci_low": c["low"], "ci_high": c["high"],
                          "dof": c["dof"], "ci_method": "control_variate",
                          "ratio": c["sigma"] / e["sigma_fd"],
                          "in_ci": bool(c["low"] <= e["sigma_fd"] <= c["high"])}
    return cv
