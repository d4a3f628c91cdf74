"""The fast paths of the frequency-domain solvers against direct evaluations written here.

Issue 16 target 1 / issue 18 item 4 replaced several evaluations by faster ones with the same
mathematics; each is checked against the straightforward form (dense solves, the matrix
exponential by its Taylor series, the separable moving operator element by element):

* the block-Thomas sweep of :mod:`frequency.discrete_track` (loads in ascending, descending and
  mixed node order) against a dense solve of the assembled block-tridiagonal matrix; so are the
  load receptance from the diagonal blocks of the inverse and the single solve of the chain
  operator, which equals the FRF matrices applied to the contact forces; the sigma-quadrature
  phasors (one solve of eq. 2.6, ``respond``) equal the FRF path's (T H) rho;
* the bay stiffnesses of :func:`frequency.bay.stiffness_entries` against the weak-form
  definition with ``expm`` by the matrix Taylor series and a LAPACK inverse, and the
  Cayley-Hamilton exponential of the companion matrix (Horner's rule in Z = Y^2, squarings
  on the entries that need them) against that series entry by entry, to 1e-14 per frequency;
* the symmetric Schur-complement join of two bays against a dense condensation;
* the Ritz sleeper through its modal form (:func:`frequency.sleeper.sleeper_frf`) against a
  dense solve of (K + i w C - w^2 M) alpha = seat, 3 to 96 sine terms and w = 0;
* the wheel receptance of a train solved vehicle by vehicle (identical vehicles once) against
  the whole block-diagonal matrix, and the modal wheel receptance (rigid-body modes apart)
  against a direct solve;
* :func:`frequency.moving_periodic.hill_operator` (the centre rows by sums over the distinct
  wheel distances, all rows by outer products) against the separable operator evaluated with
  e^{-i beta_n x_j} per element.
"""
from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from frequency import bay, load_scenario, solve, vehicle
from frequency import discrete_track as dt
from frequency import moving_periodic as mp
from frequency import sleeper as fsl


def _rel(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.max(np.abs(a - b)) / np.max(np.abs(b)))


def _chain_system(n: int, nf: int) -> tuple[np.ndarray, np.ndarray, list[np.ndarray]]:
    """A random symmetric block-tridiagonal chain (A, B) and its dense matrices per frequency."""
    rng = np.random.default_rng(5)
    A = rng.standard_normal((n, 2, 2, nf)) + 1j * rng.standard_normal((n, 2, 2, nf))
    A = A + np.swapaxes(A, 1, 2) + 8.0 * np.eye(2)[None, :, :, None]
    B = rng.standard_normal((n - 1, 2, 2, nf)) + 1j * rng.standard_normal((n - 1, 2, 2, nf))
    Ks = []
    for f in range(nf):
        K = np.zeros((2 * n, 2 * n), dtype=complex)
        for i in range(n):
            K[2 * i:2 * i + 2, 2 * i:2 * i + 2] = A[i, :, :, f]
            if i < n - 1:
                K[2 * i:2 * i + 2, 2 * i + 2:2 * i + 4] = B[i, :, :, f]
                K[2 * i + 2:2 * i + 4, 2 * i:2 * i + 2] = B[i, :, :, f].T
        Ks.append(K)
    return A, B, Ks


@pytest.mark.parametrize("loads", [[2, 5, 7], [7, 5, 2], [5, 2, 7], [4]])
def test_thomas_equals_a_dense_solve(loads: list[int]) -> None:
    n, nf = 9, 4
    A, B, Ks = _chain_system(n, nf)
    ln = np.array(loads)
    u = dt._thomas_block(A, B, ln)
    for f in range(nf):
        R = np.zeros((2 * n, ln.size))
        R[2 * ln, np.arange(ln.size)] = 1.0
        ref = np.linalg.solve(Ks[f], R).reshape(n, 2, ln.size)
        assert _rel(u[..., f], ref) < 1e-12


def test_thomas_in_frequency_chunks_equals_one_block(monkeypatch: pytest.MonkeyPatch) -> None:
    """The chain solve in chunks of 512 frequencies gives the one-block numbers bitwise."""
    sc = load_scenario("skoda_e699_r65_sb8", ['track.support="discrete"',
                                              'track.discrete.method="exact"',
                                              "frequency.count=1300"])
    one = solve(sc)
    monkeypatch.setattr(dt, "_THOMAS_ENTRIES", 1)  # chunks of _THOMAS_MIN_CHUNK = 512
    assert dt._thomas_chunk(1300, 4) == 512
    chunked = solve(sc)
    assert np.array_equal(chunked.receptance_rail, one.receptance_rail)
    for n in ("Q", "M1", "v1"):
        assert np.array_equal(chunked.quantities[n].frf, one.quantities[n].frf)


@pytest.mark.parametrize("loads", [[2, 5, 7], [7, 5, 2], [5, 0, 8, 2], [4]])
def test_load_receptance_and_one_solve_equal_a_dense_solve(loads: list[int]) -> None:
    n, nf = 9, 4
    A, B, Ks = _chain_system(n, nf)
    ln = np.array(loads)
    M, SL = dt._left_sweep(A, B, ln)
    SR, Phi = dt._right_sweep(A, B, ln)
    W, Gd = dt._load_receptance(A, SL, SR, Phi, ln)
    h = np.random.default_rng(8).standard_normal((ln.size, nf)) * (1 + 0.5j)
    u = dt._solve_sum(M, Phi, Gd, ln, h)
    for f in range(nf):
        R = np.zeros((2 * n, ln.size))
        R[2 * ln, np.arange(ln.size)] = 1.0
        G = np.linalg.solve(Ks[f], R)
        assert _rel(W[..., f], G[2 * ln]) < 1e-12
        assert _rel(u[..., f], (G @ h[:, f]).reshape(n, 2)) < 1e-12


@pytest.mark.parametrize("name", ["skoda_e699_r65_sb8", "train_e699_wagons"])
def test_chain_operator_equals_the_frf_matrices(name: str) -> None:
    from frequency import model as fm
    from frequency import rail as frail
    sc = load_scenario(name, ['track.support="discrete"', 'track.discrete.method="exact"'])
    m = fm._build_model(sc)
    tr = sc.track
    om = 2 * np.pi * np.geomspace(2.0, 500.0, 40)
    ks = fm.support_stiffness(sc, om, fsl.sleeper_frf(tr, om, m.sleeper_modes))
    xs = frail.sleeper_positions(m.L, tr.sleeper.spacing, m.x[0], tr.discrete.wheel_offset)
    ref = dt.rail_discrete_exact(tr.rail, m.L, m.x, om, ks, xs, support_forces=False)
    op = dt.rail_discrete_operator(tr.rail, m.L, m.x, om, ks, xs)
    assert _rel(op.receptance, ref.receptance) < 1e-10
    h = np.random.default_rng(2).standard_normal((om.size, m.x.size)) * (1 - 0.3j)
    for got, mat in zip(op.respond(h), (ref.receptance, ref.seat_force, ref.moment)):
        assert _rel(got, np.einsum("fij,fj->fi", mat, h)) < 1e-10


@pytest.mark.parametrize("support", ["continuous", "discrete"])
def test_quadrature_phasors_equal_the_frf_path(support: str) -> None:
    from frequency import coupling as fc
    from frequency import model as fm
    sc = load_scenario("train_e699_wagons", [f'track.support="{support}"'])
    m = fm._build_model(sc)
    f = np.geomspace(2.0, 400.0, 60)
    sl, rl, alpha_w, H = fm._receptances(m, f)
    rho = fc.roughness_phasors(f, m.a, sc.speed_ms)
    got = fm._phasors(m, f)
    ref: dict[str, np.ndarray] = {}
    for name, base, x in fm._chain_rules(sl, rl, alpha_w, 2 * np.pi * f):
        if base is None:
            frf = H if x is None else x @ H
            ref[name] = np.einsum("fij,fj->fi", frf, rho)
        else:
            assert x is not None
            ref[name] = x[:, None] * ref[base]
    assert set(got) == set(ref)
    for name in ref:
        assert _rel(got[name], ref[name]) < 1e-10, name


def _stiffness_reference(beam: bay.BeamSection, om: np.ndarray, ell: float) -> np.ndarray:
    """Weak-form bay stiffness with expm by the matrix Taylor series (bay._expm)."""
    T = bay._expm(bay.state_matrix(beam, om, ell))
    sc = ell ** np.arange(4.0)
    T = T * sc[None, :] / sc[:, None]
    Pinv = np.linalg.inv(T[:, :2, 2:])
    E0 = np.zeros(T.shape, dtype=T.dtype)
    E0[:, 0, 0] = E0[:, 1, 1] = 1.0
    E0[:, 2:, :2] = -Pinv @ T[:, :2, :2]
    E0[:, 2:, 2:] = Pinv
    Ed = T @ E0
    rot = (beam.rhoI * om**2)[:, None]
    return np.stack([beam.EI * E0[:, 3] + rot * E0[:, 1], -beam.EI * E0[:, 2],
                     -(beam.EI * Ed[:, 3] + rot * Ed[:, 1]), beam.EI * Ed[:, 2]], axis=1)


def test_companion_exponential_equals_the_matrix_taylor_series_to_1e14() -> None:
    beam = bay.beam_section(load_scenario("skoda_e699_r65_sb8").track.rail)
    for om in (2 * np.pi * np.linspace(0.0, 500.0, 2048),
               2 * np.pi * np.linspace(1.0, 500.0, 301) * (1 + 0.03j)):
        squarings = set()
        for ell in (0.02, 0.1, 0.3, 0.6):
            A = bay.state_matrix(beam, om, ell)
            alpha, beta = A[..., 3, 0], A[..., 3, 2]
            r = np.maximum(np.abs(alpha) ** 0.25, np.abs(beta) ** 0.5)
            sq = np.maximum(0, np.ceil(np.log2(np.maximum(2.0 * r, 1e-300))))
            squarings |= set(sq.astype(int).tolist())
            E = bay._expm_companion(alpha, beta)
            ref = bay._expm(A)
            err = np.max(np.abs(E - ref), axis=(1, 2)) / np.max(np.abs(ref), axis=(1, 2))
            assert np.max(err) < 1e-14, (ell, np.max(err))
        assert {0, 1, 2} <= squarings  # unscaled entries and one and two squarings, mixed
    c = bay._expm_coefficients(np.array(2.0), np.array(-0.5))  # 0-d in, 0-d out
    ref = bay._expm(bay.state_matrix(bay.BeamSection(1.0, 0.5, 2.0), np.array([1.0]), 1.0))[0]
    assert all(np.ndim(x) == 0 for x in c)
    assert abs(c[0] - ref[0, 0]) < 1e-15 and abs(c[3] - ref[0, 3]) < 1e-15


def _dense_join(t1: dt._TwoPort, t2: dt._TwoPort, D: np.ndarray, f: int) -> np.ndarray:
    """The 6 x 6 stiffness of two pieces in series condensed to its end nodes at frequency f."""
    K = np.zeros((6, 6), dtype=complex)
    for t, o in ((t1, 0), (t2, 2)):
        K[o:o + 2, o:o + 2] += t.K11[..., f]
        K[o:o + 2, o + 2:o + 4] += t.K12[..., f]
        K[o + 2:o + 4, o:o + 2] += t.K12[..., f].T
        K[o + 2:o + 4, o + 2:o + 4] += t.K22[..., f]
    K[2, 2] += D[f]
    e, m = [0, 1, 4, 5], [2, 3]
    return K[np.ix_(e, e)] - K[np.ix_(e, m)] @ np.linalg.solve(K[np.ix_(m, m)], K[np.ix_(m, e)])


def test_symmetric_join_equals_a_dense_condensation() -> None:
    beam = bay.beam_section(load_scenario("skoda_e699_r65_sb8").track.rail)
    om = 2 * np.pi * np.linspace(1.0, 500.0, 7)
    Kt = np.moveaxis(bay.stiffness_entries(beam, om, np.array([0.2, 0.6])), 2, 0)
    t1, t2 = (dt._TwoPort(K[:2, :2], K[:2, 2:], K[2:, 2:]) for K in Kt)
    D = 5e7 * (1 + 0.1j) * np.ones(om.size)
    for a, b in ((t1, t2), (t2, t1), (t1, dt._join(t1, t2, D))):  # real and complex pieces
        got = dt._join(a, b, D)
        for f in range(om.size):
            ref = _dense_join(a, b, D, f)
            blk = np.block([[got.K11[..., f], got.K12[..., f]],
                            [got.K12[..., f].T, got.K22[..., f]]])
            assert _rel(blk, ref) < 1e-12
            assert np.array_equal(got.K11[0, 1], got.K11[1, 0])


def test_batched_bay_stiffness_equals_the_taylor_reference() -> None:
    beam = bay.beam_section(load_scenario("skoda_e699_r65_sb8").track.rail)
    lengths = np.array([0.05, 0.3, 0.6])
    for om in (2 * np.pi * np.linspace(0.0, 1500.0, 61),
               2 * np.pi * np.linspace(1.0, 900.0, 23) * (1 + 0.03j)):
        K = bay.dynamic_stiffnesses(beam, om, lengths)
        for i, ell in enumerate(lengths):
            ref = _stiffness_reference(beam, om, float(ell))
            err = np.max(np.abs(K[i] - ref) / np.max(np.abs(ref), axis=(1, 2))[:, None, None])
            assert err < 1e-12, (ell, err)


@pytest.mark.parametrize("modes", [3, 24, 96])
def test_modal_sleeper_equals_a_dense_solve(modes: int) -> None:
    tr = load_scenario("skoda_e699_r65_sb8").track
    om = 2 * np.pi * np.concatenate([[0.0], np.geomspace(0.1, 2000.0, 400)])
    got = fsl.sleeper_frf(tr, om, modes)
    r = fsl.ritz_matrices(tr, modes)
    D = r.K[None] + 1j * om[:, None, None] * r.C[None] - om[:, None, None] ** 2 * r.M[None]
    alpha = np.linalg.solve(D, np.broadcast_to(r.seat, (om.size, r.n))[..., None])[..., 0]
    assert _rel(got.W2, alpha @ r.seat) < 1e-12
    ground = alpha @ r.ground_force + 1j * om * (alpha @ r.ground_force_damping)
    assert _rel(got.ground, ground) < 1e-12
    assert got.W2[0].imag == 0.0  # real at w = 0


def test_train_wheel_receptance_equals_the_whole_matrix_solve() -> None:
    vm = vehicle.train_matrices(load_scenario("train_e699_wagons"))
    om = 2 * np.pi * np.geomspace(0.5, 500.0, 200)
    D = vm.K[None] + 1j * om[:, None, None] * vm.B[None] - om[:, None, None] ** 2 * vm.M[None]
    E = np.zeros((vm.n_dof, vm.wheel_dofs.size))
    E[vm.wheel_dofs, np.arange(vm.wheel_dofs.size)] = 1.0
    ref = np.linalg.solve(D, np.broadcast_to(E, D.shape[:1] + E.shape))[:, vm.wheel_dofs]
    assert len(vehicle._uncoupled_blocks(vm)) > 1
    assert _rel(vehicle.wheel_receptance(vm, om), ref) < 1e-12


@pytest.mark.parametrize("name", ["skoda_e699_r65_sb8", "one_axle_uic60", "two_axle_uic60"])
def test_modal_wheel_receptance_equals_a_direct_solve(name: str) -> None:
    vm = vehicle.train_matrices(load_scenario(name))
    om = 2 * np.pi * np.geomspace(0.5, 2000.0, 300)
    D = vm.K[None] + 1j * om[:, None, None] * vm.B[None] - om[:, None, None] ** 2 * vm.M[None]
    E = np.zeros((vm.n_dof, vm.wheel_dofs.size))
    E[vm.wheel_dofs, np.arange(vm.wheel_dofs.size)] = 1.0
    ref = np.linalg.solve(D, np.broadcast_to(E, D.shape[:1] + E.shape))[:, vm.wheel_dofs]
    modal = vehicle._modal_receptance(vm.M, vm.B, vm.K, vm.wheel_dofs)
    assert modal is not None
    assert _rel(modal(om), ref) < 1e-12
    assert _rel(vehicle.wheel_receptance(vm, om), ref) < 1e-12


def test_modal_wheel_receptance_declines_a_damped_rigid_mode() -> None:
    vm = vehicle.train_matrices(load_scenario("two_axle_uic60"))
    B = vm.B + 1e3 * np.eye(vm.n_dof)  # dampers to the ground: no undamped rigid-body mode
    assert vehicle._modal_receptance(vm.M, B, vm.K, vm.wheel_dofs) is None
    M = vm.M.copy()
    M[0, 0] = 0.0  # a massless DOF: no Cholesky factor
    assert vehicle._modal_receptance(M, vm.B, vm.K, vm.wheel_dofs) is None


def _hill_reference(sy: mp.MovingSystem, om: np.ndarray, N: int,
                    nodes: tuple[np.ndarray, np.ndarray, float]) -> dict[str, np.ndarray]:
    """v1 and Q1 operators (all rows) element by element from the separable formula."""
    pt, v, x = sy.track, sy.speed, sy.positions
    d, b = pt.spacing, pt.beam
    kap, wk, kend = nodes
    n = np.arange(-N, N + 1)
    p, nh = x.size, n.size
    wq = wk / (2 * np.pi)
    beta = kap[None, :] - 2 * np.pi * n[:, None] / d
    E = np.exp(-1j * beta[:, None, :] * x[None, :, None])  # (nh, p, nk)
    hat = d * np.sinc(0.5 * d * beta / np.pi) ** 2
    out = {"v1": np.zeros((om.size, nh * p, nh * p), complex), "Q1": None}
    out["Q1"] = np.zeros_like(out["v1"])
    for f, w in enumerate(om):
        omf = w + kap * v
        K = pt.seat_impedance(omf)
        C = K / (d + K * bay.periodic_flexibility(b, omf, kap, d)) * wq
        G = 1.0 / bay.beam_stiffness(b, beta, omf[None, :])  # (nh, nk)
        U = (G[:, None, :] * E).reshape(nh * p, -1)
        W = (G[:, None, :] * np.conj(E)).reshape(nh * p, -1)
        Z = (hat[:, None, :] * E).reshape(nh * p, -1)
        out["v1"][f] = -(U * C) @ W.T
        out["Q1"][f] = (Z * C) @ W.T
        for i in range(nh):
            blk = slice(i * p, (i + 1) * p)
            out["v1"][f][blk, blk] += (G[i] * wq * E[i]) @ np.conj(E[i]).T
    out["v1"][:, np.arange(nh * p), np.arange(nh * p)] += mp._tail_v1(pt, v, kend)
    return out


def test_hill_operator_equals_the_separable_formula_element_by_element() -> None:
    sc = load_scenario("one_axle_uic60", ['track.support="discrete"'])
    sy = mp.moving_system(sc, 20.0)
    sy = dataclasses.replace(sy, positions=np.array([0.13, 0.13 - 2.5, 0.13 - 4.1]),
                             k_lin=np.repeat(sy.k_lin, 3),
                             static_loads=np.repeat(sy.static_loads, 3))
    N = 1
    om = 2 * np.pi * np.array([3.0, 37.0, 180.0])
    nodes = mp.wavenumber_nodes(sy, float(om.max()) + N * sy.passing, N)
    ref = _hill_reference(sy, om, N, nodes)
    p = sy.positions.size
    for rows in ("all", "centre"):  # outer products / distinct-distance kernels
        got = mp.hill_operator(sy, om, N, ("Q1",), rows=rows, nodes=nodes)
        assert _rel(got["v1"], ref["v1"]) < 1e-10, rows
        q1 = ref["Q1"] if rows == "all" else ref["Q1"][:, N * p:(N + 1) * p]
        assert _rel(got["Q1"], q1) < 1e-10, rows
