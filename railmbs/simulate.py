"""One passage: static equilibrium, then the time integration, recording and outputs.

:func:`simulate` builds the plan (:mod:`railmbs.plan`) and the Exudyn system
(:mod:`railmbs.model`), solves the static equilibrium with the wheels standing at their start
positions (speed 0, Exudyn ``SolveStatic`` started from the linearised solution), copies it into
the initial configuration and integrates the passage with generalized-alpha at a constant step.

Recording: a ``PreStepUserFunction`` (called before each step, with the state of the previous
one) copies only the coordinates the outputs need -- the vehicle, the four rail coordinates of the
element under each wheel, the rail and sleeper coordinates of the two seats around each wheel
(continuous support: the six sleeper-layer nodes around it) and of the recorded sleepers, their
velocities and the sleeper accelerations -- whose indices are precomputed for every step, since
the wheel positions are known in advance. Outputs are evaluated afterwards, vectorised.

Jacobian policy: modified Newton keeps the system Jacobian, but the contact stiffness in it sits
on the element under each wheel at the time of the last update. The same pre-step function asks
Exudyn for a Jacobian update (``solver.conv.jacobianUpdateRequested``) whenever a wheel has run
``jacobian_distance`` since the last one (default: 3/8 of an element), which keeps Newton at about
one to two iterations per step without paying a factorisation every step.
"""
from __future__ import annotations

import contextlib
import math
import signal
import threading
import time
from collections.abc import Iterator, Sequence
from types import FrameType
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from railmbs import require_exudyn
from railmbs.plan import PassagePlan, PlanError, make_plan
from railmbs.results import TimeResult

if TYPE_CHECKING:
    from frequency.scenario import Scenario
    from frequency.scenario.simulation import DippedJoint, WheelFlat
    from railmbs.model import BuiltModel
    from railmbs.track_assembly import TrackModel

__all__ = ["simulate", "SimulationError", "run_passage"]


class SimulationError(RuntimeError):
    """The solver failed (after Exudyn's adaptive step reduction)."""


@contextlib.contextmanager
def _signals_stop(state: dict[str, Any]) -> Iterator[None]:
    """During the time integration, SIGINT and SIGTERM end the run cleanly.

    Exudyn turns an exception raised inside a user function (``KeyboardInterrupt`` included) into
    a solver error with its own multi-line traceback, so the handlers only record the signal; the
    pre-step function then returns False (Exudyn stops after the step) and the signal's previous
    handler is called here, outside Exudyn (``KeyboardInterrupt`` for SIGINT). Only signals that
    already have a Python handler are taken over (a pool worker, whose SIGINT is ignored and whose
    SIGTERM kills it at once, is left as it is); main thread only (Python's rule).
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    sigs = [s for s in (signal.SIGINT, signal.SIGTERM) if callable(signal.getsignal(s))]
    previous = {s: signal.getsignal(s) for s in sigs}

    def record(signum: int, frame: FrameType | None) -> None:
        state["signal"] = signum

    for s in sigs:
        signal.signal(s, record)
    try:
        yield
    finally:
        for s in sigs:
            signal.signal(s, previous[s])
    received = state.get("signal")
    if received:
        handler = previous[signal.Signals(received)]
        if callable(handler):
            handler(received, None)  # KeyboardInterrupt, or the CLI's Terminated
        raise KeyboardInterrupt


def _cubic_weights(t: np.ndarray) -> np.ndarray:
    """Cubic Lagrange weights (..., 4) of equally spaced nodes at -1, 0, 1, 2 for 0 <= t <= 1."""
    return np.stack([-t * (t - 1) * (t - 2) / 6.0, (t + 1) * (t - 1) * (t - 2) / 2.0,
                     -(t + 1) * t * (t - 2) / 2.0, (t + 1) * t * (t - 1) / 6.0], axis=-1)


def _layer_stencil(t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Node offsets (6,) and weights (..., 6) of the continuous sleeper layer at the wheel.

    The layer's nodal values alpha_h are a Galerkin (L2) projection onto the linear field: they
    keep the local integrals (the linear field is right on average) but its chord lies up to
    O(l_e^2 v2'') off the field under the curved deflection -- a ripple at v/l_e (static Q1 under
    the moving wheel: 3.8 % peak to peak at l_e = 0.20 m). Undoing the projection at the nodes,
    f_i = (P_{i-1} + 10 P_i + P_{i+1}) / 12 (the consistent-mass row is P_i + l_e^2 P''/6 =
    f_i + l_e^2 f''/12), and interpolating f with the cubic through the four nodes around the
    wheel leaves 0.35 % (0.07 % at l_e = 0.10 m), mean +0.3 % (+0.03 %) against the Winkler beam.
    """
    D = np.zeros((4, 6))
    for k in range(4):
        D[k, k:k + 3] = np.array([1.0, 10.0, 1.0]) / 12.0
    return np.arange(-2, 4), _cubic_weights(t) @ D


class _Recorder:
    """Precomputed per-step gather indices and the recorded arrays."""

    def __init__(self, plan: PassagePlan, bm: BuiltModel, offsets: dict[str, int]) -> None:
        tr = bm.track
        nt = plan.n_steps + 1
        t = plan.t
        self.nt = nt
        self.h = plan.h
        p = plan.x0.size
        x = plan.x0[None, :] + plan.speed * t[:, None]  # (nt, p)
        self.x = x
        o_v, o_r, o_s = offsets["vehicle"], offsets["rail"], offsets["sleeper"]
        N = bm.n_vehicle
        na = tr.n_alpha

        def g_track(i: ArrayLike) -> np.ndarray:  # track coordinate index -> global ODE2 index
            i = np.asarray(i)
            return np.where(i < tr.n_rail, o_r + i, o_s + (i - tr.n_rail))

        idx4, self.N = tr.shape(x)  # (nt, p, 4)
        # seat elements around each wheel
        sx = tr.seat_x
        sa = np.clip(np.searchsorted(sx, x, side="right") - 1, 0, sx.size - 2)
        sb = sa + 1
        self.lam = (x - sx[sa]) / (sx[sb] - sx[sa])
        self.sa, self.sb = sa, sb
        # sleeper-layer stencil: the two seats around the wheel (discrete: linear between them);
        # continuous: the four nodes sa-1 .. sa+2, cubic Lagrange through the nodal values
        if tr.support == "continuous":
            offs, self.wst = _layer_stencil(self.lam)
        else:
            offs = np.arange(2)
            self.wst = np.stack([1.0 - self.lam, self.lam], axis=-1)
        self.stencil = np.clip(sa[..., None] + offs, 0, sx.size - 1)  # (nt, p, ns)
        ns = offs.size
        # recorded sleepers (nearest seat element to each requested position)
        rec = np.unique(np.abs(sx[None, :] - plan.recorded_x[:, None]).argmin(axis=1))
        self.rec = rec
        self.rec_x = sx[rec]

        # (..., 1 + na): rail w of the seat node, then alpha
        def seat_cols(s: np.ndarray) -> np.ndarray:
            w = 2 * tr.seat_node[s][..., None]
            a = tr.alpha_index(np.ravel(s)).reshape(np.shape(s) + (na,))
            return np.concatenate([w, a], axis=-1)

        veh = np.broadcast_to(o_v + np.arange(N), (nt, N))
        # recorded sleepers on continuous support: the layer nodes i-1, i, i+1 (the projection
        # is undone at the node as under the wheel, _layer_stencil); discrete: the sleeper itself
        nb = np.array([-1, 0, 1]) if tr.support == "continuous" else np.array([0])
        self.rec_nb = np.clip(rec[:, None] + nb[None, :], 0, sx.size - 1)  # (nrec, nnb)
        rec_al = np.broadcast_to(g_track(tr.alpha_index(self.rec_nb.ravel())).ravel(),
                                 (nt, self.rec_nb.size * na))
        cols_q = [veh, g_track(idx4).reshape(nt, -1),
                  g_track(seat_cols(sa)).reshape(nt, -1), g_track(seat_cols(sb)).reshape(nt, -1),
                  np.broadcast_to(g_track(seat_cols(rec)).ravel(), (nt, rec.size * (1 + na))),
                  g_track(tr.alpha_index(self.stencil.ravel())).reshape(nt, -1), rec_al]
        self.IQ = np.ascontiguousarray(np.concatenate(cols_q, axis=1), dtype=np.int64)
        # velocities: the element under each wheel, the seat blocks and the stencil
        self.IV = self.IQ[:, N:]
        _, self.B = tr.curvature(x)  # (nt, p, 4) curvature functions, same element as N
        cols_a = [g_track(tr.alpha_index(self.stencil.ravel())).reshape(nt, -1), rec_al]
        self.IA = np.ascontiguousarray(np.concatenate(cols_a, axis=1), dtype=np.int64)
        self.Rq: np.ndarray = np.full(self.IQ.shape, np.nan)  # (nt, n_q) recorded coordinates
        self.Rv: np.ndarray = np.full(self.IV.shape, np.nan)
        self.Ra: np.ndarray = np.full(self.IA.shape, np.nan)
        self.layout = dict(N=N, p=p, na=na, nrec=rec.size, ns=ns, nnb=nb.size)

    def record(self, k: int, q: np.ndarray, v: np.ndarray, a: np.ndarray) -> None:
        self.Rq[k] = q[self.IQ[k]]
        self.Rv[k] = v[self.IV[k]]
        self.Ra[k] = a[self.IA[k]]

    def fill_missing(self) -> int:
        """Interpolate rows not recorded (steps split by adaptive step reduction); count them."""
        bad = np.isnan(self.Rq[:, 0])
        nb = int(bad.sum())
        if nb:
            good = np.nonzero(~bad)[0]
            for R in (self.Rq, self.Rv, self.Ra):
                for c in range(R.shape[1]):
                    R[bad, c] = np.interp(np.nonzero(bad)[0], good, R[good, c])
        return nb


def run_passage(scenario: Scenario, plan: PassagePlan, floor: bool = False,
                progress: bool = False, jacobian_distance: float | None = None,
                record: bool = True, n_steps: int | None = None,
                lookahead: bool = True, reuse_model: bool = False) -> dict[str, Any]:
    """Build, statically equilibrate and integrate one passage.

    Parameters
    ----------
    scenario : Scenario
    plan : PassagePlan
    floor : bool
        Contact replaced by fixed springs (benchmark floor).
    progress : bool
        Show a tqdm progress bar.
    jacobian_distance : float, optional
        Distance run between requested Jacobian updates [m]; default 3 le / 8; 0 disables requests.
    record : bool
        Record outputs (the benchmark can switch it off to time the bare solver).
    n_steps : int, optional
        Integrate only this many steps (benchmarks).
    lookahead : bool
        Average the contact Jacobian over the distance to the next update (see
        :meth:`railmbs.contact.MovingContact.jacobian_function`).
    reuse_model : bool
        Reuse the Exudyn system of the previous passage of the same case in this process
        (:func:`railmbs.model.cached_model`; identical results, no rebuild).

    Returns
    -------
    dict
        ``model``, ``recorder``, ``solver``, ``wall_static``, ``wall_dynamic``, ``cpu_dynamic``
        (process CPU time of the integration [s]), ``steps``,
        ``newton_iterations``, ``jacobians``, ``missing_rows``.
    """
    import exudyn as exu

    from railmbs.model import build_model, cached_model, solver_settings

    bm = (cached_model if reuse_model else build_model)(scenario, plan, floor=floor)
    mbs = bm.mbs
    mbs.Assemble()
    nst = plan.n_steps if n_steps is None else int(n_steps)
    ss = solver_settings(plan, end_time=nst * plan.h, n_steps=nst)
    t0 = time.perf_counter()
    try:
        mbs.SolveStatic(ss)
    except Exception as exc:  # exudyn.SolverError
        raise SimulationError(f"static equilibrium failed: {exc}") from None
    wall_static = time.perf_counter() - t0
    sd = mbs.systemData
    q_static = np.array(sd.GetODE2Coordinates())
    sd.SetODE2Coordinates(q_static.tolist(), exu.ConfigurationType.Initial)
    sd.SetODE2Coordinates_t([0.0] * q_static.size, exu.ConfigurationType.Initial)
    if bm.contact is not None:
        bm.contact.moving = True

    offsets = {k: mbs.GetNodeODE2Index(n) for k, n in bm.nodes.items()}
    if offsets["sleeper"] - offsets["rail"] != bm.track.n_rail:  # rail nodes must be contiguous
        raise SimulationError("internal: rail coordinates are not contiguous")
    rec = _Recorder(plan, bm, offsets) if record else None
    solver = exu.MainSolverImplicitSecondOrder()
    jd = 0.375 * plan.le if jacobian_distance is None else float(jacobian_distance)
    step_jac = (jd / (plan.speed * plan.h)) if jd > 0 and bm.contact is not None else math.inf
    if bm.contact is not None:
        bm.contact.jac_span = min(jd, plan.le) if lookahead else 0.0  # within the 3-node stencil
    state = {"next_jac": step_jac, "jac_req": 0, "t_prev": 0.0}
    inv_h = 1.0 / plan.h
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=nst, unit="step", desc="passage", mininterval=0.5)
        state["shown"] = 0
    Cur = exu.ConfigurationType.Current

    def pre_step(mbs: Any, t: float) -> bool:
        # called before the step to t (= t_{n+1}); the current coordinates are those at the end
        # of the previous step, i.e. at the t of the previous call (0 at the first call)
        if state.get("signal"):
            return False  # Ctrl-C or SIGTERM: Exudyn ends the integration after this step
        u = t * inv_h
        k = int(u + 0.5)
        if rec is not None:
            tp = state["t_prev"]
            kp = int(tp * inv_h + 0.5)
            if abs(tp * inv_h - kp) < 1e-6 and kp < rec.nt:
                rec.record(kp, sd.GetODE2Coordinates(Cur), sd.GetODE2Coordinates_t(Cur),
                           sd.GetODE2Coordinates_tt(Cur))
        state["t_prev"] = t
        bm.follow(t)
        if k >= state["next_jac"]:
            solver.conv.jacobianUpdateRequested = True
            state["jac_req"] += 1
            state["next_jac"] = k + step_jac
        if bar is not None and k - state["shown"] >= 200:
            bar.update(k - state["shown"])
            state["shown"] = k
        return True

    mbs.SetPreStepUserFunction(pre_step)
    t0 = time.perf_counter()
    c0 = time.process_time()
    try:
        with _signals_stop(state):
            # exudyn's __init__.pyi declares SolveSystem(mainSystem, simulationSettings)
            # without self
            ok = solver.SolveSystem(mbs, ss)  # type: ignore[call-arg, misc]
    except Exception as exc:
        raise SimulationError(f"time integration failed: {exc}") from None
    finally:
        if bar is not None:
            bar.update(nst - state["shown"])
            bar.close()
    wall_dyn = time.perf_counter() - t0
    cpu_dyn = time.process_time() - c0
    if not ok:
        raise SimulationError("time integration failed (Newton did not converge even with "
                              "Exudyn's adaptive step reduction)")
    missing = 0
    if rec is not None:
        tc = state["t_prev"]  # the state after the last step
        kc = int(tc * inv_h + 0.5)
        if kc < rec.nt:
            rec.record(kc, sd.GetODE2Coordinates(Cur), sd.GetODE2Coordinates_t(Cur),
                       sd.GetODE2Coordinates_tt(Cur))
        missing = rec.fill_missing()
    return {
        "model": bm, "recorder": rec, "solver": solver, "wall_static": wall_static,
        "wall_dynamic": wall_dyn, "cpu_dynamic": cpu_dyn, "steps": nst,
        "newton_iterations": int(solver.it.newtonStepsCount),
        "jacobians": int(solver.it.newtonJacobiCount) if hasattr(solver.it, "newtonJacobiCount")
        else (bm.contact.calls_jac if bm.contact is not None else 0),
        "jacobian_requests": state["jac_req"], "missing_rows": missing, "q_static": q_static,
    }


def _outputs(plan: PassagePlan, run: dict[str, Any]
             ) -> tuple[dict[str, np.ndarray], dict[str, np.ndarray]]:
    """Wheel and sleeper output arrays from the recorded coordinates."""
    bm, rec = run["model"], run["recorder"]
    tr = bm.track
    L = rec.layout
    N, p, na, nrec, ns = L["N"], L["p"], L["na"], L["nrec"], L["ns"]
    Rq, Rv, Ra = rec.Rq, rec.Rv, rec.Ra
    nt = rec.nt
    blk = 1 + na

    def split(R: np.ndarray, sizes: list[tuple[int, ...]]) -> list[np.ndarray]:
        out, o = [], 0
        for shape in sizes:
            n = int(np.prod(shape))
            out.append(R[:, o:o + n].reshape((nt,) + shape))
            o += n
        return out

    nnb = L["nnb"]
    seat_blocks = [(p, blk), (p, blk), (nrec, blk), (p, ns, na), (nrec, nnb, na)]
    qv, q4, qa, qb, qr, qs, qn = split(Rq, [(N,), (p, 4)] + seat_blocks)
    v4, va, vb, vr, vs, vn = split(Rv, [(p, 4)] + seat_blocks)
    as_, an = split(Ra, [(p, ns, na), (nrec, nnb, na)])
    if tr.support == "continuous":
        # fixed-sleeper read-outs: the layer's nodal values are a Galerkin projection (right on
        # average, its chord O(l_e^2 v2'') off the field: peak v2 +1.2 %, Q1 -2.3..-2.8 % at
        # 0.2 m); undone at the node, f_i = (P_{i-1} + 10 P_i + P_{i+1}) / 12, as under the wheel
        wu = np.array([1.0, 10.0, 1.0]) / 12.0
        qr = np.concatenate([qr[..., :1], np.einsum("k,tnka->tna", wu, qn)], axis=-1)
        vr = np.concatenate([vr[..., :1], np.einsum("k,tnka->tna", wu, vn)], axis=-1)
        ar = np.einsum("k,tnka->tna", wu, an)
    else:
        ar = an[:, :, 0, :]

    wd = plan.vehicle.wheel_dofs
    z = qv[:, wd]
    v1 = np.einsum("tpi,tpi->tp", q4, rec.N)
    r = plan.r_table[:nt]
    if bm.contact is not None:
        # the contact law with the element's local compliance c(xi) in series; the rail under the
        # wheel deflects by the interpolated N . q_e plus the local c F (railmbs.contact)
        e = np.clip(np.floor(rec.x / tr.le), 0, tr.x_nodes.size - 2)
        c_loc = bm.contact.compliance(rec.x / tr.le - e)
        Q, _ = bm.contact.series_law(z - v1 + r, c_loc)
        v1 = v1 + c_loc * Q
    else:
        Q = plan.static_loads + plan.k_lin * (z - v1 + r - plan.p_static)

    def seat_quantities(qs: np.ndarray, vs: np.ndarray, s: np.ndarray
                        ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        w, al = qs[..., 0], qs[..., 1:]
        wt, alt = vs[..., 0], vs[..., 1:]
        v2 = al @ tr.seat
        v2t = alt @ tr.seat
        Q1 = (tr.pad_k[s] * (w - v2) + tr.pad_c[s] * (wt - v2t)) * tr.q1_scale[s]
        Q2 = al @ tr.ground_force + alt @ tr.ground_force_damping
        return Q1, v2, Q2

    # sleeper-layer read-out at the wheel through the stencil weights
    def at_wheel(a: np.ndarray, vec: np.ndarray) -> np.ndarray:
        return np.einsum("tpk,tpk->tp", a @ vec, rec.wst)

    v2 = at_wheel(qs, tr.seat)
    Q2 = at_wheel(qs, tr.ground_force) + at_wheel(vs, tr.ground_force_damping)
    if tr.support == "continuous":
        # the foundation's definition at the contact point: pad force per metre
        # k1 (w - v2) + b1 (w' - v2') times d, with w and w' from the rail element's shape
        # functions and v2 = seat . alpha(x) through the four nodes around the wheel
        v1t = np.einsum("tpi,tpi->tp", v4, rec.N)
        v2t = at_wheel(vs, tr.seat)
        k_seat = tr.pad_k[rec.sa] * tr.q1_scale[rec.sa]
        c_seat = tr.pad_c[rec.sa] * tr.q1_scale[rec.sa]
        Q1 = k_seat * (v1 - v2) + c_seat * (v1t - v2t)
    else:  # discrete: linear between the two sleepers around the wheel (frequency/'s definition)
        Q1a, _, _ = seat_quantities(qa, va, rec.sa)
        Q1b, _, _ = seat_quantities(qb, vb, rec.sb)
        Q1 = (1 - rec.lam) * Q1a + rec.lam * Q1b
    wheel = {
        "Q": Q, "v1": v1, "z": z, "r": r, "Q1": Q1, "v2": v2, "Q2": Q2,
        "M1": _moment(plan, tr, rec, q4, Q, Q1),
        "a2": at_wheel(as_, tr.seat),
    }
    Q1r, v2r, Q2r = seat_quantities(qr, vr, rec.rec[None, :])
    sleeper = {"Q1": Q1r, "Q2": Q2r, "v2": v2r, "a2": ar @ tr.seat}
    return wheel, sleeper


def _moment(plan: PassagePlan, tr: TrackModel, rec: _Recorder, q4: np.ndarray, Q: np.ndarray,
            Q1: np.ndarray) -> np.ndarray:
    """Rail bending moment under each wheel M1 = -EI w'' (sagging positive) [N m].

    -EI B . q_e (:func:`railmbs.rail_fe.hermite_curvature`) is linear within the element, while
    the moment has a kink under the point load: alone it converges only like O(l_e) (static,
    continuous support: -12 %, -3.3 %, -3.4 % at l_e = 0.20, 0.10, 0.05 m, depending on where in
    the element the wheel stands) and jumps at every element boundary (a line at v/l_e). The
    element's local solution with its end displacements and rotations held, i.e. the clamped
    Euler beam of length l_e under the contact force Q at xi (2 Q l_e xi^2 (1 - xi)^2) and the
    continuous foundation's reaction q1 = Q1 / d per metre over the element (-q1 l_e^2
    (6 xi - 6 xi^2 - 1) / 12; none on discrete support, whose pads sit at nodes), is added:
    -0.01 %, -0.0002 % at l_e = 0.20, 0.10 m. Rail inertia within the element is left out; for
    the Timoshenko rail the Euler local solution is used.
    """
    le = tr.le
    xi = np.clip(rec.x / le - np.clip(np.floor(rec.x / le), 0, tr.x_nodes.size - 2), 0.0, 1.0)
    m_fe = -plan.rail.EI * np.einsum("tpi,tpi->tp", q4, rec.B)
    # discrete support: the pads act at the nodes only, no reaction within the element
    q1 = Q1 / tr.spacing if tr.support == "continuous" else 0.0 * Q1
    return (m_fe + 2.0 * Q * le * xi**2 * (1.0 - xi) ** 2
            - q1 * le**2 * (6.0 * xi - 6.0 * xi**2 - 1.0) / 12.0)


def simulate(scenario: Scenario, seed: int | np.random.SeedSequence | None = None,
             contact: str | None = None,
             defects: Sequence[dict[str, Any] | WheelFlat | DippedJoint] | None = None,
             progress: bool = True,
             jacobian_distance: float | None = None,
             reuse_model: bool = False) -> TimeResult:
    """Simulate one passage of the scenario's train over the track.

    Parameters
    ----------
    scenario : Scenario
        Validated scenario (``[simulation]`` holds the numerical settings).
    seed : int or numpy.random.SeedSequence, optional
        Roughness seed (default ``simulation.seed``); an int n draws the profile from
        ``numpy.random.SeedSequence(n)``, a ``SeedSequence`` (e.g. a child of ``spawn``) is used
        as it is.
    contact : {"hertz", "linear"}, optional
        Contact law (default ``simulation.contact``).
    defects : list, optional
        Defects (mappings as from :func:`frequency.defects.parse_defect`, or models) replacing
        ``simulation.defects``.
    progress : bool
        tqdm progress bar.
    jacobian_distance : float, optional
        Distance between requested Jacobian updates [m] (default 3/8 of an element).
    reuse_model : bool
        Reuse the model of the previous passage of the same case in this process (ensemble
        workers; identical results).

    Returns
    -------
    TimeResult

    Raises
    ------
    PlanError
        Inconsistent parameters (a ``ValueError``).
    SimulationError
        The solver failed.
    """
    require_exudyn()
    plan = make_plan(scenario, seed=seed, contact=contact, defects=defects)
    run = run_passage(scenario, plan, progress=progress, jacobian_distance=jacobian_distance,
                      reuse_model=reuse_model)
    wheel, sleeper = _outputs(plan, run)
    bm = run["model"]
    info = {
        "dof": bm.n_coords, "rail_coordinates": bm.track.n_rail,
        "sleeper_coordinates": bm.track.n_coords - bm.track.n_rail,
        "vehicle_dof": bm.n_vehicle, "steps": run["steps"], "time_step": plan.h,
        "simulated_time": plan.end_time, "wall_static": run["wall_static"],
        "wall_dynamic": run["wall_dynamic"],
        "simulated_s_per_wall_s": plan.end_time / max(run["wall_dynamic"], 1e-12),
        "newton_iterations": run["newton_iterations"],
        "jacobian_updates": bm.contact.calls_jac if bm.contact is not None else 0,
        "force_calls": bm.contact.calls_force if bm.contact is not None else 0,
        "missing_rows": run["missing_rows"], "element_length": bm.track.le,
        "track_length": bm.track.length, "f_max": plan.f_max, "f_contact": plan.f_contact,
        "contact": plan.contact, "seed": _seed_info(plan.seed), "speed": plan.speed,
        "support": bm.track.support, "sleeper_model": scenario.track.sleeper.model,
        "rail_beam": plan.rail.beam, "warnings": list(plan.warnings),
    }
    return TimeResult(
        t=plan.t, t_eval=plan.t_eval, wheel=wheel, speed=plan.speed, sleeper=sleeper,
        wheel_positions=plan.a, wheel_x=run["recorder"].x, sleeper_x=run["recorder"].rec_x,
        static_loads=plan.static_loads, k_lin=plan.k_lin, info=info,
        profile_s=plan.rail_profile_s, profile_z=plan.rail_profile_z,
        x_lead0=float(plan.x0[0]), scenario_name=scenario.name, scenario=scenario,
        seed=plan.seed if isinstance(plan.seed, int) else None,
    )


def _seed_info(seed: int | np.random.SeedSequence) -> int | str:
    """JSON-able seed: the int, or entropy and spawn key of a ``SeedSequence``."""
    if isinstance(seed, np.random.SeedSequence):
        return f"SeedSequence(entropy={seed.entropy}, spawn_key={tuple(seed.spawn_key)})"
    return seed


__all__ += ["PlanError"]
