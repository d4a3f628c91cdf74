"""Sleeper-passing lines on discrete support: time domain against the moving periodic model.

On the discrete support the time-domain wheel moves over the sleepers, so every quantity carries
deterministic lines at n v/d (the static loads moving over the sleepers; linear contact: the
roughness adds to them without changing them). Across passages that start at the same sleeper
phase the lines are the same, the roughness response is not: the ensemble-mean record m(t) holds
the lines plus a roughness residue of variance sigma^2/N. The lines of m(t) are fitted jointly
(:func:`railmbs.results.passing_lines`, whole sleeper periods) and compared, as lines, with those
of :func:`frequency.moving_periodic.lines`.

A line is judged when the model's amplitude exceeds the amplitude floor: ``floor`` times the
largest line of the quantity, and ``noise_factor`` times the standard deviation of a line fitted
to the residue (white-noise approximation: s sqrt(2/n) for a residue of rms s over n samples).
The tolerance of a judged line is ``tol`` plus twice that standard deviation relative to the
line. Status per quantity: ``pass`` (every judged line within its tolerance), ``fail``, or
``unresolved`` (no line above the floor).
"""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

__all__ = ["LineCheck", "judge_lines", "compare_lines", "TOLERANCE", "FLOOR", "NOISE_FACTOR"]

#: relative tolerance of a judged line (the issue's 3 %) [-]
TOLERANCE = 0.03
#: lines below this fraction of the quantity's largest line are not judged [-]
FLOOR = 1e-3
#: lines below this multiple of the fitted line's noise standard deviation are not judged [-]
NOISE_FACTOR = 5.0


@dataclass(frozen=True)
class LineCheck:
    """Lines of one quantity under the leading wheel, time domain against the model.

    Attributes
    ----------
    name : str
        Quantity.
    td, fd : ndarray (K,)
        Line amplitudes n = 1..K of the ensemble-mean record and of the model [unit].
    noise : float
        Standard deviation of a fitted line due to the roughness residue [unit].
    judged : ndarray of bool (K,)
        Lines above the amplitude floor.
    ratio : ndarray (K,)
        td / fd.
    status : str
        ``pass``, ``fail`` or ``unresolved``.
    """

    name: str
    td: np.ndarray
    fd: np.ndarray
    noise: float
    judged: np.ndarray
    ratio: np.ndarray
    status: str

    def summary(self) -> dict[str, Any]:
        """JSON-ready digest."""
        return {"td": self.td.tolist(), "fd": self.fd.tolist(), "noise": self.noise,
                "judged": self.judged.tolist(), "ratio": self.ratio.tolist(),
                "status": self.status}


def judge_lines(name: str, td: np.ndarray, fd: np.ndarray, noise: float, tol: float = TOLERANCE,
                floor: float = FLOOR, noise_factor: float = NOISE_FACTOR) -> LineCheck:
    """Verdict on one quantity's lines (see the module docstring for the rule).

    Parameters
    ----------
    name : str
        Quantity.
    td, fd : array_like (K,)
        Line amplitudes of the record and of the model [unit].
    noise : float
        Standard deviation of a fitted line [unit].
    tol, floor, noise_factor : float
        Tolerance, relative amplitude floor and noise factor [-].
    """
    td = np.asarray(td, dtype=float)
    fd = np.asarray(fd, dtype=float)
    big = fd.max() if fd.size else 0.0
    judged = (fd > floor * big) & (fd > noise_factor * noise)
    ratio = np.where(fd > 0, td / np.where(fd > 0, fd, 1.0), np.inf)
    allowed = tol + 2.0 * noise / np.where(fd > 0, fd, 1.0)
    ok = np.abs(ratio - 1.0) <= allowed
    if not judged.any():
        status = "unresolved"
    else:
        status = "pass" if bool(np.all(ok[judged])) else "fail"
    return LineCheck(name, td, fd, float(noise), judged, ratio, status)


def compare_lines(records: Sequence[Any], scenario: Any, names: Sequence[str],
                  harmonics: int = 4, nharm: int = 8,
                  predicted: Sequence[dict[str, np.ndarray]] | None = None,
                  tolerances: dict[str, float] | None = None) -> dict[str, Any]:
    """Lines of the ensemble-mean record against the moving periodic model, per quantity.

    Parameters
    ----------
    records : sequence of PassageRecord
        Passages with the same start (same sleeper phase), linear contact.
    scenario : Scenario
        The discrete-support scenario of the passages.
    names : sequence of str
        Quantities (those of :data:`frequency.moving_periodic.OUTPUTS`).
    harmonics : int
        Lines n = 1..harmonics.
    nharm : int
        Truncation of the model's lines.
    predicted : sequence of dict, optional
        Per passage, name -> the frequency-domain response to that passage's roughness
        (:meth:`validation.periodic.PeriodicPrediction.predict`, whole records): it is taken
        from each record before the mean, so that the roughness residue of the mean (and the
        noise of the fitted lines) shrinks to the model's same-realisation difference.
    tolerances : dict, optional
        Quantity -> relative tolerance of its judged lines (default :data:`TOLERANCE`).

    Returns
    -------
    dict
        ``f_pass_hz``, ``passages``, ``status`` (worst over the quantities) and ``quantities``
        name -> :meth:`LineCheck.summary`.
    """
    from frequency import moving_periodic as mp
    from railmbs.results import passing_lines

    speed = float(records[0].speed)
    d = float(scenario.track.sleeper.spacing)
    fp = speed / d
    model = mp.lines(mp.moving_system(scenario, speed), nharm,
                     tuple(n for n in names if n in mp.OUTPUTS))
    out: dict[str, Any] = {"f_pass_hz": fp, "passages": len(records), "quantities": {},
                           "same_realisation_removed": predicted is not None,
                           "tolerance": TOLERANCE, "floor": FLOOR, "noise_factor": NOISE_FACTOR}
    statuses = []
    for n in names:
        if n not in model.harmonics:
            continue
        w = records[0].window
        t = records[0].t[w]
        if predicted is None:
            rec = np.mean([r.wheel[n][r.window][:, 0] for r in records], axis=0)
        else:
            rec = np.mean([r.wheel[n][r.window][:, 0] - y[n][r.window][:, 0]
                           for r, y in zip(records, predicted)], axis=0)
        td = passing_lines(t, rec, fp, harmonics)
        # residue: the record minus its fitted lines and mean
        k = np.arange(1, harmonics + 1)
        ph = 2.0 * np.pi * fp * (t - t[0])[:, None] * k[None, :]
        A = np.concatenate([np.ones((t.size, 1)), np.cos(ph), np.sin(ph)], axis=1)
        res = rec - A @ np.linalg.lstsq(A, rec, rcond=None)[0]
        noise = float(np.std(res) * np.sqrt(2.0 / t.size))
        tol = (tolerances or {}).get(n, TOLERANCE)
        chk = judge_lines(n, td, model.amplitudes(n, harmonics)[:, 0], noise, tol=tol)
        out["quantities"][n] = {**chk.summary(), "tolerance": tol}
        statuses.append(chk.status)
    out["status"] = ("fail" if "fail" in statuses else
                     "pass" if "pass" in statuses else "unresolved")
    return out
