"""A Dask cluster started the way users start one, for the slow cluster tests.

``dask scheduler`` on a free localhost port and ``dask worker`` processes (one process, one
thread each), with the environment's ``PYTHONPATH`` set so that the workers import the project
(and the test stand-ins); the address is yielded once the workers have joined, and every
process this helper started is ended, by its handle, on exit.
"""
from __future__ import annotations

import contextlib
import os
import shutil
import socket
import subprocess
import sys
import time
from collections.abc import Iterator, Sequence
from pathlib import Path

import pytest


def _dask() -> str:
    exe = shutil.which("dask") or str(Path(sys.executable).with_name("dask"))
    if not Path(exe).exists():
        pytest.skip("the dask command is not installed")
    return exe


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


@contextlib.contextmanager
def started_cluster(log_dir: Path, pythonpath: Sequence[Path], workers: int = 2,
                    timeout_s: float = 240.0) -> Iterator[str]:
    """Start a scheduler and ``workers`` workers; yield the scheduler address (tcp://...)."""
    pytest.importorskip("distributed")
    from distributed import Client

    exe = _dask()
    port = _free_port()
    addr = f"tcp://127.0.0.1:{port}"
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(str(p) for p in pythonpath),
               OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1")
    names = ["scheduler"] + [f"worker{i + 1}" for i in range(workers)]
    logs = [open(Path(log_dir) / f"{n}.log", "w") for n in names]
    procs = [subprocess.Popen([exe, "scheduler", "--host", "127.0.0.1", "--port", str(port),
                               "--no-dashboard"], env=env, stdout=logs[0],
                              stderr=subprocess.STDOUT)]
    try:
        for log in logs[1:]:
            procs.append(subprocess.Popen(
                [exe, "worker", addr, "--nworkers", "1", "--nthreads", "1", "--no-dashboard",
                 "--memory-limit", "0"], env=env, stdout=log, stderr=subprocess.STDOUT))
        t0 = time.monotonic()
        while True:  # the scheduler needs a moment before it accepts connections
            try:
                with Client(addr, timeout=10) as c:
                    c.wait_for_workers(workers, timeout=timeout_s)
                break
            except OSError:
                if time.monotonic() - t0 > timeout_s:
                    raise
                time.sleep(1.0)
        yield addr
    finally:
        for p in procs[::-1]:  # the processes this helper started, by their handles
            p.terminate()
        for p in procs:
            try:
                p.wait(timeout=30)
            except subprocess.TimeoutExpired:
                p.kill()
        for log in logs:
            log.close()
