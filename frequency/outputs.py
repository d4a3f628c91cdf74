"""What every railmbs output file carries: schema version, provenance, strict JSON, unit headers.

* :data:`SCHEMA_VERSION` is the layout version of every file the commands write. JSON files have
  the key ``schema_version``, netCDF files the global attribute ``schema_version``. CSV files stay
  plain (one header row, so ``pandas.read_csv`` and ``numpy.loadtxt(..., skiprows=1)`` read them
  without options); their sidecar is the ``summary.json`` (``validation.json``) of the same
  folder, whose ``files`` entry lists every CSV with its columns under the same
  ``schema_version``.
* :func:`provenance`: code version, command line, UTC time, the scenario's source, the
  ``--set`` overrides and the resolved scenario (every value after defaults), for every JSON
  summary.
* :func:`to_jsonable`, :func:`dumps`, :func:`write_json`: strict JSON (RFC 8259). numpy scalars
  and arrays become numbers and lists; a non-finite number (inf, nan) is written as ``null``
  (no bare ``Infinity``/``NaN``, which strict parsers reject). :func:`loads_strict` reads JSON
  and refuses those constants (used by the tests).
* :func:`write_csv`: columns with their units in the header (``f [Hz]``, ``Q_w1 [N^2/Hz]``).
"""
from __future__ import annotations

import dataclasses
import datetime
import json
import math
import shlex
import subprocess
import sys
from collections.abc import Mapping, Sequence
from importlib import metadata
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["SCHEMA_VERSION", "code_version", "set_command_line", "command_line", "provenance",
           "to_jsonable", "dumps", "write_json", "loads_strict", "write_csv", "csv_columns",
           "describe_files", "NonFiniteJSON"]

#: layout version of every output file [-]; 3: one wheel naming in FD and TD files (integer
#: ``wheel`` coordinate 1..p, CSV columns ``Q_w1 [N]``), units in every CSV header,
#: ``schema_version`` and provenance in every file, strict JSON (null for non-finite numbers)
SCHEMA_VERSION = 3

_command_line: list[str] | None = None


def code_version() -> str:
    """Version of railmbs that wrote a file: the package version, plus the git commit if known.

    ``0.1.0+g36db869`` (``.dirty`` with uncommitted changes) from a git checkout, else the
    installed package version.
    """
    try:
        ver = metadata.version("railmbs")
    except metadata.PackageNotFoundError:
        ver = "unknown"
    here = Path(__file__).resolve().parent
    try:
        rev = subprocess.run(["git", "-C", str(here), "rev-parse", "--short", "HEAD"],
                             capture_output=True, text=True, timeout=5, check=True).stdout.strip()
        dirty = subprocess.run(
            ["git", "-C", str(here), "status", "--porcelain", "--untracked-files=no"],
            capture_output=True, text=True, timeout=5, check=True).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return ver
    return f"{ver}+g{rev}" + (".dirty" if dirty else "") if rev else ver


def set_command_line(argv: Sequence[str] | None) -> None:
    """Record the command line of this run (the CLI's entry point calls it; None forgets it)."""
    global _command_line
    _command_line = None if argv is None else [str(a) for a in argv]


def command_line() -> str:
    """The command line of this run, shell-quoted: the recorded one, else ``sys.argv``."""
    argv = _command_line if _command_line is not None else sys.argv
    return shlex.join(argv)


def provenance(scenario: Any = None, overrides: Sequence[str] | None = None,
               source: str | None = None) -> dict[str, Any]:
    """The provenance block of a JSON summary.

    Parameters
    ----------
    scenario : Scenario, optional
        The resolved scenario (every value after defaults is recorded).
    overrides : list of str, optional
        ``path=value`` overrides; default: those :func:`frequency.scenario.load_scenario`
        applied to ``scenario`` (its ``origin``).
    source : str, optional
        Where the scenario came from; default: its ``origin``.

    Returns
    -------
    dict
        ``schema_version``, ``code_version``, ``command_line``, ``created_utc``,
        ``scenario_source``, ``overrides`` and ``resolved_scenario``.
    """
    origin: Mapping[str, Any] = getattr(scenario, "origin", None) or {}
    resolved = scenario.model_dump(mode="json") if scenario is not None else None
    return {
        "schema_version": SCHEMA_VERSION,
        "code_version": code_version(),
        "command_line": command_line(),
        "created_utc": datetime.datetime.now(datetime.timezone.utc).strftime(
            "%Y-%m-%dT%H:%M:%SZ"),
        "scenario_source": source if source is not None else origin.get("source"),
        "overrides": list(overrides if overrides is not None else origin.get("overrides", [])),
        "resolved_scenario": resolved,
    }


def to_jsonable(obj: Any) -> Any:
    """``obj`` as plain JSON values: numpy to numbers/lists, non-finite floats to ``None``.

    Mappings, sequences, numpy arrays and scalars, dataclasses, pydantic models and paths are
    converted recursively; anything else becomes its ``str``.
    """
    if obj is None or isinstance(obj, (bool, str)):
        return obj
    if isinstance(obj, (int, np.integer)) and not isinstance(obj, np.bool_):
        return int(obj)
    if isinstance(obj, np.bool_):
        return bool(obj)
    if isinstance(obj, (float, np.floating)):
        v = float(obj)
        return v if math.isfinite(v) else None
    if isinstance(obj, (complex, np.complexfloating)):
        return {"re": to_jsonable(obj.real), "im": to_jsonable(obj.imag)}
    if isinstance(obj, Mapping):
        return {str(k): to_jsonable(v) for k, v in obj.items()}
    if isinstance(obj, np.ndarray):
        return to_jsonable(obj.tolist())
    if isinstance(obj, (list, tuple, set, frozenset)):
        return [to_jsonable(v) for v in obj]
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return to_jsonable(dataclasses.asdict(obj))
    if hasattr(obj, "model_dump"):
        return to_jsonable(obj.model_dump(mode="json"))
    if isinstance(obj, Path):
        return str(obj)
    return str(obj)


def dumps(obj: Any, indent: int | None = 2) -> str:
    """Strict JSON text of ``obj`` (:func:`to_jsonable`; no ``Infinity``/``NaN``)."""
    return json.dumps(to_jsonable(obj), indent=indent, allow_nan=False)


def write_json(path: str | Path, obj: Any) -> Path:
    """Write ``obj`` as strict JSON (:func:`dumps`) with a final newline; return the path."""
    p = Path(path)
    p.write_text(dumps(obj) + "\n")
    return p


class NonFiniteJSON(ValueError):
    """A JSON text holds ``Infinity``, ``-Infinity`` or ``NaN`` (not RFC 8259 JSON)."""


def _refuse(name: str) -> Any:
    raise NonFiniteJSON(f"non-standard JSON constant {name}")


def loads_strict(text: str) -> Any:
    """Parse JSON, refusing the non-standard constants ``Infinity``/``NaN``.

    Raises
    ------
    NonFiniteJSON
        The text holds one of them.
    """
    return json.loads(text, parse_constant=_refuse)


def write_csv(path: str | Path, columns: Mapping[str, Any], fmt: str = "%.9g") -> Path:
    """Write equal-length 1-D columns as CSV, one header row of names with units.

    Parameters
    ----------
    path : path
        The file.
    columns : mapping
        Column name -> values. Every name carries its unit in brackets (``f [Hz]``,
        ``Q_w1 [N]``, ``[-]`` for a pure number; :func:`frequency.quantities.column`).
    fmt : str
        numpy format of the numbers.

    Raises
    ------
    ValueError
        A column name without a ``[unit]``.
    """
    names = list(columns)
    bad = [n for n in names if not (n.endswith("]") and " [" in n)]
    if bad:
        raise ValueError(f"CSV {Path(path).name}: columns without a [unit]: {', '.join(bad)}")
    p = Path(path)
    data = np.column_stack([np.asarray(columns[n], dtype=float) for n in names])
    np.savetxt(p, data, delimiter=",", header=",".join(names), comments="", fmt=fmt)
    return p


def csv_columns(path: str | Path) -> list[str]:
    """The header (column names with units) of a CSV written by :func:`write_csv`."""
    with open(path, encoding="utf-8") as fh:
        return fh.readline().rstrip("\n").split(",")


def describe_files(paths: Sequence[str | Path]) -> dict[str, Any]:
    """The ``files`` entry of a summary: every file by name, CSVs with their columns."""
    out: dict[str, Any] = {}
    for p in paths:
        p = Path(p)
        if p.suffix == ".csv":
            out[p.name] = {"format": "csv", "columns": csv_columns(p)}
        elif p.suffix == ".nc":
            out[p.name] = {"format": "netcdf4"}
        else:
            out[p.name] = {"format": p.suffix.lstrip(".")}
    return out
