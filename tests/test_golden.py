"""Golden run: the physics is unchanged (frequency domain to 1e-12, time domain to 1e-6).

Compares every bundled scenario's FRFs, PSDs and sigmas (``tests/golden/cases.py``) and three
short seeded time-domain passages against the stored arrays. A failure here means the numbers
moved: if that was intended, regenerate with ``python tests/golden/make_golden.py --reason "..."``.
"""
from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent / "golden"))
from cases import (  # noqa: E402
    FD_FILE,
    FD_RTOL,
    TD_FILE,
    TD_RTOL,
    frequency_domain_arrays,
    time_domain_arrays,
)


def _compare(new: dict[str, np.ndarray], stored_file: Path, rtol: float) -> list[str]:
    """Keys that differ beyond ``rtol`` times the stored array's largest magnitude."""
    with np.load(stored_file) as stored:
        ref = {k: stored[k] for k in stored.files}
    bad = sorted(set(ref) ^ set(new))  # missing or extra arrays
    for key in sorted(set(ref) & set(new)):
        a, b = np.asarray(new[key]), ref[key]
        if a.shape != b.shape:
            bad.append(f"{key}: shape {a.shape} != {b.shape}")
            continue
        scale = float(np.max(np.abs(b))) if b.size else 0.0
        err = float(np.max(np.abs(a - b))) if b.size else 0.0
        if err > rtol * scale:
            bad.append(f"{key}: max |diff| / max |ref| = {err / max(scale, 1e-300):.3g}")
    return bad


def test_compare_detects_a_change(tmp_path: Path) -> None:
    ref = {"a/x": np.array([1.0, 2.0, -4.0]), "a/y": np.array([1j, 2.0])}
    np.savez(tmp_path / "g.npz", **ref)
    assert _compare(ref, tmp_path / "g.npz", 1e-12) == []
    moved = dict(ref, **{"a/x": ref["a/x"] * (1 + 1e-11)})
    assert _compare(moved, tmp_path / "g.npz", 1e-12) == ["a/x: max |diff| / max |ref| = 1e-11"]
    assert _compare({"a/x": ref["a/x"]}, tmp_path / "g.npz", 1e-12) == ["a/y"]


def test_frequency_domain_golden() -> None:
    bad = _compare(frequency_domain_arrays(), FD_FILE, FD_RTOL)
    assert not bad, "frequency domain differs from the golden run:\n" + "\n".join(bad[:40])


def test_time_domain_golden() -> None:
    pytest.importorskip("exudyn", reason="the time-domain golden run needs Exudyn (extra td)")
    bad = _compare(time_domain_arrays(), TD_FILE, TD_RTOL)
    assert not bad, "time domain differs from the golden run:\n" + "\n".join(bad[:40])
