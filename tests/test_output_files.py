"""Output files of every command: one naming, units, schema version, provenance, strict JSON.

One wheel naming in the frequency and the time domain, units from the quantity registry in every
CSV header, ``schema_version`` and provenance in every file, strict JSON (RFC 8259: no bare
``Infinity``/``NaN``).
"""
from __future__ import annotations

import json
import math
import re
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from frequency import load_scenario, solve
from frequency.outputs import (
    SCHEMA_VERSION,
    NonFiniteJSON,
    dumps,
    loads_strict,
    to_jsonable,
    write_csv,
)
from frequency.quantities import COMPARED, QUANTITIES, psd_unit, unit, wheel_column
from railmbs.results import TimeResult
from railmbs_cli.main import main


#: short passage (settle 1 m, evaluate 1 m): the files, not the statistics, are tested
FAST = ["simulation.evaluation_length=1.0", "simulation.settle_length=1.0",
        "simulation.end_zone_length=3.0", "simulation.end_margin=2.0"]
COLUMN = re.compile(r"^(?P<label>.+) \[(?P<unit>[^\]]+)\]$")
PER = re.compile(r"^(?P<q>.+)_(?P<where>[ws])(?P<i>\d+)$")


def strict_json(path: Path) -> dict:
    """The file parsed by the strict parser (raises on Infinity/NaN)."""
    return loads_strict(path.read_text())


def check_provenance(s: dict, cli: bool = True) -> None:
    """schema_version and the provenance block of a JSON summary."""
    assert s["schema_version"] == SCHEMA_VERSION
    assert s["code_version"].startswith("0.")
    assert isinstance(s["overrides"], list) and "scenario_source" in s
    assert "resolved_scenario" in s and "created_utc" in s
    if cli:
        assert s["command_line"].startswith("railmbs ")


def check_csv(path: Path, kind: str = "value") -> list[str]:
    """Check the header of a CSV and return its labels without units.

    Every column has a [unit]; a per-wheel/sleeper column of a registry quantity has the registry
    unit (``kind="psd"``: its PSD unit).
    """
    header = path.read_text().splitlines()[0].split(",")
    labels = []
    for col in header:
        m = COLUMN.match(col)
        assert m, f"{path.name}: column {col!r} without a [unit]"
        labels.append(m["label"])
        per = PER.match(m["label"])
        if per and per["q"] in QUANTITIES:
            want = unit(per["q"]) if kind == "value" else psd_unit(unit(per["q"]))
            assert m["unit"] == want, (path.name, col)
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    assert data.shape[1] == len(header)
    return labels


def check_sidecar(summary: dict, folder: Path) -> None:
    """``files`` of the summary lists every CSV of the folder with its header."""
    for csv in folder.glob("*.csv"):
        assert summary["files"][csv.name]["columns"] == csv.read_text().splitlines()[0].split(",")


def test_fd_and_td_outputs_align_by_wheel_and_quantity(tmp_path):
    """Same scenario in both domains: the outputs align by wheel and quantity.

    The datasets share the wheel coordinate, quantity names and units (xarray aligns them
    exactly); the CSV columns carry the same labels and registry units; both summaries have the
    same sigma layout.
    """
    from railmbs.simulate import simulate

    sc = load_scenario("two_axle_uic60", FAST + ["frequency.count=64"])
    fd, td = solve(sc), simulate(sc, seed=1, contact="linear", progress=False)
    a, b = fd.to_xarray(), td.to_xarray()
    assert list(a["wheel"].values) == list(b["wheel"].values) == [1, 2]
    for q in COMPARED:
        x, y = xr.align(a[f"sigma_{q}"], b[f"sigma_{q}"], join="exact")
        assert x.attrs["units"] == y.attrs["units"] == unit(q)
        assert np.all(np.isfinite((x - y).values))
        assert b[q].attrs["units"] == unit(q)
        assert a[f"psd_{q}"].attrs["units"] == psd_unit(unit(q))
    np.testing.assert_allclose(a["wheel_position"].values, b["wheel_position"].values)
    np.testing.assert_allclose(a["static_load"].values, b["static_load"].values)
    assert a.attrs["schema_version"] == b.attrs["schema_version"] == SCHEMA_VERSION

    fd.write(tmp_path / "fd", figures=False)
    td.save(tmp_path / "td", figures=False)
    fd_labels = set(check_csv(tmp_path / "fd" / "psd.csv", "psd"))
    td_labels = set(check_csv(tmp_path / "td" / "wheels.csv"))
    check_csv(tmp_path / "td" / "sleepers.csv")
    shared = {wheel_column(q, i).split(" [")[0] for q in COMPARED for i in (1, 2)}
    assert shared <= fd_labels and shared <= td_labels
    sf = strict_json(tmp_path / "fd" / "summary.json")
    st = strict_json(tmp_path / "td" / "summary.json")
    for s in (sf, st):
        check_provenance(s, cli=False)
        assert s["wheel"] == [1, 2]
        assert s["resolved_scenario"]["name"] == "two_axle_uic60"
        assert s["overrides"] == FAST + ["frequency.count=64"]
    for q in COMPARED:
        assert sf["sigma"][q]["unit"] == st["sigma"][q]["unit"] == unit(q)
        assert len(sf["sigma"][q]["per_wheel"]) == len(st["sigma"][q]["per_wheel"]) == 2
        assert st["sigma"][q]["per_wheel"] == pytest.approx(b[f"sigma_{q}"].values.tolist())
    check_sidecar(sf, tmp_path / "fd")
    check_sidecar(st, tmp_path / "td")
    with xr.open_dataset(tmp_path / "td" / "passage.nc") as ds:
        assert ds.attrs["schema_version"] == SCHEMA_VERSION
        assert list(ds["wheel"].values) == [1, 2]


def test_every_command_writes_strict_json_with_provenance(tmp_path):
    """Frf, sweep, simulate, ground and ground-frf through the CLI: strict JSON, provenance.

    Every JSON strict-parses and carries schema_version and provenance; every CSV has units;
    every netCDF file has schema_version.
    """
    from ground_synthetic import halfspace_records

    small = ["--set", "frequency.count=48"]
    runs = {
        "frf": ["frf", "one_axle_uic60", *small, "--no-figures"],
        "sweep": ["sweep", "one_axle_uic60", *small, "--param", "speed=15,25"],
        "simulate": ["simulate", "one_axle_uic60", "--seed", "2", "--contact", "linear",
                     "--no-progress", "--no-figures",
                     *[a for o in FAST for a in ("--set", o)]],
        "ground": ["ground", *small, "--set", "ground.max_hz=60.0",
                   "--set", "ground.distances=[8.0]", "--no-figures"],
    }
    for name, argv in runs.items():
        assert main([*argv, "-o", str(tmp_path / name)]) == 0, name
    (x, y), fs = halfspace_records(250.0, 1 / 3, 0.025, (8.0, 24.0), 0.01, seed=4,
                                   duration=20.0)
    t = np.arange(x.size) / fs
    for fname, rec in (("near.csv", x), ("far.csv", y)):
        np.savetxt(tmp_path / fname, np.column_stack([t, rec]), delimiter=",",
                   header="time,vel", comments="")
    assert main(["ground-frf", str(tmp_path / "near.csv"), str(tmp_path / "far.csv"),
                 "--distances", "8", "24", "--density", "1900", "--no-figures",
                 "-o", str(tmp_path / "ground-frf")]) == 0
    for name in (*runs, "ground-frf"):
        folder = tmp_path / name
        s = strict_json(folder / "summary.json")
        check_provenance(s)
        assert s["command_line"].split()[1] == name
        check_sidecar(s, folder)
        for csv in folder.glob("*.csv"):
            check_csv(csv, "psd" if csv.name == "psd.csv" else "value")
        for nc in folder.glob("*.nc"):
            with xr.open_dataset(nc) as ds:
                assert ds.attrs["schema_version"] == SCHEMA_VERSION, nc
    assert strict_json(tmp_path / "frf" / "summary.json")["overrides"] == ["frequency.count=48"]
    sweep = strict_json(tmp_path / "sweep" / "summary.json")
    assert sweep["parameters"] == {"speed": [15, 25]}
    header = (tmp_path / "sweep" / "sweep.csv").read_text().splitlines()[0].split(",")
    assert header[:2] == ["speed [m/s]", "wheel [-]"] and "sigma_Q [N]" in header
    assert strict_json(tmp_path / "ground-frf" / "summary.json")["resolved_scenario"] is None
    # with --scenario the fit's density and Poisson ratio come from it: it is recorded
    assert main(["ground-frf", str(tmp_path / "near.csv"), str(tmp_path / "far.csv"),
                 "--distances", "8", "24", "--scenario", "skoda_e699_r65_sb8",
                 "--set", "ground.density=1850", "--no-figures",
                 "-o", str(tmp_path / "ground-frf-sc")]) == 0
    s = strict_json(tmp_path / "ground-frf-sc" / "summary.json")
    assert s["resolved_scenario"]["name"] == "skoda_e699_r65_sb8"
    assert s["resolved_scenario"]["ground"]["density"] == 1850
    assert s["overrides"] == ["ground.density=1850"]


def test_strict_json_writes_null_for_non_finite_and_the_parser_refuses_constants():
    data = {"a": math.inf, "b": [np.float64(-np.inf), np.nan, np.int64(3)],
            "c": np.array([1.0, np.inf]), "d": np.bool_(True), "e": Path("x/y")}
    text = dumps(data)
    assert loads_strict(text) == {"a": None, "b": [None, None, 3], "c": [1.0, None], "d": True,
                                  "e": "x/y"}
    assert to_jsonable(np.float32(0.5)) == 0.5
    with pytest.raises(NonFiniteJSON):
        loads_strict('{"x": Infinity}')
    with pytest.raises(NonFiniteJSON):
        loads_strict(json.dumps({"x": float("nan")}))  # what json.dumps writes by default


def test_csv_writer_refuses_a_column_without_unit(tmp_path):
    write_csv(tmp_path / "ok.csv", {"f [Hz]": [1.0, 2.0], "Q_w1 [N]": [3.0, 4.0]})
    assert (tmp_path / "ok.csv").read_text().splitlines()[0] == "f [Hz],Q_w1 [N]"
    with pytest.raises(ValueError, match="without a \\[unit\\]: f_hz"):
        write_csv(tmp_path / "bad.csv", {"f_hz": [1.0]})


def test_registry_units_and_psd_units():
    assert unit("Q") == "N" and unit("M1") == "N m" and unit("a2") == "m/s^2"
    assert psd_unit("N") == "N^2/Hz" and psd_unit("N m") == "(N m)^2/Hz"
    assert psd_unit("m/s^2") == "(m/s^2)^2/Hz"
    assert wheel_column("Q1", 2) == "Q1_w2 [N]"
    assert set(COMPARED) <= set(QUANTITIES)
    with pytest.raises(KeyError, match="unknown quantity 'X'"):
        unit("X")


def _record(**kw):
    t = np.arange(0.0, 1.0, 1e-3)
    base = dict(t=t, t_eval=0.5, wheel={"Q": np.ones((t.size, 1))},
                wheel_positions=np.zeros(1), static_loads=np.ones(1))
    return TimeResult(**{**base, **kw})


def test_time_result_speed_is_required_and_typed(tmp_path):
    """The speed of a passage is a required number [m/s], kept through its npz file."""
    with pytest.raises(TypeError):
        _record()
    with pytest.raises(ValueError, match="speed = nan m/s"):
        _record(speed=float("nan"))
    with pytest.raises(TypeError, match="a number"):
        _record(speed="20")
    rec = _record(speed=20.0, index=3, seed=12345678901234567890)
    back = TimeResult.load_npz(rec.save_npz(tmp_path / "p.npz"))
    assert back.speed == 20.0 and back.index == 3 and back.seed == 12345678901234567890
    assert np.array_equal(back.window, rec.window)
    assert int(np.count_nonzero(rec.window)) == 500 and rec.duration == pytest.approx(0.5)
    meta = json.loads(str(np.load(tmp_path / "p.npz")["meta"]))
    assert meta["schema_version"] == SCHEMA_VERSION


def test_scenario_origin_is_recorded_and_not_compared():
    """load_scenario records file and overrides for the provenance; equality ignores them."""
    from frequency.scenario import read_toml, resolve_scenario_path, scenario_from_dict

    a = load_scenario("one_axle_uic60", ["speed=11"])
    assert a.origin["overrides"] == ["speed=11"]
    assert a.origin["source"].endswith("one_axle_uic60.toml")
    assert a.model_copy().origin == a.origin
    path = resolve_scenario_path("one_axle_uic60")
    b = scenario_from_dict({**read_toml(path), "speed": 11})
    assert b.origin == {} and a == b
