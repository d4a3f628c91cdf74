"""Output grids of the scenario language: linear, log or an explicit list (issue 10).

Bad values are one line naming the key, the value and the unit, exit code 2.
"""
import json

import numpy as np
import pytest

import frequency
from frequency.scenario import ScenarioError
from railmbs_cli.main import main


def test_explicit_list_is_the_output_grid(tmp_path):
    """An explicit list (spacing = "list"): FRFs and psd.csv on exactly those frequencies."""
    res = frequency.solve(frequency.load_scenario(
        "one_axle_uic60",
        ['frequency.spacing="list"', "frequency.frequencies=[1, 2.5, 40, 400]"]))
    assert res.f_hz.tolist() == [1.0, 2.5, 40.0, 400.0]
    res.write(tmp_path, figures=False)
    data = np.loadtxt(tmp_path / "psd.csv", delimiter=",", skiprows=1)
    assert data[:, 0].tolist() == [1.0, 2.5, 40.0, 400.0]
    s = json.loads((tmp_path / "summary.json").read_text())
    assert s["output_grid"]["spacing"] == "list" and s["output_grid"]["count"] == 4
    assert s["frequency_range_Hz"] == [0.5, 500.0]  # the model's range, from the file


def test_list_alone_sets_the_range():
    """Without min_hz/max_hz the list's ends are the model's range (and spacing defaults)."""
    data = frequency.scenario.read_toml(frequency.scenario.resolve_scenario_path("one_axle_uic60"))
    data["frequency"] = {"frequencies": [2.0, 20.0, 150.0]}
    sc = frequency.scenario_from_dict(data)
    assert (sc.frequency.min_hz, sc.frequency.max_hz, sc.frequency.spacing) == (2.0, 150.0, "list")
    res = frequency.solve(sc)
    assert res.quadrature.band_hz == pytest.approx((2.0, 150.0))


def test_log_grid():
    """Log spacing: count points geometrically spaced over [min_hz, max_hz]."""
    res = frequency.solve(frequency.load_scenario(
        "one_axle_uic60", ['frequency.spacing="log"', "frequency.count=9", "frequency.min_hz=1",
                           "frequency.max_hz=1e4"]))
    np.testing.assert_allclose(res.f_hz, np.logspace(0, 4, 9), rtol=1e-12)


@pytest.mark.parametrize(("sets", "expected"), [
    (['frequency.spacing="list"', "frequency.frequencies=[10, 5]"],
     "frequency: frequencies must be strictly increasing [Hz], got 10.0 then 5.0"),
    (['frequency.spacing="list"', "frequency.frequencies=[-1, 5]"],
     "frequencies = -1.0 Hz: every value must be a finite frequency > 0 [Hz]"),
    (['frequency.spacing="list"', "frequency.frequencies=[1, 600]"],
     "frequencies 1.0..600.0 Hz must lie within min_hz..max_hz = 0.5..500.0 Hz"),
    (['frequency.spacing="list"'], 'spacing = "list" needs frequencies [Hz]'),
    (["frequency.frequencies=[1, 2]"],
     'frequencies [Hz] is an explicit grid: spacing must be "list" (or left out), got "linear"'),
    (['frequency.spacing="cubic"'], "frequency.spacing: Input should be 'linear', 'log' or 'list'"),
    (['frequency.spacing="list"', "frequency.frequencies=[1, nan]"],
     "frequency.frequencies.1: Input should be a finite number"),
])
def test_bad_grid_is_one_line_exit_2(tmp_path, capsys, sets, expected):
    """Each bad grid: one error line naming the key and the value, exit 2, nothing written."""
    out = tmp_path / "bad"
    argv = ["frf", "one_axle_uic60", "--no-figures", "-o", str(out)]
    for s in sets:
        argv += ["--set", s]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("railmbs frf: error: invalid scenario")
    assert expected in err[0]
    assert not out.exists()
    with pytest.raises(ScenarioError):
        frequency.load_scenario("one_axle_uic60", sets)
