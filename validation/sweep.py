"""Sweeps of time-domain runs: passages and Hertz-versus-linear studies across scenario keys.

``railmbs sweep`` with ``sweep.run = "simulate"`` or ``"linearity"`` (the frequency-domain sweep,
``sweep.run = "frf"``, is :func:`frequency.sweep.run_sweep`). The points are the variants of
:func:`frequency.sweep.sweep_cases` (grid or zip over any key paths: ``speed``,
``roughness.amplitude_scale``, ``simulation.defects.0.length`` for a wheel flat, ...), each
validated before any is run. A point runs ``sweep.passages`` passages of
:func:`validation.passages.td_passage`:

* ``simulate``: with the scenario's contact law (``simulation.contact``) and defects;
* ``linearity``: each passage twice, with the Hertz and the linearised contact on the same
  profile (same seed), so that the ratio sigma_Q,Hertz / sigma_Q,linear measures the contact
  non-linearity free of sampling scatter (as :mod:`validation.linearity`).

Seeds (``numpy.random.SeedSequence``): the point seed is the first 63 bits of
``SeedSequence(sweep.seed, spawn_key=(h1, h2))``, ``h1, h2`` two 32-bit words of the SHA-256 of the
point's values (so adding points to a sweep leaves the others' seeds alone), or the sweep seed
itself for ``sweep.seeds = "common"``; passage n of a point uses
:func:`validation.ensemble.passage_seeds` of the point seed. Both are in the output
(``point_seed``; ``summary.json``).

Resumption: each finished point is written at once (atomically) to ``points/<hash>.json`` in the
output folder, ``hash`` (:func:`validation.ensemble.fingerprint`) of the resolved point scenario
(without its ``[sweep]`` section), the run kind, the passages, the seeds and the passage function.
A rerun reuses the points whose file exists and computes only the missing ones; a changed
definition (another value, contact, track, ...) changes the hash, so a stale point is never
reused. Each point file also records the code version; reusing points of another version is
allowed (the code is not part of the hash) but reported with a warning. The Dataset does not
depend on the executor, on the order in which points finish, nor on which points were reused.
"""
from __future__ import annotations

import functools
import hashlib
import json
import os
import sys
import time
from collections.abc import Callable, Sequence
from concurrent.futures import Executor, as_completed
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from frequency import outputs
from frequency.formatting import plural
from frequency.quantities import COMPARED, description, unit
from frequency.scenario import ScenarioError, scenario_from_dict
from frequency.status import status, tqdm_disable
from frequency.sweep import sweep_cases, sweep_coords
from frequency.vehicle import train_matrices
from validation.ensemble import fingerprint, passage_seeds
from validation.passages import PassageFunction, check_engine, td_passage

__all__ = ["TD_RUNS", "point_seed", "point_hash", "run_point", "run_td_sweep", "TDSweepRun",
           "point_variables"]

#: the time-domain kinds of ``sweep.run``
TD_RUNS = ("simulate", "linearity")
#: contact laws of each run kind's passages (``None``: the scenario's ``simulation.contact``)
_LAWS: dict[str, tuple[str | None, ...]] = {"simulate": (None,), "linearity": ("hertz", "linear")}


def point_seed(sweep_seed: int, assignment: dict[str, Any], common: bool = False) -> int:
    """Seed of one sweep point [-] (module docstring); ``common``: the sweep seed itself.

    The point's values enter as JSON with sorted keys, numbers as floats (``20`` and ``20.0``
    give one seed).
    """
    if common:
        return int(sweep_seed)
    # a number as a float: speed=20 and speed=20.0 are the same point
    norm = {k: float(v) if isinstance(v, (int, float, np.number)) and not isinstance(v, bool)
            else v for k, v in assignment.items()}
    text = json.dumps({k: norm[k] for k in sorted(norm)}, default=str)
    digest = hashlib.sha256(text.encode()).digest()
    key = (int.from_bytes(digest[:4], "little"), int.from_bytes(digest[4:8], "little"))
    seq = np.random.SeedSequence(int(sweep_seed), spawn_key=key)
    return int(seq.generate_state(1, dtype=np.uint64)[0] >> np.uint64(1))


def _engine(fn: Any) -> str:
    base = fn.func if isinstance(fn, functools.partial) else fn
    return f"{base.__module__}.{base.__qualname__}"


def point_hash(scenario: Any, run: str, seeds: Sequence[int], engine: str) -> str:
    """Fingerprint of a point: resolved scenario (without ``[sweep]``), run, seeds, engine."""
    sc = scenario.model_dump(mode="json")
    sc.pop("sweep", None)
    return fingerprint({"scenario": sc, "run": run, "seeds": [int(s) for s in seeds],
                        "engine": engine, "schema_version": outputs.SCHEMA_VERSION})


def point_variables(run: str) -> dict[str, tuple[str, str]]:
    """Data variables of a time-domain sweep: name -> (unit, description), per wheel.

    Names and units follow :data:`frequency.quantities.QUANTITIES`: ``sigma_<q>`` (simulate),
    ``sigma_<q>_hertz``, ``sigma_<q>_linear`` (linearity) over the evaluation window, pooled
    over the passages (root mean square of the passages' standard deviations).
    """
    out: dict[str, tuple[str, str]] = {}
    laws = ["hertz", "linear"] if run == "linearity" else [""]
    for law in laws:
        tail = f"_{law}" if law else ""
        for q in COMPARED:
            out[f"sigma_{q}{tail}"] = (unit(q), f"standard deviation of {description(q)}"
                                       + (f", {law} contact" if law else ""))
        out[f"Q_max{tail}"] = (unit("Q"), "largest contact force over the passages' windows"
                               + (f", {law} contact" if law else ""))
        out[f"Q_min{tail}"] = (unit("Q"), "smallest contact force over the passages' windows"
                               + (f", {law} contact" if law else ""))
        out[f"loss_fraction{tail}"] = ("1", "time fraction without contact (Q <= 0)"
                                       + (f", {law} contact" if law else ""))
    if run == "linearity":
        out["hertz_over_linear"] = ("1", "sigma_Q,Hertz / sigma_Q,linear on the same profiles")
    out["static_load"] = (unit("Q"), "static wheel load")
    return out


def run_point(scenario: Any, run: str, seeds: Sequence[int],
              passage_fn: PassageFunction = td_passage) -> dict[str, list[float]]:
    """Run the passages of one point and return its per-wheel values (top level, picklable).

    Parameters
    ----------
    scenario : Scenario
        The point's validated scenario.
    run : {"simulate", "linearity"}
        Run kind (module docstring).
    seeds : sequence of int
        Roughness seed of each passage [-].
    passage_fn : callable
        Passage function (``fn(scenario, index, seed, contact=, defects=)``).

    Returns
    -------
    dict
        :func:`point_variables` name -> list over the wheels, plus ``wall_s`` [s].
    """
    t0 = time.perf_counter()
    out: dict[str, Any] = {}
    for law in _LAWS[run]:
        tail = f"_{law}" if run == "linearity" else ""
        recs = [passage_fn(scenario, i, s, contact=law or scenario.simulation.contact,
                           defects=None) for i, s in enumerate(seeds)]
        for q in COMPARED:
            var = np.mean([r.sigma(q) ** 2 for r in recs], axis=0)
            out[f"sigma_{q}{tail}"] = np.sqrt(var).tolist()
        qw = [r.wheel["Q"][r.window] for r in recs]
        out[f"Q_max{tail}"] = np.max([a.max(axis=0) for a in qw], axis=0).tolist()
        out[f"Q_min{tail}"] = np.min([a.min(axis=0) for a in qw], axis=0).tolist()
        out[f"loss_fraction{tail}"] = np.mean(np.concatenate(qw) <= 0.0, axis=0).tolist()
        out["static_load"] = np.asarray(recs[0].static_loads, dtype=float).tolist()
    if run == "linearity":
        out["hertz_over_linear"] = (np.asarray(out["sigma_Q_hertz"])
                                    / np.asarray(out["sigma_Q_linear"])).tolist()
    out["wall_s"] = time.perf_counter() - t0
    return out


@dataclass
class TDSweepRun:
    """Outcome of :func:`run_td_sweep`.

    Attributes
    ----------
    dataset : xarray.Dataset
        The sweep (``sweep.nc``).
    computed, reused : list of int
        Points (case order) computed by this call and found on disk.
    failed : dict
        Point -> error message (its values are NaN; a rerun computes it again).
    wall : float
        Wall time of this call [s].
    """

    dataset: Any
    computed: list[int]
    reused: list[int]
    failed: dict[int, str] = field(default_factory=dict)
    wall: float = 0.0


def _write_point(path: Path, content: dict[str, Any]) -> None:
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_text(json.dumps(content))
    os.replace(tmp, path)


def _read_point(path: Path, key: str) -> dict[str, Any] | None:
    """The stored point (``values``, ``code_version``, ...), or None if missing or unreadable."""
    if not path.is_file():
        return None
    try:
        content = json.loads(path.read_text())
    except (OSError, ValueError):
        print(f"warning: sweep point file {path} is unreadable; it is computed again",
              file=sys.stderr)
        return None
    if content.get("hash") != key or not isinstance(content.get("values"), dict):
        return None
    return dict(content)


def run_td_sweep(data: dict[str, Any], out: str | Path,
                 parameters: dict[str, list[Any]] | None = None, mode: str | None = None,
                 executor: Executor | None = None, passage_fn: PassageFunction = td_passage,
                 progress: bool = False, *, source: str | None = None,
                 overrides: Sequence[str] | None = None, executor_label: str = "serial"
                 ) -> TDSweepRun:
    """Run (or resume) a time-domain sweep and return its Dataset.

    Parameters
    ----------
    data : dict
        Raw scenario mapping; its ``[sweep]`` section gives ``run`` (simulate or linearity),
        ``passages``, ``seed``, ``seeds`` and, unless ``parameters`` is given, the parameters.
    out : path
        Output folder; finished points go to ``out/points/<hash>.json``.
    parameters : dict, optional
        Key path -> values (SI), replacing ``[sweep.parameters]``.
    mode : {"grid", "zip"}, optional
        Combination rule (default ``sweep.mode``).
    executor : Executor, optional
        Runs the points (``submit``; a process pool, a Dask client's executor); default: one
        after the other in this process.
    passage_fn : callable
        Passage function (picklable; part of the point hash by its qualified name).
    progress : bool
        Progress bar.
    source, overrides : optional
        Provenance of ``data``.
    executor_label : str
        Name of the executor (``summary.json``).

    Returns
    -------
    TDSweepRun
        ``dataset`` with the :func:`point_variables` (dims: swept keys or ``case``, ``wheel``),
        ``point_seed`` [-] per point and attributes as :func:`frequency.sweep.run_sweep`.

    Raises
    ------
    ScenarioError
        Nothing to sweep, a bad value, ``sweep.run = "frf"``, or points with different wheels.
    """
    from tqdm import tqdm

    t0 = time.perf_counter()
    base = scenario_from_dict(data)
    sw = base.sweep
    if sw.run not in TD_RUNS:
        raise ScenarioError(f"sweep.run = {sw.run!r}: not a time-domain run "
                            f"({', '.join(TD_RUNS)}); frequency.sweep.run_sweep runs 'frf'")
    params = parameters if parameters is not None else dict(sw.parameters)
    if not params:
        raise ScenarioError("nothing to sweep: give [sweep.parameters] or --param path=values")
    check_engine(passage_fn)
    mode = mode or sw.mode
    cases = sweep_cases(data, params, mode)
    engine = _engine(passage_fn)
    store = Path(out) / "points"
    store.mkdir(parents=True, exist_ok=True)
    plan = []
    for assign, sc in cases:
        ps = point_seed(sw.seed, assign, sw.seeds == "common")
        seeds = passage_seeds(ps, sw.passages)
        key = point_hash(sc, sw.run, seeds, engine)
        plan.append((assign, sc, ps, seeds, key))
    values: dict[int, dict[str, Any]] = {}
    versions = set()
    for i, (_, _, _, _, key) in enumerate(plan):
        got = _read_point(store / f"{key}.json", key)
        if got is not None:
            values[i] = got["values"]
            versions.add(got.get("code_version"))
    reused = sorted(values)
    now = outputs.code_version()
    if versions - {now}:
        print(f"warning: {plural(len(reused), 'reused case')} of {store} include cases computed "
              f"by code version {', '.join(sorted(str(v) for v in versions - {now}))} (now "
              f"{now}); use a fresh output folder to recompute them", file=sys.stderr)
    todo = [i for i in range(len(plan)) if i not in values]
    computed: list[int] = []
    failed: dict[int, str] = {}
    status(f"sweep ({sw.run}): {plural(len(todo), 'case')} to run, "
           f"{plural(sw.passages, 'passage')} each"
           + (f"; {len(reused)} stored ones reused" if reused else ""), progress)

    def finish(i: int, res: dict[str, Any]) -> None:
        assign, _, ps, seeds, key = plan[i]
        _write_point(store / f"{key}.json", {
            "hash": key, "case": i, "run": sw.run, "engine": engine, "code_version": now,
            "assignment": {k: (v.item() if hasattr(v, "item") else v) for k, v in assign.items()},
            "point_seed": ps, "passage_seeds": list(seeds), "values": res})
        values[i] = res
        computed.append(i)

    def settle(i: int, get: Callable[[], dict[str, Any]]) -> None:
        """Point ``i``'s result from ``get``: stored, or its error kept (the others go on)."""
        try:
            res = get()
        except Exception as exc:  # noqa: BLE001 - reported, other points go on
            failed[i] = f"{type(exc).__name__}: {exc}"
        else:
            finish(i, res)

    with tqdm(total=len(plan), initial=len(reused), desc=f"sweep ({sw.run})", unit="point",
              disable=tqdm_disable(progress)) as bar:
        if executor is None:
            for i in todo:
                settle(i, functools.partial(run_point, plan[i][1], sw.run, plan[i][3],
                                            passage_fn))
                bar.update()
        else:
            futs = {executor.submit(run_point, plan[i][1], sw.run, plan[i][3], passage_fn): i
                    for i in todo}
            try:
                for fut in as_completed(futs):
                    settle(futs[fut], fut.result)
                    bar.update()
            finally:
                for fut in futs:
                    fut.cancel()
    ds = _dataset(base, sw.run, params, mode, plan, values, failed, source, overrides,
                  executor_label)
    return TDSweepRun(dataset=ds, computed=sorted(computed), reused=reused, failed=failed,
                      wall=time.perf_counter() - t0)


def _dataset(base: Any, run: str, params: dict[str, list[Any]], mode: str, plan: list[Any],
             values: dict[int, dict[str, Any]], failed: dict[int, str], source: str | None,
             overrides: Sequence[str] | None, executor_label: str) -> Any:
    import xarray as xr

    wheels = {len(v["static_load"]) for v in values.values()}
    if len(wheels) > 1:
        raise ScenarioError("all sweep points must have the same number of wheels")
    p = wheels.pop() if wheels else int(np.size(train_matrices(base).wheel_positions))
    dims, shape, coords = sweep_coords(params, mode, len(plan), p)
    data_vars: dict[str, Any] = {}
    for name, (u, desc) in point_variables(run).items():
        arr = np.full((len(plan), p), np.nan)
        for i, v in values.items():
            arr[i] = v[name]
        data_vars[name] = (dims + ["wheel"], arr.reshape(*shape, p),
                           {"units": u, "description": desc})
    data_vars["point_seed"] = (dims, np.array([pl[2] for pl in plan], dtype=np.int64).reshape(
        shape), {"units": "1", "description": "seed of the point (SeedSequence; passage n: "
                 "its n-th child)"})
    cases = []
    for i, (assign, _, ps, seeds, key) in enumerate(plan):
        cases.append({"case": i, "hash": key, "point_seed": ps, "passage_seeds": list(seeds),
                      "assignment": {k: (v.item() if hasattr(v, "item") else v)
                                     for k, v in assign.items()},
                      "failed": failed.get(i),
                      "wall_s": values[i].get("wall_s") if i in values else None})
    sw = base.sweep
    summary: dict[str, Any] = {
        "schema_version": outputs.SCHEMA_VERSION, "code_version": outputs.code_version(),
        "scenario": base.name, "mode": mode, "run": run, "passages": sw.passages,
        "seed": sw.seed, "seeds": sw.seeds, "executor": executor_label, "cases": cases}
    summary.update({k: v for k, v in outputs.provenance(base, overrides, source).items()
                    if k not in summary})
    summary["parameters"] = {k: list(v) for k, v in params.items()}
    table_var = "hertz_over_linear" if run == "linearity" else "sigma_Q"
    figure_vars = ("sigma_Q_hertz,sigma_Q_linear,hertz_over_linear,loss_fraction_hertz"
                   if run == "linearity" else "sigma_Q,sigma_M1,Q_max,loss_fraction")
    return xr.Dataset(data_vars, coords=coords, attrs={
        "scenario": base.name, "mode": mode, "keys": ",".join(params), "run": run,
        "passages": sw.passages, "seed": sw.seed, "seeds": sw.seeds,
        "table_variable": table_var, "figure_variables": figure_vars,
        "schema_version": outputs.SCHEMA_VERSION, "code_version": summary["code_version"],
        "summary_json": outputs.dumps(summary, indent=None)})
