"""Track assembly: FE rail + railpads + sleepers + ballast as one sparse linear system.

The whole track is linear, so it is assembled here (scipy only) into one set of sparse matrices
``M q'' + D q' + K q = f`` over the coordinates ``q = [rail (2 per node), sleeper layer]``; the
Exudyn model (:mod:`railmbs.model`) hands them to a single ``ObjectGenericODE2``.

Sleepers (both support kinds use the same sleeper matrices as ``frequency/``):
:func:`frequency.sleeper.ritz_matrices` gives ``K, C, M`` (n x n) and the rail-seat vector ``seat``
of a half sleeper in generalised coordinates alpha, with the receptance per rail-seat force
``W2 = seat @ inv(K + i w C - w^2 M) @ seat``. A ``rigid`` sleeper is n = 1 (half-sleeper mass plus
participating ballast mass on the ballast spring-damper). A ``ritz_beam`` sleeper is represented by
its n + 1 Ritz generalised coordinates (constant plus symmetric sine modes, eq. 2.1-2.2), i.e. the
sleeper's flexural dynamics including the ballast mass layer mu2 and the Pasternak foundation; the
rail-seat deflection is v2 = seat @ alpha and the force into the ground is
Q2 = ground_force @ alpha + ground_force_damping @ alpha'.

``support = "discrete"``: one sleeper per spacing d at a rail node; railpad spring k1 and damper b1
(per rail seat) in parallel between the rail node and the rail seat ``seat @ alpha``.

``support = "continuous"``: the distributed foundation of ``frequency/`` (railpad per metre
k1* = k1 + i w b1 in series with the sleeper layer, k_eff = k1* / (1 + k1* d W2)), discretised
consistently: a sleeper-layer field alpha(x) (the generalised coordinates of an equivalent sleeper
carrying Q1 = d q1, q1 the pad force per metre) interpolated linearly between the rail nodes, with
the layer's matrices (K, C, M) / d per metre, and the pad energy 1/2 int k1 (w - seat . alpha)^2 dx
integrated with the rail's own shape functions (4-point Gauss). A lumped (nodal) foundation would
act like supports at every node and excite the wheel at v / le (measured: a 0.2 % ripple of the
static force, larger than a 10 um roughness response).

End zones: viscous dashpots to ground on the rail deflection, per metre
c(x) = c_end (1 - s / L_end)^2 for a distance s < L_end from either end, absorbing waves that would
otherwise reflect from the free rail ends.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import scipy.sparse as sp

from frequency import foundation as _foundation
from frequency.sleeper import ritz_matrices
from railmbs.rail_fe import (RailProperties, assemble_rail, hermite, hermite_curvature,
                             shear_parameter)

if TYPE_CHECKING:
    from frequency.scenario import Scenario
    from numpy.typing import ArrayLike

__all__ = ["TrackModel", "build_track", "static_foundation_stiffness"]


@dataclass
class TrackModel:
    """Assembled track.

    Attributes
    ----------
    x_nodes : ndarray, shape (n_nodes,)
        Rail node coordinates [m], from 0 to the track length.
    le : float
        Element length [m].
    phi : float
        Shear parameter of the elements [-] (0 for Euler/Rayleigh).
    support : str
        ``discrete`` or ``continuous``.
    n_rail : int
        Number of rail coordinates (2 per node).
    seat_node : ndarray of int, shape (n_s,)
        Rail node of each sleeper (discrete) or sleeper-layer element (continuous).
    seat_x : ndarray, shape (n_s,)
        Their coordinates [m].
    n_alpha : int
        Generalised coordinates per sleeper [-].
    seat, ground_force, ground_force_damping : ndarray, shape (n_alpha,)
        Sleeper read-out vectors [-, N/m, N s/m] (per equivalent sleeper).
    pad_k, pad_c : ndarray, shape (n_s,)
        Railpad stiffness [N/m] and damping [N s/m] of each seat element.
    q1_scale : ndarray, shape (n_s,)
        Factor from the element's pad force to the force per rail seat Q1 [-] (1 for discrete,
        d / L_j for continuous).
    M, K, D : scipy.sparse.csr_matrix
        Track matrices over all track coordinates.
    spacing : float
        Sleeper spacing d [m].
    end_zone : float
        Length of the damped end zones [m].
    """

    x_nodes: np.ndarray
    le: float
    phi: float
    support: str
    n_rail: int
    seat_node: np.ndarray
    seat_x: np.ndarray
    n_alpha: int
    seat: np.ndarray
    ground_force: np.ndarray
    ground_force_damping: np.ndarray
    pad_k: np.ndarray
    pad_c: np.ndarray
    q1_scale: np.ndarray
    M: sp.csr_matrix
    K: sp.csr_matrix
    D: sp.csr_matrix
    spacing: float
    end_zone: float

    @property
    def n_coords(self) -> int:
        """Total number of track coordinates."""
        return self.M.shape[0]

    @property
    def length(self) -> float:
        """Track length [m]."""
        return float(self.x_nodes[-1])

    def alpha_index(self, i: int | np.ndarray) -> np.ndarray:
        """Indices (in the track coordinates) of the sleeper coordinates of seat element(s) i."""
        i = np.atleast_1d(i)
        return self.n_rail + self.n_alpha * i[:, None] + np.arange(self.n_alpha)[None, :]

    def shape(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Element rail coordinate indices (..., 4) and shape functions (..., 4) at ``x`` [m]."""
        x = np.asarray(x, dtype=float)
        e = np.clip(np.floor(x / self.le).astype(int), 0, self.x_nodes.size - 2)
        xi = (x - e * self.le) / self.le
        idx = 2 * e[..., None] + np.arange(4)
        return idx, hermite(xi, self.le, self.phi)

    def curvature(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Element rail coordinate indices (..., 4) and curvature functions (..., 4) at ``x``.

        The same element as :meth:`shape`; kappa = B . q_e [1/m] (:func:`hermite_curvature`).
        """
        x = np.asarray(x, dtype=float)
        e = np.clip(np.floor(x / self.le).astype(int), 0, self.x_nodes.size - 2)
        xi = (x - e * self.le) / self.le
        idx = 2 * e[..., None] + np.arange(4)
        return idx, hermite_curvature(xi, self.le, self.phi)


def static_foundation_stiffness(scenario: Scenario) -> float:
    """Static stiffness of the continuous foundation per metre of rail, k_eff(0) [N/m^2].

    The support law of :func:`frequency.foundation.static_stiffness` for the scenario's track.
    """
    return _foundation.static_stiffness(scenario.track)


def build_track(
    scenario: Scenario,
    props: RailProperties,
    length: float,
    le: float,
    end_zone: float,
    end_damping: float,
    sleeper_shift: float = 0.0,
) -> TrackModel:
    """Assemble the track matrices.

    Parameters
    ----------
    scenario : Scenario
        Uses ``track`` (railpad, sleeper, ballast, support).
    props : RailProperties
        FE rail properties.
    length : float
        Track length [m] (rounded up to whole elements, and whole spacings when discrete).
    le : float
        Target element length [m]; for a discrete support the spacing is divided into an integer
        number of elements.
    end_zone : float
        Length of each damped end zone [m].
    end_damping : float
        Peak dashpot per metre of rail c_end at the very ends [N s/m^2].
    sleeper_shift : float, optional
        Coordinate of the first sleeper modulo the spacing [m] (discrete support).
    """
    tr = scenario.track
    d = float(tr.sleeper.spacing)
    rz = ritz_matrices(tr)
    k_seat, c_seat = tr.railpad.per_seat(d)
    if tr.support == "discrete":
        n_sub = max(1, int(np.ceil(d / le - 1e-9)))
        le = d / n_sub
    n_el = int(np.ceil(length / le - 1e-9))
    x = le * np.arange(n_el + 1)
    Kr, Mr = assemble_rail(props, n_el, le)
    n_rail = Kr.shape[0]

    if tr.support == "discrete":
        shift = sleeper_shift % d
        first = int(round(shift / le))
        if abs(shift - first * le) > 1e-6 * le:
            # sleepers sit on nodes: make_plan shifts the track so that they can (issue 11);
            # a position between nodes is refused rather than snapped
            raise ValueError(
                f"track.discrete.wheel_offset: a sleeper at {sleeper_shift:.6g} m is not on a "
                f"rail node (element length {le:.6g} m)")
        first %= n_sub
        seat_node = np.arange(first, n_el + 1, n_sub)
        pad_k = np.full(seat_node.size, k_seat)
        pad_c = np.full(seat_node.size, c_seat)
        scale_mat = np.ones(seat_node.size)
        q1_scale = np.ones(seat_node.size)
    else:
        seat_node = np.arange(n_el + 1)
        trib = np.full(n_el + 1, le)
        trib[[0, -1]] = 0.5 * le
        pad_k = k_seat / d * trib
        pad_c = c_seat / d * trib
        scale_mat = trib / d
        q1_scale = d / trib
    n_s = seat_node.size
    na = rz.n
    n = n_rail + n_s * na

    rows, cols, kv, cv, mv = [], [], [], [], []

    def add(r: ArrayLike, c: ArrayLike, k: ArrayLike, cc: ArrayLike, m: ArrayLike) -> None:
        rows.append(np.ravel(r))
        cols.append(np.ravel(c))
        kv.append(np.ravel(k))
        cv.append(np.ravel(cc))
        mv.append(np.ravel(m))

    if tr.support == "discrete":
        # railpads: [w_node, alpha] with the coupling vector g = [1, -seat]
        g = np.concatenate([[1.0], -rz.seat])
        G = np.outer(g, g)
        s_idx = np.arange(n_s)
        loc = np.concatenate([2 * seat_node[:, None],
                              n_rail + na * s_idx[:, None] + np.arange(na)], axis=1)
        R = np.repeat(loc, 1 + na, axis=1)
        C = np.tile(loc, (1, 1 + na))
        add(R, C, pad_k[:, None] * G.ravel(), pad_c[:, None] * G.ravel(), 0.0 * R)
        # sleepers (generalised coordinates)
        aloc = n_rail + na * s_idx[:, None] + np.arange(na)
        Ra = np.repeat(aloc, na, axis=1)
        Ca = np.tile(aloc, (1, na))
        add(Ra, Ca, scale_mat[:, None] * rz.K.ravel(), scale_mat[:, None] * rz.C.ravel(),
            scale_mat[:, None] * rz.M.ravel())
    else:
        # consistent distributed foundation: pad energy 1/2 int k1 (w - seat . alpha(x))^2 dx with
        # w cubic (rail element) and alpha(x) linear between the nodes; sleeper layer with the
        # consistent linear matrix (le/6)[[2,1],[1,2]] (x) (K, C, M)/d
        k1, b1 = k_seat / d, c_seat / d
        xg, wg = np.polynomial.legendre.leggauss(4)
        xi = 0.5 * (xg + 1.0)
        wq = 0.5 * wg * le
        NH = hermite(xi, le, shear_parameter(props, le))  # (4, 4)
        Gm = np.concatenate([NH, -(1 - xi)[:, None] * rz.seat[None, :],
                             -xi[:, None] * rz.seat[None, :]], axis=1)  # (ng, 4 + 2 na)
        Pe = (Gm * wq[:, None]).T @ Gm
        Lm = le / 6.0 * np.array([[2.0, 1.0], [1.0, 2.0]])
        e = np.arange(n_el)
        loc = np.concatenate([2 * e[:, None] + np.arange(4),
                              n_rail + na * e[:, None] + np.arange(na),
                              n_rail + na * (e[:, None] + 1) + np.arange(na)], axis=1)
        m = loc.shape[1]
        R = np.repeat(loc, m, axis=1)
        C = np.tile(loc, (1, m))
        add(R, C, np.tile(k1 * Pe.ravel(), n_el), np.tile(b1 * Pe.ravel(), n_el), 0.0 * R)
        aloc = np.concatenate([n_rail + na * e[:, None] + np.arange(na),
                               n_rail + na * (e[:, None] + 1) + np.arange(na)], axis=1)
        Ra = np.repeat(aloc, 2 * na, axis=1)
        Ca = np.tile(aloc, (1, 2 * na))
        add(Ra, Ca, np.tile(np.kron(Lm, rz.K / d).ravel(), n_el),
            np.tile(np.kron(Lm, rz.C / d).ravel(), n_el),
            np.tile(np.kron(Lm, rz.M / d).ravel(), n_el))
    # end-zone dashpots on the rail deflection
    trib_all = np.full(n_el + 1, le)
    trib_all[[0, -1]] = 0.5 * le
    s = np.minimum(x, x[-1] - x)
    ce = np.where(s < end_zone, end_damping * (1.0 - s / max(end_zone, 1e-12)) ** 2, 0.0) * trib_all
    nz = np.nonzero(ce)[0]
    add(2 * nz, 2 * nz, 0.0 * ce[nz], ce[nz], 0.0 * ce[nz])

    r = np.concatenate(rows)
    c = np.concatenate(cols)
    Kt = sp.coo_matrix((np.concatenate(kv), (r, c)), shape=(n, n)).tocsr()
    Dt = sp.coo_matrix((np.concatenate(cv), (r, c)), shape=(n, n)).tocsr()
    Mt = sp.coo_matrix((np.concatenate(mv), (r, c)), shape=(n, n)).tocsr()
    pad = sp.csr_matrix((n - n_rail, n - n_rail))
    Kt = Kt + sp.block_diag([Kr, pad], format="csr")
    Mt = Mt + sp.block_diag([Mr, pad], format="csr")
    for A in (Kt, Dt, Mt):
        A.eliminate_zeros()
        A.sort_indices()
    return TrackModel(
        x_nodes=x, le=le, phi=shear_parameter(props, le), support=tr.support, n_rail=n_rail,
        seat_node=seat_node, seat_x=x[seat_node], n_alpha=na, seat=rz.seat.copy(),
        ground_force=rz.ground_force.copy(), ground_force_damping=rz.ground_force_damping.copy(),
        pad_k=pad_k, pad_c=pad_c, q1_scale=q1_scale, M=Mt, K=Kt, D=Dt, spacing=d,
        end_zone=end_zone,
    )
