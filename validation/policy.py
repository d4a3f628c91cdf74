"""Pass/fail policy of ``railmbs validate``: the tolerance table, the statuses and the verdict.

One table (:data:`TOLERANCES`) and the scenario's ``[validation]`` settings (``confidence``,
``power``, ``psd_fraction``) drive both the per-quantity statuses and the acceptance verdict.

Per quantity (a judged case: continuous support against the moving-load prediction; discrete
support with linear contact against the moving periodic model, :mod:`validation.periodic`):

* ``sigma`` (interval test): the chi-square interval of sigma_TD at the per-test level
  1 - alpha/m (below) against the band (1 +- tol) sigma_FD. *pass* when the interval lies inside
  the band; *fail* when sigma_FD lies outside the interval (the interval then lies beyond the FD
  value, and wholly outside the band whenever it is narrower than the band); *unresolved*
  otherwise (the interval contains sigma_FD and reaches across a band edge: the ensemble cannot
  tell).
* ``rms`` (same realisation, no sampling scatter to speak of): the normalised rms difference at
  most the tolerance, else *fail*.
* ``psd``: the fraction of Welch bins inside their chi-square band (level ``confidence``) at
  least ``psd_fraction``, else *fail*.

* ``lines`` (discrete support): the sleeper-passing lines of the quantity as lines
  (:func:`validation.discrete.compare_lines`, 3 % per judged line above the amplitude floor).

On both supports the sigma is estimated with the control variate of the same passages through
the reference filter (:func:`validation.statistics.control_variate_sigma`, every quantity over
the whole window; the plain ensemble interval kept as ``plain``). On discrete support the sigma is
that of the random part (the deterministic, periodic part of
the ensemble removed) over a whole number of bays, estimated with the control variate of the same
passages through the time-periodic filter,
and the ``rms`` check is the same-realisation comparison through that filter. A Hertz-contact
case on discrete support is informative: the moving periodic model is linear (its contact
stiffness the linearisation at the static load), so its statuses are computed with the same
tolerances and reported, and do not enter the verdict.

The quantity's status is *fail* if a check fails, *unresolved* if none fails and one is
unresolved, else *pass*.

Combination (Bonferroni): the family is every judged quantity of every judged case; with
alpha = 1 - ``confidence`` and m judged quantities each interval is taken at level 1 - alpha/m
(weighted: a quantity of weight w_i at 1 - alpha w_i / sum_j w_j, which keeps the family-wise
level; a discrete-support quantity weighs :data:`DISCRETE_WEIGHT`, its control-variate interval
having 10^5..10^9 degrees of freedom, so that judging the discrete case costs the sized
continuous ensemble 2 passages instead of 16, :func:`family_tests`), so that a correct model
fails a sigma test anywhere in the family with probability at most alpha (Bonferroni 1936;
Holm's step-down would be less conservative but has no simultaneous intervals, which the *pass*
decision needs). The acceptance verdict is

* **FAIL** if any judged quantity fails;
* else **UNRESOLVED** if the primary quantity (:data:`PRIMARY`, Q) of a judged case is
  unresolved (run more passages: the report says how many);
* else **PASS**; unresolved secondary quantities are listed with the passages that would resolve
  them, and do not block the verdict.

The ensemble is sized so that a correct model's primary quantity passes with probability
``power`` (:func:`dof_for_power`, exact under the chi-square model of the variance estimate),
with the degrees of freedom the control variate gives at an assumed correlation floor
(:mod:`validation.sizing`: rho >= 0.999, measured 0.9999); if the measured interval is then too
wide the quantity is *unresolved* and :func:`judge_quantity` gives the passages that would
resolve it from the measured degrees of freedom per passage.

References
----------
Bonferroni, C. E. (1936). Teoria statistica delle classi e calcolo delle probabilita.
Holm, S. (1979). A simple sequentially rejective multiple test procedure. Scand. J. Statist. 6.
Schuirmann, D. J. (1987). A comparison of the two one-sided tests procedure and the power
approach for assessing the equivalence of average bioavailability. J. Pharmacokin. Biopharm. 15.
"""
from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Literal

import scipy.optimize
import scipy.stats

from validation import statistics as st

if TYPE_CHECKING:
    from frequency.scenario import Scenario
    from frequency.scenario.validation import ValidationSection
    from validation.cases import CaseRun

__all__ = ["Tolerance", "TOLERANCES", "DISCRETE_SIGMA_TOL", "DISCRETE_WEIGHT", "PRIMARY",
           "Status", "Rule", "quantity_weight", "family_tests",
           "SigmaTest", "QuantityVerdict", "Acceptance", "sigma_test", "judge_quantity",
           "is_judged", "judge_case", "acceptance", "pass_probability", "dof_for_power",
           "passages_for"]

#: a check's or a quantity's status
Status = Literal["pass", "fail", "unresolved"]


@dataclass(frozen=True)
class Tolerance:
    """Acceptance tolerances of one quantity.

    Attributes
    ----------
    rms : float
        Largest normalised rms difference, same realisation [-].
    sigma : float
        Half width of the band (1 +- sigma) sigma_FD the interval of sigma_TD must lie in [-].
    reason : str
        Why this tolerance.
    band : {"window", "resolved"}
        ``window``: sigma over the whole evaluation window (about its mean); ``resolved``: sigma
        over the band of the PSD comparison (:func:`validation.compare.analysis_band`), for a
        quantity whose variance sits at wavelengths the window cannot resolve.
    """

    rms: float
    sigma: float
    reason: str
    band: Literal["window", "resolved"] = "window"


TOLERANCES: dict[str, Tolerance] = {
    "Q": Tolerance(0.02, 0.03, "the primary acceptance quantity: both models solve the same "
                   "linear vehicle-contact-track system; what differs is numerics (time step, FE "
                   "rail, lumped support, finite track with damped ends)"),
    "v1": Tolerance(0.02, 0.03, "rail deflection under the wheel = receptance x Q: same "
                    "mechanics as Q, the same numerics"),
    "z": Tolerance(0.02, 0.03, "wheel displacement: dominated by the roughness itself at long "
                   "wavelengths; checks the bookkeeping of profile, delays and window. Its sigma "
                   "is compared over the PSD band, which the window resolves: the 30 m "
                   "wavelengths of the roughness are 1.5 windows long at 20 m/s, so the "
                   "whole-window variance scatters by +-6 % between 126 passages", "resolved"),
    "Q1": Tolerance(0.05, 0.05, "railpad force under the wheel, d (k1 (v1 - v2) + b1 (v1' - v2')) "
                    "at the contact point as in frequency/ (d k_f v1): v1 from the rail element's "
                    "shape functions, v2 from the sleeper layer's nodal (projected) values, "
                    "unprojected and interpolated cubically; a residual ripple at v/l_e "
                    "(rms judged without the passing lines)"),
    "v2": Tolerance(0.05, 0.05, "sleeper deflection at the wheel: the sleeper layer is a linear "
                    "finite-element field read out at the moving wheel (as Q1)"),
    "Q2": Tolerance(0.05, 0.05, "force into the ground: as v2, through the ballast spring and "
                    "damper"),
    "M1": Tolerance(0.03, 0.03, "rail bending moment under the wheel, -EI w'' of the cubic "
                    "element plus the element's clamped local solution under the contact force "
                    "and the pad reaction; -EI w'' alone is linear within the element while the "
                    "moment has a kink under the point load and converges only like O(l_e) "
                    "(static: -12 %, -3.3 %, -3.4 % at l_e = 0.20, 0.10, 0.05 m by the wheel's "
                    "place in the element; 33 Hz sinusoid: -5.3 %, -4.1 %, -1.8 %); with the "
                    "correction -0.01 % static and 0.00 % at 33 Hz, rms 3 % because the rail "
                    "inertia within the element is left out of the correction"),
    "a2": Tolerance(0.05, 0.05, "sleeper acceleration at the rail seat under the wheel: Exudyn's "
                    "accelerations of the sleeper-layer coordinates read out at the wheel as v2 "
                    "(the fixed-frame acceleration of the layer at the wheel's place), weighted by "
                    "w^2 towards the top of the band where the discretisation matters most"),
}
#: looser sigma tolerance against eq. 2.10 (``standing``, the wheel held at one place over the
#: sleepers) as a case's reference (informative statuses only)
DISCRETE_SIGMA_TOL = 0.10
#: weight of a discrete-support quantity in the weighted Bonferroni family (a continuous-support
#: quantity weighs 1): with the continuous and the discrete case of the main job, each continuous
#: interval at 1 - alpha/9 and each discrete one at 1 - alpha/72
DISCRETE_WEIGHT = 1.0 / 8.0
#: the primary quantity: the acceptance verdict waits for it to be resolved
PRIMARY = "Q"
#: the rms difference of these support quantities is judged with the passing lines removed
LINE_JUDGED = ("Q1", "Q2", "v2")


@dataclass(frozen=True)
class Rule:
    """How the statuses are decided and combined (see the module docstring).

    Attributes
    ----------
    confidence : float
        Family-wise confidence 1 - alpha (``[validation].confidence``) [-].
    tests : int
        Number m of judged quantities in the family (all judged cases) [-].
    power : float
        Probability with which a correct model's primary quantity passes in a sized ensemble
        (``[validation].power``) [-].
    psd_fraction : float
        Least fraction of PSD bins in band (``[validation].psd_fraction``) [-].
    primary : str
        Primary quantity.
    """

    confidence: float
    tests: int
    power: float
    psd_fraction: float
    primary: str = PRIMARY

    @classmethod
    def from_settings(cls, vs: ValidationSection, tests: int) -> Rule:
        """Rule from a ``[validation]`` section for a family of ``tests`` quantities."""
        return cls(confidence=float(vs.confidence), tests=max(int(tests), 1),
                   power=float(vs.power), psd_fraction=float(vs.psd_fraction))

    @property
    def test_confidence(self) -> float:
        """Per-test level 1 - alpha/m of each interval (Bonferroni) [-]."""
        return 1.0 - (1.0 - self.confidence) / self.tests

    def describe(self) -> str:
        """One-sentence statement of the rule for reports."""
        return (f"each sigma interval at {100 * self.test_confidence:.3g} % (Bonferroni: "
                f"family-wise {100 * self.confidence:.3g} % over {self.tests} judged "
                f"quantities); FAIL if any judged quantity fails, UNRESOLVED if none fails and "
                f"the primary quantity {self.primary} is unresolved, else PASS; ensembles sized "
                f"for {self.primary} to pass with probability {self.power:.3g} if the model is "
                f"right; PSD: at least {100 * self.psd_fraction:.3g} % of bins in band")

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready mapping: the fields, the per-test level and the statement."""
        return {**dataclasses.asdict(self), "per_test_confidence": self.test_confidence,
                "statement": self.describe()}


@dataclass(frozen=True)
class SigmaTest:
    """Interval test of one sigma against the tolerance band.

    Attributes
    ----------
    sigma_fd, sigma_td, ci_low, ci_high : float
        FD value, ensemble estimate and its interval [unit].
    band_low, band_high : float
        (1 -+ tol) sigma_fd [unit].
    dof : float
        Degrees of freedom of the variance estimate [-].
    confidence : float
        Level of the interval [-].
    status : Status
        Outcome.
    """

    sigma_fd: float
    sigma_td: float
    ci_low: float
    ci_high: float
    band_low: float
    band_high: float
    dof: float
    confidence: float
    status: Status

    @property
    def ratio(self) -> float:
        """sigma_td / sigma_fd [-]."""
        return self.sigma_td / self.sigma_fd

    @property
    def fd_in_ci(self) -> bool:
        """Whether sigma_fd lies in the interval."""
        return self.ci_low <= self.sigma_fd <= self.ci_high


@dataclass(frozen=True)
class QuantityVerdict:
    """Status of one quantity with its checks.

    Attributes
    ----------
    name : str
        Quantity.
    status : Status
        ``fail`` if a check fails, ``unresolved`` if one is unresolved, else ``pass``.
    checks : dict
        ``sigma``, ``rms``, ``psd`` -> Status.
    sigma : SigmaTest
        The interval test.
    rms : float
        Judged rms difference [-].
    psd_fraction : float
        Fraction of PSD bins in band [-].
    tolerance : Tolerance
        Tolerances used (sigma possibly widened for the discrete support).
    passages_to_resolve : int or None
        Passages with which a correct model would pass this sigma test with the rule's power
        (from the measured degrees of freedom per passage) [-].
    """

    name: str
    status: Status
    checks: dict[str, Status]
    sigma: SigmaTest
    rms: float
    psd_fraction: float
    tolerance: Tolerance
    passages_to_resolve: int | None = None


@dataclass(frozen=True)
class Acceptance:
    """Acceptance verdict over the judged cases.

    Attributes
    ----------
    verdict : {"PASS", "FAIL", "UNRESOLVED"}
        See the module docstring.
    rule : Rule
        The rule applied.
    failed, unresolved : list of str
        ``case/quantity`` labels.
    primary : dict
        case -> status of the primary quantity.
    resolve_passages : dict
        ``case/quantity`` -> passages that would resolve an unresolved quantity [-].
    criteria : dict
        ``case/quantity`` -> status of every judged quantity.
    levels : dict
        case -> per-test level of its sigma intervals (weighted Bonferroni) [-].
    """

    verdict: Literal["PASS", "FAIL", "UNRESOLVED"]
    rule: Rule
    failed: list[str] = field(default_factory=list)
    unresolved: list[str] = field(default_factory=list)
    primary: dict[str, Status] = field(default_factory=dict)
    resolve_passages: dict[str, int | None] = field(default_factory=dict)
    criteria: dict[str, Status] = field(default_factory=dict)
    levels: dict[str, float] = field(default_factory=dict)

    @property
    def passed(self) -> bool:
        """Whether the verdict is PASS."""
        return self.verdict == "PASS"

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready mapping: the ``acceptance`` entry of ``validation.json`` (less the run's)."""
        return {"verdict": self.verdict, "pass": self.passed, "rule": self.rule.to_dict(),
                "failed": self.failed, "unresolved": self.unresolved, "primary": self.primary,
                "resolve_passages": self.resolve_passages, "criteria": self.criteria,
                "per_test_confidence_by_case": self.levels}


def sigma_test(sigma_td: float, dof: float, sigma_fd: float, tol: float,
               confidence: float) -> SigmaTest:
    """Interval test of sigma_td (chi-square, ``dof``) against (1 +- tol) sigma_fd.

    Parameters
    ----------
    sigma_td : float
        Ensemble estimate [unit].
    dof : float
        Degrees of freedom of its variance [-] (Satterthwaite or 2 B_e T).
    sigma_fd : float
        Frequency-domain value [unit].
    tol : float
        Relative half width of the tolerance band [-].
    confidence : float
        Level of the interval (the per-test level of the rule) [-].

    Returns
    -------
    SigmaTest
        *pass* if the interval lies in the band, *fail* if sigma_fd lies outside the interval,
        else *unresolved*.
    """
    lo, hi = st.chi2_sigma_interval(sigma_td, dof, confidence)
    b_lo, b_hi = (1.0 - tol) * sigma_fd, (1.0 + tol) * sigma_fd
    status: Status
    if lo >= b_lo and hi <= b_hi:
        status = "pass"
    elif sigma_fd < lo or sigma_fd > hi:
        status = "fail"
    else:
        status = "unresolved"
    return SigmaTest(float(sigma_fd), float(sigma_td), lo, hi, b_lo, b_hi, float(dof),
                     float(confidence), status)


def _combine(statuses: Sequence[Status]) -> Status:
    if "fail" in statuses:
        return "fail"
    if "unresolved" in statuses:
        return "unresolved"
    return "pass"


def judge_quantity(name: str, sigma_td: float, dof: float, sigma_fd: float, rms: float,
                   psd_fraction: float, rule: Rule, passages: int,
                   tolerance: Tolerance | None = None,
                   ci_method: str = "control_variate") -> QuantityVerdict:
    """Status of one quantity by the rule (module docstring).

    Parameters
    ----------
    name : str
        Quantity (its tolerance from :data:`TOLERANCES` unless ``tolerance`` is given).
    sigma_td, dof, sigma_fd : float
        Ensemble estimate [unit], its degrees of freedom [-], FD value [unit].
    rms : float
        Same-realisation normalised rms difference [-].
    psd_fraction : float
        Fraction of judged PSD bins inside the band [-].
    rule : Rule
        Levels and thresholds.
    passages : int
        Passages of the ensemble (for ``passages_to_resolve``) [-].
    tolerance : Tolerance, optional
        Overrides the table (the discrete support widens sigma).
    ci_method : str
        How ``dof`` was obtained. Anything but ``"control_variate"`` (the chi-square interval
        of fewer than 3 passages, which the control variate needs) makes ``passages_to_resolve``
        the control variate's, from the plain degrees of freedom per passage and
        :data:`validation.statistics.CORRELATION_FLOOR` (the estimator a rerun with more
        passages would use).
    """
    tol = tolerance or TOLERANCES[name]
    sig = sigma_test(sigma_td, dof, sigma_fd, tol.sigma, rule.test_confidence)
    checks: dict[str, Status] = {
        "sigma": sig.status,
        "rms": "pass" if rms <= tol.rms else "fail",
        "psd": "pass" if psd_fraction >= rule.psd_fraction else "fail",
    }
    need = dof_for_power(tol.sigma, rule.test_confidence, rule.power)
    per = dof / passages if passages > 0 else float("nan")
    n_res = int(math.ceil(need / per)) if per > 0 and math.isfinite(per) else None
    if n_res is not None and ci_method != "control_variate":
        n_res = st.control_variate_passages(need, per, st.CORRELATION_FLOOR,
                                            rule.test_confidence, max(n_res, 3))
    return QuantityVerdict(name, _combine(list(checks.values())), checks, sig, float(rms),
                           float(psd_fraction), tol, n_res)


def quantity_weight(scenario: Scenario) -> float:
    """Weight of one judged quantity of a case in the Bonferroni family [-]."""
    return 1.0 if scenario.track.support == "continuous" else DISCRETE_WEIGHT


def family_tests(weights: Sequence[float], weight: float) -> int:
    """The ``tests`` of :class:`Rule` for a quantity of ``weight`` in a family of ``weights``.

    Its per-test level 1 - alpha weight / sum(weights) is that of 1 - alpha / tests; rounded up
    (conservative) to a whole number [-].
    """
    return max(1, int(math.ceil(sum(weights) / weight - 1e-9)))


def is_judged(scenario: Scenario, contact: str | None = None) -> bool:
    """Whether a case's statuses enter the verdict.

    Continuous support (the moving-load reference), and discrete support with linear contact
    (the moving periodic reference is linear); ``contact`` default ``[validation].contact``.
    """
    if scenario.track.support == "continuous":
        return True
    return (contact or scenario.validation.contact) == "linear"


def judge_case(case: CaseRun, rule: Rule) -> dict[str, QuantityVerdict]:
    """Status of every quantity of a compared case by the rule.

    The leading wheel's sigma (for ``band = "resolved"`` quantities over the PSD band), the
    same-realisation rms difference (support quantities :data:`LINE_JUDGED`: without the
    passing lines, their time-domain output being interpolated between lumped supports) and the
    PSD fraction in band; on discrete support the lines check of ``case.discrete_lines`` (when
    the case has it). Against the ``standing`` reference the sigma tolerance is widened to
    :data:`DISCRETE_SIGMA_TOL` (informative statuses).

    Parameters
    ----------
    case : CaseRun
        Result of :func:`validation.cases.run_case` with the comparison.
    rule : Rule
        The rule applied.
    """
    ref = case.reference
    if ref is None:
        raise TypeError(f"case {case.name}: run without the frequency-domain comparison")
    n_pass = len(case.records)
    lines = (case.discrete_lines or {}).get("quantities", {})
    out = {}
    for n, st_ref in case.stat[ref]["quantities"].items():
        w0 = st_ref["per_wheel"][0]
        det = case.det[ref][n]
        tol = TOLERANCES[n]
        if ref == "standing":
            tol = dataclasses.replace(tol, sigma=max(tol.sigma, DISCRETE_SIGMA_TOL))
        rms_used = det["rms_difference"]
        if n in LINE_JUDGED and det["rms_difference_no_lines"] is not None:
            rms_used = det["rms_difference_no_lines"]
        v = judge_quantity(n, w0["sigma_td"], w0["dof"], w0["sigma_fd"], rms_used,
                           st_ref["psd"]["fraction_in_band"], rule, n_pass, tolerance=tol,
                           ci_method=w0.get("ci_method", "control_variate"))
        if n in lines:
            checks = {**v.checks, "lines": lines[n]["status"]}
            v = dataclasses.replace(v, checks=checks, status=_combine(list(checks.values())))
        out[n] = v
    return out


def acceptance(cases: Mapping[str, Mapping[str, QuantityVerdict]], rule: Rule,
               levels: Mapping[str, float] | None = None) -> Acceptance:
    """Acceptance verdict over the judged cases (case -> quantity -> verdict).

    ``levels``: case -> per-test level its quantities were judged at (default the rule's).
    """
    failed = [f"{c}/{n}" for c, q in cases.items() for n, v in q.items() if v.status == "fail"]
    unres = [f"{c}/{n}" for c, q in cases.items() for n, v in q.items()
             if v.status == "unresolved"]
    primary: dict[str, Status] = {c: q[rule.primary].status for c, q in cases.items()
                                  if rule.primary in q}
    resolve = {f"{c}/{n}": v.passages_to_resolve for c, q in cases.items()
               for n, v in q.items() if v.status == "unresolved"}
    verdict: Literal["PASS", "FAIL", "UNRESOLVED"]
    if failed:
        verdict = "FAIL"
    elif not primary or any(s != "pass" for s in primary.values()):
        verdict = "UNRESOLVED"
    else:
        verdict = "PASS"
    crit = {f"{c}/{n}": v.status for c, q in cases.items() for n, v in q.items()}
    lv = dict(levels) if levels is not None else {c: rule.test_confidence for c in cases}
    return Acceptance(verdict, rule, failed, unres, primary, resolve, crit, lv)


def pass_probability(dof: float, tol: float, confidence: float) -> float:
    """Probability that a correct model passes the sigma test with ``dof`` degrees of freedom.

    With sigma_hat^2 / sigma^2 ~ chi2_nu / nu and the interval sigma_hat [a, b]
    (:func:`validation.statistics.chi2_sigma_interval`), the test passes when
    (1 - tol)/a <= sigma_hat/sigma <= (1 + tol)/b [-].
    """
    a, b = st.chi2_sigma_interval(1.0, dof, confidence)
    lo, hi = (1.0 - tol) / a, (1.0 + tol) / b
    if hi <= lo:
        return 0.0
    c = scipy.stats.chi2
    return float(c.cdf(dof * hi**2, dof) - c.cdf(dof * lo**2, dof))


def dof_for_power(tol: float, confidence: float, power: float) -> float:
    """Degrees of freedom nu with :func:`pass_probability` (nu) = ``power`` [-].

    Starts from the normal approximation nu = (z_{1-a/2} + z_{(1+power)/2})^2 / (2 tol^2),
    a = 1 - confidence, and solves the exact chi-square equation.
    """
    za = scipy.stats.norm.ppf(0.5 + confidence / 2)
    zp = scipy.stats.norm.ppf(0.5 + power / 2)
    nu0 = (za + zp) ** 2 / (2.0 * tol**2)

    def g(lnu: float) -> float:
        return pass_probability(math.exp(lnu), tol, confidence) - power

    lo, hi = math.log(nu0 / 4.0), math.log(nu0 * 4.0)
    return float(math.exp(scipy.optimize.brentq(g, lo, hi, xtol=1e-10)))


def passages_for(dof: float, bandwidth: float, window_s: float) -> int:
    """Passages giving ``dof`` degrees of freedom, nu = 2 B_e N T_window [-]."""
    return int(math.ceil(dof / (2.0 * bandwidth * window_s)))
