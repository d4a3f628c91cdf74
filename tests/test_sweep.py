"""Parameter sweeps: grid/zip, validation of every case, agreement with single solves."""
import numpy as np
import pytest

from frequency import load_scenario, solve
from frequency.scenario import ScenarioError, bundled_dir, read_toml
from frequency.sweep import parse_param, run_sweep
from railmbs_cli.main import main


def _data():
    d = read_toml(bundled_dir() / "one_axle_uic60.toml")
    d["frequency"]["count"] = 128
    return d


def test_grid_sweep_from_file_matches_single_solves():
    ds = run_sweep(_data())
    assert ds["sigma_Q"].shape == (5, 3, 1)
    for k, v in ((3.5e8, 30.0), (6.0e7, 10.0)):
        sc = load_scenario("one_axle_uic60", ["frequency.count=128",
                                              f"track.railpad.stiffness={k}", f"speed={v}"])
        res = solve(sc)
        cell = ds.sel(track__railpad__stiffness=k, speed=v)
        assert float(cell["sigma_Q"][0]) == pytest.approx(res.sigma("Q")[0], rel=1e-12)
        assert float(cell["sigma_M1"][0]) == pytest.approx(res.sigma("M1")[0], rel=1e-12)
        assert float(cell["design_force"][0]) == pytest.approx(
            res.design_forces()["design_force_N"][0], rel=1e-12)
    assert np.all(np.isfinite(ds["sigma_Q"].values))


def test_zip_sweep_and_bad_case_named():
    ds = run_sweep(_data(), {"speed": [10.0, 20.0], "track.railpad.damping": [1e4, 5e4]}, "zip")
    assert ds["sigma_Q"].dims == ("case", "wheel") and ds.sizes["case"] == 2
    with pytest.raises(ScenarioError, match=r"sweep case speed=-1\.0.*speed"):
        run_sweep(_data(), {"speed": [10.0, -1.0]})
    with pytest.raises(ScenarioError, match="equal length"):
        run_sweep(_data(), {"speed": [10.0, 20.0], "track.railpad.damping": [1e4]}, "zip")


def test_parse_param_forms():
    assert parse_param("speed=10:30:3") == ("speed", [10.0, 20.0, 30.0])
    assert parse_param("track.support=continuous,discrete") == (
        "track.support", ["continuous", "discrete"])
    with pytest.raises(ScenarioError):
        parse_param("speed")


def test_sweep_cli_writes_files(tmp_path):
    out = tmp_path / "sw"
    rc = main(["sweep", "one_axle_uic60", "--param", "speed=15,25", "--set", "frequency.count=64",
               "-o", str(out)])
    assert rc == 0
    assert {"sweep.nc", "sweep.csv", "sweep_sigma.png"} <= {p.name for p in out.iterdir()}


def _same_sweep(a, b, differ=("created_utc",)):
    """Every variable, coordinate and attribute equal (summary: all but ``differ``)."""
    import json

    assert list(a.data_vars) == list(b.data_vars) and a.sizes == b.sizes
    for name in list(a.data_vars) + list(a.coords):
        assert np.array_equal(a[name].values, b[name].values), name
        assert a[name].attrs == b[name].attrs, name
    sa, sb = json.loads(a.attrs.pop("summary_json")), json.loads(b.attrs.pop("summary_json"))
    for key in differ:
        assert sa.pop(key) and sb.pop(key)
    assert sa == sb
    assert a.attrs == b.attrs


def _small():
    d = read_toml(bundled_dir() / "one_axle_uic60.toml")
    d["frequency"]["count"] = 256
    return d, {"track.railpad.stiffness": [6.0e7, 3.5e8], "speed": [10.0, 30.0]}


def test_process_pool_sweep_equals_serial_sweep():
    """A spawned process pool (one BLAS thread per worker) gives the serial sweep bit for bit."""
    from validation.ensemble import make_executor

    d, params = _small()
    serial = run_sweep(d, params)
    with make_executor("process", 2) as (ex, _):
        pooled = run_sweep(d, params, executor=ex)
    _same_sweep(serial, pooled)


def test_map_only_executor_keeps_case_order_and_bad_executor_refused():
    """An object with only ``.map`` is enough; results stay in case order (reversed work order)."""
    from frequency.sweep import solve_case

    class ReversedMap:  # solves the cases last to first, returns them in input order like map
        def map(self, fn, items):
            items = list(items)
            out = [fn(x) for x in reversed(items)]
            return iter(out[::-1])

    d, params = _small()
    _same_sweep(run_sweep(d, params), run_sweep(d, params, executor=ReversedMap()))
    assert solve_case.__module__ == "frequency.sweep"  # top level: picklable by reference
    with pytest.raises(TypeError, match="submit or a .map"):
        run_sweep(d, params, executor=object())


def test_sweep_cli_executor_options(tmp_path, capsys):
    """--executor/--workers/--scheduler parse; bad values exit 2 with one error line."""
    import xarray as xr

    from railmbs_cli.sweep_cmd import ExecutorOptionError, executor_kind

    assert executor_kind(None, None) == "serial"
    assert executor_kind("process", None) == "process"
    assert executor_kind(None, "tcp://h:8786") == "dask"
    assert executor_kind("dask", "tcp://h:8786") == "dask"
    for kind in ("serial", "process"):
        with pytest.raises(ExecutorOptionError, match="--scheduler tcp://h:8786: Dask only"):
            executor_kind(kind, "tcp://h:8786")

    base = ["sweep", "one_axle_uic60", "--param", "speed=15,25", "--set", "frequency.count=256"]
    for argv, needle in ((["--executor", "threads"], "--executor"),
                         (["--workers", "0"], "--workers"),
                         (["--executor", "process", "--scheduler", "tcp://h:8786"],
                          "--scheduler tcp://h:8786")):
        capsys.readouterr()
        try:
            rc = main(base + ["-o", str(tmp_path / "bad")] + argv)
        except SystemExit as exc:  # argparse: usage block, then one error line
            rc = int(exc.code or 0)
        lines = [ln for ln in capsys.readouterr().err.splitlines() if ln.strip()]
        assert rc == 2
        assert [ln for ln in lines if not ln.startswith(("usage:", " "))] == lines[-1:]
        assert needle in lines[-1] and "Traceback" not in lines[-1]
        assert not (tmp_path / "bad" / "sweep.nc").exists()

    assert main(base + ["-o", str(tmp_path / "serial")]) == 0
    assert main(base + ["-o", str(tmp_path / "pool"), "--executor", "process",
                        "--workers", "2"]) == 0
    with xr.open_dataset(tmp_path / "serial" / "sweep.nc") as a, \
            xr.open_dataset(tmp_path / "pool" / "sweep.nc") as b:
        _same_sweep(a.load(), b.load(), differ=("created_utc", "command_line"))


def test_sweep_cli_scheduler_runs_on_a_dask_cluster(tmp_path):
    """``--scheduler ADDRESS`` alone (implies dask) solves on a running cluster, as serial."""
    import xarray as xr

    distributed = pytest.importorskip("distributed")
    base = ["sweep", "one_axle_uic60", "--param", "speed=15,25", "--set", "frequency.count=256"]
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as cluster:
        assert main(base + ["-o", str(tmp_path / "dask"), "--scheduler",
                            cluster.scheduler_address]) == 0
    assert main(base + ["-o", str(tmp_path / "serial"), "--executor", "serial"]) == 0
    with xr.open_dataset(tmp_path / "serial" / "sweep.nc") as a, \
            xr.open_dataset(tmp_path / "dask" / "sweep.nc") as b:
        _same_sweep(a.load(), b.load(), differ=("created_utc", "command_line"))
