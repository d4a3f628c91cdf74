"""A real Dask cluster started the way users start one: ``dask scheduler`` + two ``dask worker``.

The scheduler and the workers are separate processes on localhost (a free port), the ensemble
goes through :func:`validation.pipeline.validate` with ``kind="dask", scheduler=ADDRESS`` (what
``railmbs validate --executor dask --scheduler ADDRESS`` calls) and its stored passages are
bitwise identical to the process-pool run (each passage depends only on its seed). The passage
function is the test stand-in (``tests/standin.py``, given through the Python API), which the
workers import from their ``PYTHONPATH``, as a user's cluster imports the project.
"""
from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

from validation import pipeline
from validation.records import load_record

sys.path.insert(0, str(Path(__file__).parent))
from dask_cluster import started_cluster  # noqa: E402
from standin import standin_moving  # noqa: E402

TESTS = Path(__file__).resolve().parent
ROOT = TESTS.parent


def _records(out: Path) -> list:
    return [load_record(p) for p in sorted((out / "passages" / "continuous").glob("p*.npz"))]


@pytest.mark.slow
def test_validate_on_a_started_cluster_equals_process_pool(tmp_path):
    """Two ``dask worker`` processes give the passages of the process pool, bit for bit."""
    with started_cluster(tmp_path, [ROOT, TESTS]) as addr:
        common = dict(support="continuous", passages=4, passage_fn=standin_moving,
                      progress=False, figures=False)
        res_d = pipeline.validate(None, tmp_path / "dask", kind="dask", scheduler=addr, **common)
        res_p = pipeline.validate(None, tmp_path / "pool", kind="process", workers=2, **common)
    assert res_d.acceptance is not None and res_p.acceptance is not None
    assert res_d.acceptance.verdict == res_p.acceptance.verdict
    rd, rp = _records(tmp_path / "dask"), _records(tmp_path / "pool")
    assert len(rd) == len(rp) == 4
    for a, b in zip(rd, rp):
        assert a.index == b.index and a.seed == b.seed
        np.testing.assert_array_equal(a.t, b.t)
        for q in a.wheel:
            np.testing.assert_array_equal(a.wheel[q], b.wheel[q])
    js = (tmp_path / "dask" / "validation.json").read_text()
    assert f"dask:{addr}" in js
