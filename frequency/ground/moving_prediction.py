"""Quasi-static, dynamic and total ground vibration of a moving train, with the critical speed.

Combines :mod:`.moving` (moving loads on the smeared track on the half-space) with the
standing model's wheel-rail forces (:func:`frequency.solve`) for ``railmbs ground``:

* **quasi-static**: the static wheel loads moving at the train speed (deterministic passage
  time history, its spectrum);
* **dynamic**: the contact forces (cross-PSD over the wheels, ``FrequencyResult.psd_matrix``)
  moving with the wheels (Doppler-shifted, equivalent PSD over the passage time);
* **sleeper passing** (discrete support only, :mod:`.sleeper_passing`): the static wheel loads
  moving over the discrete sleepers, the discrete quasi-static field minus its smeared
  counterpart (the Poisson terms n != 0, near n v/d), added coherently to the quasi-static
  part in the total (both are deterministic passages of the same loads);
* **total**: their sum; the quasi-static and dynamic parts are uncorrelated (the dynamic
  forces have zero mean), so band powers and KB_eff^2 add. KB_F,max needs a time history:
  the dynamic part is synthesised as one Gaussian realisation of its PSD over the passage
  time (random phases from a fixed seed, rectangular envelope) and added to the
  quasi-static history.

Levels: one-third-octave velocity levels (dB re 1e-9 m/s), KB_eff and KB_F,max of DIN 4150-2
per distance (:mod:`.levels`). The passage time ``T`` is that of :mod:`.track_to_ground`
(leading wheel over ``[-passage_margin, a_p + passage_margin]``).

The ground is the homogeneous half-space of the ``[ground]`` section (layers, when given, are
not in the moving-load model; noted in the result).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from frequency.ground import moving as _mv
from frequency.ground import sleeper_passing as _sp
from frequency.ground.layered import Layer, LayeredSoil
from frequency.ground.source import rail_factor
from frequency.ground.track_to_ground import analysis_band, soil_from_section
from frequency.ground.levels import (
    V_REF,
    band_powers,
    kb_f_max,
    kb_response,
    kb_weighting,
    level_db,
    third_octave_bands,
)

__all__ = ["CRITICAL_FRACTION", "PARTS", "PARTS_DISCRETE", "MovingPrediction", "predict_moving",
           "speed_warning"]

CRITICAL_FRACTION = 0.7
"""Train speed, as a fraction of the critical speed, above which a warning is given [-]."""

PARTS = ("quasi_static", "dynamic", "total")
PARTS_DISCRETE = ("quasi_static", "sleeper_passing", "dynamic", "total")


def speed_warning(speed: float, critical: float,
                  fraction: float = CRITICAL_FRACTION) -> str | None:
    """The warning text when ``speed > fraction * critical``, else None."""
    if speed > fraction * critical:
        return (f"train speed {speed:.4g} m/s is {speed / critical:.2f} of the critical speed "
                f"{critical:.4g} m/s of track and soil (above {fraction:g}): the quasi-static "
                "response is amplified; the moving-load prediction is sensitive to the soil")
    return None


@dataclass
class MovingPrediction:
    """Moving-train ground vibration per distance (SI).

    Attributes
    ----------
    distances : (ny,) [m]; speed [m/s]; duration : passage time T [s]
    critical : dict from :func:`frequency.ground.moving.critical_speed`
    bands : third-octave band dict (``centre``, ``nominal``, ``lower``, ``upper``) [Hz]
    band_ms : part -> (nb, ny) band mean-square velocity [m^2/s^2]
    kb_eff, kb_f_max : part -> (ny,) [m/s]
    v_rms : part -> (ny,) velocity rms over T [m/s]
    quasi_static : :class:`frequency.ground.moving.QuasiStaticPassage`
    f_dynamic, psd_v_dynamic : receiver frequencies [Hz], dynamic velocity PSD [m^2/s^2/Hz]
    notes, warnings : list of str
    soil_model : what the soil is ("homogeneous half-space" or "layered soil")
    spacing : sleeper spacing d [m]
    parts : the parts reported (``PARTS``, or ``PARTS_DISCRETE`` on discrete support)
    sleeper_passing : (nf, ny) displacement spectrum of the sleeper-passing part on the bins
        of ``quasi_static.f_hz`` [m s], or None (continuous support)
    """

    distances: np.ndarray
    speed: float
    duration: float
    critical: dict[str, float]
    bands: dict[str, np.ndarray]
    band_ms: dict[str, np.ndarray]
    kb_eff: dict[str, np.ndarray]
    kb_f_max: dict[str, np.ndarray]
    v_rms: dict[str, np.ndarray]
    quasi_static: _mv.QuasiStaticPassage
    f_dynamic: np.ndarray
    psd_v_dynamic: np.ndarray
    notes: list[str] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)
    soil_model: str = "homogeneous half-space"
    parts: tuple[str, ...] = PARTS
    spacing: float = 0.6
    sleeper_passing: np.ndarray | None = None

    def levels(self) -> dict[str, np.ndarray]:
        """One-third-octave velocity levels per part, (nb, ny) [dB re 1e-9 m/s]."""
        return {p: level_db(np.sqrt(self.band_ms[p]), V_REF) for p in self.parts}

    def third_octave_table(self) -> dict[str, np.ndarray]:
        """Columns of ``moving_third_octave.csv``: bands and the levels per part and distance."""
        cols = {"f_nominal [Hz]": self.bands["nominal"], "f_centre [Hz]": self.bands["centre"]}
        for part, lev in self.levels().items():
            for j, dist in enumerate(self.distances):
                cols[f"Lv_{part}_{dist:g}m [dB re 1e-9 m/s]"] = lev[:, j]
        return cols

    def summary(self) -> dict[str, Any]:
        """JSON-ready summary (units in the keys)."""
        lv = self.levels()
        parts = self.parts
        extra: dict[str, Any] = {}
        if self.sleeper_passing is not None:
            extra["sleeper_passing_definition"] = (
                "discrete quasi-static field (static wheel loads over the discrete sleepers, "
                "sleeper-reaction influence line of the discrete track model, stationary soil "
                "Green's function) minus its smeared counterpart: the Poisson terms n != 0 near "
                "n v/d; the total adds it coherently to the quasi-static part "
                "(docs/ground.md section 6, sleeper passing)")
            extra["sleeper_passing_frequency_hz"] = self.speed / self.spacing
        return {
            "model": f"smeared track on the {self.soil_model}, frequency-wavenumber "
                     "domain (docs/ground.md section 6)",
            "speed_m_s": self.speed,
            "passage_time_s": self.duration,
            "critical_speed_m_s": self.critical["speed_m_s"],
            "critical_speed_wavenumber_rad_m": self.critical["wavenumber_rad_m"],
            "critical_speed_frequency_hz": self.critical["frequency_hz"],
            "rayleigh_speed_m_s": self.critical["rayleigh_speed_m_s"],
            "critical_speed_below_rayleigh": bool(self.critical.get("below_rayleigh", 1.0)),
            "speed_over_critical": self.speed / self.critical["speed_m_s"],
            "warning_fraction": CRITICAL_FRACTION,
            "distances_m": self.distances,
            "band_nominal_hz": self.bands["nominal"],
            "parts": list(parts),
            **extra,
            **{f"{p}_velocity_rms_m_s": self.v_rms[p] for p in parts},
            **{f"{p}_kb_eff_mm_s": self.kb_eff[p] * 1e3 for p in parts},
            **{f"{p}_kb_f_max_mm_s": self.kb_f_max[p] * 1e3 for p in parts},
            **{f"{p}_max_third_octave_dB_re_1e-9_m_s": np.nanmax(lv[p], axis=0)
               for p in parts},
            "notes": self.notes,
            "warnings": self.warnings,
        }


def predict_moving(res: Any, ground: Any, track: Any, seed: int = 0,
                   per_band: int = 2, accuracy: float = 1.0) -> MovingPrediction:
    """Quasi-static, dynamic and total ground vibration of the moving train.

    Parameters
    ----------
    res : FrequencyResult
        From :func:`frequency.solve` (static loads, wheel positions, speed, contact forces).
    ground : GroundSection
        Soil, distances, band, rails, passage margin.
    track : Track
        The scenario's ``[track]`` (smeared, :func:`frequency.ground.moving.smeared_track`).
    seed : int
        Seed of the dynamic realisation used for KB_F,max (``numpy.random.SeedSequence``).
    per_band : int
        Receiver frequencies of the dynamic part per one-third octave [-].
    accuracy : float
        Node density of the wavenumber integrals [-].
    """
    soil: _mv.SoilModel = soil_from_section(ground)
    tr = _mv.smeared_track(track)
    y = np.asarray(ground.distances, dtype=float)
    v = float(res.speed)
    a = np.asarray(res.wheel_positions, dtype=float)
    band, notes = analysis_band(res, ground)
    f_all = np.asarray(res.f_hz, dtype=float)
    fq = f_all[band]
    duration = (a.max() - a.min() + 2 * float(ground.passage_margin)) / v
    layers = list(getattr(ground, "layers", None) or [])
    if layers:
        soil = LayeredSoil(tuple(Layer(lay.thickness, soil_from_section(lay)) for lay in layers),
                           soil_from_section(ground))
        notes.append("moving-load model: the layered soil ([[ground.layers]] over the "
                     "[ground] half-space) through its frequency-wavenumber kernel")
    bands = third_octave_bands(float(fq[0]), float(fq[-1]))
    lo, hi = bands["lower"], bands["upper"]
    # quasi-static: deterministic passage (the wheel loads are per rail, both rails alike)
    qs = _mv.quasi_static_passage(tr, soil, res.static_loads, a, v, y, float(hi[-1]),
                                  accuracy=accuracy)
    om = 2 * np.pi * qs.f_hz
    spec_v = 1j * om[:, None] * qs.spectrum
    psd_qs = 2 * np.abs(spec_v) ** 2 / duration
    # dynamic: the contact forces moving with the wheels
    nb = int(np.ceil(per_band * 10 * np.log10(hi[-1] / lo[0])))
    f_dyn = np.geomspace(lo[0], hi[-1], nb + 1)
    factor = rail_factor(ground.rails, ground.rail_coherence) / 4.0
    s_q = res.psd_matrix("Q")[band]
    psd_w_dyn = factor * _mv.dynamic_passage_psd(tr, soil, fq, s_q, a, v, y, f_dyn, duration,
                                                 accuracy)
    psd_dyn = (2 * np.pi * f_dyn[:, None]) ** 2 * psd_w_dyn
    in_band = (qs.f_hz >= lo[0]) & (qs.f_hz <= hi[-1])
    # sleeper passing (discrete support): deterministic, on the quasi-static bins
    discrete = getattr(res.scenario.track, "support", "continuous") == "discrete"
    spec_v_sp = np.zeros_like(spec_v)
    spec_sp = None
    if discrete:
        line = _sp.influence_line(res)
        spec_sp = np.zeros_like(qs.spectrum)
        spec_sp[in_band] = _sp.sleeper_passing_spectrum(
            soil, line, res.static_loads, a, v, y, qs.f_hz[in_band], half_width=tr.half_width,
            accuracy=accuracy)
        spec_v_sp = 1j * om[:, None] * spec_sp
        notes.append(f"sleeper passing: static wheel loads over the discrete sleepers "
                     f"(f_s = v/d = {v / line.spacing:.4g} Hz), the discrete minus the smeared "
                     "quasi-static field, added coherently to the quasi-static part in the "
                     "total")
    psd_sp = 2 * np.abs(spec_v_sp) ** 2 / duration
    psd_static = 2 * np.abs(spec_v + spec_v_sp) ** 2 / duration    # quasi-static + passing
    ms = {"quasi_static": band_powers(qs.f_hz, psd_qs, lo, hi),
          "sleeper_passing": band_powers(qs.f_hz, psd_sp, lo, hi),
          "dynamic": band_powers(f_dyn, psd_dyn, lo, hi)}
    ms["total"] = band_powers(qs.f_hz, psd_static, lo, hi) + ms["dynamic"]
    w2 = kb_weighting(qs.f_hz[in_band])[:, None] ** 2
    df = 1.0 / (qs.t.size * (qs.t[1] - qs.t[0]))
    kb2 = {"quasi_static": (w2 * psd_qs[in_band]).sum(axis=0) * df,
           "sleeper_passing": (w2 * psd_sp[in_band]).sum(axis=0) * df,
           "dynamic": np.trapezoid(kb_weighting(f_dyn)[:, None] ** 2 * psd_dyn, f_dyn, axis=0)}
    kb2["total"] = (w2 * psd_static[in_band]).sum(axis=0) * df + kb2["dynamic"]
    kb = {part: np.sqrt(val) for part, val in kb2.items()}
    rms2 = {"quasi_static": psd_qs[in_band].sum(axis=0) * df,
            "sleeper_passing": psd_sp[in_band].sum(axis=0) * df,
            "dynamic": np.trapezoid(psd_dyn, f_dyn, axis=0)}
    rms2["total"] = psd_static[in_band].sum(axis=0) * df + rms2["dynamic"]
    vr = {part: np.sqrt(val) for part, val in rms2.items()}
    # KB(t): quasi-static (and sleeper-passing) history, one dynamic realisation over T
    n = qs.t.size
    dt = float(qs.t[1] - qs.t[0])
    hkb = np.where(in_band, kb_response(qs.f_hz), 0.0)[:, None]

    def history(spec: np.ndarray) -> np.ndarray:
        full = np.concatenate([np.zeros((1, y.size)), hkb * spec], axis=0)
        return np.roll(np.fft.irfft(full, n, axis=0) / dt, n // 2, axis=0)

    kb_qs = history(spec_v)
    kb_sp = history(spec_v_sp)
    rng = np.random.default_rng(np.random.SeedSequence(seed))
    s_on_grid = np.array([np.interp(qs.f_hz, f_dyn, psd_dyn[:, j], left=0.0, right=0.0)
                          for j in range(y.size)]).T
    amp = np.sqrt(2 * s_on_grid * df) * (n / 2)
    phase = np.exp(2j * np.pi * rng.random(qs.f_hz.shape))[:, None]
    full = np.concatenate([np.zeros((1, y.size)), hkb * amp * phase], axis=0)
    kb_dyn = np.roll(np.fft.irfft(full, n, axis=0), n // 2, axis=0)
    kb_dyn *= (np.abs(qs.t) <= 0.5 * duration)[:, None]
    kb_f = {"quasi_static": kb_f_max(kb_qs, dt), "sleeper_passing": kb_f_max(kb_sp, dt),
            "dynamic": kb_f_max(kb_dyn, dt), "total": kb_f_max(kb_qs + kb_sp + kb_dyn, dt)}
    crit = _mv.critical_speed(tr, soil)
    if not crit["below_rayleigh"]:
        notes.append(f"critical speed: the line w = k v does not touch the track-soil "
                     f"dispersion curve below c_R = {crit['rayleigh_speed_m_s']:.4g} m/s (the "
                     "slowest material's); the critical speed lies above it (not computed); "
                     "the warning takes c_R as the bound")
    warns = []
    msg = speed_warning(v, crit["speed_m_s"])
    if msg:
        warns.append(msg)
    return MovingPrediction(distances=y, speed=v, duration=duration, critical=crit,
                            bands=bands, band_ms=ms, kb_eff=kb, kb_f_max=kb_f, v_rms=vr,
                            quasi_static=qs, f_dynamic=f_dyn, psd_v_dynamic=psd_dyn,
                            notes=notes, warnings=warns,
                            soil_model="layered soil" if layers else "homogeneous half-space",
                            parts=PARTS_DISCRETE if discrete else PARTS,
                            spacing=float(res.sleeper_spacing), sleeper_passing=spec_sp)
