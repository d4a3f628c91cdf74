"""Error of eq. 2.10's standing load on discrete support against the moving periodic model.

The linear-assumption map's discrete axis (issue 18, item 3): per quantity and speed, the sigma
of the continuous (roughness) part of

* the standing model (:func:`frequency.model.solve`, discrete support) with the wheel over a
  sleeper (``track.discrete.wheel_offset = 0``) and mid-span (d/2);
* the standing PSD averaged over the wheel positions in the bay, sum_m |u_m(f)|^2 S_r(f) with
  the sideband responses u_m of :mod:`frequency.moving_periodic` at a vanishing speed (0.02 m/s;
  by Parseval the period average at v -> 0 is the average over positions) and the roughness and
  its coherence at the speed of the case;

against the moving periodic model at that speed (period-averaged PSD of
:mod:`frequency.moving_periodic`, truncation N = ``nharm``). All sigmas over the roughness band of
the standing model, by the adaptive rule of :mod:`frequency.quadrature`. Lines (the static loads
moving over the sleepers) are not part of these sigmas. Errors are variant / moving - 1.

``railmbs validate`` runs this whenever its cases include a discrete-support one
(:func:`validation.pipeline.validate`), and with the linearity study on discrete support, at
:func:`study_speeds`: ``validation.standing_speeds``, by default the scenario's speed and, with
the linearity study, its ``validation.linearity_speeds`` (the speed axis of the
linear-assumption map). It is frequency-domain only.

Truncation: N = 1 for the moving model and for the bay average. Measured (one-axle UIC60, 20 and
40 m/s, every quantity and variant): the errors differ from those of N = 3 by <= 1.0e-4 (M1, a2;
Q, v1 < 2e-7); N = 2 gives <= 1.6e-5 at ~11x the cost. Cost (shared 2-core machine at load 8,
before the speed-up of :mod:`frequency.moving_periodic` of issue 18 item 4): 1 s per speed with
N = 1, 11 s with N = 2, almost all of it in the Hill operator of the sigma quadratures; the
standing solves take ~0.1 s.

Compute here, plot in :func:`validation.plots.standing_error`, report in
:mod:`validation.report`.
"""
from __future__ import annotations

import dataclasses
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from frequency import model as _model
from frequency import moving_periodic as mp
from frequency import quadrature as _quad
from frequency.coupling import band_variances
from frequency.quantities import unit

__all__ = ["StandingErrorStudy", "run_standing_error", "standing_error", "study_speeds",
           "QUANTITIES", "SLOW_SPEED", "VARIANTS"]

#: quantities compared [-]
QUANTITIES = ("Q", "v1", "M1", "Q1", "v2", "Q2", "a2")
#: speed standing in for v -> 0 in the bay average [m/s]
SLOW_SPEED = 0.02
#: standing-load variants compared with the moving model
VARIANTS = ("sleeper", "midspan", "bay_average")


@dataclass
class StandingErrorStudy:
    """Result of :func:`run_standing_error` (the ``standing_error`` entry of ``validation.json``).

    Attributes
    ----------
    speeds : list of float
        Speeds [m/s].
    quantities : list of str
        Quantities (names of :mod:`frequency.quantities`).
    units : dict
        Quantity -> SI unit of its sigmas.
    cases : dict
        Speed (``f"{v:g}"``) -> quantity -> ``moving``, ``sleeper``, ``midspan``,
        ``bay_average`` (sigma of the continuous part under the leading wheel [unit]) and
        ``error_<variant>`` = variant / moving - 1 [-].
    nharm, nharm_bay : int
        Truncations N of the moving model and of the bay average [-].
    band_hz : dict
        Speed -> sigma band [lo, hi] [Hz].
    wall_s : float
        Wall time of the study [s].
    """

    speeds: list[float]
    quantities: list[str]
    units: dict[str, str]
    cases: dict[str, dict[str, dict[str, float]]]
    nharm: int
    nharm_bay: int
    band_hz: dict[str, list[float]] = field(default_factory=dict)
    wall_s: float = 0.0

    def error(self, name: str, variant: str) -> np.ndarray:
        """Relative sigma error of ``variant`` for ``name`` over :attr:`speeds` [-]."""
        return np.array([self.cases[f"{v:g}"][name][f"error_{variant}"] for v in self.speeds])

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready mapping."""
        return {"speeds": self.speeds, "quantities": self.quantities, "units": self.units,
                "variants": list(VARIANTS), "cases": self.cases, "nharm": self.nharm,
                "nharm_bay": self.nharm_bay, "band_hz": self.band_hz, "wall_s": self.wall_s,
                "reference": "moving periodic model (frequency.moving_periodic), continuous "
                             "part, leading wheel; error = standing / moving - 1"}


def study_speeds(scenario: Any, linearity: bool = False) -> list[float]:
    """Speeds of the study in ``railmbs validate`` [m/s].

    ``validation.standing_speeds`` if set; else the scenario's speed, with the
    ``validation.linearity_speeds`` when the linearity study runs (``linearity``).
    """
    vs = scenario.validation
    if vs.standing_speeds is not None:
        return sorted({float(v) for v in vs.standing_speeds})
    extra = vs.linearity_speeds if linearity else []
    return sorted({float(scenario.speed_ms), *map(float, extra)})


def _sigma(sy: Any, sc: Any, names: tuple[str, ...], nharm: int, table: Any,
           coherence: float | None, rough_speed: float | None
           ) -> tuple[dict[str, np.ndarray], list[float]]:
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
    return {o: np.sqrt(var[k]) for k, o in enumerate(names)}, [band.lo_hz, band.hi_hz]


def run_standing_error(scenario: Any, speeds: Sequence[float],
                       names: tuple[str, ...] = QUANTITIES, nharm: int = 1,
                       nharm_bay: int = 1) -> StandingErrorStudy:
    """Sigmas of the standing variants and of the moving model, and their relative errors.

    Parameters
    ----------
    scenario : Scenario
        Scenario (its discrete support data are used whatever ``track.support``).
    speeds : sequence of float
        Speeds [m/s] (> 0).
    names : tuple of str
        Quantities.
    nharm, nharm_bay : int
        Truncations of the moving model and of the bay average (module docstring).

    Returns
    -------
    StandingErrorStudy
    """
    t0 = time.perf_counter()
    cases: dict[str, dict[str, dict[str, float]]] = {}
    bands: dict[str, list[float]] = {}
    for v in speeds:
        sc = _with(scenario, speed=float(v))
        d = sc.track.sleeper.spacing
        sy = mp.moving_system(sc, float(v))
        nmax = max(nharm, nharm_bay)
        om_top = 2 * np.pi * sc.frequency.max_hz + nmax * sy.passing
        table = mp.TransferTable(sy.track, om_top + mp.wavenumber_nodes(
            sy, om_top, nmax)[2] * float(v))
        moving, band = _sigma(sy, sc, names, nharm, table, None, None)
        slow = dataclasses.replace(sy, speed=SLOW_SPEED)
        bay, _ = _sigma(slow, sc, names, nharm_bay, table, float(v), float(v))
        st = {}
        for tag, off in (("sleeper", 0.0), ("midspan", 0.5 * d)):
            res = _model.solve(_with(sc, offset=off))
            st[tag] = {n: res.quantities[n].sigma for n in names}
        case: dict[str, dict[str, float]] = {}
        for n in names:
            m = float(moving[n][0])
            e = {"moving": m, "sleeper": float(st["sleeper"][n][0]),
                 "midspan": float(st["midspan"][n][0]), "bay_average": float(bay[n][0])}
            for k in VARIANTS:
                e[f"error_{k}"] = e[k] / m - 1.0
            case[n] = e
        cases[f"{float(v):g}"] = case
        bands[f"{float(v):g}"] = band
    return StandingErrorStudy(speeds=[float(v) for v in speeds], quantities=list(names),
                              units={n: unit(n) for n in names}, cases=cases, nharm=int(nharm),
                              nharm_bay=int(nharm_bay), band_hz=bands,
                              wall_s=time.perf_counter() - t0)


def standing_error(scenario: Any, speeds: Sequence[float],
                   names: tuple[str, ...] = QUANTITIES, nharm: int = 1,
                   nharm_bay: int = 1) -> dict[str, Any]:
    """:func:`run_standing_error` as its JSON-ready mapping (``speeds``, ``cases``, ...)."""
    return run_standing_error(scenario, speeds, names, nharm, nharm_bay).to_dict()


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
