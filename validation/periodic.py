"""Discrete-support reference: the moving periodic model on the records' grid (issue 18).

On the discrete support the time-domain wheel moves over the sleepers: the system is periodic in
time with period d/v, and the frequency-domain reference of a discrete-support case is the moving
periodic model of :mod:`frequency.moving_periodic` (Hill harmonic balance, linear contact), its
continuous (random) part and its lines kept apart. This module puts that model on the records'
FFT grid as the prediction kind :data:`KIND` of a :class:`PeriodicPrediction` (a
:class:`validation.prediction.FDPrediction` with one more kind), so that
:func:`validation.compare.deterministic` and :func:`validation.compare.statistical` compare it as
they compare the continuous-support predictions.

Time-domain side
----------------
* **Band** (:func:`low_pass`): the compared records are band-limited to the grid's band (the
  band taper of the continuous prediction, zero above ``f_top``), as the model's input, output
  and PSD are.
* **Whole bays** (:func:`whole_bay_records`): the evaluation window is shortened at its start to
  the largest whole number of bays, length k d/v (k integer, to half a time step when d/(v dt) is
  not an integer), so that window averages are period averages of the cyclostationary response.
* **End guard** (:func:`end_guard`, :func:`trim_end`): the band limit and the filter run on the
  whole records; the compared window then stops 2.5/B short of the record's end (B the band
  taper's width: 50 ms for a 500 Hz band), where the padding of either side rings back.
  The band limit is a cosine taper over the last tenth of the band (:meth:`band_limit`).
* **Random part** (:func:`deterministic_part`, :func:`random_part`): the deterministic
  (sleeper-passing) part is the periodic part of the ensemble mean of (record minus the same
  passage's roughness through the time-periodic filter) over the window: its mean and harmonics
  n v/d: the bay average over the window (every harmonic to the Nyquist frequency, so also the
  element-passing lines above the grid; least squares to the top of the grid when d/(v dt) is
  not an integer). It is removed from every passage before the random part's sigma, PSD and
  same-realisation comparison. (Removing the plain ensemble mean would take the factor (N - 1)/N
  out of the variance and correlate the passages, and its fitted lines hold a roughness residue
  sigma^2/N in 2 K bins of 1/T, 2.7 % rms difference in Q at N = 12; with the filtered roughness
  taken out first the residue is the models' same-realisation difference.) The lines themselves
  are compared as lines by :func:`validation.discrete.compare_lines` on the same difference.

Frequency-domain side
---------------------
* **Transfers**: u_X(f; m, k), the output at f per unit roughness at wheel k at f + m v/d
  (:func:`frequency.moving_periodic_filter.wheel_transfers`; with the coherence of eq. 2.12 they
  sum to :func:`frequency.moving_periodic.sideband_transfers`), with the wheels' exact phase over
  the sleepers: the time-domain plan puts a sleeper ``wheel_offset``
  behind the leading wheel at t = 0, as :func:`frequency.moving_periodic.moving_system` does), on
  a grid of ``grid`` frequencies and interpolated onto the FFT grid by cubic splines.
* **PSD and sigma** (:meth:`PeriodicPrediction.psd`, :meth:`PeriodicPrediction.sigma`): the
  period-averaged PSD sum_m |u_X(f; m)|^2 S_r(|f + m v/d|)
  (:func:`frequency.moving_periodic.period_averaged_psd`), integrated over the grid's band with the
  window weight by :func:`frequency.coupling.band_variances`.
* **Same realisation** (:meth:`PeriodicPrediction.predict`, the time-periodic filter): each
  wheel's roughness record x_k(t) padded as for the continuous prediction; for each sideband m the
  spectrum of x_k(t) exp(-i 2 pi m (v/d) t) is X_k(f + m v/d) on the FFT grid (exact for any v/d,
  commensurate with the grid or not; not band-limited: the output is), and
  Y_X(f) = sum_{m, k} u_X(f; m, k) X_k(f + m v/d) with the
  per-wheel transfers of :func:`frequency.moving_periodic_filter.wheel_transfers` (the
  time-domain passage fades every wheel's roughness in at the same time, so over the first a_k/v
  the wheels do not see delayed copies of one record: with the leading wheel's record alone the
  two-axle wagon's rms difference in Q was 88 %).
* **Expected filtered variance** (:meth:`PeriodicPrediction.line_variance`): a passage's profile
  is a sum of lines F_k of powers P_k (:func:`railmbs.plan.passage_profile_lines`) with random
  phases, so the expected window variance of its filtered response is
  sum_k P_k sum_m |u_X(v F_k - m v/d; m)|^2 w(|v F_k - m v/d|) (w the window's mean-removal
  weight; |u(-f; -m)| = |u(f; m)|). It is the control variate of :func:`control_variate_sigma`.

References
----------
.. [1] Richards, J. A. (1983). Analysis of Periodically Time-Varying Systems. Springer.
.. [2] Lavenberg, S. S. & Welch, P. D. (1981). A perspective on the use of control variables to
       increase the efficiency of Monte Carlo simulations. Management Science 27, 322-335.
"""
from __future__ import annotations

import dataclasses
import functools
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
import scipy.interpolate

from frequency import coupling as _coupling
from frequency import moving_periodic as mp
from frequency import moving_periodic_filter as mpf
from frequency import quadrature as _quad
from frequency import roughness as _rough
from validation import statistics as st
from validation.prediction import FDPrediction, band_taper, padded_record

if TYPE_CHECKING:
    from frequency.scenario import Scenario
    from validation.records import PassageRecord

__all__ = ["KIND", "PeriodicPrediction", "build_periodic", "whole_bay_records", "low_pass",
           "deterministic_part", "random_part", "control_variate_sigma", "GRID", "end_guard",
           "trim_end", "END_GUARD_WIDTHS"]

#: prediction kind of the moving periodic model
KIND = "periodic"
#: frequencies on which the sideband transfers are computed (interpolated onto the FFT grid) [-]
GRID = 400


@dataclass
class PeriodicPrediction(FDPrediction):
    """FDPrediction with the moving periodic model as the kind :data:`KIND`.

    Attributes (besides those of :class:`FDPrediction`)
    ----------------------------------------------------
    system : MovingSystem
        The vehicle on the periodic track (:func:`frequency.moving_periodic.moving_system`).
    nharm : int
        Truncation N of the sidebands (:func:`frequency.moving_periodic.converged_nharm`).
    f_grid : ndarray (nc,)
        Frequencies of the transfers [Hz].
    transfers : dict
        name -> u_X(f; m, k) on ``f_grid``, (nc, p, p, 2N+1) [unit/m]: output wheel, input wheel
        k, sideband m (:func:`frequency.moving_periodic_filter.wheel_transfers`).
    """

    system: Any = None
    nharm: int = 0
    f_grid: np.ndarray | None = None
    transfers: dict[str, np.ndarray] = field(default_factory=dict)
    _cache: dict[str, np.ndarray] = field(default_factory=dict, repr=False)
    _splines: dict[str, Any] = field(default_factory=dict, repr=False)

    @property
    def kinds(self) -> list[str]:
        """Available predictions: those of the base and :data:`KIND`."""
        return list(self.frf) + [KIND]

    @property
    def passing_hz(self) -> float:
        """Sleeper-passing frequency v/d [Hz]."""
        return float(self.system.speed / self.system.track.spacing)

    def wheel_sideband(self, name: str, f: np.ndarray) -> np.ndarray:
        """u_X(f; m, k) interpolated onto ``f`` (cubic spline, clamped to the grid) [unit/m].

        Shape (nf, p, p, 2N+1). Against linear interpolation on the 400 frequencies of
        :data:`GRID` the cubic spline takes the same-realisation rms difference of Q on the
        default discrete case from 0.94 % to that of a linear interpolation on 800 (0.46 %).
        """
        if name not in self._splines:
            self._splines[name] = scipy.interpolate.CubicSpline(
                np.asarray(self.f_grid), self.transfers[name], axis=0)
        fg = np.asarray(self.f_grid)
        return self._splines[name](np.clip(f, fg[0], fg[-1]))

    def sideband(self, name: str, f: np.ndarray) -> np.ndarray:
        """Coherent u_X(f; m) (eq. 2.12, :func:`frequency.moving_periodic_filter.coherent`).

        Shape (nf, p, 2N+1) [unit/m].
        """
        return mpf.coherent(self.system, f, self.wheel_sideband(name, f))

    def _psd_at(self, name: str, f: np.ndarray) -> np.ndarray:
        scenario: Any = self.scenario
        S = mp.period_averaged_psd(self.system, scenario.roughness, f,
                                   {name: self.sideband(name, f)}, self.nharm)[name]
        return S * (self.band_limit(f) ** 2)[:, None]

    def psd(self, kind: str, name: str) -> np.ndarray:
        """Period-averaged one-sided PSD on ``f_hz`` for :data:`KIND` [unit^2/Hz], (K, p).

        Times the square of :meth:`band_limit` (the band the comparison covers).
        """
        if kind != KIND:
            return super().psd(kind, name)
        if name not in self._cache:
            self._cache[name] = self._psd_at(name, self.f_hz)
        return self._cache[name]

    def sigma(self, kind: str, name: str,
              weight: Callable[[np.ndarray], np.ndarray] | None = None) -> np.ndarray:
        """Standard deviation of the continuous part with an optional band weight [unit].

        :data:`KIND`: the period-averaged PSD times the weight integrated over the grid's band
        (lowest to highest grid frequency: the sidebands reach beyond the roughness band) by
        :func:`frequency.coupling.band_variances`.
        """
        if kind != KIND:
            return super().sigma(kind, name, weight)
        p = self.wheel_positions.size

        def evaluate(f: np.ndarray) -> np.ndarray:
            S = self._psd_at(name, f)
            return S * weight(f)[:, None] if weight is not None else S

        lo, hi = float(self.f_hz[0]), float(self.f_hz[-1])
        res = _coupling.band_variances(evaluate, _quad.RoughnessBand(lo, hi, lo, hi), p,
                                       rtol=1e-4, max_points=40000)
        return np.sqrt(res.value)

    @functools.cached_property
    def _limit_taper(self) -> np.ndarray:
        """The taper of :meth:`band_limit` on ``f_hz`` [-] (computed once).

        Both sides are band-limited alike: a taper over the last tenth of the band in any case.
        """
        return band_taper(self.f_hz, self.roughness_psd, within=True)

    def band_limit(self, g: np.ndarray) -> np.ndarray:
        """Band limit at frequencies |g| [Hz]: a taper over the last tenth, zero above [-].

        Applied to the filter's output, to the PSD (squared) and to the time-domain records
        compared (:func:`low_pass`): the model covers the grid's band only, while a
        time-domain passage can respond above it (two-axle wagon at 40 m/s: a resonance at
        500-800 Hz, above ``frequency.max_hz`` = 500 Hz, driven through the sidebands, 13 % of
        sigma_Q). Both sides are limited alike, so the taper spans the last tenth of the band
        even where the roughness reaches past it (:func:`validation.prediction.band_taper`
        ``within``; a brickwall limit rings back from the record's end, :func:`end_guard`).
        Not applied to the filter's input at f + m v/d: the passage sees that roughness (the
        two-axle wagon's reaches 800 Hz at 40 m/s), and the PSD and :meth:`line_variance`
        count it; limiting it took the same-realisation rms difference of Q1 / a2 from
        0.72 / 0.80 % to 3.5 / 4.0 % (6 passages, default mesh, with the end guard).
        """
        taper = self._limit_taper
        return np.interp(np.abs(g), self.f_hz, taper, left=float(taper[0]), right=0.0)

    def predict(self, r: np.ndarray, kind: str, names: Sequence[str] | None = None
                ) -> dict[str, np.ndarray]:
        """Dynamic response to the roughness records r (nt, p) [m] (module docstring for KIND).

        :data:`KIND`: each wheel's own record through the per-wheel transfers. Returns
        name -> (nt, p) predicted dynamic part.
        """
        if kind != KIND:
            return super().predict(r, kind, names)
        r = np.asarray(r, dtype=float)
        nt, p = r.shape
        x = padded_record(r, self.n_fft)  # (n_fft, p)
        K = self.f_hz.size
        fk = np.arange(K + 1) / (self.n_fft * self.dt)
        t = self.dt * np.arange(self.n_fft)
        fs = self.passing_hz
        N = self.nharm
        names = list(names or self.transfers)
        u = {n: self.wheel_sideband(n, np.r_[self.f_hz[0], self.f_hz]) for n in names}
        Y = {n: np.zeros((K + 1, p), dtype=complex) for n in names}
        for i, m in enumerate(range(-N, N + 1)):
            # the input at f + m v/d unlimited (the passage sees it; as in the PSD and
            # line_variance); only the output is band-limited
            Xm = np.fft.fft(x * np.exp(-2j * np.pi * m * fs * t)[:, None], axis=0)[:K + 1]
            for n in names:
                Y[n] += np.einsum("fjk,fk->fj", u[n][:, :, :, i], Xm)
        lim = self.band_limit(fk)[:, None]
        return {n: np.fft.irfft(Y[n] * lim, self.n_fft, axis=0)[:nt] for n in names}

    def line_variance(self, name: str, lines: _rough.ProfileLines,
                      weight: Callable[[np.ndarray], np.ndarray] | None = None,
                      kind: str | None = None) -> np.ndarray:
        """Expected window variance of the filtered response to a profile of ``lines`` [unit^2].

        sum_k P_k sum_m |u_X(g_k - m v/d; m)|^2 w(|g_k - m v/d|) (module docstring), g_k the
        lines' temporal frequencies, outputs above the grid left out; (p,). Another ``kind``:
        :meth:`validation.prediction.FDPrediction.line_variance`.
        """
        if kind is not None and kind != KIND:
            return super().line_variance(name, lines, weight, kind)
        scenario: Any = self.scenario
        F = lines.F[1:]
        P = lines.powers(scenario.roughness)[1:]
        g = F * self.speed
        keep = P > 0
        g, P = g[keep], P[keep]
        fs = self.passing_hz
        N = self.nharm
        p = self.wheel_positions.size
        total = np.zeros(p)
        for m in range(-N, N + 1):
            f = g - m * fs
            fa = np.abs(f)
            inside = (fa <= self.f_hz[-1]) & (fa > 0)
            if not inside.any():
                continue
            fa_in, neg = fa[inside], f[inside] < 0
            u = self.sideband(name, fa_in)  # (n, p, nh)
            col = np.where(neg, -m + N, m + N)
            u2 = np.abs(u[np.arange(fa_in.size), :, col]) ** 2  # (n, p)
            w = weight(fa_in) if weight is not None else np.ones_like(fa_in)
            w = w * self.band_limit(fa_in) ** 2
            total += st.expected_line_variance(P[inside], u2, w)
        return total


def build_periodic(base: FDPrediction, scenario: Scenario, names: Sequence[str],
                   grid: int = GRID, nharm: int | None = None, tol: float = 1e-3
                   ) -> PeriodicPrediction:
    """The moving periodic model on the FFT grid of ``base`` (same dt, n_fft, f_hz).

    Parameters
    ----------
    base : FDPrediction
        Prediction of the discrete-support scenario
        (:func:`validation.prediction.build_prediction`).
    scenario : Scenario
        The scenario (discrete support data, linear contact stiffness).
    names : sequence of str
        Quantities (of :data:`frequency.moving_periodic.OUTPUTS`).
    grid : int
        Frequencies of the transfers (a third geometric, the rest linear) [-].
    nharm : int, optional
        Truncation N (default :func:`frequency.moving_periodic.converged_nharm` to ``tol`` at
        twelve frequencies of the grid's band).
    tol : float
        Truncation tolerance [-].

    The last four results are kept (same scenario, grid and settings: the same object).
    """
    key = (scenario.model_dump_json(), base.dt, base.n_fft, base.f_hz.size, tuple(names), grid,
           nharm, tol)
    if key in _BUILT:
        return _BUILT[key]
    sy = mp.moving_system(scenario, base.speed)
    f = base.f_hz
    if nharm is None:
        nharm, _ = mp.converged_nharm(sy, np.geomspace(max(f[0], 1.0), f[-1], 12), tol)
    m = min(grid, f.size)
    fc = np.unique(np.concatenate([np.geomspace(f[0], f[-1], m // 3),
                                   np.linspace(f[0], f[-1], m - m // 3)]))
    outs = tuple(n for n in names if n in mp.OUTPUTS)
    u = mpf.wheel_transfers(sy, fc, int(nharm), outs)
    fields = {fl.name: getattr(base, fl.name) for fl in dataclasses.fields(FDPrediction)}
    out = PeriodicPrediction(**fields, system=sy, nharm=int(nharm), f_grid=fc, transfers=u)
    if len(_BUILT) >= 4:
        _BUILT.pop(next(iter(_BUILT)))
    _BUILT[key] = out
    return out


#: the last few periodic predictions built, by scenario, grid and settings (a study reruns the
#: same scenario for several contact laws or roughness scales)
_BUILT: dict[tuple[Any, ...], PeriodicPrediction] = {}


def low_pass(records: Sequence[PassageRecord], names: Sequence[str],
             pred: PeriodicPrediction) -> list[PassageRecord]:
    """The records with the quantities ``names`` band-limited (``pred.band_limit``).

    Each whole record, less its value at t = 0, padded as the roughness is
    (:func:`validation.prediction.padded_record`: no jump or kink at the end), transformed,
    multiplied by the band limit and transformed back; the value at t = 0 added again.
    """
    n_fft = pred.n_fft
    f = np.fft.rfftfreq(n_fft, pred.dt)
    lim = pred.band_limit(f)
    lim[0] = 1.0
    out = []
    for r in records:
        wheel = dict(r.wheel)
        for n in names:
            a = np.asarray(wheel[n], dtype=float)
            x = padded_record(a, n_fft)
            y = np.fft.irfft(np.fft.rfft(x, axis=0) * lim[:, None], n_fft, axis=0)[:a.shape[0]]
            wheel[n] = y + a[0]
        out.append(dataclasses.replace(r, wheel=wheel))
    return out


#: the compared window ends this many 1/B before the record's end, B [Hz] the width of the band
#: taper (:func:`end_guard`)
END_GUARD_WIDTHS = 2.5


def end_guard(pred: PeriodicPrediction) -> float:
    """Length [s] cut from the end of the compared window: :data:`END_GUARD_WIDTHS` / B.

    The band limit (:meth:`PeriodicPrediction.band_limit`) is a zero-phase filter whose impulse
    response lasts a few 1/B, B [Hz] the width of its cosine taper (50 Hz for a 500 Hz band), so
    the record's end (the time-domain record padded by reflection, the roughness by
    :func:`validation.prediction.padded_record`: neither is the passage that did not happen)
    rings into the last 1/B of the window, on the two sides unequally. Measured (two-axle wagon,
    discrete, 40 m/s, linear contact, 6 passages, default mesh, rms difference of Q / M1):
    2.48 / 2.74 % with the window to the record's end (the last 50 ms alone 5.8 % on the
    leading wheel, 0.4 % before), 0.40 / 2.38 % at 1/B, 0.39 / 2.34 % at 2.5/B, and
    0.39-0.40 / 2.34-2.41 % for the window filtered on a record 0.02-0.2 s longer. The start
    of the window needs no guard: the passage settles before it.
    """
    taper = pred.band_limit(pred.f_hz)
    below = np.nonzero(taper < 1.0)[0]
    width = float(pred.f_hz[-1] - pred.f_hz[max(below[0] - 1, 0)]) if below.size else 0.0
    if width <= 0.0:
        raise ValueError("the band limit has no taper")
    return END_GUARD_WIDTHS / width


def trim_end(records: Sequence[PassageRecord], predicted: Sequence[dict[str, np.ndarray]],
             guard: float) -> tuple[list[PassageRecord], list[dict[str, np.ndarray]]]:
    """The records and their predictions without their last ``guard`` [s] (:func:`end_guard`).

    Applied after the band limit and the filter have run on the whole records.
    """
    rec0 = records[0]
    n = rec0.t.size - int(round(guard / rec0.dt))
    if n <= int(np.argmax(rec0.window)):
        raise ValueError(f"evaluation window of {np.count_nonzero(rec0.window) * rec0.dt:g} s is "
                         f"not longer than the end guard {guard:g} s")

    def cut(r: PassageRecord) -> PassageRecord:
        return dataclasses.replace(
            r, t=r.t[:n], wheel={k: v[:n] for k, v in r.wheel.items()},
            sleeper={k: v[:n] for k, v in r.sleeper.items()},
            wheel_x=None if r.wheel_x is None else r.wheel_x[:n])

    return ([cut(r) for r in records],
            [{k: np.asarray(v)[:n] for k, v in y.items()} for y in predicted])


def whole_bay_records(records: Sequence[PassageRecord], spacing: float
                      ) -> tuple[list[PassageRecord], dict[str, float]]:
    """The records with their windows shortened at the start to a whole number of bays.

    Returns the records and ``bays`` (k), ``samples_per_bay`` d/(v dt), ``window_s`` (the
    window's length, k d/v to half a time step) and ``dropped_s`` [s].
    """
    rec0 = records[0]
    per = spacing / (float(rec0.speed) * rec0.dt)
    idx = np.nonzero(rec0.window)[0]
    k = int(np.floor(idx.size / per + 1e-9))
    if k < 1:
        raise ValueError(f"evaluation window of {idx.size * rec0.dt:g} s is shorter than one bay "
                         f"d/v = {spacing / float(rec0.speed):g} s")
    n_keep = int(round(k * per))
    t_eval = float(rec0.t[idx[-n_keep]])
    out = [dataclasses.replace(r, t_eval=t_eval) for r in records]
    return out, {"bays": k, "samples_per_bay": per, "window_s": n_keep * rec0.dt,
                 "dropped_s": (idx.size - n_keep) * rec0.dt}


def _harmonic_basis(t: np.ndarray, f_pass: float, K: int) -> np.ndarray:
    ph = 2.0 * np.pi * f_pass * (t - t[0])[:, None] * np.arange(1, K + 1)[None, :]
    return np.concatenate([np.ones((t.size, 1)), np.cos(ph), np.sin(ph)], axis=1)


def deterministic_part(records: Sequence[PassageRecord], names: Sequence[str], f_pass: float,
                       f_top: float, predicted: Sequence[dict[str, np.ndarray]] | None = None
                       ) -> dict[str, np.ndarray]:
    """Periodic part of the ensemble-mean record over the window, per quantity (nw, p) [unit].

    Of the mean over the passages of the record minus ``predicted`` (per passage, name -> the
    response to its roughness through the time-periodic filter, whole records), if given: the
    roughness residue of the mean then shrinks from sigma^2/N to the same-realisation
    difference. When the window holds whole bays of a whole number of samples (d/(v dt)
    integer), the periodic part is the bay average repeated (every harmonic n ``f_pass`` up to
    the Nyquist frequency: the time domain's element-passing lines v/l_e and their harmonics
    above the grid are periodic with the bay too, as the rail nodes divide the bay); else the
    mean and the harmonics n = 1..floor(f_top / f_pass) fitted jointly.
    """
    w = records[0].window
    t = records[0].t[w]
    per = 1.0 / (f_pass * records[0].dt)
    P = int(round(per))
    fold = abs(per - P) < 1e-6 * per and t.size % P == 0
    A = None if fold else _harmonic_basis(t, f_pass, max(int(np.floor(f_top / f_pass)), 1))
    out = {}
    for n in names:
        if predicted is None:
            mean = np.mean([r.wheel[n][r.window] for r in records], axis=0)
        else:
            mean = np.mean([r.wheel[n][r.window] - y[n][r.window]
                            for r, y in zip(records, predicted)], axis=0)
        if A is None:  # whole bays of whole samples: the bay average holds every harmonic
            k = t.size // P
            out[n] = np.tile(mean.reshape(k, P, -1).mean(axis=0), (k, 1))
        else:
            out[n] = A @ np.linalg.lstsq(A, mean, rcond=None)[0]
    return out


def random_part(records: Sequence[PassageRecord], parts: dict[str, np.ndarray]
                ) -> list[PassageRecord]:
    """Records with ``parts`` (:func:`deterministic_part`) taken from their windows."""
    out = []
    for r in records:
        wheel = dict(r.wheel)
        for n, d in parts.items():
            a = np.array(wheel[n], dtype=float, copy=True)
            a[r.window] -= d
            wheel[n] = a
        out.append(dataclasses.replace(r, wheel=wheel))
    return out


#: moved to :mod:`validation.statistics` (one formula, one place); kept importable here
control_variate_sigma = st.control_variate_sigma
