"""Linear-assumption map on discrete support (issue 18 item 3).

Standing-load error, Hertz/linear against the moving periodic model, the static load over the
sleeper bay.
"""
from __future__ import annotations

import functools
import json
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy import integrate

import frequency
from frequency import contact as _contact
from frequency import moving_periodic as mp
from frequency import vehicle as _vehicle
from railmbs_cli.main import main
from validation import discrete_standing as ds
from validation import pipeline
from validation import statistics as st
from validation.linearity import moving_reference, static_load_over_bay

sys.path.insert(0, str(Path(__file__).parent))
from html_check import check_report_html  # noqa: E402
from standin import standin_passage  # noqa: E402

_DISCRETE = ['track.support="discrete"']


def test_bay_average_is_the_average_over_wheel_positions():
    """Bay-averaged standing PSD (moving model's sidebands at 0.02 m/s) by a second method.

    By Parseval against the mean of eq. 2.10's standing sigma^2 over 16 wheel positions in the
    bay (``frequency.solve`` with ``track.discrete.wheel_offset``; midpoint rule, the
    quantities have kinks over the sleepers: 8 positions 7.8e-4, 16 positions 2.1e-4 for M1).
    The sleeper variant is ``frequency.solve`` with the wheel over a sleeper.
    """
    sc = frequency.load_scenario("one_axle_uic60", _DISCRETE)
    names = ("Q", "M1", "Q1")
    r = ds.run_standing_error(sc, [20.0], names=names)
    d = sc.track.sleeper.spacing
    over = frequency.solve(ds._with(sc, speed=20.0, offset=0.0))
    assert r.cases["20"]["M1"]["sleeper"] == pytest.approx(over.quantities["M1"].sigma[0],
                                                           rel=1e-12)
    s2: dict[str, list[float]] = {n: [] for n in names}
    for x in (np.arange(16) + 0.5) * d / 16:
        res = frequency.solve(ds._with(sc, speed=20.0, offset=float(x)))
        for n in names:
            s2[n].append(res.quantities[n].sigma[0] ** 2)
    for n in names:
        e = r.cases["20"][n]
        assert np.sqrt(np.mean(s2[n])) == pytest.approx(e["bay_average"], rel=5e-4), n
        assert e["error_midspan"] == pytest.approx(e["midspan"] / e["moving"] - 1, rel=1e-12)
    # the sleeper and mid-span variants bracket the bay average for M1 (minimum over a sleeper)
    m1 = r.cases["20"]["M1"]
    assert m1["sleeper"] < m1["bay_average"] < m1["midspan"]
    assert m1["error_sleeper"] < -0.1 and m1["error_midspan"] > 0.05  # measured -12.4, +6.7 %


def test_standing_error_vanishes_as_v_tends_to_0():
    """At 1 m/s the bay-averaged standing load is the moving model.

    Measured 2e-9 (Q), 1.7e-5 (M1); at 20 m/s +0.18 % (Q), +0.16 % (M1).
    """
    sc = frequency.load_scenario("one_axle_uic60", _DISCRETE)
    r = ds.run_standing_error(sc, [1.0], names=("Q", "M1"))
    for n in ("Q", "M1"):
        assert abs(r.cases["1"][n]["error_bay_average"]) < 1e-4, n
    assert r.units == {"Q": "N", "M1": "N m"} and r.nharm == r.nharm_bay == 1


def test_static_load_over_bay_closed_form():
    """Q0 + A cos(theta): range Q0 +- A; the bay-mean Hertz stiffness by scipy quadrature."""
    sc = frequency.load_scenario("one_axle_uic60")
    q0, a = 6.0e4, 9.0e3
    h = np.array([0, a / 2, q0, a / 2, 0], dtype=complex)
    r = static_load_over_bay(sc, h, samples=512)
    assert r["Q_min"] == pytest.approx(q0 - a, rel=1e-12)
    assert r["Q_max"] == pytest.approx(q0 + a, rel=1e-12)
    assert r["variation"] == pytest.approx(a / q0, rel=1e-12)
    mean = integrate.quad(lambda t: np.cbrt(1 + a / q0 * np.cos(t)), 0, 2 * np.pi)[0] / (2 * np.pi)
    assert r["k_hertz_mean_over_k_lin"] == pytest.approx(mean, rel=1e-10)
    assert mean < 1.0  # Jensen: the concave Q^(1/3)
    kh = _contact.hertz_constant(sc.contact, q0)
    assert r["k_hertz_max"] == pytest.approx(1.5 * kh ** (2 / 3) * (q0 + a) ** (1 / 3), rel=1e-12)


def test_static_load_variation_from_the_lines_vanishes_slowly():
    """The contact force over the bay: its mean the static load, its variation grows with v.

    The vehicle is statically determinate (the mean is the static wheel load) and the variation
    is dynamic (quasi-static: none at v -> 0).

    Measured (one-axle UIC60): +-0.032 % at 8 m/s, +-0.29 % at 20 m/s.
    """
    sc = frequency.load_scenario("one_axle_uic60", _DISCRETE)
    q_static = float(_vehicle.static_wheel_loads(_vehicle.train_matrices(sc))[0])
    var = []
    for v in (8.0, 20.0):
        sy = mp.moving_system(sc, v)
        ln = mp.lines(sy, 7, ("Q",))
        r = static_load_over_bay(sc, ln.harmonics["Q"][:, 0])
        assert r["Q0"] == pytest.approx(q_static, rel=1e-9)
        var.append(r["variation"])
    assert 0 < var[0] < var[1] / 4
    assert 1e-3 < var[1] < 1e-2


def test_moving_reference_against_a_dense_grid():
    """Window sigma of the moving model (adaptive band rule) against a dense trapezoid here."""
    sc = frequency.load_scenario("one_axle_uic60", _DISCRETE)
    nwin, dt = 4000, 2.5e-4
    ref = moving_reference(sc, nwin, dt)
    sy = mp.moving_system(sc)
    f = np.geomspace(0.5, 500.0, 900)
    psd = mp.continuous(sy, sc.roughness, f, 1, ("Q",)).psd["Q"][:, 0]
    from frequency import quadrature as _quad

    band = _quad.roughness_band(sc.roughness, sy.speed, sc.frequency.min_hz, sc.frequency.max_hz)
    m = (f >= band.lo_hz) & (f <= band.hi_hz)
    dense = np.sqrt(np.trapezoid((psd * st.mean_removal_weight(f, nwin, dt))[m], f[m]))
    assert ref["sigma_fd"] == pytest.approx(dense, rel=1e-3)  # measured 1.3e-4
    assert ref["static_load"]["Q0"] > 0 and ref["lines_sigma"] > 0


def test_linearity_study_on_discrete_support(tmp_path, monkeypatch, capsys):
    """``railmbs validate --study linearity`` on discrete support (stand-in passages).

    Decision: Hertz/linear holds at x1 and fails at x64 (the stand-in clips Q at 0); the
    comparison with the moving model (identities), the static load over the bay, the
    standing-load error at the study's speed, all in validation.json and report.html.
    """
    monkeypatch.setattr(pipeline, "validate_linearity",
                        functools.partial(pipeline.validate_linearity,
                                          passage_fn=standin_passage))
    out = tmp_path / "l"
    assert main(["validate", "--study", "linearity", "--support", "both", "-o",
                 str(out)]) == 2
    assert "--support both" in capsys.readouterr().err
    rc = main(["validate", "--study", "linearity", "--support", "discrete", "-o",
               str(out), "--speeds", "20", "--scales", "1", "64", "--passages", "2",
               "--no-flat", "--executor", "serial", "--no-progress"])
    assert rc == 0
    console = capsys.readouterr().out
    assert "20 m/s, against the moving periodic model: static Q +-0.29 % over the bay" in console
    js = json.loads((out / "validation.json").read_text())
    lin = js["linearity"]
    assert lin["support"] == "discrete" and "moving periodic" in lin["fd_reference"]
    assert lin["hertz_over_linear"][0][0] == pytest.approx(1.0, abs=1e-9)
    assert lin["valid"] == [[True, False]]  # x64: contact lost, the decision fails
    assert lin["loss_fraction"][0][1] > 0.05
    mv = lin["moving"][0]
    for j, s in enumerate(lin["scales"]):
        assert lin["sigma_moving"][0][j] == pytest.approx(
            np.hypot(s * lin["sigma_fd"][0][0], mv["lines_sigma"]), rel=1e-12)
        assert lin["hertz_over_moving"][0][j] == pytest.approx(
            lin["hertz_over_linear"][0][j] * lin["linear_over_moving"][0][j], rel=1e-12)
    assert 1e-3 < mv["static_load"]["variation"] < 1e-2
    assert mv["td_lines_over_moving"] == 0.0  # the stand-in carries no lines
    std = js["standing_error"]
    assert std["speeds"] == [20.0] and std["cases"]["20"]["M1"]["error_sleeper"] < -0.05
    from railmbs_cli.validate_cmd import _standing_lines

    lines = _standing_lines(js)
    assert len(lines) == 2 and lines[1].startswith("  20 m/s: over a sleeper M1 -12.")
    page = check_report_html(out / "report.html", min_images=4)
    text = page["text"]
    for item in ("Hertz/moving", "variation +- [%]", "k_Hertz min .. max [MN/mm]",
                 "Standing load on discrete support against the moving periodic model",
                 "parametric stiffness variation"):
        assert item in text, item
    for f in ("validity_map.png", "linearity.png", "linearity_moving.png", "standing_error.png"):
        assert (out / f).is_file(), f


def test_study_speeds_and_bad_standing_speeds(capsys):
    """Speeds of the standing-load error in a validate run; a bad speed is one line, exit 2."""
    sc = frequency.load_scenario("one_axle_uic60")
    assert ds.study_speeds(sc) == [20.0]
    assert ds.study_speeds(sc, linearity=True) == [10.0, 20.0, 30.0]
    sc2 = frequency.load_scenario("one_axle_uic60", ["validation.standing_speeds=[40.0, 8.0]"])
    assert ds.study_speeds(sc2, linearity=True) == [8.0, 40.0]
    rc = main(["validate", "--set", "validation.standing_speeds=[-1.0]", "-o", "unused"])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1
    assert "validation.standing_speeds" in err[0] and "-1.0" in err[0] and "[m/s]" in err[0]
