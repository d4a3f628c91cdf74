"""Comparisons of an ensemble of passages with the frequency-domain prediction.

* :func:`deterministic`: same realisation, sample by sample. Each passage's roughness is filtered
  through the FRFs (:meth:`validation.prediction.FDPrediction.predict`) and compared with the
  simulated record over the evaluation window (both about their window mean): normalised rms
  difference ||y_td - y_fd|| / ||y_fd|| and the two sigmas. Sampling scatter cancels: what is
  left are model and numerical differences.
* :func:`statistical`: ensemble sigma with its confidence interval against the eq. 2.10 sigma over
  the same band (the window's mean removal weighs the PSD by 1 - |D_n(f)|^2), and the ensemble
  Welch PSD (one Hann window for all) against the expected Welch estimate of the eq. 2.10 PSD with
  its chi-square band; the fraction of bins inside the band.
* :func:`sleeper_passing`: on discrete support the parametric excitation at v/d and harmonics is
  the same in every passage (the wheels start at the same place relative to the sleepers), so the
  ensemble-mean record isolates it; its share of the variance and its PSD lines are reported.

Tolerances (:data:`validation.policy.TOLERANCES`, re-exported here) are stated per quantity with
the reason; the pass/fail policy is :mod:`validation.policy`.
"""
from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
import scipy.signal

from validation import statistics as st
from validation.policy import DISCRETE_SIGMA_TOL, TOLERANCES, Tolerance

if TYPE_CHECKING:
    from frequency.scenario import Scenario
    from validation.prediction import FDPrediction
    from validation.records import PassageRecord

__all__ = ["Tolerance", "TOLERANCES", "DISCRETE_SIGMA_TOL", "deterministic", "statistical",
           "sleeper_passing", "band_variances", "analysis_band", "notch_lines", "passing_lines",
           "discretisation_lines"]


def analysis_band(pred: FDPrediction, records: Sequence[PassageRecord], segment: int
                  ) -> tuple[float, float]:
    """PSD comparison band [Hz]: the roughness band at the train speed within the predicted one.

    Low end: the longest roughness wavelength's frequency and three Welch bins; high end:
    the shortest wavelength's frequency, at most 0.95 f_top.
    """
    rough = pred.roughness_psd
    nz = np.nonzero(rough > 0)[0]
    fs = 1.0 / records[0].dt
    f_lo = max(pred.f_hz[nz[0]], 3.0 * fs / segment)
    f_hi = min(pred.f_hz[nz[-1]], 0.95 * pred.f_hz[-1])
    return float(f_lo), float(f_hi)


def passing_lines(speed: float, length: float, f_top: float) -> list[float]:
    """Harmonics n v / length up to ``f_top`` [Hz] (sleeper or rail-node passing)."""
    f1 = speed / length
    return [k * f1 for k in range(1, int(f_top // f1) + 1)]


def discretisation_lines(scenario: Scenario, speed: float, element_length: float | None,
                         f_top: float) -> list[float]:
    """Passing lines of the time-domain model [Hz], with harmonics up to ``f_top``.

    Rail nodes at v/l_e and, on discrete support, sleepers at v/d.
    """
    lines = passing_lines(speed, element_length, f_top) if element_length else []
    if scenario.track.support == "discrete":
        lines = sorted(set(lines) | set(passing_lines(speed, scenario.track.sleeper.spacing,
                                                      f_top)))
    return lines


def _window_len(records: Sequence[PassageRecord]) -> int:
    n = {int(np.count_nonzero(r.window)) for r in records}
    if len(n) != 1:
        raise ValueError(f"passages have different evaluation windows ({sorted(n)} samples)")
    return n.pop()


def notch_lines(x: np.ndarray, dt: float, lines_hz: Sequence[float], width_hz: float) -> np.ndarray:
    """Remove narrow bands of +-``width_hz`` around ``lines_hz`` from records x (n, p) by FFT."""
    n = x.shape[0]
    X = np.fft.rfft(x, axis=0)
    f = np.fft.rfftfreq(n, dt)
    for fl in lines_hz:
        X[np.abs(f - fl) <= width_hz] = 0.0
    return np.fft.irfft(X, n, axis=0)


def deterministic(records: Sequence[PassageRecord], pred: FDPrediction, kind: str,
                  names: Sequence[str], lines_hz: Sequence[float] = (),
                  line_width_hz: float = 3.0,
                  predicted: Sequence[dict[str, np.ndarray]] | None = None
                  ) -> dict[str, dict[str, Any]]:
    """Same-realisation comparison of every passage with its filtered roughness.

    Parameters
    ----------
    records : list of PassageRecord
        Passages.
    pred : FDPrediction
        Frequency-domain prediction.
    kind : str
        ``standing`` or ``moving``.
    names : sequence of str
        Quantities.
    lines_hz : sequence of float
        Passing lines of the time-domain discretisation (v/d sleepers, v/l_e rail nodes) and
        harmonics [Hz]; a second rms difference is computed with +-``line_width_hz`` [Hz]
        around them removed from both records.
    line_width_hz : float
        Half width of the removed bands [Hz].
    predicted : sequence of dict, optional
        Each record's prediction, name -> (nt, p), when it was computed on a longer record than
        the one compared (:func:`validation.periodic.trim_end`); default ``pred.predict`` of
        the record's roughness.

    Returns
    -------
    dict
        name -> ``rms_difference`` (pooled over passages and wheels), ``rms_difference_no_lines``,
        ``per_passage`` (list), ``sigma_td``, ``sigma_fd`` (pooled rms over the windows, per
        wheel), ``example`` (time, td, fd of the first passage, leading wheel).
    """
    # per quantity: accumulated sums (floats, arrays per wheel) and the per-passage list
    out: dict[str, dict[str, Any]] = {
        n: {"num": 0.0, "den": 0.0, "per_passage": [], "ss_td": 0.0, "ss_fd": 0.0, "n": 0,
            "num_nl": 0.0, "den_nl": 0.0} for n in names}
    example: dict[str, dict[str, np.ndarray]] = {}
    for k, rec in enumerate(records):
        y = pred.predict(rec.wheel["r"], kind, names) if predicted is None else predicted[k]
        w = rec.window
        for n in names:
            td = rec.wheel[n][w]
            td = td - td.mean(axis=0)
            fd = y[n][w]
            fd = fd - fd.mean(axis=0)
            num = float(np.sum((td - fd) ** 2))
            den = float(np.sum(fd**2))
            o = out[n]
            o["num"] += num
            o["den"] += den
            o["ss_td"] = o["ss_td"] + np.sum(td**2, axis=0)
            o["ss_fd"] = o["ss_fd"] + np.sum(fd**2, axis=0)
            o["n"] += td.shape[0]
            o["per_passage"].append(np.sqrt(num / den) if den > 0 else np.nan)
            if len(lines_hz):
                tdn = notch_lines(td, rec.dt, lines_hz, line_width_hz)
                fdn = notch_lines(fd, rec.dt, lines_hz, line_width_hz)
                o["num_nl"] += float(np.sum((tdn - fdn) ** 2))
                o["den_nl"] += float(np.sum(fdn**2))
            if k == 0:
                example[n] = {"t": rec.t[w], "td": td[:, 0], "fd": fd[:, 0]}
    res = {}
    for n, o in out.items():
        nl = float(np.sqrt(o["num_nl"] / o["den_nl"])) if o["den_nl"] > 0 else None
        res[n] = {"rms_difference": float(np.sqrt(o["num"] / o["den"])),
                  "rms_difference_no_lines": nl,
                  "per_passage": [float(x) for x in o["per_passage"]],
                  "sigma_td": np.sqrt(o["ss_td"] / o["n"]).tolist(),
                  "sigma_fd": np.sqrt(o["ss_fd"] / o["n"]).tolist(),
                  "example": example.get(n)}
    return res


def band_variances(dyn: Sequence[np.ndarray], fs: float, nperseg: int,
                   band: tuple[float, float], window: str = "hann"
                   ) -> tuple[np.ndarray, np.ndarray]:
    """Variance of each record within ``band`` from its Welch PSD, sum S_k df over the bins.

    Parameters
    ----------
    dyn : sequence of ndarray (n, p)
        Records (equal length) [unit].
    fs : float
        Sampling frequency [Hz].
    nperseg : int
        Welch segment [samples] (50 % overlap, ``detrend="constant"``).
    band : (float, float)
        Band [Hz], bins with f_lo <= f <= f_hi.
    window : str
        Welch window.

    Returns
    -------
    (ndarray (N, p), ndarray (nb,))
        Band variances [unit^2] and the boolean bin mask (on the Welch grid).
    """
    f = np.fft.rfftfreq(nperseg, 1.0 / fs)  # the Welch grid (nfft = nperseg)
    sel = (f >= band[0]) & (f <= band[1])
    out = []
    for d in dyn:
        _, P = scipy.signal.welch(np.asarray(d, dtype=float), fs=fs, window=window,
                                  nperseg=nperseg, noverlap=nperseg // 2, detrend="constant",
                                  axis=0)
        out.append(P.reshape(P.shape[0], -1)[sel].sum(axis=0) * (f[1] - f[0]))
    return np.array(out), sel


def statistical(records: Sequence[PassageRecord], pred: FDPrediction, kind: str,
                names: Sequence[str], confidence: float = 0.95, segment: int | None = None,
                window: str = "hann", lines_hz: Sequence[float] = (),
                line_width_hz: float = 3.0, resolved: Sequence[str] | None = None) -> dict:
    """Ensemble sigma and Welch PSD against eq. 2.10 over the same band.

    Parameters
    ----------
    records : list of PassageRecord
        Passages (equal windows).
    pred : FDPrediction
        Frequency-domain prediction.
    kind : str
        ``standing`` or ``moving``.
    names : sequence of str
        Quantities.
    confidence : float
        Confidence level of intervals and bands [-].
    segment : int, optional
        Welch segment length [samples] (default: half the window, three segments at 50 %
        overlap).
    window : str
        Welch window (the same for all records).
    lines_hz : sequence of float
        Passing lines of the time-domain discretisation [Hz]: bins within +-``line_width_hz``
        of them are left out of the in-band fraction (and counted apart).
    line_width_hz : float
        Half width around each line [Hz].
    resolved : sequence of str, optional
        Quantities whose sigma is taken over the PSD band (:func:`band_variances` of each
        passage; FD: the expected Welch PSD summed over the same bins) instead of the whole
        window; default those with ``band = "resolved"`` in :data:`TOLERANCES`. Their
        whole-window values are kept under ``window``.

    Returns
    -------
    dict
        name -> per wheel ``sigma_td``, ``ci_low``, ``ci_high``, ``dof``, ``sigma_fd``
        (band-weighted), ``ratio``, ``in_ci``, ``measure`` (``window`` or ``band``); ``psd``
        (f, td, expected, low, high, in-band mask, fraction) for the leading wheel; and the
        common ``welch`` settings and ``band``.
    """
    n_win = _window_len(records)
    dt = records[0].dt
    fs = 1.0 / dt
    seg = segment or n_win // 2
    band = analysis_band(pred, records, seg)
    weight = lambda f: st.mean_removal_weight(f, n_win, dt)  # noqa: E731
    res: dict[str, Any] = {
        "band_hz": band,
        "welch": {"window": window, "nperseg": seg, "noverlap": seg // 2, "fs_hz": fs},
        "quantities": {}}
    if resolved is None:
        resolved = [n for n in names if n in TOLERANCES and TOLERANCES[n].band == "resolved"]
    for n in names:
        dyn = [r.dynamic(n) for r in records]
        var = np.array([d.var(axis=0) for d in dyn])  # (N, p)
        sfd = pred.sigma(kind, n, weight)
        per = [_sigma_entry(var[:, i], float(sfd[i]), dyn, i, fs, seg, window,
                            (0.0, float(pred.f_hz[-1])), n_win * dt, confidence, "window")
               for i in range(var.shape[1])]
        if n in resolved:
            vb, bins = band_variances(dyn, fs, seg, band, window)
            f_w = np.fft.rfftfreq(seg, dt)
            Sb = st.expected_welch(pred.f_hz, pred.psd(kind, n), f_w[bins], fs, seg, window)
            sfd_b = np.sqrt(Sb.sum(axis=0) * (f_w[1] - f_w[0]))
            for i, w_entry in enumerate(per):
                b = _sigma_entry(vb[:, i], float(sfd_b[i]), dyn, i, fs, seg, window,
                                 band, n_win * dt, confidence, "band")
                b["band_hz"] = band
                b["window"] = w_entry
                per[i] = b
        W = st.ensemble_welch([d[:, 0] for d in dyn], fs, seg, window)
        Se = st.expected_welch(pred.f_hz, pred.psd(kind, n)[:, 0], W.f_hz, fs, seg, window)
        lo, hi = st.chi2_band(Se, W.dof, confidence)
        sel = (W.f_hz >= band[0]) & (W.f_hz <= band[1])
        inside = (W.psd[:, 0] >= lo) & (W.psd[:, 0] <= hi)
        on_line = np.zeros(W.f_hz.size, dtype=bool)
        for fl in lines_hz:
            on_line |= np.abs(W.f_hz - fl) <= line_width_hz
        judged = sel & ~on_line
        res["quantities"][n] = {
            "per_wheel": per,
            "psd": {"f_hz": W.f_hz[sel], "td": W.psd[sel, 0], "expected": Se[sel],
                    "low": lo[sel], "high": hi[sel], "inside": inside[sel],
                    "fraction_in_band": float(inside[judged].mean()),
                    "fraction_in_band_all_bins": float(inside[sel].mean()),
                    "line_bins": int((sel & on_line).sum()), "dof": W.dof,
                    "bins": int(judged.sum())},
        }
    return res


def _sigma_entry(var: np.ndarray, sigma_fd: float, dyn: list, i: int, fs: float, seg: int,
                 window: str, band: tuple[float, float], duration: float, confidence: float,
                 measure: str) -> dict:
    """Ensemble sigma of passage variances ``var`` (N,) with its interval, against sigma_fd.

    Satterthwaite degrees of freedom from the passage scatter; with fewer than five passages
    2 B_e N T, B_e [Hz] of the ensemble Welch PSD over ``band`` [Hz], T = ``duration`` [s].
    """
    if len(var) >= 5:
        e = st.ensemble_sigma(var, confidence)
    else:
        W1 = st.ensemble_welch([d[:, i] for d in dyn], fs, seg, window)
        sel = (W1.f_hz > max(band[0], 0.0)) & (W1.f_hz <= band[1])
        Be = st.equivalent_bandwidth(W1.f_hz[sel], W1.psd[sel, 0])
        e = st.ensemble_sigma(var, confidence, bandwidth=Be, duration=duration)
    return {"sigma_td": e.sigma, "ci_low": e.low, "ci_high": e.high, "dof": e.dof,
            "ci_method": e.method, "sigma_fd": sigma_fd, "ratio": e.sigma / sigma_fd,
            "in_ci": bool(e.low <= sigma_fd <= e.high), "measure": measure}


def sleeper_passing(records: Sequence[PassageRecord], pred: FDPrediction, kind: str,
                    names: Sequence[str], spacing: float, harmonics: int = 4,
                    segment: int | None = None) -> dict[str, Any]:
    """Sleeper-passing excitation on discrete support: share of variance and PSD lines.

    The ensemble-mean record m(t) (over passages, same wheel position relative to the sleepers
    at the same t) is the deterministic parametric response plus roughness residue of variance
    sigma^2/N; its variance minus that residue is the sleeper-passing variance. PSD lines: the
    ensemble Welch PSD divided by the expected eq. 2.10 PSD at n v/d.

    Returns
    -------
    dict
        ``f_pass_hz`` v/d [Hz] and per quantity ``share`` (of the total variance, leading wheel),
        ``sigma_pass``, ``line_ratio`` (TD/FD PSD at each harmonic below f_top).
    """
    n_win = _window_len(records)
    dt = records[0].dt
    fs = 1.0 / dt
    seg = segment or n_win // 2
    fp = pred.speed / spacing
    N = len(records)
    out: dict[str, Any] = {"f_pass_hz": fp, "quantities": {}}
    for n in names:
        dyn = np.stack([r.dynamic(n)[:, 0] for r in records])  # (N, nw)
        total = float(dyn.var(axis=1).mean())
        mean = dyn.mean(axis=0)
        pas = max(float(mean.var()) - total / N, 0.0)
        W = st.ensemble_welch(list(dyn), fs, seg)
        Se = st.expected_welch(pred.f_hz, pred.psd(kind, n)[:, 0], W.f_hz, fs, seg)
        lines = []
        for h in range(1, harmonics + 1):
            f = h * fp
            if f > pred.f_hz[-1]:
                break
            i = int(np.argmin(np.abs(W.f_hz - f)))
            lines.append({"harmonic": h, "f_hz": f, "td_psd": float(W.psd[i, 0]),
                          "fd_psd": float(Se[i]), "ratio": float(W.psd[i, 0] / Se[i])})
        out["quantities"][n] = {"share": pas / total if total > 0 else 0.0,
                                "sigma_pass": float(np.sqrt(pas)), "sigma_total": np.sqrt(total),
                                "lines": lines}
    return out
