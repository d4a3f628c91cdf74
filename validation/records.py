"""One time-domain passage of a validation ensemble: the adapter from a simulated passage.

A passage of an ensemble is a :class:`railmbs.results.TimeResult` (the one time-series type of
the project) holding what the validation needs and nothing else, so that files are small,
self-describing and readable without Exudyn: the time axis, the evaluation window, the compared
under-wheel records (:data:`frequency.quantities.COMPARED`) and the roughness ``r`` actually seen
by each wheel (including the fade-in and any defect), static loads, the speed, the passage index
and seed, and run statistics. Units and signs follow ``docs/conventions.md`` (SI, forces in
compression and displacements downward, roughness upward); the records hold total values
(static part included). The npz file is :meth:`TimeResult.save_npz`.
"""
from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any

import numpy as np

from frequency.quantities import COMPARED, unit
from railmbs.results import TimeResult

__all__ = ["PassageRecord", "WHEEL_QUANTITIES", "from_time_result", "save_record", "load_record"]

#: the record type of a passage: :class:`railmbs.results.TimeResult` (the name is kept for the
#: annotations of the validation)
PassageRecord = TimeResult

#: under-wheel quantities compared with the frequency domain, name -> SI unit (from the registry)
WHEEL_QUANTITIES: dict[str, str] = {n: unit(n) for n in COMPARED}


def from_time_result(res: TimeResult, index: int, seed: int) -> TimeResult:
    """The ensemble record of a simulated passage: compared records and ``r``, index and seed.

    Sleeper records, wheel coordinates, the profile and the scenario object are dropped; ``info``
    keeps its scalar entries and the contact statistics.
    """
    wheel = {k: np.asarray(v, dtype=float) for k, v in res.wheel.items()
             if k in WHEEL_QUANTITIES or k == "r"}
    info: dict[str, Any] = {k: v for k, v in dict(res.info).items()
                            if isinstance(v, (int, float, str, bool)) or v is None}
    try:
        info["contact_statistics"] = res.contact_statistics()
    except Exception:  # noqa: BLE001 - statistics are informative only
        pass
    return dataclasses.replace(
        res, t=np.asarray(res.t, dtype=float), wheel=wheel, sleeper={}, wheel_x=None,
        sleeper_x=np.zeros(0), profile_s=None, profile_z=None, scenario=None, info=info,
        wheel_positions=np.asarray(res.wheel_positions, dtype=float),
        static_loads=np.asarray(res.static_loads, dtype=float), index=int(index), seed=int(seed))


def save_record(rec: TimeResult, path: str | Path) -> Path:
    """Write ``rec`` to ``path`` (npz) atomically (:meth:`TimeResult.save_npz`)."""
    return rec.save_npz(path)


def load_record(path: str | Path) -> TimeResult:
    """Read a record written by :func:`save_record` (:meth:`TimeResult.load_npz`)."""
    return TimeResult.load_npz(path)
