"""Writing ground results: CSV tables with a unit-bearing header and JSON summaries.

Both are those of every railmbs output (:mod:`frequency.outputs`): every CSV column carries its
unit in brackets, JSON is strict (non-finite numbers as ``null``).
"""
from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from frequency import outputs

__all__ = ["write_csv", "write_json"]


def write_csv(path: str | Path, columns: dict[str, np.ndarray]) -> Path:
    """Write equal-length 1-D columns as CSV (:func:`frequency.outputs.write_csv`).

    Names carry their units, e.g. ``f [Hz]`` or ``S_v_8m [(m/s)^2/Hz]``.
    """
    return outputs.write_csv(path, columns)


def write_json(path: str | Path, data: dict[str, Any]) -> Path:
    """Write a strict JSON summary (:func:`frequency.outputs.write_json`)."""
    return outputs.write_json(path, data)
