"""Support of the rail: the railpad in series with the sleeper layer (section 2.1.2).

The one place of the support law. A railpad of complex stiffness k* = k + i w b in series with a
sleeper whose rail-seat receptance is W2(w) (deflection of the rail seat per rail-seat force, the
sleeper on its ballast) gives the rail the support stiffness

    k_f = k1* / (1 + k1* d W2)    continuous support, per metre of rail [N/m^2],
                                  k1* = k1 + i w b1 the railpad per metre, d the sleeper spacing;
    K_s = k* / (1 + k* W2)        discrete support, per rail seat [N/m], k* = k + i w b per seat.

Both are :func:`in_series` (the discrete one with ``spacing = 1``). Users: the finite rail of
:mod:`frequency.model` (:func:`support_stiffness`), the moving-load and periodic models
(:class:`ContinuousFoundation`, any real or complex frequency), the ground source and the
time-domain track (:func:`static_stiffness`).

References
----------
.. [1] Knothe, K. & Grassie, S. L. (1993). Modelling of railway track and vehicle/track
       interaction at high frequencies. Vehicle System Dynamics 22, 209-262.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from frequency import sleeper as _sleeper

if TYPE_CHECKING:
    from frequency.scenario import Scenario, Track

__all__ = [
    "pad_stiffness",
    "in_series",
    "support_stiffness",
    "static_stiffness",
    "ContinuousFoundation",
    "continuous_foundation",
]


def pad_stiffness(stiffness: float, damping: float, omega: ArrayLike) -> np.ndarray:
    """Complex railpad stiffness k* = k + i w b (Kelvin element) [N/m or N/m^2].

    Parameters
    ----------
    stiffness, damping : float
        k [N/m] and b [N s/m] per rail seat, or per metre of rail [N/m^2, N s/m^2].
    omega : array_like
        Angular frequencies [rad/s] (real of any sign, or complex).
    """
    return stiffness + 1j * np.asarray(omega) * damping


def in_series(k_pad: ArrayLike, W2: ArrayLike, spacing: float = 1.0) -> np.ndarray:
    """Railpad in series with the sleeper: k_pad / (1 + k_pad d W2).

    Parameters
    ----------
    k_pad : array_like
        Railpad stiffness k* per metre of rail [N/m^2] (continuous) or per seat [N/m].
    W2 : array_like
        Sleeper receptance per rail-seat force [m/N], same shape as ``k_pad`` (broadcast).
    spacing : float, optional
        Sleeper spacing d [m] for the per-metre law; 1 (no scaling) per rail seat.

    Returns
    -------
    ndarray
        k_f [N/m^2] (continuous) or K_s [N/m] (per seat), complex.
    """
    k_pad, W2 = np.asarray(k_pad), np.asarray(W2)
    return k_pad / (1.0 + k_pad * spacing * W2)


def support_stiffness(scenario: Scenario, omega: np.ndarray,
                      sl: _sleeper.SleeperFRF) -> np.ndarray:
    """Support of the rail of a scenario at ``omega`` [rad/s], shape (nf,).

    Continuous support: k_f = k1* / (1 + k1* d W2) per metre of rail [N/m^2], k1* = k* / d;
    discrete support: K_s = k* / (1 + k* W2) per rail seat [N/m] (``docs/frequency_model.md``,
    Rail). ``sl`` is the :class:`frequency.sleeper.SleeperFRF` at ``omega``.
    """
    tr = scenario.track
    d = tr.sleeper.spacing
    kp, cp = tr.railpad.per_seat(d)
    kstar_seat = pad_stiffness(kp, cp, omega)
    if tr.support == "continuous":
        return in_series(kstar_seat / d, sl.W2, d)
    return in_series(kstar_seat, sl.W2)


def static_stiffness(track: Track) -> float:
    """Static stiffness of the continuous support per metre of rail, k_f(0) [N/m^2].

    k_f(0) = k1 / (1 + k1 d W2(0)) with k1 the railpad stiffness per metre and W2(0) the static
    sleeper receptance per rail-seat force
    (:meth:`frequency.sleeper.SleeperRitz.static_receptance`).
    """
    d = track.sleeper.spacing
    k_seat, _ = track.railpad.per_seat(d)
    W2 = _sleeper.ritz_matrices(track).static_receptance()
    return float(in_series(k_seat / d, W2, d))


@dataclass(frozen=True)
class ContinuousFoundation:
    """Frequency-dependent continuous support of the rail, evaluable at any real frequency.

    Attributes
    ----------
    k1, b1 : float
        Railpad stiffness [N/m^2] and damping [N s/m^2] per metre of rail.
    spacing : float
        Sleeper spacing d [m].
    sleeper : frequency.sleeper.ModalSleeper
        Half-sleeper receptances.
    """

    k1: float
    b1: float
    spacing: float
    sleeper: _sleeper.ModalSleeper

    def kf(self, omega: ArrayLike, W2: ArrayLike | None = None) -> np.ndarray:
        """Foundation stiffness per metre of rail k_f(w) = k1*/(1 + k1* d W2) [N/m^2].

        ``omega`` [rad/s] real of any sign, or complex (analytic continuation); ``W2`` [m/N],
        the sleeper receptance at ``omega`` if already evaluated.
        """
        omega = np.asarray(omega)
        W2 = self.sleeper.W2(omega) if W2 is None else W2
        return in_series(pad_stiffness(self.k1, self.b1, omega), W2, self.spacing)

    def transfer(self, name: str, omega: ArrayLike, W2: ArrayLike | None = None,
                 kf: ArrayLike | None = None) -> np.ndarray:
        """Fixed-frame transfer of a support quantity per unit rail deflection.

        ``Q1``: railpad force per rail seat d k_f [N/m]; ``v2``: sleeper deflection at the rail
        seat d k_f W2 [-]; ``Q2``: force into the ground per half sleeper d k_f Q2/Q1 [N/m].
        ``W2`` [m/N] and ``kf`` [N/m^2] at ``omega`` may be passed if already evaluated.

        Raises
        ------
        KeyError
            For any other ``name``.
        """
        omega = np.asarray(omega)
        if name not in ("Q1", "v2", "Q2"):
            raise KeyError(name)
        W2 = self.sleeper.W2(omega) if W2 is None else np.asarray(W2)
        seat = self.spacing * (self.kf(omega, W2) if kf is None else np.asarray(kf))
        if name == "Q1":
            return seat
        if name == "v2":
            return seat * W2
        return seat * self.sleeper.ground(omega)


def continuous_foundation(track: Track, sleeper_modes: int | None = None) -> ContinuousFoundation:
    """The continuous support of a ``[track]`` section as a :class:`ContinuousFoundation`.

    Parameters
    ----------
    track : Track
        Scenario track section (any ``support``; the continuous smearing is used).
    sleeper_modes : int, optional
        Sine terms of the Ritz sleeper; default: the section's value, or 12 for ``auto``
        (converged to < 1e-3 for the bundled sleepers).
    """
    d = track.sleeper.spacing
    kp, cp = track.railpad.per_seat(d)
    if sleeper_modes is None and track.sleeper.model == "ritz_beam":
        sleeper_modes = track.sleeper.modes if isinstance(track.sleeper.modes, int) else 12
    return ContinuousFoundation(k1=kp / d, b1=cp / d, spacing=d,
                                sleeper=_sleeper.modal_sleeper(track, sleeper_modes))
