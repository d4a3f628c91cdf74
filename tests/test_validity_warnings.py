"""Warnings where linear theory or the numerics are doubtful (issue 10, part 2).

Each warning is tested firing and not firing, at levels on either side of its threshold; the
thresholds are checked against independent formulas (the Gaussian tail from scipy).
"""
import json

import numpy as np
import pytest
import scipy.stats

import frequency
from frequency import model as fmodel
from frequency import sleeper as fsleeper
from frequency.outputs import SCHEMA_VERSION
from railmbs_cli.main import main

ONE = "one_axle_uic60"


@pytest.fixture(scope="module")
def one_axle_sigma_q():
    """sigma_Q and Q_static of one_axle_uic60 at roughness factor 1 (sigma is linear in it)."""
    res = frequency.solve(frequency.load_scenario(ONE))
    assert res.warnings == []  # the bundled scenario is clean
    return float(res.sigma("Q")[0]), float(res.static_loads[0])


def _at_ratio(ratio: float, sq1: float, q0: float):
    """one_axle_uic60 with the roughness scaled so that sigma_Q / Q_static = ratio."""
    res = frequency.solve(frequency.load_scenario(
        ONE, [f"roughness.amplitude_scale={ratio * q0 / sq1!r}"]))
    assert res.sigma("Q")[0] / q0 == pytest.approx(ratio, rel=1e-9)
    return res


def _has(res, text: str) -> bool:
    return any(text in w for w in res.warnings)


def test_loss_of_contact_warning_at_p_1e_3(one_axle_sigma_q):
    """P(Q<0) = Phi(-Q0/sigma_Q) > 1e-3 warns: Q0/sigma_Q = 3.09 is the edge (scipy's norm)."""
    sq1, q0 = one_axle_sigma_q
    edge = float(-1.0 / scipy.stats.norm.ppf(1e-3))  # sigma_Q/Q0 = 0.3236
    below = _at_ratio(0.97 * edge, sq1, q0)
    above = _at_ratio(1.03 * edge, sq1, q0)
    assert not _has(below, "P(Q < 0)")
    assert _has(above, "P(Q < 0)")
    p = scipy.stats.norm.cdf(-1.0 / (1.03 * edge))
    line = next(w for w in above.warnings if "P(Q < 0)" in w)
    assert f"= {p:.2g} at wheel 1" in line
    assert not _has(above, "sigma_Q / Q_static")  # 0.33 is inside the linearity range


def test_linearity_warning_at_the_study_threshold(one_axle_sigma_q):
    """sigma_Q / Q_static above 0.5 (the linearity study, docs/validation.md) warns."""
    sq1, q0 = one_axle_sigma_q
    from frequency import validity

    assert validity.LINEARITY_SIGMA_RATIO == 0.5
    assert not _has(_at_ratio(0.48, sq1, q0), "sigma_Q / Q_static")
    res = _at_ratio(0.52, sq1, q0)
    line = next(w for w in res.warnings if "sigma_Q / Q_static" in w)
    assert "0.52" in line and "linearity study" in line and "docs/validation.md" in line
    # the example: amplitude_scale = 1e4 gives sigma_Q = 19 MN on 54 kN
    big = frequency.solve(frequency.load_scenario(ONE, ["roughness.amplitude_scale=1e4"]))
    assert big.sigma("Q")[0] > 1e7
    assert _has(big, "sigma_Q / Q_static") and _has(big, "P(Q < 0)")


def test_band_past_the_frequency_range_warns():
    """Band past the range warns: c / wavelength_min = 200 Hz > max_hz = 150 Hz; below min_hz."""
    res = frequency.solve(frequency.load_scenario(ONE, ["frequency.max_hz=150"]))
    line = next(w for w in res.warnings if "past frequency.max_hz" in w)
    assert "200 Hz" in line and "150 Hz" in line
    slow = frequency.solve(frequency.load_scenario(ONE, ["speed=10"]))  # band from 0.333 Hz
    assert any("below frequency.min_hz = 0.5 Hz" in w for w in slow.warnings)
    ok = frequency.solve(frequency.load_scenario(ONE, ["frequency.max_hz=200"]))  # band end
    assert not any("band" in w for w in ok.warnings)
    none = frequency.solve(frequency.load_scenario(
        ONE, ["frequency.min_hz=300", "frequency.max_hz=400", "frequency.count=8"]))
    assert any("does not overlap" in w for w in none.warnings)
    assert np.all(none.sigma("Q") == 0.0)


def test_unconverged_modes_warn(monkeypatch):
    """Fixed modes far too few, and auto stopped at its cap, warn; converged auto does not."""
    res = frequency.solve(frequency.load_scenario(
        ONE, ["track.rail.modes=4", "frequency.count=16"]))
    line = next(w for w in res.warnings if "rail Ritz modes not converged" in w)
    assert "fixed number of modes 4" in line and "track.rail.tolerance = 0.01" in line
    assert res.mode_convergence["rail"].change > 0.01
    sc = frequency.load_scenario("skoda_e699_r65_sb8", ["track.sleeper.modes=1",
                                                        "frequency.count=16"])
    assert any("sleeper Ritz modes not converged" in w for w in frequency.solve(sc).warnings)
    # auto at its cap: the loops stop unconverged and say so
    monkeypatch.setattr(fmodel, "MAX_RAIL_MODES", 30)
    res = frequency.solve(frequency.load_scenario(
        ONE, ["track.rail.tolerance=1e-9", "frequency.count=16"]))
    assert any("modes = auto stopped at" in w and "rail" in w for w in res.warnings)
    monkeypatch.setattr(fsleeper, "MAX_MODES", 6)
    sc = frequency.load_scenario("skoda_e699_r65_sb8", ["track.sleeper.tolerance=1e-9",
                                                        "frequency.count=16"])
    res = frequency.solve(sc)
    assert res.modes["sleeper"] == 6
    assert any("sleeper Ritz modes not converged" in w for w in res.warnings)
    monkeypatch.undo()
    assert not any("Ritz" in w for w in frequency.solve(frequency.load_scenario(
        ONE, ["frequency.count=16"])).warnings)


def test_frf_cli_warns_on_stderr_and_in_summary(tmp_path, capsys):
    """`railmbs frf`: one `warning` line per doubt on stderr, the same in summary.json."""
    out = tmp_path / "frf"
    rc = main(["frf", ONE, "--no-figures", "-o", str(out), "--set", "frequency.count=64",
               "--set", "roughness.amplitude_scale=1e4", "--set", "frequency.max_hz=150"])
    assert rc == 0
    err = [ln for ln in capsys.readouterr().err.splitlines() if ln]
    s = json.loads((out / "summary.json").read_text())
    # linearity, contact loss, band past max_hz; and amplitude_scale outside its typical range
    assert len(s["warnings"]) == 4
    assert s["warnings"][0].startswith("roughness.amplitude_scale = 10000 [-] is outside")
    assert err == [f"railmbs frf: warning: {w}" for w in s["warnings"]]


def test_sweep_cli_warns_for_every_case(tmp_path, capsys):
    """`railmbs sweep`: warnings of each case on stderr and in summary.json, clean cases empty."""
    out = tmp_path / "sweep"
    rc = main(["sweep", ONE, "-o", str(out), "--set", "frequency.count=64",
               "--param", "roughness.amplitude_scale=1,60"])
    assert rc == 0
    err = capsys.readouterr().err
    s = json.loads((out / "summary.json").read_text())
    assert s["schema_version"] == SCHEMA_VERSION and "code_version" in s
    assert [c["assignment"]["roughness.amplitude_scale"] for c in s["cases"]] == [1, 60]
    assert s["cases"][0]["warnings"] == []
    assert any("P(Q < 0)" in w for w in s["cases"][1]["warnings"])
    assert "railmbs sweep: warning: case 1 (roughness.amplitude_scale=60)" in err
    assert "case 0" not in err
    assert s["cases"][1]["sigma_quadrature"]["converged"] is True
