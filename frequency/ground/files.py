"""Writing ground results: CSV tables with a unit-bearing header and JSON summaries."""
from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["write_csv", "write_json"]


def write_csv(path: str | Path, columns: dict[str, np.ndarray]) -> Path:
    """Write equal-length 1-D columns as CSV with the names as header row.

    Names should carry their units, e.g. ``f_hz`` or ``S_v_8m [(m/s)^2/Hz]``.

    Returns
    -------
    Path
    """
    p = Path(path)
    names = list(columns)
    data = np.column_stack([np.asarray(columns[n], dtype=float) for n in names])
    np.savetxt(p, data, delimiter=",", header=",".join(names), comments="", fmt="%.9g")
    return p


def _plain(obj: Any) -> Any:
    if isinstance(obj, dict):
        return {str(k): _plain(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_plain(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return _plain(obj.tolist())
    if isinstance(obj, (np.floating, float)):
        v = float(obj)
        return v if np.isfinite(v) else None
    if isinstance(obj, (np.integer,)):
        return int(obj)
    if isinstance(obj, (np.bool_,)):
        return bool(obj)
    return obj


def write_json(path: str | Path, data: dict[str, Any]) -> Path:
    """Write a JSON summary (numpy values converted; NaN/inf become null)."""
    p = Path(path)
    p.write_text(json.dumps(_plain(data), indent=2) + "\n")
    return p
