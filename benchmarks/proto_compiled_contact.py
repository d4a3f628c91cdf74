"""Prototype (issue 16 target 2): the moving Hertz contact through Exudyn's compiled paths.

Case (b) of ``benchmarks/bench_td.py`` (the 10-DOF car on 60 m, discrete support, Hertz,
h = 1e-4 s, default mesh, 1612 coordinates) through :func:`railmbs.simulate.run_passage` (with
recording), these variants run interleaved (same machine load), best of ``--repeat``:

``model``
    the current model: one ``ObjectGenericODE2`` with Python force and Jacobian user functions
    (:class:`railmbs.contact.MovingContact`); the reference of the result differences;
``compiled_small``
    the same contact object without a Python force function: a compiled linear spring,
    ``stiffnessMatrix`` K_c = sum_j k_j g_j g_j^T (g_j = [1 at z_j, -N(xi_j) on the element's
    four rail coordinates]) and ``forceVector`` written once per step by the pre-step function:
    the Hertz law with the local compliance in series re-linearised (tangent) at the compression
    delta* predicted for the end of the step from the state at its start (q* = q + h v + h^2 a /
    2, shape functions and roughness at t_{n+1}): F = F(delta*) + k(delta*) (delta - delta*).
    Exudyn evaluates K_c q - f in C++ in every residual. The object keeps the Python contact's
    two rail blocks per wheel (moved at element crossings). At the requested Jacobian updates a
    Python function returns the averaged look-ahead contact Jacobian minus K_c (Exudyn adds the
    object's K on top of a user Jacobian);
``compiled_avg``
    the same with the object over the vehicle node and all rail nodes (no node changes);
``compiled``
    as ``compiled_avg`` with the Jacobian at the updates K_c alone (no look-ahead; an empty
    user function: without any, Exudyn differentiates the object numerically, dense);
``compiled_q``
    as ``compiled`` but linearised at the compression of the start of the step (no predictor);
``floor``
    fixed wheel-ground springs (Exudyn's floor for the mesh, no moving contact, no user
    function but the pre-step function);
``<variant>+<setting>``
    with one of the Exudyn 1.13.6 settings of :data:`SETTINGS` (Newmark, 2 threads, reused LU
    pattern, tight Newton tolerance, EigenSparseSymmetric, ...) or :data:`BUILD_MODS`.

Printed per variant: simulated s per CPU s and per wall s, ratio to the floor (CPU), Newton
iterations and Jacobian updates per step, the CPU time of the per-step update of the compiled
contact [us], and the result difference on the whole passage against ``model`` run with the same
setting: rms of dQ over the rms of Q, max |dQ| [N], max |dv1| over max |v1|. ``--breakdown``
adds one run per variant with Exudyn's solver timers (us per step).

Run: ``python benchmarks/proto_compiled_contact.py --repeat 2 --breakdown``.
"""
from __future__ import annotations

import argparse
import os
import sys
import time
from collections.abc import Callable
from typing import Any

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from bench_td import case  # noqa: E402

import railmbs.model as rmodel  # noqa: E402
from railmbs.plan import make_plan  # noqa: E402
from railmbs.simulate import _outputs, run_passage  # noqa: E402


class CompiledContact:
    """Per-step linearised Hertz contact in the compiled ``ObjectGenericODE2`` (see module doc).

    Parameters
    ----------
    bm : BuiltModel
        Built with the Python contact (used for the static solve); switched to the compiled
        form at the first step.
    h : float
        Time step [s].
    avg_jacobian : bool
        Keep Python's averaged look-ahead contact Jacobian (minus K_c) at the updates.
    predictor : {"taylor", "none"}
        Compression predicted at t_{n+1} from q, v, a at t_n, or taken with q at t_n.
    small : bool
        The object keeps the Python contact's few rail nodes under the wheels (moved at element
        crossings, ``AssembleLTGLists``) instead of spanning all rail nodes.
    """

    def __init__(self, bm: Any, h: float, avg_jacobian: bool = False,
                 predictor: str = "taylor", small: bool = False) -> None:
        import exudyn as exu

        self.exu = exu
        self.bm = bm
        self.mc = bm.contact
        self.h = h
        self.avg = avg_jacobian
        self.predictor = predictor
        self.switched = False
        self.small = small
        self.o_v = 0
        self.o_r = 0
        self.n = 0
        self.Kc = np.zeros((0, 3))
        self.updates = 0
        self.cpu_update = 0.0
        self.Cm = np.array(self.mc._C)
        self.xi_tab = np.linspace(0.0, 1.0, self.mc.n_ctab + 1)
        self.ar4 = np.arange(4)
        self._els: tuple[int, ...] = ()
        self._loc = self._glob = self._rc = np.zeros(0)

    def _switch(self) -> None:
        bm, mbs, mc = self.bm, self.bm.mbs, self.mc
        N = bm.n_vehicle
        co = bm.contact_object
        mbs.SetObjectParameter(co, "forceUserFunction", 0)
        if self.small:  # the Python contact's nodes (2 blocks per wheel), following the wheels
            mc.follow(0.0)
            self.n = mc.n
            mbs.SetObjectParameter(co, "nodeNumbers", bm.contact_nodes())
        else:
            self.n = N + bm.track.n_rail
            mbs.SetObjectParameter(co, "nodeNumbers",
                                   [bm.nodes["vehicle"]] + list(bm.rail_node_numbers))
        empty = np.zeros((0, 3))
        for name in ("massMatrix", "dampingMatrix"):
            m = self.exu.MatrixContainer()
            m.SetWithSparseMatrixCSR(self.n, self.n, empty, useDenseMatrix=False)
            mbs.SetObjectParameter(co, name, m)
        mbs.SetObjectParameter(co, "forceVector", np.zeros(self.n))
        if self.avg:
            me = self

            def jac_avg(mbs_: Any, t: float, item: int, q: Any, q_t: Any, f2: float,
                        f2t: float) -> Any:
                # Simpson average of k g g^T over the wheel positions until the next update
                # (railmbs.contact.MovingContact.jacobian_function), minus the stored K_c that
                # Exudyn adds on top of a user Jacobian
                dt = mc.jac_span / mc.speed
                parts = []
                for ts, ws in ((t, 1 / 6), (t + 0.5 * dt, 4 / 6), (t + dt, 1 / 6)):
                    r = mc._rough_list(t)  # the state frozen at t (as MovingContact)
                    for j in range(mc.p):
                        idx, g, _, k, _ = me.lin(j, ts, q, 0, -1, r)
                        G = np.outer(g, g) * (f2 * ws * k)
                        parts.append(np.column_stack([np.repeat(idx, 5), np.tile(idx, 5),
                                                      G.ravel()]))
                if me.Kc.size:
                    parts.append(np.column_stack([me.Kc[:, :2], -f2 * me.Kc[:, 2]]))
                out = me.exu.MatrixContainer()
                out.SetWithSparseMatrixCSR(me.n, me.n, np.vstack(parts), useDenseMatrix=False)
                return out
            mbs.SetObjectParameter(co, "jacobianUserFunction", jac_avg)
        else:
            # an empty user Jacobian: Exudyn adds the stored K_c (without any, the object is
            # differentiated numerically: dense, ~8x slower in total)
            none = self.exu.MatrixContainer()
            none.SetWithSparseMatrixCSR(self.n, self.n, empty, useDenseMatrix=False)
            mbs.SetObjectParameter(co, "jacobianUserFunction",
                                   lambda *args: none)
        mbs.AssembleLTGLists()
        sd = mbs.systemData
        self.o_v = mbs.GetNodeODE2Index(bm.nodes["vehicle"])
        self.o_r = mbs.GetNodeODE2Index(bm.rail_node_numbers[0])
        self.sd = sd
        self.switched = True

    def lin(self, j: int, t: float, q: Any, o_v: int, o_r: int, r: list[float]
            ) -> tuple[list[int], list[float], float, float, float]:
        """Wheel j at t: object indices, g, force F, dF/d delta k and delta (scalars).

        ``q`` holds the vehicle coordinates from ``o_v`` and the rail coordinates from ``o_r``;
        the returned indices are the object's (vehicle first, then the rail).
        """
        mc = self.mc
        (c00, c01, c02, c03), (_, c11, c12, c13), (_, c21, c22, c23), (_, c31, c32, c33) = mc._C
        u = (mc._x0[j] + mc.speed * t) * mc.inv_le
        e = min(int(u), mc.n_el - 1)
        xi = u - e
        x2, x3 = xi * xi, xi * xi * xi
        N0 = c00 + c01 * xi + c02 * x2 + c03 * x3
        N1 = c11 * xi + c12 * x2 + c13 * x3
        N2 = c21 * xi + c22 * x2 + c23 * x3
        N3 = c31 * xi + c32 * x2 + c33 * x3
        ct, nct = mc._ct, mc.n_ctab
        uc = xi * nct
        ic = min(int(uc), nct - 1)
        cl = ct[ic] + (ct[ic + 1] - ct[ic]) * (uc - ic)
        wz = mc._wz[j]
        b = self.obj_base(e) if o_r < 0 else o_r + 2 * e
        dl = (q[o_v + wz] - (N0 * q[b] + N1 * q[b + 1] + N2 * q[b + 2] + N3 * q[b + 3])
              + r[j])
        F, k = mc.wheel_law(j, dl, cl)
        ob = self.obj_base(e)
        return ([wz] + [ob + i for i in range(4)], [1.0, -N0, -N1, -N2, -N3], F, k, dl)

    def obj_base(self, e: int) -> int:
        """Object index of the deflection of FE node e (its 4 coordinates follow)."""
        return self.mc.loc[e] if self.small else self.bm.n_vehicle + 2 * e

    def law(self, dl: list[float], cl: list[float], j0: int = 0
            ) -> tuple[list[float], list[float]]:
        """Force [N] and dF/d delta [N/m] of wheels j0, j0 + 1, ... (scalars).

        The series law of :meth:`railmbs.contact.MovingContact.series_law` written for scalars:
        numpy on 4 entries costs ~35 us per call.
        """
        mc = self.mc
        Fs, ks = [], []
        for j, (d, c) in enumerate(zip(dl, cl), start=j0):
            F, k = mc.wheel_law(j, d, c)
            Fs.append(F)
            ks.append(k)
        return Fs, ks

    def follow(self, t: float) -> bool:
        """Pre-step update at t = t_{n+1} (state of t_n current): K_c and the force vector."""
        c0 = time.process_time()
        if not self.switched:
            self._switch()
        mc, h = self.mc, self.h
        Cur = self.exu.ConfigurationType.Current
        sd = self.sd
        if self.small and mc.follow(t):
            if mc.n != self.n:
                raise RuntimeError("compiled contact: the object changed its size")
            self.bm.mbs.SetObjectParameter(self.bm.contact_object, "nodeNumbers",
                                           self.bm.contact_nodes())
            self.bm.mbs.AssembleLTGLists()
            self._els = ()
        # elements under the wheels at t_{n+1}; index arrays cached per element set
        u = [(x0 + mc.speed * t) * mc.inv_le for x0 in mc._x0]
        els = tuple(min(int(ui), mc.n_el - 1) for ui in u)
        if els != self._els:
            self._els = els
            loc = [[wz] + [self.obj_base(e) + i for i in range(4)]
                   for wz, e in zip(mc._wz, els)]
            self._loc = np.array(loc).ravel()  # object indices (vehicle, then rail)
            self._glob = np.array([[self.o_v + wz] + [self.o_r + 2 * e + i for i in range(4)]
                                   for wz, e in zip(mc._wz, els)]).ravel()
            L = np.array(loc)
            self._rc = np.column_stack([np.repeat(L, 5, axis=1).ravel(),
                                        np.tile(L, (1, 5)).ravel()]).astype(float)
        gi = self._glob
        q = sd.GetODE2Coordinates(Cur)[gi]
        if self.predictor == "taylor":
            q = q + h * sd.GetODE2Coordinates_t(Cur)[gi] + (0.5 * h * h) * \
                sd.GetODE2Coordinates_tt(Cur)[gi]
        qs = q.tolist()
        r = mc._rough_list(t)
        (c00, c01, c02, c03), (_, c11, c12, c13), (_, c21, c22, c23), (_, c31, c32, c33) = mc._C
        ct, nct = mc._ct, mc.n_ctab
        vals: list[float] = []
        fv: list[float] = []
        for j, e in enumerate(els):
            xi = u[j] - e
            x2, x3 = xi * xi, xi * xi * xi
            g = (1.0, -(c00 + c01 * xi + c02 * x2 + c03 * x3), -(c11 * xi + c12 * x2 + c13 * x3),
                 -(c21 * xi + c22 * x2 + c23 * x3), -(c31 * xi + c32 * x2 + c33 * x3))
            uc = xi * nct
            ic = min(int(uc), nct - 1)
            cl = ct[ic] + (ct[ic + 1] - ct[ic]) * (uc - ic)
            o = 5 * j
            dl = (qs[o] + g[1] * qs[o + 1] + g[2] * qs[o + 2] + g[3] * qs[o + 3]
                  + g[4] * qs[o + 4] + r[j])
            Fa, ka = self.law([dl], [cl], j)
            F, k = Fa[0], ka[0]
            const = F - k * (dl - r[j])  # F_lin = const + k g.q  (delta = g.q + r)
            for ga in g:
                fv.append(-ga * const)
                kg = k * ga
                vals.extend([kg * g[0], kg * g[1], kg * g[2], kg * g[3], kg * g[4]])
        arr = np.empty((len(vals), 3))
        arr[:, :2] = self._rc
        arr[:, 2] = vals
        f = np.zeros(self.n)
        f[self._loc] = fv
        self.Kc = arr
        m = self.exu.MatrixContainer()
        m.SetWithSparseMatrixCSR(self.n, self.n, arr, useDenseMatrix=False)
        mbs = self.bm.mbs
        mbs.SetObjectParameter(self.bm.contact_object, "stiffnessMatrix", m)
        mbs.SetObjectParameter(self.bm.contact_object, "forceVector", f)
        self.updates += 1
        self.cpu_update += time.process_time() - c0
        return False


def _settings_variant(mod: Callable[[Any], None] | None) -> Callable[..., Any]:
    orig = rmodel.solver_settings

    def settings(*a: Any, **k: Any) -> Any:
        ss = orig(*a, **k)
        if mod is not None:
            mod(ss)
        return ss
    return settings


SETTINGS: dict[str, Callable[[Any], None]] = {
    "newmark": lambda ss: setattr(ss.timeIntegration.generalizedAlpha, "useNewmark", True),
    "threads2": lambda ss: setattr(ss.parallel, "numberOfThreads", 2),
    "pattern": lambda ss: setattr(ss.linearSolver, "reuseAnalyzedPattern", True),
    "nodisc": lambda ss: setattr(ss.timeIntegration.discontinuous, "maxIterations", 1),
    "noadapt": lambda ss: setattr(ss.timeIntegration.newton, "adaptInitialResidual", False),
    "linear": lambda ss: setattr(ss.timeIntegration.newton, "active", False),
    "tight": lambda ss: (setattr(ss.timeIntegration.newton, "relativeTolerance",
                                 ss.timeIntegration.newton.relativeTolerance * 1e-2),
                         setattr(ss.timeIntegration.newton, "absoluteTolerance",
                                 ss.timeIntegration.newton.absoluteTolerance * 1e-2)),
    "resmode1": lambda ss: setattr(ss.timeIntegration.newton, "residualMode", 1),
    "pivot": lambda ss: setattr(ss.linearSolver, "pivotThreshold", 0.01),
    "symmetric": lambda ss: setattr(ss.linearSolver, "solverType",
                                    ss.linearSolver.solverType.EigenSparseSymmetric),
}
#: variants changing the built model rather than the settings: the track object's all-zero
#: forceVector dropped (Exudyn then skips ``LHS -= f`` over the track's coordinates)
BUILD_MODS = {"nofv": lambda bm: bm.mbs.SetObjectParameter(1, "forceVector", [])}


def run_variant(sc: Any, plan: Any, name: str, timers: bool = False) -> dict[str, Any]:
    """Run one variant with output recording; returns rates, counts and wheel outputs."""
    base, _, setting = name.partition("+")
    floor = base == "floor"
    rmodel_build = rmodel.build_model
    orig_settings = rmodel.solver_settings
    holder: dict[str, Any] = {}

    def build(scenario: Any, plan_: Any, floor: bool = False) -> Any:
        bm = rmodel_build(scenario, plan_, floor=floor)
        if setting in BUILD_MODS:
            BUILD_MODS[setting](bm)
        if base.startswith("compiled"):
            cc = CompiledContact(bm, plan_.h, avg_jacobian=base in ("compiled_avg",
                                                                    "compiled_small"),
                                 predictor="none" if base == "compiled_q" else "taylor",
                                 small=base == "compiled_small")
            holder["cc"] = cc
            bm.follow = cc.follow  # type: ignore[method-assign]
        return bm
    rmodel.build_model = build  # type: ignore[assignment]
    rmodel.solver_settings = _settings_variant(SETTINGS.get(setting))  # type: ignore[assignment]
    try:
        run = run_passage(sc, plan, floor=floor, record=True)
    finally:
        rmodel.build_model = rmodel_build  # type: ignore[assignment]
        rmodel.solver_settings = orig_settings  # type: ignore[assignment]
    steps = run["steps"]
    out: dict[str, Any] = {
        "cpu": run["cpu_dynamic"], "wall": run["wall_dynamic"],
        "its": run["newton_iterations"] / steps, "jac": run["jacobians"] / steps,
        "sim": steps * plan.h, "steps": steps,
    }
    if timers:
        out["timer"] = run["solver"].timer
    if "cc" in holder:
        out["upd_us"] = holder["cc"].cpu_update / max(holder["cc"].updates, 1) * 1e6
    if not floor:
        wheel, _ = _outputs(plan, run)
        out["Q"], out["v1"] = wheel["Q"], wheel["v1"]
    return out


TIMERS = ("ODE2RHS", "newtonIncrement", "factorization", "totalJacobian", "integrationFormula",
          "python", "total")


def breakdown(sc: Any, plan: Any, names: list[str]) -> None:
    """Exudyn's solver timers per step [us] (``show.computationTime``), one run per variant.

    ODE2RHS: residuals (Python force functions included); newtonIncrement: back-substitutions;
    factorization: sparse LU at the Jacobian updates; totalJacobian: Jacobian assembly;
    python: the pre-step function; total: the whole integration (Exudyn's CPU clock).
    """
    SETTINGS["timers"] = lambda ss: setattr(ss.show, "computationTime", True)
    print(f"Exudyn timers, us per step (load {os.getloadavg()[0]:.1f}):")
    print(f"{'variant':22s} " + " ".join(f"{k[:12]:>12s}" for k in TIMERS))
    import io
    from contextlib import redirect_stdout
    for nm in names:
        base, _, setting = nm.partition("+")
        orig = SETTINGS.get(setting)
        SETTINGS[setting or "timers"] = _chain(orig, SETTINGS["timers"])
        holder: dict[str, Any] = {}
        try:
            with redirect_stdout(io.StringIO()):  # Exudyn prints its timer table
                holder = run_variant(sc, plan, base + "+" + (setting or "timers"), timers=True)
        finally:
            if orig is not None:
                SETTINGS[setting] = orig
        tm, st = holder["timer"], holder["steps"]
        print(f"{nm:22s} " + " ".join(f"{getattr(tm, k) / st * 1e6:12.1f}" for k in TIMERS))


def _chain(a: Callable[[Any], None] | None, b: Callable[[Any], None]) -> Callable[[Any], None]:
    def both(ss: Any) -> None:
        if a is not None:
            a(ss)
        b(ss)
    return both


def main(argv: list[str] | None = None) -> int:
    """Run the variants interleaved and print the table."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=2)
    ap.add_argument("--variants",
                    default="model,compiled_small,compiled_avg,compiled,compiled_q,floor,"
                            "model+tight,compiled_small+tight,floor+newmark,floor+threads2,"
                            "floor+pattern,floor+nofv,floor+symmetric")
    ap.add_argument("--breakdown", action="store_true",
                    help="also one run per variant with Exudyn's timers (us per step)")
    args = ap.parse_args(argv)
    sc = case("four_axle_bogie", 60.0)
    plan = make_plan(sc)
    names = args.variants.split(",")
    best: dict[str, dict[str, Any]] = {}
    failed: dict[str, str] = {}
    print(f"case (b): 10-DOF car on 60 m, discrete, Hertz, h = {plan.h:g} s, l_e = "
          f"{plan.le:.3f} m, {plan.n_steps} steps; load {os.getloadavg()[0]:.1f}")
    for rep in range(args.repeat):
        for nm in names:
            if nm in failed:
                continue
            try:
                r = run_variant(sc, plan, nm)
            except Exception as exc:  # e.g. EigenSparseSymmetric: not available in 1.13.6
                failed[nm] = str(exc).strip().splitlines()[-1]
                print(f"  {nm}: failed: {failed[nm]}", flush=True)
                continue
            print(f"  run {rep} {nm:22s} cpu {r['cpu']:6.2f} s wall {r['wall']:6.2f} s "
                  f"load {os.getloadavg()[0]:.1f}", flush=True)
            b = best.setdefault(nm, r)
            b["cpu"], b["wall"] = min(b["cpu"], r["cpu"]), min(b["wall"], r["wall"])
    ev = plan.t_eval if hasattr(plan, "t_eval") else None
    mask = slice(None)
    if ev is not None:
        t = plan.t
        mask = (t >= ev[0]) & (t <= ev[-1]) if np.size(ev) > 1 else slice(None)
    # reference of the differences: the model with the same setting, if run, else the model
    floor_cpu = best["floor"]["sim"] / best["floor"]["cpu"] if "floor" in best else np.nan
    if args.breakdown:
        breakdown(sc, plan, [nm for nm in names if nm in best])
    print(f"{'variant':22s} {'sim/cpu':>7s} {'sim/wall':>8s} {'/floor':>6s} {'Newton':>6s} "
          f"{'Jac':>6s} {'upd us':>6s} {'dQ rms/Q':>9s} {'max|dQ| N':>9s} {'dv1 rel':>8s}"
          "  (differences against model with the same +setting if run, model+s against model)")
    for nm in names:
        if nm in failed:
            print(f"{nm:22s} failed: {failed[nm]}")
            continue
        b = best[nm]
        rc, rw = b["sim"] / b["cpu"], b["sim"] / b["wall"]
        dq = dqm = dv = np.nan
        base, _, setting = nm.partition("+")
        ref = best.get("model") if base == "model" else best.get("model+" + setting,
                                                                  best.get("model"))
        if ref is not None and "Q" in b:
            Q0, Q1 = ref["Q"][mask], b["Q"][mask]
            dq = np.sqrt(np.mean((Q1 - Q0) ** 2)) / np.sqrt(np.mean(Q0 ** 2))
            dqm = np.max(np.abs(Q1 - Q0))
            V0, V1 = ref["v1"][mask], b["v1"][mask]
            dv = np.max(np.abs(V1 - V0)) / np.max(np.abs(V0))
        print(f"{nm:22s} {rc:7.3f} {rw:8.3f} {rc / floor_cpu:6.2f} {b['its']:6.2f} "
              f"{b['jac']:6.3f} {b.get('upd_us', np.nan):6.1f} {dq:9.2e} {dqm:9.3g} {dv:8.1e}")
    print(f"target: >= 1.0 simulated s per wall s; load {os.getloadavg()[0]:.1f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
