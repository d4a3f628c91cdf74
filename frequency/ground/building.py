"""A simple building on the ground motion: floor response spectra (vertical).

Model (a screening model in the spirit of the FTA/ISO 14837-1 building-response factors, not a
finite-element building):

* the foundation follows the free-field vertical surface motion ``u_g`` (no soil-structure
  interaction, no coupling loss: conservative at high frequency);
* the columns of ``N`` storeys form an axial chain: floor masses ``m`` [kg] connected by storey
  axial stiffnesses ``k* = k (1 + 2 i zeta_c)`` [N/m] (hysteretic damping ratio), the first to
  the foundation;
* each floor slab is a single-degree-of-freedom system (natural frequency ``f_s``, damping ratio
  ``zeta_s``) excited at its supports by the column motion of its level: mid-span motion per
  support motion ``T_s = (1 + 2 i zeta_s r) / (1 - r^2 + 2 i zeta_s r)``, ``r = f / f_s``
  (viscous base-excitation transmissibility).

Floor PSD at mid-span of floor j: ``S_j = |T_col,j T_s|^2 S_g`` (one-sided, per Hz).

References
----------
Chopra, A. K. (2012). Dynamics of Structures, 4th ed., sections 3.6 (transmissibility) and 12
  (multi-storey chains). Pearson.
ISO 14837-1:2005 Mechanical vibration - Ground-borne noise and vibration arising from rail
  systems - Part 1: General guidance (building response, section 6.4).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

__all__ = ["Building", "column_transfer", "slab_transfer", "floor_transfer", "floor_psd"]


@dataclass(frozen=True)
class Building:
    """Vertical screening model of a building.

    Parameters
    ----------
    storeys : int
        Number of floors above the foundation [-].
    floor_mass : float
        Mass of one floor carried by the columns [kg].
    column_stiffness : float
        Axial stiffness of the columns of one storey [N/m].
    column_damping : float
        Hysteretic damping ratio of the column chain (k* = k (1 + 2 i zeta)) [-].
    slab_frequency : float
        Fundamental vertical natural frequency of the floor slabs [Hz].
    slab_damping : float
        Damping ratio of the slabs [-].
    """

    storeys: int
    floor_mass: float
    column_stiffness: float
    column_damping: float = 0.02
    slab_frequency: float = 20.0
    slab_damping: float = 0.03

    def __post_init__(self) -> None:
        if self.storeys < 1:
            raise ValueError(f"storeys must be >= 1, got {self.storeys}")
        for name in ("floor_mass", "column_stiffness", "slab_frequency"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name} must be > 0")
        for name in ("column_damping", "slab_damping"):
            if not 0 <= getattr(self, name) < 1:
                raise ValueError(f"{name} is a damping ratio in [0, 1)")

    def chain_frequencies(self) -> np.ndarray:
        """Undamped axial natural frequencies of the column chain [Hz]."""
        from scipy.linalg import eigh

        k, m = self._matrices(0.0)
        lam = eigh(k.real, m, eigvals_only=True)
        return np.sqrt(lam) / (2 * np.pi)

    def _matrices(self, zeta: float) -> tuple[np.ndarray, np.ndarray]:
        n = self.storeys
        ks = self.column_stiffness * (1 + 2j * zeta)
        k = np.zeros((n, n), dtype=complex)
        for j in range(n):
            k[j, j] = 2 * ks if j < n - 1 else ks
            if j > 0:
                k[j, j - 1] = k[j - 1, j] = -ks
        return k, np.eye(n) * self.floor_mass


def column_transfer(building: Building, f_hz: ArrayLike) -> np.ndarray:
    """Vertical motion of each floor level per unit foundation motion, shape (nf, N) [-].

    Solves ``(K* - w^2 M) u = e_1 k* u_g`` batched over frequency.
    """
    f = np.asarray(f_hz, dtype=float)
    k, m = building._matrices(building.column_damping)
    w2 = (2 * np.pi * f) ** 2
    a = k[None] - w2[:, None, None] * m[None]
    rhs = np.zeros((f.size, building.storeys), dtype=complex)
    rhs[:, 0] = building.column_stiffness * (1 + 2j * building.column_damping)
    return np.linalg.solve(a, rhs[..., None])[..., 0]


def slab_transfer(f_hz: ArrayLike, slab_frequency: float, slab_damping: float) -> np.ndarray:
    """Mid-span slab motion per unit support motion (SDOF base excitation) [-]."""
    r = np.asarray(f_hz, dtype=float) / slab_frequency
    c = 2j * slab_damping * r
    return (1 + c) / (1 - r * r + c)


def floor_transfer(building: Building, f_hz: ArrayLike) -> np.ndarray:
    """Floor mid-span motion per unit free-field ground motion, shape (nf, N) [-]."""
    ts = slab_transfer(f_hz, building.slab_frequency, building.slab_damping)
    return column_transfer(building, f_hz) * ts[:, None]


def floor_psd(building: Building, f_hz: ArrayLike, ground_psd: ArrayLike) -> np.ndarray:
    """Floor PSDs |T_j|^2 S_g for each receiver, shape (nf, nr, N) [unit^2/Hz].

    Parameters
    ----------
    building : Building
    f_hz : array_like (nf,)
        Frequencies [Hz].
    ground_psd : array_like (nf, nr)
        Free-field PSD (displacement, velocity or acceleration) at the receivers [unit^2/Hz].
    """
    t = floor_transfer(building, f_hz)
    return np.abs(t[:, None, :]) ** 2 * np.asarray(ground_psd)[:, :, None]
