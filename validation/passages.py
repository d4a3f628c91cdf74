"""Passage functions run inside the workers (picklable, top level, no state).

A passage function has the signature ``fn(scenario, index, seed, **options) -> PassageRecord``;
the ensemble runner calls ``functools.partial(fn, scenario, **options)(index, seed)``. The
scenario object is pickled to the worker; the Exudyn system is built there (an Exudyn
``SystemContainer`` cannot be pickled).
"""
from __future__ import annotations

import functools
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING, Any

from railmbs import require_exudyn
from railmbs.simulate import simulate
from validation.records import PassageRecord, from_time_result

if TYPE_CHECKING:
    from frequency.scenario import Scenario
    from frequency.scenario.simulation import DippedJoint, WheelFlat

__all__ = ["td_passage", "PassageFunction", "check_engine"]

#: ``fn(scenario, index, seed, **options) -> PassageRecord``
PassageFunction = Callable[..., PassageRecord]


def td_passage(scenario: Scenario, index: int, seed: int, contact: str = "linear",
               defects: Sequence[dict[str, Any] | WheelFlat | DippedJoint] | None = None
               ) -> PassageRecord:
    """One time-domain passage of the Exudyn model (:func:`railmbs.simulate.simulate`).

    Parameters
    ----------
    scenario : Scenario
        Validated scenario (its ``[simulation]`` section sets the numerics).
    index : int
        Passage number [-].
    seed : int
        Roughness seed [-].
    contact : {"linear", "hertz"}
        Contact law.
    defects : list, optional
        Defect mappings (``None``: the scenario's).
    """
    res = simulate(scenario, seed=seed, contact=contact, defects=defects, progress=False,
                   reuse_model=True)  # one model per case and worker
    return from_time_result(res, index, seed)


def check_engine(passage_fn: Callable[..., Any]) -> None:
    """Before an ensemble starts: the time-domain passage needs Exudyn (one line if missing).

    ``passage_fn``: :func:`td_passage` (or a ``functools.partial`` of it), or a stand-in, which
    needs nothing. Raises :class:`railmbs.ExudynUnavailable` (a ``ValueError``).
    """
    fn = passage_fn.func if isinstance(passage_fn, functools.partial) else passage_fn
    if fn is td_passage:
        require_exudyn()
