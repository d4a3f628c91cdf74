"""Time step and evaluation window of a validation case's passages.

Known before any passage runs from the passage plan of the time-domain model
(:func:`railmbs.plan.make_plan`, no Exudyn needed), or read from a finished passage record.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from railmbs.plan import make_plan

if TYPE_CHECKING:
    from frequency.scenario import Scenario
    from validation.records import PassageRecord

__all__ = ["Window", "window_plan"]


@dataclass(frozen=True)
class Window:
    """Sampling of one passage.

    Attributes
    ----------
    dt : float
        Time step [s].
    n_samples : int
        Samples of the whole record [-].
    n_window : int
        Samples inside the evaluation window [-].
    window_s : float
        Duration of the evaluation window [s].
    element_length : float or None
        Rail element length of the time-domain model [m] (None when read from a record).
    """

    dt: float
    n_samples: int
    n_window: int
    window_s: float
    element_length: float | None = None

    @classmethod
    def from_record(cls, rec: PassageRecord) -> Window:
        """The window of a finished passage record."""
        return cls(dt=rec.dt, n_samples=rec.t.size, n_window=int(np.count_nonzero(rec.window)),
                   window_s=rec.duration)

    def to_dict(self) -> dict[str, float | int | None]:
        """JSON-ready mapping of the fields."""
        return dataclasses.asdict(self)


def window_plan(scenario: Scenario, contact: str = "linear") -> Window:
    """Time step and evaluation window of the scenario's passages (:mod:`railmbs.plan`)."""
    plan = make_plan(scenario, seed=0, contact=contact)
    t = plan.t
    nw = int(np.count_nonzero(t >= plan.t_eval - 1e-9 * plan.h))
    return Window(dt=float(plan.h), n_samples=int(t.size), n_window=nw,
                  window_s=nw * float(plan.h), element_length=float(plan.le))
