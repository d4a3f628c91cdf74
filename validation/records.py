"""One time-domain passage as plain arrays, its npz file and the adapter from railmbs.

A :class:`PassageRecord` is what the validation needs from a passage and nothing else, so that
files are small, self-describing and readable without Exudyn: the time axis, the evaluation
window, the under-wheel records (``Q, Q1, Q2, v1, v2, z, M1, a2``) and the roughness ``r``
actually seen by each wheel (including the fade-in and any defect), static loads, speed, the seed
and run statistics. Units and signs follow ``docs/conventions.md`` (SI, forces in compression and
displacements downward, roughness upward); the records hold total values (static part included).
"""
from __future__ import annotations

import json
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from railmbs.results import _jsonable

if TYPE_CHECKING:
    from railmbs.results import TimeResult

__all__ = ["PassageRecord", "WHEEL_QUANTITIES", "from_time_result", "save_record", "load_record"]

#: under-wheel quantities compared with the frequency domain, name -> SI unit
WHEEL_QUANTITIES = {"Q": "N", "Q1": "N", "Q2": "N", "v1": "m", "v2": "m", "z": "m", "M1": "N m",
                    "a2": "m/s^2"}


@dataclass
class PassageRecord:
    """Plain-array record of one passage.

    Attributes
    ----------
    index : int
        Passage number in the ensemble [-].
    seed : int
        Roughness seed handed to the time-domain model [-].
    t : ndarray (nt,)
        Time [s], uniform step.
    t_eval : float
        Start of the evaluation window [s] (it ends at ``t[-1]``).
    wheel : dict of ndarray (nt, p)
        Under-wheel records ``Q, Q1, Q2, v1, v2, z, M1, a2`` [N, m, N m, m/s^2] and roughness
        ``r`` [m].
    speed : float
        Train speed [m/s].
    wheel_positions : ndarray (p,)
        a_i behind the leading wheel [m].
    static_loads : ndarray (p,)
        Static wheel loads [N].
    info : dict
        Run statistics and settings (JSON-able).
    """

    index: int
    seed: int
    t: np.ndarray
    t_eval: float
    wheel: dict
    speed: float
    wheel_positions: np.ndarray
    static_loads: np.ndarray
    info: dict = field(default_factory=dict)

    @property
    def dt(self) -> float:
        """Sampling step [s]."""
        return float(self.t[1] - self.t[0])

    @property
    def window(self) -> np.ndarray:
        """Boolean mask of the evaluation window."""
        return self.t >= self.t_eval - 1e-9 * self.dt

    @property
    def duration(self) -> float:
        """Length of the evaluation window [s]."""
        return float(np.count_nonzero(self.window) * self.dt)

    def dynamic(self, name: str) -> np.ndarray:
        """Window record of ``name`` with its window mean removed, shape (nw, p)."""
        a = self.wheel[name][self.window]
        return a - a.mean(axis=0)


def from_time_result(res: TimeResult, index: int, seed: int) -> PassageRecord:
    """Convert a :class:`railmbs.results.TimeResult` into a :class:`PassageRecord`."""
    wheel = {k: np.asarray(v, dtype=float) for k, v in res.wheel.items()
             if k in WHEEL_QUANTITIES or k == "r"}
    info: dict[str, Any] = {k: v for k, v in dict(res.info).items()
            if isinstance(v, (int, float, str, bool)) or v is None}
    try:
        info["contact_statistics"] = res.contact_statistics()
    except Exception:  # noqa: BLE001 - statistics are informative only
        pass
    return PassageRecord(index=int(index), seed=int(seed), t=np.asarray(res.t, dtype=float),
                         t_eval=float(res.t_eval), wheel=wheel, speed=float(info.get("speed", 0.0)),
                         wheel_positions=np.asarray(res.wheel_positions, dtype=float),
                         static_loads=np.asarray(res.static_loads, dtype=float), info=info)


def save_record(rec: PassageRecord, path: str | Path) -> Path:
    """Write ``rec`` to ``path`` (npz) atomically: a temporary file renamed into place.

    A run killed while writing leaves no partial file under the final name, so resumption can
    trust every file it finds.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.stem}.{os.getpid()}.tmp.npz")
    arrays = {f"wheel_{k}": v for k, v in rec.wheel.items()}
    meta = {"index": rec.index, "seed": str(rec.seed), "t_eval": rec.t_eval, "speed": rec.speed,
            "info": rec.info}
    np.savez(tmp, t=rec.t, wheel_positions=rec.wheel_positions, static_loads=rec.static_loads,
             meta=np.array(json.dumps(meta, default=_jsonable)), **arrays)
    with open(tmp, "rb") as fh:
        os.fsync(fh.fileno())
    os.replace(tmp, path)
    return path


def load_record(path: str | Path) -> PassageRecord:
    """Read a record written by :func:`save_record`."""
    with np.load(path, allow_pickle=False) as z:
        meta = json.loads(str(z["meta"]))
        wheel = {k[6:]: z[k] for k in z.files if k.startswith("wheel_") and k != "wheel_positions"}
        return PassageRecord(index=int(meta["index"]), seed=int(meta["seed"]), t=z["t"],
                             t_eval=float(meta["t_eval"]), wheel=wheel, speed=float(meta["speed"]),
                             wheel_positions=z["wheel_positions"], static_loads=z["static_loads"],
                             info=meta.get("info", {}))

