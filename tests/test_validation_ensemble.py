"""Ensemble machinery: seeds, store, resumption (including a killed run), executors."""
import functools
import hashlib
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest

import frequency
from validation.ensemble import (EnsembleStore, make_executor, passage_seed, passage_seeds,
                                 run_ensemble)
from validation.records import load_record

sys.path.insert(0, str(Path(__file__).parent))
from standin import standin_passage  # noqa: E402

HERE = Path(__file__).parent


@pytest.fixture(scope="module")
def scen():
    """The acceptance scenario."""
    return frequency.load_scenario("one_axle_uic60")


def _task(scen, **kw):
    return functools.partial(standin_passage, scen, duration=0.3, settle=0.1, **kw)


def test_seeds_follow_spawn_and_do_not_depend_on_n():
    """Passage seeds are those of SeedSequence(root).spawn(n), whatever n."""
    assert passage_seeds(7, 5) == passage_seeds(7, 9)[:5]
    assert passage_seeds(7, 3)[2] == passage_seed(7, 2)
    assert len(set(passage_seeds(7, 100))) == 100
    assert passage_seeds(7, 3) != passage_seeds(8, 3)


def test_resume_reuses_passages_and_grows(tmp_path, scen):
    """A second call computes only the missing passages; results equal a fresh run."""
    desc = {"case": "resume"}
    store = EnsembleStore(tmp_path / "a", desc)
    r1 = run_ensemble(_task(scen), 4, 3, store, kind="serial", progress=False)
    assert r1.computed == [0, 1, 2, 3] and r1.reused == []
    stamps = {p.name: p.stat().st_mtime_ns for p in store.root.glob("p*.npz")}
    r2 = run_ensemble(_task(scen), 6, 3, store, kind="serial", progress=False)
    assert r2.computed == [4, 5] and r2.reused == [0, 1, 2, 3]
    assert {p.name: p.stat().st_mtime_ns for p in store.root.glob("p*.npz")
            if p.name in stamps} == stamps
    fresh = run_ensemble(_task(scen), 6, 3, EnsembleStore(tmp_path / "b", desc), kind="serial",
                         progress=False)
    for a, b in zip(r2.records, fresh.records):
        assert a.seed == b.seed
        assert np.array_equal(a.wheel["Q"], b.wheel["Q"])


def test_corrupt_passage_is_recomputed_with_a_warning(tmp_path, scen, capsys):
    """A truncated passage file and a stray temp file: the passage is computed again, identical."""
    store = EnsembleStore(tmp_path / "c", {"case": "corrupt"})
    r1 = run_ensemble(_task(scen), 3, 5, store, kind="serial", progress=False)
    path = store.path(1)
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])  # truncated, as by a full disk
    stray = store.root / ".p00002.999.tmp.npz"
    stray.write_bytes(b"half")
    r2 = run_ensemble(_task(scen), 3, 5, store, kind="serial", progress=False)
    assert "p00001.npz is corrupt or truncated" in capsys.readouterr().err
    assert r2.computed == [1] and r2.reused == [0, 2] and not stray.exists()
    assert np.array_equal(r2.records[1].wheel["Q"], r1.records[1].wheel["Q"])


def test_store_refuses_another_configuration(tmp_path):
    """Passages of different configurations are never mixed."""
    EnsembleStore(tmp_path, {"contact": "linear"})
    with pytest.raises(ValueError, match="another configuration"):
        EnsembleStore(tmp_path, {"contact": "hertz"})


def test_failed_passage_is_reported_and_others_kept(tmp_path, scen):
    """A failing passage does not stop the ensemble."""
    def flaky(index, seed):
        if index == 1:
            raise RuntimeError("solver diverged")
        return _task(scen)(index, seed)

    r = run_ensemble(flaky, 3, 0, EnsembleStore(tmp_path, {}), kind="serial", progress=False)
    assert r.computed == [0, 2] and "solver diverged" in r.failed[1]


def _digest(p):
    return hashlib.sha256(p.read_bytes()).hexdigest()


def test_killed_run_resumes_with_nothing_recomputed(tmp_path, scen):
    """Kill a process-pool run after its first passages; resuming computes only the rest."""
    n = 10
    script = textwrap.dedent(f"""
        import functools, sys
        sys.path.insert(0, {str(HERE)!r})
        import frequency
        from standin import standin_passage
        from validation.ensemble import EnsembleStore, run_ensemble
        if __name__ == "__main__":
            sc = frequency.load_scenario("one_axle_uic60")
            task = functools.partial(standin_passage, sc, duration=0.3, settle=0.1, sleep=1.0)
            store = EnsembleStore({str(tmp_path / 'ens')!r}, {{"case": "kill"}})
            run_ensemble(task, {n}, 11, store, kind="process", workers=2, progress=False)
    """)
    (tmp_path / "run.py").write_text(script)
    proc = subprocess.Popen([sys.executable, str(tmp_path / "run.py")], cwd=tmp_path,
                            start_new_session=True, stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT)
    ens = tmp_path / "ens"
    t0 = time.time()
    try:
        while len(list(ens.glob("p*.npz"))) < 3:
            assert proc.poll() is None, proc.stdout.read().decode()
            assert time.time() - t0 < 120, "no passages written"
            time.sleep(0.05)
    finally:
        os.killpg(proc.pid, signal.SIGKILL)  # the run and its workers, started by this test
        proc.wait()
    before = {p.name: _digest(p) for p in ens.glob("p*.npz")}
    assert 3 <= len(before) < n
    # a passage being written when killed is only a hidden temporary file, never a p*.npz
    assert all(p.name.startswith(".") for p in ens.glob("*tmp*"))
    store = EnsembleStore(ens, {"case": "kill"})
    task = functools.partial(standin_passage, scen, duration=0.3, settle=0.1)
    r = run_ensemble(task, n, 11, store, kind="serial", progress=False)
    done_before = sorted(int(k[1:6]) for k in before)
    assert r.reused == done_before
    assert sorted(r.computed) == sorted(set(range(n)) - set(done_before))
    assert {k: _digest(ens / k) for k in before} == before  # nothing rewritten
    seeds = passage_seeds(11, n)
    for rec in r.records:
        assert rec.seed == seeds[rec.index]
        ref = task(rec.index, rec.seed)
        assert np.allclose(load_record(store.path(rec.index)).wheel["Q"], ref.wheel["Q"])


def test_sigterm_ends_the_workers(tmp_path):
    """SIGTERM to the parent only (as a batch system sends it): it exits 143, no worker survives."""
    psutil = pytest.importorskip("psutil")
    script = textwrap.dedent(f"""
        import functools, signal, sys
        sys.path.insert(0, {str(HERE)!r})
        import frequency
        from railmbs_cli.main import Terminated, on_sigterm
        from standin import standin_passage
        from validation.ensemble import EnsembleStore, run_ensemble
        if __name__ == "__main__":
            signal.signal(signal.SIGTERM, on_sigterm)
            sc = frequency.load_scenario("one_axle_uic60")
            task = functools.partial(standin_passage, sc, duration=0.3, settle=0.1, sleep=30.0)
            store = EnsembleStore({str(tmp_path / 'ens')!r}, {{"case": "term"}})
            try:
                run_ensemble(task, 6, 11, store, kind="process", workers=2, progress=False)
            except Terminated:
                sys.exit(143)
    """)
    (tmp_path / "run.py").write_text(script)
    proc = subprocess.Popen([sys.executable, str(tmp_path / "run.py")], cwd=tmp_path,
                            start_new_session=True)
    try:
        parent = psutil.Process(proc.pid)
        t0 = time.time()
        while len(parent.children(recursive=True)) < 2:  # the pool's workers have started
            assert proc.poll() is None and time.time() - t0 < 120
            time.sleep(0.1)
        time.sleep(2.0)  # the workers are inside their 30 s passages
        workers = parent.children(recursive=True)
        proc.send_signal(signal.SIGTERM)
        assert proc.wait(timeout=20) == 143  # not after the 30 s passages
        gone, alive = psutil.wait_procs(workers, timeout=10)
        assert not alive, alive
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)


def test_dask_local_cluster_gives_the_same_passages(tmp_path, scen):
    """The Dask executor runs the same code path and gives identical passages."""
    pytest.importorskip("distributed")
    with make_executor("dask", workers=2) as (ex, label):
        assert label.startswith("dask-local")
        r = run_ensemble(_task(scen), 3, 5, EnsembleStore(tmp_path / "d", {}), executor=ex,
                         progress=False)
    s = run_ensemble(_task(scen), 3, 5, EnsembleStore(tmp_path / "s", {}), kind="serial",
                     progress=False)
    for a, b in zip(r.records, s.records):
        assert np.array_equal(a.wheel["Q"], b.wheel["Q"])


def test_scheduler_address_path(tmp_path, scen):
    """``--scheduler ADDRESS``: the executor of a running Dask scheduler."""
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as cluster:
        with make_executor(scheduler=cluster.scheduler_address) as (ex, label):
            assert label.startswith("dask:")
            r = run_ensemble(_task(scen), 2, 9, EnsembleStore(tmp_path, {}), executor=ex,
                             progress=False)
    assert r.computed == [0, 1] and not r.failed
