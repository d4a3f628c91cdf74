"""Error of eq. 2.10's standing load on discrete support against the moving periodic model.

The linear-assumption map's discrete axis (issue 18, item 3): per quantity and speed, the sigma
of the continuous (roughness) part of

* the standing model (:func:`frequency.model.solve`, discrete support) with the wheel over a
  sleeper (``track.discrete.wheel_offset = 0``) and mid-span (d/2);
* the standing PSD averaged over the wheel positions in the bay, sum_m |u_m(f)|^2 S_r(f) with
  the sideband responses u_m of :mod:`frequency.moving_periodic` at a vanishing speed (0.02 m/s;
  by Parseval the period average at v -> 0 is the average over positions) and the roughness and
  its coherence at the speed of the case;

against the moving periodic model at that speed (:func:`frequency.moving_periodic.continuous`).
All sigmas over the roughness band of the standing model, by the adaptive rule of
:mod:`frequency.quadrature`. Lines (the static loads moving over the sleepers) are not part of
these sigmas. Compute here, plot in :func:`validation.plots.standing_error`.
"""
from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from frequency import model as _model
from frequency import moving_periodic as mp
from frequency import quadrature as _quad
from frequency.coupling import band_variances

__all__ = ["standing_error", "QUANTITIES", "SLOW_SPEED"]

#: quantities compared [-]
QUANTITIES = ("Q", "v1", "M1", "Q1", "v2", "Q2", "a2")
#: speed standing in for v -> 0 in the bay average [m/s]
SLOW_SPEED = 0.02


def _sigma(sy: Any, sc: Any, names: tuple[str, ...], nharm: int, table: Any,
           coherence: float | None, rough_speed: float | None) -> dict[str, np.ndarray]:
    c = sc.speed_ms
    band = _quad.roughness_band(sc.roughness, c, *_model.frequency_range(sc))
    p = sy.positions.size

    def evaluate(f: np.ndarray) -> np.ndarray:
        u = mp.sideband_transfers(sy, f, nharm, names, None, table=table,
                                  coherence_speed=coherence)
        ps = mp.period_averaged_psd(sy, sc.roughness, f, u, nharm, roughness_speed=rough_speed)
        return np.concatenate([ps[o] for o in names], axis=1)

    integ = band_variances(evaluate, band, len(names) * p, rtol=1e-3, max_points=20000)
    var = integ.value.reshape(len(names), p)
    return {o: np.sqrt(var[k]) for k, o in enumerate(names)}


def standing_error(scenario: Any, speeds: Sequence[float],
                   names: tuple[str, ...] = QUANTITIES, nharm: int = 2,
                   nharm_bay: int = 8) -> dict[str, Any]:
    """Sigmas of the standing variants and of the moving model, and their relative errors.

    Parameters
    ----------
    scenario : Scenario
        Scenario (its discrete support data are used).
    speeds : sequence of float
        Speeds [m/s].
    names : tuple of str
        Quantities.
    nharm, nharm_bay : int
        Truncations of the moving model and of the bay average (the standing response over the
        bay has kinks at the sleepers for the interpolated quantities: more terms).

    Returns
    -------
    dict
        ``speeds`` and per speed (str) per quantity: ``moving``, ``sleeper``, ``midspan``,
        ``bay_average`` (leading wheel, [unit]) and ``error_<variant>`` = variant/moving - 1.
    """
    import dataclasses

    out: dict[str, Any] = {"speeds": [float(v) for v in speeds], "cases": {}}
    for v in speeds:
        sc = _with(scenario, speed=float(v))
        d = sc.track.sleeper.spacing
        sy = mp.moving_system(sc, float(v))
        om_top = 2 * np.pi * sc.frequency.max_hz + max(nharm, nharm_bay) * sy.passing
        table = mp.TransferTable(sy.track, om_top + mp.wavenumber_nodes(
            sy, om_top, max(nharm, nharm_bay))[2] * float(v))
        moving = _sigma(sy, sc, names, nharm, table, None, None)
        slow = dataclasses.replace(sy, speed=SLOW_SPEED)
        bay = _sigma(slow, sc, names, nharm_bay, table, float(v), float(v))
        st = {}
        for tag, off in (("sleeper", 0.0), ("midspan", 0.5 * d)):
            res = _model.solve(_with(sc, offset=off))
            st[tag] = {n: res.quantities[n].sigma for n in names}
        case: dict[str, Any] = {}
        for n in names:
            m = float(moving[n][0])
            e = {"moving": m, "sleeper": float(st["sleeper"][n][0]),
                 "midspan": float(st["midspan"][n][0]), "bay_average": float(bay[n][0])}
            for k in ("sleeper", "midspan", "bay_average"):
                e[f"error_{k}"] = e[k] / m - 1.0
            case[n] = e
        out["cases"][f"{float(v):g}"] = case
    return out


def _with(scenario: Any, speed: float | None = None, offset: float | None = None) -> Any:
    """The scenario on discrete support with another speed or wheel offset."""
    track = scenario.track.model_copy(update={"support": "discrete"})
    if offset is not None:
        track = track.model_copy(update={
            "discrete": track.discrete.model_copy(update={"wheel_offset": float(offset)})})
    upd: dict[str, Any] = {"track": track}
    if speed is not None:
        upd["speed"], upd["speed_kmh"] = float(speed), None
    return scenario.model_copy(update=upd)
