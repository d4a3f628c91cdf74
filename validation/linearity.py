"""Linearity study: Hertz against linear contact (``railmbs validate --study linearity``).

For each speed v and roughness amplitude factor s (PSD x s^2), ``linearity_passages`` passages
with the Hertz contact (loss of contact allowed) are compared with the linearised contact on the
*same* profiles (same seeds). The linear time-domain model is linear in the roughness, so its
dynamic response at factor s is exactly s times the response at factor 1; only factor 1 is run.
The paired ratio sigma_Q,Hertz / sigma_Q,linear is therefore free of sampling scatter and
measures the contact non-linearity alone; linear theory "holds" where it is within
``validity_tolerance``. The linear time-domain model itself is checked against eq. 2.10 by the
acceptance case.

Also reported per point: the contact-loss time fraction of the Hertz passages against the
Gaussian prediction P(Q < 0) = Phi(-Q_static / sigma_Q) with sigma_Q from eq. 2.10 over the window
band; skewness and peak factor max|Q - mean| / sigma of Q; and, at each speed and factor 1, a
wheel flat (``wheel_flat_length``) with both contact laws (peak forces, loss of contact).

Discrete support (``track.support = "discrete"``): the frequency-domain reference is the moving
periodic model (:mod:`frequency.moving_periodic`, wheel moving over the sleepers), not eq. 2.10's
standing load: ``sigma_fd`` is the sigma of its period-averaged continuous part of Q over the
window (the same mean-removal weight), and the model's sleeper-passing lines of Q (smooth rail)
are compared with the roughness-free passage (``moving`` per speed: ``lines_sigma``,
``td_lines_over_moving``). Both contact laws are compared with it: ``sigma_moving`` =
sqrt((s sigma_fd)^2 + lines^2) (continuous part and lines are uncorrelated), and
``hertz_over_moving``, ``linear_over_moving``. The paired ratio Hertz / linear stays the
decision (free of sampling scatter); ``linear_over_moving`` measures the sampling scatter and the
time-domain discretisation, and hertz_over_moving = hertz_over_linear x linear_over_moving.

How the Hertz contact is treated on discrete support: the moving model (like the linear time-domain
contact) uses one constant k_lin, the Hertz tangent stiffness 1.5 kH^(2/3) Q0^(1/3) at the mean
static load Q0 (the vehicles are statically determinate: the contact force averages to Q0 over a
bay whatever the rail does). With Hertz the static contact force varies over the bay (the
smooth-rail lines) and so does the tangent stiffness; the Hertz-vs-linear difference of the study
*includes* this parametric stiffness variation, besides the contact non-linearity in the
roughness response. Its size is stated per speed in ``moving[i]["static_load"]`` from the moving
model's lines of Q: Q_min, Q_max over the bay, (Q_max - Q_min) / (2 Q0), the Hertz tangent
stiffness at both and its bay average over k_lin (Jensen: below 1 for the concave Q^(1/3)).
"""
from __future__ import annotations

import functools
from collections.abc import Sequence
from dataclasses import dataclass
from concurrent.futures import Executor
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

import frequency
from frequency import contact as _contact
from frequency import model as _model
from frequency import moving_periodic as mp
from frequency import quadrature as _quad
from frequency.coupling import band_variances
from validation import statistics as st
from validation.ensemble import EnsembleStore, run_ensembles
from validation.passages import PassageFunction, td_passage

if TYPE_CHECKING:
    from frequency.scenario import Scenario

__all__ = ["LinearityStudy", "run_linearity", "scenario_at", "moving_reference",
           "static_load_over_bay"]

#: per (speed, factor) results of the study, in the order of ``validation.json``; the last three
#: on discrete support only (NaN on continuous support)
GRIDS = ("sigma_linear", "sigma_hertz", "hertz_over_linear", "linear_over_fd", "loss_fraction",
         "loss_gaussian", "skewness", "peak_factor", "sigma_fd", "sigma_moving",
         "hertz_over_moving", "linear_over_moving")
#: truncation N of the moving model's continuous part in the study (one-axle UIC60, 20 and
#: 40 m/s: sigma_Q of N = 1 within 1e-6 of N = 3; :mod:`validation.discrete_standing`)
NHARM = 1


@dataclass
class LinearityStudy:
    """Result of :func:`run_linearity`.

    Attributes
    ----------
    speeds : list of float
        Speeds [m/s].
    scales : list of float
        Roughness amplitude factors [-].
    passages : int
        Paired passages per point [-].
    valid : list of list of bool
        Per speed and factor: |sigma_Hertz / sigma_linear - 1| <= ``tolerance``.
    tolerance : float
        Validity tolerance [-].
    grids : dict
        Name (:data:`GRIDS`) -> per speed and factor values (sigma [N], ratios [-], loss
        fractions [-], skewness [-], peak factor [-]); NaN where a point failed.
    node_passing_sigma : list of float
        sigma of Q of the roughness-free passage per speed [N].
    failed : dict
        ``ensemble/index`` -> error of the failed passages.
    wall_s : float
        Wall time [s].
    wheel_flat : dict or None
        Wheel-flat runs (``length_m``, ``rows``).
    executor : str or None
        Executor label.
    support : str
        ``continuous`` or ``discrete``.
    fd_reference : str
        What ``sigma_fd`` is: eq. 2.10 (standing load) or the moving periodic model.
    moving : list of dict or None
        Discrete support, per speed: :func:`moving_reference` without its window sigma
        (``lines_sigma`` [N], ``nharm_lines``, ``static_load``) and ``td_lines_over_moving``
        (``node_passing_sigma`` / ``lines_sigma`` [-]).
    """

    speeds: list[float]
    scales: list[float]
    passages: int
    valid: list[list[bool]]
    tolerance: float
    grids: dict[str, list[list[float]]]
    node_passing_sigma: list[float]
    failed: dict[str, str]
    wall_s: float
    wheel_flat: dict[str, Any] | None = None
    executor: str | None = None
    support: str = "continuous"
    fd_reference: str = "eq. 2.10 (standing load)"
    moving: list[dict[str, Any]] | None = None

    def valid_scales(self, i: int) -> list[float]:
        """Factors within the tolerance at speed ``speeds[i]`` [-]."""
        return [x for x, good in zip(self.scales, self.valid[i]) if good]

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready mapping (the ``linearity`` entry of ``validation.json``)."""
        out: dict[str, Any] = dict(self.grids)
        out.update({"speeds": self.speeds, "scales": self.scales, "passages": self.passages,
                    "valid": self.valid, "node_passing_sigma": self.node_passing_sigma,
                    "tolerance": self.tolerance, "failed": self.failed, "wall_s": self.wall_s,
                    "support": self.support, "fd_reference": self.fd_reference,
                    "units": {"sigma": "N", "ratios": "-", "loss_fraction": "-",
                              "skewness": "-", "peak_factor": "-"}})
        if self.moving is not None:
            out["moving"] = self.moving
        if self.wheel_flat is not None:
            out["wheel_flat"] = self.wheel_flat
        if self.executor is not None:
            out["executor"] = self.executor
        return out


def scenario_at(scenario: Scenario, speed: float | None = None, scale: float | None = None
                ) -> Scenario:
    """Copy of ``scenario`` at another speed [m/s] and/or roughness amplitude factor [-]."""
    upd: dict[str, Any] = {}
    if speed is not None:
        upd.update({"speed": float(speed), "speed_kmh": None})
    if scale is not None:
        upd["roughness"] = scenario.roughness.model_copy(update={"amplitude_scale": float(scale)})
    return scenario.model_copy(update=upd)


def without_roughness(scenario: Scenario) -> Scenario:
    """Copy of ``scenario`` without roughness (``simulation.roughness_source = "none"``)."""
    sim = scenario.simulation.model_copy(update={"roughness_source": "none"})
    return scenario.model_copy(update={"simulation": sim})


def _fd_sigma_q(scenario: Scenario, n_window: int, dt: float) -> float:
    res = frequency.solve(scenario)
    w = st.mean_removal_weight(res.f_hz, n_window, dt)
    return float(np.sqrt(np.trapezoid(res.quantity("Q").psd[:, 0] * w, res.f_hz)))


def static_load_over_bay(scenario: Scenario, harmonics: np.ndarray, samples: int = 256
                         ) -> dict[str, float]:
    """Static contact force over a sleeper bay and the Hertz tangent stiffness it implies.

    Parameters
    ----------
    scenario : Scenario
        Scenario (its ``[contact]``).
    harmonics : ndarray (2N+1,)
        Line harmonics Q_n, n = -N..N, of the contact force of one wheel on smooth rail
        (:attr:`frequency.moving_periodic.LineResult.harmonics`) [N]; Q_0 is the static load.
    samples : int
        Points over the bay [-].

    Returns
    -------
    dict
        ``Q0``, ``Q_min``, ``Q_max`` [N], ``variation`` = (Q_max - Q_min) / (2 Q0) [-],
        ``k_lin`` (Hertz tangent stiffness at Q0), ``k_hertz_min``, ``k_hertz_max`` [N/m] and
        ``k_hertz_mean_over_k_lin`` (bay average of the tangent stiffness over k_lin) [-].
    """
    h = np.asarray(harmonics)
    N = (h.size - 1) // 2
    th = 2.0 * np.pi * np.arange(samples) / samples
    q = np.real(np.exp(1j * np.outer(th, np.arange(-N, N + 1))) @ h)
    q0 = float(np.real(h[N]))
    kh = _contact.hertz_constant(scenario.contact, q0)
    k = _contact.linear_stiffness(kh, np.maximum(q, 0.0))
    k0 = float(_contact.linear_stiffness(kh, q0))
    return {"Q0": q0, "Q_min": float(q.min()), "Q_max": float(q.max()),
            "variation": float((q.max() - q.min()) / (2.0 * q0)), "k_lin": k0,
            "k_hertz_min": float(k.min()), "k_hertz_max": float(k.max()),
            "k_hertz_mean_over_k_lin": float(k.mean() / k0)}


def moving_reference(scenario: Scenario, n_window: int, dt: float, nharm: int = NHARM
                     ) -> dict[str, Any]:
    """The moving periodic model's Q of the leading wheel over a time-domain window.

    Parameters
    ----------
    scenario : Scenario
        Scenario (its discrete support data), at the study's speed and factor 1.
    n_window, dt : int, float
        Window samples [-] and time step [s] of the passages (mean-removal weight of
        :func:`validation.statistics.mean_removal_weight`).
    nharm : int
        Truncation N of the continuous part.

    Returns
    -------
    dict
        ``sigma_fd`` (continuous part over the window) [N], ``lines_sigma`` (rms of the
        sleeper-passing lines over the window) [N], ``nharm``, ``nharm_lines`` and
        ``static_load`` (:func:`static_load_over_bay`).
    """
    sy = mp.moving_system(scenario)
    band = _quad.roughness_band(scenario.roughness, sy.speed, *_model.frequency_range(scenario))
    om_top = 2.0 * np.pi * band.hi_hz + nharm * sy.passing
    table = mp.TransferTable(sy.track, om_top + mp.wavenumber_nodes(sy, om_top, nharm)[2]
                             * sy.speed)

    def evaluate(f: np.ndarray) -> np.ndarray:
        r = mp.continuous(sy, scenario.roughness, f, nharm, ("Q",), table=table)
        return r.psd["Q"][:, :1] * st.mean_removal_weight(f, n_window, dt)[:, None]

    sigma = float(np.sqrt(band_variances(evaluate, band, 1, rtol=1e-3, max_points=20000)
                          .value[0]))
    nl, _ = mp.converged_nharm(sy, tol=1e-3, lines_upto=6, max_nharm=16)
    ln = mp.lines(sy, nl, ("Q",))
    h = ln.harmonics["Q"][:, 0]
    w = st.mean_removal_weight(ln.n * sy.speed / sy.track.spacing, n_window, dt)
    lines_var = float(np.sum(np.abs(h) ** 2 * w * (ln.n != 0)))
    return {"sigma_fd": sigma, "lines_sigma": float(np.sqrt(lines_var)), "nharm": int(nharm),
            "nharm_lines": int(nl), "static_load": static_load_over_bay(scenario, h)}


def _store(outdir: str | Path, key: str, sc: Scenario, contact: str,
           defects: list[dict[str, Any]], engine: str) -> EnsembleStore:
    return EnsembleStore(Path(outdir) / "passages" / key,
                         {"scenario": sc.model_dump(mode="json"), "contact": contact,
                          "defects": defects, "engine": engine})


def run_linearity(scenario: Scenario, outdir: str | Path, executor: Executor | None = None,
                  passage_fn: PassageFunction = td_passage, progress: bool = True,
                  speeds: Sequence[float] | None = None, scales: Sequence[float] | None = None,
                  passages: int | None = None, flat: bool = True) -> LinearityStudy:
    """Run the linearity study and return its result.

    Parameters
    ----------
    scenario : Scenario
        Base scenario (continuous or discrete; its ``[validation]`` gives the defaults).
    outdir : path
        Output directory (passages under ``passages/lin-...``).
    executor : Executor, optional
        Shared executor.
    passage_fn : callable
        Passage function.
    progress : bool
        Progress bar.
    speeds, scales : sequence of float, optional
        Speeds [m/s] and amplitude factors [-] (default from ``[validation]``).
    passages : int, optional
        Paired passages per point [-].
    flat : bool
        Include the wheel-flat runs.
    """
    vs = scenario.validation
    speeds = list(speeds or vs.linearity_speeds)
    scales = list(scales or vs.linearity_scales)
    n = int(passages or vs.linearity_passages)
    engine = f"{passage_fn.__module__}.{passage_fn.__qualname__}"
    flat_def: list[dict[str, Any]] = [{"kind": "wheel_flat", "length": vs.wheel_flat_length,
                                       "wheel": 1}]
    specs = {}
    for v in speeds:
        sv = scenario_at(scenario, v, 1.0)
        key = f"lin-v{v:g}-linear-x1"
        specs[key] = (functools.partial(passage_fn, sv, contact="linear", defects=[]), n, vs.seed,
                      _store(outdir, key, sv, "linear", [], engine))
        s0 = without_roughness(sv)  # the roughness-free (node-passing) response, deterministic
        key = f"lin-v{v:g}-linear-x0"
        specs[key] = (functools.partial(passage_fn, s0, contact="linear", defects=[]), 1, vs.seed,
                      _store(outdir, key, s0, "linear", [], engine))
        for s in scales:
            ss = scenario_at(scenario, v, s)
            key = f"lin-v{v:g}-hertz-x{s:g}"
            specs[key] = (functools.partial(passage_fn, ss, contact="hertz", defects=[]), n,
                          vs.seed, _store(outdir, key, ss, "hertz", [], engine))
        if flat:
            for law in ("hertz", "linear"):
                key = f"lin-v{v:g}-{law}-flat"
                specs[key] = (functools.partial(passage_fn, sv, contact=law, defects=flat_def), 1,
                              vs.seed, _store(outdir, key, sv, law, flat_def, engine))
    runs = run_ensembles(specs, executor, progress=progress, desc="linearity passages")
    discrete = scenario.track.support == "discrete"
    moving: list[dict[str, Any]] = []
    shape = (len(speeds), len(scales))
    res = {k: np.full(shape, np.nan) for k in GRIDS}
    node_sigma = [np.nan] * len(speeds)
    failed: dict[str, str] = {}
    rows: list[dict[str, float]] = []
    for i, v in enumerate(speeds):
        lin = runs[f"lin-v{v:g}-linear-x1"]
        failed.update({f"lin-v{v:g}-linear-x1/{k}": e for k, e in lin.failed.items()})
        lin_by_seed = {r.index: r for r in lin.records}
        zero = runs[f"lin-v{v:g}-linear-x0"]
        failed.update({f"lin-v{v:g}-linear-x0/{k}": e for k, e in zero.failed.items()})
        if not lin.records or not zero.records:
            continue
        q0 = zero.records[0].dynamic("Q")[:, 0]
        node_sigma[i] = float(q0.std())
        r0 = lin.records[0]
        nwin = int(np.count_nonzero(r0.window))
        if discrete:
            ref = moving_reference(scenario_at(scenario, v, 1.0), nwin, r0.dt)
            sfd1, lines_fd = ref.pop("sigma_fd"), ref["lines_sigma"]
            ref["speed"] = float(v)
            ref["td_lines_over_moving"] = node_sigma[i] / lines_fd if lines_fd > 0 else np.nan
            moving.append(ref)
        else:
            sfd1, lines_fd = _fd_sigma_q(scenario_at(scenario, v, 1.0), nwin, r0.dt), 0.0
        for j, s in enumerate(scales):
            her = runs[f"lin-v{v:g}-hertz-x{s:g}"]
            failed.update({f"lin-v{v:g}-hertz-x{s:g}/{k}": e for k, e in her.failed.items()})
            pairs = [(lin_by_seed[r.index], r) for r in her.records if r.index in lin_by_seed]
            if not pairs:
                continue
            # roughness-driven part s (Q(1) - Q(0)); the linear passage at s: that plus Q(0)
            qr = np.concatenate([s * (a.dynamic("Q")[:, 0] - q0) for a, _ in pairs])
            ql = qr + np.tile(q0, len(pairs))
            qh_tot = np.concatenate([b.wheel["Q"][b.window, 0] for _, b in pairs])
            qh = np.concatenate([b.dynamic("Q")[:, 0] for _, b in pairs])
            Qs = float(pairs[0][1].static_loads[0])
            res["sigma_linear"][i, j] = ql.std()
            res["sigma_hertz"][i, j] = qh.std()
            res["hertz_over_linear"][i, j] = qh.std() / ql.std()
            res["sigma_fd"][i, j] = s * sfd1
            res["linear_over_fd"][i, j] = qr.std() / (s * sfd1)
            res["loss_fraction"][i, j] = float(np.mean(qh_tot <= 0.0))
            res["loss_gaussian"][i, j] = float(st.gaussian_loss_fraction(Qs, s * sfd1))
            res["skewness"][i, j] = float(st.skewness(qh[:, None])[0])
            res["peak_factor"][i, j] = float(st.peak_factor(qh[:, None])[0])
            if discrete:
                sm = float(np.hypot(s * sfd1, lines_fd))
                res["sigma_moving"][i, j] = sm
                res["hertz_over_moving"][i, j] = qh.std() / sm
                res["linear_over_moving"][i, j] = ql.std() / sm
        if flat:
            fh, fl = runs[f"lin-v{v:g}-hertz-flat"], runs[f"lin-v{v:g}-linear-flat"]
            for key, rr in ((f"lin-v{v:g}-hertz-flat", fh), (f"lin-v{v:g}-linear-flat", fl)):
                failed.update({f"{key}/{k}": e for k, e in rr.failed.items()})
            if fh.records and fl.records:
                a, b = fh.records[0], fl.records[0]
                qa, qb = a.wheel["Q"][a.window, 0], b.wheel["Q"][b.window, 0]
                rows.append({"speed": v, "Qmax_hertz": float(qa.max()),
                             "Qmax_linear": float(qb.max()), "Qmin_linear": float(qb.min()),
                             "Qmin_hertz": float(qa.min()),
                             "loss_hertz": float(np.mean(qa <= 0.0)),
                             "sigma_ratio": float(a.dynamic("Q").std() / b.dynamic("Q").std())})
    valid = np.abs(res["hertz_over_linear"] - 1.0) <= vs.validity_tolerance
    return LinearityStudy(
        speeds=speeds, scales=scales, passages=n, valid=valid.tolist(),
        tolerance=vs.validity_tolerance,
        grids={k: np.where(np.isfinite(a), a, np.nan).tolist() for k, a in res.items()},
        node_passing_sigma=node_sigma, failed=failed,
        wall_s=max((r.wall for r in runs.values()), default=0.0),
        wheel_flat={"length_m": vs.wheel_flat_length, "rows": rows} if flat else None,
        support=scenario.track.support,
        fd_reference=("moving periodic model (frequency.moving_periodic)" if discrete
                      else "eq. 2.10 (standing load)"),
        moving=moving if discrete else None)
