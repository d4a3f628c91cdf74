"""Build the Exudyn multibody system of one passage.

With :mod:`railmbs.simulate` the only module that touches Exudyn objects. Three kinds of
``ObjectGenericODE2`` make the whole model:

1. **vehicle** over one ``NodeGenericODE2`` with the N DOFs of
   :func:`frequency.vehicle.train_matrices` (the same M, K, B as the frequency domain, gravity as
   ``forceVector``);
2. **track** over the rail nodes (``RAIL_BLOCK`` FE nodes of 2 coordinates each) and the
   sleeper-layer node, with the sparse M, K, D of :func:`railmbs.track_assembly.build_track`;
3. **contact**: one object over [vehicle node, two rail nodes per wheel] with the Python force
   and Jacobian user functions of :class:`railmbs.contact.MovingContact` (empty mass and
   stiffness); its rail nodes follow the wheels (:meth:`BuiltModel.follow`).

The linear objects get a ``jacobianUserFunction`` returning an empty sparse matrix, so Exudyn uses
their K and D directly instead of differentiating them numerically. ``floor=True`` replaces the
contact by fixed linear springs k_lin from each wheel to ground (same mesh, no user function): the
cost floor of Exudyn for that mesh.

A ``SystemContainer`` cannot be pickled: call :func:`build_model` inside each worker process.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from railmbs.contact import Coordinates, JacobianFunction, MovingContact
from railmbs.track_assembly import TrackModel, build_track

if TYPE_CHECKING:
    from frequency.scenario import Scenario
    from railmbs.plan import PassagePlan

__all__ = ["BuiltModel", "build_model", "static_guess", "newton_absolute_tolerance",
           "cached_model", "RAIL_BLOCK"]

#: FE nodes per Exudyn rail node (2 coordinates each): Exudyn gathers an object's coordinates
#: node by node in every residual, so fewer, larger nodes make the track object cheaper; the
#: contact object spans 2 blocks per wheel (:class:`railmbs.contact.MovingContact`). The system's
#: coordinates and their order are the same for any block size.
RAIL_BLOCK = 4


@dataclass
class BuiltModel:
    """Handles of a built model.

    Attributes
    ----------
    SC, mbs : exudyn SystemContainer and MainSystem
    track : TrackModel
    contact : MovingContact or None (``floor=True``)
    nodes : dict
        ``vehicle``, ``rail`` (the first rail node), ``sleeper`` node numbers.
    n_vehicle : int
        Vehicle DOFs N.
    q_guess : ndarray
        Linearised static solution over [vehicle, rail, sleeper] coordinates [m, rad].
    contact_object : int
        Exudyn object number of the contact object (-1: floor model).
    rail_node_numbers : list
        Exudyn rail node numbers, each over ``block`` consecutive FE nodes (the last one may
        hold fewer).
    block : int
        FE nodes per Exudyn rail node.
    """

    SC: Any  # exudyn handles; its stubs are wrong in places (GetODE2Coordinates -> ndarray)
    mbs: Any
    track: TrackModel
    contact: MovingContact | None
    nodes: dict[str, Any]
    n_vehicle: int
    q_guess: np.ndarray
    contact_object: int = -1
    rail_node_numbers: list[Any] = field(default_factory=list)
    block: int = 1

    def contact_nodes(self) -> list[Any]:
        """Exudyn node numbers of the contact object: vehicle node, then its rail nodes."""
        if self.contact is None:
            raise ValueError("the floor model (floor=True) has no contact object")
        return [self.nodes["vehicle"]] + [self.rail_node_numbers[g] for g in self.contact.nodes]

    def follow(self, t: float) -> bool:
        """Move the contact object's rail nodes to the elements under the wheels at time t.

        Between steps only (pre-step function): ``nodeNumbers`` and the local-to-global lists
        are updated (~40 us for 1612 coordinates, once per element crossing). Returns True if the
        nodes changed.
        """
        if self.contact is None or not self.contact.follow(t):
            return False
        self.mbs.SetObjectParameter(self.contact_object, "nodeNumbers", self.contact_nodes())
        self.mbs.AssembleLTGLists()
        return True

    @property
    def n_coords(self) -> int:
        """Total number of ODE2 coordinates."""
        return self.n_vehicle + self.track.n_coords


def _rail_slices(N: int, n_rail: int, block: int) -> list[tuple[int, int]]:
    """Global coordinate ranges [a, b) of the rail nodes, ``block`` FE nodes (2 coords) each."""
    step = 2 * block
    return [(N + a, N + min(a + step, n_rail)) for a in range(0, n_rail, step)]


def _sparse_container(exu: Any, A: sp.csr_matrix) -> Any:
    mc = exu.MatrixContainer()
    A = sp.csr_matrix(A)
    A.eliminate_zeros()
    mc.SetWithSparseMatrix(A)
    return mc


def _empty_container(exu: Any, n: int) -> Any:
    mc = exu.MatrixContainer()
    mc.SetWithSparseMatrixCSR(n, n, np.zeros((0, 3)), useDenseMatrix=False)
    return mc


def static_guess(plan: PassagePlan, track: TrackModel, floor: bool = False) -> np.ndarray:
    """Linear static solution with contact springs k_lin at the static loads (scipy).

    Unknowns [vehicle (N), track]; the contact spring of wheel j acts between z_j and the rail
    deflection at x0_j and is pre-loaded so that it carries Q0_j at penetration p0_j. Used as the
    starting point of Exudyn's static solve (a wheel not pressed into the rail makes the Hertz
    Jacobian singular).
    """
    vm = plan.vehicle
    N = vm.n_dof
    n = N + track.n_coords
    idx, Nsh = track.shape(plan.x0)
    rows: list[np.ndarray] = []
    cols: list[np.ndarray] = []
    vals: list[np.ndarray] = []
    f = np.zeros(n)
    f[:N] = vm.gravity_load
    for j, wd in enumerate(vm.wheel_dofs):
        g_idx = np.concatenate([[wd], N + idx[j]])
        g = np.concatenate([[1.0], -Nsh[j]])
        k = plan.k_lin[j]
        if floor:
            g_idx, g = g_idx[:1], g[:1]
        rows.append(np.repeat(g_idx, g.size))
        cols.append(np.tile(g_idx, g.size))
        vals.append(k * np.outer(g, g).ravel())
        # F = Q0 + k (g.q + r0 - p0): move the constant to the right-hand side
        const = plan.static_loads[j] + k * (plan.r_table[0, j] - plan.p_static[j])
        if floor:
            const = 0.0
        f[g_idx] -= const * g
    Kc = sp.coo_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                       shape=(n, n))
    K = sp.block_diag([sp.csr_matrix(vm.K), track.K]) + Kc
    return spla.spsolve(sp.csc_matrix(K), f)


def build_model(scenario: Scenario, plan: PassagePlan, floor: bool = False) -> BuiltModel:
    """Create the Exudyn system of a passage (not yet assembled).

    Parameters
    ----------
    scenario : Scenario
        Validated scenario.
    plan : PassagePlan
        From :func:`railmbs.plan.make_plan`.
    floor : bool, optional
        Replace the moving contact by fixed wheel-ground springs (benchmark floor).
    """
    import exudyn as exu
    from exudyn.itemInterface import NodeGenericODE2, ObjectGenericODE2

    track = build_track(scenario, plan.rail, plan.track_length, plan.le, plan.end_zone,
                        plan.end_damping, plan.sleeper_shift)
    vm = plan.vehicle
    N = vm.n_dof
    q0 = static_guess(plan, track, floor)
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()

    def node(q: np.ndarray) -> Any:
        n = q.size
        return mbs.AddNode(NodeGenericODE2(
            referenceCoordinates=[0.0] * n, initialCoordinates=q.tolist(),
            initialCoordinates_t=[0.0] * n, numberOfODE2Coordinates=n))

    nr = track.n_rail
    n_veh = node(q0[:N])
    rail_nodes = [node(q0[a:b]) for a, b in _rail_slices(N, nr, RAIL_BLOCK)]
    n_sl = node(q0[N + nr:])

    def empty_jac(n: int) -> JacobianFunction:
        cont = _empty_container(exu, n)

        def jac(mbs: Any, t: float, itemNumber: int, q: Coordinates, q_t: Coordinates,
                fODE2: float, fODE2_t: float) -> Any:
            return cont
        return jac

    vis = {'show': False, 'color': [-1.0] * 4, 'triangleMesh': [], 'showNodes': False,
           'graphicsDataUserFunction': 0}
    Kv = sp.csr_matrix(vm.K)
    if floor:
        Kv = Kv + sp.csr_matrix((plan.k_lin, (vm.wheel_dofs, vm.wheel_dofs)), shape=(N, N))
    mbs.AddObject(ObjectGenericODE2(
        nodeNumbers=[n_veh], massMatrix=_sparse_container(exu, sp.csr_matrix(vm.M)),
        stiffnessMatrix=_sparse_container(exu, Kv),
        dampingMatrix=_sparse_container(exu, sp.csr_matrix(vm.B)),
        forceVector=list(map(float, vm.gravity_load)), jacobianUserFunction=empty_jac(N),
        visualization=vis))
    nt = track.n_coords
    mbs.AddObject(ObjectGenericODE2(
        nodeNumbers=rail_nodes + [n_sl], massMatrix=_sparse_container(exu, track.M),
        stiffnessMatrix=_sparse_container(exu, track.K),
        dampingMatrix=_sparse_container(exu, track.D), forceVector=[0.0] * nt,
        jacobianUserFunction=empty_jac(nt), visualization=vis))
    mc: MovingContact | None = None
    bm = BuiltModel(SC=SC, mbs=mbs, track=track, contact=None,
                    nodes={"vehicle": n_veh, "rail": rail_nodes[0], "sleeper": n_sl},
                    n_vehicle=N, q_guess=q0, rail_node_numbers=rail_nodes, block=RAIL_BLOCK)
    if not floor:
        mc = MovingContact(plan, track, vm.wheel_dofs, N, local=plan.local_compliance, exu=exu,
                           block=RAIL_BLOCK)
        bm.contact = mc
        nc = mc.n
        bm.contact_object = mbs.AddObject(ObjectGenericODE2(
            nodeNumbers=bm.contact_nodes(),
            massMatrix=_empty_container(exu, nc), stiffnessMatrix=_empty_container(exu, nc),
            dampingMatrix=_empty_container(exu, nc), forceVector=[0.0] * nc,
            # Exudyn's protocol says the force function returns an ndarray; it takes any
            # sequence (StdVector), and the user function returns a list on purpose (speed)
            forceUserFunction=mc.force_function(),  # type: ignore[arg-type]
            jacobianUserFunction=mc.jacobian_function(), visualization=vis))
    return bm


#: the model of the last case built in this process: (key, BuiltModel)
_CACHE: list[tuple[Any, BuiltModel]] = []


def _case_key(scenario: Scenario, plan: PassagePlan, floor: bool) -> tuple:
    """What the built model depends on besides the roughness (the passage's seed)."""
    return (scenario.model_dump_json(), floor, plan.contact, plan.le, plan.track_length,
            plan.end_zone, plan.end_damping, plan.sleeper_shift, plan.local_compliance, plan.h,
            plan.speed, np.asarray(plan.x0).tobytes(), np.asarray(plan.a).tobytes(),
            np.asarray(plan.k_lin).tobytes(), np.asarray(plan.static_loads).tobytes(),
            np.asarray(plan.p_static).tobytes())


def cached_model(scenario: Scenario, plan: PassagePlan, floor: bool = False) -> BuiltModel:
    """The Exudyn system of a passage, reused from the previous passage of the same case.

    A worker builds the model once per case (track matrices, Exudyn objects) and, for every
    further passage, only sets the new static guess as the nodes' initial coordinates and a new
    :class:`railmbs.contact.MovingContact` (the passage's roughness, fresh state) as the contact
    object's user functions; the caller assembles it again, so the passage starts from the same
    state as on a fresh build (bitwise identical records, ``tests/test_td_static.py``). One
    case is kept per process.
    """
    import exudyn as exu

    key = _case_key(scenario, plan, floor)
    if not _CACHE or _CACHE[0][0] != key:
        _CACHE[:] = [(key, build_model(scenario, plan, floor))]
        return _CACHE[0][1]
    bm = _CACHE[0][1]
    q0 = static_guess(plan, bm.track, floor)
    mbs, N, nr = bm.mbs, bm.n_vehicle, bm.track.n_rail
    mbs.SetNodeParameter(bm.nodes["vehicle"], "initialCoordinates", q0[:N].tolist())
    for nd, (a, b) in zip(bm.rail_node_numbers, _rail_slices(N, nr, bm.block)):
        mbs.SetNodeParameter(nd, "initialCoordinates", q0[a:b].tolist())
    mbs.SetNodeParameter(bm.nodes["sleeper"], "initialCoordinates", q0[N + nr:].tolist())
    bm.q_guess = q0
    if not floor:
        mc = MovingContact(plan, bm.track, plan.vehicle.wheel_dofs, N,
                           local=plan.local_compliance, block=bm.block)
        mc._exu = exu
        bm.contact = mc
        mbs.SetObjectParameter(bm.contact_object, "nodeNumbers", bm.contact_nodes())
        mbs.SetObjectParameter(bm.contact_object, "forceUserFunction", mc.force_function())
        mbs.SetObjectParameter(bm.contact_object, "jacobianUserFunction",
                               mc.jacobian_function())
    return bm


def newton_absolute_tolerance(plan: PassagePlan) -> float:
    """Absolute Newton tolerance of the passage [N]: ``newton_tolerance`` x R_ref.

    Exudyn's relative criterion compares the residual with the step's initial (predictor)
    residual. On a smooth rail that is the change of the wheels' consistent nodal loads per step,
    R_ref = sum Q0 min(1, v h / l_e) (~1 kN in one_axle_uic60 at 20 m/s, l_e = 0.1 m; the
    measured initial residual is ~120 N), with roughness it is ~10x larger (1.5 kN): the same
    residual after one iteration (0.2-0.35 N, set by the stored Jacobian's contact position) was
    accepted with roughness but not on the smooth rail, which took 1.7 iterations per step
    against 1.1. The absolute tolerance on the fixed scale R_ref makes the accepted residual the
    same in both cases (issue 11).
    """
    r_ref = float(np.sum(plan.static_loads)) * min(1.0, plan.speed * plan.h / plan.le)
    return float(plan.newton_tolerance) * r_ref


def solver_settings(plan: PassagePlan, end_time: float | None = None,
                    n_steps: int | None = None) -> Any:
    """Exudyn simulation settings for the passage (generalized-alpha, sparse LU, no files).

    Modified Newton with a Jacobian update per step: the contact stiffness sits on the element
    under each wheel, which moves every ~le/v; a Jacobian kept from an older step carries it on the
    wrong coordinates and costs extra iterations (see ``docs/time_domain.md``).
    """
    import exudyn as exu

    ss = exu.SimulationSettings()
    ss.solution.file.write = False
    ss.linearSolver.solverType = exu.LinearSolverType.EigenSparse
    ti = ss.timeIntegration
    ti.numberOfSteps = int(plan.n_steps if n_steps is None else n_steps)
    ti.endTime = float(plan.end_time if end_time is None else end_time)
    ti.startTime = 0.0
    ti.verboseMode = 0
    ti.stepInformation = 0
    ti.generalizedAlpha.spectralRadius = float(plan.spectral_radius)
    ti.generalizedAlpha.computeInitialAccelerations = True
    ti.newton.useModifiedNewton = True
    ti.newton.relativeTolerance = float(plan.newton_tolerance)
    ti.newton.absoluteTolerance = newton_absolute_tolerance(plan)
    ti.adaptiveStep = True
    ti.reuseConstantMassMatrix = True
    ss.show.computationTime = False
    ss.show.statistics = False
    st = ss.staticSolver
    st.newton.relativeTolerance = 1e-10
    # the residual's round-off floor grows with the element stiffness EI / l_e^3 (2e-6 N at
    # l_e = 0.025 m, where a fixed 1e-6 N stalled the static solve): 1e-9 of the train's weight
    st.newton.absoluteTolerance = max(1e-6, 1e-9 * float(np.sum(plan.static_loads)))
    st.numberOfLoadSteps = 1
    st.verboseMode = 0
    return ss
