"""Time-domain multibody model of railmbs on Exudyn (the only package that imports Exudyn).

Modules: :mod:`railmbs.rail_fe` (FE rail), :mod:`railmbs.track_assembly` (railpads, sleepers,
ballast, end zones), :mod:`railmbs.contact` (moving Hertz contact user functions),
:mod:`railmbs.plan` (resolved numerical plan, no Exudyn), :mod:`railmbs.model` (Exudyn system),
:mod:`railmbs.simulate` (static equilibrium + passage), :mod:`railmbs.results` (TimeResult, files),
:mod:`railmbs.plotting` (figures). Exudyn is imported lazily, inside the functions that need it.
"""

from __future__ import annotations

import importlib.metadata
import importlib.util
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from frequency.scenario import Scenario
    from railmbs.results import TimeResult

__all__ = ["simulate", "require_exudyn", "ExudynUnavailable"]


class ExudynUnavailable(ValueError):
    """Exudyn, which the time-domain model needs, is not installed."""


def require_exudyn() -> None:
    """Raise :class:`ExudynUnavailable` (one line, with the install command) if Exudyn is missing.

    Called where a time-domain run starts (before worker processes are started), so a broken
    install is reported once instead of as every passage failing.
    """
    if importlib.util.find_spec("exudyn") is not None:
        return
    try:  # the pin as railmbs declares it (pyproject.toml), not a second copy of it
        pin = next((r.split(";")[0].replace(" ", "") for r in
                    importlib.metadata.requires("railmbs") or [] if r.startswith("exudyn")),
                   "exudyn")
    except importlib.metadata.PackageNotFoundError:
        pin = "exudyn"
    raise ExudynUnavailable(f"the time-domain model needs Exudyn, which is not installed in this "
                            f"Python ({pin}): pip install '{pin}'")


def simulate(scenario: Scenario, **kwargs: Any) -> TimeResult:
    """Run one passage; see :func:`railmbs.simulate.simulate`."""
    from railmbs.simulate import simulate as _simulate

    return _simulate(scenario, **kwargs)
