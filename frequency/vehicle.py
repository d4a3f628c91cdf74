"""Rigid-body vehicle models (eq. 2.4-2.5) and their receptance at the wheel centres.

Three vehicle types, modelled for one rail (masses, inertias and suspensions per rail):

* ``one_axle`` (3 DOF): car-body share, bogie share and wheel in bounce, in a chain
  body -secondary- bogie -primary- wheel;
* ``two_axle`` (4 DOF): body bounce and pitch, two wheels, primary suspension only;
* ``four_axle_bogie`` (10 DOF): body and two bogies in bounce and pitch, four wheels.

DOFs are positive downward, pitch positive nose-down (a point a distance x ahead of a body's
centre moves by z + x*theta). A train is the block-diagonal assembly of its vehicles (no vertical
coupling between vehicles). The receptance returned is the wheel displacement per unit *downward*
force on the wheel; the contact force Q (compression) acts upward on the wheel, so z = -alpha Q.

References
----------
.. [1] Knothe, K. & Grassie, S. L. (1993). Modelling of railway track and vehicle/track
       interaction at high frequencies. Vehicle System Dynamics 22, 209-262.
"""
from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import scipy.linalg

from frequency import contact as _contact
from frequency.scenario import (
    G_ACCEL,
    FourAxleBogieVehicle,
    OneAxleVehicle,
    Scenario,
    TwoAxleVehicle,
)

__all__ = [
    "VehicleMatrices",
    "vehicle_matrices",
    "train_matrices",
    "static_wheel_loads",
    "contact_static_loads",
    "wheel_receptance",
    "wheel_radii",
]


@dataclass(frozen=True)
class VehicleMatrices:
    """Mass, damping and stiffness matrices of a vehicle or train (per rail).

    Attributes
    ----------
    M, B, K : ndarray, shape (N, N)
        Mass [kg, kg m^2], damping [N s/m] and stiffness [N/m] matrices.
    wheel_dofs : ndarray of int, shape (p,)
        Indices of the wheel-centre DOFs, leading wheel first.
    wheel_positions : ndarray, shape (p,)
        Distance a_i of each wheel behind the leading wheel of the train [m] (a_1 = 0).
    dof_names : tuple of str
        Name of each DOF (``body1.z``, ``body1.pitch``, ``bogie1.z`` ..., ``wheel3.z``).
    gravity_load : ndarray, shape (N,)
        Weight on each DOF, downward positive [N] (zero on pitch DOFs).
    """

    M: np.ndarray
    B: np.ndarray
    K: np.ndarray
    wheel_dofs: np.ndarray
    wheel_positions: np.ndarray
    dof_names: tuple[str, ...]
    gravity_load: np.ndarray

    @property
    def n_dof(self) -> int:
        """Number of DOFs N."""
        return self.M.shape[0]


class _Builder:
    """Assemble M, K, B from masses and spring-dampers whose elongation is d . q."""

    def __init__(self) -> None:
        self.names: list[str] = []
        self.mass: list[float] = []
        self.trans: list[bool] = []
        self.springs: list[tuple[dict[int, float], float, float]] = []

    def dof(self, name: str, mass: float, translational: bool = True) -> int:
        self.names.append(name)
        self.mass.append(mass)
        self.trans.append(translational)
        return len(self.names) - 1

    def spring(self, d: dict[int, float], k: float, c: float) -> None:
        self.springs.append((d, k, c))

    def build(self, wheels: list[int], positions: list[float]) -> VehicleMatrices:
        n = len(self.names)
        K = np.zeros((n, n))
        B = np.zeros((n, n))
        for d, k, c in self.springs:
            v = np.zeros(n)
            for i, w in d.items():
                v[i] += w
            K += k * np.outer(v, v)
            B += c * np.outer(v, v)
        m = np.asarray(self.mass)
        grav = np.where(self.trans, m * G_ACCEL, 0.0)
        return VehicleMatrices(
            M=np.diag(m),
            B=B,
            K=K,
            wheel_dofs=np.asarray(wheels, dtype=int),
            wheel_positions=np.asarray(positions, dtype=float),
            dof_names=tuple(self.names),
            gravity_load=grav,
        )


def vehicle_matrices(vehicle: OneAxleVehicle | TwoAxleVehicle | FourAxleBogieVehicle,
                     tag: str = "1") -> VehicleMatrices:
    """Matrices of one vehicle (eq. 2.4), wheels numbered from the leading one.

    Parameters
    ----------
    vehicle : OneAxleVehicle, TwoAxleVehicle or FourAxleBogieVehicle
        Vehicle section of a scenario (SI, per rail).
    tag : str
        Suffix for the DOF names.
    """
    b = _Builder()
    pr = vehicle.primary
    if vehicle.type == "one_axle":
        zc = b.dof(f"body{tag}.z", vehicle.body_mass)
        zb = b.dof(f"bogie{tag}.z", vehicle.bogie_mass)
        zw = b.dof(f"wheel{tag}_1.z", vehicle.axle_mass)
        b.spring({zc: 1.0, zb: -1.0}, vehicle.secondary.stiffness, vehicle.secondary.damping)
        b.spring({zb: 1.0, zw: -1.0}, pr.stiffness, pr.damping)
        return b.build([zw], [0.0])
    if vehicle.type == "two_axle":
        zc = b.dof(f"body{tag}.z", vehicle.body_mass)
        tc = b.dof(f"body{tag}.pitch", vehicle.body_pitch_inertia, translational=False)
        xs = [0.5 * vehicle.axle_base, -0.5 * vehicle.axle_base]
        wheels: list[int] = []
        for i, x in enumerate(xs, start=1):
            zw = b.dof(f"wheel{tag}_{i}.z", vehicle.axle_mass)
            b.spring({zc: 1.0, tc: x, zw: -1.0}, pr.stiffness, pr.damping)
            wheels.append(zw)
        return b.build(wheels, [xs[0] - x for x in xs])
    # four axles on two bogies
    se = vehicle.secondary
    zc = b.dof(f"body{tag}.z", vehicle.body_mass)
    tc = b.dof(f"body{tag}.pitch", vehicle.body_pitch_inertia, translational=False)
    wheels = []
    xw: list[float] = []
    k = 0
    for j, xb in enumerate((0.5 * vehicle.bogie_base, -0.5 * vehicle.bogie_base), start=1):
        zb = b.dof(f"bogie{tag}_{j}.z", vehicle.bogie_mass)
        tb = b.dof(f"bogie{tag}_{j}.pitch", vehicle.bogie_pitch_inertia, translational=False)
        b.spring({zc: 1.0, tc: xb, zb: -1.0}, se.stiffness, se.damping)
        for xa in (0.5 * vehicle.axle_base, -0.5 * vehicle.axle_base):
            k += 1
            zw = b.dof(f"wheel{tag}_{k}.z", vehicle.axle_mass)
            b.spring({zb: 1.0, tb: xa, zw: -1.0}, pr.stiffness, pr.damping)
            wheels.append(zw)
            xw.append(xb + xa)
    # wheels must be in running order (leading first)
    order = np.argsort(-np.asarray(xw), kind="stable")
    wheels = [wheels[i] for i in order]
    xw = [xw[i] for i in order]
    return b.build(wheels, [xw[0] - x for x in xw])


def train_matrices(scenario: Scenario) -> VehicleMatrices:
    """Block-diagonal matrices of all vehicles of a scenario, wheels in running order.

    The first wheel of each following vehicle stands ``gap`` [m] behind the last wheel of the
    vehicle before it.
    """
    parts: list[tuple[VehicleMatrices, float]] = []
    offset = 0.0
    for i, (veh, gap) in enumerate(scenario.vehicles(), start=1):
        vm = vehicle_matrices(veh, tag=str(i))
        if parts:
            offset = offset + gap
        parts.append((vm, offset))
        offset = offset + float(vm.wheel_positions[-1])
    if len(parts) == 1:
        return parts[0][0]
    M = scipy.linalg.block_diag(*[p.M for p, _ in parts])
    B = scipy.linalg.block_diag(*[p.B for p, _ in parts])
    K = scipy.linalg.block_diag(*[p.K for p, _ in parts])
    wd: list[int] = []
    wp: list[float] = []
    names: list[str] = []
    grav: list[np.ndarray] = []
    base = 0
    for vm, off in parts:
        wd.extend((vm.wheel_dofs + base).tolist())
        wp.extend((vm.wheel_positions + off).tolist())
        names.extend(vm.dof_names)
        grav.append(vm.gravity_load)
        base += vm.n_dof
    return VehicleMatrices(M, B, K, np.asarray(wd), np.asarray(wp), tuple(names),
                           np.concatenate(grav))


def static_wheel_loads(scenario_or_matrices: Scenario | VehicleMatrices) -> np.ndarray:
    """Static wheel loads [N] from the vehicles' weight (wheels held at the rail level).

    Solves the static equilibrium of the sprung DOFs with the wheels fixed and returns the
    reaction of the rail on each wheel (positive in compression), leading wheel first.
    """
    vm = (
        train_matrices(scenario_or_matrices)
        if isinstance(scenario_or_matrices, Scenario)
        else scenario_or_matrices
    )
    w = vm.wheel_dofs
    o = np.setdiff1d(np.arange(vm.n_dof), w)
    q_o = np.linalg.solve(vm.K[np.ix_(o, o)], vm.gravity_load[o])
    return vm.gravity_load[w] - vm.K[np.ix_(w, o)] @ q_o


def contact_static_loads(scenario: Scenario, vm: VehicleMatrices | None = None) -> np.ndarray:
    """Static wheel loads [N] the contact is linearised about.

    ``contact.static_load`` if given, else the weight share of :func:`static_wheel_loads`
    (:func:`frequency.contact.linearisation_loads`).
    """
    vm = train_matrices(scenario) if vm is None else vm
    return _contact.linearisation_loads(scenario.contact, static_wheel_loads(vm))


def wheel_receptance(vm: VehicleMatrices, omega: np.ndarray) -> np.ndarray:
    """Receptance matrix of the wheel centres (eq. 2.5), vectorised over frequency.

    Parameters
    ----------
    vm : VehicleMatrices
        Vehicle or train matrices.
    omega : array_like, shape (nf,)
        Angular frequencies [rad/s], > 0 (the free-floating vehicle is singular at 0).

    Returns
    -------
    ndarray, shape (nf, p, p), complex
        Displacement of wheel i per unit downward force on wheel j [m/N].
    """
    w = np.asarray(omega, dtype=float)[:, None, None]
    blocks = _uncoupled_blocks(vm)
    if len(blocks) == 1:
        return _block_receptance(vm.M, vm.B, vm.K, vm.wheel_dofs, w)
    p = vm.wheel_dofs.size
    out = np.zeros((w.shape[0], p, p), dtype=complex)
    done: list[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]] = []
    for dofs in blocks:  # the vehicles of a train are uncoupled: one small solve each
        mine = np.flatnonzero(np.isin(vm.wheel_dofs, dofs))
        ix = np.ix_(dofs, dofs)
        Mb, Bb, Kb = vm.M[ix], vm.B[ix], vm.K[ix]
        local = np.searchsorted(dofs, vm.wheel_dofs[mine])
        for M0, B0, K0, loc0, X0 in done:  # identical vehicles (a rake of wagons): solved once
            if (M0.shape == Mb.shape and np.array_equal(loc0, local) and np.array_equal(M0, Mb)
                    and np.array_equal(B0, Bb) and np.array_equal(K0, Kb)):
                X = X0
                break
        else:
            X = _block_receptance(Mb, Bb, Kb, local, w)
            done.append((Mb, Bb, Kb, local, X))
        out[:, mine[:, None], mine[None, :]] = X
    return out


def _block_receptance(M: np.ndarray, B: np.ndarray, K: np.ndarray, wheel_dofs: np.ndarray,
                      w: np.ndarray) -> np.ndarray:
    """Receptance (nf, p, p) at ``wheel_dofs`` of one vehicle's (K + i w B - w^2 M) [m/N].

    ``w`` (nf, 1, 1) [rad/s]. By the vehicle's modes (:func:`_modal_receptance`) when they
    reproduce the direct solve at a few check frequencies to ``_MODAL_RTOL``, else (or for a
    handful of frequencies) by the direct solve (:func:`_direct_receptance`).
    """
    om = w[:, 0, 0]
    if om.size > _MODAL_MIN_FREQS:
        modal = _modal_receptance(M, B, K, wheel_dofs)
        if modal is not None:
            idx = np.unique(np.linspace(0, om.size - 1, 5).round().astype(int))
            ref = _direct_receptance(M, B, K, wheel_dofs, w[idx])
            if np.max(np.abs(modal(om[idx]) - ref)) <= _MODAL_RTOL * np.max(np.abs(ref)):
                return modal(om)
    return _direct_receptance(M, B, K, wheel_dofs, w)


#: the modal receptance is used when it matches the direct solve to this [-]
_MODAL_RTOL = 1e-12
#: fewer frequencies than this are solved directly [-]
_MODAL_MIN_FREQS = 32


def _direct_receptance(M: np.ndarray, B: np.ndarray, K: np.ndarray, wheel_dofs: np.ndarray,
                       w: np.ndarray) -> np.ndarray:
    """:func:`_block_receptance` by one LAPACK solve per frequency.

    The dynamic stiffness is built by its real and imaginary parts (the same numbers as the
    complex expression, one temporary fewer).
    """
    D = np.empty(w.shape[:1] + K.shape, dtype=complex)
    D.real = K[None] - w**2 * M[None]
    D.imag = w * B[None]
    E = np.zeros((K.shape[0], wheel_dofs.size))
    E[wheel_dofs, np.arange(wheel_dofs.size)] = 1.0
    X = np.linalg.solve(D, np.broadcast_to(E, D.shape[:1] + E.shape))
    return X[:, wheel_dofs, :]


def _modal_receptance(M: np.ndarray, B: np.ndarray, K: np.ndarray, wheel_dofs: np.ndarray
                      ) -> Callable[[np.ndarray], np.ndarray] | None:
    """The wheel receptance as a sum over the vehicle's modes, a function of w [rad/s].

    With M = L L^T and y = L^T q the system is (Kt + i w Bt - w^2 I) y = L^-1 f. The rigid-body
    modes (null space of Kt, also of Bt: dampers act between bodies) contribute U0 U0^T / (i w)^2;
    the flexible ones (lam^2 I + lam B1 + K1)^-1 = [I 0] (lam I - S)^-1 [0; I] with the
    companion matrix S = [[0, I], [-K1, -B1]] = V diag(lam_k) V^-1 (Tisseur & Meerbergen 2001,
    SIAM Rev. 43, 235-286, section 3.4), lam = i w: a sum over the 2m eigenvalues, one matrix
    product over frequency instead of a solve per frequency (repeated eigenvalues of
    symmetric bogies are fine as long as V is invertible; the caller checks the result).
    None when M is not positive definite or a rigid-body mode is damped.
    """
    try:
        L = np.linalg.cholesky(M)
    except np.linalg.LinAlgError:
        return None
    Li = np.linalg.inv(L)
    Kt = Li @ K @ Li.T
    Bt = Li @ B @ Li.T
    ev, U = np.linalg.eigh(0.5 * (Kt + Kt.T))
    rigid = np.abs(ev) <= 1e-10 * np.max(np.abs(ev))
    U0, U1 = U[:, rigid], U[:, ~rigid]
    if np.max(np.abs(Bt @ U0), initial=0.0) > 1e-10 * np.max(np.abs(Bt)):
        return None
    m = U1.shape[1]
    B1 = U1.T @ Bt @ U1
    S = np.block([[np.zeros((m, m)), np.eye(m)], [-np.diag(ev[~rigid]), -B1]])
    lam, V = np.linalg.eig(S)
    Vi = np.linalg.inv(V)
    P = Li.T[wheel_dofs]                      # wheel rows of L^-T
    W0 = P @ U0                               # (p, r)
    left = P @ U1 @ V[:m]                     # (p, 2m)
    right = Vi[:, m:] @ (P @ U1).T            # (2m, p)
    p = wheel_dofs.size
    R0 = (W0 @ W0.T).ravel()
    R = (left.T[:, :, None] * right[:, None, :]).reshape(2 * m, p * p)

    def receptance(omega: np.ndarray) -> np.ndarray:
        s = 1j * np.asarray(omega, dtype=float)
        out = (1.0 / (s[:, None] - lam[None, :])) @ R
        out += (1.0 / s**2)[:, None] * R0[None, :]
        return out.reshape(s.size, p, p)

    return receptance


def _uncoupled_blocks(vm: VehicleMatrices) -> list[np.ndarray]:
    """Consecutive DOF ranges not coupled by M, B or K: the vehicles of a train.

    The train's matrices are block diagonal (:func:`train_matrices`); a split after DOF k is a
    block boundary when no entry couples DOFs <= k with DOFs > k.
    """
    coupled = (vm.M != 0) | (vm.B != 0) | (vm.K != 0)
    coupled = coupled | coupled.T
    n = coupled.shape[0]
    # rows reach their last coupled column; a boundary after k when no row <= k reaches past k
    last = np.where(coupled.any(axis=1), n - 1 - np.argmax(coupled[:, ::-1], axis=1), 0)
    reach = np.maximum.accumulate(np.maximum(last, np.arange(n)))
    ends = np.flatnonzero(reach == np.arange(n))
    starts = np.concatenate([[0], ends[:-1] + 1])
    return [np.arange(a, b + 1) for a, b in zip(starts, ends)]


def wheel_radii(scenario: Scenario) -> np.ndarray:
    """Rolling radius of every wheel of the train [m], in running order (leading first).

    Each vehicle's ``wheel_radius`` for each of its wheels (one, two or four, as built by
    :func:`vehicle_matrices`).
    """
    return np.concatenate([np.full(vehicle_matrices(veh).wheel_dofs.size, veh.wheel_radius)
                           for veh, _ in scenario.vehicles()])
