"""Discrete defects of the running surfaces (section 2.1.5): wheel flats and dipped rail joints.

Pure numpy. A defect is a height of the running surface, positive upward like the roughness
(``docs/conventions.md``), added to the rail roughness seen by a wheel:

* **wheel flat** of chord length ``L`` on a wheel of radius ``R``: periodic in the wheel's rolled
  distance with the circumference ``2 pi R``. ``shape = "chord"`` is the geometric gap between the
  round wheel and the chord, ``R cos(theta0) / cos(u / R) - R`` for ``|u| < R theta0``,
  ``theta0 = asin(L / 2R)`` (a new, sharp-edged flat, depth ``R - sqrt(R^2 - L^2/4)``);
  ``"rounded"`` is the usual worn shape ``-(d/2) (1 + cos(2 pi u / L))``, ``|u| < L/2``, whose
  depth for a length L is d = L^2 / (16 R) (a rounded flat is longer than the new flat of the
  same depth, L0 = sqrt(8 R d)) [1]. The rolling kinematics of the wheel about the flat's edges is
  not modelled (the flat is followed as a profile).
* **dipped rail joint**: a symmetric V of depth ``h`` and total length ``l`` centred at the joint,
  ``-h (1 - |x - x_j| / (l/2))``; the kink at the joint is what excites the P1/P2 forces [2].

Defects are given on the command line as ``kind:key=value,key=value`` (:func:`parse_defect`).

References
----------
.. [1] J. C. O. Nielsen, A. Igeland, "Vertical dynamic interaction between train and track -
   influence of wheel and track imperfections", J. Sound Vib. 187 (1995) 825-839.
.. [2] H. H. Jenkins et al., "The effect of track and vehicle parameters on wheel/rail vertical
   dynamic forces", Railway Engineering Journal 3 (1974) 2-16.
"""
from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from frequency.formatting import plural

if TYPE_CHECKING:
    from frequency.scenario.simulation import DippedJoint, WheelFlat

__all__ = [
    "DefectError",
    "flat_depth",
    "wheel_flat_profile",
    "dipped_joint_profile",
    "parse_defect",
    "validate_defect",
]


class DefectError(ValueError):
    """An impossible or malformed defect (one-line cause)."""


def flat_depth(length: float, radius: float) -> float:
    """Depth of a flat of chord ``length`` on a wheel of ``radius``: R - sqrt(R^2 - L^2/4) [m]."""
    if not (0 < length < 2.0 * radius):
        raise DefectError(
            f"wheel flat length {length:g} m is impossible on a wheel of radius {radius:g} m "
            f"(circumference {2 * math.pi * radius:.4g} m): the chord must be shorter than the "
            f"diameter {2 * radius:g} m"
        )
    return radius - math.sqrt(radius * radius - 0.25 * length * length)


def wheel_flat_profile(s: ArrayLike, length: float, radius: float, phase: float = 0.5,
                       shape: str = "rounded") -> np.ndarray:
    """Height of the wheel surface at rolled distance ``s`` [m] (<= 0 on the flat) [m].

    Parameters
    ----------
    s : array_like
        Rolled distance of the wheel since the start [m].
    length : float
        Flat (chord) length L [m].
    radius : float
        Wheel rolling radius R [m].
    phase : float, optional
        Rolled distance at which the first flat centre meets the rail [m].
    shape : {"rounded", "chord"}
        Worn (1 - cos) or new (chord) flat.
    """
    d = flat_depth(length, radius)
    if shape == "rounded":
        d = length * length / (16.0 * radius)
    circ = 2.0 * math.pi * radius
    s = np.asarray(s, dtype=float)
    u = np.mod(s - phase + 0.5 * circ, circ) - 0.5 * circ  # distance to the nearest flat centre
    out = np.zeros_like(u)
    if shape == "rounded":
        on = np.abs(u) < 0.5 * length
        out[on] = -0.5 * d * (1.0 + np.cos(2.0 * np.pi * u[on] / length))
    elif shape == "chord":
        th0 = math.asin(0.5 * length / radius)
        on = np.abs(u) < radius * th0
        out[on] = radius * math.cos(th0) / np.cos(u[on] / radius) - radius
    else:
        raise DefectError(f"wheel flat shape must be 'rounded' or 'chord', got {shape!r}")
    return out


def dipped_joint_profile(x: ArrayLike, depth: float, length: float, position: float) -> np.ndarray:
    """Height of the rail surface with a V-shaped dipped joint at ``position`` [m].

    Parameters
    ----------
    x : array_like
        Coordinate along the rail [m].
    depth : float
        Dip depth h at the joint [m].
    length : float
        Total length of the dip l [m].
    position : float
        Joint coordinate [m].
    """
    if not (depth > 0 and length > 0):
        raise DefectError(f"dipped joint needs depth > 0 [m] and length > 0 [m], got "
                          f"depth={depth!r}, length={length!r}")
    x = np.asarray(x, dtype=float)
    a = np.abs(x - position) / (0.5 * length)
    return np.where(a < 1.0, -depth * (1.0 - a), 0.0)


_KEYS: dict[str, dict[str, type]] = {
    "wheel_flat": {"length": float, "wheel": int, "phase": float, "shape": str},
    "dipped_joint": {"depth": float, "length": float, "position": float},
}


def parse_defect(text: str) -> dict[str, Any]:
    """Parse ``kind:key=value,...`` (e.g. ``wheel_flat:length=0.05``) into a mapping.

    Raises
    ------
    DefectError
        Unknown kind or key, or a value that is not a number.
    """
    kind, _, rest = text.partition(":")
    kind = kind.strip()
    if kind not in _KEYS:
        raise DefectError(f"--defect {text!r}: unknown kind {kind!r} (use "
                          f"{' or '.join(_KEYS)})")
    out: dict[str, Any] = {"kind": kind}
    for item in filter(None, (p.strip() for p in rest.split(","))):
        key, eq, val = item.partition("=")
        key = key.strip()
        if not eq or key not in _KEYS[kind]:
            raise DefectError(f"--defect {text!r}: expected key=value with key in "
                              f"{', '.join(_KEYS[kind])}, got {item!r}")
        try:
            out[key] = _KEYS[kind][key](val.strip())
        except ValueError:
            raise DefectError(f"--defect {text!r}: {key}={val!r} is not a valid "
                              f"{_KEYS[kind][key].__name__}") from None
    return out


def validate_defect(defect: WheelFlat | DippedJoint, wheel_radii: np.ndarray,
                    run_length: float | None = None) -> None:
    """Check a validated defect model against the train (one-line :class:`DefectError`).

    Parameters
    ----------
    defect : WheelFlat or DippedJoint
        From :mod:`frequency.scenario.simulation`.
    wheel_radii : ndarray, shape (p,)
        Rolling radius of each wheel [m].
    run_length : float, optional
        Distance run by the leading wheel [m]; a joint beyond it is reported.
    """
    if defect.kind == "wheel_flat":
        if defect.wheel > len(wheel_radii):
            raise DefectError(f"wheel flat on wheel {defect.wheel}, but the train has only "
                              f"{plural(len(wheel_radii), 'wheel')}")
        flat_depth(defect.length, float(wheel_radii[defect.wheel - 1]))
    elif run_length is not None and defect.position > run_length:
        raise DefectError(f"dipped joint at {defect.position:g} m lies beyond the run of "
                          f"{run_length:g} m: no wheel reaches it")
