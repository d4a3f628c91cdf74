"""Wheel-rail contact: Hertz constant and its linearisation (section 2.1.4).

The contact force is F = kH y^(3/2) (y the approach of wheel and rail [m]); linearised about the
static load F0, k_lin = dF/dy = 1.5 kH^(2/3) F0^(1/3).

The Hertz constant from geometry uses the exact elliptical Hertz solution (complete elliptic
integrals) for wheel rolling radius R_w, wheel transverse profile radius R_wp (inf: conical) and
rail-head transverse radius R_r; the rail is straight longitudinally.

References
----------
.. [1] Johnson, K. L. (1985). Contact Mechanics, Cambridge University Press, section 4.2
       (eqs. 4.39-4.41 for the elliptical contact).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike
import scipy.optimize
import scipy.special
import scipy.stats

if TYPE_CHECKING:
    from frequency.scenario import Contact

__all__ = [
    "hertz_constant_from_geometry",
    "hertz_constant",
    "linear_stiffness",
    "linear_stiffnesses",
    "hertz_force",
    "hertz_approach",
    "linearisation_loads",
    "Linearisation",
    "linearise",
    "gaussian_loss_fraction",
]


def _ellipse_eccentricity(ratio: float) -> float:
    """Squared eccentricity e^2 of the contact ellipse for curvature ratio B/A >= 1."""
    if ratio <= 1.0 + 1e-12:
        return 0.0

    def f(m: float) -> float:  # m = e^2 (scipy's parameter convention)
        K, E = scipy.special.ellipk(m), scipy.special.ellipe(m)
        return (E / (1.0 - m) - K) / (K - E) - ratio

    return scipy.optimize.brentq(f, 1e-12, 1.0 - 1e-15, xtol=1e-15, rtol=1e-14)


def hertz_constant_from_geometry(
    wheel_radius: float,
    rail_head_radius: float,
    wheel_profile_radius: float = np.inf,
    youngs_modulus: float = 2.1e11,
    poisson_ratio: float = 0.3,
) -> float:
    """Hertz constant kH [N/m^1.5] of a wheel on a rail (same steel for both).

    Parameters
    ----------
    wheel_radius : float
        Wheel rolling radius [m].
    rail_head_radius : float
        Transverse radius of the rail-head crown [m].
    wheel_profile_radius : float, optional
        Transverse radius of the wheel tread [m]; ``inf`` for a conical tread.
    youngs_modulus : float, optional
        Young's modulus of wheel and rail [Pa].
    poisson_ratio : float, optional
        Poisson's ratio [-].

    Returns
    -------
    float
        kH such that F = kH y^1.5 [N/m^1.5].
    """
    e_star = youngs_modulus / (2.0 * (1.0 - poisson_ratio**2))
    # half relative curvatures along and across the rail (gap z = A x^2 + B y^2)
    c_long = 0.5 / wheel_radius
    c_trans = 0.5 * (1.0 / rail_head_radius + 1.0 / wheel_profile_radius)
    A, B = min(c_long, c_trans), max(c_long, c_trans)
    m = _ellipse_eccentricity(B / A)
    K, E = scipy.special.ellipk(m), scipy.special.ellipe(m)
    P = 1.0
    if m == 0.0:
        R = 0.5 / A
        return 4.0 / 3.0 * e_star * np.sqrt(R)
    # semi-major axis a from A = 3 P (K - E) / (2 pi E* a^3 e^2), approach from Johnson (4.41)
    a = (3.0 * P * (K - E) / (2.0 * np.pi * e_star * A * m)) ** (1.0 / 3.0)
    delta = 3.0 * P * K / (2.0 * np.pi * a * e_star)
    return P / delta**1.5


def hertz_constant(contact: Contact, static_load: float) -> float:
    """Hertz constant kH [N/m^1.5] from a scenario's ``[contact]`` section.

    With ``linear_stiffness`` given, kH is the constant whose linearisation at ``static_load``
    [N] gives that stiffness: kH = (k_lin / 1.5)^1.5 / sqrt(F0).
    """
    if contact.hertz_constant is not None:
        return float(contact.hertz_constant)
    if contact.geometry is not None:
        g = contact.geometry
        return hertz_constant_from_geometry(
            g.wheel_radius, g.rail_head_radius, g.wheel_profile_radius, g.youngs_modulus,
            g.poisson_ratio,
        )
    k_lin = contact.linear_stiffness
    if k_lin is None:  # excluded by the section's validator (exactly one form)
        raise ValueError("contact: give hertz_constant, geometry or linear_stiffness [N/m]")
    return float((k_lin / 1.5) ** 1.5 / np.sqrt(static_load))


def linear_stiffness(kH: float, static_load: ArrayLike) -> np.ndarray:
    """Linearised Hertz stiffness k_lin = 1.5 kH^(2/3) F^(1/3) [N/m] at load F [N]."""
    return 1.5 * kH ** (2.0 / 3.0) * np.cbrt(np.asarray(static_load, dtype=float))


def hertz_force(kH: ArrayLike, approach: ArrayLike) -> np.ndarray:
    """Hertz contact force F = kH max(y, 0)^1.5 [N] at approach y [m] (0 out of contact)."""
    return np.asarray(kH) * np.maximum(np.asarray(approach, dtype=float), 0.0) ** 1.5


def hertz_approach(kH: ArrayLike, force: ArrayLike) -> np.ndarray:
    """Approach y = (F / kH)^(2/3) [m] under the contact force F [N] (inverse Hertz law)."""
    return (np.asarray(force, dtype=float) / np.asarray(kH)) ** (2.0 / 3.0)


def linearisation_loads(contact: Contact, static_loads: ArrayLike) -> np.ndarray:
    """Wheel loads [N] the contact is linearised about.

    ``contact.static_load`` for every wheel if given, else the static wheel loads [N] (the
    weight share, :func:`frequency.vehicle.static_wheel_loads`).
    """
    loads = np.asarray(static_loads, dtype=float)
    if contact.static_load is not None:
        return np.full_like(loads, contact.static_load)
    return loads


@dataclass(frozen=True)
class Linearisation:
    """The contact linearised about the static loads.

    Attributes
    ----------
    loads : ndarray, shape (p,)
        Loads of the linearisation (:func:`linearisation_loads`) [N].
    k_lin : ndarray, shape (p,)
        Linear contact stiffness per wheel [N/m].
    hertz_constants : ndarray, shape (p,)
        Hertz constant per wheel whose linearisation at ``loads`` is ``k_lin`` [N/m^1.5].
    hertz_constant : float
        The Hertz constant at the mean load (the frequency model's reported value) [N/m^1.5].
    """

    loads: np.ndarray
    k_lin: np.ndarray
    hertz_constants: np.ndarray
    hertz_constant: float


def linearise(contact: Contact, static_loads: ArrayLike) -> Linearisation:
    """Linearise a scenario's ``[contact]`` about the static wheel loads [N].

    The loads follow :func:`linearisation_loads` (``contact.static_load`` overrides them);
    k_lin is :func:`linear_stiffnesses`, the Hertz constants :func:`hertz_constant` at each load.
    """
    loads = linearisation_loads(contact, static_loads)
    k_lin = linear_stiffnesses(contact, loads)
    kH_mean = hertz_constant(contact, float(loads.mean()))
    if contact.linear_stiffness is None:  # kH does not depend on the load
        kH = np.full_like(loads, kH_mean)
    else:
        kH = np.array([hertz_constant(contact, float(f)) for f in loads])
    return Linearisation(loads, k_lin, kH, kH_mean)


def linear_stiffnesses(contact: Contact, static_loads: ArrayLike) -> np.ndarray:
    """k_lin [N/m] for each wheel: the given linear stiffness, or Hertz at each static load.

    The loads are those of :func:`linearisation_loads` (``contact.static_load`` if given).
    """
    loads = linearisation_loads(contact, static_loads)
    if contact.linear_stiffness is not None:
        return np.full_like(loads, contact.linear_stiffness)
    kH = hertz_constant(contact, float(loads.mean()))
    return linear_stiffness(kH, loads)


def gaussian_loss_fraction(static_load: ArrayLike, sigma_q: ArrayLike) -> np.ndarray:
    """Gaussian prediction of the contact-loss fraction P(Q < 0) = Phi(-Q_static/sigma_Q) [-].

    Parameters
    ----------
    static_load : array_like
        Static wheel load Q_static [N].
    sigma_q : array_like
        Standard deviation of the dynamic contact force [N].
    """
    return np.asarray(scipy.stats.norm.cdf(-np.asarray(static_load, dtype=float)
                                           / np.asarray(sigma_q, dtype=float)))

