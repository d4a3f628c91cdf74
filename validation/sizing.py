"""Ensemble size of a validation case: how many passages let a correct model pass.

The rule needs nu degrees of freedom of the primary quantity's variance estimate
(:func:`validation.policy.dof_for_power` at the rule's per-test level and ``power``, or with
``target_halfwidth`` set, the dof giving that interval half width).

The sigma is estimated with the control variate of the same passages through the
frequency-domain filter (:func:`validation.statistics.control_variate_sigma`, Lavenberg & Welch
1981), whose degrees of freedom follow from the residual variance, not from B_e alone: one
passage's variance carries nu_1 = 2 B_e T_window degrees of freedom (B_e the equivalent
bandwidth of the eq. 2.10 PSD of the primary quantity weighted by the window's mean removal,
Bendat & Piersol 2010, ch. 8), and regressed on a control variate of correlation rho the
estimate of N passages has N nu_1 / (1 - rho^2) (z / t_{N-2})^2
(:func:`validation.statistics.control_variate_dof`). No pilot ensemble exists before the run,
so N is the least giving nu with the stated correlation floor :data:`CORRELATION_FLOOR`
(0.999; measured 0.9999-0.99999 for every quantity of one_axle_uic60 on both supports), clipped
to [max(min_passages, 3), max_passages]. After the run the interval is the measured one: if a
model's correlation is lower than the floor and the interval too wide, the case is UNRESOLVED
and the report gives the passages that would resolve it from the measured degrees of freedom
per passage (:func:`validation.policy.judge_quantity`). The plain ensemble's need
(nu / nu_1 passages) is kept as ``plain_passages_needed``.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import TYPE_CHECKING

import frequency
from validation import policy
from validation import statistics as st
from validation.records import WHEEL_QUANTITIES

if TYPE_CHECKING:
    from frequency.scenario import Scenario
    from frequency.scenario.validation import ValidationSection
    from validation.windows import Window

__all__ = ["Sizing", "size_ensemble", "CORRELATION_FLOOR", "control_variate_passages"]

#: least correlation assumed when sizing (:data:`validation.statistics.CORRELATION_FLOOR`)
CORRELATION_FLOOR = st.CORRELATION_FLOOR


@dataclass(frozen=True)
class Sizing:
    """Result of :func:`size_ensemble`.

    Attributes
    ----------
    bandwidth_hz : float
        Equivalent bandwidth B_e of the primary quantity's PSD [Hz].
    required_dof : float
        Degrees of freedom the rule needs [-].
    required_record_s : float
        Record duration giving them [s].
    window_s : float
        Evaluation window of one passage [s].
    passages_needed : int
        Passages giving them with the control variate at :data:`CORRELATION_FLOOR` [-].
    passages : int
        Passages used (clipped to the ``[validation]`` bounds) [-].
    capped : bool
        Whether ``passages_needed`` exceeds ``max_passages``.
    per_test_confidence : float
        Level of each interval test [-].
    expected_halfwidth : float
        Expected relative half width of the interval with ``passages`` [-].
    expected_pass_probability : float
        Probability that a correct model passes with ``passages`` [-].
    dof_per_passage : float
        nu_1 = 2 B_e T_window [-].
    assumed_correlation : float
        Correlation floor of the control variate assumed (:data:`CORRELATION_FLOOR`) [-].
    plain_passages_needed : int
        Passages the plain ensemble interval would need (nu / nu_1) [-].
    method : str
        ``control_variate``.
    """

    bandwidth_hz: float
    required_dof: float
    required_record_s: float
    window_s: float
    passages_needed: int
    passages: int
    capped: bool
    per_test_confidence: float
    expected_halfwidth: float
    expected_pass_probability: float
    dof_per_passage: float = 0.0
    assumed_correlation: float = CORRELATION_FLOOR
    plain_passages_needed: int = 0
    method: str = "control_variate"

    def to_dict(self) -> dict[str, float | int | bool]:
        """JSON-ready mapping of the fields (the ``sizing`` entry of ``validation.json``)."""
        return dataclasses.asdict(self)


def size_ensemble(scenario: Scenario, window: Window, vs: ValidationSection,
                  rule: policy.Rule | None = None) -> Sizing:
    """Number of passages with which a correct model's primary quantity passes (the rule).

    Parameters
    ----------
    scenario : Scenario
        Scenario of the passages.
    window : Window
        Time step and evaluation window (:func:`validation.windows.window_plan`).
    vs : ValidationSection
        ``[validation]`` settings.
    rule : policy.Rule, optional
        Default: the family of all under-wheel quantities of one case.

    Returns
    -------
    Sizing
        The passages used and the expected interval half width and pass probability.
    """
    rule = rule or policy.Rule.from_settings(vs, len(WHEEL_QUANTITIES))
    tol = policy.TOLERANCES[rule.primary].sigma
    res = frequency.solve(scenario)
    w = st.mean_removal_weight(res.f_hz, window.n_window, window.dt)
    S = res.quantity(rule.primary).psd[:, 0] * w
    Be = st.equivalent_bandwidth(res.f_hz, S)
    if vs.target_halfwidth is not None:
        nu = 2.0 * Be * st.required_duration(vs.target_halfwidth, Be, rule.test_confidence)
    else:
        nu = policy.dof_for_power(tol, rule.test_confidence, rule.power)
    nu1 = 2.0 * Be * window.window_s
    n = control_variate_passages(nu, nu1, CORRELATION_FLOOR, rule.test_confidence,
                                 vs.max_passages)
    n_used = int(min(max(n, vs.min_passages, 3), vs.max_passages))
    dof = st.control_variate_dof(n_used, nu1, CORRELATION_FLOOR, rule.test_confidence)
    return Sizing(bandwidth_hz=Be, required_dof=nu, required_record_s=nu / (2.0 * Be),
                  window_s=window.window_s, passages_needed=n, passages=n_used,
                  capped=n > vs.max_passages, per_test_confidence=rule.test_confidence,
                  expected_halfwidth=st.relative_halfwidth(dof, rule.test_confidence),
                  expected_pass_probability=policy.pass_probability(dof, tol,
                                                                    rule.test_confidence),
                  dof_per_passage=nu1, assumed_correlation=CORRELATION_FLOOR,
                  plain_passages_needed=policy.passages_for(nu, Be, window.window_s))


control_variate_passages = st.control_variate_passages
