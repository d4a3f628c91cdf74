"""Moving wheel-rail contact: user functions of one Exudyn ``ObjectGenericODE2`` contact object.

Physics. For wheel j at x_j(t) = x0_j + v t (x0_j in the static solve) in rail element e with local
coordinate xi:

* rail deflection at the contact w_j = N(xi) . q_e (the element's deflection shape functions,
  :func:`railmbs.rail_fe.hermite`);
* compression p_j = z_j - w_j + r_j(t) (z wheel, w rail, both positive downward; r roughness plus
  defects, positive upward);
* force, positive in compression: Hertz F = kH max(p, 0)^1.5 (loss of contact is F = 0), or linear
  F = Q0 + k_lin (p - p0) about the static load Q0 (p0 = (Q0/kH)^(2/3)), which may go into tension;
* generalised forces: -F on the wheel DOF and +F N on the element's four rail coordinates, i.e. the
  virtual work F (delta w - delta z) of the contact force: work-consistent with the FE rail.
* the element's local solution: the interpolated deflection N . q_e misses the kink of the rail
  under the load, i.e. the deflection of the element clamped at its nodes under F,
  c(xi) F (:func:`railmbs.rail_fe.local_compliance`, L^3 xi^3 (1 - xi)^3 / 3 EI for the Euler
  beam plus shear for the Timoshenko one). Without it the rail under the wheel is stiffer inside
  the element than at its nodes, a parametric excitation at v / l_e that lands on a
  sleeper-passing harmonic (l_e = d / m: the 3rd harmonic of Q 6x too large at 20 m/s). The
  rail deflection at the contact is w = N . q_e + c(xi) F and the compression
  p = z - N . q_e + r - c F: the law is solved for F with the local compliance in series (for
  Hertz, s = sqrt(p) from s^2 + c kH s^3 = delta by Newton, 2 iterations from the first-order
  guess; linear: F = (Q0 + k (delta - p0)) / (1 + k c)), and dF/d delta = k / (1 + k c).

The Jacobian (``jacobianUserFunction``) is the 5 x 5 block k_j g g^T per wheel, g = [1, -N],
k_j = dF/dp, as sparse triplets (Exudyn's sign: J_user = -fODE2 df/dq). r_j(t) is interpolated
linearly in t from the plan's table at t_n = n h (user functions are called at t_{n+1}).

Sliding node set (performance). Exudyn hands a Python user function its object's coordinates
as Python lists, so the cost of a call grows with the object's size (measured ~0.1 us per
coordinate and call, i.e. ~60 us for a contact object spanning a 60 m rail, far more than the
contact law). The rail therefore has small Exudyn nodes and the whole train has one contact
object over [vehicle node, the rail nodes holding the FE nodes e_j, e_j + 1, e_j + 2 of the element
e_j under each wheel j when the step starts] (the third FE node serves the look-ahead of the
averaged Jacobian, at most one element). An Exudyn rail node holds ``block`` consecutive FE nodes
(:data:`railmbs.model.RAIL_BLOCK`): with one FE node per Exudyn node, Exudyn's per-node work in
every residual (gathering the track object's coordinates node by node) was ~20 % of the cost of
a step of the whole model without contact; blocks of 4 cut the step of the 10-DOF car on 60 m by
~10 % (same numbers, bitwise), for 2 blocks (16 coordinates) instead of 3 nodes (6) per wheel
in the contact object. When a wheel enters the next element,
the pre-step function of :mod:`railmbs.simulate` gives the object its new nodes
(``nodeNumbers``, then ``AssembleLTGLists``: ~40 us for the 1612 coordinates of the 10-DOF car on
60 m, once per element crossing, i.e. < 1 us per step; Exudyn accepts it between steps, the
Jacobian is assembled from triplets every update). One Python call per evaluation serves the
whole train, on N + 4 p ``block`` coordinates (74 for four wheels on the 10-DOF vehicle,
N + 6 p = 34 with ``block = 1``).
"""
from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np

from railmbs.rail_fe import local_compliance

if TYPE_CHECKING:
    from railmbs.plan import PassagePlan
    from railmbs.track_assembly import TrackModel

#: object coordinates handed to a user function: Exudyn declares ndarray and passes a list
Coordinates = Sequence[float] | np.ndarray


def hertz_series_root(dl: float, cl: float, kH: float) -> float:
    """Square root s = sqrt(p) of the Hertz approach with a compliance in series (scalar).

    For the compression ``dl > 0`` [m] without the local deflection, the local compliance ``cl``
    [m/N] and the Hertz constant ``kH`` [N/m^1.5]: p = dl - cl F with F = kH p^1.5, i.e.
    s^2 + a s^3 = dl with a = cl kH, from the first-order start s = sqrt(dl) (1 - a sqrt(dl) / 2)
    by two Newton steps (the iteration of :meth:`MovingContact.series_law`, written for scalars
    for the user functions: numpy on a few entries costs more than the whole evaluation).
    Then F = kH s^3 and dF/dp = 1.5 kH s. Accuracy (``tests/test_contact_series_root.py``):
    rounding for a sqrt(dl) <= 0.02 (the default mesh: cl <= 8.2e-13 m/N), p within 3e-8 at
    a sqrt(dl) = 0.17 (cl = 1e-10 m/N, about the coarsest element the plan accepts); not for
    a sqrt(dl) ~ 1 and above. Hertz (1882); Johnson, K. L. (1985), Contact Mechanics, section 4.2.
    """
    a = cl * kH
    s = dl ** 0.5
    s = s * (1.0 - 0.5 * a * s)
    s -= (s * s + a * s * s * s - dl) / (2.0 * s + 3.0 * a * s * s)
    s -= (s * s + a * s * s * s - dl) / (2.0 * s + 3.0 * a * s * s)
    return s


class ForceFunction(Protocol):
    """Exudyn's ``forceUserFunction`` of an ``ObjectGenericODE2``: generalised forces [N]."""

    def __call__(self, mbs: Any, t: float, itemNumber: int, q: Coordinates,
                 q_t: Coordinates) -> list[float]: ...


class JacobianFunction(Protocol):
    """Exudyn's ``jacobianUserFunction``: fODE2 df/dq + fODE2_t df/dq_t, a MatrixContainer."""

    def __call__(self, mbs: Any, t: float, itemNumber: int, q: Coordinates, q_t: Coordinates,
                 fODE2: float, fODE2_t: float) -> Any: ...


__all__ = ["MovingContact", "hertz_series_root"]


class MovingContact:
    """State and user functions of the moving contact.

    Parameters
    ----------
    plan : PassagePlan
        Wheel positions, contact constants and the roughness table.
    track : TrackModel
        Mesh (element length).
    wheel_dofs : ndarray of int, shape (p,)
        Wheel DOFs within the vehicle coordinates.
    n_vehicle : int
        Number of vehicle coordinates N (first in the contact object).
    local : bool, optional
        Include the element's local compliance under the load (default; False: the bare
        interpolated deflection, as before issue 11).
    exu : module, optional
        The exudyn module (for the Jacobian's MatrixContainer).
    block : int, optional
        FE nodes per Exudyn rail node (:data:`railmbs.model.RAIL_BLOCK`; 1: one node each).

    Attributes
    ----------
    nodes : list of int
        Rail node indices (sorted) the contact object spans now: FE nodes for ``block = 1``
        (3 p of them), else blocks of ``block`` consecutive FE nodes (2 p of them).
    loc : dict
        Rail FE node index -> local index of its deflection coordinate in the contact object.
    n : int
        Coordinates of the contact object, N + 6 p (``block = 1``) or N + 4 p ``block``.
    """

    def __init__(self, plan: PassagePlan, track: TrackModel, wheel_dofs: np.ndarray,
                 n_vehicle: int, local: bool = True, exu: Any = None, block: int = 1) -> None:
        self.x0 = np.asarray(plan.x0, dtype=float)
        self.speed = float(plan.speed)
        self.moving = False  # False: static solve (speed 0, r at t = 0)
        self.le = float(track.le)
        self.inv_le = 1.0 / self.le
        self.phi = float(track.phi)
        self.n_el = track.x_nodes.size - 1
        self.nv = int(n_vehicle)
        self.wz = np.asarray(wheel_dofs, dtype=int)
        self.p = self.wz.size
        self.kH = np.asarray(plan.kH, dtype=float)
        self.klin = np.asarray(plan.k_lin, dtype=float)
        self.Q0 = np.asarray(plan.static_loads, dtype=float)
        self.p0 = np.asarray(plan.p_static, dtype=float)
        self.linear = plan.contact == "linear"
        self.r_tab = np.asarray(plan.r_table, dtype=float)
        self.inv_h = 1.0 / plan.h
        self.n_tab = self.r_tab.shape[0] - 1
        self.calls_force = 0
        self.calls_jac = 0
        self.jac_span = 0.0  # look-ahead of the averaged Jacobian [m], set by the simulation
        self._exu: Any = exu  # the exudyn module (railmbs.model imports it; None: no Jacobian)
        # local compliance of the element under the load, tabulated in xi (linear interpolation)
        self.n_ctab = 1024
        rail = getattr(plan, "rail", None)  # without section properties: no local part
        self.c_tab = (local_compliance(rail, self.le, np.linspace(0.0, 1.0, self.n_ctab + 1))
                      if local and rail is not None else np.zeros(self.n_ctab + 1))
        self.n_nodes = self.n_el + 1
        self.block = int(block)
        if self.block < 1:
            raise ValueError(f"contact: block = {block} FE nodes per rail node, must be >= 1")
        self.n_blocks = -(-self.n_nodes // self.block)
        # rail nodes per wheel: the FE nodes e, e + 1, e + 2 lie in 3 single nodes or 2 blocks
        self.per_wheel = 3 if self.block == 1 else 2
        if self.n_blocks - (1 if self.n_nodes % self.block else 0) < self.per_wheel * self.p:
            raise ValueError("contact: the rail has fewer than 3 nodes per wheel")
        self.n = self.nv + 2 * self.block * self.per_wheel * self.p
        self._zero = [0.0] * self.n
        self.loc: dict[int, int] = {}
        self.nodes: list[int] = []
        self._base: tuple[int, ...] | None = None
        self._t_next = -math.inf  # no wheel changes its element before this time [s]
        self._version = 0  # counts the node sets (the force function's per-step cache)
        self._t_margin = 2.0 * float(plan.h)
        self._prepare_scalars()
        self.follow(0.0)

    def follow(self, t: float) -> bool:
        """Rail nodes of the elements under the wheels at time t; True if they changed.

        Wheel j needs the FE nodes e_j, e_j + 1 (its element) and e_j + 2 (the look-ahead of the
        averaged Jacobian), i.e. 3 rail nodes (``block = 1``) or the 2 blocks holding them;
        overlapping sets are padded with unused rail nodes to keep the same number. ``loc`` is
        updated in place (the user functions hold it). While moving, the call returns at once
        until ``2 h`` before the first wheel reaches the next element (the wheel positions are
        known in advance), so a call per step costs almost nothing.
        """
        if self.moving and t < self._t_next:
            return False
        vt = self.speed * t if self.moving else 0.0
        top = self.n_nodes - 3
        elems = []
        t_next = math.inf
        for x0 in self._x0:
            e = int((x0 + vt) * self.inv_le)
            e = 0 if e < 0 else (top if e > top else e)
            elems.append(e)
            if self.speed > 0.0 and e < top:
                t_next = min(t_next, ((e + 1) * self.le - x0) / self.speed)
        self._t_next = t_next - self._t_margin if self.moving else -math.inf
        base = tuple(elems)
        if base == self._base:
            return False
        self._base = base
        self._version += 1
        m = self.block
        need: set[int] = set()
        for e in base:
            need.update((e // m, (e + 2) // m) if m > 1 else (e, e + 1, e + 2))
        full = self.n_blocks - (1 if self.n_nodes % m else 0)  # padding: full blocks only
        free = (i for i in range(full) if i not in need)
        nodes = sorted(list(need) + [next(free)
                                     for _ in range(self.per_wheel * self.p - len(need))])
        self.nodes = nodes
        self.loc.clear()
        o = self.nv
        for b in nodes:
            for g in range(m * b, min(m * b + m, self.n_nodes)):
                self.loc[g] = o
                o += 2
        if o != self.n:  # a partial last block: another size
            self.n = o
            self._zero = [0.0] * o
        return True

    # ----------------------------------------------------------------------------- kinematics
    def positions(self, t: float) -> np.ndarray:
        """Wheel positions along the track at time t [m]."""
        return self.x0 + self.speed * t if self.moving else self.x0

    def law(self, pen: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Contact force [N] and its derivative dF/dp [N/m] for compressions ``pen`` [m]."""
        if self.linear:
            return self.Q0 + self.klin * (pen - self.p0), self.klin
        pp = np.maximum(pen, 0.0)
        s = np.sqrt(pp)
        return self.kH * pp * s, 1.5 * self.kH * s

    def compliance(self, xi: np.ndarray) -> np.ndarray:
        """Local compliance of the element under the load at ``xi`` [m/N] (tabulated)."""
        u = np.clip(np.asarray(xi, dtype=float), 0.0, 1.0) * self.n_ctab
        i = np.minimum(u.astype(int), self.n_ctab - 1)
        return self.c_tab[i] + (self.c_tab[i + 1] - self.c_tab[i]) * (u - i)

    def series_law(self, delta: np.ndarray, c: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Force [N] and dF/d delta [N/m] with the local compliance ``c`` [m/N] in series.

        ``delta = z - N . q_e + r`` [m] is the compression without the local deflection; the
        contact law holds for p = delta - c F (same iteration as the user functions).
        """
        delta = np.asarray(delta, dtype=float)
        c = np.broadcast_to(np.asarray(c, dtype=float), delta.shape)
        if self.linear:
            F = (self.Q0 + self.klin * (delta - self.p0)) / (1.0 + self.klin * c)
            return F, self.klin / (1.0 + self.klin * c)
        kH = np.broadcast_to(self.kH, delta.shape)
        d = np.maximum(delta, 0.0)
        s = np.sqrt(d)
        a = c * kH
        s = s * (1.0 - 0.5 * a * s)
        for _ in range(2):
            s = s - (s * s + a * s**3 - d) / (2.0 * s + 3.0 * a * s * s + 1e-300)
        s = np.where(delta > 0.0, s, 0.0)
        k = 1.5 * kH * s
        return kH * s**3, k / (1.0 + k * c)

    # ---------------------------------------------------------------------- user functions
    # Exudyn passes q as a Python list: converting it to numpy costs more than the whole
    # evaluation, so the user functions work on scalars (p is small) and touch only 5 entries of
    # q per wheel.
    def _prepare_scalars(self) -> None:
        self._x0 = self.x0.tolist()
        self._wz = self.wz.tolist()
        self._kH = self.kH.tolist()
        self._kl = self.klin.tolist()
        self._Q0 = self.Q0.tolist()
        self._p0 = self.p0.tolist()
        self._rows = self.r_tab.tolist()
        self._ct = self.c_tab.tolist()
        ph = self.phi
        c = 1.0 / (1.0 + ph)
        L = self.le
        # N_i(xi) = C[i][0] + C[i][1] xi + C[i][2] xi^2 + C[i][3] xi^3  (rail_fe.hermite)
        self._C = (
            (c * (1 + ph), -c * ph, -3 * c, 2 * c),
            (0.0, c * L * (1 + 0.5 * ph), -c * L * (2 + 0.5 * ph), c * L),
            (0.0, c * ph, 3 * c, -2 * c),
            (0.0, -0.5 * c * L * ph, -c * L * (1 - 0.5 * ph), c * L),
        )

    def _rough_list(self, t: float) -> list[float]:
        rows = self._rows
        if not self.moving:
            return rows[0]
        u = t * self.inv_h
        i = int(u)
        if i >= self.n_tab:
            return rows[-1]
        f = u - i
        a, b = rows[i], rows[i + 1]
        return [ai + (bi - ai) * f for ai, bi in zip(a, b)]

    def wheel_law(self, j: int, dl: float, cl: float) -> tuple[float, float]:
        """Force [N] and dF/d delta [N/m] of wheel ``j`` (scalars; :meth:`series_law`'s law).

        ``dl`` [m] the compression without the local deflection, ``cl`` [m/N] the element's
        local compliance under the wheel; linear (about the static point) or Hertz
        (:func:`hertz_series_root`), zero when the wheel has lost contact.
        """
        if self.linear:
            k = self._kl[j]
            return ((self._Q0[j] + k * (dl - self._p0[j])) / (1.0 + k * cl),
                    k / (1.0 + k * cl))
        if dl > 0.0:
            kH = self._kH[j]
            s = hertz_series_root(dl, cl, kH)
            k = 1.5 * kH * s
            return kH * s * s * s, k / (1.0 + k * cl)
        return 0.0, 0.0

    def _wheel(self, j: int, t: float, q: Coordinates, r: list[float], loc: dict[int, int]
               ) -> tuple[int, tuple[float, float, float, float], float, float]:
        """Local element base index, shape functions, force and dF/dp of wheel j."""
        x = self._x0[j] + self.speed * t if self.moving else self._x0[j]
        u = x * self.inv_le
        e = int(u)
        if e > self.n_el - 1:
            e = self.n_el - 1
        xi = u - e
        x2 = xi * xi
        x3 = x2 * xi
        C = self._C
        N0 = C[0][0] + C[0][1] * xi + C[0][2] * x2 + C[0][3] * x3
        N1 = C[1][1] * xi + C[1][2] * x2 + C[1][3] * x3
        N2 = C[2][1] * xi + C[2][2] * x2 + C[2][3] * x3
        N3 = C[3][1] * xi + C[3][2] * x2 + C[3][3] * x3
        b = loc[e]
        w = N0 * q[b] + N1 * q[b + 1] + N2 * q[b + 2] + N3 * q[b + 3]
        dl = q[self._wz[j]] - w + r[j]
        uc = xi * self.n_ctab
        ic = int(uc)
        if ic >= self.n_ctab:
            ic = self.n_ctab - 1
        ct = self._ct
        cl = ct[ic] + (ct[ic + 1] - ct[ic]) * (uc - ic)
        F, k = self.wheel_law(j, dl, cl)
        return b, (N0, N1, N2, N3), F, k

    def force_function(self) -> ForceFunction:
        """``forceUserFunction`` of the contact object: generalised forces on its coordinates.

        Written out for speed (one closure, locals only): the same kinematics and law as
        :meth:`_wheel`. Everything that depends on t only (element, shape functions, local
        compliance, roughness) is computed at the first call of a step and kept for Newton's
        further calls at the same t (and the same rail nodes): ~1.3 us per wheel at the first
        call, ~0.6 us at the others.
        """
        loc = self.loc
        wheels = list(zip(self._x0, self._wz, self._kH, self._kl, self._Q0, self._p0,
                          range(self.p)))
        (c00, c01, c02, c03), (_, c11, c12, c13), (_, c21, c22, c23), (_, c31, c32, c33) = \
            self._C
        inv_le, last, v, linear = self.inv_le, self.n_el - 1, self.speed, self.linear
        rough, stat = self._rough_list, self
        ct, nct = self._ct, self.n_ctab
        # per-step geometry of the last (t, node set): wheel dof, base index, N, c, r, law constants
        memo: list[Any] = [None, -1, []]

        def geometry(t: float) -> list[tuple[Any, ...]]:
            r = rough(t)
            vt = v * t if stat.moving else 0.0
            geo = []
            for x0, wz, kH, kl, Q0, p0, j in wheels:
                u = (x0 + vt) * inv_le
                e = int(u)
                if e > last:
                    e = last
                xi = u - e
                x2 = xi * xi
                x3 = x2 * xi
                uc = xi * nct
                ic = int(uc)
                if ic >= nct:
                    ic = nct - 1
                geo.append((wz, loc[e], c00 + c01 * xi + c02 * x2 + c03 * x3,
                            c11 * xi + c12 * x2 + c13 * x3, c21 * xi + c22 * x2 + c23 * x3,
                            c31 * xi + c32 * x2 + c33 * x3, r[j],
                            ct[ic] + (ct[ic + 1] - ct[ic]) * (uc - ic), kH, kl, Q0, p0))
            return geo

        def force(mbs: Any, t: float, itemNumber: int, q: Coordinates, q_t: Coordinates
                  ) -> list[float]:
            stat.calls_force += 1
            out = stat._zero[:]  # a list: item updates cost a fraction of numpy's
            if memo[0] == t and memo[1] == stat._version and stat.moving:
                geo = memo[2]
            else:
                geo = geometry(t)
                memo[0], memo[1], memo[2] = t, stat._version, geo
            for wz, b, N0, N1, N2, N3, rj, cl, kH, kl, Q0, p0 in geo:
                dl = q[wz] - (N0 * q[b] + N1 * q[b + 1] + N2 * q[b + 2] + N3 * q[b + 3]) + rj
                if linear:
                    F = (Q0 + kl * (dl - p0)) / (1.0 + kl * cl)
                elif dl > 0.0:
                    s = hertz_series_root(dl, cl, kH)
                    F = kH * s * s * s
                else:
                    continue
                out[wz] -= F
                out[b] += F * N0
                out[b + 1] += F * N1
                out[b + 2] += F * N2
                out[b + 3] += F * N3
            return out
        return force

    def jacobian_function(self) -> JacobianFunction:
        """``jacobianUserFunction`` of the contact object: fODE2 sum_j k_j g g^T, sparse triplets.

        With ``jac_span`` > 0 [m] the contact part is averaged (Simpson) over the positions the
        wheels will pass until the next requested update, x .. x + jac_span, instead of taken at x
        only: the stored Jacobian then stays a good iteration matrix for the whole interval.
        """
        loc = self.loc

        def jacobian(mbs: Any, t: float, itemNumber: int, q: Coordinates, q_t: Coordinates,
                     fODE2: float, fODE2_t: float) -> Any:
            self.calls_jac += 1
            r = self._rough_list(t)
            samples: tuple[tuple[float, float], ...]
            if self.jac_span > 0.0 and self.moving:
                dt = self.jac_span / self.speed
                samples = ((t, 1 / 6), (t + 0.5 * dt, 4 / 6), (t + dt, 1 / 6))
            else:
                samples = ((t, 1.0),)
            # per wheel the 7 coordinates [z, rail coordinates of the FE nodes e, e + 1, e + 2]
            # (the look-ahead reaches at most the next element, 2 local coordinates on); g of
            # each sample placed there
            ns = len(samples)
            G = [[0.0] * 7 for _ in range(self.p * ns)]
            K = [0.0] * (self.p * ns)
            idx = []
            i = 0
            for j in range(self.p):
                b0 = -1
                for ts, ws in samples:
                    b, N, _, kj = self._wheel(j, ts, q, r, loc)
                    if b0 < 0:
                        b0 = b
                    d = b - b0
                    if d not in (0, 2):
                        raise RuntimeError("contact Jacobian: look-ahead beyond the next element")
                    row = G[i]
                    row[0] = 1.0
                    row[1 + d], row[2 + d], row[3 + d], row[4 + d] = -N[0], -N[1], -N[2], -N[3]
                    K[i] = fODE2 * kj * ws
                    i += 1
                idx.append([self._wz[j]] + list(range(b0, b0 + 6)))
            g = np.array(G).reshape(self.p, ns, 7)
            w = np.array(K).reshape(self.p, ns)[:, :, None] * g  # (kk g_a)
            # sum over the samples in their order of (kk g_a) g_c, as accumulated before
            J = w[:, 0, :, None] * g[:, 0, None, :]
            for k in range(1, ns):
                J = J + w[:, k, :, None] * g[:, k, None, :]
            ix = np.array(idx, dtype=float)
            keep = J != 0.0
            arr = np.column_stack([np.broadcast_to(ix[:, :, None], J.shape)[keep],
                                   np.broadcast_to(ix[:, None, :], J.shape)[keep], J[keep]])
            mc = self._exu.MatrixContainer()
            mc.SetWithSparseMatrixCSR(self.n, self.n, arr, useDenseMatrix=False)
            return mc
        return jacobian
