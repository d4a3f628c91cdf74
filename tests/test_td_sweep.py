"""Time-domain sweeps (``sweep.run = "simulate" | "linearity"``): seeds, executors, resumption.

References: the point seed is recomputed here from its definition (SHA-256 of the point's values
as the spawn key of ``numpy.random.SeedSequence``), and each point's values are compared with a
passage run directly by :func:`validation.passages.td_passage` with the seed the sweep states.
"""
import hashlib
import json
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from frequency.formatting import plural
from frequency.scenario import (
    ScenarioError,
    apply_overrides,
    bundled_dir,
    read_toml,
    scenario_from_dict,
)
from frequency.sweep import run_sweep
from railmbs_cli.main import main
from validation.ensemble import make_executor
from validation.passages import td_passage
from validation.sweep import point_seed, run_td_sweep

#: a short one-axle run (about 0.1 s per passage)
SHORT = ["simulation.evaluation_length=1.0", "simulation.settle_length=1.0",
         "simulation.end_zone_length=3.0", "simulation.end_margin=2.0"]


def _data(*extra):
    return apply_overrides(read_toml(bundled_dir() / "one_axle_uic60.toml"), SHORT + list(extra))


def _same(a, b):
    """Equal data and coordinates (attributes other than the provenance JSON too)."""
    xr.testing.assert_identical(a.drop_attrs(), b.drop_attrs())
    for k in set(a.attrs) | set(b.attrs):
        if k != "summary_json":
            assert a.attrs[k] == b.attrs[k], k


_CALLS = {"n": 0, "stop_at": None}


def counting_passage(scenario, index, seed, **kw):
    """td_passage that counts its calls and raises KeyboardInterrupt at call ``stop_at``."""
    _CALLS["n"] += 1
    if _CALLS["stop_at"] is not None and _CALLS["n"] >= _CALLS["stop_at"]:
        raise KeyboardInterrupt
    return td_passage(scenario, index, seed, **kw)


def test_point_seed_is_the_stated_seed_sequence_child():
    """Point seed: SeedSequence(sweep seed, spawn_key = SHA-256 words of the values)."""
    assign = {"speed": 20.0, "roughness.amplitude_scale": 2}
    text = json.dumps({"roughness.amplitude_scale": 2.0, "speed": 20.0})
    digest = hashlib.sha256(text.encode()).digest()
    key = (int.from_bytes(digest[:4], "little"), int.from_bytes(digest[4:8], "little"))
    ref = int(np.random.SeedSequence(7, spawn_key=key).generate_state(1, np.uint64)[0]) >> 1
    assert point_seed(7, assign) == ref
    assert point_seed(7, dict(reversed(list(assign.items())))) == ref  # key order irrelevant
    assert point_seed(7, {"speed": 20, "roughness.amplitude_scale": 2.0}) == ref  # 20 = 20.0
    assert point_seed(7, {"a": True}) != point_seed(7, {"a": 1.0})
    assert point_seed(8, assign) != ref and point_seed(7, {"speed": 21.0}) != ref
    assert point_seed(7, assign, common=True) == 7


def test_td_sweep_serial_and_process_identical_and_reproduced_by_a_passage(tmp_path):
    """2 points x 1 passage: serial = process pool; each point = td_passage at its seed."""
    d = _data('sweep.run="simulate"', 'simulation.contact="hertz"')
    params = {"speed": [20.0, 30.0]}
    ser = run_td_sweep(d, tmp_path / "serial", params)
    with make_executor("process", 2) as (ex, label):
        par = run_td_sweep(d, tmp_path / "pool", params, executor=ex, executor_label=label)
    assert ser.computed == par.computed == [0, 1] and not ser.reused and not ser.failed
    _same(ser.dataset, par.dataset)
    summary = json.loads(ser.dataset.attrs["summary_json"])
    for i, v in enumerate(params["speed"]):
        case = summary["cases"][i]
        assert case["point_seed"] == int(ser.dataset.point_seed[i])
        assert case["point_seed"] == point_seed(0, {"speed": v})
        sc = scenario_from_dict(apply_overrides(d, [f"speed={v}"]))
        rec = td_passage(sc, 0, case["passage_seeds"][0], contact="hertz")
        np.testing.assert_allclose(ser.dataset.sigma_Q.values[i], rec.sigma("Q"), rtol=1e-12)
        np.testing.assert_allclose(ser.dataset.Q_max.values[i],
                                   rec.wheel["Q"][rec.window].max(axis=0), rtol=1e-12)
    assert ser.dataset.sigma_Q.attrs["units"] == "N" and list(ser.dataset.wheel.values) == [1]


def test_interrupted_sweep_resumes_with_the_missing_points_only(tmp_path):
    """Interrupted at the 2nd of 3 points: the rerun computes 2 (counted), result as fresh."""
    d = _data('sweep.run="simulate"')
    params = {"speed": [15.0, 20.0, 25.0]}
    _CALLS.update(n=0, stop_at=2)
    with pytest.raises(KeyboardInterrupt):
        run_td_sweep(d, tmp_path / "a", params, passage_fn=counting_passage)
    assert len(list((tmp_path / "a" / "points").glob("*.json"))) == 1
    _CALLS.update(n=0, stop_at=None)
    again = run_td_sweep(d, tmp_path / "a", params, passage_fn=counting_passage)
    assert (again.reused, again.computed, _CALLS["n"]) == ([0], [1, 2], 2)
    fresh = run_td_sweep(d, tmp_path / "b", params, passage_fn=counting_passage)
    _same(again.dataset, fresh.dataset)
    # a third run computes nothing; a removed point file is the only one computed again
    _CALLS["n"] = 0
    assert run_td_sweep(d, tmp_path / "a", params, passage_fn=counting_passage).computed == []
    assert _CALLS["n"] == 0
    victim = json.loads(again.dataset.attrs["summary_json"])["cases"][1]["hash"]
    (tmp_path / "a" / "points" / f"{victim}.json").unlink()
    assert run_td_sweep(d, tmp_path / "a", params, passage_fn=counting_passage).computed == [1]
    # a corrupt point file is computed again (with a warning), not read
    (tmp_path / "a" / "points" / f"{victim}.json").write_text("{not json")
    assert run_td_sweep(d, tmp_path / "a", params, passage_fn=counting_passage).computed == [1]


def test_changed_definition_recomputes_and_added_points_keep_their_seeds(tmp_path):
    """Another track (or contact) recomputes every point; an added value only the new one."""
    d = _data('sweep.run="simulate"')
    params = {"speed": [15.0, 20.0]}
    first = run_td_sweep(d, tmp_path, params)
    changed = run_td_sweep(apply_overrides(d, ["track.railpad.stiffness=3e8"]), tmp_path, params)
    assert (changed.computed, changed.reused) == ([0, 1], [])
    assert not np.allclose(changed.dataset.sigma_Q, first.dataset.sigma_Q)
    other = run_td_sweep(apply_overrides(d, ['simulation.contact="linear"']), tmp_path, params)
    assert other.computed == [0, 1]
    more = run_td_sweep(d, tmp_path, {"speed": [15.0, 17.5, 20.0]})
    assert (more.computed, more.reused) == ([1], [0, 2])
    np.testing.assert_array_equal(more.dataset.sigma_Q.sel(speed=[15.0, 20.0]),
                                  first.dataset.sigma_Q)
    # more passages per point: another definition as well
    assert run_td_sweep(apply_overrides(d, ["sweep.passages=2"]), tmp_path, params).computed \
        == [0, 1]


def test_linearity_sweep_pairs_hertz_and_linear_over_a_wheel_flat(tmp_path):
    """Wheel-flat length sweep: linear part = a simulate sweep with linear contact; ratio."""
    flat = ['simulation.defects=[{kind="wheel_flat", length=0.03}]']
    d = _data('sweep.run="linearity"', "sweep.passages=2", *flat)
    params = {"simulation.defects.0.length": [0.02, 0.06]}
    lin = run_td_sweep(d, tmp_path / "lin", params).dataset
    sim = run_td_sweep(_data('sweep.run="simulate"', "sweep.passages=2",
                             'simulation.contact="linear"', *flat), tmp_path / "sim",
                       params).dataset
    np.testing.assert_array_equal(lin.sigma_Q_linear.values, sim.sigma_Q.values)
    np.testing.assert_allclose(lin.hertz_over_linear, lin.sigma_Q_hertz / lin.sigma_Q_linear,
                               rtol=1e-15)
    assert lin.coords["simulation__defects__0__length"].attrs["units"] == "m"
    # the longer flat hits harder (impact force grows with the flat's depth, ~ length^2)
    assert float(lin.Q_max_hertz[1, 0]) > float(lin.Q_max_hertz[0, 0])
    assert float(lin.Q_max_linear[1, 0]) > float(lin.Q_max_linear[0, 0])


def test_fd_run_sweep_refuses_a_time_domain_run_and_back():
    with pytest.raises(ScenarioError, match="sweep.run = 'simulate'"):
        run_sweep(_data('sweep.run="simulate"'), {"speed": [20.0]})
    with pytest.raises(ScenarioError, match="sweep.run = 'frf'"):
        run_td_sweep(_data(), "unused", {"speed": [20.0]})


def _cli(argv, capsys):
    capsys.readouterr()
    try:
        rc = main(argv)
    except SystemExit as exc:  # argparse: usage, then one error line
        rc = int(exc.code or 0)
    out = capsys.readouterr()
    return rc, out.out, [ln for ln in out.err.splitlines() if ln.strip()]


def test_cli_td_sweep_table_files_and_resume(tmp_path, capsys):
    """``--run linearity``: table of the Hertz/linear ratio, sweep.nc, a rerun reuses both."""
    argv = ["sweep", "one_axle_uic60", "--run", "linearity", "--param", "speed=20,30",
            "-o", str(tmp_path)] + [a for s in SHORT for a in ("--set", s)]
    rc, out, _ = _cli(argv, capsys)
    assert rc == 0 and "hertz_over_linear of wheel 1 [-]" in out and "2 cases computed" in out
    for f in ("sweep.nc", "sweep.csv", "summary.json", "sweep_sigma.png"):
        assert (tmp_path / f).is_file()
    with xr.open_dataset(tmp_path / "sweep.nc") as ds:
        first = ds.load()
    assert first.attrs["run"] == "linearity" and first.sigma_Q_hertz.attrs["units"] == "N"
    rc, out, _ = _cli(argv, capsys)
    assert rc == 0 and "0 cases computed, 2 reused" in out
    with xr.open_dataset(tmp_path / "sweep.nc") as ds:
        _same(first, ds.load())


@pytest.mark.parametrize("extra, needle", [
    (["--set", 'sweep.run="transient"'], "sweep.run"),
    (["--set", "sweep.passages=0"], "sweep.passages"),
    (["--set", "sweep.seed=-1"], "sweep.seed"),
    (["--set", 'sweep.seeds="random"'], "sweep.seeds"),
    (["--run", "simulate", "--param", "simulation.defects.0.length=0.02"], "defects"),
    (["--run", "simulate", "--param", "speed=20,-5"], "speed"),
    (["--run", "simulate", "--param", "sweep.passages=1,2"], "sweep"),
    (["--passages", "0"], "--passages"),
    (["--passages", "2"], "--passages 2: time-domain cases only"),
    (["--run", "transient"], "--run"),
])
def test_cli_bad_sweep_keys_exit_2_with_one_line(tmp_path, capsys, extra, needle):
    rc, _, err = _cli(["sweep", "one_axle_uic60", "--param", "speed=20,30", "-o",
                       str(tmp_path)] + extra, capsys)
    assert rc == 2
    assert [ln for ln in err if not ln.startswith(("usage:", " "))] == err[-1:]
    assert needle in err[-1] and "Traceback" not in err[-1]
    assert not (tmp_path / "sweep.nc").exists()


def test_unreachable_scheduler_fails_fast_with_one_line(tmp_path, capsys, monkeypatch):
    """An address nobody listens on: one line naming it and the timeout, exit 2."""
    import socket

    from validation import ensemble

    pytest.importorskip("distributed")
    monkeypatch.setattr(ensemble, "SCHEDULER_CONNECT_TIMEOUT", 1.0)
    with socket.socket() as s:  # a free port, closed again: nobody listens there
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    address = f"tcp://127.0.0.1:{port}"
    for cmd in (["sweep", "one_axle_uic60", "--param", "speed=20,30"],
                ["sweep", "one_axle_uic60", "--run", "simulate", "--param", "speed=20,30"]):
        rc, _, err = _cli(cmd + ["--scheduler", address, "-o", str(tmp_path)], capsys)
        assert rc == 2 and len(err) == 1, err
        assert f"--scheduler {address}: no Dask scheduler answered within 1 s" in err[0]


def failing_passage(scenario, index, seed, **kw):
    """td_passage that fails at 20 m/s while ``_CALLS["fail"]`` is set."""
    _CALLS["n"] += 1
    if _CALLS.get("fail") and scenario.speed_ms == 20.0:
        raise ValueError("solver diverged (stand-in)")
    return td_passage(scenario, index, seed, **kw)


def test_failed_point_is_nan_reported_and_computed_on_the_rerun(tmp_path, capsys):
    d = _data('sweep.run="simulate"')
    params = {"speed": [15.0, 20.0, 25.0]}
    _CALLS.update(n=0, fail=True)
    part = run_td_sweep(d, tmp_path, params, passage_fn=failing_passage)
    assert part.computed == [0, 2] and list(part.failed) == [1]
    assert "solver diverged" in part.failed[1]
    assert np.isnan(part.dataset.sigma_Q.values[1]).all()
    assert np.isfinite(part.dataset.sigma_Q.values[[0, 2]]).all()
    _CALLS.update(n=0, fail=False)
    rest = run_td_sweep(d, tmp_path, params, passage_fn=failing_passage)
    assert (rest.computed, rest.reused, _CALLS["n"]) == ([1], [0, 2], 1)
    np.testing.assert_array_equal(rest.dataset.sigma_Q.values[[0, 2]],
                                  part.dataset.sigma_Q.values[[0, 2]])
    # a point file of another code version is reused, with a warning naming it
    key = json.loads(rest.dataset.attrs["summary_json"])["cases"][0]["hash"]
    path = tmp_path / "points" / f"{key}.json"
    content = json.loads(path.read_text())
    path.write_text(json.dumps({**content, "code_version": "0.0.1+gold"}))
    capsys.readouterr()
    again = run_td_sweep(d, tmp_path, params, passage_fn=failing_passage)
    assert again.computed == [] and "code version 0.0.1+gold" in capsys.readouterr().err


ROOT = Path(__file__).resolve().parents[1]


def _sweep_cmd(out, speeds):
    return [sys.executable, "-m", "railmbs_cli.main", "sweep", "one_axle_uic60", "--run",
            "simulate", "--param", f"speed={speeds}", "-o", str(out)] + \
        [a for s in SHORT for a in ("--set", s)]


@pytest.mark.slow
def test_killed_cli_sweep_resumes_with_the_missing_points(tmp_path, capsys):
    """SIGKILL after the first point file: the rerun computes exactly the points not on disk."""
    speeds = "10,12,14,16,18,20,22,24"
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    proc = subprocess.Popen(_sweep_cmd(tmp_path, speeds), env=env, cwd=ROOT,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    points = tmp_path / "points"
    t0 = time.monotonic()
    while not list(points.glob("*.json")) and time.monotonic() - t0 < 120:
        time.sleep(0.05)
    proc.kill()
    proc.wait()
    done = len(list(points.glob("*.json")))
    assert 1 <= done < 8 and not (tmp_path / "sweep.nc").exists()
    rc, out, _ = _cli(_sweep_cmd(tmp_path, speeds)[3:], capsys)
    assert rc == 0 and f"{plural(8 - done, 'case')} computed, {done} reused" in out
    rc, out, _ = _cli(_sweep_cmd(tmp_path / "fresh", speeds)[3:], capsys)
    with xr.open_dataset(tmp_path / "sweep.nc") as a, \
            xr.open_dataset(tmp_path / "fresh" / "sweep.nc") as b:
        _same(a.load(), b.load())


@pytest.mark.slow
def test_td_sweep_on_a_started_dask_cluster_equals_serial(tmp_path, capsys):
    """``dask scheduler`` + two ``dask worker`` processes: the sweep of the serial run."""
    from dask_cluster import started_cluster

    with started_cluster(tmp_path, [ROOT]) as addr:
        argv = _sweep_cmd(tmp_path / "dask", "15,20,25")[3:] + ["--scheduler", addr]
        rc, out, _ = _cli(argv, capsys)
        assert rc == 0 and "3 cases computed" in out
    rc, _, _ = _cli(_sweep_cmd(tmp_path / "serial", "15,20,25")[3:], capsys)
    assert rc == 0
    with xr.open_dataset(tmp_path / "serial" / "sweep.nc") as a, \
            xr.open_dataset(tmp_path / "dask" / "sweep.nc") as b:
        _same(a.load(), b.load())
    summary = json.loads((tmp_path / "dask" / "summary.json").read_text())
    assert summary["executor"] == f"dask:{addr}"


def test_zip_sweep_reuses_the_grid_points_it_shares(tmp_path):
    """Zip mode: a ``case`` dimension; its cases are grid points, so stored ones are reused."""
    d = _data('sweep.run="simulate"')
    grid = run_td_sweep(d, tmp_path, {"speed": [15.0, 20.0],
                                      "roughness.amplitude_scale": [1.0, 2.0]}).dataset
    zipped = run_td_sweep(d, tmp_path, {"speed": [15.0, 20.0],
                                        "roughness.amplitude_scale": [1.0, 2.0]}, mode="zip")
    assert (zipped.computed, zipped.reused) == ([], [0, 1])
    ds = zipped.dataset
    assert ds.sigma_Q.dims == ("case", "wheel") and ds.attrs["mode"] == "zip"
    assert list(ds.speed.values) == [15.0, 20.0] and ds.speed.attrs["units"] == "m/s"
    for i in range(2):
        np.testing.assert_array_equal(ds.sigma_Q.values[i], grid.sigma_Q.values[i, i])
        assert int(ds.point_seed[i]) == int(grid.point_seed[i, i])
