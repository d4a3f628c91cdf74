"""Ensemble size of a validation case: how many passages let a correct model pass.

The equivalent bandwidth B_e of the eq. 2.10 PSD of the primary quantity (weighted by the
window's mean removal) gives nu = 2 B_e N T_window degrees of freedom for N passages; N is the
least with :func:`validation.policy.pass_probability` (nu) >= ``power`` at the rule's per-test
level (or, with ``target_halfwidth`` set, the least giving that interval half width), clipped to
[min_passages, max_passages] (Bendat & Piersol 2010, ch. 8).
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

__all__ = ["Sizing", "size_ensemble"]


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
        Passages giving them [-].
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
    n = policy.passages_for(nu, Be, window.window_s)
    n_used = int(min(max(n, vs.min_passages), vs.max_passages))
    dof = 2 * Be * n_used * window.window_s
    return Sizing(bandwidth_hz=Be, required_dof=nu, required_record_s=nu / (2.0 * Be),
                  window_s=window.window_s, passages_needed=n, passages=n_used,
                  capped=n > vs.max_passages, per_test_confidence=rule.test_confidence,
                  expected_halfwidth=st.relative_halfwidth(dof, rule.test_confidence),
                  expected_pass_probability=policy.pass_probability(dof, tol,
                                                                    rule.test_confidence))
