"""Parameter sweeps of the frequency-domain model.

A sweep varies scenario keys (any key path, as ``--set`` takes them) over lists of values, in a grid
(every combination) or zipped, solves each variant with :func:`frequency.model.solve` and collects
the standard deviation of every quantity under every wheel and the design wheel force in an xarray
Dataset with one dimension per swept key (grid) or a ``case`` dimension (zip). Every variant is
validated before any is solved, so a bad value fails at once, naming the key and the value.
"""
from __future__ import annotations

import itertools
import json
from collections.abc import Callable, Hashable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from frequency import outputs
from frequency.formatting import plural
from frequency.model import solve
from frequency.quantities import wheel_coordinate
from frequency.scenario import (
    ScenarioError,
    apply_overrides,
    key_unit,
    parse_value,
    scenario_from_dict,
)
from frequency.status import status, tqdm_disable

__all__ = ["sweep_cases", "run_sweep", "solve_case", "parse_param", "sweep_summary",
           "sweep_table", "write_sweep", "coord_label", "sweep_coords"]


def parse_param(text: str) -> tuple[str, list[Any]]:
    """Parse ``path=v1,v2,...`` or ``path=start:stop:count`` (linear) into (path, values)."""
    if "=" not in text:
        raise ScenarioError(f"--param {text!r}: expected path=v1,v2,... or path=start:stop:count")
    path, spec = (t.strip() for t in text.split("=", 1))
    if not path:
        raise ScenarioError(f"--param {text!r}: no key path before '='")
    if spec.count(":") == 2:
        try:
            a, b, n = spec.split(":")
            start, stop, count = float(a), float(b), int(n)
        except ValueError:
            raise ScenarioError(f"--param {text!r}: start:stop:count needs two numbers and an "
                                "integer count") from None
        if count < 1:
            raise ScenarioError(f"--param {text!r}: count = {count} must be >= 1")
        return path, np.linspace(start, stop, count).tolist()
    values = [parse_value(v.strip()) for v in spec.split(",") if v.strip()]
    if not values:
        raise ScenarioError(f"--param {text!r}: no values after '='")
    return path, values


def _toml_literal(v: Any) -> str:
    if isinstance(v, str):
        return '"' + v.replace('"', '\\"') + '"'
    if isinstance(v, bool):
        return "true" if v else "false"
    return repr(v)


def sweep_cases(data: dict[str, Any], parameters: dict[str, list[Any]],
                mode: str = "grid") -> list[tuple[dict[str, Any], Any]]:
    """Validated variants of a raw scenario mapping: list of (assignment dict, Scenario)."""
    keys = list(parameters)
    for k in keys:
        if k == "sweep" or k.startswith("sweep."):
            raise ScenarioError(f"swept key {k}: the sweep section cannot sweep itself")
    if mode == "zip":
        lengths = {len(parameters[k]) for k in keys}
        if len(lengths) > 1:
            raise ScenarioError("sweep.mode = zip needs lists of equal length")
        combos = list(zip(*(parameters[k] for k in keys)))
    else:
        combos = list(itertools.product(*(parameters[k] for k in keys)))
    cases = []
    for combo in combos:
        assign = dict(zip(keys, combo))
        over = [f"{k}={_toml_literal(v)}" for k, v in assign.items()]
        try:
            sc = scenario_from_dict(apply_overrides(data, over))
        except ScenarioError as exc:
            case = ", ".join(f"{k}={v!r}" for k, v in assign.items())
            raise ScenarioError(f"sweep case {case}: {exc}") from None
        cases.append((assign, sc))
    return cases


def solve_case(scenario: Any) -> Any:
    """Solve one sweep case: :func:`frequency.model.solve` (top level, so picklable).

    Parameters
    ----------
    scenario : Scenario
        A validated variant from :func:`sweep_cases`.

    Returns
    -------
    FrequencyResult
    """
    return solve(scenario)


def _solve_cases(scenarios: list[Any], executor: Any, bar: Any) -> list[Any]:
    """Solve ``scenarios`` with ``executor`` (``.submit`` or ``.map``); results in input order."""
    if hasattr(executor, "submit"):
        futures = [executor.submit(solve_case, sc) for sc in scenarios]
        try:
            results = []
            for fut in futures:  # in case order: the progress bar advances as the order allows
                results.append(fut.result())
                bar.update()
            return results
        finally:
            for fut in futures:
                fut.cancel()
    if hasattr(executor, "map"):
        results = []
        for r in executor.map(solve_case, scenarios):  # map keeps the input order
            results.append(r)
            bar.update()
        return results
    raise TypeError(f"executor {type(executor).__name__}: needs a .submit or a .map method "
                    "(a concurrent.futures.Executor)")


def run_sweep(data: dict[str, Any], parameters: dict[str, list[Any]] | None = None,
              mode: str | None = None, progress: bool = False, *,
              source: str | None = None, overrides: Sequence[str] | None = None,
              executor: Any = None) -> Any:
    """Solve every variant and return an xarray Dataset of sigmas and design forces.

    Parameters
    ----------
    data : dict
        Raw scenario mapping (as read from TOML); its ``[sweep]`` section is used unless
        ``parameters`` is given.
    parameters : dict, optional
        Key path -> list of values (SI, as in the scenario file).
    mode : {"grid", "zip"}, optional
        Combination rule; default from the scenario's ``[sweep]`` section.
    progress : bool
        Show a tqdm progress bar.
    source, overrides : optional
        Scenario file and ``--set`` overrides already applied to ``data`` (provenance only).
    executor : concurrent.futures.Executor-like, optional
        Solves the cases (``submit`` preferred, else ``map``) with the picklable
        :func:`solve_case`, e.g. a ``ProcessPoolExecutor`` or a Dask client's
        ``get_executor()``; default: one after the other in this process. The Dataset does not
        depend on it (results in case order; numbers as a serial solve).

    Returns
    -------
    xarray.Dataset
        ``sigma_<q>`` [unit] with dims (swept keys or ``case``, ``wheel``), ``design_force``
        [N], ``static_load`` [N], ``k_lin`` [N/m], ``warning_count`` per case; attribute
        ``summary_json``: :func:`sweep_summary` (warnings of every case) as JSON text.
    """
    import xarray as xr
    from tqdm import tqdm

    base = scenario_from_dict(data)
    if base.sweep.run != "frf":
        raise ScenarioError(f"sweep.run = {base.sweep.run!r}: a time-domain sweep, run by "
                            "`railmbs sweep` (validation.sweep.run_td_sweep), not by "
                            "frequency.sweep.run_sweep (sweep.run = \"frf\")")
    params = parameters if parameters is not None else dict(base.sweep.parameters)
    if not params:
        raise ScenarioError("nothing to sweep: give [sweep.parameters] or --param path=values")
    mode = mode or base.sweep.mode
    cases = sweep_cases(data, params, mode)
    status(f"sweep: solving {plural(len(cases), 'case')}", progress)
    if executor is None:
        results = [solve(sc) for _, sc in tqdm(cases, desc="sweep", unit="case",
                                               disable=tqdm_disable(progress))]
    else:
        with tqdm(total=len(cases), desc="sweep", unit="case",
                  disable=tqdm_disable(progress)) as bar:
            results = _solve_cases([sc for _, sc in cases], executor, bar)
    p = results[0].n_wheels
    if any(r.n_wheels != p for r in results):
        raise ScenarioError("all sweep cases must have the same number of wheels")
    names = [n for n in results[0].names if all(n in r.quantities for r in results)]
    keys = list(params)
    dims, shape, coords = sweep_coords(params, mode, len(cases), p)

    def stack(fn: Callable[[Any], Any]) -> np.ndarray:
        return np.array([fn(r) for r in results]).reshape(*shape, p)

    data_vars: dict[str, Any] = {}
    for n in names:
        q = results[0].quantity(n)
        # stack() calls the lambda at once, inside this iteration: n is bound correctly
        data_vars[f"sigma_{n}"] = (dims + ["wheel"], stack(lambda r: r.sigma(n)),
                                   {"units": q.unit, "description": q.description})
    data_vars["design_force"] = (dims + ["wheel"], stack(
        lambda r: np.asarray(r.design_forces()["design_force_N"])), {"units": "N"})
    data_vars["static_load"] = (dims + ["wheel"], stack(lambda r: r.static_loads), {"units": "N"})
    data_vars["k_lin"] = (dims + ["wheel"], stack(lambda r: r.k_lin), {"units": "N/m"})
    data_vars["warning_count"] = (dims, np.array([len(r.warnings) for r in results]).reshape(
        shape), {"units": "1", "description": "number of validity warnings of the case"})
    summary = sweep_summary(base.name, mode, [a for a, _ in cases], results)
    summary.update({k: v for k, v in outputs.provenance(base, overrides, source).items()
                    if k not in summary})
    summary["parameters"] = {k: list(v) for k, v in params.items()}
    return xr.Dataset(data_vars, coords=coords,
                      attrs={"scenario": base.name, "mode": mode, "keys": ",".join(keys),
                             "schema_version": outputs.SCHEMA_VERSION,
                             "code_version": summary["code_version"],
                             "summary_json": outputs.dumps(summary, indent=None)})


def sweep_coords(params: dict[str, list[Any]], mode: str, n_cases: int, n_wheels: int
                 ) -> tuple[list[str], list[int], dict[str, Any]]:
    """Dimensions, shape and coordinates of a sweep Dataset (FD and time-domain sweeps alike).

    Parameters
    ----------
    params : dict
        Swept key path -> values (SI).
    mode : {"grid", "zip"}
        Grid: one dimension per key (``track.railpad.stiffness`` -> ``track__railpad__stiffness``);
        zip: one ``case`` dimension, the keys as coordinates along it.
    n_cases : int
        Number of cases [-].
    n_wheels : int
        Wheels p: the ``wheel`` coordinate 1..p (:func:`frequency.quantities.wheel_coordinate`).

    Returns
    -------
    dims : list of str
        Case dimensions (without ``wheel``).
    shape : list of int
        Their sizes.
    coords : dict
        xarray coordinates, each with its key path and unit (``units``; ``1`` if none).
    """
    keys = list(params)
    coords: dict[str, Any]  # xarray coordinates: (dim, values, attrs) tuples or plain values
    if mode == "grid":
        dims = [k.replace(".", "__") for k in keys]
        shape = [len(params[k]) for k in keys]
        coords = {d: (d, list(params[k]), {"key": k, "units": key_unit(k) or "1"})
                  for d, k in zip(dims, keys)}
    else:
        dims, shape = ["case"], [n_cases]
        coords = {"case": np.arange(n_cases)}
        for k in keys:
            coords[k.replace(".", "__")] = ("case", list(params[k]),
                                            {"key": k, "units": key_unit(k) or "1"})
    coords["wheel"] = ("wheel", wheel_coordinate(n_wheels),
                       {"long_name": "wheel number, 1 leading"})
    return dims, shape, coords


def sweep_summary(scenario_name: str, mode: str, assignments: list[dict[str, Any]],
                  results: list[Any]) -> dict[str, Any]:
    """JSON-ready summary of a sweep: versions and, per case, assignment, warnings, quadrature.

    Parameters
    ----------
    scenario_name : str
        Name of the base scenario.
    mode : str
        ``grid`` or ``zip``.
    assignments : list of dict
        Key path -> value of every case (SI, as in the scenario file).
    results : list of FrequencyResult
        The solutions, in the same order.

    Returns
    -------
    dict
        ``schema_version``, ``code_version``, ``scenario``, ``mode`` and ``cases`` (each with
        ``assignment``, ``warnings``, ``sigma_quadrature``, ``sigma_Q_N`` per wheel).
    """
    cases = []
    for i, (assign, r) in enumerate(zip(assignments, results)):
        cases.append({
            "case": i,
            "assignment": {k: (v.item() if hasattr(v, "item") else v) for k, v in assign.items()},
            "warnings": list(r.warnings),
            "sigma_quadrature": r.quadrature.summary() if r.quadrature else None,
            "sigma_Q_N": [float(v) for v in r.sigma("Q")],
        })
    return {"schema_version": outputs.SCHEMA_VERSION, "code_version": outputs.code_version(),
            "scenario": scenario_name, "mode": mode, "cases": cases}


def sweep_table(ds: Any) -> Any:
    """``sweep.csv`` as a pandas DataFrame: one row per case and wheel, units in the header.

    The index columns are the swept key paths (``track.railpad.stiffness [N/m]``; in zip mode
    ``case [-]``, the key paths then being columns) and ``wheel [-]``; the value columns
    ``sigma_Q [N]``, ``design_force [N]``, ...
    """
    df = ds.to_dataframe()  # zip mode: the swept keys are columns beside ``case``

    def label(name: str) -> str:
        if name in ds.coords:
            a = ds[name].attrs
            u = "-" if name in ("wheel", "case") else a.get("units", "-")
            return f"{a.get('key', name)} [{'-' if u in ('1', '') else u}]"
        u = ds[name].attrs.get("units", "-")
        return f"{name} [{'-' if u in ('1', '') else u}]"

    df.index = df.index.set_names([label(str(n)) for n in df.index.names])
    return df.rename(columns={c: label(c) for c in df.columns})


def write_sweep(ds: Any, out: str | Path, figures: bool = True) -> list[Path]:
    """Write ``summary.json``, ``sweep.nc``, ``sweep.csv`` and ``sweep_sigma.png`` of a sweep.

    Parameters
    ----------
    ds : xarray.Dataset
        Result of :func:`run_sweep`.
    out : path
        Output folder (created).
    figures : bool
        Write the PNG.

    Returns
    -------
    list of Path
    """
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    written = [out / "sweep.nc", out / "sweep.csv"]
    ds.to_netcdf(written[0], engine="netcdf4")
    sweep_table(ds).to_csv(written[1])
    if figures:
        from frequency import plotting

        written.append(plotting.save_sweep_figure(ds, out / "sweep_sigma.png"))
    summary = json.loads(ds.attrs["summary_json"])
    summary["files"] = outputs.describe_files(written + [out / "summary.json"])
    written.append(outputs.write_json(out / "summary.json", summary))
    return written


def coord_label(ds: Any, dim: Hashable) -> str:
    """``track.railpad.stiffness_per_length [N/m^2]``: key path and unit of a sweep coordinate."""
    attrs = ds[dim].attrs
    unit = attrs.get("units", "")
    unit = "" if unit == "1" else unit
    return f"{attrs.get('key', dim)}" + (f" [{unit}]" if unit else "")
