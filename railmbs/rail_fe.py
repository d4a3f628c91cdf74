"""Finite-element rail: 2-node Euler, Rayleigh or Timoshenko beam, 2 coordinates per node.

Each node carries the vertical deflection ``w`` (positive downward, as everywhere in railmbs) and
the rotation ``theta``. For the Euler and Rayleigh beams theta = dw/dx; for the Timoshenko beam
theta is the independent cross-section rotation of the shear-deformable element (the element
interpolation is the standard "interdependent" one that reduces to the cubic Hermite element for
zero shear). All quantities SI.

Matrices (element length ``L``, shear parameter ``phi = 12 EI / (kappa G A L^2)``, 0 for Euler and
Rayleigh) follow Przemieniecki [1] (stiffness) and Friedman & Kosmatka [2] (consistent mass with
translational and rotary inertia). The rail's element length is chosen from the bending wavelength
of the free rail at the highest frequency of interest (:func:`element_length`).

References
----------
.. [1] J. S. Przemieniecki, *Theory of Matrix Structural Analysis*, McGraw-Hill, 1968, ch. 5.
.. [2] Z. Friedman, J. B. Kosmatka, "An improved two-node Timoshenko beam finite element",
   Computers & Structures 47 (1993) 473-481.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike
import scipy.sparse as sp

from frequency.bay import free_wavenumber

if TYPE_CHECKING:
    from frequency.scenario import Scenario

__all__ = [
    "RailProperties",
    "rail_properties",
    "bending_wavelength",
    "element_length",
    "element_matrices",
    "assemble_rail",
    "shear_parameter",
    "hermite",
    "hermite_curvature",
    "local_compliance",
]


@dataclass(frozen=True)
class RailProperties:
    """Section properties of the FE rail.

    Attributes
    ----------
    EI : float
        Bending stiffness [N m^2].
    m : float
        Mass per unit length [kg/m].
    rhoI : float
        Rotary inertia per unit length rho I (0 for Euler) [kg m].
    kGA : float
        Shear stiffness kappa G A (inf for Euler and Rayleigh) [N].
    beam : str
        ``euler``, ``rayleigh`` or ``timoshenko``.
    """

    EI: float
    m: float
    rhoI: float
    kGA: float
    beam: str


def rail_properties(scenario: Scenario) -> RailProperties:
    """Rail section properties from ``[track.rail]`` and ``[simulation]`` (beam theory, shear).

    ``simulation.rail_beam = "scenario"`` keeps the scenario's beam theory (Euler or Rayleigh, as in
    ``frequency/``); ``"timoshenko"`` adds shear deformation with ``simulation.rail_shear_modulus``
    and ``simulation.rail_shear_coefficient`` (area A = m / rho).
    """
    r = scenario.track.rail
    sim = scenario.simulation
    beam = r.beam if sim.rail_beam == "scenario" else sim.rail_beam
    EI = r.youngs_modulus * r.second_moment
    rhoI = 0.0 if beam == "euler" else r.density * r.second_moment
    kGA = np.inf
    if beam == "timoshenko":
        area = r.mass_per_length / r.density
        kGA = sim.rail_shear_coefficient * sim.rail_shear_modulus * area
    return RailProperties(EI=float(EI), m=float(r.mass_per_length), rhoI=float(rhoI),
                          kGA=float(kGA), beam=beam)


def bending_wavelength(EI: float, m: float, f_hz: float) -> float:
    """Free bending wavelength 2 pi (EI / (m w^2))^(1/4) of an Euler beam at ``f_hz`` [m]."""
    return float(2.0 * np.pi / free_wavenumber(EI, m, 2.0 * np.pi * f_hz))


def element_length(props: RailProperties, f_max_hz: float, per_wavelength: float) -> float:
    """Largest element length [m] with ``per_wavelength`` elements per wavelength at f_max.

    The bending wavelength of the free rail at ``f_max_hz`` [Hz] is divided by ``per_wavelength``
    (cubic Hermite elements: < 0.1 % frequency error at 10 per wavelength).
    """
    return bending_wavelength(props.EI, props.m, f_max_hz) / per_wavelength


def element_matrices(props: RailProperties, L: float) -> tuple[np.ndarray, np.ndarray]:
    """Element stiffness and consistent mass matrices (4 x 4) for [w1, theta1, w2, theta2].

    Parameters
    ----------
    props : RailProperties
        Section properties.
    L : float
        Element length [m].

    Returns
    -------
    K : ndarray, shape (4, 4)
        Stiffness [N/m, N, N m].
    M : ndarray, shape (4, 4)
        Mass incl. rotary inertia [kg, kg m, kg m^2].
    """
    EI, m, rhoI = props.EI, props.m, props.rhoI
    ph = shear_parameter(props, L)
    c = EI / (L**3 * (1.0 + ph))
    K = c * np.array([
        [12.0, 6 * L, -12.0, 6 * L],
        [6 * L, (4 + ph) * L * L, -6 * L, (2 - ph) * L * L],
        [-12.0, -6 * L, 12.0, -6 * L],
        [6 * L, (2 - ph) * L * L, -6 * L, (4 + ph) * L * L],
    ])
    d = (1.0 + ph) ** 2
    a11 = 13 / 35 + 7 * ph / 10 + ph * ph / 3
    a12 = (11 / 210 + 11 * ph / 120 + ph * ph / 24) * L
    a13 = 9 / 70 + 3 * ph / 10 + ph * ph / 6
    a14 = (13 / 420 + 3 * ph / 40 + ph * ph / 24) * L
    a22 = (1 / 105 + ph / 60 + ph * ph / 120) * L * L
    a24 = (1 / 140 + ph / 60 + ph * ph / 120) * L * L
    Mt = (m * L / d) * np.array([
        [a11, a12, a13, -a14],
        [a12, a22, a14, -a24],
        [a13, a14, a11, -a12],
        [-a14, -a24, -a12, a22],
    ])
    b12 = (1 / 10 - ph / 2) * L
    b22 = (2 / 15 + ph / 6 + ph * ph / 3) * L * L
    b24 = (-1 / 30 - ph / 6 + ph * ph / 6) * L * L
    Mr = (rhoI / (L * d)) * np.array([
        [6 / 5, b12, -6 / 5, b12],
        [b12, b22, -b12, b24],
        [-6 / 5, -b12, 6 / 5, -b12],
        [b12, b24, -b12, b22],
    ])
    return K, Mt + Mr


def assemble_rail(props: RailProperties, n_el: int,
                  L: float) -> tuple[sp.csr_matrix, sp.csr_matrix]:
    """Global rail stiffness and mass matrices of ``n_el`` equal elements (free ends).

    Coordinates are ordered node by node: ``[w_0, theta_0, w_1, theta_1, ...]``.

    Returns
    -------
    K, M : scipy.sparse.csr_matrix, shape (2 (n_el + 1), 2 (n_el + 1))
    """
    Ke, Me = element_matrices(props, L)
    e = np.arange(n_el)
    dofs = (2 * e[:, None] + np.arange(4)[None, :])  # (n_el, 4)
    rows = np.repeat(dofs, 4, axis=1).ravel()
    cols = np.tile(dofs, (1, 4)).ravel()
    n = 2 * (n_el + 1)
    K = sp.coo_matrix((np.tile(Ke.ravel(), n_el), (rows, cols)), shape=(n, n)).tocsr()
    M = sp.coo_matrix((np.tile(Me.ravel(), n_el), (rows, cols)), shape=(n, n)).tocsr()
    return K, M


def shear_parameter(props: RailProperties, L: float) -> float:
    """Shear parameter 12 EI / (kappa G A L^2) of an element of length ``L`` [m] (0: none) [-]."""
    return 0.0 if not np.isfinite(props.kGA) else 12.0 * props.EI / (props.kGA * L * L)


def hermite(xi: ArrayLike, L: float, phi: float = 0.0) -> np.ndarray:
    """Deflection shape functions of the element at local coordinate ``xi`` in [0, 1].

    w(xi) = N @ [w1, theta1, w2, theta2]: cubic Hermite functions for ``phi = 0`` (Euler,
    Rayleigh) and the interdependent-interpolation functions of the shear-deformable element [2]
    for ``phi > 0`` (Timoshenko); consistent with :func:`element_matrices`, so a force applied as
    ``F N`` is work-consistent.

    Parameters
    ----------
    xi : float or ndarray
        Local coordinate (x - x1) / L [-].
    L : float
        Element length [m].
    phi : float, optional
        Shear parameter, see :func:`shear_parameter` [-].

    Returns
    -------
    ndarray, shape (..., 4)
    """
    xi = np.asarray(xi, dtype=float)
    x2 = xi * xi
    x3 = x2 * xi
    c = 1.0 / (1.0 + phi)
    return np.stack([
        c * (2 * x3 - 3 * x2 - phi * xi + 1 + phi),
        c * L * (x3 - (2 + phi / 2) * x2 + (1 + phi / 2) * xi),
        c * (-2 * x3 + 3 * x2 + phi * xi),
        c * L * (x3 - (1 - phi / 2) * x2 - (phi / 2) * xi),
    ], axis=-1)


def hermite_curvature(xi: ArrayLike, L: float, phi: float = 0.0) -> np.ndarray:
    """Curvature shape functions of the element at local coordinate ``xi`` in [0, 1] [1/m].

    kappa(xi) = B @ [w1, theta1, w2, theta2] with kappa = d theta / dx, the derivative of the
    element's rotation field: for ``phi = 0`` (Euler, Rayleigh) the second derivative w'' of the
    cubic Hermite functions of :func:`hermite`, for ``phi > 0`` (Timoshenko) the derivative of the
    interdependent rotation interpolation of [2] (theta is no longer w'). The bending moment is
    M = -EI kappa (sagging positive, w downward). It is linear within an element, so under a
    point load (a kink of the exact moment) it converges like O(le).

    Returns
    -------
    ndarray, shape (..., 4)
    """
    xi = np.asarray(xi, dtype=float)
    c = 1.0 / (1.0 + phi)
    return np.stack([
        c * 6.0 * (2 * xi - 1) / (L * L),
        c * (6 * xi - (4 + phi)) / L,
        -c * 6.0 * (2 * xi - 1) / (L * L),
        c * (6 * xi - (2 - phi)) / L,
    ], axis=-1)


def local_compliance(props: RailProperties, L: float, xi: np.ndarray | float) -> np.ndarray:
    """Deflection under a unit point load at ``xi`` of the element with its ends held [m/N].

    The element's interpolation misses the kink of the deflection under a point load inside it:
    with the load applied work-consistently (``F N``, :func:`hermite`), the nodal displacements
    of the (interdependent) beam element are those of the exact static solution, and the exact
    deflection within the element is the interpolated one plus the local solution of the element
    clamped at both ends. Under the load that adds the compliance computed here: the two parts
    [0, a] and [a, L] (a = xi L) of the element clamped at their far ends, condensed to the load
    point, c = [inv(K_a[w2 theta2] + K_b[w1 theta1])]_ww with the exact element stiffness of
    :func:`element_matrices` (Przemieniecki [1]). For the Euler and Rayleigh rail this is
    c = L^3 xi^3 (1 - xi)^3 / (3 EI), the clamped-clamped beam under a point load; for the
    Timoshenko rail it includes the shear deflection (~ L xi (1 - xi) / (kappa G A), about 30
    times the bending part at 0.2 m elements of UIC60). Rail inertia and foundation within the
    element are left out (for the UIC60 rail at 0.2 m: m w^2 L^4 / EI = 0.05 at 300 Hz and
    k1 L^4 / EI = 0.08).

    Parameters
    ----------
    props : RailProperties
        Section properties.
    L : float
        Element length [m].
    xi : float or ndarray
        Local coordinate of the load point in [0, 1] [-].

    Returns
    -------
    ndarray
        Local compliance [m/N], 0 at the nodes.
    """
    u = np.clip(np.asarray(xi, dtype=float), 0.0, 1.0)
    if not np.isfinite(props.kGA):
        return np.asarray(L**3 * u**3 * (1.0 - u) ** 3 / (3.0 * props.EI))
    out = np.zeros(u.shape)
    flat = out.reshape(-1)
    for i, x in enumerate(u.reshape(-1)):
        if 0.0 < x < 1.0:
            Ka, _ = element_matrices(props, x * L)
            Kb, _ = element_matrices(props, (1.0 - x) * L)
            A = Ka[2:, 2:] + Kb[:2, :2]
            flat[i] = A[1, 1] / (A[0, 0] * A[1, 1] - A[0, 1] * A[1, 0])
    return out
