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
from validation import statistics as st
from validation.ensemble import EnsembleStore, run_ensembles
from validation.passages import PassageFunction, td_passage

if TYPE_CHECKING:
    from frequency.scenario import Scenario

__all__ = ["LinearityStudy", "run_linearity", "scenario_at"]

#: per (speed, factor) results of the study, in the order of ``validation.json``
GRIDS = ("sigma_linear", "sigma_hertz", "hertz_over_linear", "linear_over_fd", "loss_fraction",
         "loss_gaussian", "skewness", "peak_factor", "sigma_fd")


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

    def valid_scales(self, i: int) -> list[float]:
        """Factors within the tolerance at speed ``speeds[i]`` [-]."""
        return [x for x, good in zip(self.scales, self.valid[i]) if good]

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready mapping (the ``linearity`` entry of ``validation.json``)."""
        out: dict[str, Any] = dict(self.grids)
        out.update({"speeds": self.speeds, "scales": self.scales, "passages": self.passages,
                    "valid": self.valid, "node_passing_sigma": self.node_passing_sigma,
                    "tolerance": self.tolerance, "failed": self.failed, "wall_s": self.wall_s})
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
        sfd1 = _fd_sigma_q(scenario_at(scenario, v, 1.0), nwin, r0.dt)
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
        wheel_flat={"length_m": vs.wheel_flat_length, "rows": rows} if flat else None)
