"""Exact discrete-support rail: a chain of spectral bays, solved in O(nodes) per frequency.

The rail of :mod:`frequency.rail` (hinged at x = -L and x = L, point supports K_s(w) at the
sleepers x_s, unit loads at the wheels x_j) is cut at every sleeper, every wheel and both ends
into bays free of load. Each bay is represented exactly by its dynamic stiffness
(:func:`frequency.bay.dynamic_stiffness`, the spectral element of the Euler/Rayleigh beam; no
mode truncation). With two coordinates per node, u_i = [w_i, theta_i], the assembled dynamic
stiffness is block tridiagonal with 2 x 2 blocks,

    A_i = K_RR(bay i-1) + K_LL(bay i) + diag(K_s, 0) [at a sleeper],   B_i = K_LR(bay i),

and the hinged ends set w = 0 at the end nodes. It is solved by block Gaussian elimination
(block Thomas algorithm) vectorised over frequency: one Python step per node, each a few numpy
operations on (nf, 2, 2) and (nf, 2, p) arrays.

The Ritz solution of :func:`frequency.rail.rail_discrete` converges to this one as its number of
modes grows (cross-checked in ``tests/test_discrete_exact.py``). The bay stiffness is singular at
the clamped-clamped natural frequencies of the bay; a bay whose first such frequency lies below
``_CC_MARGIN`` times the highest frequency is split into equal sub-bays (extra free nodes), so the
elimination never meets one.

References
----------
.. [1] Banerjee, J. R. (1997). Dynamic stiffness formulation for structural elements: a general
       approach. Computers & Structures 63, 101-103.
.. [2] Golub, G. H. & Van Loan, C. F. (2013). Matrix Computations, 4th ed., section 4.5.1 (block
       tridiagonal LU). Johns Hopkins University Press.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from frequency import bay as _bay
from frequency.rail import RailFRF, interp_matrix

if TYPE_CHECKING:
    from frequency.scenario import Rail

__all__ = ["rail_discrete_exact", "rail_discrete_operator", "ChainOperator", "BayChain",
           "bay_chain"]

#: the first clamped-clamped frequency of every (sub-)bay stays above this multiple of the
#: highest frequency solved [-]
_CC_MARGIN = 2.0
#: first clamped-clamped eigenvalue (beta l)^2 of the Euler beam, 4.7300^2 [-]
_CC_EIGEN = 22.3733
#: positions closer than this are one node [m]
_NODE_TOL = 1e-9
#: frequency block of one elimination (bounds the stored (nodes, nf, 2, p) arrays) [-]
_BLOCK_ENTRIES = 2**22


@dataclass(frozen=True)
class BayChain:
    """Nodes and bays of the cut rail.

    Attributes
    ----------
    nodes : ndarray (n,)
        Node positions on [-L, L] [m], increasing; the first and last are the hinged ends.
    bay_kind : ndarray (n - 1,) of int
        Index into ``lengths`` of each bay.
    lengths : ndarray (nl,)
        Distinct bay lengths [m].
    wheel_node, sleeper_node : ndarray of int
        Node of each wheel (p,) and of each sleeper (ns,).
    """

    nodes: np.ndarray
    bay_kind: np.ndarray
    lengths: np.ndarray
    wheel_node: np.ndarray
    sleeper_node: np.ndarray


def _max_bay_length(beam: _bay.BeamSection, omega_max: float) -> float:
    """Longest bay whose first clamped-clamped frequency exceeds ``_CC_MARGIN * omega_max`` [m].

    Euler estimate w_cc = 22.37 sqrt(E I / (m l^4)) lowered by the rotary inertia: the rotary
    term rho I w^2 k^2 is at most (rho I / m)(22.37 / l^2) of m w^2, so l is reduced accordingly.
    """
    if omega_max <= 0.0:
        return np.inf
    w = _CC_MARGIN * omega_max
    ell = (_CC_EIGEN**2 * beam.EI / (beam.m * w**2)) ** 0.25
    # Rayleigh correction: w_cc^2 ~ Euler / (1 + (rho I / m) * 22.37 / l^2); iterate twice
    for _ in range(2):
        ell = (_CC_EIGEN**2 * beam.EI / (beam.m * w**2 * (1.0 + beam.rhoI / beam.m
                                                          * _CC_EIGEN / ell**2))) ** 0.25
    return float(ell)


def bay_chain(L: float, x: np.ndarray, xs: np.ndarray, max_bay: float = np.inf) -> BayChain:
    """Cut the rail [-L, L] at the ends, the sleepers ``xs`` and the wheels ``x`` [m].

    Bays longer than ``max_bay`` [m] are split into equal sub-bays. Lengths equal to 1e-12 m
    share one dynamic stiffness.
    """
    x = np.asarray(x, dtype=float)
    xs = np.asarray(xs, dtype=float)
    pts = np.sort(np.concatenate([[-L, L], xs, x]))
    keep = np.concatenate([[True], np.diff(pts) > _NODE_TOL])
    nodes = pts[keep]
    if np.isfinite(max_bay):
        parts = [nodes[:1]]
        for a, b in zip(nodes[:-1], nodes[1:]):  # bays, not frequencies
            m = int(np.ceil((b - a) / max_bay - 1e-12))
            parts.append(np.linspace(a, b, m + 1)[1:] if m > 1 else np.array([b]))
        nodes = np.concatenate(parts)
    lens = np.diff(nodes)
    lengths, kind = np.unique(np.round(lens, 12), return_inverse=True)

    def node_of(p: np.ndarray) -> np.ndarray:
        i = np.clip(np.searchsorted(nodes, p), 1, nodes.size - 1)
        return np.where(np.abs(nodes[i] - p) < np.abs(nodes[i - 1] - p), i, i - 1)

    return BayChain(nodes, kind.ravel(), lengths, node_of(x), node_of(xs))


def _mul(X: np.ndarray, Y: np.ndarray, out: np.ndarray | None = None,
         tmp: np.ndarray | None = None) -> np.ndarray:
    """Product of stacks of 2 x 2 (or 2 x q) blocks stored frequency-last: (2, 2, nf) @ (2, q, nf).

    Elementwise over the contiguous frequency axis, entry by entry (q <= 2) or row by row,
    into one output array (``out``, not overlapping ``X`` or ``Y``, if given; ``tmp``: a
    scratch array of the shape of ``Y[0]`` for q > 2): several times
    faster than ``np.matmul`` on (nf, 2, 2) stacks and than broadcast temporaries; the same
    arithmetic, x_i0 y_0j + x_i1 y_1j.
    """
    q = Y.shape[1]
    if out is None:
        out = np.empty((2,) + Y.shape[1:], dtype=np.result_type(X, Y))
    if q <= 2:
        for i in range(2):
            for j in range(q):
                np.add(X[i, 0] * Y[0, j], X[i, 1] * Y[1, j], out=out[i, j])
        return out
    if tmp is None:
        tmp = np.empty(Y.shape[1:], dtype=out.dtype)
    for i in range(2):
        np.multiply(X[i, 0, None], Y[0], out=out[i])
        np.multiply(X[i, 1, None], Y[1], out=tmp)
        out[i] += tmp
    return out


def _inv2(G: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
    """Inverse of 2 x 2 blocks (2, 2, nf) by the adjugate (into ``out``, not ``G``, if given)."""
    a, b, c, d = G[0, 0], G[0, 1], G[1, 0], G[1, 1]
    r = a * d
    r -= b * c
    np.divide(1.0, r, out=r)
    if out is None:
        out = np.empty(G.shape, dtype=r.dtype)
    np.multiply(d, r, out=out[0, 0])
    np.multiply(a, r, out=out[1, 1])
    np.negative(r, out=r)
    np.multiply(b, r, out=out[0, 1])
    np.multiply(c, r, out=out[1, 0])
    return out


@dataclass
class _TwoPort:
    """Dynamic stiffness of a rail piece between two nodes: blocks (2, 2, nf), K21 = K12^T."""

    K11: np.ndarray
    K12: np.ndarray
    K22: np.ndarray


def _tr(X: np.ndarray) -> np.ndarray:
    """Block transpose of (2, 2, nf)."""
    return np.swapaxes(X, 0, 1)


def _join(t1: _TwoPort, t2: _TwoPort, D: np.ndarray | None) -> _TwoPort:
    """Two pieces in series, the shared node (with the support ``D`` on w, or none) condensed.

    Exact Schur complement of the middle node: S = K22' + K11'' + D,
    K11 = K11' - K12' S^-1 K21', K12 = -K12' S^-1 K12'', K22 = K22'' - K21'' S^-1 K12''.
    K11, K22 and S are symmetric (reciprocity): three entries of each are computed and the
    fourth copied; N = -S^-1 carries the signs, so every update is a sum of products.
    """
    P, Q = t1.K12, t2.K12
    s00 = t1.K22[0, 0] + t2.K11[0, 0]
    if D is not None:
        s00 = s00 + D
    s01 = t1.K22[0, 1] + t2.K11[0, 1]
    s11 = t1.K22[1, 1] + t2.K11[1, 1]
    det = s00 * s11
    det -= s01 * s01
    dt = det.dtype
    n01 = np.divide(s01, det)
    r = np.divide(-1.0, det, out=det)
    n00 = np.multiply(s11, r, out=s11 if s11.dtype == dt else None)
    n11 = np.multiply(s00, r, out=s00 if s00.dtype == dt else None)
    tmp = np.empty(det.shape, dtype=np.result_type(dt, P, Q))

    def dot(out: np.ndarray, a0: np.ndarray, b0: np.ndarray, a1: np.ndarray, b1: np.ndarray,
            c: np.ndarray | None = None) -> None:  # out = a0 b0 + a1 b1 (+ c)
        np.multiply(a0, b0, out=out)
        np.multiply(a1, b1, out=tmp)
        out += tmp
        if c is not None:
            out += c

    X = np.empty((2, 2) + det.shape, dtype=tmp.dtype)  # -K12' S^-1
    for i in range(2):
        dot(X[i, 0], P[i, 0], n00, P[i, 1], n01)
        dot(X[i, 1], P[i, 0], n01, P[i, 1], n11)
    K11 = np.empty_like(X)
    dot(K11[0, 0], X[0, 0], P[0, 0], X[0, 1], P[0, 1], t1.K11[0, 0])
    dot(K11[0, 1], X[0, 0], P[1, 0], X[0, 1], P[1, 1], t1.K11[0, 1])
    dot(K11[1, 1], X[1, 0], P[1, 0], X[1, 1], P[1, 1], t1.K11[1, 1])
    K11[1, 0] = K11[0, 1]
    K12 = np.empty_like(X)
    for i in range(2):
        for j in range(2):
            dot(K12[i, j], X[i, 0], Q[0, j], X[i, 1], Q[1, j])
    Y = X  # reused: -S^-1 K12''
    for j in range(2):
        dot(Y[0, j], n00, Q[0, j], n01, Q[1, j])
        dot(Y[1, j], n01, Q[0, j], n11, Q[1, j])
    K22 = np.empty_like(X)
    dot(K22[0, 0], Q[0, 0], Y[0, 0], Q[1, 0], Y[1, 0], t2.K22[0, 0])
    dot(K22[0, 1], Q[0, 0], Y[0, 1], Q[1, 0], Y[1, 1], t2.K22[0, 1])
    dot(K22[1, 1], Q[0, 1], Y[0, 1], Q[1, 1], Y[1, 1], t2.K22[1, 1])
    K22[1, 0] = K22[0, 1]
    return _TwoPort(K11, K12, K22)


def _power(squares: list[_TwoPort], r: int, D: np.ndarray | None) -> _TwoPort:
    """R identical pieces in series with the support ``D`` at each of the r - 1 inner nodes.

    Binary powering: O(log r) joins instead of r - 1. ``squares`` holds the piece joined
    with itself 2^k times, k = 0, 1, ... (extended here as needed and shared by every run of
    the same piece, so a chain's far-field runs square the cell once).
    """
    out: _TwoPort | None = None
    k = 0
    while True:
        if k == len(squares):
            squares.append(_join(squares[-1], squares[-1], D))
        if r & 1:
            out = squares[k] if out is None else _join(out, squares[k], D)
        r >>= 1
        if not r:
            assert out is not None
            return out
        k += 1


def _segment(bays: list[_TwoPort], kinds: np.ndarray, supported: np.ndarray,
             D: np.ndarray, squares: dict[tuple[int, bool], list[_TwoPort]]) -> _TwoPort:
    """Two-port of consecutive bays (``kinds``), the inner nodes condensed.

    ``supported[i]``: inner node i (between bays i and i + 1) carries a sleeper. Runs of equal
    (support, bay) cells are joined by :func:`_power` (``squares``: its powers per cell).
    """
    out = bays[kinds[0]]
    i, m = 1, kinds.size
    while i < m:
        j = i
        while j + 1 < m and kinds[j + 1] == kinds[i] and supported[j] == supported[i - 1]:
            j += 1
        Di = D if supported[i - 1] else None
        sq = squares.setdefault((int(kinds[i]), bool(supported[i - 1])), [bays[kinds[i]]])
        out = _join(out, _power(sq, j - i + 1, Di), Di)
        i = j + 1
    return out


def _assemble(Kt: np.ndarray, chain: BayChain, K_support: np.ndarray,
              keep: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Diagonal blocks A (nk, 2, 2, nf) and couplings B (nk - 1, 2, 2, nf) on the kept nodes.

    ``Kt`` (nl, 4, 4, nf) bay stiffnesses, frequency last; ``keep`` sorted node indices with
    both ends. The nodes between two kept ones are condensed out exactly (:func:`_segment`). The
    hinged ends get an identity row and column for w (w = 0) and no coupling through it.
    """
    n = chain.nodes.size
    nf = K_support.shape[0]
    bays = [_TwoPort(K[:2, :2], K[:2, 2:], K[2:, 2:]) for K in Kt]
    supported = np.zeros(n, dtype=bool)
    supported[chain.sleeper_node] = True
    nk = keep.size
    A = np.zeros((nk, 2, 2, nf), dtype=complex)
    B = np.empty((nk - 1, 2, 2, nf), dtype=complex)
    squares: dict[tuple[int, bool], list[_TwoPort]] = {}
    segments: dict[tuple[bytes, bytes], _TwoPort] = {}  # equal segments (a train's bogies)
    for m, (a, b) in enumerate(zip(keep[:-1], keep[1:])):  # segments, not frequencies
        kinds, sup = chain.bay_kind[a:b], supported[a + 1:b]
        key = (kinds.tobytes(), sup.tobytes())
        seg = segments.get(key)
        if seg is None:
            seg = segments[key] = _segment(bays, kinds, sup, K_support, squares)
        A[m] += seg.K11
        A[m + 1] += seg.K22
        B[m] = seg.K12
    A[supported[keep], 0, 0] += K_support[None, :]
    for i in (0, nk - 1):
        A[i, 0, :] = 0.0
        A[i, :, 0] = 0.0
        A[i, 0, 0] = 1.0
    B[0, 0, :] = 0.0
    B[-1, :, 0] = 0.0
    return A, B


def _left_sweep(A: np.ndarray, B: np.ndarray, at: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Forward block elimination of the chain: the multipliers M (n, 2, 2, nf) and SL at ``at``.

    Left Schur complements SL_0 = A_0, SL_i = A_i - M_i B_{i-1} and the multipliers
    M_i = B_{i-1}^T SL_{i-1}^-1 (M_0 unused) [2, section 4.5.1]; SL is kept only at the nodes
    ``at`` (k,), as (k, 2, 2, nf), and its inverses not at all (fewer large arrays: their
    first touch costs). Above a unit load at node k the columns of the inverse obey
    G_{i,k} = -SL_i^-1 B_i G_{i+1,k} = -M_{i+1}^T G_{i+1,k} for i < k (SL symmetric).
    """
    n = A.shape[0]
    M = np.empty_like(A)
    slot = np.full(n, -1)
    slot[at] = np.arange(at.size)
    SLk = np.empty((at.size,) + A.shape[1:], dtype=A.dtype)
    sl = A[0].copy()
    inv = np.empty_like(A[0])
    for i in range(1, n):  # nodes, not frequencies
        if slot[i - 1] >= 0:
            SLk[slot[i - 1]] = sl
        _mul(_tr(B[i - 1]), _inv2(sl, out=inv), out=M[i])
        np.subtract(A[i], _mul(M[i], B[i - 1], out=sl), out=sl)
    if slot[n - 1] >= 0:
        SLk[slot[n - 1]] = sl
    return M, SLk


def _right_sweep(A: np.ndarray, B: np.ndarray, at: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Backward block elimination: right Schur complements SR at ``at`` and the ratios Phi.

    SR_{n-1} = A_{n-1}, SR_i = A_i - B_i SR_{i+1}^-1 B_i^T = A_i + B_i Phi_{i+1}, with
    Phi_i = -SR_i^-1 B_{i-1}^T (i >= 1), (n, 2, 2, nf): below a unit load at node k, the
    columns of the inverse obey G_{i,k} = Phi_i G_{i-1,k} for i > k. SR is kept only at the
    nodes ``at`` (k,), as (k, 2, 2, nf).
    """
    n = A.shape[0]
    slot = np.full(n, -1)
    slot[at] = np.arange(at.size)
    SRk = np.empty((at.size,) + A.shape[1:], dtype=A.dtype)
    Phi = np.empty_like(A)
    sr = A[-1].copy()
    inv = np.empty_like(A[0])
    for i in range(n - 1, 0, -1):  # nodes, not frequencies
        if slot[i] >= 0:
            SRk[slot[i]] = sr
        np.negative(_mul(_inv2(sr, out=inv), _tr(B[i - 1]), out=Phi[i]), out=Phi[i])
        np.add(A[i - 1], _mul(B[i - 1], Phi[i], out=sr), out=sr)
    if slot[0] >= 0:
        SRk[slot[0]] = sr
    return SRk, Phi


def _load_receptance(A: np.ndarray, SL: np.ndarray, SR: np.ndarray, Phi: np.ndarray,
                     load_node: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Deflection at the load nodes per unit force (on w) at each, (p, p, nf); symmetric.

    Also returns the diagonal blocks G_kk of the inverse at the load nodes, (p, 2, 2, nf) in
    the order of ``load_node`` (what :func:`_solve_sum` starts from).

    ``SL``, ``SR`` (p, 2, 2, nf): the left and right Schur complements at the load nodes, in
    the order of ``load_node`` (:func:`_left_sweep`, :func:`_right_sweep` with
    ``at = load_node``). The diagonal blocks of the inverse are G_kk = (SL_k + SR_k - A_k)^-1;
    the force column of G_kk is carried down the chain by the ratios ``Phi`` to the later
    load nodes, and the upper triangle is its transpose (reciprocity, K symmetric): one
    propagation per pair of loads instead of a back substitution of every load at every node.
    Load nodes are distinct.
    """
    order = np.argsort(load_node, kind="stable")
    nodes = load_node[order]
    p, nf = nodes.size, A.shape[-1]
    Ws = np.empty((p, p, nf), dtype=complex)
    Gd = np.empty((p, 2, 2, nf), dtype=complex)
    # force columns of the loads met, at node i: X[:, :k] (2, k, nf), carried from one buffer
    # to the other (no array allocated per node)
    X, Xn = np.empty((2, p, nf), dtype=complex), np.empty((2, p, nf), dtype=complex)
    tmp = np.empty((p, nf), dtype=complex)
    i = -1
    for k, j in enumerate(nodes):  # loads, not frequencies
        if k:
            for m in range(i + 1, j + 1):  # nodes between the previous load and this one
                _mul(Phi[m], X[:, :k], out=Xn[:, :k], tmp=tmp[:k])
                X, Xn = Xn, X
            Ws[k, :k] = X[0, :k]
            Ws[:k, k] = X[0, :k]
        G = _inv2(SL[order[k]] + SR[order[k]] - A[j], out=Gd[order[k]])
        Ws[k, k] = G[0, 0]
        X[:, k] = G[:, 0]
        i = int(j)
    W = np.empty_like(Ws)
    W[order[:, None], order[None, :]] = Ws
    return W, Gd


#: frequencies x loads of one block-Thomas pass (keeps its (2, p, nf) arrays in cache) [-]
_THOMAS_ENTRIES = 2**13
#: fewest frequencies of one block-Thomas pass [-]
_THOMAS_MIN_CHUNK = 512


def _thomas_chunk(nf: int, p: int) -> int:
    """Frequencies of one block-Thomas pass for ``p`` loads: about ``_THOMAS_ENTRIES / p``."""
    return max(_THOMAS_MIN_CHUNK, _THOMAS_ENTRIES // max(p, 1))


def _thomas_block(A: np.ndarray, B: np.ndarray, load_node: np.ndarray) -> np.ndarray:
    """Block-Thomas solution u (n, 2, p, nf) for unit forces (on w) at the nodes ``load_node``.

    Called per frequency chunk of :func:`_thomas_chunk` (elementwise over frequency: the same
    numbers; ~25 % faster for a train's ten loads).

    The forward elimination of :func:`_left_sweep` and the forward substitution in one pass
    (the multipliers are used at once, not stored), and the back substitution in place: two
    large arrays (Ginv and the solution) instead of five, whose first touch is much of the cost.
    """
    n, _, _, nf = A.shape
    p = load_node.size
    # the forward sweep carries only the columns of the loads already met: a prefix of the
    # columns when the loads are in ascending node order, a suffix when descending (a train's
    # wheels), else the columns are permuted to ascending order
    desc = bool(np.all(np.diff(load_node) <= 0))
    order = None if desc or np.all(np.diff(load_node) >= 0) else np.argsort(load_node)
    nodes = load_node if order is None else load_node[order]
    met = np.sort(nodes)
    load_of = np.full(n, -1)
    load_of[nodes] = np.arange(p)
    Ginv = np.empty_like(A)
    Mi = np.empty_like(A[0])
    sl = np.empty_like(A[0])
    _inv2(A[0], out=Ginv[0])
    u = np.zeros((n, 2, p, nf), dtype=complex)  # y of the forward pass, then u in place
    tmp = np.empty((p, nf), dtype=complex)  # scratch of the row products (p > 2)
    ks = np.searchsorted(met, np.arange(n) - 1, side="right")  # columns not zero any more
    if load_of[0] >= 0:
        u[0, 0, load_of[0]] = 1.0
    for i in range(1, n):  # nodes, not frequencies
        _mul(_tr(B[i - 1]), Ginv[i - 1], out=Mi)
        np.subtract(A[i], _mul(Mi, B[i - 1], out=sl), out=sl)
        _inv2(sl, out=Ginv[i])
        k = int(ks[i])
        if k:
            cols = slice(p - k, p) if desc else slice(0, k)
            yi = u[i, :, cols]
            np.negative(_mul(Mi, u[i - 1, :, cols], out=yi, tmp=tmp[:k]), out=yi)
        if load_of[i] >= 0:
            u[i, 0, load_of[i]] += 1.0
    r = np.empty_like(u[0])
    _mul(Ginv[-1], u[-1], out=r, tmp=tmp)
    u[-1] = r
    for i in range(n - 2, -1, -1):  # nodes, not frequencies
        np.subtract(u[i], _mul(B[i], u[i + 1], out=r, tmp=tmp), out=r)
        _mul(Ginv[i], r, out=u[i], tmp=tmp)
    if order is None:
        return u
    out = np.empty_like(u)
    out[:, :, order] = u
    return out


def _solve_sum(M: np.ndarray, Phi: np.ndarray, Gd: np.ndarray, load_node: np.ndarray,
               h: np.ndarray) -> np.ndarray:
    """Chain solution u (n, 2, nf) for the forces ``h`` (p, nf) on w at ``load_node``.

    u_i = sum_k G_{i,k} h_k from the diagonal blocks ``Gd`` (p, 2, 2, nf) of the inverse at the
    load nodes (:func:`_load_receptance`): below the loads d_i = Phi_i d_{i-1} (+ G_ii h_i at a
    load), above them e_i = -M_{i+1}^T (e_{i+1} + G_{i+1,i+1} h_{i+1}) (the ratios of
    :func:`_right_sweep` and :func:`_left_sweep`), u = d + e: one right-hand side, the loads'
    sum, and two products per node. Load nodes are distinct.
    """
    n, _, _, nf = Phi.shape
    g = np.zeros((n, 2, nf), dtype=complex)  # G_kk h_k (force on w) at the load nodes
    g[load_node] = Gd[:, :, 0] * h[:, None]
    lo, hi = int(load_node.min()), int(load_node.max())
    u = np.zeros((n, 2, nf), dtype=complex)
    d = g[lo].copy()
    u[lo] = d
    for i in range(lo + 1, n):  # nodes, not frequencies
        P = Phi[i]
        d = P[:, 0] * d[0] + P[:, 1] * d[1]
        d += g[i]
        u[i] = d
    e = np.zeros((2, nf), dtype=complex)
    for i in range(hi - 1, -1, -1):  # nodes, not frequencies
        e += g[i + 1]
        Mt = M[i + 1]
        e = -(Mt[0, :] * e[0] + Mt[1, :] * e[1])  # -M^T e: column j of M^T is row j of M
        u[i] += e
    return u


def _solve_chain(Kt: np.ndarray, chain: BayChain, K_support: np.ndarray,
                 read: np.ndarray | None) -> tuple[np.ndarray, np.ndarray]:
    """Deflections for unit loads at the wheels, and the rail moment at the wheels.

    ``Kt`` (nl, 4, 4, nf) bay stiffnesses, frequency last. ``read``: the nodes whose deflection
    is wanted (the rest is condensed out first); None: every node. Returns ``w`` (n_read, p, nf)
    [m/N] and the moment -E I w'' at the wheels (p, p, nf) [N m/N] (row: wheel where it acts,
    column: loaded wheel), the end moment of the bay to the right of each wheel node.
    """
    n = chain.nodes.size
    wn = chain.wheel_node
    if read is None:
        keep = np.arange(n)
    else:
        keep = np.unique(np.concatenate([[0, n - 1], read, wn, wn + 1]))
    A, B = _assemble(Kt, chain, K_support, keep)
    pos = np.searchsorted(keep, np.arange(n))       # kept index of each kept node
    nodes = keep if read is None else np.asarray(read)
    nf, p = A.shape[-1], wn.size
    w = np.empty((nodes.size, p, nf), dtype=complex)
    moment = np.empty((p, p, nf), dtype=complex)
    chunk = _thomas_chunk(nf, p)
    for f0 in range(0, nf, chunk):  # frequency chunks: the solution of each read at once
        fs = slice(f0, f0 + chunk)
        u = _thomas_block(A[..., fs], B[..., fs], pos[wn])
        moment[..., fs] = _wheel_moment(Kt[..., fs], chain, u[pos[wn]], u[pos[wn + 1]])
        w[..., fs] = u[pos[nodes], 0]
    return w, moment


def _wheel_moment(Kt: np.ndarray, chain: BayChain, uw: np.ndarray, ur: np.ndarray) -> np.ndarray:
    """Rail moment -E I w'' at the wheels, (p, ..., nf) [N m], from the wheel nodes' states.

    ``uw``, ``ur`` (p, 2, ..., nf): [w, theta] at each wheel node and at the next node; the
    moment is the end moment (row 1) of the bay to the right of the wheel node.
    """
    k = chain.bay_kind[chain.wheel_node]
    ex = (slice(None),) + (None,) * (uw.ndim - 3)
    Kll, Klr = Kt[k, 1, :2], Kt[k, 1, 2:]           # (p, 2, nf)
    return (Kll[:, 0][ex] * uw[:, 0] + Kll[:, 1][ex] * uw[:, 1]
            + Klr[:, 0][ex] * ur[:, 0] + Klr[:, 1][ex] * ur[:, 1])


def _setup(rail: Rail, L: float, x: np.ndarray, omega: np.ndarray, xs: np.ndarray
           ) -> tuple[_bay.BeamSection, BayChain, np.ndarray, np.ndarray]:
    """Beam section, bay chain, wheel-to-sleeper interpolation (p, ns) and its sleepers used."""
    beam = _bay.beam_section(rail)
    omax = float(np.max(np.abs(omega))) if omega.size else 0.0
    chain = bay_chain(L, x, xs, _max_bay_length(beam, omax))
    interp = interp_matrix(x, xs)                  # (p, ns), two sleepers per wheel
    near = np.flatnonzero(np.any(interp != 0.0, axis=0))
    return beam, chain, interp, near


def rail_discrete_exact(rail: Rail, L: float, x: np.ndarray, omega: np.ndarray,
                        K_support: np.ndarray, xs: np.ndarray,
                        support_forces: bool = True) -> RailFRF:
    """Rail on discrete supports by exact bay stiffnesses (the ``exact`` discrete method).

    Parameters
    ----------
    rail : Rail
        Scenario rail section (``beam`` = euler or rayleigh).
    L : float
        Half length of the hinged rail [m].
    x : ndarray (p,)
        Wheel positions on the beam [m].
    omega : ndarray (nf,)
        Angular frequencies [rad/s].
    K_support : ndarray (nf,)
        Complex support impedance per rail seat, pad in series with the sleeper [N/m].
    xs : ndarray (ns,)
        Sleeper positions [m].
    support_forces : bool
        Also return the railpad force at every sleeper (``RailFRF.support_forces``); without
        it, the sleepers away from the wheels are condensed out before the solve (faster).

    Returns
    -------
    RailFRF
        As :func:`frequency.rail.rail_discrete` (``modes = 0``): receptance and moment at the
        wheels, railpad force under each wheel (linear interpolation between its two sleepers,
        as the Ritz solution does) and, if asked, at every sleeper.
    """
    omega = np.asarray(omega, dtype=float)
    x = np.asarray(x, dtype=float)
    xs = np.asarray(xs, dtype=float)
    K_support = np.asarray(K_support)
    beam, chain, interp, near = _setup(rail, L, x, omega, xs)
    sl_read = np.arange(xs.size) if support_forces else near
    read = None if support_forces else chain.sleeper_node[near]
    n_read = chain.nodes.size if support_forces else near.size + 3 * x.size
    block = max(1, _BLOCK_ENTRIES // max(n_read * 2 * (x.size + 2), 1))
    Ws, Ms, Fs = [], [], []
    for i0 in range(0, omega.size, block):  # memory blocks of frequencies
        om = omega[i0:i0 + block]
        ks = K_support[i0:i0 + block]
        Kt = np.moveaxis(_bay.stiffness_entries(beam, om, chain.lengths), 2, 0)  # (nl,4,4,nf)
        nodes = np.concatenate([chain.wheel_node, chain.sleeper_node[sl_read]])
        w, M = _solve_chain(Kt, chain, ks, None if read is None else nodes)
        if read is None:
            w = w[nodes]
        Ws.append(np.moveaxis(w[:x.size], -1, 0))                     # (nf, p, p)
        Ms.append(np.moveaxis(M, -1, 0))
        Fs.append(ks[:, None, None] * np.moveaxis(w[x.size:], -1, 0))  # (nf, ns_read, p)
    W = np.concatenate(Ws)
    M = np.concatenate(Ms)
    F = np.concatenate(Fs)
    seat = np.matmul(interp[:, sl_read], F)  # (p, ns) @ (nf, ns, p): einsum is ~10x slower
    if support_forces:
        return RailFRF(W, M, seat, 0, F, xs)
    return RailFRF(W, M, seat, 0)


@dataclass(frozen=True)
class _Factor:
    """One frequency block of :class:`ChainOperator`: the chain's factors and read-out data."""

    fslice: slice
    M: np.ndarray
    Phi: np.ndarray
    Gd: np.ndarray
    Kt: np.ndarray
    pos: np.ndarray
    K_support: np.ndarray


@dataclass(frozen=True)
class ChainOperator:
    """The exact discrete rail under the wheels as an operator on the contact forces.

    Attributes
    ----------
    receptance : ndarray (nf, p, p)
        Rail deflection at wheel i per unit force at wheel j [m/N] (symmetric).
    chain : BayChain
        Nodes and bays of the cut rail.
    seat_interp : ndarray (p, nr)
        Railpad force under each wheel from the forces at the sleepers read [-].
    read : ndarray (nr,) of int
        Chain nodes of the sleepers read.
    blocks : tuple of _Factor
        The factored chain per frequency block.
    """

    receptance: np.ndarray
    chain: BayChain
    seat_interp: np.ndarray
    read: np.ndarray
    blocks: tuple[_Factor, ...]

    def respond(self, h: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Deflection, railpad force and moment at the wheels under the contact forces ``h``.

        ``h`` (nf, p) [N] at the operator's frequencies; returns (v1, Q1, M1), each (nf, p)
        [m, N, N m], by one solve of the factored chain for the forces' sum: the same as
        the FRF matrices of :func:`rail_discrete_exact` applied to ``h``
        (:meth:`frequency.rail.RailFRF.respond`), without forming them.
        """
        wn = self.chain.wheel_node
        out = [np.empty(h.shape, dtype=complex) for _ in range(3)]
        for b in self.blocks:  # memory blocks of frequencies
            u = _solve_sum(b.M, b.Phi, b.Gd, b.pos[wn], h[b.fslice].T)
            seat = self.seat_interp @ (b.K_support * u[b.pos[self.read], 0])
            moment = _wheel_moment(b.Kt, self.chain, u[b.pos[wn]], u[b.pos[wn + 1]])
            for o, v in zip(out, (u[b.pos[wn], 0], seat, moment)):
                o[b.fslice] = v.T
        return out[0], out[1], out[2]


def rail_discrete_operator(rail: Rail, L: float, x: np.ndarray, omega: np.ndarray,
                           K_support: np.ndarray, xs: np.ndarray) -> ChainOperator:
    """The exact discrete rail as an operator: its receptance at the wheels and a solver.

    Parameters as :func:`rail_discrete_exact`. The receptance matrix comes from the diagonal
    blocks of the inverse chain and one propagation per pair of wheels
    (:func:`_load_receptance`); the railpad forces and moments are then solved for given
    contact forces (:meth:`ChainOperator.respond`): what the sigma quadrature needs, about
    twice as fast as the FRF matrices of :func:`rail_discrete_exact` (the same to rounding;
    ``tests/test_fd_speed_paths.py``).
    """
    omega = np.asarray(omega, dtype=float)
    x = np.asarray(x, dtype=float)
    xs = np.asarray(xs, dtype=float)
    K_support = np.asarray(K_support)
    beam, chain, interp, near = _setup(rail, L, x, omega, xs)
    n, wn = chain.nodes.size, chain.wheel_node
    read = chain.sleeper_node[near]
    keep = np.unique(np.concatenate([[0, n - 1], read, wn, wn + 1]))
    pos = np.searchsorted(keep, np.arange(n))
    block = max(1, _BLOCK_ENTRIES // (keep.size * 4 * 7))
    Ws, blocks = [], []
    for i0 in range(0, omega.size, block):  # memory blocks of frequencies
        om = omega[i0:i0 + block]
        ks = K_support[i0:i0 + block]
        Kt = np.moveaxis(_bay.stiffness_entries(beam, om, chain.lengths), 2, 0)  # (nl,4,4,nf)
        A, B = _assemble(Kt, chain, ks, keep)
        M, SL = _left_sweep(A, B, pos[wn])
        SR, Phi = _right_sweep(A, B, pos[wn])
        W, Gd = _load_receptance(A, SL, SR, Phi, pos[wn])
        Ws.append(np.moveaxis(W, -1, 0))
        blocks.append(_Factor(slice(i0, i0 + om.size), M, Phi, Gd, Kt, pos, ks))
    return ChainOperator(np.concatenate(Ws), chain, interp[:, near], read, tuple(blocks))
