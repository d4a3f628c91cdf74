"""Discrete-support verdict against the moving periodic model (issue 18 item 2).

Independent references: the steady-state response of the Hill system to one sinusoid
(:func:`frequency.moving_periodic.sideband_response`, a different solve from the sideband
transfers the filter uses), a Monte Carlo of the control-variate interval, synthetic records with
known lines. The verdict is driven by stand-in passages built from the model itself (a correct
model passes) and from perturbed ones (a 6 % gain, a half-bay phase error: they fail). The slow
tests run Exudyn passages of the one-axle and the two-axle vehicle at 20 and 40 m/s.
"""
import dataclasses
import functools
import sys
from pathlib import Path

import numpy as np
import pytest

import frequency
from frequency import moving_periodic as mp
from frequency.roughness import generate_profile, profile_step
from validation import cases, periodic, policy
from validation.ensemble import make_executor
from validation.pipeline import _with_support
from validation.records import WHEEL_QUANTITIES, PassageRecord

sys.path.insert(0, str(Path(__file__).parent))
import periodic_helpers  # noqa: E402
import standin  # noqa: E402

NAMES = list(WHEEL_QUANTITIES)
DT = 1.0 / 2000
SETTLE, DURATION = 0.3, 1.0
#: transfer frequencies of the small model of the filter tests [-]
GRID_SMALL = 360


def _discrete(name="one_axle_uic60", speed=None, offset=None):
    sc = _with_support(frequency.load_scenario(name), "discrete")
    if speed is not None:
        sc = sc.model_copy(update={"speed": float(speed)})
    if offset is not None:
        tr = sc.track
        tr = tr.model_copy(update={"discrete": tr.discrete.model_copy(
            update={"wheel_offset": float(offset)})})
        sc = sc.model_copy(update={"track": tr})
    return sc


_PRED: dict = {}


def _prediction(sc, grid=periodic.GRID):
    """Base prediction (standing) and the periodic one on the stand-in's grid, memoised."""
    nt = int(round((SETTLE + DURATION) / DT)) + 1
    key = (sc.track.discrete.wheel_offset, sc.speed_ms, grid)
    if key not in _PRED:
        base = standin.cached_prediction(sc, DT, nt, moving=False)
        _PRED[key] = periodic.build_periodic(base, sc, NAMES, grid=grid)
    return _PRED[key]


def standin_periodic(scenario, index, seed, contact="linear", defects=None, gain=None,
                     offset=None):
    """A passage made of the moving periodic model: the filtered roughness plus the lines.

    ``gain``: name -> factor on the random part; ``offset``: the wheel offset over the sleepers
    the stand-in is built with (the scenario's if None: a correct model).
    """
    sc_model = scenario if offset is None else _discrete(offset=offset)
    pred = _prediction(sc_model)
    v = scenario.speed_ms
    nt = int(round((SETTLE + DURATION) / DT)) + 1
    t = DT * np.arange(nt)
    rng = np.random.default_rng(np.random.SeedSequence(seed))
    prof = generate_profile(scenario.roughness, v * t[-1] + 2.0, profile_step(scenario.roughness),
                            rng, start=-1.0)
    fade = np.where(t < 0.1, 0.5 * (1 - np.cos(np.pi * t / 0.1)), 1.0)
    r = (prof.at(v * t) * fade)[:, None]
    y = pred.predict(r, periodic.KIND, NAMES)
    key = ("lines", sc_model.track.discrete.wheel_offset)
    if key not in _PRED:
        _PRED[key] = mp.lines(pred.system, 8, tuple(NAMES))
    ln = _PRED[key]
    wt = 2 * np.pi * pred.passing_hz * t
    wheel = {}
    for n in NAMES:
        X = ln.harmonics[n]
        det = np.real(np.exp(1j * np.outer(wt, ln.n)) @ X)
        wheel[n] = det + (gain or {}).get(n, 1.0) * y[n]
    wheel["r"] = r
    return PassageRecord(index=index, seed=seed, t=t, t_eval=SETTLE, wheel=wheel, speed=v,
                         wheel_positions=pred.wheel_positions,
                         static_loads=np.asarray(pred.system.static_loads),
                         info={"contact": contact, "speed": v})


# ------------------------------------------------------------------------ pure functions
def test_control_variate_interval_covers_at_the_stated_rate():
    """Monte Carlo: y = c x + small noise, E[x] known; the interval covers E[y] at ~95 %.

    And it is far narrower than the plain ensemble interval of the same y.
    """
    rng = np.random.default_rng(1)
    mu_x, c, N, R = 2.0, 1.3, 12, 400
    cover = 0
    widths = []
    for _ in range(R):
        x = mu_x * rng.chisquare(60, N) / 60
        y = c * x + 0.02 * rng.standard_normal(N)
        e = periodic.control_variate_sigma(y, x, mu_x, 0.95)
        cover += e["low"] ** 2 <= c * mu_x <= e["high"] ** 2
        widths.append((e["high"] - e["low"]) / e["sigma"])
    assert 0.92 <= cover / R <= 0.98
    assert np.median(widths) < 0.02  # plain: 2 x 1.96 / sqrt(2 N 60) / 2 ~ 0.07
    with pytest.raises(ValueError, match="3 passages"):
        periodic.control_variate_sigma(np.ones(2), np.ones(2), 1.0, 0.95)


def _record(t, wheel, t_eval, v=20.0):
    return PassageRecord(index=0, seed=0, t=t, t_eval=t_eval, wheel=wheel, speed=v,
                         wheel_positions=np.zeros(1), static_loads=np.ones(1), info={})


def test_whole_bays_and_the_deterministic_part():
    """The window becomes k d/v; lines of known amplitude and phase come back exactly."""
    dt, v, d = 1e-4, 20.0, 0.6
    t = dt * np.arange(12345)
    fp = v / d
    det = 3.0 + 2.0 * np.cos(2 * np.pi * fp * t + 0.4) + 0.5 * np.sin(2 * np.pi * 3 * fp * t)
    rng = np.random.default_rng(0)
    recs = [_record(t, {"Q": (det + rng.standard_normal(t.size))[:, None]}, 0.2)
            for _ in range(4)]
    out, bays = periodic.whole_bay_records(recs, d)
    n_w = int(np.count_nonzero(out[0].window))
    assert bays["samples_per_bay"] == pytest.approx(300.0)
    assert n_w == bays["bays"] * 300 and n_w <= np.count_nonzero(recs[0].window) < n_w + 300
    assert out[0].window[-1] and bays["window_s"] == pytest.approx(bays["bays"] * d / v)
    exact = [{"Q": (r.wheel["Q"][:, 0] - det)[:, None]} for r in out]  # the noise itself
    part = periodic.deterministic_part(out, ["Q"], fp, 500.0, predicted=exact)
    assert np.max(np.abs(part["Q"][:, 0] - det[out[0].window])) < 1e-9
    rand = periodic.random_part(out, part)
    assert np.allclose(rand[1].wheel["Q"][out[1].window, 0],
                       out[1].wheel["Q"][out[1].window, 0] - det[out[1].window])
    with pytest.raises(ValueError, match="shorter than one bay"):
        periodic.whole_bay_records([_record(t[:200], {"Q": np.zeros((200, 1))}, 0.0)], d)


@pytest.fixture(scope="module")
def small_pred():
    """The moving periodic model on a 4 s FFT grid to 300 Hz, few transfer frequencies."""
    return periodic_helpers.small_prediction(_discrete(), ["Q", "Q1", "v1"], GRID_SMALL)


def test_time_periodic_filter_against_the_hill_steady_state(small_pred):
    """A sinusoid through the filter = Im(A e^{i W t} sum_n X_n e^{i n w_s t}) of the Hill solve.

    At 60 Hz, a transfer-grid point, the steady state after 1.5 s; the FFT bins around it are
    interpolated (1 % error with 120 transfer frequencies to 300 Hz, 0.03 % with 600).
    """
    pred = small_pred
    f0 = float(pred.f_grid[np.argmin(np.abs(pred.f_grid - 60.0))])
    A = 1e-4
    t, y, X, n = periodic_helpers.sinusoid_through_filter(pred, f0, ("Q", "Q1"), A)
    ws = 2 * np.pi * pred.passing_hz
    late = t > 1.5
    for q in ("Q", "Q1"):
        ref = np.imag(A * np.exp(2j * np.pi * f0 * t) * (np.exp(1j * np.outer(t, n * ws))
                                                          @ X[q][0, :, 0]))
        err = np.sqrt(np.mean((y[q][late, 0] - ref[late]) ** 2) / np.mean(ref[late] ** 2))
        assert err < 2e-3, (q, err)
        if q != "Q1":
            continue
        # a wrong phase over the sleepers (half a bay) is a different response (the sidebands
        # m = +-1 of Q1 are 2.5 % of its direct response at 60 Hz)
        shifted = np.imag(A * np.exp(2j * np.pi * f0 * t) * (np.exp(1j * np.outer(
            t + 0.5 / pred.passing_hz, n * ws)) @ X[q][0, :, 0]))
        bad = np.sqrt(np.mean((y[q][late, 0] - shifted[late]) ** 2) / np.mean(ref[late] ** 2))
        assert bad > 10 * err


def test_wheel_transfers_sum_to_the_coherent_sideband_transfers():
    """Two-axle wagon: sum_k u(f; m, k) rho_k = sideband_transfers (1e-10).

    And the trailing wheel's own roughness drives the leading wheel (body and rail).
    """
    from frequency import moving_periodic_filter as mpf

    sy = mp.moving_system(frequency.load_scenario("two_axle_uic60"))
    f = np.array([3.0, 47.0, 160.0])
    u = mpf.wheel_transfers(sy, f, 2, ("Q", "Q1", "z"))
    ref = mp.sideband_transfers(sy, f, 2, ("Q", "Q1", "z"), None)
    for q in ("Q", "Q1", "z"):
        c = mpf.coherent(sy, f, u[q])
        assert np.max(np.abs(c - ref[q])) < 1e-10 * np.max(np.abs(ref[q])), q
    assert np.abs(u["Q"][0, 0, 1, 2]) > 1e-3 * np.abs(u["Q"][0, 0, 0, 2])


def test_line_variance_is_the_period_averaged_psd_integral(small_pred):
    """Sum over the profile's lines of their filtered power = integral of the period PSD (1 %)."""
    from railmbs.plan import passage_profile_lines

    pred = small_pred
    sc = pred.scenario
    lines = passage_profile_lines(sc, pred.dt)
    for q in ("Q", "v1"):
        lv = pred.line_variance(q, lines)[0]
        sig = pred.sigma(periodic.KIND, q)[0]
        assert lv == pytest.approx(sig**2, rel=0.01), q


# ------------------------------------------------------------------ verdict logic alone
def _fake_case(ratio=1.0, dof=1e8, rms=0.005, psd=0.97, lines="pass", contact="linear"):
    """A compared discrete case as judge_case reads it (periodic reference)."""
    from types import SimpleNamespace

    q = {}
    det = {}
    for n in ("Q", "Q1"):
        q[n] = {"per_wheel": [{"sigma_td": ratio, "dof": dof, "sigma_fd": 1.0}],
                "psd": {"fraction_in_band": psd}}
        det[n] = {"rms_difference": rms, "rms_difference_no_lines": rms}
    return SimpleNamespace(name="discrete", reference=periodic.KIND, records=[None] * 16,
                           stat={periodic.KIND: {"quantities": q}}, det={periodic.KIND: det},
                           discrete_lines={"quantities": {"Q": {"status": lines},
                                                          "Q1": {"status": "pass"}}},
                           scenario=_discrete(), contact=contact)


def test_discrete_verdict_logic_passes_and_fails():
    """Periodic reference: table tolerances (no widening), the lines check, the combination."""
    rule = policy.Rule(0.95, 16, 0.9, 0.9)
    ok = policy.judge_case(_fake_case(), rule)
    assert all(v.status == "pass" for v in ok.values())
    assert ok["Q"].checks == {"sigma": "pass", "rms": "pass", "psd": "pass", "lines": "pass"}
    assert ok["Q"].tolerance.sigma == policy.TOLERANCES["Q"].sigma  # not DISCRETE_SIGMA_TOL
    assert policy.acceptance({"discrete": ok}, rule).verdict == "PASS"
    # 4 % off in sigma fails Q at its 3 % tolerance (the old widened 10 % would pass it) and
    # passes Q1 at its 5 %
    off = policy.judge_case(_fake_case(ratio=1.04), rule)
    assert off["Q"].checks["sigma"] == "fail" and off["Q1"].checks["sigma"] == "pass"
    assert policy.acceptance({"discrete": off}, rule).failed == ["discrete/Q"]
    # a line outside its tolerance fails the quantity
    bad = policy.judge_case(_fake_case(lines="fail"), rule)
    assert bad["Q"].status == "fail" and bad["Q"].checks["lines"] == "fail"
    assert bad["Q1"].status == "pass"
    # the same-realisation difference through the filter beyond 2 % fails Q
    assert policy.judge_case(_fake_case(rms=0.021), rule)["Q"].checks["rms"] == "fail"
    # few degrees of freedom: unresolved, and the primary blocks the PASS
    few = policy.judge_case(_fake_case(dof=2e3), rule)
    assert few["Q"].status == "unresolved"
    assert policy.acceptance({"discrete": few}, rule).verdict == "UNRESOLVED"
    # weighted Bonferroni of the main job: 8 continuous at alpha/9, 8 discrete at alpha/72
    w = [policy.quantity_weight(_with_support(_discrete(), "continuous"))] * 8 \
        + [policy.quantity_weight(_discrete())] * 8
    t_c, t_d = policy.family_tests(w, 1.0), policy.family_tests(w, policy.DISCRETE_WEIGHT)
    assert (t_c, t_d) == (9, 72) and 8 / t_c + 8 / t_d == pytest.approx(1.0)
    # Hertz contact on discrete support is not judged (the reference is linear)
    sc = _discrete()
    assert policy.is_judged(sc, "linear") and not policy.is_judged(sc, "hertz")
    assert policy.is_judged(_with_support(sc, "continuous"), "hertz")


# ----------------------------------------------------------------- verdicts (stand-ins)
@pytest.fixture
def periodic_cached(monkeypatch):
    monkeypatch.setattr(cases, "build_prediction", standin.cached_prediction)


def _judge(tmp_path, fn, passages=8):
    sc = _discrete()
    rule = policy.Rule.from_settings(sc.validation, 8)
    with make_executor("serial") as (ex, _):
        case = cases.run_case("discrete", sc, tmp_path, passages=passages, passage_fn=fn,
                              progress=False, pred=_prediction(sc), rule=rule, executor=ex)
    return case, policy.judge_case(case, rule)


@pytest.mark.slow
def test_correct_periodic_standin_passes(tmp_path, periodic_cached):
    """Passages made of the model pass every check with 8 passages (control-variate sigma)."""
    case, v = _judge(tmp_path, standin_periodic)
    assert case.reference == "periodic" and policy.is_judged(case.scenario, "linear")
    assert not policy.is_judged(case.scenario, "hertz")
    for n, q in v.items():
        assert q.status == "pass", (n, q.checks, q.sigma.ratio, q.rms)
        assert q.checks["lines"] == "pass"
        assert q.sigma.ratio == pytest.approx(1.0, abs=0.01)
    # the compared window: the records less the end guard, then whole bays
    trimmed, _ = periodic.trim_end(case.records, [{} for _ in case.records],
                                   case.periodic["end_guard_s"])
    assert case.periodic["bays"] * case.periodic["samples_per_bay"] == pytest.approx(
        np.count_nonzero(periodic.whole_bay_records(trimmed, 0.6)[0][0].window))
    assert case.periodic["end_guard_s"] == pytest.approx(2.5 / 50.0, rel=0.01)
    acc = policy.acceptance({"discrete": v}, policy.Rule.from_settings(case.scenario.validation, 8))
    assert acc.verdict == "PASS"


@pytest.mark.slow
def test_perturbed_periodic_standins_fail(tmp_path, periodic_cached):
    """A 6 % gain on Q fails its sigma check; a half-bay phase error fails the rms of Q1."""
    _, v = _judge(tmp_path / "gain", functools.partial(standin_periodic, gain={"Q": 1.06}))
    assert v["Q"].status == "fail" and v["Q"].checks["sigma"] == "fail"
    assert v["Q"].sigma.ratio == pytest.approx(1.06, abs=0.01)
    assert v["v1"].status == "pass"
    _, w = _judge(tmp_path / "phase", functools.partial(standin_periodic, offset=0.3))
    failed = {n for n, q in w.items() if q.status == "fail"}
    assert "Q1" in failed and w["Q1"].checks["rms"] == "fail", {n: q.rms for n, q in w.items()}


# ------------------------------------------------------------------- Exudyn passages
def _td_case(tmp_path, name, speed, passages):
    sc = _discrete(name, speed)
    rule = policy.Rule.from_settings(sc.validation, 16)
    case = cases.run_case("discrete", sc, tmp_path, passages=passages, progress=False,
                          rule=rule)
    return case, policy.judge_case(case, rule)


@pytest.mark.slow
@pytest.mark.parametrize("name, speed", [("one_axle_uic60", 20.0), ("one_axle_uic60", 40.0),
                                         ("two_axle_uic60", 20.0)])
def test_time_domain_discrete_passes(tmp_path, name, speed):
    """Exudyn passages on discrete support (linear contact, 6 passages) pass every quantity."""
    case, v = _td_case(tmp_path, name, speed, 6)
    bad = {n: (q.checks, round(q.sigma.ratio, 4), round(q.rms, 4)) for n, q in v.items()
           if q.status != "pass"}
    assert not bad, bad
    assert dataclasses.asdict(v["Q"].sigma)["dof"] > 1e4


@pytest.mark.slow
def test_time_domain_two_axle_40():
    """Two-axle wagon at 40 m/s, default mesh (l_e = 0.1 m, v/l_e = 400 Hz): every quantity passes.

    Until the band limit was fixed (``validation.periodic.end_guard``, ``band_limit``) Q's and
    M1's same-realisation rms differences were 3.6 % and 3.3 % (tolerances 2 % and 3 %): a
    brickwall limit at 500 Hz (the wagon's roughness reaches 800 Hz at this speed) ringing back
    from the record's end, and the filter's input band-limited where the passage's is not. The
    mesh was not the cause (``tests/test_td_mesh_speed.py``: l_e / 2 changes Q by 0.008 %).
    Measured now: Q 0.39 %, M1 2.34 %, a2 0.80 %, every sigma within 0.15 %.
    """
    import tempfile

    with tempfile.TemporaryDirectory() as d:
        case, v = _td_case(Path(d), "two_axle_uic60", 40.0, 6)
    bad = {n: (q.checks, round(q.sigma.ratio, 4), round(q.rms, 4)) for n, q in v.items()
           if q.status != "pass"}
    assert not bad, bad
    assert v["Q"].rms < 0.01 and v["M1"].rms < 0.03
    for n, q in v.items():
        assert q.sigma.ratio == pytest.approx(1.0, abs=0.003), n
    assert case.periodic["end_guard_s"] == pytest.approx(2.5 / 50.0, rel=0.02)
