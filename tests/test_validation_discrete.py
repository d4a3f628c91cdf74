"""Line verdict on discrete support (validation/discrete.py): passing, failing, unresolved."""
from __future__ import annotations

import numpy as np
import pytest

from frequency import load_scenario
from frequency import moving_periodic as mp
from validation.discrete import compare_lines, judge_lines
from validation.records import PassageRecord


def test_judge_lines_pass_fail_unresolved():
    fd = np.array([100.0, 20.0, 2.0, 1e-3])
    # within 3 %; the last line is below the floor (1e-3 of the largest) and not judged
    ok = judge_lines("Q", fd * [1.01, 0.98, 1.02, 5.0], fd, noise=0.01)
    assert ok.status == "pass" and ok.judged.tolist() == [True, True, True, False]
    bad = judge_lines("Q", fd * [1.01, 0.98, 1.05, 1.0], fd, noise=0.01)
    assert bad.status == "fail"
    # a noisy record widens the tolerance of small lines and drops those below 5 sigma
    noisy = judge_lines("Q", fd * [1.01, 1.06, 1.5, 1.0], fd, noise=0.5)
    assert noisy.judged.tolist() == [True, True, False, False] and noisy.status == "pass"
    assert judge_lines("Q", fd, fd, noise=1e3).status == "unresolved"


def _records(sc, scale: np.ndarray, n: int = 4, seed: int = 1) -> list[PassageRecord]:
    """Records carrying the model's Q and Q1 lines (times ``scale``) plus white noise."""
    v = sc.speed_ms
    sy = mp.moving_system(sc)
    ln = mp.lines(sy, 6, ("Q", "Q1"))
    t = np.arange(0.0, 0.4, 1e-4)
    wf = sy.passing
    rng = np.random.default_rng(np.random.SeedSequence(seed))
    recs = []
    for i in range(n):
        wheel = {}
        for name in ("Q", "Q1"):
            h = ln.harmonics[name][:, 0].copy()
            h[ln.nharm + 1:ln.nharm + 5] *= scale
            h[ln.nharm - 4:ln.nharm][::-1] = np.conj(h[ln.nharm + 1:ln.nharm + 5])
            y = np.real(np.exp(1j * np.outer(t, ln.n * wf)) @ h)
            wheel[name] = (y + rng.normal(0.0, 5.0, t.size))[:, None]
        recs.append(PassageRecord(index=i, seed=i, t=t, t_eval=0.1, wheel=wheel, speed=v,
                                  wheel_positions=np.zeros(1), static_loads=sy.static_loads,
                                  info={"contact": "linear"}))
    return recs


def test_compare_lines_on_records_with_known_lines():
    """Records built from the model's lines pass; a 3rd line 10 % high fails."""
    sc = load_scenario("one_axle_uic60", ['track.support="discrete"'])
    good = compare_lines(_records(sc, np.ones(4)), sc, ["Q", "Q1"])
    assert good["status"] == "pass", good
    q = good["quantities"]["Q"]
    assert sum(q["judged"]) >= 3 and abs(q["ratio"][0] - 1) < 1e-3
    bad = compare_lines(_records(sc, np.array([1.0, 1.0, 1.1, 1.0])), sc, ["Q", "Q1"])
    assert bad["quantities"]["Q"]["status"] == "fail" and bad["status"] == "fail"


@pytest.mark.slow
def test_standing_error_vanishes_slowly_and_grows_with_speed():
    """Bay-averaged standing PSD = moving model as v -> 0; the error grows with the speed.

    Measured (one-axle UIC60, discrete, 0.5-500 Hz): bay average at 1 m/s within 1e-4 (a2
    1.5e-3); at 20 / 40 m/s +0.2 % / +0.8 % (Q1), a2 -0.5 % / -1.4 %; over a sleeper M1 -12 %,
    Q1 +8 %, mid-span M1 +7 %, Q1 -4 % at every speed.
    """
    from validation.discrete_standing import standing_error

    sc = load_scenario("one_axle_uic60", ['track.support="discrete"'])
    r = standing_error(sc, [1.0, 40.0], names=("Q", "Q1", "M1"))
    slow, fast = r["cases"]["1"], r["cases"]["40"]
    for n in ("Q", "Q1", "M1"):
        assert abs(slow[n]["error_bay_average"]) < 1e-3, (n, slow[n])
        assert abs(fast[n]["error_bay_average"]) > 3 * abs(slow[n]["error_bay_average"])
    assert slow["M1"]["error_sleeper"] < -0.05 and slow["M1"]["error_midspan"] > 0.03
    assert slow["Q1"]["error_sleeper"] > 0.03 and slow["Q1"]["error_midspan"] < -0.02
