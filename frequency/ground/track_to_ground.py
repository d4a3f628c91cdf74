"""From the track to the ground: surface vibration PSDs during a train passage (section 3).

Two equivalent forms
--------------------
1. **From the force into the ground** (the form the half-space gives directly)::

       S_ww(y, f) = |G_fp(y, f)|^2 S_FF(f),     F = n_seat Q2

   where ``Q2`` is the force into the ground under the half sleeper below a wheel (per rail,
   from :func:`frequency.solve`), ``n_seat = 2`` rail seats per sleeper (left and right rails
   assumed fully coherent, as the per-rail track model does) and ``G_fp`` the receptance of the
   soil from a force spread uniformly over the sleeper footprint (:mod:`.footprint`).
2. **The paper's eq. 3.1**, from the sleeper displacement::

       S_ww(y, f) = |H(y, f)|^2 S_v2v2(f),      H = w / v2 = n_seat G_fp(y, f) Q2 / v2,

   i.e. ``H`` is the soil receptance times the dynamic stiffness of the sleeper support
   ``K_b = Q2 / v2`` (ballast and subgrade springs and dampers). The two forms are identical
   because ``Q2 = K_b v2`` under every wheel (:func:`sleeper_to_surface_frf`).

A moving train is a line of sources
-----------------------------------
During the passage the wheels roll over the sleepers; wheel ``i`` (running ``a_i`` behind the
leading wheel) loads the sleeper nearest to it. With the leading wheel at ``s`` relative to the
receivers' cross-section, the surface displacement is ``w = sum_i g_i(s) F_i`` and its PSD

    S_ww(y, f) = < sum_ij g_i(s) conj(g_j(s)) S_FiFj(f) >_s ,   g_i(s) = G_fp(x_i(s), y, f)

averaged over the positions ``s`` of the passage window (``s`` in
``[-margin, a_p + margin]`` in steps of one sleeper spacing). ``S_FiFj = E[F_i conj(F_j)]`` is
the cross-PSD matrix between wheels (``FrequencyResult.psd_matrix``): the wheels are **correlated**
because they run over the same rail roughness with delays ``a_i / c`` (``wheel_correlation =
"cross_spectral"``, the default); ``"incoherent"`` keeps the diagonal only (the classical
incoherent line source, an upper-bound-free average that ignores interference between axles).
The quasi-static moving-load contribution and the Doppler shift (speed << c_R) are neglected;
the response is the stationary equivalent over the passage time.
"""
from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from frequency.ground.footprint import footprint_green
from frequency.ground.halfspace import GreenInterpolator, Soil
from frequency.ground.levels import (
    A_REF,
    V_REF,
    derivative_psds,
    kb_eff,
    rms,
    third_octave_levels,
)

__all__ = [
    "RAIL_SEATS",
    "passage_positions",
    "source_sleepers",
    "passage_psd",
    "sleeper_to_surface_frf",
    "psd_from_sleeper_displacement",
    "GroundPrediction",
    "predict",
    "soil_from_section",
]

RAIL_SEATS = 2
"""Rail seats per sleeper whose forces Q2 add coherently (left and right rails) [-]."""


def passage_positions(wheel_positions, spacing: float, margin: float = 0.0) -> np.ndarray:
    """Leading-wheel positions s over the passage window, one per sleeper spacing [m].

    Parameters
    ----------
    wheel_positions : array_like (p,)
        Distances a_i of the wheels behind the leading wheel [m] (a_1 = 0).
    spacing : float
        Sleeper spacing d [m].
    margin : float
        Extension of the window before the leading and after the last wheel [m].
    """
    a = np.asarray(wheel_positions, dtype=float)
    if spacing <= 0 or margin < 0:
        raise ValueError("sleeper spacing must be > 0 [m] and margin >= 0 [m]")
    n0 = int(np.floor(-margin / spacing))
    n1 = int(np.ceil((a.max() + margin) / spacing))
    return spacing * np.arange(n0, n1 + 1)


def source_sleepers(wheel_positions, positions, spacing: float):
    """Sleeper loaded by each wheel at each leading-wheel position.

    Returns
    -------
    (ndarray, ndarray)
        ``x`` of the unique loaded sleepers (nk,) [m] and the index array (npos, p) into it.
    """
    a = np.asarray(wheel_positions, dtype=float)
    xw = np.asarray(positions, dtype=float)[:, None] - a[None, :]
    k = np.rint(xw / spacing).astype(int)
    uniq, inv = np.unique(k, return_inverse=True)
    return uniq * spacing, inv.reshape(k.shape)


def passage_psd(gfp: np.ndarray, index: np.ndarray, s_ff: np.ndarray,
                correlation: str = "cross_spectral") -> np.ndarray:
    """Passage-averaged surface PSD from sleeper receptances and the force cross-PSD matrix.

    Parameters
    ----------
    gfp : ndarray (nf, nk, nr) complex
        Receptance from a unit force on sleeper k to receiver r [m/N].
    index : ndarray (npos, p) int
        Sleeper loaded by wheel i at position m (:func:`source_sleepers`).
    s_ff : ndarray (nf, p, p) complex
        Cross-PSD matrix E[F_i conj(F_j)] of the sleeper forces [N^2/Hz].
    correlation : {"cross_spectral", "incoherent"}
        Use the full matrix or its diagonal only.

    Returns
    -------
    ndarray (nf, nr)
        One-sided displacement PSD [m^2/Hz].
    """
    if correlation not in ("cross_spectral", "incoherent"):
        raise ValueError(f"correlation must be cross_spectral or incoherent, got {correlation!r}")
    g = gfp[:, index, :]                                   # (nf, npos, p, nr)
    if correlation == "incoherent":
        diag = np.real(np.einsum("fii->fi", s_ff))
        out = np.einsum("fmir,fi->fr", np.abs(g) ** 2, diag)
    else:
        out = np.real(np.einsum("fmir,fij,fmjr->fr", g, s_ff, np.conj(g), optimize=True))
    return np.maximum(out, 0.0) / index.shape[0]


def sleeper_to_surface_frf(gfp_below: np.ndarray, q2_phasor: np.ndarray,
                           v2_phasor: np.ndarray) -> np.ndarray:
    """The paper's H(y, f) of eq. 3.1: surface displacement per sleeper displacement [-].

    ``H = n_seat G_fp(y, f) K_b(f)`` with the support stiffness ``K_b = Q2 / v2`` under the wheel.

    Parameters
    ----------
    gfp_below : ndarray (nf, nr)
        Footprint receptance from the sleeper below the wheel to the receivers [m/N].
    q2_phasor, v2_phasor : ndarray (nf,)
        Q2 [N/m] and v2 [m/m] under the same wheel per unit roughness.

    Returns
    -------
    ndarray (nf, nr) complex
    """
    kb = q2_phasor / v2_phasor
    return RAIL_SEATS * gfp_below * kb[:, None]


def psd_from_sleeper_displacement(h: np.ndarray, s_v2: np.ndarray) -> np.ndarray:
    """Eq. 3.1: S_ww = |H|^2 S_v2v2 [m^2/Hz], ``h`` (nf, nr), ``s_v2`` (nf,)."""
    return np.abs(h) ** 2 * np.asarray(s_v2)[:, None]


def soil_from_section(ground) -> Soil:
    """:class:`Soil` from a ``[ground]`` section or one of its layers (``SoilProperties``)."""
    return Soil(
        shear_wave_speed=ground.shear_wave_speed,
        density=ground.density,
        poisson_ratio=ground.poisson_ratio,
        compression_wave_speed=ground.compression_wave_speed,
        shear_damping=ground.shear_damping,
        compression_damping=ground.compression_damping,
    )


@dataclass
class GroundPrediction:
    """Ground-borne vibration predicted for a scenario (SI; one-sided PSDs per Hz).

    Attributes
    ----------
    f_hz : (nf,) [Hz]; distances : (nr,) [m]
    green_point : (nf, nr) point-load receptance at the distances [m/N]
    green_footprint : (nf, nr) receptance from the sleeper in the receivers' cross-section [m/N]
    h_eq31 : (nf, nr) eq. 3.1 FRF from the leading wheel's sleeper displacement [-]
    psd_w, psd_v, psd_a : (nf, nr) displacement, velocity, acceleration PSDs [m^2/Hz, ...]
    psd_w_eq31 : (nf, nr) eq. 3.1 with the leading wheel's v2 alone [m^2/Hz]
    floor_psd_v : (nf, nr, N) floor mid-span velocity PSDs of the optional building, or None
    """

    f_hz: np.ndarray
    distances: np.ndarray
    green_point: np.ndarray
    green_footprint: np.ndarray
    h_eq31: np.ndarray
    psd_w: np.ndarray
    psd_v: np.ndarray
    psd_a: np.ndarray
    psd_w_eq31: np.ndarray
    info: dict[str, Any] = field(default_factory=dict)
    floor_psd_v: np.ndarray | None = None

    def rms(self) -> dict[str, np.ndarray]:
        """Root-mean-square displacement [m], velocity [m/s], acceleration [m/s^2], KB_eff [m/s]."""
        return {
            "displacement": rms(self.f_hz, self.psd_w),
            "velocity": rms(self.f_hz, self.psd_v),
            "acceleration": rms(self.f_hz, self.psd_a),
            "kb_eff": kb_eff(self.f_hz, self.psd_v),
        }

    def third_octaves(self) -> dict[str, dict]:
        """One-third-octave velocity levels [dB re 1e-9 m/s] and acceleration [dB re 1e-6]."""
        return {
            "velocity": third_octave_levels(self.f_hz, self.psd_v, V_REF),
            "acceleration": third_octave_levels(self.f_hz, self.psd_a, A_REF),
        }


def predict(res, ground, sleeper_length: float | None = None) -> GroundPrediction:
    """Ground vibration at the ``[ground]`` distances from a frequency-domain solution.

    Parameters
    ----------
    res : FrequencyResult
        From :func:`frequency.solve` (uses f_hz, wheel_positions, sleeper_spacing,
        ``psd_matrix("Q2")`` and the Q2, v2 phasors).
    ground : GroundSection
        Soil, receivers, footprint, correlation and frequency band.
    sleeper_length : float, optional
        Footprint length when ``ground.footprint_length`` is not given [m].

    Returns
    -------
    GroundPrediction
    """
    soil = soil_from_section(ground)
    f_all = np.asarray(res.f_hz, dtype=float)
    band = (f_all >= ground.min_hz) & (f_all <= ground.max_hz)
    if band.sum() < 2:
        raise ValueError(
            f"ground.min_hz..max_hz = {ground.min_hz}..{ground.max_hz} Hz leaves fewer than two "
            f"frequencies of the solution axis {f_all[0]:g}..{f_all[-1]:g} Hz"
        )
    f = f_all[band]
    y = np.asarray(ground.distances, dtype=float)
    length = ground.footprint_length or sleeper_length or 2.6
    width = ground.footprint_width
    spacing = float(res.sleeper_spacing)
    a = np.asarray(res.wheel_positions, dtype=float)
    pos = passage_positions(a, spacing, ground.passage_margin)
    xk, index = source_sleepers(a, pos, spacing)
    k_max = 2 * np.pi * f[-1] / soil.shear_wave_speed
    r_max = np.hypot(np.abs(xk).max() + width, y.max() + length)
    layers = list(getattr(ground, "layers", None) or [])
    table_info: dict[str, Any] = {}
    table: Callable[..., np.ndarray]  # green(f_hz, r) [m/N]
    if layers:
        from frequency.ground.layered import Layer, LayeredGreenTable

        stack = [Layer(lay.thickness, soil_from_section(lay)) for lay in layers]
        k_max = 2 * np.pi * f[-1] / min([lay.soil.shear_wave_speed for lay in stack]
                                        + [soil.shear_wave_speed])
        layered = LayeredGreenTable(stack, soil, f, r_min=y.min() - length / 2, r_max=r_max)
        table_info = {
            "layered_table_error_estimate": float(layered.error_estimate.max()),
            "layered_table_error_note": "largest a posteriori estimate of the layered table's "
            "interpolation error in r, relative to max(|G|, |G_top|) [-] (tolerance "
            f"{layered.tol:.0e})",
        }
        table = layered
    else:
        table = GreenInterpolator(soil, a0_max=k_max * r_max * 1.01)
    gfp = footprint_green(table, f, xk, y, length, width, k_max)
    s_q2 = res.psd_matrix("Q2")[band]
    s_ff = RAIL_SEATS**2 * s_q2
    psd_w = passage_psd(gfp, index, s_ff, ground.wheel_correlation)
    psd_v, psd_a = derivative_psds(f, psd_w)
    k0 = int(np.argmin(np.abs(xk)))
    q2 = res.quantity("Q2").phasor[band, 0]
    v2 = res.quantity("v2").phasor[band, 0]
    h = sleeper_to_surface_frf(gfp[:, k0, :], q2, v2)
    s_v2 = res.quantity("v2").psd[band, 0]
    info = {
        "rail_seats_per_sleeper": RAIL_SEATS,
        "footprint_length_m": length,
        "footprint_width_m": width,
        "sleeper_spacing_m": spacing,
        "passage_positions": int(pos.size),
        "loaded_sleepers": int(xk.size),
        "wheel_correlation": ground.wheel_correlation,
        "soil_model": (f"{len(layers)} layer(s) over a half-space" if layers
                       else "homogeneous half-space"),
        "halfspace_rayleigh_speed_m_s": soil.rayleigh_speed,
        **table_info,
        "damping_convention": "mu* = mu (1 + 2 i zeta), zeta = damping ratio (loss factor 2 zeta)",
    }
    floors = None
    if getattr(ground, "building", None) is not None:
        from frequency.ground.building import Building, floor_psd

        b = Building(**ground.building.model_dump())
        floors = floor_psd(b, f, psd_v)
        info["building_chain_frequencies_hz"] = b.chain_frequencies().tolist()
    return GroundPrediction(
        f_hz=f, distances=y, green_point=table(f[:, None], y[None, :]),
        green_footprint=gfp[:, k0, :],
        h_eq31=h, psd_w=psd_w, psd_v=psd_v, psd_a=psd_a,
        psd_w_eq31=psd_from_sleeper_displacement(h, s_v2), info=info, floor_psd_v=floors,
    )
