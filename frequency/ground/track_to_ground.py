"""From the track to the ground: surface vibration PSDs during a train passage (section 3).

The source (``[ground] source_model``)
--------------------------------------
1. ``"all_sleepers"`` (default): the force into the ground at **every sleeper from every
   wheel** (:mod:`frequency.ground.source`): per rail ``Q2_k = sum_j T_kj Q_j`` with ``T`` from
   the rail's deflection line (continuous support) or the discrete support forces, ``Q`` the
   contact forces. With the receiver displacement per contact force
   ``h_j(s) = sum_k G_fp(x_k(s), y) T_kj`` at the leading wheel's position ``s``::

       S_ww(y, f) = factor < sum_ij h_i(s) S_QiQj(f) conj(h_j(s)) >_s

   ``S_QQ`` the contact forces' cross-PSD matrix over the wheels (eq. 2.10-2.12,
   ``FrequencyResult.psd_matrix("Q")``), ``factor = 2 (1 + gamma)`` for the two rails
   (:func:`frequency.ground.source.rail_factor`: 4 coherent, the default; 2 incoherent).
2. ``"single_sleeper_eq31"``: the paper's form, the force ``Q2`` under each wheel into the
   sleeper nearest to it alone, ``S_ww = factor <sum_ij g_i(s) S_Q2iQ2j conj(g_j(s))>_s`` with
   ``g_i(s) = G_fp(x_i(s), y)`` at that sleeper, and its eq. 3.1 equivalent from the sleeper
   displacement::

       S_ww(y, f) = |H(y, f)|^2 S_v2v2(f),      H = w / v2 = n_seat G_fp(y, f) Q2 / v2,

   ``H`` the soil receptance times the dynamic stiffness of the sleeper support
   ``K_b = Q2 / v2``; the two are identical because ``Q2 = K_b v2`` under every wheel
   (:func:`sleeper_to_surface_frf`). It misses the part of each wheel's force that the rail
   passes to the neighbouring sleepers (about 64 % at low frequency on the default track).

``G_fp`` is the receptance of the soil from the sleeper footprint (:mod:`.footprint`), with the
ballast pressure of the Ritz sleeper along it (``footprint_pressure = "sleeper_model"``, the
default for a beam sleeper) or a uniform pressure.

A moving train is a line of sources
-----------------------------------
The PSD is averaged over the positions ``s`` of the leading wheel in the passage window
``[-margin, a_p + margin]`` (every sleeper spacing, at ``bay_positions`` offsets in the bay for
a continuous support). The wheels are **correlated** because they run over the same rail
roughness with delays ``a_i / c`` (``wheel_correlation = "cross_spectral"``, the default);
``"incoherent"`` keeps the diagonal only. The analysis band ends where the roughness has energy
(``c / wavelength_min``). The quasi-static moving-load contribution and the Doppler shift
(speed << c_R) are neglected; the response is the stationary equivalent over the passage time
(``docs/ground.md``, section 2).
"""
from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from frequency import outputs
from frequency import sleeper as _sleeper
from frequency.ground import files
from frequency.ground import source as _source
from frequency.ground.building import Building, floor_psd
from frequency.ground.footprint import footprint_green
from frequency.ground.halfspace import GreenInterpolator, Soil
from frequency.ground.layered import Layer, LayeredGreenTable
from frequency.ground.levels import (
    A_REF,
    V_REF,
    derivative_psds,
    kb_eff,
    level_db,
    rms,
    third_octave_levels,
)
from frequency.ground.source import rail_factor
from frequency.scenario.ground import SoilProperties

if TYPE_CHECKING:
    from frequency.ground.moving_prediction import MovingPrediction
    from frequency.scenario.ground import GroundSection

__all__ = [
    "RAIL_SEATS",
    "passage_positions",
    "source_sleepers",
    "passage_psd",
    "passage_psd_transfer",
    "sleeper_to_surface_frf",
    "psd_from_sleeper_displacement",
    "GroundLevels",
    "GroundPrediction",
    "predict",
    "soil_from_section",
]

RAIL_SEATS = 2
"""Rail seats per sleeper whose forces Q2 add coherently (left and right rails) [-]."""


def passage_positions(wheel_positions: ArrayLike, spacing: float,
                      margin: float = 0.0) -> np.ndarray:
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


def source_sleepers(wheel_positions: ArrayLike, positions: ArrayLike,
                    spacing: float) -> tuple[np.ndarray, np.ndarray]:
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


def passage_psd_transfer(h: np.ndarray, s_in: np.ndarray,
                         correlation: str = "cross_spectral") -> np.ndarray:
    """Passage-averaged surface PSD ``< sum_ij h_i S_ij conj(h_j) >_s`` [m^2/Hz].

    Parameters
    ----------
    h : ndarray (nf, npos, p, nr) complex
        Receiver displacement per unit input ``i`` (a wheel's contact force, or its sleeper
        force) at each passage position [m/N].
    s_in : ndarray (nf, p, p) complex
        Cross-PSD matrix E[X_i conj(X_j)] of the inputs [N^2/Hz].
    correlation : {"cross_spectral", "incoherent"}
        Use the full matrix or its diagonal only (wheels uncorrelated).

    Returns
    -------
    ndarray (nf, nr)
        One-sided displacement PSD [m^2/Hz], the mean over the positions.
    """
    if correlation not in ("cross_spectral", "incoherent"):
        raise ValueError(f"correlation must be cross_spectral or incoherent, got {correlation!r}")
    if correlation == "incoherent":
        diag = np.real(np.einsum("fii->fi", s_in))
        out = np.einsum("fmir,fi->fr", np.abs(h) ** 2, diag)
    else:
        out = np.real(np.einsum("fmir,fij,fmjr->fr", h, s_in, np.conj(h), optimize=True))
    return np.maximum(out, 0.0) / h.shape[1]


def passage_psd(gfp: np.ndarray, index: np.ndarray, s_ff: np.ndarray,
                correlation: str = "cross_spectral") -> np.ndarray:
    """Passage-averaged surface PSD with each wheel's force on one sleeper.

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
        One-sided displacement PSD [m^2/Hz] (:func:`passage_psd_transfer` with
        ``h = gfp[:, index, :]``).
    """
    return passage_psd_transfer(gfp[:, index, :], s_ff, correlation)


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


def soil_from_section(ground: SoilProperties) -> Soil:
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
    psd_w_eq31 : (nf, nr) eq. 3.1 with the leading wheel's v2 alone, rails factor / 4 applied
        (coherent rails: the paper's form) [m^2/Hz]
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

    def levels(self) -> GroundLevels:
        """Root-mean-square values, their ISO 1683 levels and DIN 4150-2 KB_eff per distance."""
        r = self.rms()
        return GroundLevels(displacement=r["displacement"], velocity=r["velocity"],
                            acceleration=r["acceleration"], kb_eff=r["kb_eff"],
                            velocity_level_db=level_db(r["velocity"], V_REF),
                            acceleration_level_db=level_db(r["acceleration"], A_REF))

    def frf_table(self) -> dict[str, np.ndarray]:
        """Columns of ``ground_frf.csv``: point and footprint receptances, eq. 3.1 FRF."""
        cols = {"f [Hz]": self.f_hz}
        for j, dist in enumerate(self.distances):
            t = _tag(dist)
            g = self.green_point[:, j]
            cols[f"G_point_re_{t} [m/N]"] = g.real
            cols[f"G_point_im_{t} [m/N]"] = g.imag
            cols[f"G_footprint_abs_{t} [m/N]"] = np.abs(self.green_footprint[:, j])
            cols[f"H_eq31_abs_{t} [-]"] = np.abs(self.h_eq31[:, j])
        return cols

    def psd_table(self) -> dict[str, np.ndarray]:
        """Columns of ``psd.csv``: displacement, velocity, acceleration PSDs and eq. 3.1's."""
        cols = {"f [Hz]": self.f_hz}
        for j, dist in enumerate(self.distances):
            t = _tag(dist)
            cols[f"S_w_{t} [m^2/Hz]"] = self.psd_w[:, j]
            cols[f"S_v_{t} [(m/s)^2/Hz]"] = self.psd_v[:, j]
            cols[f"S_a_{t} [(m/s^2)^2/Hz]"] = self.psd_a[:, j]
            cols[f"S_w_eq31_leading_wheel_{t} [m^2/Hz]"] = self.psd_w_eq31[:, j]
        return cols

    def third_octave_table(self) -> dict[str, np.ndarray]:
        """Columns of ``third_octave.csv``: the bands and the velocity and acceleration levels."""
        bands = self.third_octaves()
        bv, ba = bands["velocity"], bands["acceleration"]
        cols = {"f_nominal [Hz]": bv["nominal"], "f_centre [Hz]": bv["centre"],
                "f_lower [Hz]": bv["lower"], "f_upper [Hz]": bv["upper"]}
        for j, dist in enumerate(self.distances):
            cols[f"Lv_{_tag(dist)} [dB re 1e-9 m/s]"] = bv["level"][:, j]
        for j, dist in enumerate(self.distances):
            cols[f"La_{_tag(dist)} [dB re 1e-6 m/s^2]"] = ba["level"][:, j]
        return cols

    def floor_table(self) -> dict[str, np.ndarray]:
        """Columns of ``floors.csv``: floor velocity PSDs of the building (TypeError without)."""
        if self.floor_psd_v is None:
            raise TypeError("the prediction has no building (floor_psd_v is None)")
        cols = {"f [Hz]": self.f_hz}
        for j, dist in enumerate(self.distances):
            for n in range(self.floor_psd_v.shape[2]):
                cols[f"S_v_floor{n + 1}_{_tag(dist)} [(m/s)^2/Hz]"] = self.floor_psd_v[:, j, n]
        return cols

    def summary(self, scenario_name: str, speed: float, ground: GroundSection,
                warnings: list[str]) -> dict[str, Any]:
        """Content of ``summary.json``: band, soil, assumptions, rms and levels, references.

        Parameters
        ----------
        scenario_name : str
            Scenario name.
        speed : float
            Train speed [m/s].
        ground : GroundSection
            The ``[ground]`` section predicted with.
        warnings : list of str
            Warnings of the prediction.
        """
        f = self.f_hz
        lv = self.levels()
        out: dict[str, Any] = {
            "scenario": scenario_name,
            "speed_m_s": speed,
            "band_hz": [float(f[0]), float(f[-1])],
            "distances_m": self.distances,
            "soil": ground.model_dump(),
            "assumptions": self.info,
            "warnings": warnings,
            "rms": {
                "displacement_m": lv.displacement,
                "velocity_m_s": lv.velocity,
                "acceleration_m_s2": lv.acceleration,
                "velocity_level_dB_re_1e-9_m_s": lv.velocity_level_db,
                "acceleration_level_dB_re_1e-6_m_s2": lv.acceleration_level_db,
                "kb_eff_din4150_2_mm_s": lv.kb_eff * 1e3,
            },
            "max_third_octave_velocity_level_dB": np.nanmax(
                self.third_octaves()["velocity"]["level"], axis=0),
            "references": {
                "levels": "ISO 1683:2015 (v0 = 1e-9 m/s, a0 = 1e-6 m/s^2)",
                "bands": "IEC 61260-1:2014 base-10 one-third-octave bands",
                "weighting": "DIN 4150-2:1999 KB (1/sqrt(1+(5.6 Hz/f)^2)), KB_eff from the PSD",
            },
        }
        if self.floor_psd_v is not None and ground.building is not None:
            out["building"] = {
                "model": ground.building.model_dump(),
                "floor_velocity_rms_m_s": rms(f, self.floor_psd_v),
                "floor_kb_eff_mm_s": kb_eff(f, self.floor_psd_v) * 1e3,
                "note": "rows: distances, columns: floors 1..N; foundation follows the free field",
            }
        return out

    def write(self, out: Path, scenario_name: str, speed: float, ground: GroundSection,
              warnings: list[str], *, provenance: dict[str, Any] | None = None,
              moving: MovingPrediction | None = None) -> tuple[list[Path], dict[str, Any]]:
        """Write the CSV tables and ``summary.json`` into ``out``.

        Returns the paths and the summary as written (plain JSON values,
        :func:`frequency.outputs.to_jsonable`), which the report reads.

        ``ground_frf.csv``, ``psd.csv``, ``third_octave.csv``, ``floors.csv`` (with a building),
        ``moving_third_octave.csv`` (with ``moving``) and ``summary.json`` (``provenance``
        first (:func:`frequency.outputs.provenance`), then :meth:`summary`, parameters as there,
        the ``moving_loads`` entry and the ``files`` list).
        """
        written = [files.write_csv(out / "ground_frf.csv", self.frf_table()),
                   files.write_csv(out / "psd.csv", self.psd_table()),
                   files.write_csv(out / "third_octave.csv", self.third_octave_table())]
        if self.floor_psd_v is not None and ground.building is not None:
            written.append(files.write_csv(out / "floors.csv", self.floor_table()))
        summary = {**(provenance or {}), **self.summary(scenario_name, speed, ground, warnings)}
        if moving is not None:
            written.append(files.write_csv(out / "moving_third_octave.csv",
                                           moving.third_octave_table()))
            summary["moving_loads"] = moving.summary()
        summary["files"] = outputs.describe_files(written + [out / "summary.json"])
        written.append(files.write_json(out / "summary.json", summary))
        return written, outputs.to_jsonable(summary)


@dataclass(frozen=True)
class GroundLevels:
    """rms values at the receiver distances and their levels (:meth:`GroundPrediction.levels`).

    Attributes
    ----------
    displacement, velocity, acceleration : (nr,) ndarray
        rms displacement [m], velocity [m/s], acceleration [m/s^2].
    kb_eff : (nr,) ndarray
        DIN 4150-2 KB_eff [m/s].
    velocity_level_db, acceleration_level_db : (nr,) ndarray
        Levels [dB re 1e-9 m/s] and [dB re 1e-6 m/s^2] (ISO 1683).
    """

    displacement: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray
    kb_eff: np.ndarray
    velocity_level_db: np.ndarray
    acceleration_level_db: np.ndarray


def _tag(d: float) -> str:
    """Column tag of a receiver distance [m], e.g. ``8m``."""
    return f"{d:g}m"


def _sleeper_pressure(res: Any, ground: Any, f: np.ndarray,
                      length: float) -> tuple[Callable[[np.ndarray], np.ndarray] | None, int, str]:
    """Pressure shape along the footprint, the Gauss order it needs, and its description."""
    if ground.footprint_pressure == "uniform":
        return None, 2, "uniform"
    tr = res.scenario.track
    if tr.sleeper.model != "ritz_beam":
        return None, 2, "uniform (rigid sleeper on a Winkler ballast)"
    if ground.footprint_length is not None and not np.isclose(ground.footprint_length,
                                                              tr.sleeper.length):
        raise ValueError(
            f"ground.footprint_length = {ground.footprint_length:g} m differs from "
            f"track.sleeper.length = {tr.sleeper.length:g} m: the sleeper_model pressure acts "
            f"along the sleeper; set ground.footprint_pressure = \"uniform\" for another footprint"
        )
    n = int(res.modes["sleeper"])
    omega = 2.0 * np.pi * f

    def pressure(u: np.ndarray) -> np.ndarray:
        return _sleeper.ballast_pressure(tr, omega, np.clip(u, -0.5 * length, 0.5 * length), n)

    # the highest sine term (2n - 1) pi u / l: ~3 Gauss points per half wave, plus two
    return pressure, 2 * n + 2, f"Ritz sleeper ballast pressure ({n} sine terms)"


def analysis_band(res: Any, ground: Any) -> tuple[np.ndarray, list[str]]:
    """Frequencies of the ground analysis: [min_hz, max_hz] where the roughness has energy."""
    f_all = np.asarray(res.f_hz, dtype=float)
    band = (f_all >= ground.min_hz) & (f_all <= ground.max_hz)
    notes = []
    excited = np.asarray(res.roughness_psd) > 0
    if np.any(band & ~excited) and np.any(band & excited):
        fe = f_all[band & excited]
        notes.append(
            f"the roughness has no energy outside {fe[0]:.4g}-{fe[-1]:.4g} Hz (roughness "
            f"wavelengths {res.scenario.roughness.wavelength_min:g}-"
            f"{res.scenario.roughness.wavelength_max:g} m at {res.speed:.4g} m/s): the ground "
            f"band {ground.min_hz:g}-{ground.max_hz:g} Hz is cut there"
        )
    band &= excited
    if band.sum() < 2:
        raise ValueError(
            f"ground.min_hz..max_hz = {ground.min_hz}..{ground.max_hz} Hz leaves fewer than two "
            f"frequencies of the solution axis {f_all[0]:g}..{f_all[-1]:g} Hz where the "
            f"roughness has energy"
        )
    return band, notes


def predict(res: Any, ground: Any, sleeper_length: float | None = None) -> GroundPrediction:
    """Ground vibration at the ``[ground]`` distances from a frequency-domain solution.

    Parameters
    ----------
    res : FrequencyResult
        From :func:`frequency.solve`.
    ground : GroundSection
        Soil, receivers, source model, footprint, rails, correlation and frequency band.
    sleeper_length : float, optional
        Footprint length when ``ground.footprint_length`` is not given [m].

    Returns
    -------
    GroundPrediction
        ``info["warnings"]`` lists the settings that make the result doubtful.

    Notes
    -----
    ``source_model = "all_sleepers"`` (default): every sleeper's ground force from every wheel
    (:mod:`frequency.ground.source`), ``S_ww = <h^H S_QQ h>_s`` with ``h_j(s)`` the receiver
    displacement per contact force at wheel j; ``"single_sleeper_eq31"``: the paper's form,
    the force Q2 under each wheel into its nearest sleeper alone. The analysis band is
    ``[min_hz, max_hz]`` cut to the frequencies where the roughness has energy.
    """
    soil = soil_from_section(ground)
    band, notes = analysis_band(res, ground)
    warns: list[str] = []
    f = np.asarray(res.f_hz, dtype=float)[band]
    y = np.asarray(ground.distances, dtype=float)
    length = ground.footprint_length or sleeper_length or 2.6
    width = ground.footprint_width
    spacing = float(res.sleeper_spacing)
    a = np.asarray(res.wheel_positions, dtype=float)
    factor = rail_factor(ground.rails, ground.rail_coherence)
    if ground.source_model == "all_sleepers":
        forces = _source.sleeper_forces(res, band, ground.bay_positions)
        top = _source.grid_extent(forces, a, spacing, ground.passage_margin)
        xk = spacing * np.arange(top + 1)
    else:
        pos = passage_positions(a, spacing, ground.passage_margin)
        xk, index = source_sleepers(a, pos, spacing)
        warns.append(
            "source_model = single_sleeper_eq31: each wheel loads only the sleeper under it (the "
            "paper's eq. 3.1 form); the rail spreads the wheel force over several sleepers, so "
            "this underestimates the ground vibration (about 8-10 dB on the default scenario)"
        )
    pressure, n_len, pressure_txt = _sleeper_pressure(res, ground, f, length)
    k_max = 2 * np.pi * f[-1] / soil.shear_wave_speed
    r_max = np.hypot(np.abs(xk).max() + width, y.max() + length)
    layers = list(getattr(ground, "layers", None) or [])
    table_info: dict[str, Any] = {}
    table: Callable[..., np.ndarray]  # green(f_hz, r) [m/N]
    if layers:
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
    gfp = footprint_green(table, f, xk, y, length, width, k_max, pressure, n_len)
    info: dict[str, Any] = {}
    if ground.source_model == "all_sleepers":
        h, s_pos = _source.receiver_transfer(gfp, forces, a, spacing, ground.passage_margin)
        psd_w = factor * passage_psd_transfer(h, res.psd_matrix("Q")[band],
                                              ground.wheel_correlation)
        k0 = 0
        tot = np.abs(forces[0].total()[0])
        share = np.abs(forces[0].transfer[0]).max(axis=0) / tot
        info.update({
            "ground_force_sum_per_wheel_force_at_lowest_frequency": tot.tolist(),
            "largest_sleeper_share_of_ground_force_at_lowest_frequency": share.tolist(),
            "bay_positions": len(forces),
            "bay_offsets_m": [fc.offset for fc in forces],
            "loaded_sleepers_per_rail": int(forces[0].index.size),
        })
    else:
        s_pos = pos
        psd_w = factor * passage_psd(gfp, index, res.psd_matrix("Q2")[band],
                                     ground.wheel_correlation)
        k0 = int(np.argmin(np.abs(xk)))
        info["loaded_sleepers"] = int(xk.size)
    psd_v, psd_a = derivative_psds(f, psd_w)
    q2 = res.quantity("Q2").phasor[band, 0]
    v2 = res.quantity("v2").phasor[band, 0]
    h31 = sleeper_to_surface_frf(gfp[:, k0, :], q2, v2)
    s_v2 = res.quantity("v2").psd[band, 0]
    window = [float(s_pos.min()), float(s_pos.max())]
    info = {
        "source_model": ground.source_model,
        "rails": ground.rails,
        "rail_coherence": ground.rail_coherence,
        "rail_psd_factor": factor,
        "footprint_pressure": pressure_txt,
        "footprint_length_m": length,
        "footprint_width_m": width,
        "sleeper_spacing_m": spacing,
        "passage_positions": int(s_pos.size),
        "passage_window_leading_wheel_m": window,
        "passage_duration_s": (window[1] - window[0]) / float(res.speed),
        "wheel_correlation": ground.wheel_correlation,
        **info,
        "band_hz": [float(f[0]), float(f[-1])],
        "band_notes": notes,
        "soil_model": (f"{len(layers)} layer(s) over a half-space" if layers
                       else "homogeneous half-space"),
        "halfspace_rayleigh_speed_m_s": soil.rayleigh_speed,
        **table_info,
        "damping_convention": "mu* = mu (1 + 2 i zeta), zeta = damping ratio (loss factor 2 zeta)",
        "warnings": warns,
    }
    floors = None
    if ground.building is not None:
        b = Building(**ground.building.model_dump())
        floors = floor_psd(b, f, psd_v)
        info["building_chain_frequencies_hz"] = b.chain_frequencies().tolist()
    return GroundPrediction(
        f_hz=f, distances=y, green_point=table(f[:, None], y[None, :]),
        green_footprint=gfp[:, k0, :],
        h_eq31=h31, psd_w=psd_w, psd_v=psd_v, psd_a=psd_a,
        psd_w_eq31=factor / RAIL_SEATS**2 * psd_from_sleeper_displacement(h31, s_v2),
        info=info, floor_psd_v=floors,
    )
