"""``railmbs simulate`` end to end: files, summary content, error exit codes."""
from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import exudyn  # noqa: F401  (a missing Exudyn must fail these tests, not skip them)
import numpy as np
import pytest
import xarray as xr

from railmbs_cli.main import main

FAST = ["--set", "simulation.evaluation_length=2.0", "--set", "simulation.settle_length=1.0",
        "--set", "simulation.end_zone_length=3.0", "--set", "simulation.end_margin=2.0"]


def test_simulate_writes_outputs(tmp_path, capsys):
    out = tmp_path / "run"
    rc = main(["simulate", "one_axle_uic60", "-o", str(out), "--seed", "7", "--no-progress",
               "--defect", "wheel_flat:length=0.04", *FAST])
    assert rc == 0
    for f in ("passage.nc", "wheels.csv", "sleepers.csv", "summary.json", "force_history.png",
              "force_psd.png", "sleeper_passage.png"):
        assert (out / f).is_file(), f
    s = json.loads((out / "summary.json").read_text())
    assert s["run"]["seed"] == 7 and s["run"]["contact"] == "hertz"
    assert len(s["sigma"]["Q"]["per_wheel"]) == 1 and s["sigma"]["Q"]["per_wheel"][0] > 0
    assert "loss_fraction" in s["contact"]
    ds = xr.open_dataset(out / "passage.nc")
    assert set(["Q", "v1", "Q1", "v2", "Q2", "z", "sleeper_Q1", "sleeper_a2"]) <= set(ds)
    assert ds["Q"].attrs["units"] == "N"
    assert np.isclose(float(ds["Q"].isel(time=0, wheel=0)), s["static_loads_N"][0], rtol=1e-6)
    ds.close()
    assert "sigma Q" in capsys.readouterr().out


def test_simulate_same_seed_same_result(tmp_path):
    a, b = tmp_path / "a", tmp_path / "b"
    for d in (a, b):
        assert main(["simulate", "one_axle_uic60", "-o", str(d), "--seed", "3", "--no-progress",
                     "--no-figures", "--contact", "linear", *FAST]) == 0
    sa = json.loads((a / "summary.json").read_text())["sigma"]["Q"]["per_wheel"]
    sb = json.loads((b / "summary.json").read_text())["sigma"]["Q"]["per_wheel"]
    assert sa == sb


def test_simulate_bad_input_exits_2(tmp_path, capsys):
    rc = main(["simulate", "one_axle_uic60", "-o", str(tmp_path), "--no-progress",
               "--defect", "wheel_flat:length=2.0", *FAST])
    assert rc == 2
    err = capsys.readouterr().err
    assert "wheel flat length 2 m is impossible" in err and err.count("\n") == 1
    rc = main(["simulate", "one_axle_uic60", "-o", str(tmp_path), "--no-progress",
               "--set", "simulation.time_step=0.01"])
    assert rc == 2
    rc = main(["simulate", "one_axle_uic60", "-o", str(tmp_path), "--no-progress",
               "--set", "simulation.track_length=5"])
    assert rc == 2


@pytest.mark.parametrize("sig, code, text", [(signal.SIGINT, 130, "interrupted"),
                                             (signal.SIGTERM, 143, "terminated (SIGTERM)")])
def test_interrupted_simulate_prints_one_line(tmp_path, sig, code, text):
    """Ctrl-C or SIGTERM during the time integration: one line, exit 130/143, no files."""
    proc = subprocess.Popen(
        [sys.executable, "-m", "railmbs_cli.main", "simulate", "-o", "sim", "--no-progress",
         "--no-figures", "--set", "simulation.evaluation_length=400"],
        cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        env={**os.environ, "PYTHONPATH": str(Path(__file__).resolve().parents[1])})
    time.sleep(8.0)  # inside the time integration (the static solve takes ~1 s)
    proc.send_signal(sig)
    out, err = proc.communicate(timeout=120)
    assert proc.returncode == code, err[-2000:]
    assert err.strip() == f"railmbs simulate: {text}"
    assert not any((tmp_path / "sim").iterdir())
