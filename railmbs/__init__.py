"""Time-domain multibody model of railmbs on Exudyn (the only package that imports Exudyn).

Modules: :mod:`railmbs.rail_fe` (FE rail), :mod:`railmbs.track_assembly` (railpads, sleepers,
ballast, end zones), :mod:`railmbs.contact` (moving Hertz contact user functions),
:mod:`railmbs.plan` (resolved numerical plan, no Exudyn), :mod:`railmbs.model` (Exudyn system),
:mod:`railmbs.simulate` (static equilibrium + passage), :mod:`railmbs.results` (TimeResult, files),
:mod:`railmbs.plotting` (figures). Exudyn is imported lazily, inside the functions that need it.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from frequency.scenario import Scenario
    from railmbs.results import TimeResult

__all__ = ["simulate"]


def simulate(scenario: Scenario, **kwargs: Any) -> TimeResult:
    """Run one passage; see :func:`railmbs.simulate.simulate`."""
    from railmbs.simulate import simulate as _simulate

    return _simulate(scenario, **kwargs)
