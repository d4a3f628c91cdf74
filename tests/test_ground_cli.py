"""``railmbs ground`` and ``railmbs ground-frf`` end to end (files, fits, errors)."""
from __future__ import annotations

import csv
import json
import re

import numpy as np
import pytest

from railmbs_cli.main import main
from test_ground_estimation import R1, R2, rayleigh_field


def _read_csv(path):
    with open(path) as fh:
        rows = list(csv.reader(fh))
    return rows[0], np.array(rows[1:], dtype=float)


def test_ground_command_default_scenario(tmp_path, capsys):
    """`railmbs ground` on the default scenario writes consistent files."""
    out = tmp_path / "g"
    code = main(["ground", "-o", str(out), "--set", "frequency.count=512",
                 "--set", "ground.max_hz=120.0", "--set", "ground.distances=[6.0, 30.0]"])
    assert code == 0
    for name in ("ground_frf.csv", "psd.csv", "third_octave.csv", "summary.json",
                 "ground_frf.png", "psd_velocity.png", "third_octave_velocity.png"):
        assert (out / name).is_file(), name
    s = json.loads((out / "summary.json").read_text())
    v = s["rms"]["velocity_m_s"]
    assert len(v) == 2 and v[0] > v[1] > 0
    lv = s["rms"]["velocity_level_dB_re_1e-9_m_s"]
    assert lv[0] == pytest.approx(20 * np.log10(v[0] / 1e-9))
    head, data = _read_csv(out / "psd.csv")
    assert head[0] == "f [Hz]" and data[:, 0].max() <= 120.0
    # velocity PSD column equals (2 pi f)^2 times the displacement PSD column
    iw, iv = head.index("S_w_6m [m^2/Hz]"), head.index("S_v_6m [(m/s)^2/Hz]")
    assert np.allclose(data[:, iv], (2 * np.pi * data[:, 0]) ** 2 * data[:, iw], rtol=1e-6)
    printed = capsys.readouterr().out
    assert "KB_eff [mm/s]" in printed and "critical speed" in printed
    m = s["moving_loads"]
    assert m["rayleigh_speed_m_s"] > m["critical_speed_m_s"] > m["speed_m_s"]
    # continuous support: no sleepers to pass, no sleeper-passing part
    assert m["parts"] == ["quasi_static", "dynamic", "total"] and "sleeper_passing" not in printed
    for part in ("quasi_static", "dynamic", "total"):
        assert len(m[f"{part}_kb_f_max_mm_s"]) == 2
    # uncorrelated parts: KB_eff^2 adds
    assert np.allclose(np.square(m["total_kb_eff_mm_s"]), np.square(m["quasi_static_kb_eff_mm_s"])
                       + np.square(m["dynamic_kb_eff_mm_s"]), rtol=1e-9)
    head, data = _read_csv(out / "moving_third_octave.csv")
    assert "Lv_total_6m [dB re 1e-9 m/s]" in head


def test_ground_carries_the_track_warnings(tmp_path, capsys):
    """A doubtful frequency-domain result warns in `railmbs ground` too (stderr and JSON)."""
    out = tmp_path / "g"
    code = main(["ground", "-o", str(out), "--set", "frequency.count=256",
                 "--set", "frequency.max_hz=100.0", "--set", "ground.max_hz=80.0",
                 "--set", "ground.distances=[8.0]", "--no-figures", "--no-moving"])
    assert code == 0
    err = capsys.readouterr().err
    assert re.search(r"^warning: roughness band runs to .* past frequency.max_hz = 100 Hz", err,
                     re.M)
    s = json.loads((out / "summary.json").read_text())
    assert any("past frequency.max_hz = 100 Hz" in w for w in s["warnings"])
    # and without the cause, no such warning
    main(["ground", "-o", str(tmp_path / "h"), "--set", "frequency.count=256",
          "--set", "ground.max_hz=80.0", "--set", "ground.distances=[8.0]", "--no-figures",
          "--no-moving"])
    assert "past frequency.max_hz" not in capsys.readouterr().err


def test_ground_command_errors(tmp_path, capsys):
    """Missing [ground] or invalid soil: exit code 2 with the cause."""
    assert main(["ground", "one_axle_uic60", "-o", str(tmp_path)]) == 2
    assert "no [ground] section" in capsys.readouterr().err
    assert main(["ground", "-o", str(tmp_path), "--set", "ground.poisson_ratio=0.3",
                 "--set", "ground.compression_wave_speed=400.0"]) == 2
    assert "exactly one of compression_wave_speed" in capsys.readouterr().err
    assert main(["ground", "-o", str(tmp_path), "--set", "ground.distances=[8.0, 4.0]"]) == 2
    assert "strictly increasing" in capsys.readouterr().err


def _write_pair(tmp_path, duration=120.0, snr=20.0):
    x, y = rayleigh_field([R1, R2], snr_db=snr, duration=duration)
    t = np.arange(x.data.size) / x.fs
    paths = []
    for name, rec in (("near.csv", x), ("far.csv", y)):
        p = tmp_path / name
        np.savetxt(p, np.column_stack([t, rec.data]), delimiter=",", header="time,acc",
                   comments="")
        paths.append(p)
    return paths


def _write_halfspace_pair(tmp_path, duration=40.0):
    """Near/far CSV records of a half-space point load (tests/ground_synthetic.py)."""
    from ground_synthetic import halfspace_records

    (x, y), fs = halfspace_records(250.0, 1 / 3, 0.025, (8.0, 24.0), 0.01, seed=4,
                                   duration=duration)
    t = np.arange(x.size) / fs
    paths = []
    for name, rec in (("near.csv", x), ("far.csv", y)):
        p = tmp_path / name
        np.savetxt(p, np.column_stack([t, rec]), delimiter=",", header="time,vel",
                   comments="")
        paths.append(p)
    return paths


def test_ground_frf_command_fits_synthetic_records(tmp_path, capsys):
    """`railmbs ground-frf` recovers c_R, zeta and n of a half-space from CSV records."""
    from ground_synthetic import rayleigh_ratio

    near, far = _write_halfspace_pair(tmp_path)
    out = tmp_path / "frf"
    code = main(["ground-frf", str(near), str(far), "--distances", "8", "24",
                 "--density", "1900", "-o", str(out)])
    assert code == 0
    s = json.loads((out / "summary.json").read_text())
    g = s["estimate"]
    assert g["speed"] == pytest.approx(250.0 * rayleigh_ratio(1 / 3), rel=0.01)
    assert g["damping_ratio"] == pytest.approx(0.025, rel=0.05)
    assert g["damping_interval"][0] <= 0.025 <= g["damping_interval"][1]
    assert g["n_interval"][0] <= 0.5 <= g["n_interval"][1]
    assert g["poisson_fitted"] and g["poisson_interval"][0] <= 1 / 3 <= g["poisson_interval"][1]
    assert s["soil"]["shear_wave_speed"] == pytest.approx(250.0, rel=0.01)
    assert s["soil"]["assumed_density"] == 1900.0
    assert s["bornitz_far_field_fit"]["estimator"] == "Hv"
    assert all(w.startswith("far-field fits") for w in s["warnings"])
    assert s["welch"]["window"] == "hann" and s["welch"]["resolution_hz"] == pytest.approx(0.5)
    printed = capsys.readouterr().out
    assert "damping ratio zeta" in printed and "Poisson ratio nu" in printed
    assert re.search(r"Poisson ratio nu .* fitted", printed)
    for name in ("frf.csv", "phase_velocity.csv", "records.png", "psd.png", "frf.png"):
        assert (out / name).is_file(), name
    head, data = _read_csv(out / "frf.csv")
    assert "coherence [-]" in head and "H2_paper_Syy_over_Sxx [-]" in head


def test_ground_frf_soil_from_scenario(tmp_path):
    """Density and Poisson ratio come from the scenario's [ground] section."""
    near, far = _write_halfspace_pair(tmp_path, duration=30.0)
    out = tmp_path / "o"
    base = ["ground-frf", str(near), str(far), "--distances", "8", "24", "-o", str(out),
            "--no-figures", "--scenario", "skoda_e699_r65_sb8"]
    assert main(base + ["--set", "ground.density=2100"]) == 0
    s = json.loads((out / "summary.json").read_text())
    assert s["soil"]["assumed_density"] == 2100.0
    assert s["soil"]["assumed_poisson_ratio"] == pytest.approx(0.33)
    assert s["estimate"]["poisson_ratio"] == pytest.approx(0.33)
    assert "scenario" in s["soil"]["assumptions_source"]


def test_ground_frf_impossible_inputs(tmp_path, capsys):
    """Same file twice, swapped, bad density/nu/n/fmax/coherence/fmin: exit 2, one line."""
    near, far = _write_halfspace_pair(tmp_path, duration=20.0)
    o = ["-o", str(tmp_path / "o"), "--no-figures"]
    d = ["--distances", "8", "24"]
    cases = [
        ([str(near), str(near)] + d, "identical"),
        ([str(far), str(near)] + d, "not weaker than the near record"),
        ([str(near), str(far)] + d + ["--density", "-1800"], "density"),
        ([str(near), str(far)] + d + ["--poisson", "0.5"], "Poisson ratio"),
        ([str(near), str(far)] + d + ["--poisson", "-1.2"], "Poisson ratio"),
        ([str(near), str(far)] + d + ["--n", "-0.5"], "spreading exponent"),
        ([str(near), str(far)] + d + ["--fmax", "400"], "Nyquist"),
        ([str(near), str(far)] + d + ["--coherence-min", "0"], "coherence threshold"),
        ([str(near), str(far)] + d + ["--coherence-min", "1.5"], "coherence threshold"),
        ([str(near), str(far)] + d + ["--fmin", "50", "--fmax", "50"], "below fmax"),
        ([str(near), str(far)] + d + ["--density", "1800", "--scenario",
                                      "skoda_e699_r65_sb8"], "both given"),
    ]
    for argv, msg in cases:
        assert main(["ground-frf"] + argv + o) == 2, msg
        err = capsys.readouterr().err
        assert msg in err and err.count("\n") == 1 and "Traceback" not in err, err


def test_ground_frf_command_errors(tmp_path, capsys):
    """Bad distances, resolution, lengths, missing file: exit code 2."""
    near, far = _write_pair(tmp_path, duration=20.0)
    args = ["ground-frf", str(near), str(far), "-o", str(tmp_path / "o"), "--no-figures"]
    assert main(args + ["--distances", "24", "8"]) == 2
    assert "distances must increase" in capsys.readouterr().err
    assert main(args + ["--distances", "8", "24", "--resolution", "0.05"]) == 2
    assert "too short for the requested resolution" in capsys.readouterr().err
    short = tmp_path / "short.csv"
    rows = far.read_text().splitlines()
    short.write_text("\n".join(rows[:-20]) + "\n")
    assert main(["ground-frf", str(near), str(short), "--distances", "8", "24", "-o",
                 str(tmp_path / "o"), "--no-figures"]) == 2
    assert "different lengths" in capsys.readouterr().err
    assert main(["ground-frf", str(near), str(tmp_path / "nope.csv"), "--distances", "8",
                 "24", "-o", str(tmp_path / "o")]) == 2
    assert "not found" in capsys.readouterr().err
