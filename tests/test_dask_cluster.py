"""A real Dask cluster started the way users start one: ``dask scheduler`` + two ``dask worker``.

The scheduler and the workers are separate processes on localhost (a free port), the ensemble
goes through :func:`validation.pipeline.validate` with ``kind="dask", scheduler=ADDRESS`` (what
``railmbs validate --executor dask --scheduler ADDRESS`` calls) and its stored passages are
bitwise identical to the process-pool run (each passage depends only on its seed). The passage
function is the test stand-in (``tests/standin.py``, given through the Python API), which the
workers import from their ``PYTHONPATH``, as a user's cluster imports the project.
"""
from __future__ import annotations

import os
import shutil
import socket
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from validation import pipeline
from validation.records import load_record

sys.path.insert(0, str(Path(__file__).parent))
from standin import standin_moving  # noqa: E402

TESTS = Path(__file__).resolve().parent
ROOT = TESTS.parent


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def _dask() -> list[str]:
    exe = shutil.which("dask") or str(Path(sys.executable).with_name("dask"))
    if not Path(exe).exists():
        pytest.skip("the dask command is not installed")
    return [exe]


def _records(out: Path) -> list:
    return [load_record(p) for p in sorted((out / "passages" / "continuous").glob("p*.npz"))]


@pytest.mark.slow
def test_validate_on_a_started_cluster_equals_process_pool(tmp_path):
    """Two ``dask worker`` processes give the passages of the process pool, bit for bit."""
    pytest.importorskip("distributed")
    port = _free_port()
    addr = f"tcp://127.0.0.1:{port}"
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(ROOT), str(TESTS)]),
               OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1")
    logs = [open(tmp_path / f"{n}.log", "w") for n in ("scheduler", "worker1", "worker2")]
    procs = [subprocess.Popen(_dask() + ["scheduler", "--host", "127.0.0.1", "--port",
                                         str(port), "--no-dashboard"],
                              env=env, stdout=logs[0], stderr=subprocess.STDOUT)]
    try:
        for log in logs[1:]:
            procs.append(subprocess.Popen(
                _dask() + ["worker", addr, "--nworkers", "1", "--nthreads", "1",
                           "--no-dashboard", "--memory-limit", "0"],
                env=env, stdout=log, stderr=subprocess.STDOUT))
        from distributed import Client

        t0 = time.monotonic()
        while True:  # the scheduler needs a moment before it accepts connections
            try:
                with Client(addr, timeout=10) as c:
                    c.wait_for_workers(2, timeout=240)
                break
            except OSError:
                if time.monotonic() - t0 > 240:
                    raise
                time.sleep(1.0)
        common = dict(support="continuous", passages=4, passage_fn=standin_moving,
                      progress=False, figures=False)
        res_d = pipeline.validate(None, tmp_path / "dask", kind="dask", scheduler=addr, **common)
        res_p = pipeline.validate(None, tmp_path / "pool", kind="process", workers=2, **common)
    finally:
        for p in procs[::-1]:  # the processes this test started, by their handles
            p.terminate()
        for p in procs:
            try:
                p.wait(timeout=30)
            except subprocess.TimeoutExpired:
                p.kill()
        for log in logs:
            log.close()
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
