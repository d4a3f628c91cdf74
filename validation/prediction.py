"""Frequency-domain predictions of time-domain records (eq. 2.6, 2.9-2.12 and moving load).

Two predictions are built on the FFT grid of the passages (df = 1/(n_fft dt)):

* ``standing``: the FRFs of :func:`frequency.solve` (the paper's model: hinged finite rail, load
  standing while the roughness moves past);
* ``moving`` (continuous support only): the coupled FRFs with the moving-load receptance of the
  infinite track (:func:`frequency.moving_load.coupled_frf`), which is what a time-domain model
  with a moving wheel solves;
* ``standing_infinite``: the same infinite track with the load standing (v = 0), so that
  ``moving`` / ``standing_infinite`` is the load-motion effect alone and
  ``standing_infinite`` / ``standing`` the effect of the finite hinged rail of eq. 2.3.

Deterministic use: each passage's roughness as each wheel saw it, r_j(t) (including the fade-in
and any defect, minus its value at t = 0 where the time-domain run is in static equilibrium), is
padded (the system at rest before t = 0; after the end an odd reflection about the last sample,
brought back to zero by a slow half cosine, then zeros long enough for the response to decay, so
that the circular convolution equals the linear one and no jump or kink rings through the band
limit into the end of the record), transformed,
multiplied by FRF_ij(f) and summed over j: y_i = IFFT(sum_j H_ij R_j). Frequencies above
``f_top`` are zero, with a cosine taper above the roughness band (:func:`band_taper`).
Statistical use: one-sided PSDs S_xi(f) |sum_j H_ij rho_j|^2 (eq. 2.10-2.12).
"""
from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from frequency import coupling as _coupling
import frequency
from frequency import moving_load as ml
from frequency import roughness as _rough
from validation import statistics as _st
from validation.records import WHEEL_QUANTITIES

if TYPE_CHECKING:
    from frequency.scenario import Scenario

#: band weight w(f) [-] of frequencies [Hz]
Weight = Callable[[np.ndarray], np.ndarray]

__all__ = ["FDPrediction", "build_prediction", "fft_length", "band_taper", "padded_record",
           "generator_variance_factor"]


def _interp_complex(f: np.ndarray, fc: np.ndarray, H: np.ndarray) -> np.ndarray:
    """Linear interpolation of complex (nc, p, p) FRFs onto f."""
    out = np.empty((f.size,) + H.shape[1:], dtype=complex)
    for i in range(H.shape[1]):
        for j in range(H.shape[2]):
            out[:, i, j] = (np.interp(f, fc, H[:, i, j].real)
                            + 1j * np.interp(f, fc, H[:, i, j].imag))
    return out


def generator_variance_factor(pred: FDPrediction, kind: str, name: str,
                              lines: _rough.ProfileLines,
                              weight: Callable[[np.ndarray], np.ndarray] | None = None
                              ) -> np.ndarray:
    """Variance of the generated profile's response relative to eq. 2.10 (per wheel) [-].

    :func:`frequency.roughness.generate_profile` draws the ``lines`` F_k = k dF (for a passage:
    :func:`railmbs.plan.passage_profile_lines`) whose powers P_k integrate S over each bin
    clipped to the band, so the profile variance is exact; the response variance still differs
    from the integral where |u|^2 varies across a bin. The factor is
    sum_k P_k |u(v F_k)|^2 w / int S |u|^2 w df (:meth:`FDPrediction.line_variance` over the
    quadrature of the sigmas compared).
    """
    return pred.line_variance(name, lines, weight, kind) / pred.sigma(kind, name, weight) ** 2


def band_taper(f_hz: ArrayLike, roughness_psd: ArrayLike, fraction: float = 0.1,
               within: bool = False) -> np.ndarray:
    """Cosine taper to zero at the top of the predicted band [-].

    It starts above the roughness band (where the input has no power, so nothing in the band is
    changed) or over the last ``fraction`` of the band, whichever is higher; it keeps the
    band-limited impulse responses short (a brickwall limit rings before and after any kink).
    With ``within`` it spans the last ``fraction`` of the band wherever the roughness band
    ends: for comparisons that band-limit both sides alike (the discrete-support reference,
    :meth:`validation.periodic.PeriodicPrediction.band_limit`). Without it a roughness band
    reaching past 0.95 f_top leaves a brickwall limit, whose ringing from the record's end
    reaches far into the window (the two-axle wagon's roughness reaches 800 Hz at 40 m/s).
    """
    f = np.asarray(f_hz, dtype=float)
    nz = np.nonzero(np.asarray(roughness_psd) > 0)[0]
    f_r = f[nz[-1]] if nz.size else f[-1]
    f0 = (1.0 - fraction) * f[-1] if within else min(max(f_r * 1.05, (1.0 - fraction) * f[-1]),
                                                      f[-1])
    w = np.ones_like(f)
    sel = f > f0
    if np.any(sel) and f[-1] > f0:
        w[sel] = 0.5 * (1.0 + np.cos(np.pi * (f[sel] - f0) / (f[-1] - f0)))
    return w


def padded_record(r: np.ndarray, n_fft: int) -> np.ndarray:
    """Roughness records r (nt, p) minus their value at t = 0, padded to ``n_fft`` samples [m].

    After the record: odd reflection about the last sample (value and slope continuous), brought
    to zero by a slow half cosine, so that the padded signal has neither a jump nor a kink (either
    would ring through the band limit into the end of the record); then zeros.
    """
    r = np.asarray(r, dtype=float)
    nt, p = r.shape
    x = np.zeros((n_fft, p))
    x[:nt] = r - r[0]
    npad = n_fft - nt
    m = min(nt - 1, npad)
    k = np.arange(1, m + 1)
    ramp = 0.5 * (1.0 + np.cos(np.pi * k / m))
    x[nt:nt + m] = (2.0 * x[nt - 1] - x[nt - 1 - k]) * ramp[:, None]
    return x


def fft_length(n_samples: int, dt: float, pad_time: float) -> int:
    """Power of two >= n_samples + pad_time/dt [-]."""
    return int(2 ** np.ceil(np.log2(n_samples + pad_time / dt)))


@dataclass
class FDPrediction:
    """FRFs on the FFT grid of the passages.

    Attributes
    ----------
    dt : float
        Sampling step [s].
    n_fft : int
        FFT length [-].
    f_hz : ndarray (K,)
        Grid frequencies k df, k = 1..K, up to ``f_top`` [Hz].
    speed : float
        Train speed [m/s].
    wheel_positions : ndarray (p,)
        a_i [m].
    frf : dict
        kind (``standing``/``moving``) -> name -> (K, p, p) FRF [unit/m].
    roughness_psd : ndarray (K,)
        Temporal roughness PSD at the wheels [m^2/Hz].
    sigma_eq210 : dict
        name -> sigma of eq. 2.10 of :func:`frequency.solve` on the scenario itself (converged
        quadrature over the roughness band within its frequency range, per wheel) [unit].
    """

    dt: float
    n_fft: int
    f_hz: np.ndarray
    speed: float
    wheel_positions: np.ndarray
    frf: dict[str, dict[str, np.ndarray]]
    roughness_psd: np.ndarray
    sigma_eq210: dict[str, np.ndarray]
    taper: np.ndarray | None = None
    scenario: Scenario | None = None

    def __post_init__(self) -> None:
        if self.taper is None:
            self.taper = band_taper(self.f_hz, self.roughness_psd)

    @property
    def kinds(self) -> list[str]:
        """Available predictions."""
        return list(self.frf)

    def phasor(self, kind: str, name: str) -> np.ndarray:
        """Response to the common roughness, sum_j H_ij rho_j, shape (K, p) [unit/m]."""
        rho = _coupling.roughness_phasors(self.f_hz, self.wheel_positions, self.speed)
        return _coupling.apply_frf(self.frf[kind][name], rho)

    def psd(self, kind: str, name: str) -> np.ndarray:
        """One-sided PSD under each wheel (eq. 2.10), shape (K, p) [unit^2/Hz]."""
        return _coupling.output_psd(self.roughness_psd, self.phasor(kind, name))

    def sigma(self, kind: str, name: str,
              weight: Callable[[np.ndarray], np.ndarray] | None = None) -> np.ndarray:
        """Standard deviation per wheel with an optional band weight w(f) [unit].

        With the scenario known, the variance is integrated by the quadrature of the frequency
        model (:func:`frequency.quadrature.integrate_band`) over the roughness band within the
        grid's range: FRFs interpolated linearly between the grid lines, the roughness phases
        exp(-i w a_j / c), the roughness PSD and the weight exact at every node (a trapezoid
        over the grid lines puts half a line of PSD past each band edge: +2.7 % on sigma_z of
        one_axle_uic60 at df = 0.061 Hz). Without a scenario: the trapezoid over the grid.
        """
        if self.scenario is None:
            S = self.psd(kind, name)
            if weight is not None:
                S = S * weight(self.f_hz)[:, None]
            return np.sqrt(np.trapezoid(S, self.f_hz, axis=0))
        return np.sqrt(self._band_variance(kind, name, weight))

    def _band_variance(self, kind: str, name: str,
                       weight: Callable[[np.ndarray], np.ndarray] | None = None) -> np.ndarray:
        """Variance per wheel by the frequency model's quadrature over the band [unit^2]."""
        scenario: Any = self.scenario
        H = self.frf[kind][name]
        a = np.asarray(self.wheel_positions, dtype=float)

        def phasors(f: np.ndarray) -> np.ndarray:
            Hf = _interp_complex(f, self.f_hz, H)
            return _coupling.apply_frf(Hf, _coupling.roughness_phasors(f, a, self.speed))

        _, integral = _coupling.variance_quadrature(
            scenario.roughness, self.speed, (float(self.f_hz[0]), float(self.f_hz[-1])), a,
            phasors, a.size, weight=weight)
        return integral.value

    def line_variance(self, name: str, lines: _rough.ProfileLines,
                      weight: Callable[[np.ndarray], np.ndarray] | None = None,
                      kind: str | None = None) -> np.ndarray:
        """Expected window variance of :meth:`predict` of a profile of ``lines`` [unit^2], (p,).

        The lines F_k (:func:`railmbs.plan.passage_profile_lines`) with powers P_k
        (:meth:`frequency.roughness.ProfileLines.powers`) and random phases, through the FRFs at
        v F_k (|u|^2 interpolated linearly between grid lines), the band taper squared and the
        ``weight`` (the window's mean removal):
        :func:`validation.statistics.expected_line_variance`; lines above the grid left out.
        ``kind`` default ``moving`` when present, else ``standing``. It is the known mean of
        the control variate (:func:`validation.statistics.control_variate_sigma`).
        """
        kind = kind or ("moving" if "moving" in self.frf else "standing")
        scenario: Any = self.scenario
        F = lines.F[1:]
        P = lines.powers(scenario.roughness)[1:]
        ft = F * self.speed
        keep = (ft <= self.f_hz[-1]) & (P > 0)
        ft, P = ft[keep], P[keep]
        u = self.phasor(kind, name)
        u2 = np.stack([np.interp(ft, self.f_hz, np.abs(u[:, i]) ** 2)
                       for i in range(u.shape[1])], axis=1)
        taper = self.taper if self.taper is not None else np.ones_like(self.f_hz)
        w = np.interp(ft, self.f_hz, taper) ** 2
        if weight is not None:
            w = w * weight(ft)
        return _st.expected_line_variance(P, u2, w)

    def predict(self, r: np.ndarray, kind: str, names: Sequence[str] | None = None
                ) -> dict[str, np.ndarray]:
        """Dynamic response to roughness records r (nt, p) seen by each wheel [m].

        Returns name -> (nt, p) predicted dynamic part (zero static value at t = 0).
        """
        r = np.asarray(r, dtype=float)
        nt, p = r.shape
        x = padded_record(r, self.n_fft)
        R = np.fft.rfft(x, axis=0)  # (n_fft/2 + 1, p)
        K = self.f_hz.size
        taper = (self.taper if self.taper is not None  # set by __post_init__
                 else band_taper(self.f_hz, self.roughness_psd))
        R[1:K + 1] *= taper[:, None]
        out = {}
        for name in (names or self.frf[kind]):
            H = self.frf[kind][name]
            Y = np.zeros_like(R)
            Y[1:K + 1] = _coupling.apply_frf(H, R[1:K + 1])
            Y[0] = H[0] @ R[0]  # lowest grid frequency stands for f = 0
            out[name] = np.fft.irfft(Y, self.n_fft, axis=0)[:nt]
        return out


def build_prediction(scenario: Scenario, dt: float, n_samples: int, f_top: float | None = None,
                     pad_time: float = 6.0, moving: bool | None = None,
                     names: Sequence[str] = tuple(WHEEL_QUANTITIES),
                     moving_grid: int = 600) -> FDPrediction:
    """Frequency-domain FRFs on the FFT grid of passages with step ``dt`` and ``n_samples``.

    Parameters
    ----------
    scenario : Scenario
        The scenario of the passages.
    dt : float
        Sampling step of the records [s].
    n_samples : int
        Samples per record [-].
    f_top : float, optional
        Highest frequency predicted [Hz] (default: the scenario's ``frequency.max_hz``, at most
        the Nyquist frequency).
    pad_time : float
        Zero padding after the record [s], longer than the decay of the slowest vehicle mode.
    moving : bool, optional
        Also the moving-load prediction (default: for continuous support).
    names : sequence of str
        Quantities.
    moving_grid : int
        Frequencies on which the moving-load FRFs are computed, linearly interpolated onto the
        FFT grid (they are smooth on the scale of the grid) [-].
    """
    f_top = min(f_top or scenario.frequency.max_hz, 0.5 / dt)
    n_fft = fft_length(n_samples, dt, pad_time)
    df = 1.0 / (n_fft * dt)
    K = int(np.floor(f_top / df))
    sc_grid = scenario.model_copy(update={"frequency": scenario.frequency.model_copy(update={
        "min_hz": df, "max_hz": K * df, "count": K, "spacing": "linear"})})
    res = frequency.solve(sc_grid)
    f = res.f_hz
    frf = {"standing": {n: res.quantity(n).frf for n in names}}
    plain = frequency.solve(scenario)
    sigma_eq210 = {n: plain.quantity(n).sigma for n in names}
    if moving is None:
        moving = scenario.track.support == "continuous"
    if moving:
        m = min(moving_grid, K)
        fc = np.unique(np.concatenate([np.geomspace(df, K * df, m // 3),
                                       np.linspace(df, K * df, m - m // 3)]))
        fdn = ml.continuous_foundation(scenario.track)
        track_names = [n for n in names if n not in ("Q", "z")] + ["v1"]
        for kind, v in (("moving", scenario.speed_ms), ("standing_infinite", 0.0)):
            tr = ml.moving_track_frf(scenario, fc, v, outputs=tuple(dict.fromkeys(track_names)),
                                     foundation=fdn)
            Hc = ml.coupled_frf(scenario, fc, v, outputs=names, track=tr)
            frf[kind] = {n: _interp_complex(f, fc, Hc[n]) for n in names}
    S = _rough.temporal_psd(scenario.roughness, f, scenario.speed_ms)
    return FDPrediction(dt=dt, n_fft=n_fft, f_hz=f, speed=scenario.speed_ms,
                        wheel_positions=res.wheel_positions, frf=frf, roughness_psd=S,
                        sigma_eq210=sigma_eq210, scenario=scenario)
