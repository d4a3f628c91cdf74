"""`railmbs frf` end to end: files, columns, netCDF round trip, clean failure."""
import json

import numpy as np
import pytest

from railmbs_cli.main import main


def test_frf_writes_every_output(tmp_path, capsys):
    out = tmp_path / "frf"
    rc = main(["frf", "-o", str(out), "--set", "frequency.count=256"])
    assert rc == 0
    names = {p.name for p in out.iterdir()}
    assert {"summary.json", "psd.csv", "receptance.csv", "results.nc", "rail_receptance.png",
            "sleeper_acceleration_psd.png", "wheel_force_psd.png"} <= names
    summary = json.loads((out / "summary.json").read_text())
    assert summary["static_wheel_loads_N"] == pytest.approx([93195.0] * 4, rel=1e-3)
    assert summary["sigma"]["Q"]["unit"] == "N"
    assert set(summary["modes_used"]) == {"rail", "sleeper"}
    header = (out / "psd.csv").read_text().splitlines()[0].split(",")
    assert header[:3] == ["f [Hz]", "Q_w1 [N^2/Hz]", "Q_w2 [N^2/Hz]"]
    assert "M2_centre_w4 [(N m)^2/Hz]" in header
    data = np.loadtxt(out / "psd.csv", delimiter=",", skiprows=1)
    f, psd_q1 = data[:, 0], data[:, 1]
    s = summary["sigma"]["Q"]["per_wheel"][0]
    # sigma is the converged quadrature (docs/frequency_model.md), not the trapezoid over the
    # 256-line output grid: that one is only an approximation of it
    assert np.sqrt(np.trapezoid(psd_q1, f)) == pytest.approx(s, rel=0.05)
    assert summary["sigma_quadrature"]["points"] > 256
    import xarray as xr

    ds = xr.open_dataset(out / "results.nc", engine="netcdf4", auto_complex=True)
    assert np.iscomplexobj(ds["frf_Q"].values) and ds["frf_Q"].attrs["units"] == "N/m"
    assert float(ds["sigma_Q"][0]) == pytest.approx(s)
    ds.close()
    assert "design force" in capsys.readouterr().out


def test_frf_bad_input_exits_2_and_writes_nothing(tmp_path, capsys):
    out = tmp_path / "bad"
    rc = main(["frf", "-o", str(out), "--set", "track.railpad.stiffness_per_length=-1"])
    assert rc == 2
    err = capsys.readouterr().err
    assert "track.railpad.stiffness_per_length" in err and "[N/m^2]" in err
    assert not out.exists()


def test_rigid_sleeper_has_no_sleeper_moments():
    from frequency import load_scenario, solve

    sc = load_scenario("one_axle_uic60", ["frequency.count=64"])
    res = solve(sc)
    assert "M2_seat" not in res.names and "M1" in res.names
    with pytest.raises(KeyError, match="available"):
        res.quantity("M2_seat")
