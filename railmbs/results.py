"""Result of one time-domain passage: time series, PSDs, sigmas and files.

Names and units are those of ``frequency/`` (``docs/conventions.md``): under each wheel (a record
moving with the wheel) Q contact force [N], v1 rail deflection [m], Q1 railpad force per rail seat
[N], v2 sleeper (foundation) deflection at the rail seat [m], Q2 force into the ground per sleeper
[N], a2 sleeper acceleration at the rail seat [m/s^2] (for a discrete support interpolated
linearly between the two sleepers around the wheel; for the continuous one evaluated at the
contact point, see :mod:`railmbs.simulate`), M1 rail bending moment [N m] (sagging positive), z
wheel displacement [m], r roughness plus defects [m]; at the recorded fixed sleepers Q1, Q2, v2 and
the sleeper acceleration a2 [m/s^2] at the rail seat. Forces are positive in compression,
displacements positive downward, and include the static parts (the static state is the start of the
passage); sigmas are standard deviations over the evaluation window (dynamic parts), PSDs one-sided
per Hz (Welch, Hann window).

Files written by :meth:`TimeResult.save`: ``passage.nc`` (xarray/netCDF4), ``wheels.csv``,
``sleepers.csv``, ``summary.json`` and the PNG figures of :mod:`railmbs.plotting`; names, units
and the wheel naming are those of :mod:`frequency.quantities` (``wheel`` coordinate 1..p as in the
frequency-domain ``results.nc``, CSV columns ``Q_w1 [N]`` and ``Q1_s1 [N]``), every file has the
``schema_version`` of :mod:`frequency.outputs`. :meth:`TimeResult.save_npz` /
:meth:`TimeResult.load_npz` keep the small record the validation ensembles store per passage.
"""
from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from frequency import outputs
from frequency.quantities import (
    description,
    sleeper_column,
    unit,
    wheel_column,
    wheel_coordinate,
)

if TYPE_CHECKING:
    import xarray as xr

__all__ = ["TimeResult", "evaluation_window", "passing_lines"]


def evaluation_window(t: np.ndarray, t_eval: float) -> np.ndarray:
    """Boolean mask of the evaluation window ``t >= t_eval`` of a uniformly sampled record.

    A sample within 1e-9 time steps of ``t_eval`` belongs to the window (rounding of
    ``t_eval`` = settle length / speed against the grid ``k h``).
    """
    dt = float(t[1] - t[0]) if t.size > 1 else 1.0
    return t >= t_eval - 1e-9 * dt


@dataclass
class TimeResult:
    """One time-domain passage: the outputs of :func:`railmbs.simulate.simulate`.

    The same type is the record of a passage in a validation ensemble
    (:func:`validation.records.from_time_result` keeps the compared under-wheel records and sets
    ``index`` and ``seed``; :meth:`save_npz` / :meth:`load_npz`).

    Attributes
    ----------
    t : ndarray, shape (nt,)
        Time [s], uniform step.
    t_eval : float
        Start of the evaluation window [s] (it ends at t[-1]).
    wheel : dict of ndarray, shape (nt, p)
        Under-wheel records ``Q, v1, Q1, v2, Q2, M1, a2, z`` and roughness ``r``
        (:data:`frequency.quantities.QUANTITIES`), static part included.
    speed : float
        Train speed [m/s] (required; finite, >= 0).
    wheel_positions : ndarray, shape (p,)
        a_i behind the leading wheel [m].
    static_loads : ndarray, shape (p,)
        Static wheel loads [N].
    sleeper : dict of ndarray, shape (nt, n_rec)
        ``Q1, Q2, v2, a2`` at the recorded sleepers (empty in an ensemble record).
    wheel_x : ndarray, shape (nt, p), optional
        Track coordinate of each wheel [m].
    sleeper_x : ndarray, shape (n_rec,)
        Track coordinate of each recorded sleeper [m].
    k_lin : ndarray, shape (p,), optional
        Linearised contact stiffness [N/m].
    info : dict
        DOF, steps, wall times, solver statistics, resolved settings.
    profile_s, profile_z : ndarray, optional
        Rail profile coordinate [m] and roughness plus defects [m].
    x_lead0 : float
        Start position of the leading wheel [m].
    scenario_name : str
        Name of the scenario.
    scenario : Scenario, optional
        The resolved scenario (provenance of ``summary.json``; not kept in ensemble records).
    index : int
        Passage number in an ensemble [-].
    seed : int, optional
        Roughness seed of the passage [-].
    """

    t: np.ndarray
    t_eval: float
    wheel: dict[str, np.ndarray]
    speed: float
    wheel_positions: np.ndarray
    static_loads: np.ndarray
    sleeper: dict[str, np.ndarray] = field(default_factory=dict)
    wheel_x: np.ndarray | None = None
    sleeper_x: np.ndarray = field(default_factory=lambda: np.zeros(0))
    k_lin: np.ndarray | None = None
    info: dict[str, Any] = field(default_factory=dict)
    profile_s: np.ndarray | None = None
    profile_z: np.ndarray | None = None
    x_lead0: float = 0.0
    scenario_name: str = ""
    scenario: Any = field(default=None, repr=False, compare=False)
    index: int = 0
    seed: int | None = None

    def __post_init__(self) -> None:
        if isinstance(self.speed, bool) or not isinstance(self.speed, (int, float, np.floating)):
            raise TypeError(f"TimeResult speed = {self.speed!r}: a number [m/s] is required")
        if not math.isfinite(self.speed) or self.speed < 0:
            raise ValueError(f"TimeResult speed = {self.speed!r} m/s: must be finite and >= 0")
        self.speed = float(self.speed)

    @property
    def dt(self) -> float:
        """Sampling step [s]."""
        return float(self.t[1] - self.t[0])

    @property
    def window(self) -> np.ndarray:
        """Boolean mask of the evaluation window (:func:`evaluation_window`)."""
        return evaluation_window(self.t, self.t_eval)

    @property
    def duration(self) -> float:
        """Length of the evaluation window [s]."""
        return float(np.count_nonzero(self.window) * self.dt)

    @property
    def n_wheels(self) -> int:
        """Number of wheels p."""
        return int(np.asarray(self.wheel_positions).size)

    def _table(self, where: str) -> dict[str, np.ndarray]:
        if where not in ("wheel", "sleeper"):
            raise ValueError(f"where = {where!r}: 'wheel' or 'sleeper'")
        return self.wheel if where == "wheel" else self.sleeper

    def dynamic(self, name: str, where: str = "wheel") -> np.ndarray:
        """Window record of ``name`` with its window mean removed, shape (nw, p)."""
        a = self._table(where)[name][self.window]
        return a - a.mean(axis=0)

    def sigma(self, name: str, where: str = "wheel") -> np.ndarray:
        """Standard deviation over the evaluation window, per wheel (or sleeper) [unit]."""
        return self._table(where)[name][self.window].std(axis=0)

    def psd(self, name: str, where: str = "wheel", nperseg: int | None = None
            ) -> tuple[np.ndarray, np.ndarray]:
        """One-sided Welch PSD per Hz over the evaluation window.

        Returns
        -------
        f_hz : ndarray
        S : ndarray, shape (nf, p) [unit^2/Hz]
        """
        from scipy.signal import welch

        a = self._table(where)[name][self.window]
        n = a.shape[0]
        if nperseg is None:
            nperseg = min(n, max(256, int(2 ** np.floor(np.log2(max(n // 4, 2))))))
        f, S = welch(a, fs=1.0 / self.dt, nperseg=nperseg, axis=0, detrend="constant")
        return f, S

    def contact_statistics(self) -> dict[str, list[float]]:
        """Contact-loss time fraction, min and max force per wheel over the evaluation window."""
        Q = self.wheel["Q"][self.window]
        return {
            "loss_fraction": (Q <= 0.0).mean(axis=0).tolist(),
            "Q_min": Q.min(axis=0).tolist(),
            "Q_max": Q.max(axis=0).tolist(),
            "Q_mean": Q.mean(axis=0).tolist(),
        }

    # ------------------------------------------------------------------------------ files
    def summary(self) -> dict[str, Any]:
        """The content of ``summary.json``: provenance, window, loads, sigmas with units.

        ``sigma`` has the layout of the frequency-domain ``summary.json`` (per quantity
        ``unit``, ``description``, ``per_wheel`` in wheel order 1..p); ``sigma_sleeper`` the
        same with ``per_sleeper``.
        """
        sig = {k: {"unit": unit(k), "description": description(k),
                   "per_wheel": self.sigma(k).tolist()} for k in self.wheel}
        sig_s = {k: {"unit": unit(k), "description": description(k),
                     "per_sleeper": self.sigma(k, "sleeper").tolist()} for k in self.sleeper}
        return {
            **outputs.provenance(self.scenario),
            "scenario": self.scenario_name,
            "speed_m_per_s": self.speed,
            "evaluation_window_s": [float(self.t_eval), float(self.t[-1])],
            "wheel": wheel_coordinate(self.n_wheels),
            "static_loads_N": np.asarray(self.static_loads).tolist(),
            "k_lin_N_per_m": None if self.k_lin is None else np.asarray(self.k_lin).tolist(),
            "wheel_positions_m": np.asarray(self.wheel_positions).tolist(),
            "recorded_sleeper_x_m": np.asarray(self.sleeper_x).tolist(),
            "sigma": sig,
            "sigma_sleeper": sig_s,
            "contact": self.contact_statistics(),
            "run": self.info,
        }

    def to_xarray(self) -> xr.Dataset:
        """An ``xarray.Dataset`` with coordinates time, wheel (1..p) and sleeper (1..n).

        Under-wheel records are named as in :data:`frequency.quantities.QUANTITIES` (``Q``),
        records at the fixed sleepers ``sleeper_Q1``; ``sigma_<q>`` (wheel) are the standard
        deviations over the evaluation window, aligned with the frequency-domain ``results.nc``.
        """
        import xarray as xr

        n_s = int(np.asarray(self.sleeper_x).size)
        ds = xr.Dataset(coords={
            "time": ("time", self.t, {"units": "s"}),
            "wheel": ("wheel", wheel_coordinate(self.n_wheels),
                      {"long_name": "wheel number, 1 leading"}),
            "sleeper": ("sleeper", np.arange(1, n_s + 1),
                        {"long_name": "recorded sleeper number"})})
        for k, a in self.wheel.items():
            ds[k] = (("time", "wheel"), a, {"units": unit(k), "long_name": description(k),
                                            "where": "under each wheel"})
        for k in self.wheel:
            ds[f"sigma_{k}"] = (("wheel",), self.sigma(k),
                                {"units": unit(k), "long_name": f"standard deviation of {k} "
                                 "over the evaluation window"})
        for k, a in self.sleeper.items():
            ds[f"sleeper_{k}"] = (("time", "sleeper"), a,
                                  {"units": unit(k), "where": "at a fixed sleeper"})
        if self.wheel_x is not None:
            ds["wheel_x"] = (("time", "wheel"), self.wheel_x, {"units": "m"})
        ds["sleeper_x"] = (("sleeper",), np.asarray(self.sleeper_x), {"units": "m"})
        ds["wheel_position"] = (("wheel",), np.asarray(self.wheel_positions),
                                {"units": "m", "long_name": "distance behind leading wheel"})
        ds["static_load"] = (("wheel",), np.asarray(self.static_loads), {"units": "N"})
        ds.attrs.update({"t_eval": float(self.t_eval), "scenario": self.scenario_name,
                         "speed_m_per_s": self.speed,
                         "conventions": "displacements down, forces compression, roughness up",
                         "schema_version": outputs.SCHEMA_VERSION,
                         "code_version": outputs.code_version()})
        return ds

    def wheel_columns(self) -> dict[str, np.ndarray]:
        """Columns of ``wheels.csv``: ``t [s]`` and each record under each wheel (``Q_w1 [N]``)."""
        cols = {"t [s]": self.t}
        for k, a in self.wheel.items():
            for j in range(a.shape[1]):
                cols[wheel_column(k, j + 1)] = a[:, j]
        return cols

    def sleeper_columns(self) -> dict[str, np.ndarray]:
        """Columns of ``sleepers.csv``: ``t [s]`` and every record at every recorded sleeper."""
        cols = {"t [s]": self.t}
        for k, a in self.sleeper.items():
            for j in range(a.shape[1]):
                cols[sleeper_column(k, j + 1)] = a[:, j]
        return cols

    def save(self, outdir: str | Path, figures: bool = True) -> list[Path]:
        """Write netCDF, CSV, ``summary.json`` and figures to ``outdir``; return the paths."""
        out = Path(outdir)
        out.mkdir(parents=True, exist_ok=True)
        paths = [out / "passage.nc"]
        self.to_xarray().to_netcdf(paths[0], engine="netcdf4")
        paths.append(outputs.write_csv(out / "wheels.csv", self.wheel_columns()))
        paths.append(outputs.write_csv(out / "sleepers.csv", self.sleeper_columns()))
        if figures:
            from railmbs.plotting import save_figures

            paths += save_figures(self, out)
        summary = self.summary()
        summary["files"] = outputs.describe_files(paths + [out / "summary.json"])
        paths.append(outputs.write_json(out / "summary.json", summary))
        return paths

    def save_npz(self, path: str | Path) -> Path:
        """Write the under-wheel records to ``path`` (npz) atomically (temporary file renamed).

        A run killed while writing leaves no partial file under the final name, so resumption
        can trust every file it finds. Sleeper records, positions and the profile are not kept.
        """
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_name(f".{path.stem}.{os.getpid()}.tmp.npz")
        arrays: dict[str, Any] = {f"wheel_{k}": v for k, v in self.wheel.items()}
        meta = {"schema_version": outputs.SCHEMA_VERSION, "index": self.index,
                "seed": None if self.seed is None else str(self.seed), "t_eval": self.t_eval,
                "speed": self.speed, "scenario_name": self.scenario_name, "info": self.info}
        np.savez(tmp, t=self.t, wheel_positions=self.wheel_positions,
                 static_loads=self.static_loads, meta=np.array(outputs.dumps(meta, None)),
                 **arrays)
        with open(tmp, "rb") as fh:
            os.fsync(fh.fileno())
        os.replace(tmp, path)
        return path

    @classmethod
    def load_npz(cls, path: str | Path) -> TimeResult:
        """Read a record written by :meth:`save_npz`."""
        with np.load(path, allow_pickle=False) as z:
            meta = json.loads(str(z["meta"]))
            wheel = {k[6:]: z[k] for k in z.files
                     if k.startswith("wheel_") and k != "wheel_positions"}
            seed = meta.get("seed")
            return cls(t=z["t"], t_eval=float(meta["t_eval"]), wheel=wheel,
                       speed=float(meta["speed"]), wheel_positions=z["wheel_positions"],
                       static_loads=z["static_loads"], info=meta.get("info", {}),
                       scenario_name=meta.get("scenario_name", ""), index=int(meta["index"]),
                       seed=None if seed is None else int(seed))


def passing_lines(t: np.ndarray, y: np.ndarray, frequency: float, n_harmonics: int,
                  n_periods: int | None = None) -> np.ndarray:
    """Amplitudes of the harmonics of a passing frequency in a record, fitted jointly [unit of y].

    Least-squares fit of ``c + sum_k (a_k cos(2 pi k f t) + b_k sin(2 pi k f t))``, k = 1..K,
    to the record over the last whole number of periods 1/f (all harmonics and the constant in
    one fit, so that no line leaks into another; ``docs/time_domain.md``), as used for the
    sleeper-passing lines k v/d of a smooth-rail passage.

    Parameters
    ----------
    t : ndarray, shape (n,)
        Time [s], equally spaced.
    y : ndarray, shape (n,) or (n, m)
        Record(s).
    frequency : float
        Fundamental f [Hz], e.g. the sleeper-passing frequency v/d.
    n_harmonics : int
        Number of harmonics K [-].
    n_periods : int, optional
        Periods to fit (the last ones of the record); default: all whole periods.

    Returns
    -------
    ndarray, shape (K,) or (K, m)
        Amplitude sqrt(a_k^2 + b_k^2) of each harmonic k = 1..K.
    """
    t = np.asarray(t, dtype=float)
    y = np.asarray(y, dtype=float)
    dt = float(t[1] - t[0])
    per = 1.0 / frequency
    n_all = int(np.floor((t[-1] - t[0]) / per + 1e-9))
    n_p = n_all if n_periods is None else int(n_periods)
    if n_p < 1 or n_p > n_all:
        raise ValueError(f"record of {t[-1] - t[0]:g} s holds {n_all} periods of {per:g} s, "
                         f"{n_p} requested")
    n_s = int(round(n_p * per / dt))
    tt, yy = t[-n_s:], y[-n_s:]
    k = np.arange(1, n_harmonics + 1)
    ph = 2.0 * np.pi * frequency * (tt - tt[0])[:, None] * k[None, :]
    A = np.concatenate([np.ones((tt.size, 1)), np.cos(ph), np.sin(ph)], axis=1)
    coef, *_ = np.linalg.lstsq(A, yy, rcond=None)
    a, b = coef[1:1 + n_harmonics], coef[1 + n_harmonics:]
    return np.hypot(a, b)
