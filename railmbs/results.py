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
``sleepers.csv``, ``summary.json`` and the PNG figures of :mod:`railmbs.plotting`.
"""
from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    import xarray as xr

__all__ = ["TimeResult", "UNITS", "passing_lines"]

UNITS = {"Q": "N", "Q1": "N", "Q2": "N", "v1": "m", "v2": "m", "z": "m", "r": "m",
         "a2": "m/s^2", "M1": "N m"}


@dataclass
class TimeResult:
    """Outputs of :func:`railmbs.simulate.simulate`.

    Attributes
    ----------
    t : ndarray, shape (nt,)
        Time [s].
    t_eval : float
        Start of the evaluation window [s] (it ends at t[-1]).
    wheel : dict of ndarray, shape (nt, p)
        ``Q, v1, Q1, v2, Q2, M1, a2, z, r`` under each wheel.
    sleeper : dict of ndarray, shape (nt, n_rec)
        ``Q1, Q2, v2, a2`` at the recorded sleepers.
    wheel_positions : ndarray, shape (p,)
        a_i behind the leading wheel [m].
    wheel_x : ndarray, shape (nt, p)
        Track coordinate of each wheel [m].
    sleeper_x : ndarray, shape (n_rec,)
        Track coordinate of each recorded sleeper [m].
    static_loads, k_lin : ndarray, shape (p,)
        [N], [N/m].
    info : dict
        DOF, steps, wall times, solver statistics, resolved settings.
    """

    t: np.ndarray
    t_eval: float
    wheel: dict
    sleeper: dict
    wheel_positions: np.ndarray
    wheel_x: np.ndarray
    sleeper_x: np.ndarray
    static_loads: np.ndarray
    k_lin: np.ndarray
    info: dict = field(default_factory=dict)
    profile_s: np.ndarray | None = None
    profile_z: np.ndarray | None = None
    x_lead0: float = 0.0
    scenario_name: str = ""

    @property
    def window(self) -> np.ndarray:
        """Boolean mask of the evaluation window."""
        return self.t >= self.t_eval - 1e-12

    @property
    def dt(self) -> float:
        """Sampling step [s]."""
        return float(self.t[1] - self.t[0])

    def sigma(self, name: str, where: str = "wheel") -> np.ndarray:
        """Standard deviation over the evaluation window, per wheel (or sleeper)."""
        a = (self.wheel if where == "wheel" else self.sleeper)[name][self.window]
        return a.std(axis=0)

    def psd(self, name: str, where: str = "wheel", nperseg: int | None = None
            ) -> tuple[np.ndarray, np.ndarray]:
        """One-sided Welch PSD per Hz over the evaluation window.

        Returns
        -------
        f_hz : ndarray
        S : ndarray, shape (nf, p) [unit^2/Hz]
        """
        from scipy.signal import welch

        a = (self.wheel if where == "wheel" else self.sleeper)[name][self.window]
        n = a.shape[0]
        if nperseg is None:
            nperseg = min(n, max(256, int(2 ** np.floor(np.log2(max(n // 4, 2))))))
        f, S = welch(a, fs=1.0 / self.dt, nperseg=nperseg, axis=0, detrend="constant")
        return f, S

    def contact_statistics(self) -> dict:
        """Contact-loss time fraction, min and max force per wheel over the evaluation window."""
        Q = self.wheel["Q"][self.window]
        return {
            "loss_fraction": (Q <= 0.0).mean(axis=0).tolist(),
            "Q_min": Q.min(axis=0).tolist(),
            "Q_max": Q.max(axis=0).tolist(),
            "Q_mean": Q.mean(axis=0).tolist(),
        }

    def summary(self) -> dict:
        """The content of ``summary.json``."""
        sig = {f"sigma_{k}": self.sigma(k).tolist() for k in self.wheel}
        sig_s = {f"sigma_sleeper_{k}": self.sigma(k, "sleeper").tolist() for k in self.sleeper}
        return {
            "scenario": self.scenario_name,
            "units": UNITS,
            "evaluation_window_s": [float(self.t_eval), float(self.t[-1])],
            "static_loads_N": self.static_loads.tolist(),
            "k_lin_N_per_m": self.k_lin.tolist(),
            "wheel_positions_m": self.wheel_positions.tolist(),
            "recorded_sleeper_x_m": self.sleeper_x.tolist(),
            **sig, **sig_s,
            "contact": self.contact_statistics(),
            "run": self.info,
        }

    def to_xarray(self) -> xr.Dataset:
        """An ``xarray.Dataset`` with coordinates time, wheel and sleeper."""
        import xarray as xr

        p = self.wheel_positions.size
        ds = xr.Dataset(coords={"time": ("time", self.t, {"units": "s"}),
                                "wheel": ("wheel", np.arange(1, p + 1)),
                                "sleeper": ("sleeper", np.arange(1, self.sleeper_x.size + 1))})
        for k, a in self.wheel.items():
            ds[k] = (("time", "wheel"), a, {"units": UNITS[k], "where": "under each wheel"})
        for k, a in self.sleeper.items():
            ds[f"sleeper_{k}"] = (("time", "sleeper"), a,
                                  {"units": UNITS[k], "where": "at a fixed sleeper"})
        ds["wheel_x"] = (("time", "wheel"), self.wheel_x, {"units": "m"})
        ds["sleeper_x"] = (("sleeper",), self.sleeper_x, {"units": "m"})
        ds["wheel_position"] = (("wheel",), self.wheel_positions, {"units": "m"})
        ds["static_load"] = (("wheel",), self.static_loads, {"units": "N"})
        ds.attrs.update({"t_eval": float(self.t_eval), "scenario": self.scenario_name,
                         "conventions": "displacements down, forces compression, roughness up"})
        return ds

    def save(self, outdir: str | Path, figures: bool = True) -> list[Path]:
        """Write netCDF, CSV, ``summary.json`` and figures to ``outdir``; return the paths."""
        out = Path(outdir)
        out.mkdir(parents=True, exist_ok=True)
        paths = []
        nc = out / "passage.nc"
        self.to_xarray().to_netcdf(nc, engine="netcdf4")
        paths.append(nc)
        for name, table in (("wheels.csv", self.wheel), ("sleepers.csv", self.sleeper)):
            f = out / name
            _write_csv(f, self.t, table)
            paths.append(f)
        f = out / "summary.json"
        f.write_text(json.dumps(self.summary(), indent=2, default=_jsonable))
        paths.append(f)
        if figures:
            from railmbs.plotting import save_figures

            paths += save_figures(self, out)
        return paths


def _write_csv(path: Path, t: np.ndarray, table: dict) -> None:
    """CSV with a time column and one column per quantity and wheel/sleeper (``Q_1``, ...)."""
    cols = ["t"] + [f"{k}_{j + 1}" for k, a in table.items() for j in range(a.shape[1])]
    data = np.column_stack([t] + list(table.values()))
    np.savetxt(path, data, delimiter=",", header=",".join(cols), comments="", fmt="%.9g")


def _jsonable(o: object) -> Any:
    """JSON fallback: numpy scalars and arrays as numbers and lists, anything else as text."""
    if isinstance(o, np.generic):
        return o.item()
    if isinstance(o, np.ndarray):
        return o.tolist()
    return str(o)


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
